//! `urkin sweep` and `urkin merge`: experiments into Parquet files and summary tables.

use std::fmt::Write;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use urkin_analysis::run::{RunOutput, tables_markdown};
use urkin_analysis::{Shard, SweepOptions, merge_shards, parse_experiment, run_experiment};

use crate::args::{MergeArgs, SweepArgs};
use crate::commands::to_json;
use crate::inputs::{CliError, resolve_robot};

#[derive(Serialize)]
struct RunView<'a> {
    out_dir: &'a Path,
    elapsed_s: f64,
    files: &'a [std::path::PathBuf],
    manifest: &'a urkin_analysis::RunManifest,
    tables: &'a [urkin_analysis::paths::SummaryTable],
}

fn print(out: &RunOutput, dir: &Path, elapsed_s: f64, json: bool) -> Result<String, CliError> {
    if json {
        return to_json(&RunView {
            out_dir: dir,
            elapsed_s,
            files: &out.files,
            manifest: &out.manifest,
            tables: &out.tables,
        });
    }
    let m = &out.manifest;
    let title = if m.shard.count == 1 {
        format!("Experiment {} on {}", m.experiment, m.robot)
    } else {
        format!(
            "Experiment {} on {}, shard {} of {}",
            m.experiment, m.robot, m.shard.index, m.shard.count
        )
    };
    let mut text = tables_markdown(&title, &out.tables);
    let _ = writeln!(
        text,
        "Wrote {} files to {} in {elapsed_s:.1} s: {}.",
        out.files.len(),
        dir.display(),
        out.files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(text)
}

pub fn run(args: &SweepArgs) -> Result<String, CliError> {
    let started = Instant::now();
    let text = std::fs::read_to_string(&args.experiment).map_err(|e| {
        CliError::Input(format!(
            "cannot read experiment file {}: {e}",
            args.experiment.display()
        ))
    })?;
    let base = args.experiment.parent().unwrap_or(Path::new(""));
    let experiment = parse_experiment(&text, |name| {
        resolve_robot(name, base).map_err(|e| e.to_string())
    })
    .map_err(|e| CliError::Input(format!("{}: {e}", args.experiment.display())))?;
    let options = SweepOptions {
        threads: args.threads,
        shard: match &args.shard {
            Some(s) => Shard::parse(s)?,
            None => Shard::WHOLE,
        },
        progress: !args.output.json,
        ..SweepOptions::default()
    };
    options.validate()?;
    let out = run_experiment(&experiment, &text, &args.out, &options)?;
    print(
        &out,
        &args.out,
        started.elapsed().as_secs_f64(),
        args.output.json,
    )
}

pub fn merge(args: &MergeArgs) -> Result<String, CliError> {
    let started = Instant::now();
    let out = merge_shards(&args.dir)?;
    print(
        &out,
        &args.dir,
        started.elapsed().as_secs_f64(),
        args.output.json,
    )
}
