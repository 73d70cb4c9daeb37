//! The calibration section: a calibrated arm against its nominal preset (the figures of
//! `urkin calibration`), and maps over a slice of the joint space of how far the nominal model
//! is off: its TCP for the same joints, and the calibrated arm's TCP when it is sent the nominal
//! IK's joints for a target (docs/calibrated-arms.md).

use std::fmt::Write;

use urkin_kinematics::compare_with_nominal;
use urkin_kinematics::pose_distance;
use urkin_kinematics::{RobotModel, SolverSettings, WeightedDistance, least_motion};

use super::{Ctx, stage_err};
use crate::calibration_rows::{axis_rows, spread_rows};
use crate::set::SetCalibration;
use urkin_report::error::Result;
use urkin_report::grid::Grid2;
use urkin_report::output::Provenance;
use urkin_report::plots::heatmap::{HeatmapOptions, scalar_heatmap};
use urkin_report::style::Labels;

/// File stem of the same-joints map.
const SAME_JOINTS_STEM: &str = "calibration-same-joints";
/// File stem of the nominal-IK map.
const NOMINAL_IK_STEM: &str = "calibration-nominal-ik";
/// The maps' data.
const DATA_FILE: &str = "calibration-slice.csv";

/// The two errors at one configuration, in metres: the nominal TCP against the calibrated one
/// for the same joints, and the calibrated TCP for the nominal IK's joints (Algorithm 1 from
/// the configuration itself) against the target the calibrated arm reaches there (`NaN` when
/// the nominal IK has no valid solution for it).
fn errors_at(
    calibrated: &RobotModel,
    nominal: &RobotModel,
    q: &[f64; 6],
) -> urkin_kinematics::Result<(f64, f64)> {
    let settings = SolverSettings::DEFAULT;
    let target = calibrated.forward(q)?;
    let (same, _) = pose_distance(&nominal.forward(q)?, &target);
    let solutions = nominal.inverse(&target, &settings)?;
    let miss = match least_motion(nominal, &solutions, q, &settings, &WeightedDistance::UNIT) {
        Some(pick) => pose_distance(&calibrated.forward(&pick.joints)?, &target).0,
        None => f64::NAN,
    };
    Ok((same, miss))
}

/// Appends the section.
pub(crate) fn section(ctx: &mut Ctx, c: &SetCalibration) -> Result<()> {
    let stage = |e: urkin_kinematics::KinematicsError| stage_err("calibration", e);
    let model = &c.model;
    let comparison = compare_with_nominal(model, &c.against, c.samples, c.seed).map_err(stage)?;
    // As in the comparison: the nominal preset with the calibrated model's base and tool.
    let nominal = c
        .against
        .clone()
        .with_base(*model.base())
        .and_then(|m| m.with_tool(*model.tool()))
        .map_err(stage)?;
    let slice = &c.slice;
    let (xs, ys) = (slice.centres(0), slice.centres(1));
    let mut cells = Vec::with_capacity(xs.len() * ys.len());
    for &y in &ys {
        for &x in &xs {
            cells.push(errors_at(model, &nominal, &slice.joints_at(x, y)).map_err(stage)?);
        }
    }
    ctx.timer.stage("calibration: comparison and maps");

    let hash = model
        .calibration()
        .and_then(|k| k.hash())
        .map(|h| format!(", calibration hash {h}"))
        .unwrap_or_default();
    ctx.doc.heading(2, "Calibration");
    ctx.doc.paragraph(format!(
        "{} ({}{hash}) against the nominal {}: what the nominal table gets wrong on this arm. \
         The calibrated model's own FK and IK are exact for it (docs/calibrated-arms.md).",
        model.name(),
        c.file,
        c.against.name()
    ));
    let rows = axis_rows(&comparison);
    ctx.doc
        .paragraph("Joint axes at zero angles, against the nominal ones:");
    ctx.doc
        .table(["joint", "tilt (mrad)", "shift (mm)"], rows)?;
    ctx.doc.paragraph(format!(
        "Over {} configurations drawn inside the limits (seed {}; the nominal IK solved {} of \
         their targets):",
        comparison.samples, comparison.seed, comparison.nominal_ik_solved
    ));
    ctx.doc.table(
        [
            "",
            "position median (mm)",
            "position max (mm)",
            "rotation median (mrad)",
            "rotation max (mrad)",
        ],
        spread_rows(&comparison),
    )?;

    let provenance = Provenance {
        experiment: "calibration".into(),
        robots: vec![model.name().to_string(), c.against.name().to_string()],
        seed: Some(c.seed),
        urkin_version: urkin_analysis::run::URKIN_VERSION.to_string(),
    };
    let [jx, jy] = slice.joints;
    let fixed = (0..6)
        .filter(|j| *j != jx && *j != jy)
        .map(|j| format!("q{} = {:.4}", j + 1, slice.at[j]))
        .collect::<Vec<_>>()
        .join(", ");
    let axis = |j: usize| format!("q{} (rad)", j + 1);
    let dir = ctx.dir();
    for (stem, title, pick, what) in [
        (
            SAME_JOINTS_STEM,
            "Nominal TCP off the calibrated TCP, same joints",
            0,
            "how far the nominal model puts the TCP from where this arm has it, for the same \
             joints",
        ),
        (
            NOMINAL_IK_STEM,
            "Calibrated TCP off the target, nominal IK's joints",
            1,
            "how far this arm's TCP lands from a target when it is sent the nominal IK's \
             joints (Algorithm 1 from the cell's configuration); white where the nominal IK \
             has no valid solution",
        ),
    ] {
        let grid = Grid2 {
            xs: xs.clone(),
            ys: ys.clone(),
            values: cells
                .iter()
                .map(|e| Some(1e3 * if pick == 0 { e.0 } else { e.1 }))
                .collect(),
        };
        let opts = HeatmapOptions {
            colorbar_label: "TCP error (mm)".into(),
            equal_aspect: false,
            no_data_label: "no nominal IK solution".into(),
            ..Default::default()
        };
        let labels = Labels::new(title, axis(jx), axis(jy));
        let files = scalar_heatmap(&dir, stem, &labels, &grid, &opts)?;
        ctx.writer.describe_plot(
            &files,
            &format!("calibration map: {what}"),
            Some(provenance.clone()),
        );
        ctx.doc.figure(
            format!(
                "{} against {}: {what} ({fixed}).",
                model.name(),
                c.against.name()
            ),
            &files,
        );
    }
    let mut csv = format!(
        "q{}_rad,q{}_rad,same_joints_tcp_error_mm,nominal_ik_tcp_miss_mm\n",
        jx + 1,
        jy + 1
    );
    let mut i = 0;
    for &y in &ys {
        for &x in &xs {
            let (same, miss) = cells[i];
            let _ = writeln!(csv, "{x},{y},{},{}", same * 1e3, miss * 1e3);
            i += 1;
        }
    }
    ctx.writer.write_file(
        DATA_FILE,
        csv.as_bytes(),
        "calibration maps: the data of both maps (NaN: no nominal IK solution)",
        Some(provenance),
    )?;
    ctx.doc.link(
        format!("The maps' data: {DATA_FILE}"),
        DATA_FILE.to_string(),
    );
    Ok(())
}
