//! `urkin report`: a report set (default: the built-in one) into a report directory with plots,
//! tables, index.md, index.html and manifest.json, written atomically.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use urkin_report_run::{BuildOptions, SetSource, build_report, load_set};

use crate::args::ReportArgs;
use crate::commands::to_json;
use crate::inputs::{CliError, resolve_robot};

fn resolver(name: &str, base: &Path) -> Result<urkin_kinematics::RobotModel, String> {
    resolve_robot(name, base).map_err(|e| e.to_string())
}

pub fn run(args: &ReportArgs) -> Result<String, CliError> {
    if args.threads == Some(0) || args.threads.is_some_and(|t| t > 1024) {
        return Err(CliError::Input(format!(
            "--threads {}: give 1 to 1024",
            args.threads.unwrap_or(0)
        )));
    }
    let source = match &args.set {
        Some(p) => SetSource::File(p.clone()),
        None => SetSource::Default,
    };
    let set = load_set(&source, &resolver)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(&set.name));
    let mut command = String::from("urkin report");
    for a in std::env::args().skip(2) {
        command.push(' ');
        command.push_str(&a);
    }
    let outcome = build_report(
        &set,
        &BuildOptions {
            out: out.clone(),
            from: args.from.clone(),
            threads: args.threads,
            resolve_robot: &resolver,
            command: Some(command),
        },
    )?;
    if args.output.json {
        return to_json(&outcome);
    }
    let mut text = String::new();
    let files = &outcome.manifest.files;
    let count = |kind: &str| files.iter().filter(|f| f.kind == kind).count();
    let bytes: u64 = files.iter().map(|f| f.bytes).sum();
    let _ = writeln!(
        text,
        "# Report {} ({})\n\nWrote {} files ({} PNG, {} SVG, {:.1} MB) to {} in {:.1} s.\n",
        set.name,
        set.title,
        files.len() + 1,
        count("png"),
        count("svg"),
        bytes as f64 / 1e6,
        out.display(),
        outcome.total_seconds
    );
    text += "| stage | wall time (s) |\n|---|---|\n";
    for s in &outcome.stages {
        let _ = writeln!(text, "| {} | {:.2} |", s.stage, s.seconds);
    }
    let _ = writeln!(
        text,
        "\nOpen {} (or read {}); manifest.json lists every file with its provenance.",
        outcome.index_html.display(),
        out.join("index.md").display()
    );
    Ok(text)
}
