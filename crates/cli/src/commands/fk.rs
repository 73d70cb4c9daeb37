//! `urkin fk`: pose, det J and singularity report of a joint vector.

use std::fmt::Write;

use serde::Serialize;
use urkin_kinematics::SingularityReport;
use urkin_kinematics::rotation_vector_pose;

use crate::args::FkArgs;
use crate::commands::geometry_label;
use crate::commands::to_json;
use crate::inputs::{CliError, load_robot, parse_numbers};
use crate::markdown::{sci, vector};

#[derive(Serialize)]
struct FkView {
    robot: String,
    /// `ur-type-dh` or `calibrated-chain`.
    geometry: &'static str,
    /// The calibration's identifier, for a calibrated model whose file gives one.
    calibration_hash: Option<String>,
    joints: [f64; 6],
    /// TCP in the world frame, 4x4 row by row.
    matrix: [[f64; 4]; 4],
    position_m: [f64; 3],
    rotation_vector_rad: [f64; 3],
    det_j_m3: f64,
    singularity: SingularityReport,
}

pub fn run(args: &FkArgs) -> Result<String, CliError> {
    let model = load_robot(&args.robot)?;
    let q = parse_numbers::<6>("joints", &args.joints)?;
    let pose = model.forward(&q)?;
    let report = model.singularity_report(&q)?;
    let m = pose.to_homogeneous();
    let p = rotation_vector_pose(&pose);
    let view = FkView {
        robot: model.name().to_string(),
        geometry: model.geometry().name(),
        calibration_hash: model
            .calibration()
            .and_then(|c| c.hash())
            .map(str::to_owned),
        joints: q,
        matrix: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
        position_m: [p[0], p[1], p[2]],
        rotation_vector_rad: [p[3], p[4], p[5]],
        det_j_m3: report.det_closed_form_m3,
        singularity: report,
    };
    if args.output.json {
        return to_json(&view);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Robot {} ({}) at q = {} rad\n",
        view.robot,
        geometry_label(view.geometry, view.calibration_hash.as_deref()),
        vector(&q, 6)
    );
    let _ = writeln!(out, "TCP pose (world frame):\n");
    for row in &view.matrix {
        let _ = writeln!(out, "    {}", vector(row, 9));
    }
    let _ = writeln!(out, "\np[x,y,z,rx,ry,rz] = p{}", vector(&p, 6));
    let r = &view.singularity;
    let _ = writeln!(
        out,
        "\ndet J = {} m^3 (eq 46{}; numeric {})",
        sci(r.det_closed_form_m3),
        if view.geometry == "calibrated-chain" {
            " of the nearby UR-type table"
        } else {
            ""
        },
        sci(r.det_numeric_m3)
    );
    let _ = writeln!(
        out,
        "\nSingularity report (margins are dimensionless, 0 = singular):\n"
    );
    let _ = writeln!(out, "| family | factor | margin |\n|---|---|---|");
    let _ = writeln!(out, "| wrist | s5 = {:.6} | {:.6} |", r.s5, r.margins.wrist);
    let _ = writeln!(out, "| elbow | s3 = {:.6} | {:.6} |", r.s3, r.margins.elbow);
    let _ = writeln!(
        out,
        "| shoulder | term = {:.6} m | {:.6} |",
        r.shoulder_term_m, r.margins.shoulder
    );
    let _ = writeln!(
        out,
        "\nnearest: {} (margin {:.3e}); sigma_min {:.3e}, condition number {:.3e}, \
         manipulability {:.3e} (Jacobian with linear rows over L = {:.4} m)",
        r.nearest.name(),
        r.nearest_margin,
        r.sigma_min,
        r.condition_number,
        r.manipulability,
        r.characteristic_length_m
    );
    Ok(out)
}
