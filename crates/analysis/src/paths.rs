//! Path statistics: seeded random LIN paths planned with each of the planner's strategies.
//!
//! An experiment ([`PathStatsSpec`]) asks for `count` random straight moves whose length and
//! orientation change lie in given ranges. Each path ([`random_path`]) starts at a random joint
//! vector away from every singularity and ends at a reachable pose; it is planned once per
//! strategy with jumps allowed, so that they are counted instead of refused
//! ([`path_statistics`]). The rows go into a data frame with a fixed schema
//! ([`path_stats_frame`], [`PathColumn`]), which can be written as Parquet
//! ([`crate::run::write_parquet`], atomically) and summarised per strategy ([`path_summary`]) into Markdown
//! tables ([`SummaryTable`]).
//!
//! Every path depends only on `(seed, path id)`, so the output is identical for any number of
//! rayon threads and any evaluation order.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use polars::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use urkin_kinematics::pose_distance;
use urkin_kinematics::{Joints, Margins, RobotModel};
use urkin_planner::{PathDefinition, Segment, SegmentKind, plan};

use crate::columns::{bools, counts, floats, strings};
use crate::error::{AnalysisError, Result};
use crate::schema::PathColumn;

pub use urkin_formats::path_stats::{
    MAX_PATH_COUNT, MAX_PATH_LENGTH_M, PathStatsSpec, STRATEGY_ORDER,
};

/// Every start joint vector has all three singularity margins above this
/// (see `urkin_kinematics::singularity`).
pub const MIN_START_MARGIN: f64 = 0.05;

/// How many start/end pairs [`random_path`] draws for one path before giving up.
pub const MAX_DRAWS: usize = 10_000;

fn experiment(message: String) -> AnalysisError {
    AnalysisError::Experiment(message)
}

/// One path planned with one strategy.
///
/// Where the planner refused the path (`planned == false`), the plan figures are NaN, the counts
/// 0 and `min_margin_family` empty; the path's own geometry (start, end, length, rotation) is
/// always filled in.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PathStatRow {
    /// Path id, `0..count`.
    pub path: u32,
    /// Strategy name: `alg1`, `alg2` or `optimal`.
    pub strategy: &'static str,
    /// Whether the planner produced a plan.
    pub planned: bool,
    /// Why the planner refused, if it did.
    pub error: Option<String>,
    /// Jumps that finer sampling could not resolve.
    pub jumps: u32,
    /// Changes of IK slot between consecutive path samples (continuous ones included).
    pub branch_changes: u32,
    /// Largest single-joint change between consecutive path samples (rad). A jump is played as
    /// a joint move cut into steps of at most the angular sampling step, so this does not show
    /// jumps; see `largest_jump_rad`.
    pub largest_joint_step_rad: f64,
    /// Largest joint change across a jump (rad), 0 without jumps.
    pub largest_jump_rad: f64,
    /// Total joint travel over the path samples, refinement included (rad, unit weights).
    pub travel_rad: f64,
    /// Total joint travel over the samples the strategy chose from, before refinement: the
    /// quantity `optimal` minimises (rad).
    pub selection_travel_rad: f64,
    /// Smallest singularity margin along the path.
    pub min_margin: f64,
    /// Its family: `wrist`, `elbow` or `shoulder`.
    pub min_margin_family: String,
    /// Duration of the time-optimal trajectory (s).
    pub duration_s: f64,
    /// Path samples after refinement.
    pub path_samples: u32,
    /// TCP translation from start to end (m).
    pub length_m: f64,
    /// TCP rotation from start to end (rad).
    pub rotation_rad: f64,
    /// Start joints (rad).
    pub start_q: Joints,
    /// Start TCP position (m).
    pub start_position_m: [f64; 3],
    /// End TCP position (m).
    pub end_position_m: [f64; 3],
}

/// The random number stream of one path: ChaCha8 keyed by the seed and the path id, so that the
/// path does not depend on which other paths are drawn or in what order.
fn path_rng(seed: u64, path_id: u32) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..12].copy_from_slice(&path_id.to_le_bytes());
    key[16..32].copy_from_slice(b"urkin/path-stats");
    ChaCha8Rng::from_seed(key)
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if lo < hi {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// A direction uniform on the unit sphere (rejection from the cube).
fn unit_vector(rng: &mut ChaCha8Rng) -> Unit<Vector3<f64>> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
        );
        let n2 = v.norm_squared();
        if n2 > 1e-6 && n2 <= 1.0 {
            return Unit::new_normalize(v);
        }
    }
}

fn reachable(model: &RobotModel, pose: &Isometry3<f64>) -> Result<bool> {
    Ok(model
        .inverse(pose, &urkin_kinematics::SolverSettings::DEFAULT)?
        .valid_count()
        > 0)
}

/// The random path `path_id` of an experiment: start joints, start pose (FK) and end pose.
///
/// Deterministic in `(spec.seed, path_id)`. The start joints are uniform inside the joint limits
/// intersected with `[-pi, pi)`, redrawn until every singularity margin exceeds
/// [`MIN_START_MARGIN`]. The end is the start translated by a uniform random direction times a
/// length uniform in `spec.length_m`, and rotated (in the world frame, about the TCP) about a
/// uniform random axis by an angle uniform in `spec.rotation_rad`. A draw whose start or end has
/// no valid IK solution is redrawn from the same stream, at most [`MAX_DRAWS`] times.
pub fn random_path(
    model: &RobotModel,
    spec: &PathStatsSpec,
    path_id: u32,
) -> Result<(Joints, Isometry3<f64>, Isometry3<f64>)> {
    spec.validate()?;
    let limits = model.limits();
    let mut bounds = [(0.0, 0.0); 6];
    for (j, bound) in bounds.iter_mut().enumerate() {
        let (lo, hi) = (limits.lower[j].max(-PI), limits.upper[j].min(PI));
        if lo >= hi {
            return Err(experiment(format!(
                "robot {}: joint {} limits [{}, {}] leave no room inside [-pi, pi] for random \
                 start joints",
                model.name(),
                j + 1,
                limits.lower[j],
                limits.upper[j]
            )));
        }
        *bound = (lo, hi);
    }
    let mut rng = path_rng(spec.seed, path_id);
    for _ in 0..MAX_DRAWS {
        let q: Joints = std::array::from_fn(|j| rng.random_range(bounds[j].0..bounds[j].1));
        if Margins::of(model, &q).nearest().1 <= MIN_START_MARGIN {
            continue;
        }
        let start = model.forward(&q)?;
        let direction = unit_vector(&mut rng);
        let length = uniform(&mut rng, spec.length_m);
        let axis = unit_vector(&mut rng);
        let angle = uniform(&mut rng, spec.rotation_rad);
        let end = Isometry3::from_parts(
            Translation3::from(start.translation.vector + direction.into_inner() * length),
            UnitQuaternion::from_axis_angle(&axis, angle) * start.rotation,
        );
        if reachable(model, &start)? && reachable(model, &end)? {
            return Ok((q, start, end));
        }
    }
    Err(experiment(format!(
        "path {path_id}: no reachable start and end found for robot {} in {MAX_DRAWS} draws \
         (length_m = {:?}, rotation_rad = {:?}); shorten length_m",
        model.name(),
        spec.length_m,
        spec.rotation_rad
    )))
}

/// Plans the LIN move from `start` (joints) to `end` with each of the experiment's strategies
/// (in [`STRATEGY_ORDER`]) and returns one row per strategy. A planner error is a row with
/// `planned == false` and the error text, not an error of this function.
pub fn plan_path(
    model: &RobotModel,
    spec: &PathStatsSpec,
    path_id: u32,
    start: &Joints,
    end: &Isometry3<f64>,
) -> Result<Vec<PathStatRow>> {
    let strategies = spec.selected_strategies()?;
    let start_pose = model.forward(start)?;
    let (length_m, rotation_rad) = pose_distance(&start_pose, end);
    let p0 = start_pose.translation.vector;
    let p1 = end.translation.vector;
    let def = PathDefinition {
        model: model.clone(),
        start: *start,
        segments: vec![Segment {
            kind: SegmentKind::Lin(*end),
            max_linear_speed: None,
            max_angular_speed: None,
        }],
    };
    let rows = strategies
        .into_iter()
        .map(|strategy| {
            let mut row = PathStatRow {
                path: path_id,
                strategy: strategy.name(),
                planned: false,
                error: None,
                jumps: 0,
                branch_changes: 0,
                largest_joint_step_rad: f64::NAN,
                largest_jump_rad: f64::NAN,
                travel_rad: f64::NAN,
                selection_travel_rad: f64::NAN,
                min_margin: f64::NAN,
                min_margin_family: String::new(),
                duration_s: f64::NAN,
                path_samples: 0,
                length_m,
                rotation_rad,
                start_q: *start,
                start_position_m: [p0.x, p0.y, p0.z],
                end_position_m: [p1.x, p1.y, p1.z],
            };
            match plan(&def, &spec.plan_settings(model, strategy)) {
                Ok(p) => {
                    let r = &p.report;
                    row.planned = true;
                    row.jumps = count(r.jumps.len());
                    row.branch_changes = count(r.branch_changes.len());
                    row.largest_joint_step_rad = r.largest_joint_step_rad;
                    row.largest_jump_rad = r.jumps.iter().map(|j| j.size_rad).fold(0.0, f64::max);
                    row.travel_rad = r.travel_rad;
                    row.selection_travel_rad = r.selection_travel_rad;
                    row.min_margin = r.minimum_margin.margin;
                    row.min_margin_family = r.minimum_margin.family.name().to_string();
                    row.duration_s = r.duration_s;
                    row.path_samples = count(r.path_samples);
                }
                Err(e) => row.error = Some(e.to_string()),
            }
            row
        })
        .collect();
    Ok(rows)
}

fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Draws and plans every path of the experiment, in parallel over paths (rayon), and returns
/// the rows sorted by path id, then strategy ([`STRATEGY_ORDER`]). The result is the same for
/// any number of threads.
///
/// Fails only on a bad experiment (see [`PathStatsSpec::validate`]) or when no reachable path
/// can be drawn ([`random_path`]); a path the planner refuses is a row with `planned == false`.
pub fn path_statistics(model: &RobotModel, spec: &PathStatsSpec) -> Result<Vec<PathStatRow>> {
    spec.validate()?;
    let count = u32::try_from(spec.count)
        .map_err(|_| experiment(format!("count = {} is too large", spec.count)))?;
    let per_path: Vec<Vec<PathStatRow>> = (0..count)
        .into_par_iter()
        .map(|id| {
            let (start, _, end) = random_path(model, spec, id)?;
            plan_path(model, spec, id, &start, &end)
        })
        .collect::<Result<_>>()?;
    Ok(per_path.into_iter().flatten().collect())
}

/// The rows as a data frame with the columns of [`PathColumn::all`], in that order.
pub fn path_stats_frame(rows: &[PathStatRow]) -> Result<DataFrame> {
    let f64s = |f: &dyn Fn(&PathStatRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let u32s = |f: fn(&PathStatRow) -> u32| rows.iter().map(f).collect::<Vec<u32>>();
    let columns: Vec<Column> = PathColumn::all()
        .into_iter()
        .map(|c| {
            use PathColumn::*;
            let name = c.name().into();
            match c {
                Path => Column::new(name, u32s(|r| r.path)),
                Strategy => Column::new(name, rows.iter().map(|r| r.strategy).collect::<Vec<_>>()),
                Planned => Column::new(name, rows.iter().map(|r| r.planned).collect::<Vec<_>>()),
                Error => Column::new(
                    name,
                    rows.iter()
                        .map(|r| r.error.as_deref())
                        .collect::<Vec<Option<&str>>>(),
                ),
                Jumps => Column::new(name, u32s(|r| r.jumps)),
                BranchChanges => Column::new(name, u32s(|r| r.branch_changes)),
                LargestJointStep => Column::new(name, f64s(&|r| r.largest_joint_step_rad)),
                LargestJump => Column::new(name, f64s(&|r| r.largest_jump_rad)),
                Travel => Column::new(name, f64s(&|r| r.travel_rad)),
                SelectionTravel => Column::new(name, f64s(&|r| r.selection_travel_rad)),
                MinMargin => Column::new(name, f64s(&|r| r.min_margin)),
                MinMarginFamily => Column::new(
                    name,
                    rows.iter()
                        .map(|r| r.min_margin_family.as_str())
                        .collect::<Vec<&str>>(),
                ),
                Duration => Column::new(name, f64s(&|r| r.duration_s)),
                PathSamples => Column::new(name, u32s(|r| r.path_samples)),
                Length => Column::new(name, f64s(&|r| r.length_m)),
                Rotation => Column::new(name, f64s(&|r| r.rotation_rad)),
                StartJoint(j) => Column::new(name, f64s(&|r| r.start_q[j])),
                StartPosition(k) => Column::new(name, f64s(&|r| r.start_position_m[k])),
                EndPosition(k) => Column::new(name, f64s(&|r| r.end_position_m[k])),
            }
        })
        .collect();
    DataFrame::new(rows.len(), columns)
        .map_err(|e| AnalysisError::polars("building the path statistics frame", e))
}

/// A small table for Markdown output: a title, column headers and rows of cells.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SummaryTable {
    /// One line printed above the table.
    pub title: String,
    /// Column headers.
    pub headers: Vec<String>,
    /// Rows, each with one cell per header.
    pub rows: Vec<Vec<String>>,
}

fn markdown_cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

impl SummaryTable {
    /// The title, a blank line and a GitHub-style Markdown table, ending with a newline.
    pub fn to_markdown(&self) -> String {
        let line = |cells: &[String]| {
            let cells: Vec<String> = cells.iter().map(|c| markdown_cell(c)).collect();
            format!("| {} |\n", cells.join(" | "))
        };
        let mut out = format!("{}\n\n", self.title);
        out.push_str(&line(&self.headers));
        out.push_str(&format!("|{}\n", "---|".repeat(self.headers.len())));
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out
    }
}

/// Per-strategy figures of a path statistics frame (planned rows only, except `paths`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StrategySummary {
    /// Strategy name.
    pub strategy: String,
    /// Rows of this strategy (paths attempted).
    pub paths: u32,
    /// Paths planned.
    pub planned: u32,
    /// Planned paths with at least one jump.
    pub paths_with_jumps: u32,
    /// Jumps over all planned paths.
    pub total_jumps: u64,
    /// Largest joint change across a jump over all planned paths (rad; 0 without jumps).
    pub max_jump_rad: Option<f64>,
    /// Mean of the largest joint step (rad); `None` when nothing was planned.
    pub mean_largest_step_rad: Option<f64>,
    /// Largest joint step over all planned paths (rad).
    pub max_largest_step_rad: Option<f64>,
    /// Mean joint travel (rad).
    pub mean_travel_rad: Option<f64>,
    /// Median joint travel (rad).
    pub median_travel_rad: Option<f64>,
    /// Mean number of branch changes per path.
    pub mean_branch_changes: Option<f64>,
    /// Smallest singularity margin over all planned paths.
    pub min_margin: Option<f64>,
    /// Mean duration (s).
    pub mean_duration_s: Option<f64>,
}

/// The summary of a path statistics frame: figures per strategy and the tables printed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PathSummary {
    /// One entry per strategy, in the order they first appear in the frame.
    pub strategies: Vec<StrategySummary>,
    /// "Jumps and branch changes per strategy" and "Joint travel and duration per strategy".
    pub tables: Vec<SummaryTable>,
}

impl PathSummary {
    /// Every table as Markdown, separated by blank lines.
    pub fn to_markdown(&self) -> String {
        self.tables
            .iter()
            .map(SummaryTable::to_markdown)
            .collect::<Vec<_>>()
            .join("\n")
    }
}

fn cell(value: Option<f64>, decimals: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:.decimals$}"),
        Some(v) => v.to_string(),
        None => "-".into(),
    }
}

/// Summarises a frame from [`path_stats_frame`] per strategy with polars: paths planned, paths
/// with at least one jump, total jumps, the largest jump, mean and largest of the largest joint step, mean and
/// median travel, mean branch changes, the smallest margin and the mean duration. Rows that
/// were not planned count only towards `paths`.
pub fn path_summary(frame: &DataFrame) -> Result<PathSummary> {
    let strategy = strings(frame, &PathColumn::Strategy.name())?;
    let planned = bools(frame, &PathColumn::Planned.name())?;
    let mut names: Vec<String> = Vec::new();
    for name in strategy.iter().flatten() {
        if !names.iter().any(|n| n == name) {
            names.push(name.to_string());
        }
    }
    let mut strategies = Vec::with_capacity(names.len());
    for name in names {
        let of_strategy = strategy.equal(name.as_str());
        let paths = of_strategy.sum().unwrap_or(0);
        let mask = &of_strategy & planned;
        let sub = frame
            .filter(&mask)
            .map_err(|e| AnalysisError::polars(format!("path summary: filtering {name}"), e))?;
        let jumps = counts(&sub, &PathColumn::Jumps.name())?;
        let step = floats(&sub, &PathColumn::LargestJointStep.name())?;
        let jump_size = floats(&sub, &PathColumn::LargestJump.name())?;
        let travel = floats(&sub, &PathColumn::Travel.name())?;
        let branch = counts(&sub, &PathColumn::BranchChanges.name())?;
        let margin = floats(&sub, &PathColumn::MinMargin.name())?;
        let duration = floats(&sub, &PathColumn::Duration.name())?;
        strategies.push(StrategySummary {
            paths: paths as u32,
            planned: sub.height() as u32,
            paths_with_jumps: jumps.gt(0u32).sum().unwrap_or(0) as u32,
            total_jumps: jumps
                .cast(&DataType::UInt64)
                .map_err(|e| AnalysisError::polars("path summary: column jumps", e))?
                .u64()
                .map_err(|e| AnalysisError::polars("path summary: column jumps", e))?
                .sum()
                .unwrap_or(0),
            max_jump_rad: jump_size.max(),
            mean_largest_step_rad: step.mean(),
            max_largest_step_rad: step.max(),
            mean_travel_rad: travel.mean(),
            median_travel_rad: travel.median(),
            mean_branch_changes: branch.mean(),
            min_margin: margin.min(),
            mean_duration_s: duration.mean(),
            strategy: name,
        });
    }
    let jumps_table = SummaryTable {
        title: "Jumps and branch changes per strategy".into(),
        headers: [
            "strategy",
            "paths",
            "planned",
            "paths with jumps",
            "jumps",
            "largest jump (rad)",
            "mean branch changes",
            "min margin",
        ]
        .map(String::from)
        .to_vec(),
        rows: strategies
            .iter()
            .map(|s| {
                vec![
                    s.strategy.clone(),
                    s.paths.to_string(),
                    s.planned.to_string(),
                    s.paths_with_jumps.to_string(),
                    s.total_jumps.to_string(),
                    cell(s.max_jump_rad, 4),
                    cell(s.mean_branch_changes, 2),
                    cell(s.min_margin, 4),
                ]
            })
            .collect(),
    };
    let travel_table = SummaryTable {
        title: "Joint travel and duration per strategy (planned paths)".into(),
        headers: [
            "strategy",
            "planned",
            "mean largest step (rad)",
            "max largest step (rad)",
            "mean travel (rad)",
            "median travel (rad)",
            "mean duration (s)",
        ]
        .map(String::from)
        .to_vec(),
        rows: strategies
            .iter()
            .map(|s| {
                vec![
                    s.strategy.clone(),
                    s.planned.to_string(),
                    cell(s.mean_largest_step_rad, 4),
                    cell(s.max_largest_step_rad, 4),
                    cell(s.mean_travel_rad, 4),
                    cell(s.median_travel_rad, 4),
                    cell(s.mean_duration_s, 3),
                ]
            })
            .collect(),
    };
    Ok(PathSummary {
        strategies,
        tables: vec![jumps_table, travel_table],
    })
}
