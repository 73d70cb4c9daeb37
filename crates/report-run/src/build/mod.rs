//! Building a whole report from a [`ReportSet`]: run (or read) every experiment, plan the example
//! trajectory, draw every plot, write the tables, and commit atomically.
//!
//! Layout of a report directory:
//! - `index.md`, `index.html`, `manifest.json` (every file with its provenance);
//! - one `<stem>.png` + `<stem>.svg` per figure;
//! - `data/<experiment>/`: what [`urkin_analysis::run_experiment`] wrote (Parquet per sweep,
//!   `paths.parquet`, `run.json`, `summary.md`, `experiment.toml`), so that
//!   `--from <report>/data` can rebuild the report without recomputing;
//! - `trajectory/<stem>.csv`, `.mcap`, `.script`: the example trajectory exported.
//!
//! Sections, one module each: [`paper`] (pose-by-pose tables of `joints` sweeps), [`maps`]
//! (singularity, solution-count and agreement maps of slice sweeps), [`agreement`] (agreement
//! rate against distance to singularity, summary tables), [`paths`] (random-path statistics per
//! strategy), [`trajectory`] (the example plan) and [`calibration`] (a calibrated arm against
//! its nominal preset, with maps of the nominal model's error over a joint slice).

pub mod agreement;
pub mod calibration;
pub mod data;
pub mod maps;
pub mod paper;
pub mod paths;
pub mod trajectory;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::set::{ReportSet, RobotResolver};
use urkin_report::document::Document;
use urkin_report::error::{ReportError, Result};
use urkin_report::output::{Manifest, Provenance, ReportWriter};

pub use data::ExperimentData;

/// How to build a report.
pub struct BuildOptions<'a> {
    /// The report directory to (re)place.
    pub out: PathBuf,
    /// Read the experiments' results from `<from>/<experiment name>/` instead of running them.
    pub from: Option<PathBuf>,
    /// Worker threads for the sweeps (`None`: one per core).
    pub threads: Option<usize>,
    /// Resolves `robot` entries of stored experiment files (with `--from`).
    pub resolve_robot: RobotResolver<'a>,
    /// The command line to print in the report (e.g. `urkin report`), if any.
    pub command: Option<String>,
}

/// Wall time of one stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageTime {
    /// What was done.
    pub stage: String,
    /// Seconds.
    pub seconds: f64,
}

/// A finished report.
#[derive(Debug, Clone, Serialize)]
pub struct BuildOutcome {
    /// The report directory.
    pub out: PathBuf,
    /// `<out>/index.html`.
    pub index_html: PathBuf,
    /// The manifest written.
    pub manifest: Manifest,
    /// Wall time per stage (the last one, writing the index files and swapping the report into
    /// place, is not in the report's own run-time table).
    pub stages: Vec<StageTime>,
    /// Total wall time (s).
    pub total_seconds: f64,
}

/// Stage timer.
pub(crate) struct Timer {
    last: Instant,
    stages: Vec<StageTime>,
}

impl Timer {
    fn new() -> Self {
        Self {
            last: Instant::now(),
            stages: Vec::new(),
        }
    }

    /// Ends the current stage.
    pub(crate) fn stage(&mut self, name: impl Into<String>) {
        let now = Instant::now();
        self.stages.push(StageTime {
            stage: name.into(),
            seconds: (now - self.last).as_secs_f64(),
        });
        self.last = now;
    }
}

/// What a section needs: the writer (to draw into and describe files), the document, the data.
pub(crate) struct Ctx<'a> {
    pub writer: &'a mut ReportWriter,
    pub doc: &'a mut Document,
    pub set: &'a ReportSet,
    pub timer: &'a mut Timer,
}

impl Ctx<'_> {
    /// The staging directory.
    pub(crate) fn dir(&self) -> PathBuf {
        self.writer.dir().to_path_buf()
    }
}

/// A stage error.
pub(crate) fn stage_err(stage: impl Into<String>, e: impl std::fmt::Display) -> ReportError {
    ReportError::Stage {
        stage: stage.into(),
        reason: e.to_string().replace('\n', " "),
    }
}

/// A table from an analysis summary table.
pub(crate) fn summary_table(
    doc: &mut Document,
    t: &urkin_analysis::paths::SummaryTable,
) -> Result<()> {
    doc.paragraph(format!("{}:", t.title.trim_end_matches(':')));
    doc.table(t.headers.clone(), t.rows.clone())?;
    Ok(())
}

/// File-name-safe text for plot stems.
pub(crate) fn stem_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Builds the report of `set` into `opts.out`, atomically: on any error the previous report (if
/// any) is left as it was and nothing else remains.
///
/// With `opts.from`, every experiment's results are read from `<from>/<name>/` (all of them are
/// checked before anything is written) and copied into the report's `data/`; nothing is
/// recomputed except the example trajectory, which is planned again (it takes milliseconds and
/// is deterministic).
pub fn build_report(set: &ReportSet, opts: &BuildOptions) -> Result<BuildOutcome> {
    let started = Instant::now();
    let mut timer = Timer::new();
    let sources = data::check_sources(set, opts)?;
    timer.stage("validate inputs");

    let mut robots: Vec<String> = Vec::new();
    for e in &set.experiments {
        let r = e.experiment.model.name().to_string();
        if !robots.contains(&r) {
            robots.push(r);
        }
    }
    if let Some(t) = &set.trajectory {
        let r = t.definition.model.name().to_string();
        if !robots.contains(&r) {
            robots.push(r);
        }
    }
    if let Some(c) = &set.calibration {
        for r in [c.model.name(), c.against.name()] {
            if !robots.iter().any(|known| known == r) {
                robots.push(r.to_string());
            }
        }
    }
    let provenance = Provenance {
        experiment: set.name.clone(),
        robots,
        seed: None,
        urkin_version: urkin_analysis::run::URKIN_VERSION.to_string(),
    };
    let mut writer = ReportWriter::create(&opts.out, provenance)?;
    let mut experiments = Vec::new();
    for source in sources {
        let name = source.name().to_string();
        let verb = source.verb();
        experiments.push(data::obtain(&mut writer, source, opts)?);
        timer.stage(format!("experiment {name}: {verb}"));
    }

    let mut doc = Document::new(set.title.clone());
    intro(&mut doc, set, opts, &experiments)?;
    let mut ctx = Ctx {
        writer: &mut writer,
        doc: &mut doc,
        set,
        timer: &mut timer,
    };
    paper::section(&mut ctx, &experiments)?;
    let slices = maps::read_all(&experiments)?;
    if !slices.is_empty() {
        ctx.timer.stage("read slice sweeps");
    }
    maps::section(&mut ctx, &slices)?;
    agreement::section(&mut ctx, &experiments, &slices)?;
    paths::section(&mut ctx, &experiments)?;
    if let Some(t) = &set.trajectory {
        trajectory::section(&mut ctx, t)?;
    }
    if let Some(c) = &set.calibration {
        calibration::section(&mut ctx, c)?;
    }
    data_section(&mut ctx, &experiments);
    let stages_so_far = timer.stages.clone();
    run_time_section(&mut doc, &stages_so_far, started)?;
    let manifest = writer.commit(&doc)?;
    timer.stage("write index.md, index.html, manifest.json and swap into place");
    Ok(BuildOutcome {
        index_html: opts.out.join("index.html"),
        out: opts.out.clone(),
        manifest,
        stages: timer.stages,
        total_seconds: started.elapsed().as_secs_f64(),
    })
}

fn intro(
    doc: &mut Document,
    set: &ReportSet,
    opts: &BuildOptions,
    experiments: &[ExperimentData],
) -> Result<()> {
    if let Some(d) = &set.description {
        doc.paragraph(d.clone());
    }
    let how = match &opts.from {
        Some(dir) => format!(
            "Built from {} with the experiments' stored results from {} (not recomputed; the \
             example trajectory is planned again).",
            set.source,
            dir.display()
        ),
        None => format!(
            "Built from {}; every experiment was run for this report.",
            set.source
        ),
    };
    doc.paragraph(format!(
        "{how} urkin {}. Units: metres, radians, seconds; margins are the dimensionless \
         singularity margins of urkin-kinematics (0 = singular); det J in m^3 unless stated.",
        urkin_analysis::run::URKIN_VERSION
    ));
    if let Some(c) = &opts.command {
        doc.preformatted(c.clone());
    }
    if !experiments.is_empty() {
        doc.heading(2, "Experiments");
        let rows = experiments
            .iter()
            .map(|e| {
                let m = &e.manifest;
                vec![
                    m.experiment.clone(),
                    e.file.clone(),
                    m.robot.clone(),
                    m.profile.clone(),
                    data::fmt_q(&m.previous, 4),
                    m.sweeps
                        .iter()
                        .map(|s| format!("{} ({} samples)", s.sweep, s.total_samples))
                        .collect::<Vec<_>>()
                        .join(", "),
                    match &e.experiment.paths {
                        Some(p) => format!("{} paths x {} strategies", p.count, {
                            p.selected_strategies().map(|s| s.len()).unwrap_or(0)
                        }),
                        None => "-".into(),
                    },
                ]
            })
            .collect::<Vec<_>>();
        doc.table(
            [
                "experiment",
                "file",
                "robot",
                "profile",
                "q_prev (rad)",
                "sweeps",
                "random paths",
            ],
            rows,
        )?;
    }
    Ok(())
}

fn data_section(ctx: &mut Ctx, experiments: &[ExperimentData]) {
    if experiments.is_empty() {
        return;
    }
    ctx.doc.heading(2, "Data files");
    ctx.doc.paragraph(
        "Every experiment's results as urkin-analysis wrote them (per-sample Parquet with the \
         columns of urkin_analysis::sample::sweep_columns, the path statistics, the run \
         manifest and the experiment text). `urkin report --from <this report>/data` rebuilds \
         the report from them without recomputing.",
    );
    for e in experiments {
        for f in &e.files {
            ctx.doc.link(
                format!("{}: {}", e.manifest.experiment, f),
                format!("{}/{f}", e.rel),
            );
        }
    }
}

fn run_time_section(doc: &mut Document, stages: &[StageTime], started: Instant) -> Result<()> {
    doc.heading(2, "Run time");
    doc.paragraph(
        "Wall time of each stage of this run (the only content that changes from run to run; \
         writing the index files and swapping the report into place come after this table).",
    );
    let mut rows: Vec<Vec<String>> = stages
        .iter()
        .map(|s| vec![s.stage.clone(), format!("{:.2}", s.seconds)])
        .collect();
    rows.push(vec![
        "total so far".into(),
        format!("{:.2}", started.elapsed().as_secs_f64()),
    ]);
    doc.table(["stage", "wall time (s)"], rows)?;
    Ok(())
}

/// `base` joined with `rel`, for messages.
pub(crate) fn shown(base: &Path, rel: &str) -> String {
    base.join(rel).display().to_string()
}
