//! `urkin paper`: the paper's experiment (docs/kinematics.md, section 8) with both algorithms.

use std::fmt::Write;

use serde::Serialize;
use urkin_kinematics::{
    Joints, RobotModel, SolverSettings, WeightedDistance, algorithm2, least_motion,
};
use urkin_kinematics::{PAPER_ROBOT, PAPER_TABLE2};

use crate::args::PaperArgs;
use crate::commands::{ChosenView, to_json};
use crate::inputs::CliError;
use crate::markdown::{table, vector};

/// Margins below this are shown as practically singular, whatever the paper's thresholds accept.
const PRACTICALLY_SINGULAR: f64 = 1e-6;
const M3_TO_MM3: f64 = 1e9;

#[derive(Serialize)]
struct ChoiceView {
    q: Joints,
    det_mm3: f64,
    diff: f64,
    slot: usize,
    label: String,
    margins: urkin_kinematics::Margins,
    nearest_family: &'static str,
    nearest_margin: f64,
    practically_singular: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    trace: Option<Vec<u8>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    angles_computed: Option<usize>,
}

impl ChoiceView {
    fn new(model: &RobotModel, slot: usize, q: Joints, previous: &Joints) -> ChoiceView {
        let c = ChosenView::new(model, slot, q, previous);
        ChoiceView {
            q: c.q,
            det_mm3: c.det_m3 * M3_TO_MM3,
            diff: c.diff,
            slot: c.slot,
            label: c.label,
            margins: c.margins,
            nearest_family: c.nearest_family,
            nearest_margin: c.nearest_margin,
            practically_singular: c.nearest_margin < PRACTICALLY_SINGULAR,
            trace: None,
            angles_computed: None,
        }
    }
}

#[derive(Serialize)]
struct TestView {
    test: usize,
    target: Joints,
    valid_slots: Vec<usize>,
    slot_statuses: Vec<&'static str>,
    alg1: Option<ChoiceView>,
    alg1_angles_computed: usize,
    alg2: Option<ChoiceView>,
    /// Algorithm 2's visited states, also when it found nothing.
    alg2_trace: Vec<u8>,
    alg2_angles_computed: usize,
    /// Both found the same set (or both found none).
    agree: bool,
}

#[derive(Serialize)]
struct PaperView {
    robot: &'static str,
    profile: &'static str,
    prev: Joints,
    tests: Vec<TestView>,
    disagreements: Vec<usize>,
}

fn same_set(a: &Option<ChoiceView>, b: &Option<ChoiceView>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => a.slot == b.slot && a.q == b.q,
        (None, None) => true,
        _ => false,
    }
}

pub fn run(args: &PaperArgs) -> Result<String, CliError> {
    let model = RobotModel::preset(PAPER_ROBOT)?;
    let settings = SolverSettings::PAPER;
    let previous = [0.0; 6];
    let mut tests = Vec::new();
    for (i, q) in PAPER_TABLE2.iter().enumerate() {
        let pose = model.forward(q)?;
        let solutions = model.inverse(&pose, &settings)?;
        let alg1 = least_motion(
            &model,
            &solutions,
            &previous,
            &settings,
            &WeightedDistance::UNIT,
        )
        .map(|c| ChoiceView::new(&model, c.slot, c.joints, &previous));
        let outcome = algorithm2(&model, &model.flange_target(&pose)?, &previous, &settings);
        let trace: Vec<u8> = outcome.trace().iter().map(|s| s.number()).collect();
        let alg2 = outcome.selected.map(|c| {
            let mut view = ChoiceView::new(&model, c.slot, c.joints, &previous);
            view.trace = Some(trace.clone());
            view.angles_computed = Some(outcome.angles_computed());
            view
        });
        tests.push(TestView {
            test: i + 1,
            target: *q,
            valid_slots: solutions.valid().map(|(s, _)| s).collect(),
            slot_statuses: solutions.slots.iter().map(|s| s.status.name()).collect(),
            agree: same_set(&alg1, &alg2),
            alg1,
            alg1_angles_computed: solutions.angles_computed(),
            alg2,
            alg2_trace: trace,
            alg2_angles_computed: outcome.angles_computed(),
        });
    }
    let disagreements = tests.iter().filter(|t| !t.agree).map(|t| t.test).collect();
    let view = PaperView {
        robot: PAPER_ROBOT,
        profile: "paper",
        prev: previous,
        tests,
        disagreements,
    };
    if args.output.json {
        return to_json(&view);
    }
    Ok(markdown(&view))
}

fn cell_q(c: &Option<ChoiceView>) -> String {
    c.as_ref().map_or("no solution".into(), |c| vector(&c.q, 4))
}

fn cell_num(c: &Option<ChoiceView>, f: impl Fn(&ChoiceView) -> String) -> String {
    c.as_ref().map_or("-".into(), f)
}

fn markdown(view: &PaperView) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# The paper's experiment on {} (profile {}, q_prev = 0)\n\nAngles in rad, det J in \
         mm^3 (the paper's unit), diff = eq 48 from q_prev.\n",
        view.robot, view.profile
    );
    let rows: Vec<Vec<String>> = view
        .tests
        .iter()
        .map(|t| {
            vec![
                t.test.to_string(),
                vector(&t.target, 4),
                format!("{:?}", t.valid_slots),
                cell_q(&t.alg1),
                cell_num(&t.alg1, |c| format!("{:.4e}", c.det_mm3)),
                cell_num(&t.alg1, |c| format!("{:.4}", c.diff)),
                cell_q(&t.alg2),
                cell_num(&t.alg2, |c| format!("{:.4e}", c.det_mm3)),
                cell_num(&t.alg2, |c| format!("{:.4}", c.diff)),
                t.alg2_trace
                    .iter()
                    .map(u8::to_string)
                    .collect::<Vec<_>>()
                    .join(" "),
                if t.agree { "yes" } else { "**no**" }.into(),
            ]
        })
        .collect();
    out += "## Chosen sets\n\n";
    out += &table(
        &[
            "test",
            "target q",
            "valid slots",
            "Alg 1 q",
            "Alg 1 det J",
            "Alg 1 diff",
            "Alg 2 q",
            "Alg 2 det J",
            "Alg 2 diff",
            "Alg 2 trace",
            "agree",
        ],
        &rows,
    );
    let disagreements: Vec<String> = view.disagreements.iter().map(usize::to_string).collect();
    let _ = writeln!(
        out,
        "\nThe algorithms disagree on tests: {}\n",
        if disagreements.is_empty() {
            "none".to_string()
        } else {
            disagreements.join(", ")
        }
    );
    out += "## Distance of each chosen set to the singularities\n\n";
    let _ = writeln!(
        out,
        "Margins are dimensionless (|s5|, |s3|, |shoulder term| / (|a2|+|a3|+|d5|)); a set whose \
         nearest margin is below {PRACTICALLY_SINGULAR:e} passes the paper's absolute thresholds \
         but is practically singular.\n"
    );
    let mut rows = Vec::new();
    for t in &view.tests {
        for (name, choice) in [("Alg 1", &t.alg1), ("Alg 2", &t.alg2)] {
            let Some(c) = choice else { continue };
            rows.push(vec![
                t.test.to_string(),
                name.to_string(),
                format!("{} ({})", c.slot, c.label),
                format!("{:.3e}", c.margins.wrist),
                format!("{:.3e}", c.margins.elbow),
                format!("{:.3e}", c.margins.shoulder),
                format!("{} {:.3e}", c.nearest_family, c.nearest_margin),
                if c.practically_singular {
                    "**practically singular**".into()
                } else {
                    String::new()
                },
            ]);
        }
    }
    out += &table(
        &[
            "test",
            "algorithm",
            "slot",
            "wrist",
            "elbow",
            "shoulder",
            "nearest",
            "note",
        ],
        &rows,
    );
    let work: Vec<String> = view
        .tests
        .iter()
        .map(|t| {
            format!(
                "- test {}: Algorithm 1 computed {} angles, Algorithm 2 {} in {} states",
                t.test,
                t.alg1_angles_computed,
                t.alg2_angles_computed,
                t.alg2_trace.len(),
            )
        })
        .collect();
    let _ = writeln!(out, "\n## Work done\n\n{}", work.join("\n"));
    out
}
