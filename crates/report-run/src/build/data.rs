//! The experiments' data: running them into the report's `data/` or taking stored results
//! (`--from`), and reading their Parquet files back with polars.

use std::fs;
use std::path::{Path, PathBuf};

use polars::prelude::*;
use urkin_analysis::region::Orientations;
use urkin_analysis::{Experiment, Region, RunManifest, SweepOptions};
use urkin_formats::experiment::fingerprint;
use urkin_formats::parse_experiment;
use urkin_kinematics::SLOT_COUNT;

use super::{BuildOptions, shown, stage_err};
use crate::set::{ReportSet, SetExperiment};
use urkin_report::error::{ReportError, Result};
use urkin_report::output::{Provenance, ReportWriter};

/// Where an experiment's results come from.
pub(crate) enum Source<'a> {
    /// Run it.
    Run(&'a SetExperiment),
    /// Stored results, checked: the directory, the parsed stored experiment, its manifest.
    Stored {
        dir: PathBuf,
        file: String,
        experiment: Box<Experiment>,
        manifest: Box<RunManifest>,
    },
}

impl Source<'_> {
    pub(crate) fn name(&self) -> &str {
        match self {
            Source::Run(e) => &e.experiment.name,
            Source::Stored { experiment, .. } => &experiment.name,
        }
    }

    pub(crate) fn verb(&self) -> &'static str {
        match self {
            Source::Run(_) => "run",
            Source::Stored { .. } => "read stored results",
        }
    }
}

/// One experiment's results, in the report's `data/<name>/`.
#[derive(Debug, Clone)]
pub struct ExperimentData {
    /// The experiment file (as named in the set, or the stored copy with `--from`).
    pub file: String,
    /// The experiment.
    pub experiment: Experiment,
    /// Its run manifest.
    pub manifest: RunManifest,
    /// The data directory (in the staging directory while building).
    pub dir: PathBuf,
    /// `data/<name>`, relative to the report.
    pub rel: String,
    /// Files in `dir`, sorted.
    pub files: Vec<String>,
    /// Provenance of everything derived from this experiment.
    pub provenance: Provenance,
}

/// The seed of an experiment, if it is randomised: the random paths' seed, else the first random
/// region's or orientation set's.
pub fn experiment_seed(e: &Experiment) -> Option<u64> {
    if let Some(p) = &e.paths {
        return Some(p.seed);
    }
    e.sweeps.iter().find_map(|s| match &s.region {
        Region::JointRandom { seed, .. } => Some(*seed),
        Region::Cartesian {
            orientations: Orientations::Random { seed, .. },
            ..
        } => Some(*seed),
        _ => None,
    })
}

/// Checks every experiment's source before anything is written: with `--from`, that
/// `<from>/<name>/run.json` and `experiment.toml` parse, the run is whole (not a shard) and every
/// file it lists exists.
pub(crate) fn check_sources<'a>(
    set: &'a ReportSet,
    opts: &BuildOptions,
) -> Result<Vec<Source<'a>>> {
    let Some(from) = &opts.from else {
        return Ok(set.experiments.iter().map(Source::Run).collect());
    };
    if !from.is_dir() {
        return Err(ReportError::Input {
            file: from.display().to_string(),
            reason: "--from: not a directory of experiment results".into(),
        });
    }
    let mut out = Vec::new();
    for e in &set.experiments {
        let name = &e.experiment.name;
        let dir = from.join(name);
        let bad = |file: &str, reason: String| ReportError::Input {
            file: shown(&dir, file),
            reason,
        };
        let run = fs::read_to_string(dir.join("run.json")).map_err(|err| {
            bad(
                "run.json",
                format!("cannot read the results of experiment {name} ({err}); run it without --from first"),
            )
        })?;
        let manifest: RunManifest = serde_json::from_str(&run)
            .map_err(|err| bad("run.json", format!("not a run manifest: {err}")))?;
        if manifest.shard.count != 1 {
            return Err(bad(
                "run.json",
                "holds one shard only; merge the shards first (urkin merge)".into(),
            ));
        }
        let text = fs::read_to_string(dir.join("experiment.toml"))
            .map_err(|err| bad("experiment.toml", format!("cannot read: {err}")))?;
        let experiment = parse_experiment(&text, |robot| (opts.resolve_robot)(robot, &set.base))
            .map_err(|err| bad("experiment.toml", err.to_string()))?;
        // The report is labelled from the set's experiment: results of another text (the set's
        // file edited since, another robot, say) or a stored copy edited after the run would be
        // drawn under the wrong labels.
        if fingerprint(&text) != manifest.experiment_hash {
            return Err(bad(
                "experiment.toml",
                "is not the text the results were computed from (run.json's fingerprint differs): \
                 it was changed after the run"
                    .into(),
            ));
        }
        if fingerprint(&e.text) != manifest.experiment_hash {
            return Err(bad(
                "run.json",
                format!(
                    "holds results of another text of experiment {name} than {}: the file \
                     changed since they were computed; run the set without --from",
                    e.file
                ),
            ));
        }
        super::maps::check_slices(&experiment).map_err(|reason| bad("experiment.toml", reason))?;
        if experiment.name != *name || manifest.experiment != *name {
            return Err(bad(
                "run.json",
                format!(
                    "holds experiment {:?}, expected {name:?}",
                    manifest.experiment
                ),
            ));
        }
        let mut needed: Vec<PathBuf> = manifest
            .sweeps
            .iter()
            .flat_map(|s| s.files.iter().cloned())
            .collect();
        needed.extend(manifest.paths_file.clone());
        for f in &needed {
            if !dir.join(f).is_file() {
                return Err(bad(
                    &f.display().to_string(),
                    "listed in run.json but missing".into(),
                ));
            }
        }
        out.push(Source::Stored {
            file: shown(&dir, "experiment.toml"),
            dir,
            experiment: Box::new(experiment),
            manifest: Box::new(manifest),
        });
    }
    Ok(out)
}

/// Runs or copies one experiment's results into `<staging>/data/<name>/` and describes the files.
pub(crate) fn obtain(
    writer: &mut ReportWriter,
    source: Source,
    opts: &BuildOptions,
) -> Result<ExperimentData> {
    let name = source.name().to_string();
    let rel = format!("data/{name}");
    let dir = writer.dir().join("data").join(&name);
    let (file, experiment, manifest) = match source {
        Source::Run(e) => {
            let options = SweepOptions {
                threads: opts.threads,
                ..SweepOptions::default()
            };
            let out = urkin_analysis::run_experiment(&e.experiment, &e.text, &dir, &options)
                .map_err(|err| stage_err(format!("experiment {name} ({})", e.file), err))?;
            (e.file.clone(), e.experiment.clone(), out.manifest)
        }
        Source::Stored {
            dir: from,
            file,
            experiment,
            manifest,
        } => {
            fs::create_dir_all(&dir).map_err(|e| ReportError::io(&dir, e))?;
            for entry in fs::read_dir(&from).map_err(|e| ReportError::io(&from, e))? {
                let entry = entry.map_err(|e| ReportError::io(&from, e))?;
                let fname = entry.file_name().to_string_lossy().into_owned();
                let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
                if is_file && !fname.starts_with('.') && !fname.contains(".tmp") {
                    fs::copy(entry.path(), dir.join(&fname))
                        .map_err(|e| ReportError::io(entry.path(), e))?;
                }
            }
            (file, *experiment, *manifest)
        }
    };
    let provenance = Provenance {
        experiment: name.clone(),
        robots: vec![manifest.robot.clone()],
        seed: experiment_seed(&experiment),
        urkin_version: manifest.urkin_version.clone(),
    };
    let mut files: Vec<String> = fs::read_dir(&dir)
        .map_err(|e| ReportError::io(&dir, e))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().map(|t| t.is_file()).unwrap_or(false))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    for f in &files {
        let what = if f.ends_with(".parquet") && f != urkin_analysis::run::PATHS_FILE {
            let stem = f.trim_end_matches(".parquet");
            match stem.split_once(".part-") {
                Some((sweep, part)) => {
                    format!(
                        "per-sample results of sweep {sweep}, part {}",
                        part.replace("-of-", " of ")
                    )
                }
                None => format!("per-sample results of sweep {stem}"),
            }
        } else if f == urkin_analysis::run::PATHS_FILE {
            "random-path statistics per strategy".to_string()
        } else if f.starts_with("run") {
            "run manifest (counts, summaries)".to_string()
        } else if f == "experiment.toml" {
            "the experiment file as run".to_string()
        } else {
            "summary tables".to_string()
        };
        writer.describe(
            format!("{rel}/{f}"),
            format!("experiment {name}: {what}"),
            Some(provenance.clone()),
        );
    }
    Ok(ExperimentData {
        file,
        experiment,
        manifest,
        dir,
        rel,
        files,
        provenance,
    })
}

/// Reads `columns` of a sweep's rows, from its one file or all its parts in order; returns the
/// frame and the path that names it in errors (the first file).
pub(crate) fn read_sweep(
    dir: &Path,
    record: &urkin_analysis::SweepRecord,
    columns: &[String],
) -> Result<(DataFrame, PathBuf)> {
    let first = record
        .files
        .first()
        .ok_or_else(|| stage_err(format!("sweep {}", record.sweep), "run.json lists no files"))?;
    let path = dir.join(first);
    let mut frame = read_parquet(&path, columns)?;
    for part in &record.files[1..] {
        let part = dir.join(part);
        frame
            .vstack_mut(&read_parquet(&part, columns)?)
            .map_err(|e| stage_err(format!("reading {}", part.display()), e))?;
    }
    // A tampered run.json could give an inverted range: an error, not an underflow.
    let expected = record.range.1.checked_sub(record.range.0).ok_or_else(|| {
        stage_err(
            format!("sweep {}", record.sweep),
            format!(
                "run.json gives the sample range {}..{}, which is inverted",
                record.range.0, record.range.1
            ),
        )
    })?;
    if frame.height() as u64 != expected {
        return Err(stage_err(
            format!(
                "sweep {} ({} file(s) from {})",
                record.sweep,
                record.files.len(),
                path.display()
            ),
            format!("holds {} rows, run.json counts {expected}", frame.height()),
        ));
    }
    frame.rechunk_mut();
    Ok((frame, path))
}

/// Reads `columns` of a Parquet file.
pub(crate) fn read_parquet(path: &Path, columns: &[String]) -> Result<DataFrame> {
    let file = fs::File::open(path).map_err(|e| ReportError::io(path, e))?;
    ParquetReader::new(file)
        .with_columns(Some(columns.to_vec()))
        .finish()
        .map_err(|e| stage_err(format!("reading {}", path.display()), e))
}

/// A typed view of a frame's columns, with errors naming the file and column.
pub(crate) struct Frame<'a> {
    pub frame: &'a DataFrame,
    pub file: &'a Path,
}

impl Frame<'_> {
    fn col(&self, name: &str) -> Result<&Column> {
        self.frame
            .column(name)
            .map_err(|e| stage_err(format!("{}: column {name}", self.file.display()), e))
    }

    fn err(&self, name: &str, e: PolarsError) -> ReportError {
        stage_err(format!("{}: column {name}", self.file.display()), e)
    }

    /// A Float64 column.
    pub(crate) fn f64(&self, name: &str) -> Result<Vec<Option<f64>>> {
        Ok(self
            .col(name)?
            .f64()
            .map_err(|e| self.err(name, e))?
            .iter()
            .collect())
    }

    /// A UInt32 column.
    pub(crate) fn u32(&self, name: &str) -> Result<Vec<Option<u32>>> {
        Ok(self
            .col(name)?
            .u32()
            .map_err(|e| self.err(name, e))?
            .iter()
            .collect())
    }

    /// A UInt32 column whose values must all be at most `max` (`what` says what the values
    /// are, for the error): stored results are checked before they are used as indices, so a
    /// tampered or corrupt file gives an error naming the file, column, row and value instead
    /// of a panic or a wrong table.
    pub(crate) fn u32_at_most(&self, name: &str, max: u32, what: &str) -> Result<Vec<Option<u32>>> {
        let v = self.u32(name)?;
        if let Some((row, bad)) = v
            .iter()
            .enumerate()
            .find_map(|(r, x)| x.filter(|&x| x > max).map(|x| (r, x)))
        {
            return Err(self.bad_value(name, row, bad, &format!("{what} (0 to {max})")));
        }
        Ok(v)
    }

    /// An IK slot column: every value must be a slot index (below
    /// [`urkin_kinematics::SLOT_COUNT`]); null = no solution.
    pub(crate) fn slot(&self, name: &str) -> Result<Vec<Option<u32>>> {
        self.u32_at_most(name, SLOT_COUNT as u32 - 1, "is not an IK slot")
    }

    /// The error for a stored value that is out of range.
    pub(crate) fn bad_value(
        &self,
        name: &str,
        row: usize,
        value: impl std::fmt::Display,
        expected: &str,
    ) -> ReportError {
        ReportError::Input {
            file: self.file.display().to_string(),
            reason: format!(
                "column {name}, row {row}: value {value} {expected}; the stored results are \
                 corrupt or were changed, run the experiment again"
            ),
        }
    }

    /// A UInt64 column.
    pub(crate) fn u64(&self, name: &str) -> Result<Vec<Option<u64>>> {
        Ok(self
            .col(name)?
            .u64()
            .map_err(|e| self.err(name, e))?
            .iter()
            .collect())
    }

    /// A Boolean column (nulls are false).
    pub(crate) fn bool(&self, name: &str) -> Result<Vec<bool>> {
        Ok(self
            .col(name)?
            .bool()
            .map_err(|e| self.err(name, e))?
            .iter()
            .map(|v| v.unwrap_or(false))
            .collect())
    }

    /// A String column (nulls are empty).
    pub(crate) fn str(&self, name: &str) -> Result<Vec<String>> {
        Ok(self
            .col(name)?
            .str()
            .map_err(|e| self.err(name, e))?
            .iter()
            .map(|v| v.unwrap_or("").to_string())
            .collect())
    }
}

/// `[a, b, c, ...]` with `decimals` decimals.
pub(crate) fn fmt_q(q: &[f64], decimals: usize) -> String {
    let parts: Vec<String> = q.iter().map(|v| format!("{v:.decimals$}")).collect();
    format!("[{}]", parts.join(", "))
}
