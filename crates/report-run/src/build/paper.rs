//! The paper's experiment: pose-by-pose tables of every `joints` sweep (up to
//! [`MAX_POSES`] poses), read back from its Parquet file. For `experiments/paper-poses.toml` this
//! is the table `urkin paper` prints: the set each algorithm chose, det J, diff, Algorithm 2's
//! trace, the margins and whether they agree.

use urkin_analysis::Region;
use urkin_analysis::schema::{Alg, SweepColumn};
use urkin_kinematics::{Branch, SLOT_COUNT};

use super::data::{Frame, fmt_q, read_sweep};
use super::{Ctx, ExperimentData};
use urkin_report::error::Result;

/// Joint-list sweeps with more poses than this get no pose-by-pose table.
pub const MAX_POSES: usize = 60;

/// m^3 to mm^3, the paper's unit of det J.
const M3_TO_MM3: f64 = 1e9;

/// One algorithm's choice at one pose.
struct Choice {
    slot: u32,
    q: [f64; 6],
    diff: f64,
    det: f64,
    margins: [f64; 3],
}

/// Appends the section (nothing when no experiment has a short `joints` sweep).
pub(crate) fn section(ctx: &mut Ctx, experiments: &[ExperimentData]) -> Result<()> {
    let mut first = true;
    for e in experiments {
        for (sweep, record) in e.experiment.sweeps.iter().zip(&e.manifest.sweeps) {
            let Region::Joints(targets) = &sweep.region else {
                continue;
            };
            if targets.len() > MAX_POSES {
                continue;
            }
            if first {
                ctx.doc.heading(2, "The paper's experiment: pose by pose");
                ctx.doc.paragraph(
                    "Each row is one target pose (the FK of the joint vector given) solved with \
                     both selection algorithms from q_prev. Algorithm 1 computes all eight \
                     solutions and picks the one nearest q_prev (eq 48); Algorithm 2 follows the \
                     finite state machine and computes one. 'agree' means the same slot with the \
                     same angles, or both found none. For paper-poses on ur5-paper this is the \
                     experiment of the paper's section 8 (as `urkin paper` prints it).",
                );
                first = false;
            }
            table(ctx, e, &sweep.name, targets, record)?;
        }
    }
    if !first {
        ctx.timer.stage("paper tables");
    }
    Ok(())
}

fn table(
    ctx: &mut Ctx,
    e: &ExperimentData,
    sweep: &str,
    targets: &[[f64; 6]],
    record: &urkin_analysis::SweepRecord,
) -> Result<()> {
    let mut cols: Vec<String> = [
        SweepColumn::Sample,
        SweepColumn::ValidCount,
        SweepColumn::Slot(Alg::One),
        SweepColumn::Diff(Alg::One),
        SweepColumn::Slot(Alg::Two),
        SweepColumn::Diff(Alg::Two),
        SweepColumn::Trace,
        SweepColumn::Agree,
    ]
    .map(SweepColumn::name)
    .to_vec();
    for alg in [Alg::One, Alg::Two] {
        cols.extend((0..6).map(|j| SweepColumn::Joint(alg, j).name()));
    }
    for s in 0..SLOT_COUNT {
        cols.extend(per_slot_columns(s).map(SweepColumn::name));
    }
    let (df, path) = read_sweep(&e.dir, record, &cols)?;
    let f = Frame {
        frame: &df,
        file: &path,
    };
    let sample = f.u64(&SweepColumn::Sample.name())?;
    // Sample numbers index the targets and are printed one-based: anything outside the run's
    // range would give a wrong row (or overflow), so it is an error like any corrupt value.
    if let Some((row, s)) = sample.iter().enumerate().find_map(|(r, s)| {
        s.filter(|&s| s < record.range.0 || s >= record.range.1)
            .map(|s| (r, s))
    }) {
        return Err(f.bad_value(
            &SweepColumn::Sample.name(),
            row,
            s,
            &format!(
                "is outside the run's samples {}..{}",
                record.range.0, record.range.1
            ),
        ));
    }
    let valid = f.u32_at_most(
        &SweepColumn::ValidCount.name(),
        SLOT_COUNT as u32,
        "is not a solution count",
    )?;
    let trace = f.str(&SweepColumn::Trace.name())?;
    let agree = f.bool(&SweepColumn::Agree.name())?;
    let mut per_slot = Vec::new();
    for s in 0..SLOT_COUNT {
        let mut v = Vec::new();
        for column in per_slot_columns(s) {
            v.push(f.f64(&column.name())?);
        }
        per_slot.push(v);
    }
    let mut choices: Vec<Vec<Option<Choice>>> = Vec::new();
    for alg in [Alg::One, Alg::Two] {
        // Checked: the slot indexes the per-slot columns below.
        let slot = f.slot(&SweepColumn::Slot(alg).name())?;
        let diff = f.f64(&SweepColumn::Diff(alg).name())?;
        let q: Vec<Vec<Option<f64>>> = (0..6)
            .map(|j| f.f64(&SweepColumn::Joint(alg, j).name()))
            .collect::<Result<_>>()?;
        choices.push(
            (0..df.height())
                .map(|r| {
                    let s = slot[r]?;
                    let at = |k: usize| per_slot[s as usize][k][r].unwrap_or(f64::NAN);
                    Some(Choice {
                        slot: s,
                        q: std::array::from_fn(|j| q[j][r].unwrap_or(f64::NAN)),
                        diff: diff[r].unwrap_or(f64::NAN),
                        det: at(0),
                        margins: [at(1), at(2), at(3)],
                    })
                })
                .collect(),
        );
    }
    let m = &e.manifest;
    ctx.doc.heading(
        3,
        format!(
            "{} / {} on {} (profile {}, q_prev = {})",
            m.experiment,
            sweep,
            m.robot,
            m.profile,
            fmt_q(&m.previous, 4)
        ),
    );
    let q_cell = |c: &Option<Choice>| match c {
        Some(c) => format!(
            "slot {} ({}): {}",
            c.slot,
            Branch::of_slot(c.slot as usize).label(),
            fmt_q(&c.q, 4)
        ),
        None => "no solution".into(),
    };
    let mut rows = Vec::new();
    let mut disagree = Vec::new();
    for r in 0..df.height() {
        let i = sample[r].unwrap_or(r as u64) as usize;
        let test = (i + 1).to_string();
        if !agree[r] {
            disagree.push(test.clone());
        }
        rows.push(vec![
            test,
            targets.get(i).map_or("-".into(), |q| fmt_q(q, 4)),
            valid[r].unwrap_or(0).to_string(),
            q_cell(&choices[0][r]),
            q_cell(&choices[1][r]),
            if agree[r] { "yes" } else { "NO" }.into(),
        ]);
    }
    ctx.doc
        .paragraph("Sets chosen (angles in rad; slot = IK branch, shoulder/wrist/elbow signs):");
    ctx.doc.table(
        [
            "test",
            "target q (rad)",
            "valid solutions",
            "Algorithm 1 choice",
            "Algorithm 2 choice",
            "agree",
        ],
        rows,
    )?;
    let num = |c: &Option<Choice>, g: &dyn Fn(&Choice) -> String| c.as_ref().map_or("-".into(), g);
    let det = |c: &Choice| format!("{:.4e}", c.det * M3_TO_MM3);
    let diff = |c: &Choice| format!("{:.4}", c.diff);
    let margins = |c: &Choice| {
        format!(
            "{:.3e} / {:.3e} / {:.3e}",
            c.margins[0], c.margins[1], c.margins[2]
        )
    };
    let rows = (0..df.height())
        .map(|r| {
            let (a, b) = (&choices[0][r], &choices[1][r]);
            vec![
                (sample[r].unwrap_or(r as u64) + 1).to_string(),
                num(a, &det),
                num(a, &diff),
                num(a, &margins),
                num(b, &det),
                num(b, &diff),
                num(b, &margins),
                trace[r].clone(),
            ]
        })
        .collect::<Vec<_>>();
    ctx.doc.paragraph(
        "det J (eq 46) in mm^3 (the paper's unit), diff = eq 48 distance from q_prev (rad), \
         margins wrist / elbow / shoulder (dimensionless, 0 = singular), and the states \
         Algorithm 2's FSM visited:",
    );
    ctx.doc.table(
        [
            "test",
            "Alg 1 det J (mm^3)",
            "Alg 1 diff",
            "Alg 1 margins w / e / s",
            "Alg 2 det J (mm^3)",
            "Alg 2 diff",
            "Alg 2 margins w / e / s",
            "Alg 2 trace",
        ],
        rows,
    )?;
    ctx.doc.paragraph(if disagree.is_empty() {
        "The algorithms agree on every pose.".to_string()
    } else {
        format!("The algorithms disagree on tests {}.", disagree.join(", "))
    });
    Ok(())
}

/// Slot `s`'s det J and its wrist, elbow and shoulder margins, in the order the table reads them.
fn per_slot_columns(s: usize) -> [SweepColumn; 4] {
    [
        SweepColumn::Det(s),
        SweepColumn::Margin(0, s),
        SweepColumn::Margin(1, s),
        SweepColumn::Margin(2, s),
    ]
}
