//! Loading a report set: the set file (its format is `urkin_formats::report_set`), every
//! experiment and the path file it names, from disk or from the built-in default set.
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
//!
//! The built-in default set ([`SetSource::Default`], `experiments/default.toml`) is embedded in
//! the binary with every file it names ([`EMBEDDED`]), so it needs no files on disk.
//!
//! [`load_set`] reads and validates everything (the set, every experiment, the path file) before
//! anything is computed or written, so a bad file fails with an error naming the file and field:
//! this includes slices too large to draw as a map and two slices whose maps would get the same
//! file name (`<experiment>-<sweep>-<map>`).

use std::path::{Path, PathBuf};

use urkin_formats::report_set::parse_report_set;
use urkin_formats::{Experiment, parse_experiment, parse_path_file};
use urkin_kinematics::RobotModel;
use urkin_planner::{PathDefinition, PathFileSettings};
use urkin_report::{ReportError, Result};

pub use urkin_formats::report_set::{
    CALIBRATION_SAMPLES, JointSlice, MAX_CALIBRATION_CELLS, MAX_CALIBRATION_SAMPLES,
    MAX_LOG10_MARGIN, MapSettings, SetCalibration, is_safe_name,
};

/// The built-in default set and every file it names: `(file name, text)`.
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "default.toml",
        include_str!("../../../experiments/default.toml"),
    ),
    (
        "paper-poses.toml",
        include_str!("../../../experiments/paper-poses.toml"),
    ),
    (
        "report-ur5-paper.toml",
        include_str!("../../../experiments/report-ur5-paper.toml"),
    ),
    (
        "report-ur5e.toml",
        include_str!("../../../experiments/report-ur5e.toml"),
    ),
    (
        "plan-clean.toml",
        include_str!("../../../experiments/plan-clean.toml"),
    ),
];

/// Resolves an experiment's or path file's `robot` entry (a preset name or a model file,
/// relative to the directory given) to a model; the error is a one-line message.
pub type RobotResolver<'a> = &'a dyn Fn(&str, &Path) -> std::result::Result<RobotModel, String>;

/// A resolver that knows the presets only (enough for the built-in set).
pub fn preset_robot(name: &str, _base: &Path) -> std::result::Result<RobotModel, String> {
    RobotModel::preset(name).map_err(|e| e.to_string())
}

/// Where a report set comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SetSource {
    /// The built-in `experiments/default.toml`, read from [`EMBEDDED`].
    Default,
    /// A set file on disk; the files it names are read relative to its directory.
    File(PathBuf),
}

/// One experiment of a set, parsed and validated.
#[derive(Debug, Clone)]
pub struct SetExperiment {
    /// The file as named in the set, for messages (e.g. `experiments/report-ur5e.toml`).
    pub file: String,
    /// The file's text.
    pub text: String,
    /// The parsed experiment.
    pub experiment: Experiment,
}

/// The example trajectory of a set, parsed and validated.
#[derive(Debug, Clone)]
pub struct SetTrajectory {
    /// The file as named in the set, for messages.
    pub file: String,
    /// Its file stem (names the exported files).
    pub stem: String,
    /// The path definition.
    pub definition: PathDefinition,
    /// The settings the path file gives.
    pub settings: PathFileSettings,
}

/// A loaded, validated report set.
#[derive(Debug, Clone)]
pub struct ReportSet {
    /// File-name-safe name (the default output directory is `reports/<name>`).
    pub name: String,
    /// Report title.
    pub title: String,
    /// Optional paragraph under the title.
    pub description: Option<String>,
    /// Where it came from, for the report (`built-in default set` or the file's path).
    pub source: String,
    /// The directory the set's files are relative to (empty for the built-in set).
    pub base: PathBuf,
    /// The experiments, in set order; their names are unique.
    pub experiments: Vec<SetExperiment>,
    /// The example trajectory, if any.
    pub trajectory: Option<SetTrajectory>,
    /// Map options.
    pub maps: MapSettings,
    /// The calibration section, if any.
    pub calibration: Option<SetCalibration>,
}

struct Reader<'a> {
    source: &'a SetSource,
    base: PathBuf,
}

impl Reader<'_> {
    /// The label of a file in messages.
    fn label(&self, name: &str) -> String {
        match self.source {
            SetSource::Default => format!("built-in {name}"),
            SetSource::File(_) => self.base.join(name).display().to_string(),
        }
    }

    fn read(&self, name: &str) -> Result<String> {
        match self.source {
            SetSource::Default => EMBEDDED
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, t)| t.to_string())
                .ok_or_else(|| ReportError::Input {
                    file: self.label(name),
                    reason: "not one of the embedded files".into(),
                }),
            SetSource::File(_) => {
                let path = self.base.join(name);
                std::fs::read_to_string(&path).map_err(|e| ReportError::Input {
                    file: path.display().to_string(),
                    reason: format!("cannot read: {e}"),
                })
            }
        }
    }
}

/// Reads and validates a report set: the set file, every experiment (parsed with
/// [`parse_experiment`]) and the path file (parsed with [`parse_path_file`]). Nothing is
/// computed or written. Errors name the file and what is wrong.
pub fn load_set(source: &SetSource, resolve_robot: RobotResolver) -> Result<ReportSet> {
    let (set_label, text, base) = match source {
        SetSource::Default => {
            let r = Reader {
                source,
                base: PathBuf::new(),
            };
            (
                r.label("default.toml"),
                r.read("default.toml")?,
                PathBuf::new(),
            )
        }
        SetSource::File(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| ReportError::Input {
                file: path.display().to_string(),
                reason: format!("cannot read the report set: {e}"),
            })?;
            let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
            (path.display().to_string(), text, base)
        }
    };
    let bad = |reason: String| ReportError::Input {
        file: set_label.clone(),
        reason,
    };
    let file = parse_report_set(&text, &|robot| resolve_robot(robot, &base))
        .map_err(|e| bad(e.to_string()))?;
    let (maps, calibration) = (file.maps, file.calibration);
    let reader = Reader {
        source,
        base: base.clone(),
    };
    let mut experiments: Vec<SetExperiment> = Vec::new();
    for name in &file.experiments {
        let label = reader.label(name);
        let text = reader.read(name)?;
        let experiment =
            parse_experiment(&text, |robot| resolve_robot(robot, &base)).map_err(|e| {
                ReportError::Input {
                    file: label.clone(),
                    reason: e.to_string(),
                }
            })?;
        crate::build::maps::check_slices(&experiment).map_err(|reason| ReportError::Input {
            file: label.clone(),
            reason,
        })?;
        if let Some(other) = experiments
            .iter()
            .find(|o| o.experiment.name == experiment.name)
        {
            return Err(bad(format!(
                "experiments {} and {} have the same name {:?} (it names their data directory)",
                other.file, label, experiment.name
            )));
        }
        experiments.push(SetExperiment {
            file: label,
            text,
            experiment,
        });
    }
    crate::build::maps::check_stem_collisions(
        experiments.iter().map(|e| (e.file.as_str(), &e.experiment)),
    )
    .map_err(bad)?;
    let trajectory = match &file.trajectory {
        None => None,
        Some(name) => {
            let label = reader.label(name);
            let text = reader.read(name)?;
            let (definition, settings) = parse_path_file(&text, |robot| {
                resolve_robot(robot, &base)
            })
            .map_err(|e| ReportError::Input {
                file: label.clone(),
                reason: e.to_string(),
            })?;
            let stem: String = Path::new(name)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || matches!(c, '-' | '_') {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            Some(SetTrajectory {
                file: label,
                stem: if stem.is_empty() {
                    "trajectory".into()
                } else {
                    stem
                },
                definition,
                settings,
            })
        }
    };
    Ok(ReportSet {
        name: file.name,
        title: file.title,
        description: file.description,
        source: match source {
            SetSource::Default => "the built-in default set (experiments/default.toml)".into(),
            SetSource::File(p) => p.display().to_string(),
        },
        base,
        experiments,
        trajectory,
        maps,
        calibration,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_set_loads() {
        let set = load_set(&SetSource::Default, &preset_robot).unwrap();
        assert_eq!(set.name, "default");
        assert_eq!(set.experiments.len(), 3);
        assert!(set.trajectory.is_some());
        assert_eq!(set.maps.near_singular, Some(0.001));
    }

    #[test]
    fn bad_sets_name_the_file() {
        let tmp = tempfile::tempdir().unwrap();
        let p = tmp.path().join("s.toml");
        std::fs::write(
            &p,
            "name = \"x\"\ntitle = \"t\"\nexperiments = [\"e.toml\"]\n",
        )
        .unwrap();
        let e = load_set(&SetSource::File(p.clone()), &preset_robot)
            .unwrap_err()
            .to_string();
        assert!(e.contains("e.toml") && e.contains("cannot read"), "{e}");
        std::fs::write(&p, "name = \"x\"\ntitle = \"t\"\nexperiment = []\n").unwrap();
        let e = load_set(&SetSource::File(p), &preset_robot)
            .unwrap_err()
            .to_string();
        assert!(e.contains("s.toml") && e.contains("experiment"), "{e}");
    }
}
