//! Random-path statistics per IK selection strategy: histograms of the largest joint step, the
//! jump sizes and the joint travel per path, and the analysis crate's summary tables; read back
//! from `paths.parquet`.

use urkin_analysis::PathColumn;
use urkin_analysis::paths::path_summary;
use urkin_analysis::run::PATHS_FILE;

use super::data::{Frame, read_parquet};
use super::{Ctx, ExperimentData, stem_part, summary_table};
use urkin_report::error::Result;
use urkin_report::plots::histogram::{HistogramOptions, Sample, grouped_histogram, uniform_bins};
use urkin_report::style::Labels;

/// Edges from 0 to a round number above the largest value, in `n` bins.
fn bins_to(max: f64, n: usize) -> Vec<f64> {
    let top = if max.is_finite() && max > 0.0 {
        let mag = 10f64.powf(max.log10().floor());
        let mut top = mag;
        for m in [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0] {
            top = m * mag;
            if top >= max * 1.0001 {
                break;
            }
        }
        top
    } else {
        1.0
    };
    uniform_bins(0.0, top, n)
}

/// One histogram figure: stem suffix, data, title, x label, caption.
struct Histo<'a> {
    what: &'a str,
    samples: &'a [Sample],
    title: String,
    x: String,
    caption: String,
}

/// Appends the section for every experiment with random-path statistics.
pub(crate) fn section(ctx: &mut Ctx, experiments: &[ExperimentData]) -> Result<()> {
    let with_paths: Vec<&ExperimentData> = experiments
        .iter()
        .filter(|e| e.manifest.paths_file.is_some())
        .collect();
    if with_paths.is_empty() {
        return Ok(());
    }
    ctx.doc.heading(2, "Path statistics per strategy");
    ctx.doc.paragraph(
        "Random straight-line (LIN) paths from random start configurations well away from \
         singularities, each planned with the three IK selection strategies: alg1 (least joint \
         motion per sample), alg2 (the paper's FSM) and optimal (the least-cost branch sequence \
         over the whole path). A jump is a joint change between consecutive path samples that \
         refinement could not remove (a branch switch or a pass through a singularity).",
    );
    for e in with_paths {
        let path = e.dir.join(PATHS_FILE);
        let cols: Vec<String> = PathColumn::all()
            .into_iter()
            .map(PathColumn::name)
            .collect();
        let df = read_parquet(&path, &cols)?;
        let f = Frame {
            frame: &df,
            file: &path,
        };
        let strategy = f.str(&PathColumn::Strategy.name())?;
        let planned = f.bool(&PathColumn::Planned.name())?;
        let jumps = f.u32(&PathColumn::Jumps.name())?;
        let step = f.f64(&PathColumn::LargestJointStep.name())?;
        let jump = f.f64(&PathColumn::LargestJump.name())?;
        let travel = f.f64(&PathColumn::Travel.name())?;
        let mut names: Vec<String> = Vec::new();
        for s in &strategy {
            if !names.contains(s) {
                names.push(s.clone());
            }
        }
        let sample = |pick: &dyn Fn(usize) -> Option<f64>| -> Vec<Sample> {
            names
                .iter()
                .map(|n| {
                    Sample::new(
                        n.clone(),
                        (0..df.height())
                            .filter(|&r| strategy[r] == *n && planned[r])
                            .filter_map(pick)
                            .collect(),
                    )
                })
                .collect()
        };
        let steps = sample(&|r| step[r]);
        let jump_sizes = sample(&|r| {
            if jumps[r].unwrap_or(0) > 0 {
                jump[r]
            } else {
                None
            }
        });
        let travels = sample(&|r| travel[r]);
        let max = |s: &[Sample]| {
            s.iter()
                .flat_map(|s| s.values.iter().copied())
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
        };
        let m = &e.manifest;
        let count = e.experiment.paths.as_ref().map_or(0, |p| p.count);
        ctx.doc.heading(
            3,
            format!("{} on {} ({count} paths)", m.experiment, m.robot),
        );
        let base = stem_part(&m.experiment);
        let figures: [Histo; 3] = [
            Histo {
                what: "largest-step",
                samples: &steps,
                title: "largest joint step per path".to_string(),
                x: "largest change of any joint between consecutive path samples, jumps excluded (rad)"
                    .to_string(),
                caption: "Largest joint step per planned path (between consecutive path samples after \
                 refinement, jumps excluded); small and similar for every strategy when \
                 refinement works."
                    .to_string(),
            },
            Histo {
                what: "jumps",
                samples: &jump_sizes,
                title: "joint jump size (paths with jumps)".to_string(),
                x: "largest joint change across a jump (rad)".to_string(),
                caption: "Size of the largest jump of every planned path that has one (n = paths with \
                 jumps; a jump of about pi is a wrist flip, 2 pi a winding change)."
                    .to_string(),
            },
            Histo {
                what: "travel",
                samples: &travels,
                title: "joint travel per path".to_string(),
                x: "sum over joints of the joint travel along the path (rad)".to_string(),
                caption: "Total joint travel per planned path; the optimal strategy minimises it over the \
                 whole path."
                    .to_string(),
            },
        ];
        for Histo {
            what,
            samples,
            title,
            x,
            caption,
        } in figures
        {
            if samples.iter().all(|s| s.values.is_empty()) {
                ctx.doc.paragraph(format!(
                    "No planned path has a {}, so there is no histogram of it.",
                    if what == "jumps" { "jump" } else { what }
                ));
                continue;
            }
            let files = grouped_histogram(
                &ctx.dir(),
                &format!("{base}-paths-{what}"),
                &Labels::new(format!("{}: {title}", m.robot), x, "paths"),
                &bins_to(max(samples), 20),
                samples,
                &HistogramOptions { log_y: false },
            )?;
            ctx.writer.describe_plot(
                &files,
                &format!("histogram of the {title} per strategy, {}", m.experiment),
                Some(e.provenance.clone()),
            );
            ctx.doc.figure(format!("{}: {caption}", m.robot), &files);
        }
        let summary = path_summary(&df)
            .map_err(|err| super::stage_err(format!("summarising {}", path.display()), err))?;
        for t in &summary.tables {
            summary_table(ctx.doc, t)?;
        }
    }
    ctx.timer.stage("path statistics");
    Ok(())
}
