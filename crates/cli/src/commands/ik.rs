//! `urkin ik`: the eight slots of a pose and the selected solution.

use std::fmt::Write;

use serde::Serialize;
use urkin_kinematics::rotation_vector_pose;
use urkin_kinematics::{Joints, WeightedDistance, algorithm2, least_motion};

use crate::args::{IkArgs, Select};
use crate::commands::{ChosenView, to_json};
use crate::inputs::{CliError, load_robot, parse_numbers, profile_name, settings, target_pose};
use crate::markdown::{sci, table, vector};

#[derive(Serialize)]
struct SlotView {
    slot: usize,
    label: String,
    signs: String,
    status: &'static str,
    q: Option<Joints>,
    duplicate_of: Option<usize>,
}

#[derive(Serialize)]
struct Alg2View {
    #[serde(flatten)]
    chosen: Option<ChosenView>,
    found: bool,
    trace: Vec<u8>,
    angles_computed: usize,
}

#[derive(Serialize)]
struct IkView {
    robot: String,
    /// `ur-type-dh` or `calibrated-chain`.
    geometry: &'static str,
    profile: &'static str,
    target: [f64; 6],
    prev: Joints,
    reachable: bool,
    valid_count: usize,
    slots: Vec<SlotView>,
    #[serde(skip_serializing_if = "Option::is_none")]
    alg1: Option<Option<ChosenView>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    alg2: Option<Alg2View>,
}

pub fn run(args: &IkArgs) -> Result<String, CliError> {
    let model = load_robot(&args.robot)?;
    let settings = settings(args.robot.profile);
    let pose = target_pose(args.pose.as_deref(), args.matrix.as_deref())?;
    let previous = parse_numbers::<6>("prev", &args.prev)?;
    if let Some((i, v)) = previous
        .iter()
        .enumerate()
        .find(|(_, v)| v.abs() > urkin_kinematics::MAX_JOINT_ANGLE)
    {
        return Err(CliError::Input(format!(
            "--prev: item {} = {v:e} rad is beyond +-{:.6} rad, the widest joint range",
            i + 1,
            urkin_kinematics::MAX_JOINT_ANGLE
        )));
    }
    let solutions = model.inverse(&pose, &settings)?;
    let target = model.flange_target(&pose)?;

    let slots = solutions
        .slots
        .iter()
        .enumerate()
        .map(|(i, s)| SlotView {
            slot: i,
            label: s.branch.label(),
            signs: s.branch.signs(),
            status: s.status.name(),
            q: s.joints,
            duplicate_of: s.duplicate_of,
        })
        .collect();
    let alg1 = matches!(args.select, Select::All | Select::Alg1).then(|| {
        least_motion(
            &model,
            &solutions,
            &previous,
            &settings,
            &WeightedDistance::UNIT,
        )
        .map(|c| ChosenView::new(&model, c.slot, c.joints, &previous))
    });
    let alg2 = matches!(args.select, Select::All | Select::Alg2).then(|| {
        let outcome = algorithm2(&model, &target, &previous, &settings);
        Alg2View {
            found: outcome.selected.is_some(),
            chosen: outcome
                .selected
                .map(|c| ChosenView::new(&model, c.slot, c.joints, &previous)),
            trace: outcome.trace().iter().map(|s| s.number()).collect(),
            angles_computed: outcome.angles_computed(),
        }
    });
    let view = IkView {
        robot: model.name().to_string(),
        geometry: model.geometry().name(),
        profile: profile_name(args.robot.profile),
        target: rotation_vector_pose(&pose),
        prev: previous,
        reachable: solutions.reachable(),
        valid_count: solutions.valid_count(),
        slots,
        alg1,
        alg2,
    };
    if args.output.json {
        return to_json(&view);
    }
    Ok(markdown(&view))
}

fn chosen_line(out: &mut String, name: &str, chosen: Option<&ChosenView>) {
    match chosen {
        Some(c) => {
            let _ = writeln!(
                out,
                "{name}: slot {} ({}), q = {} rad, diff = {:.6} rad, det J = {} m^3, nearest \
                 singularity {} (margin {:.3e})",
                c.slot,
                c.label,
                vector(&c.q, 6),
                c.diff,
                sci(c.det_m3),
                c.nearest_family,
                c.nearest_margin
            );
        }
        None => {
            let _ = writeln!(out, "{name}: no valid solution");
        }
    }
}

fn markdown(view: &IkView) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Robot {} ({}), profile {}, target p{}, prev {}\n",
        view.robot,
        view.geometry,
        view.profile,
        vector(&view.target, 6),
        vector(&view.prev, 4)
    );
    if !view.reachable {
        let _ = writeln!(out, "The pose is unreachable: q1 has no real solution.\n");
    }
    let rows: Vec<Vec<String>> = view
        .slots
        .iter()
        .map(|s| {
            vec![
                s.slot.to_string(),
                s.label.clone(),
                s.status.to_string(),
                s.q.map_or("-".into(), |q| vector(&q, 6)),
                s.duplicate_of
                    .map_or(String::new(), |d| format!("= slot {d}")),
            ]
        })
        .collect();
    out += &table(&["slot", "branch", "status", "q (rad)", "duplicate"], &rows);
    let _ = writeln!(out, "\n{} valid solutions.\n", view.valid_count);
    if let Some(alg1) = &view.alg1 {
        chosen_line(&mut out, "Algorithm 1", alg1.as_ref());
    }
    if let Some(alg2) = &view.alg2 {
        chosen_line(&mut out, "Algorithm 2", alg2.chosen.as_ref());
        let trace: Vec<String> = alg2.trace.iter().map(u8::to_string).collect();
        let _ = writeln!(
            out,
            "Algorithm 2 trace: {} ({} angles computed)",
            trace.join(" -> "),
            alg2.angles_computed
        );
    }
    out
}
