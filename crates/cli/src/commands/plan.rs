//! `urkin plan`: a path file into a timed trajectory, its report, and an optional export.

use std::fmt::Write;
use std::path::Path;

use urkin_export::{Format, check_format, write_plan};
use urkin_formats::parse_path_file;
use urkin_planner::settings::{CB3_PRESETS, same_arm_preset};
use urkin_planner::{PlanReport, PlanSettings, Strategy, plan};

use crate::args::{FormatArg, PlanArgs, StrategyArg};
use crate::commands::to_json;
use crate::inputs::{CliError, refuse_output_over_inputs, resolve_robot, robot_file};
use crate::markdown::table;

pub fn run(args: &PlanArgs) -> Result<String, CliError> {
    let text = std::fs::read_to_string(&args.path).map_err(|e| {
        CliError::Input(format!(
            "cannot read path file {}: {e}",
            args.path.display()
        ))
    })?;
    let base = args.path.parent().unwrap_or(Path::new(""));
    let mut inputs = vec![args.path.clone()];
    let (definition, file_settings) = parse_path_file(&text, |name| {
        inputs.extend(robot_file(name, base));
        resolve_robot(name, base).map_err(|e| e.to_string())
    })
    .map_err(|e| CliError::Input(format!("{}: {e}", args.path.display())))?;
    if let Some(out) = &args.out {
        refuse_output_over_inputs("--out", out, &inputs)?;
    }
    let mut settings = PlanSettings::from_file(&definition.model, &file_settings);
    if let Some(strategy) = args.strategy {
        settings.strategy = match strategy {
            StrategyArg::Alg1 => Strategy::Alg1,
            StrategyArg::Alg2 => Strategy::Alg2,
            StrategyArg::Optimal => Strategy::Optimal,
        };
    }
    settings.allow_jumps = args.allow_jumps;
    if let Some(rate) = args.rate {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(CliError::Input(format!(
                "--rate {rate} must be a positive number of Hz"
            )));
        }
        settings.controller_period = 1.0 / rate;
    }
    // Choose the export format before planning, so a bad --out fails fast.
    let export = match &args.out {
        Some(out) => Some((out, export_format(out, args.format)?)),
        None => None,
    };
    if let Some((out, format)) = export {
        // Refused before planning (URScript for a Techman arm).
        check_format(&definition.model, format)
            .map_err(|e| CliError::Input(format!("{}: {e}", out.display())))?;
    }
    let plan = plan(&definition, &settings)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.path.display())))?;
    // Only a Universal Robots arm gets here with URScript (a mapped model was refused above).
    if let Some((_, Format::UrScript)) = export
        && let Some(arm) = same_arm_preset(&definition.model)
    {
        let cycle = PlanSettings::defaults_for(&definition.model).controller_period;
        // 1% of slack: a rate of 499.9 Hz is the user's rounding, not a faster replay.
        if settings.controller_period < 0.99 * cycle {
            eprintln!(
                "urkin: warning: servoj every {} s is shorter than the {cycle} s cycle of the \
                 {} controller ({} arm); it cannot replay more than one sample per cycle, so the \
                 script will not keep the planned timing",
                settings.controller_period,
                if CB3_PRESETS.contains(&arm.name) {
                    "CB3"
                } else {
                    "e-Series"
                },
                arm.name
            );
        }
    }
    if let Some((out, format)) = export {
        write_plan(out, format, &plan)?;
    }
    if !plan.report.jumps.is_empty() {
        eprintln!(
            "urkin: warning: {} jump(s) kept because of --allow-jumps; the first after sample {}",
            plan.report.jumps.len(),
            plan.report.jumps[0].sample
        );
    }
    if args.output.json {
        return to_json(&plan.report);
    }
    let mut out = markdown(&plan.report);
    if let Some(path) = &args.out {
        let _ = writeln!(out, "\nWrote {}.", path.display());
    }
    Ok(out)
}

fn export_format(out: &Path, format: Option<FormatArg>) -> Result<Format, CliError> {
    match format {
        Some(FormatArg::Csv) => Ok(Format::Csv),
        Some(FormatArg::Parquet) => Ok(Format::Parquet),
        Some(FormatArg::Mcap) => Ok(Format::Mcap),
        Some(FormatArg::Urscript) => Ok(Format::UrScript),
        None => Format::from_path(out).ok_or_else(|| {
            CliError::Input(format!(
                "--out {}: unknown extension; use .csv, .parquet, .mcap or .script, or --format",
                out.display()
            ))
        }),
    }
}

pub fn markdown(r: &PlanReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "Plan for {} with strategy {}\n", r.robot, r.strategy);
    let rows: Vec<Vec<String>> = r.summary_rows().into_iter().map(Vec::from).collect();
    out += &table(&["", "value"], &rows);
    if !r.jumps.is_empty() {
        out += "\nJumps:\n\n";
        // Only a timed plan has exported samples inside its jumps to measure.
        let played = r.trajectory_samples > 0;
        let rows: Vec<Vec<String>> = r
            .jumps
            .iter()
            .map(|j| {
                let mut row = vec![
                    format!("{} -> {}", j.sample, j.end_sample),
                    j.segment.to_string(),
                    format!("{:?}", j.joints),
                    format!("{:.4}", j.size_rad),
                    j.cause.describe(),
                ];
                if played {
                    row.push(format!("{:.1}", j.path_deviation_m * 1e3));
                    row.push(format!("{:.1}", j.orientation_deviation_rad * 1e3));
                }
                row
            })
            .collect();
        let mut header = vec!["samples", "segment", "joints", "size (rad)", "cause"];
        if played {
            header.extend(["off path inside (mm)", "turned inside (mrad)"]);
        }
        out += &table(&header, &rows);
    }
    if !r.branch_changes.is_empty() {
        out += "\nBranch changes:\n\n";
        let rows: Vec<Vec<String>> = r
            .branch_changes
            .iter()
            .map(|b| {
                vec![
                    b.sample.to_string(),
                    b.segment.to_string(),
                    format!("{} -> {}", b.from, b.to),
                    format!("{:?}", b.joints),
                    format!("{:.4}", b.size_rad),
                    format!("{} {:.1e}", b.nearest_family.name(), b.margin),
                    if b.continuous { "yes" } else { "no" }.into(),
                ]
            })
            .collect();
        out += &table(
            &[
                "sample",
                "segment",
                "slots",
                "joints",
                "size (rad)",
                "nearest singularity",
                "continuous",
            ],
            &rows,
        );
    }
    out
}
