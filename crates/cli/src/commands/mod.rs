//! One module per subcommand; each returns the text to print.

pub mod calibration;
pub mod fk;
pub mod ik;
pub mod paper;
pub mod plan;
pub mod report;
pub mod robots;
pub mod sweep;

use serde::Serialize;
use urkin_kinematics::{Branch, Joints, Margins, RobotModel, joint_distance};

use crate::inputs::CliError;

/// How a model's geometry is named in Markdown: `ur-type-dh`, or `calibrated-chain` with its
/// calibration's identifier.
pub fn geometry_label(geometry: &str, hash: Option<&str>) -> String {
    match hash {
        Some(hash) => format!("{geometry}, {hash}"),
        None => geometry.to_owned(),
    }
}

pub fn to_json<T: Serialize>(value: &T) -> Result<String, CliError> {
    Ok(serde_json::to_string_pretty(value)? + "\n")
}

/// One chosen solution as printed by `ik` and `paper`.
#[derive(Debug, Serialize)]
pub struct ChosenView {
    pub slot: usize,
    pub label: String,
    pub q: Joints,
    /// Eq 48 from the previous configuration (rad).
    pub diff: f64,
    pub det_m3: f64,
    pub margins: Margins,
    pub nearest_family: &'static str,
    pub nearest_margin: f64,
}

impl ChosenView {
    pub fn new(model: &RobotModel, slot: usize, q: Joints, previous: &Joints) -> ChosenView {
        let (margins, det_m3) = Margins::with_det(model, &q);
        let (family, margin) = margins.nearest();
        ChosenView {
            slot,
            label: Branch::of_slot(slot).label(),
            q,
            diff: joint_distance(previous, &q),
            det_m3,
            margins,
            nearest_family: family.name(),
            nearest_margin: margin,
        }
    }
}
