//! `urkin robots`: the presets.

use serde::Serialize;
use urkin_kinematics::presets::PRESETS;
use urkin_kinematics::{DhParameters, JointMap, RobotModel, ZeroConvention};

use crate::args::RobotsArgs;
use crate::commands::to_json;
use crate::inputs::CliError;
use crate::markdown::{table, vector};

#[derive(Serialize)]
struct RobotView {
    name: &'static str,
    description: &'static str,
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
    let mut views = Vec::new();
    for spec in &PRESETS {
        let model = RobotModel::preset(spec.name)?;
        let limits = model.limits();
        views.push(RobotView {
            name: spec.name,
            description: spec.description,
            zero_convention: model.zero_convention(),
            dh_m: *model.dh(),
            lower_limits_rad: limits.lower,
            upper_limits_rad: limits.upper,
            max_velocity_rad_s: limits.max_velocity,
            max_velocity_deg_s: spec.max_velocity_deg,
            joint_names: model.joint_names().clone(),
            joint_map: *model.joint_map(),
        });
    }
    if args.output.json {
        return to_json(&serde_json::json!({ "robots": views }));
    }
    let rows: Vec<Vec<String>> = views
        .iter()
        .map(|v| {
            let dh = v.dh_m;
            let mut row = vec![v.name.to_string()];
            row.extend([dh.d1, dh.a2, dh.a3, dh.d4, dh.d5, dh.d6].map(|x| format!("{x}")));
            row.push(format!(
                "+-{}",
                vector(&v.upper_limits_rad.map(f64::to_degrees), 0)
            ));
            row.push(vector(&v.max_velocity_deg_s, 0));
            row.push(joint_map_cell(&v.joint_map));
            row.push(v.description.to_string());
            row
        })
        .collect();
    Ok(format!(
        "Robot presets (DH lengths in m; joint angles are the controller's, DH angle = sign * \
         angle + offset)\n\n{}",
        table(
            &[
                "preset",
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
