//! `urkin calibration`: a calibrated arm against its nominal preset.

use std::fmt::Write;
use std::path::Path;

use serde::Serialize;
use urkin_kinematics::PRESETS;
use urkin_kinematics::RobotModel;
use urkin_kinematics::{CalibrationComparison, compare_with_nominal};
use urkin_planner::settings::dh_distance;

use crate::args::CalibrationArgs;
use crate::commands::{geometry_label, to_json};
use crate::inputs::{CliError, resolve_robot};
use crate::markdown::table;
use urkin_report_run::calibration_rows::{axis_rows, mm, mrad, spread_rows};

#[derive(Serialize)]
struct CalibrationView<'a> {
    file: &'a str,
    robot: String,
    calibration_hash: Option<&'a str>,
    against: String,
    #[serde(flatten)]
    comparison: CalibrationComparison,
}

/// The preset nearest the model's DH table (its nearby UR-type table), among the presets with
/// the same joint map.
fn nearest_preset(model: &RobotModel) -> Result<RobotModel, CliError> {
    let spec = PRESETS
        .iter()
        .filter(|p| p.joint_map == *model.joint_map())
        .min_by(|a, b| dh_distance(&a.dh, model.dh()).total_cmp(&dh_distance(&b.dh, model.dh())))
        .ok_or_else(|| CliError::Input("no preset has this model's joint map".into()))?;
    Ok(RobotModel::preset(spec.name)?)
}

pub fn run(args: &CalibrationArgs) -> Result<String, CliError> {
    let model = resolve_robot(&args.file, Path::new(""))?;
    let Some(calibration) = model.calibration() else {
        return Err(CliError::Input(format!(
            "{} is not a calibrated model: its geometry is an exact UR-type table (a nominal \
             file, or a calibration within 1e-6 of the table)",
            args.file
        )));
    };
    let nominal = match &args.against {
        Some(name) => {
            if !urkin_kinematics::preset_names().any(|p| p == name) {
                return Err(CliError::Input(format!(
                    "--against {name:?} is not a preset ({})",
                    urkin_kinematics::preset_names()
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
            RobotModel::preset(name)?
        }
        None => nearest_preset(&model)?,
    };
    let comparison = compare_with_nominal(&model, &nominal, args.samples, args.seed)?;
    let view = CalibrationView {
        file: &args.file,
        robot: model.name().to_owned(),
        calibration_hash: calibration.hash(),
        against: nominal.name().to_owned(),
        comparison,
    };
    if args.output.json {
        return to_json(&view);
    }
    Ok(markdown(&view, model.geometry().name()))
}

fn markdown(view: &CalibrationView, geometry: &str) -> String {
    let c = &view.comparison;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Calibration of {} ({}) against the nominal {}\n",
        view.robot,
        geometry_label(geometry, view.calibration_hash),
        view.against
    );
    let rows = axis_rows(c);
    let _ = writeln!(
        out,
        "Joint axes at zero angles, against the nominal ones:\n\n{}",
        table(&["joint", "tilt (mrad)", "shift (mm)"], &rows)
    );
    let _ = writeln!(
        out,
        "Flange at zero angles: {} mm and {} mrad from the nominal.\n",
        mm(c.zero_pose_offset_m),
        mrad(c.zero_pose_rotation_rad)
    );
    let rows = spread_rows(c);
    let _ = writeln!(
        out,
        "Over {} configurations (seed {}; the nominal IK solved {} of their targets):\n\n{}",
        c.samples,
        c.seed,
        c.nominal_ik_solved,
        table(
            &["", "median (mm)", "max (mm)", "median (mrad)", "max (mrad)"],
            &rows
        )
    );
    out
}
