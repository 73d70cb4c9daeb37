//! The example trajectory: the set's path file planned with its own settings, exported as CSV,
//! MCAP and (for a Universal Robots arm, whose joint map is the identity) URScript into
//! `trajectory/`, with joint position, velocity, acceleration and jerk against their limits over
//! time and the TCP path.

use urkin_export::{Format, check_format, write_plan};
use urkin_planner::{PlanSettings, plan};

use super::data::fmt_q;
use super::{Ctx, stage_err};
use crate::set::SetTrajectory;
use urkin_report::error::{ReportError, Result};
use urkin_report::output::Provenance;
use urkin_report::plots::joints::{JointSeries, joint_panels};
use urkin_report::plots::tcp_path::tcp_path;
use urkin_report::style::Labels;

/// Joint-panel plots draw at most this many samples per joint (evenly thinned, ends kept;
/// the limit-violation markers use every sample's value at the drawn times).
pub const MAX_PLOTTED_SAMPLES: usize = 3000;

/// Appends the section.
pub(crate) fn section(ctx: &mut Ctx, t: &SetTrajectory) -> Result<()> {
    let settings = PlanSettings::from_file(&t.definition.model, &t.settings);
    let planned =
        plan(&t.definition, &settings).map_err(|e| stage_err(format!("planning {}", t.file), e))?;
    ctx.timer.stage(format!("plan {}", t.stem));
    let model = &planned.model;
    let provenance = Provenance {
        experiment: format!("trajectory {}", t.stem),
        robots: vec![model.name().to_string()],
        seed: None,
        urkin_version: urkin_analysis::run::URKIN_VERSION.to_string(),
    };
    let dir = ctx.dir().join("trajectory");
    std::fs::create_dir_all(&dir).map_err(|e| ReportError::io(&dir, e))?;
    let mut exported = Vec::new();
    let mut kinds = Vec::new();
    // URScript is written for Universal Robots arms only (`check_format`).
    for (format, kind, what) in [
        (Format::Csv, "CSV", "CSV (one row per controller sample)"),
        (Format::Mcap, "MCAP", "MCAP (Foxglove JSON schemas)"),
        (Format::UrScript, "URScript", "URScript (servoj replay)"),
    ]
    .into_iter()
    .filter(|(format, _, _)| check_format(model, *format).is_ok())
    {
        let name = format!("{}.{}", t.stem, format.extension());
        write_plan(&dir.join(&name), format, &planned)
            .map_err(|e| stage_err(format!("exporting {name}"), e))?;
        let rel = format!("trajectory/{name}");
        ctx.writer.describe(
            rel.clone(),
            format!("example trajectory {}: {what}", t.stem),
            Some(provenance.clone()),
        );
        exported.push((rel, what));
        kinds.push(kind);
    }
    ctx.timer
        .stage(format!("export {} ({})", t.stem, kinds.join(", ")));

    let r = &planned.report;
    ctx.doc.heading(2, "Example trajectory");
    ctx.doc.paragraph(format!(
        "{} planned on {} with strategy {} (start q = {} rad) into a {} trajectory at the \
         controller period of {} s, then exported.",
        t.file,
        r.robot,
        r.strategy,
        fmt_q(&t.definition.start, 4),
        if r.max_jerk.is_some() {
            "jerk-limited, near time-optimal"
        } else {
            "time-optimal (acceleration-limited)"
        },
        r.controller_period_s
    ));
    ctx.doc.table(
        ["", "value"],
        r.summary_rows()
            .into_iter()
            .map(Vec::from)
            .collect::<Vec<Vec<String>>>(),
    )?;
    for (rel, what) in &exported {
        ctx.doc.link(format!("{}: {what}", rel), rel.clone());
    }

    // Thinned samples for the plots.
    let samples = &planned.trajectory.samples;
    let n = samples.len();
    let stride = n.div_ceil(MAX_PLOTTED_SAMPLES).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    let times: Vec<f64> = idx.iter().map(|&i| samples[i].t).collect();
    let names = model.joint_names().clone();
    let limits = model.limits();
    let stem = super::stem_part(&t.stem);
    // Value i spans samples i - 2 ..= i + 1 (half a period before sample i's time).
    let jerk = planned.trajectory.jerk();
    let panels: [(&str, &str, String, String); 4] = [
        (
            "q",
            "position (rad)",
            "joint positions".to_string(),
            "Joint positions over time against the model's position limits (dashed red); a \
             limit farther than 1 rad and twice the joint's range of motion from the motion \
             (UR arms turn +-2 pi) is given in the panel title instead, so the motion stays \
             readable."
                .to_string(),
        ),
        (
            "qd",
            "velocity (rad/s)",
            "joint velocities".to_string(),
            "Joint velocities over time against the velocity limits the plan was timed with \
             (dashed red)."
                .to_string(),
        ),
        (
            "qdd",
            "acceleration (rad/s^2)",
            "joint accelerations".to_string(),
            "Joint accelerations over time against the acceleration limits the plan was timed \
             with (dashed red)."
                .to_string(),
        ),
        (
            "jerk",
            "jerk (rad/s^3)",
            "joint jerk".to_string(),
            format!(
                "Joint jerk over time by finite differences of the exported positions (the third \
                 difference of four consecutive samples over the period cubed, at rest before \
                 and after){}.",
                if r.max_jerk.is_some() {
                    " against the jerk limits the plan was timed with (dashed red)"
                } else {
                    "; the plan was timed without a jerk limit"
                }
            ),
        ),
    ];
    for (k, (what, unit, title, caption)) in panels.iter().enumerate() {
        let joints: Vec<JointSeries> = (0..6)
            .map(|j| {
                let values: Vec<f64> = idx
                    .iter()
                    .map(|&i| match k {
                        0 => samples[i].q[j],
                        1 => samples[i].qd[j],
                        2 => samples[i].qdd[j],
                        _ => jerk[i][j],
                    })
                    .collect();
                let lim = match k {
                    0 => (limits.lower[j], limits.upper[j]),
                    1 => (-r.max_velocity[j], r.max_velocity[j]),
                    2 => (-r.max_acceleration[j], r.max_acceleration[j]),
                    _ => match &r.max_jerk {
                        Some(limit) => (-limit[j], limit[j]),
                        None => (f64::NAN, f64::NAN),
                    },
                };
                let name = format!("joint {} ({})", j + 1, names[j]);
                if k == 3 && r.max_jerk.is_none() {
                    JointSeries {
                        name,
                        values,
                        limits: None,
                    }
                } else if k == 0 && off_scale(&values, lim) {
                    JointSeries {
                        name: format!("{name}, limits [{:.2}, {:.2}] rad off scale", lim.0, lim.1),
                        values,
                        limits: None,
                    }
                } else {
                    JointSeries {
                        name,
                        values,
                        limits: Some(lim),
                    }
                }
            })
            .collect();
        let files = joint_panels(
            &ctx.dir(),
            &format!("{stem}-{what}"),
            &Labels::new(
                format!("{} on {}: {title}", t.stem, r.robot),
                "time (s)",
                *unit,
            ),
            &times,
            &joints,
        )?;
        ctx.writer.describe_plot(
            &files,
            &format!("example trajectory {}: {title} against limits", t.stem),
            Some(provenance.clone()),
        );
        ctx.doc.figure(caption.clone(), &files);
    }
    let points: Vec<[f64; 3]> = idx
        .iter()
        .map(|&i| {
            let p = samples[i].tcp.translation.vector;
            [p[0], p[1], p[2]]
        })
        .collect();
    let files = tcp_path(
        &ctx.dir(),
        &format!("{stem}-tcp"),
        &format!("{} on {}: TCP path", t.stem, r.robot),
        "world",
        &points,
    )?;
    ctx.writer.describe_plot(
        &files,
        &format!("example trajectory {}: TCP path", t.stem),
        Some(provenance),
    );
    ctx.doc.figure(
        "The TCP path seen from above (x-y) and from the side (x-z), start and end marked.",
        &files,
    );
    ctx.timer.stage(format!("trajectory plots {}", t.stem));
    Ok(())
}

/// Whether both position limits are far from the motion: more than `max(1 rad, 2 x range)`.
fn off_scale(values: &[f64], (lo, hi): (f64, f64)) -> bool {
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let margin = (2.0 * (max - min)).max(1.0);
    min - lo > margin && hi - max > margin
}
