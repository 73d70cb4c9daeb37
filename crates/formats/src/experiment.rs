//! Experiment files: which robot, which samples, which previous configuration. The definition
//! types are plain data; `urkin-analysis` runs them.
//!
//! ```toml
//! name = "ur5e-cell"                  # names the output files
//! robot = "ur5e"                      # a preset, or a model file (relative to this file)
//! profile = "default"                 # solver thresholds and angle policy: default | paper
//! previous = "ur-home"                # q_prev for the selection: [6 angles], "zeros" or "ur-home"
//!
//! [tool]                              # optional flange -> TCP (as in path files)
//! translation = [0.0, 0.0, 0.1]
//!
//! [[sweep]]                           # one or more; each writes <name>.parquet
//! name = "floor"
//! region = { type = "slice", origin = [0.0, 0.0, 0.1], u_axis = [1.0, 0.0, 0.0],
//!            v_axis = [0.0, 1.0, 0.0], u_range = [-1.0, 1.0], v_range = [-1.0, 1.0],
//!            resolution = 0.02 }
//! orientations = { type = "fixed", rotation_vector = [0.0, 3.14159, 0.0] }
//!
//! [[sweep]]
//! name = "random-joints"
//! region = { type = "joint-random", count = 100000, seed = 7 }
//!
//! [paths]                             # optional: random LIN paths per strategy
//! count = 100
//! seed = 1
//! length_m = [0.1, 0.4]
//! rotation_rad = [0.0, 0.5]
//! ```
//!
//! Region types: `box` (`min`, `max`, `resolution`), `slice` (as above: points
//! `origin + u u_axis + v v_axis` for `u`, `v` on the ranges in steps of `resolution`; the axes
//! are normalised and must be orthogonal), `joint-grid` (`lower`, `upper`, `counts` per joint),
//! `joint-random` (`count`, `seed`, optional `lower`/`upper`, default the joint limits clipped to
//! one turn) and `joints` (`list = [[...], ...]`, or `preset = "paper-table2"`). Cartesian regions
//! take `orientations`: `fixed` (`rotation_vector` or `quaternion` `[w, x, y, z]`), `list`
//! (`rotation_vectors = [[...], ...]`) or `random` (`count` uniform samples of SO(3), `seed`).
//! Joint regions have no orientations: their poses are the FK of the joint vectors.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{UnitQuaternion, Vector3};
use serde::Deserialize;
use thiserror::Error;
use urkin_kinematics::PAPER_TABLE2;
use urkin_kinematics::{Joints, KinematicsError, RobotModel, SolverSettings};
use urkin_kinematics::{pose_from_quaternion, pose_from_rotation_vector};

use crate::frame::{FrameTable, tool_frame};
use crate::numbers::{NumbersError, finite_array};
use crate::path_stats::PathStatsSpec;
use crate::region::{CartesianGrid, Orientations, Region};
use crate::toml_text::one_line;

/// Why an experiment file is refused. Each message names the field at fault.
#[derive(Debug, Clone, Error)]
pub enum ExperimentError {
    /// A field the format refuses (unknown robot, impossible region, bad value...).
    #[error("experiment: {0}")]
    Invalid(String),
    /// The kinematics core refused a value.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

type Result<T> = std::result::Result<T, ExperimentError>;

/// Most samples one sweep may define (before sharding).
pub const MAX_SAMPLES: u64 = 100_000_000_000;

/// A parsed, validated experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// Its name (file names and reports).
    pub name: String,
    /// The robot, with the experiment's tool applied.
    pub model: RobotModel,
    /// The `robot` entry as written (a preset name or a file).
    pub robot_source: String,
    /// `default` or `paper`.
    pub profile: String,
    /// Solver settings of that profile.
    pub settings: SolverSettings,
    /// The previous configuration every selection starts from (rad).
    pub previous: Joints,
    /// The sweeps, in file order.
    pub sweeps: Vec<SweepSpec>,
    /// Random-path statistics, if asked for.
    pub paths: Option<PathStatsSpec>,
    /// FNV-1a hash of the file text: shards of one sweep must come from the same file.
    pub source_hash: u64,
}

/// One sweep: a named region (with orientations for Cartesian regions).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// File-name-safe name.
    pub name: String,
    /// What is sampled.
    pub region: Region,
}

impl SweepSpec {
    /// Number of samples.
    pub fn len(&self) -> u64 {
        self.region.len()
    }

    /// Whether the sweep has no samples (never true for a validated experiment).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    name: String,
    robot: String,
    #[serde(default = "default_profile")]
    profile: String,
    previous: Option<PreviousSpec>,
    tool: Option<FrameTable>,
    #[serde(default)]
    sweep: Vec<SweepFile>,
    paths: Option<PathStatsSpec>,
}

fn default_profile() -> String {
    "default".into()
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum PreviousSpec {
    Named(String),
    Joints(Vec<f64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: String,
    region: RegionFile,
    orientations: Option<OrientationFile>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
enum RegionFile {
    Box {
        min: Vec<f64>,
        max: Vec<f64>,
        resolution: f64,
    },
    Slice {
        origin: Vec<f64>,
        u_axis: Vec<f64>,
        v_axis: Vec<f64>,
        u_range: Vec<f64>,
        v_range: Vec<f64>,
        resolution: f64,
    },
    JointGrid {
        lower: Vec<f64>,
        upper: Vec<f64>,
        counts: Vec<u64>,
    },
    JointRandom {
        count: u64,
        seed: u64,
        lower: Option<Vec<f64>>,
        upper: Option<Vec<f64>>,
    },
    Joints {
        list: Option<Vec<Vec<f64>>>,
        preset: Option<String>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
enum OrientationFile {
    Fixed {
        rotation_vector: Option<Vec<f64>>,
        quaternion: Option<Vec<f64>>,
    },
    List {
        rotation_vectors: Vec<Vec<f64>>,
    },
    Random {
        count: u32,
        seed: u64,
    },
}

/// The UR "home" configuration of the teach pendant's zero convention.
pub const UR_HOME: Joints = [0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0];

fn bad(message: impl Into<String>) -> ExperimentError {
    ExperimentError::Invalid(message.into())
}

fn fixed<const N: usize>(what: &str, values: &[f64]) -> Result<[f64; N]> {
    finite_array::<N>(values).map_err(|e| {
        bad(match e {
            NumbersError::Length { found } => format!("{what} needs {N} numbers, got {found}"),
            NumbersError::NotFinite { index, value } => {
                format!("{what}[{index}] = {value} is not finite")
            }
        })
    })
}

fn range(what: &str, values: &[f64]) -> Result<[f64; 2]> {
    let r = fixed::<2>(what, values)?;
    if r[0] > r[1] {
        return Err(bad(format!(
            "{what} = [{}, {}]: the lower end is above the upper",
            r[0], r[1]
        )));
    }
    Ok(r)
}

fn positive(what: &str, v: f64) -> Result<f64> {
    crate::numbers::positive(what, v).map_err(bad)
}

/// 64-bit FNV-1a: a stable fingerprint of the experiment text (not a security hash).
pub fn fingerprint(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn valid_name(what: &str, name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 80
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.')
        && !name.starts_with('.');
    if !ok {
        return Err(bad(format!(
            "{what} {name:?} must be 1-80 characters of letters, digits, '-', '_' or '.', \
             not starting with '.'"
        )));
    }
    // These mark shard and part files, so a name holding them could pass for another's file.
    if name.contains(".part-") || name.contains(".shard-") {
        return Err(bad(format!(
            "{what} {name:?} must not contain \".part-\" or \".shard-\" (used in file names of \
             parts and shards)"
        )));
    }
    Ok(())
}

fn previous(spec: &Option<PreviousSpec>) -> Result<Joints> {
    match spec {
        None => Ok([0.0; 6]),
        Some(PreviousSpec::Named(n)) => match n.as_str() {
            "zeros" => Ok([0.0; 6]),
            "ur-home" => Ok(UR_HOME),
            other => Err(bad(format!(
                "previous = {other:?}: give six angles or \"zeros\" / \"ur-home\""
            ))),
        },
        Some(PreviousSpec::Joints(q)) => {
            let q = fixed::<6>("previous", q)?;
            match q
                .iter()
                .position(|v| v.abs() > urkin_kinematics::MAX_JOINT_ANGLE)
            {
                Some(i) => Err(bad(format!(
                    "previous[{i}] = {:e} rad is beyond +-{:.6} rad, the widest joint range",
                    q[i],
                    urkin_kinematics::MAX_JOINT_ANGLE
                ))),
                None => Ok(q),
            }
        }
    }
}

fn orientations(sweep: &str, spec: &Option<OrientationFile>) -> Result<Orientations> {
    let what = |f: &str| format!("sweep {sweep:?}: orientations.{f}");
    let rotation = |f: &str, r: &[f64]| -> Result<UnitQuaternion<f64>> {
        let r = fixed::<3>(&what(f), r)?;
        Ok(pose_from_rotation_vector(&[0.0, 0.0, 0.0, r[0], r[1], r[2]])?.rotation)
    };
    match spec {
        None => Err(bad(format!(
            "sweep {sweep:?}: a Cartesian region needs `orientations` (fixed, list or random)"
        ))),
        Some(OrientationFile::Fixed {
            rotation_vector,
            quaternion,
        }) => match (rotation_vector, quaternion) {
            (Some(r), None) => Ok(Orientations::List(vec![rotation("rotation_vector", r)?])),
            (None, Some(q)) => {
                let q = fixed::<4>(&what("quaternion"), q)?;
                let pose = pose_from_quaternion(&[0.0; 3], &q)
                    .map_err(|e| bad(format!("{}: {e}", what("quaternion"))))?;
                Ok(Orientations::List(vec![pose.rotation]))
            }
            _ => Err(bad(format!(
                "sweep {sweep:?}: a fixed orientation needs rotation_vector or quaternion \
                 (exactly one)"
            ))),
        },
        Some(OrientationFile::List { rotation_vectors }) => {
            if rotation_vectors.is_empty() || rotation_vectors.len() > 1_000_000 {
                return Err(bad(format!(
                    "{} must hold 1 to 1,000,000 entries",
                    what("rotation_vectors")
                )));
            }
            rotation_vectors
                .iter()
                .enumerate()
                .map(|(i, r)| rotation(&format!("rotation_vectors[{i}]"), r))
                .collect::<Result<Vec<_>>>()
                .map(Orientations::List)
        }
        Some(OrientationFile::Random { count, seed }) => {
            if *count == 0 || *count > 1_000_000 {
                return Err(bad(format!(
                    "{} = {count} must be 1 to 1,000,000",
                    what("count")
                )));
            }
            Ok(Orientations::Random {
                count: *count,
                seed: *seed,
            })
        }
    }
}

fn one_turn_limits(model: &RobotModel) -> ([f64; 6], [f64; 6]) {
    let l = model.limits();
    (
        std::array::from_fn(|i| l.lower[i].max(-PI)),
        std::array::from_fn(|i| l.upper[i].min(PI)),
    )
}

fn joint_box(what: &str, lower: &[f64], upper: &[f64]) -> Result<([f64; 6], [f64; 6])> {
    let lo = fixed::<6>(&format!("{what}.lower"), lower)?;
    let hi = fixed::<6>(&format!("{what}.upper"), upper)?;
    for i in 0..6 {
        if let Some(v) = [lo[i], hi[i]]
            .into_iter()
            .find(|v| v.abs() > urkin_kinematics::MAX_JOINT_ANGLE)
        {
            return Err(bad(format!(
                "{what}: joint {} bound {v:e} rad is beyond +-{:.6} rad (two turns each way, the \
                 widest joint range urkin accepts)",
                i + 1,
                urkin_kinematics::MAX_JOINT_ANGLE
            )));
        }
        if lo[i] > hi[i] {
            return Err(bad(format!(
                "{what}: joint {} has lower {} above upper {}",
                i + 1,
                lo[i],
                hi[i]
            )));
        }
    }
    Ok((lo, hi))
}

fn region(model: &RobotModel, sweep: &SweepFile) -> Result<Region> {
    let name = &sweep.name;
    let field = |f: &str| format!("sweep {name:?}: region.{f}");
    let cartesian = |grid: CartesianGrid| -> Result<Region> {
        Ok(Region::Cartesian {
            grid,
            orientations: orientations(name, &sweep.orientations)?,
        })
    };
    let joints_only = || -> Result<()> {
        if sweep.orientations.is_some() {
            return Err(bad(format!(
                "sweep {name:?}: a joint-space region takes no orientations (its poses are the \
                 FK of the joints)"
            )));
        }
        Ok(())
    };
    match &sweep.region {
        RegionFile::Box {
            min,
            max,
            resolution,
        } => {
            let lo = fixed::<3>(&field("min"), min)?;
            let hi = fixed::<3>(&field("max"), max)?;
            let step = positive(&field("resolution"), *resolution)?;
            let mut ranges = [[0.0; 2]; 3];
            for i in 0..3 {
                ranges[i] = range(
                    &field(["min/max x", "min/max y", "min/max z"][i]),
                    &[lo[i], hi[i]],
                )?;
            }
            cartesian(CartesianGrid::new(
                Vector3::zeros(),
                [Vector3::x(), Vector3::y(), Vector3::z()],
                ranges,
                step,
            )?)
        }
        RegionFile::Slice {
            origin,
            u_axis,
            v_axis,
            u_range,
            v_range,
            resolution,
        } => {
            let origin = Vector3::from(fixed::<3>(&field("origin"), origin)?);
            let u = Vector3::from(fixed::<3>(&field("u_axis"), u_axis)?);
            let v = Vector3::from(fixed::<3>(&field("v_axis"), v_axis)?);
            if u.norm() < 1e-12 || v.norm() < 1e-12 {
                return Err(bad(format!(
                    "sweep {name:?}: u_axis and v_axis must be non-zero"
                )));
            }
            let (u, v) = (u.normalize(), v.normalize());
            if u.dot(&v).abs() > 1e-9 {
                return Err(bad(format!(
                    "sweep {name:?}: u_axis and v_axis must be orthogonal (cosine {:.3e})",
                    u.dot(&v)
                )));
            }
            let step = positive(&field("resolution"), *resolution)?;
            cartesian(CartesianGrid::new(
                origin,
                [u, v, u.cross(&v)],
                [
                    range(&field("u_range"), u_range)?,
                    range(&field("v_range"), v_range)?,
                    [0.0, 0.0],
                ],
                step,
            )?)
        }
        RegionFile::JointGrid {
            lower,
            upper,
            counts,
        } => {
            joints_only()?;
            let (lower, upper) = joint_box(&format!("sweep {name:?}: region"), lower, upper)?;
            if counts.len() != 6 || counts.contains(&0) {
                return Err(bad(format!("{} needs six counts >= 1", field("counts"))));
            }
            Ok(Region::JointGrid {
                lower,
                upper,
                counts: std::array::from_fn(|i| counts[i]),
            })
        }
        RegionFile::JointRandom {
            count,
            seed,
            lower,
            upper,
        } => {
            joints_only()?;
            let (lower, upper) = match (lower, upper) {
                (None, None) => one_turn_limits(model),
                (Some(l), Some(u)) => joint_box(&format!("sweep {name:?}: region"), l, u)?,
                _ => {
                    return Err(bad(format!(
                        "sweep {name:?}: give both region.lower and region.upper, or neither"
                    )));
                }
            };
            if *count == 0 {
                return Err(bad(format!("{} must be at least 1", field("count"))));
            }
            Ok(Region::JointRandom {
                count: *count,
                seed: *seed,
                lower,
                upper,
            })
        }
        RegionFile::Joints { list, preset } => {
            joints_only()?;
            let joints = match (list, preset.as_deref()) {
                (Some(list), None) => list
                    .iter()
                    .enumerate()
                    .map(|(i, q)| fixed::<6>(&field(&format!("list[{i}]")), q))
                    .collect::<Result<Vec<_>>>()?,
                (None, Some("paper-table2")) => PAPER_TABLE2.to_vec(),
                (None, Some(other)) => {
                    return Err(bad(format!(
                        "{} = {other:?} is unknown; known: \"paper-table2\"",
                        field("preset")
                    )));
                }
                _ => {
                    return Err(bad(format!(
                        "sweep {name:?}: a joints region needs `list` or `preset` (exactly one)"
                    )));
                }
            };
            if joints.is_empty() {
                return Err(bad(format!("{} is empty", field("list"))));
            }
            Ok(Region::Joints(joints))
        }
    }
}

/// Parses and validates an experiment. `resolve_robot` turns the `robot` entry into a model
/// (the caller decides where files are looked up). Everything is checked here, before any
/// sample is computed or any file written.
pub fn parse_experiment(
    text: &str,
    resolve_robot: impl FnOnce(&str) -> std::result::Result<RobotModel, String>,
) -> Result<Experiment> {
    let file: ExperimentFile = toml::from_str(text).map_err(|e| bad(one_line(&e).trim()))?;
    valid_name("name", &file.name)?;
    let mut model = resolve_robot(&file.robot).map_err(bad)?;
    if let Some(tool) = &file.tool {
        model = model
            .with_tool(tool_frame(tool).map_err(bad)?)
            .map_err(|e| bad(format!("tool: {e}")))?;
    }
    let settings =
        SolverSettings::profile(&file.profile).map_err(|e| bad(format!("profile: {e}")))?;
    let previous = previous(&file.previous)?;
    if file.sweep.is_empty() && file.paths.is_none() {
        return Err(bad(
            "the experiment has neither [[sweep]] entries nor [paths]",
        ));
    }
    let mut sweeps = Vec::with_capacity(file.sweep.len());
    for s in &file.sweep {
        valid_name("sweep name", &s.name)?;
        if s.name == "paths" || sweeps.iter().any(|o: &SweepSpec| o.name == s.name) {
            return Err(bad(format!(
                "sweep name {:?} is used twice (or is the reserved name \"paths\")",
                s.name
            )));
        }
        let region = region(&model, s)?;
        let n = region.len();
        if n == 0 || n > MAX_SAMPLES {
            return Err(bad(format!(
                "sweep {:?} has {n} samples; allowed: 1 to {MAX_SAMPLES}",
                s.name
            )));
        }
        sweeps.push(SweepSpec {
            name: s.name.clone(),
            region,
        });
    }
    if let Some(paths) = &file.paths {
        paths.validate()?;
    }
    Ok(Experiment {
        name: file.name,
        model,
        robot_source: file.robot,
        profile: file.profile,
        settings,
        previous,
        sweeps,
        paths: file.paths,
        source_hash: fingerprint(text),
    })
}
