//! Algorithm 1 vs 2 agreement: maps per slice, the agreement rate against the distance to each
//! singularity family (from the sweeps' summaries, [`urkin_analysis::SweepSummary::by_margin`]),
//! and the analysis crate's agreement and solution-count tables.

use urkin_analysis::Region;
use urkin_analysis::SweepSummary;
use urkin_analysis::summary::{FAMILIES, MARGIN_BIN_EDGES, sweep_tables};

use super::maps::{SliceSet, agreement_map};
use super::{Ctx, ExperimentData, stem_part, summary_table};
use urkin_report::error::Result;
use urkin_report::plots::lines::{LineChartOptions, Series, line_chart};
use urkin_report::style::Labels;

/// Where a margin bin is drawn on the log axis: its geometric centre, `3e-5` for the first bin
/// (which starts at 0) and `1` for the last (open) bin, where margins of exactly 1 fall.
pub fn bin_position(b: usize) -> f64 {
    let lo = MARGIN_BIN_EDGES[b];
    match MARGIN_BIN_EDGES.get(b + 1) {
        Some(hi) if lo > 0.0 => (lo * hi).sqrt(),
        Some(hi) => hi * 0.3,
        None => lo,
    }
}

/// Appends the section.
pub(crate) fn section(
    ctx: &mut Ctx,
    experiments: &[ExperimentData],
    slices: &[SliceSet],
) -> Result<()> {
    if experiments.is_empty() {
        return Ok(());
    }
    ctx.doc.heading(2, "Algorithm 1 vs 2 agreement");
    ctx.doc.paragraph(
        "Algorithm 1 picks, among all valid solutions, the one with the least joint motion from \
         q_prev; Algorithm 2 computes one solution with the paper's finite state machine. They \
         agree when they pick the same slot with the same angles. Maps: green = same choice, \
         orange = different choices, blue or pink = only one of them found a solution.",
    );
    for set in slices {
        let e = set.experiment;
        ctx.doc.heading(
            3,
            format!(
                "Agreement maps: {} ({})",
                e.manifest.robot, e.manifest.experiment
            ),
        );
        for s in &set.slices {
            let files = agreement_map(ctx, e, s)?;
            ctx.doc.figure(
                format!(
                    "{}, slice {} ({}): where Algorithms 1 and 2 choose the same solution \
                     (q_prev = {}).",
                    e.manifest.robot,
                    s.sweep,
                    s.plane,
                    super::data::fmt_q(&e.manifest.previous, 3)
                ),
                &files,
            );
        }
    }
    if !slices.is_empty() {
        ctx.timer.stage("agreement maps");
    }
    ctx.doc
        .heading(3, "Agreement rate against distance to singularity");
    ctx.doc.paragraph(
        "For every sample where at least one algorithm found a solution, the smallest margin \
         of each family over the valid solutions puts it into a margin bin (edges 0, 1e-4, \
         1e-3, 1e-2, 3e-2, 0.1, 0.3, 1); each point is the share of agreeing samples in one \
         bin, drawn at the bin's geometric centre (the first bin at 3e-5, margins of 1 at 1). \
         Bins without samples are left out; the tables below give the counts.",
    );
    for e in experiments {
        let continuous = e
            .experiment
            .sweeps
            .iter()
            .any(|s| !matches!(s.region, Region::Joints(_)));
        if !continuous {
            continue;
        }
        let mut total = SweepSummary::default();
        for r in &e.manifest.sweeps {
            total.merge(&r.summary);
        }
        let series: Vec<Series> = FAMILIES
            .iter()
            .enumerate()
            .map(|(f, name)| {
                let bins = &total.by_margin[f];
                let n: u64 = bins.iter().map(|b| b.compared).sum();
                Series::new(
                    format!("{name} (n = {n})"),
                    bins.iter()
                        .enumerate()
                        .filter(|(_, b)| b.compared > 0)
                        .map(|(k, b)| (bin_position(k), 100.0 * b.agree as f64 / b.compared as f64))
                        .collect(),
                )
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        if series.is_empty() {
            continue;
        }
        let files = line_chart(
            &ctx.dir(),
            &format!("{}-agreement-rate", stem_part(&e.manifest.experiment)),
            &Labels::new(
                format!(
                    "{}: Alg 1 vs 2 agreement by distance to singularity",
                    e.manifest.robot
                ),
                "smallest margin of the family over the valid solutions (-, log scale)",
                "agreement (%)",
            ),
            &series,
            &LineChartOptions {
                log_x: true,
                markers: true,
                y_range: Some((0.0, 105.0)),
            },
        )?;
        ctx.writer.describe_plot(
            &files,
            &format!(
                "agreement rate against margin per family, {}",
                e.manifest.experiment
            ),
            Some(e.provenance.clone()),
        );
        ctx.doc.figure(
            format!(
                "{} ({}, all sweeps together, {} samples compared, {:.1} % agree overall): \
                 agreement rate of Algorithms 1 and 2 against the distance to each singularity \
                 family; n = samples compared per family.",
                e.manifest.robot,
                e.manifest.experiment,
                total.compared,
                100.0 * total.agreement_rate()
            ),
            &files,
        );
    }
    ctx.doc
        .heading(3, "Agreement and solution-count statistics");
    for e in experiments {
        ctx.doc.heading(
            4,
            format!("{} ({})", e.manifest.experiment, e.manifest.robot),
        );
        let tables = sweep_tables(
            &e.manifest
                .sweeps
                .iter()
                .map(|r| (r.sweep.clone(), r.summary.clone()))
                .collect::<Vec<_>>(),
        );
        for t in &tables {
            summary_table(ctx.doc, t)?;
        }
    }
    ctx.timer.stage("agreement charts and tables");
    Ok(())
}
