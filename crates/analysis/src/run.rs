//! Running a whole experiment into an output directory, and the run manifest that describes it.
//!
//! Files written (each atomically) into the output directory, `S` being empty for an unsharded
//! run and `.shard-K-of-N` for a shard:
//! - `<sweep>S.parquet`: one row per sample ([`crate::schema::sweep_columns`]); a sweep of more
//!   than [`crate::parts::DEFAULT_PART_ROWS`] samples as parts `<sweep>S.part-K-of-N.parquet`;
//! - `paths.parquet`: the random-path statistics (only by the unsharded run or shard 1);
//! - `summaryS.md`: the summary tables; `runS.json`: the [`RunManifest`] with every sweep's
//!   counts, which `merge` adds up; `experiment.toml`: the experiment text as run.
//!
//! No file holds a time stamp or a thread count, so the output is byte-identical whatever the
//! number of threads.

use std::path::{Path, PathBuf};

use polars::prelude::*;
use serde::{Deserialize, Serialize};
use urkin_atomic_files::StagedFile;
use urkin_kinematics::Joints;

use crate::Experiment;
use crate::error::{AnalysisError, Result};
use crate::paths::{SummaryTable, path_statistics, path_stats_frame, path_summary};
use crate::summary::sweep_tables;
use crate::sweep::{Shard, SweepContext, SweepOptions, SweepRecord, stage_sweep};

/// The version written into manifests.
pub const URKIN_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Name of the random-path statistics file.
pub const PATHS_FILE: &str = "paths.parquet";

/// What a run wrote and counted (`run.json`, or `run.shard-K-of-N.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunManifest {
    /// Experiment name.
    pub experiment: String,
    /// Fingerprint of the experiment text.
    pub experiment_hash: u64,
    /// Robot model name.
    pub robot: String,
    /// Solver profile.
    pub profile: String,
    /// Previous configuration of every selection (rad).
    pub previous: Joints,
    /// The shard this run computed.
    pub shard: Shard,
    /// urkin version.
    pub urkin_version: String,
    /// One record per sweep, in experiment order.
    pub sweeps: Vec<SweepRecord>,
    /// The path-statistics file, if this run wrote it.
    pub paths_file: Option<PathBuf>,
}

/// A finished run: its manifest and its summary tables.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The manifest (also written as `run*.json`).
    pub manifest: RunManifest,
    /// Summary tables (also written as `summary*.md`).
    pub tables: Vec<SummaryTable>,
    /// Every file written, relative to the output directory.
    pub files: Vec<PathBuf>,
}

/// Writes `bytes` to `dir/name` atomically.
pub fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    urkin_atomic_files::write_atomic_with(
        &dir.join(name),
        |p, e| AnalysisError::io(p, e),
        |f| {
            f.write_all(bytes)
                .map_err(|e| AnalysisError::io(dir.join(name), e))
        },
    )
}

/// Writes a data frame as a Parquet file `dir/name` atomically.
pub fn write_parquet(dir: &Path, name: &str, frame: &mut DataFrame) -> Result<()> {
    stage_parquet(dir, name, frame)?.commit(|p, e| AnalysisError::io(p, e))
}

/// [`write_parquet`] without the rename: the file stays staged until committed.
fn stage_parquet(dir: &Path, name: &str, frame: &mut DataFrame) -> Result<StagedFile> {
    urkin_atomic_files::stage_with(
        &dir.join(name),
        |p, e| AnalysisError::io(p, e),
        |f| {
            crate::parts::configured_writer(f)
                .finish(frame)
                .map(|_| ())
                .map_err(|e| AnalysisError::polars(format!("writing {name}"), e))
        },
    )
}

/// The Markdown of the summary tables.
pub fn tables_markdown(title: &str, tables: &[SummaryTable]) -> String {
    let mut out = format!("# {title}\n\n");
    for t in tables {
        out += &t.to_markdown();
        out.push('\n');
    }
    out
}

/// Runs every sweep of `experiment` (the shard of `options`) and, for the unsharded run or
/// shard 1, the path statistics; writes everything into `out_dir` (created if missing).
/// `text` is the experiment file as read, kept beside the results.
pub fn run_experiment(
    experiment: &Experiment,
    text: &str,
    out_dir: &Path,
    options: &SweepOptions,
) -> Result<RunOutput> {
    options.validate()?;
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(AnalysisError::Experiment(format!(
            "output directory {} is a file, not a directory",
            out_dir.display()
        )));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| AnalysisError::io(out_dir, e))?;
    let ctx = SweepContext {
        model: &experiment.model,
        settings: &experiment.settings,
        previous: &experiment.previous,
    };
    let suffix = options.shard.suffix();
    let mut files = Vec::new();
    let mut records = Vec::new();
    // Every sweep stays staged until all are complete: a failing sweep (or path statistics)
    // leaves the directory's earlier files, which run.json and summary.md count, as they were.
    let mut staged = Vec::new();
    for sweep in &experiment.sweeps {
        let (record, parts) = stage_sweep(&ctx, sweep, experiment.source_hash, out_dir, options)?;
        files.extend(record.files.iter().cloned());
        records.push(record);
        staged.push(parts);
    }
    let mut tables = record_tables(&records);
    let mut paths_file = None;
    let mut staged_paths = None;
    if let Some(spec) = &experiment.paths
        && options.shard.index == 1
    {
        let rows = options
            .pool()?
            .install(|| path_statistics(&experiment.model, spec))?;
        let mut frame = path_stats_frame(&rows)?;
        staged_paths = Some(stage_parquet(out_dir, PATHS_FILE, &mut frame)?);
        tables.extend(path_summary(&frame)?.tables);
        files.push(PATHS_FILE.into());
        paths_file = Some(PATHS_FILE.into());
    }
    for parts in staged {
        parts.commit()?;
    }
    if let Some(file) = staged_paths {
        file.commit(|p, e| AnalysisError::io(p, e))?;
    }
    let manifest = RunManifest {
        experiment: experiment.name.clone(),
        experiment_hash: experiment.source_hash,
        robot: experiment.model.name().to_string(),
        profile: experiment.profile.clone(),
        previous: experiment.previous,
        shard: options.shard,
        urkin_version: URKIN_VERSION.into(),
        sweeps: records,
        paths_file,
    };
    let out = finish_run(out_dir, &suffix, text, manifest, tables, files)?;
    remove_stale_sweep_files(out_dir, &suffix, &out.manifest.sweeps)?;
    // The run responsible for the path statistics (unsharded, or shard 1) and without them
    // leaves no earlier run's file beside its results; other shards leave it to shard 1.
    if out.manifest.paths_file.is_none() && options.shard.index == 1 {
        let stale = out_dir.join(PATHS_FILE);
        match std::fs::remove_file(&stale) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(AnalysisError::io(&stale, e));
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Removes the files of each sweep in `records` that this run did not write (the single file or
/// parts of an earlier run of another size), once the manifest naming the new files is written.
pub(crate) fn remove_stale_sweep_files(
    dir: &Path,
    suffix: &str,
    records: &[SweepRecord],
) -> Result<()> {
    for record in records {
        let keep: Vec<String> = record
            .files
            .iter()
            .map(|f| f.to_string_lossy().into_owned())
            .collect();
        crate::parts::remove_stale(dir, &format!("{}{suffix}", record.sweep), &keep)?;
    }
    Ok(())
}

/// The summary tables of the sweeps in `records`.
pub fn record_tables(records: &[SweepRecord]) -> Vec<SummaryTable> {
    sweep_tables(
        &records
            .iter()
            .map(|r| (r.sweep.clone(), r.summary.clone()))
            .collect::<Vec<_>>(),
    )
}

/// Writes the summary, manifest and experiment text of a run.
pub(crate) fn finish_run(
    out_dir: &Path,
    suffix: &str,
    text: &str,
    manifest: RunManifest,
    tables: Vec<SummaryTable>,
    mut files: Vec<PathBuf>,
) -> Result<RunOutput> {
    let title = if suffix.is_empty() {
        format!("Experiment {} on {}", manifest.experiment, manifest.robot)
    } else {
        format!(
            "Experiment {} on {}, shard {} of {}",
            manifest.experiment, manifest.robot, manifest.shard.index, manifest.shard.count
        )
    };
    let summary_name = format!("summary{suffix}.md");
    write_file(
        out_dir,
        &summary_name,
        tables_markdown(&title, &tables).as_bytes(),
    )?;
    files.push(summary_name.into());
    write_file(out_dir, "experiment.toml", text.as_bytes())?;
    files.push("experiment.toml".into());
    let run_name = format!("run{suffix}.json");
    let json = serde_json::to_string_pretty(&manifest)
        .map_err(|e| AnalysisError::Experiment(format!("serialising the manifest: {e}")))?;
    write_file(out_dir, &run_name, json.as_bytes())?;
    files.push(run_name.into());
    Ok(RunOutput {
        manifest,
        tables,
        files,
    })
}
