//! `urkin sweep` and `urkin merge`: experiments into Parquet files and summary tables.

use std::fmt::Write;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use urkin_analysis::run::{RunOutput, tables_markdown};
use urkin_analysis::{Shard, SweepOptions, merge_shards, run_experiment};
use urkin_formats::parse_experiment;

use crate::args::{MergeArgs, SweepArgs};
use crate::commands::to_json;
use crate::inputs::{CliError, resolve_robot, robot_file, same_file};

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
    let mut models = Vec::new();
    let experiment = parse_experiment(&text, |name| {
        models.extend(robot_file(name, base));
        resolve_robot(name, base).map_err(|e| e.to_string())
    })
    .map_err(|e| CliError::Input(format!("{}: {e}", args.experiment.display())))?;
    refuse_inputs_among_outputs(&args.out, &args.experiment, &models)?;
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

/// Refuses a run whose output directory holds one of its input files under a name the run
/// writes (`*.parquet`, `summary*.md`, `run*.json`, `experiment.toml`), which the run would
/// replace. The experiment file may be the `experiment.toml` of an earlier run in that
/// directory: the run writes back the same text.
fn refuse_inputs_among_outputs(
    out_dir: &Path,
    experiment: &Path,
    models: &[std::path::PathBuf],
) -> Result<(), CliError> {
    let Ok(out_dir) = std::fs::canonicalize(out_dir) else {
        return Ok(()); // a new directory holds no input
    };
    let written_by_the_run = |name: &str| {
        name.ends_with(".parquet")
            || (name.starts_with("summary") && name.ends_with(".md"))
            || (name.starts_with("run") && name.ends_with(".json"))
            || name == "experiment.toml"
    };
    let inputs = std::iter::once(experiment).chain(models.iter().map(|m| m.as_path()));
    for input in inputs {
        let Ok(path) = std::fs::canonicalize(input) else {
            continue;
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let rewritten_as_is = name == "experiment.toml" && same_file(&path, experiment);
        if path.parent() == Some(out_dir.as_path()) && written_by_the_run(&name) && !rewritten_as_is
        {
            return Err(CliError::Input(format!(
                "--out {}: the input file {} is in the output directory under a name the run \
                 writes; it would be replaced (move the input or choose another --out)",
                out_dir.display(),
                input.display()
            )));
        }
    }
    Ok(())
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
