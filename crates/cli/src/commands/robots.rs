//! `urkin robots`: the presets.

use serde::Serialize;
use urkin_kinematics::PRESETS;
use urkin_kinematics::{DhParameters, JointMap, RobotModel, ZeroConvention};

use crate::args::RobotsArgs;
use crate::commands::{geometry_label, to_json};
use crate::inputs::CliError;
use crate::markdown::{table, vector};

#[derive(Serialize)]
struct RobotView {
    name: String,
    description: String,
    /// `ur-type-dh` or `calibrated-chain`.
    geometry: &'static str,
    /// The calibration's identifier, for a calibrated model whose file gives one.
    calibration_hash: Option<String>,
    zero_convention: ZeroConvention,
    dh_m: DhParameters,
    lower_limits_rad: [f64; 6],
    upper_limits_rad: [f64; 6],
    max_velocity_rad_s: [f64; 6],
    max_velocity_deg_s: [f64; 6],
    joint_names: [String; 6],
    /// DH angle = sign * controller angle + offset (rad).
    joint_map: JointMap,
}

/// The joint map in a table cell: `identity`, or the signs and the zero offsets in degrees.
fn joint_map_cell(map: &JointMap) -> String {
    if map.is_identity() {
        return "identity".into();
    }
    let signs: String = map
        .signs
        .iter()
        .map(|s| if *s > 0.0 { '+' } else { '-' })
        .collect();
    format!(
        "signs {signs}, offsets {} deg",
        vector(&map.offsets.map(f64::to_degrees), 0)
    )
}

pub fn run(args: &RobotsArgs) -> Result<String, CliError> {
    let view = |model: &RobotModel, description: String, speeds_deg: [f64; 6]| {
        let limits = model.limits();
        RobotView {
            name: model.name().to_owned(),
            description,
            geometry: model.geometry().name(),
            calibration_hash: model
                .calibration()
                .and_then(|c| c.hash())
                .map(str::to_owned),
            zero_convention: model.zero_convention(),
            dh_m: *model.dh(),
            lower_limits_rad: limits.lower,
            upper_limits_rad: limits.upper,
            max_velocity_rad_s: limits.max_velocity,
            max_velocity_deg_s: speeds_deg,
            joint_names: model.joint_names().clone(),
            joint_map: *model.joint_map(),
        }
    };
    let mut views = Vec::new();
    for spec in &PRESETS {
        views.push(view(
            &RobotModel::preset(spec.name)?,
            spec.description.to_owned(),
            spec.max_velocity_deg,
        ));
    }
    for file in &args.files {
        let model = urkin_formats::load_model(std::path::Path::new(file))?;
        let speeds = model.limits().max_velocity.map(f64::to_degrees);
        views.push(view(&model, format!("model file {file}"), speeds));
    }
    if args.output.json {
        return to_json(&serde_json::json!({ "robots": views }));
    }
    let rows: Vec<Vec<String>> = views
        .iter()
        .map(|v| {
            let dh = v.dh_m;
            let mut row = vec![
                v.name.clone(),
                geometry_label(v.geometry, v.calibration_hash.as_deref()),
            ];
            row.extend([dh.d1, dh.a2, dh.a3, dh.d4, dh.d5, dh.d6].map(|x| format!("{x}")));
            row.push(format!(
                "+-{}",
                vector(&v.upper_limits_rad.map(f64::to_degrees), 0)
            ));
            row.push(vector(&v.max_velocity_deg_s, 0));
            row.push(joint_map_cell(&v.joint_map));
            row.push(v.description.clone());
            row
        })
        .collect();
    Ok(format!(
        "Robot presets and model files (DH lengths in m, of the nearby UR-type table for a \
         calibrated chain; joint angles are the controller's, DH angle = sign * \
         angle + offset)\n\n{}",
        table(
            &[
                "preset",
                "geometry",
                "d1",
                "a2",
                "a3",
                "d4",
                "d5",
                "d6",
                "position limits (deg)",
                "max speed (deg/s)",
                "joint map",
                "description"
            ],
            &rows
        )
    ))
}
