//! Report sets: which experiments, which example trajectory and which calibrated arm a report is
//! built from. [`parse_report_set`] checks the set file itself; reading the files it names (and
//! the built-in default set) is the application's part (`urkin-report-run`).
//!
//! A report set is a small TOML file:
//!
//! ```toml
//! name = "default"                    # names the output directory (reports/<name>)
//! title = "urkin report"              # the report's title
//! description = "..."                 # optional: a paragraph under the title
//! experiments = ["paper-poses.toml", "report-ur5e.toml"]   # experiment files, relative to this file
//! trajectory = "plan-clean.toml"      # optional: a path file, planned and exported
//!
//! [calibration]                       # optional: a calibrated arm against its nominal preset
//! robot = "models/ur5e-calibrated_kinematics.yaml"   # a calibrated model file
//! against = "ur5e"                    # the nominal preset
//! samples = 2000                      # optional: the sampled comparison's size (default 2000)
//! seed = 1                            # optional: its seed (default 1)
//! [calibration.slice]                 # the map's slice of the joint space
//! joints = [2, 3]                     # the two joints that vary (1 to 6)
//! x_range = [-3.1416, 3.1416]         # rad
//! y_range = [-3.1416, 3.1416]         # rad
//! cells = [48, 48]                    # cells along x and y (2 to 400 each)
//! at = [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]   # every other joint's value (rad)
//!
//! [maps]                              # optional
//! margin_log10_range = [-3.0, 0.0]    # colour scale of the singularity maps (log10 margin,
//!                                     # ends within +-400)
//! near_singular = 0.001               # cross out cells with a margin at most this
//! ```
use serde::Deserialize;
use urkin_kinematics::RobotModel;

use crate::toml_text::one_line;

/// Largest magnitude of the ends of `maps.margin_log10_range`.
pub const MAX_LOG10_MARGIN: f64 = 400.0;

/// Options of the singularity maps.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSettings {
    /// log10 range of the margin colour scale (`None`: from the data of each map).
    pub margin_log10_range: Option<(f64, f64)>,
    /// Cells with a margin at most this are crossed out.
    pub near_singular: Option<f64>,
}

/// Default size of the calibration section's sampled comparison.
pub const CALIBRATION_SAMPLES: usize = 2000;

/// Largest size of the calibration section's sampled comparison.
pub const MAX_CALIBRATION_SAMPLES: usize = 1_000_000;

/// Most cells along one axis of the calibration map.
pub const MAX_CALIBRATION_CELLS: usize = 400;

/// A slice of the joint space: two joints vary over a grid, the others are fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSlice {
    /// The joints along x and y (0-based).
    pub joints: [usize; 2],
    /// Range of the x joint (rad).
    pub x_range: (f64, f64),
    /// Range of the y joint (rad).
    pub y_range: (f64, f64),
    /// Cells along x and y.
    pub cells: [usize; 2],
    /// The fixed joints' values (the two varying entries are ignored), rad.
    pub at: [f64; 6],
}

impl JointSlice {
    /// Cell centres along axis `axis` (0 = x, 1 = y).
    pub fn centres(&self, axis: usize) -> Vec<f64> {
        let (lo, hi) = if axis == 0 {
            self.x_range
        } else {
            self.y_range
        };
        let n = self.cells[axis];
        (0..n)
            .map(|i| lo + (hi - lo) * (i as f64 + 0.5) / n as f64)
            .collect()
    }

    /// The configuration at `(x, y)`.
    pub fn joints_at(&self, x: f64, y: f64) -> [f64; 6] {
        let mut q = self.at;
        q[self.joints[0]] = x;
        q[self.joints[1]] = y;
        q
    }
}

/// The calibration section of a set: a calibrated arm against its nominal preset.
#[derive(Debug, Clone)]
pub struct SetCalibration {
    /// The model file as named in the set.
    pub file: String,
    /// The calibrated model.
    pub model: RobotModel,
    /// The nominal preset it is compared with.
    pub against: RobotModel,
    /// Configurations of the sampled comparison.
    pub samples: usize,
    /// Seed of the sample.
    pub seed: u64,
    /// The map's slice.
    pub slice: JointSlice,
}

/// A set file, checked: what it names and its settings. The experiment and path files it names
/// are still to be read (relative to the set's directory).
#[derive(Debug, Clone)]
pub struct ReportSetFile {
    /// File-name-safe name (the default output directory is `reports/<name>`).
    pub name: String,
    /// Report title.
    pub title: String,
    /// Optional paragraph under the title.
    pub description: Option<String>,
    /// The experiment files, as named in the set.
    pub experiments: Vec<String>,
    /// The example path file, as named in the set.
    pub trajectory: Option<String>,
    /// Map options.
    pub maps: MapSettings,
    /// The calibration section, if any.
    pub calibration: Option<SetCalibration>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SetFile {
    name: String,
    title: String,
    description: Option<String>,
    experiments: Vec<String>,
    trajectory: Option<String>,
    #[serde(default)]
    maps: MapsFile,
    calibration: Option<CalibrationFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CalibrationFile {
    robot: String,
    against: String,
    samples: Option<usize>,
    seed: Option<u64>,
    slice: SliceFile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SliceFile {
    joints: [usize; 2],
    x_range: [f64; 2],
    y_range: [f64; 2],
    cells: [usize; 2],
    at: [f64; 6],
}

/// Checks a `[calibration]` table; the error is the reason, naming the field.
fn calibration_of(
    file: CalibrationFile,
    resolve_robot: &dyn Fn(&str) -> Result<RobotModel, String>,
) -> Result<SetCalibration, String> {
    let model = resolve_robot(&file.robot).map_err(|e| format!("calibration.robot: {e}"))?;
    if model.calibration().is_none() {
        return Err(format!(
            "calibration.robot = {:?} is not a calibrated model (its geometry is an exact \
             UR-type table)",
            file.robot
        ));
    }
    if !urkin_kinematics::preset_names().any(|p| p == file.against) {
        return Err(format!(
            "calibration.against = {:?} is not a preset ({})",
            file.against,
            urkin_kinematics::preset_names()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let against = RobotModel::preset(&file.against).map_err(|e| e.to_string())?;
    let samples = file.samples.unwrap_or(CALIBRATION_SAMPLES);
    if !(1..=MAX_CALIBRATION_SAMPLES).contains(&samples) {
        return Err(format!(
            "calibration.samples = {samples}: give 1 to {MAX_CALIBRATION_SAMPLES}"
        ));
    }
    let s = file.slice;
    let [jx, jy] = s.joints;
    if !(1..=6).contains(&jx) || !(1..=6).contains(&jy) || jx == jy {
        return Err(format!(
            "calibration.slice.joints = {:?}: give two different joints, 1 to 6",
            s.joints
        ));
    }
    let range = |name: &str, [lo, hi]: [f64; 2]| {
        let limit = urkin_kinematics::MAX_JOINT_ANGLE;
        if lo.is_finite() && hi.is_finite() && lo < hi && lo >= -limit && hi <= limit {
            Ok((lo, hi))
        } else {
            Err(format!(
                "calibration.slice.{name} = {:?}: give two finite angles (rad), low < high, \
                 within +-{limit}",
                [lo, hi]
            ))
        }
    };
    let x_range = range("x_range", s.x_range)?;
    let y_range = range("y_range", s.y_range)?;
    if s.cells
        .iter()
        .any(|n| !(2..=MAX_CALIBRATION_CELLS).contains(n))
    {
        return Err(format!(
            "calibration.slice.cells = {:?}: give 2 to {MAX_CALIBRATION_CELLS} cells per axis",
            s.cells
        ));
    }
    if s.at.iter().any(|v| !v.is_finite()) {
        return Err(format!(
            "calibration.slice.at = {:?}: give six finite angles (rad)",
            s.at
        ));
    }
    Ok(SetCalibration {
        file: file.robot,
        model,
        against,
        samples,
        seed: file.seed.unwrap_or(1),
        slice: JointSlice {
            joints: [jx - 1, jy - 1],
            x_range,
            y_range,
            cells: s.cells,
            at: s.at,
        },
    })
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapsFile {
    margin_log10_range: Option<[f64; 2]>,
    near_singular: Option<f64>,
}

/// A name usable as a file or directory name: ASCII letters, digits, `-`, `_`, `.`; not
/// starting with `.`.
pub fn is_safe_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// Why a report set file is refused. The message is the reason, naming the field; the caller
/// names the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportSetError {
    /// Not TOML, or keys and types the format does not have.
    #[error("not a valid report set: {0}")]
    Syntax(String),
    /// A value the format refuses, or a `[calibration]` table that cannot be used.
    #[error("{0}")]
    Definition(String),
}

/// Parses and checks a report set file. `resolve_robot` turns `calibration.robot` (a model file
/// relative to the set, or a preset) into a model.
pub fn parse_report_set(
    text: &str,
    resolve_robot: &dyn Fn(&str) -> Result<RobotModel, String>,
) -> Result<ReportSetFile, ReportSetError> {
    let file: SetFile = toml::from_str(text)
        .map_err(|e| ReportSetError::Syntax(one_line(&e).trim().to_string()))?;
    checked(file, resolve_robot).map_err(ReportSetError::Definition)
}

/// The checks of a parsed set file; the error is the reason, naming the field.
fn checked(
    file: SetFile,
    resolve_robot: &dyn Fn(&str) -> Result<RobotModel, String>,
) -> Result<ReportSetFile, String> {
    if !is_safe_name(&file.name) {
        return Err(format!(
            "name = {:?}: use ASCII letters, digits, '-', '_' and '.' (it names the output directory)",
            file.name
        ));
    }
    if file.title.trim().is_empty() {
        return Err("title is empty".into());
    }
    if file.experiments.is_empty() && file.trajectory.is_none() && file.calibration.is_none() {
        return Err(
            "experiments is empty and there is no trajectory or calibration: nothing to report"
                .into(),
        );
    }
    let maps = MapSettings {
        // Bounded, not just finite: the span of e.g. [-1e308, 1e308] overflows, and plotters
        // never returns from such a colour-bar axis. f64 margins lie between 1e-324 and 1e308,
        // so log10 ends beyond +-MAX_LOG10_MARGIN mean nothing.
        margin_log10_range: match file.maps.margin_log10_range {
            Some([lo, hi])
                if lo.is_finite()
                    && hi.is_finite()
                    && lo < hi
                    && lo.abs().max(hi.abs()) <= MAX_LOG10_MARGIN =>
            {
                Some((lo, hi))
            }
            Some(r) => {
                return Err(format!(
                    "maps.margin_log10_range = {r:?}: give two finite numbers, low < high, \
                     within [-{MAX_LOG10_MARGIN}, {MAX_LOG10_MARGIN}]"
                ));
            }
            None => None,
        },
        near_singular: match file.maps.near_singular {
            Some(v) if v.is_finite() && v >= 0.0 => Some(v),
            Some(v) => {
                return Err(format!(
                    "maps.near_singular = {v}: give a finite number >= 0"
                ));
            }
            None => None,
        },
    };
    let calibration = match file.calibration {
        Some(c) => Some(calibration_of(c, resolve_robot)?),
        None => None,
    };
    Ok(ReportSetFile {
        name: file.name,
        title: file.title,
        description: file.description,
        experiments: file.experiments,
        trajectory: file.trajectory,
        maps,
        calibration,
    })
}
