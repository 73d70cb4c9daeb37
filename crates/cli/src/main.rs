//! `urkin`: the command-line front end. Parsing and printing only; the work is in the libraries.

mod args;
mod commands;
mod inputs;
mod markdown;

use std::process::ExitCode;

use clap::Parser;

use crate::args::{Cli, Command};

/// Exit code for bad input (a usage error, a malformed number or file, an impossible setting).
const EXIT_BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        // A panic is a bug in urkin; keep the one-line promise even then.
        let message = info.to_string().replace('\n', " ");
        eprintln!("urkin: internal error (please report): {message}");
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            use clap::error::ErrorKind;
            if matches!(
                error.kind(),
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
            ) {
                print!("{error}");
                return ExitCode::SUCCESS;
            }
            let rendered = error.to_string();
            let first = rendered.lines().next().unwrap_or("invalid arguments");
            eprintln!("urkin: {}", first.trim_start_matches("error: "));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let result = match &cli.command {
        Command::Robots(a) => commands::robots::run(a),
        Command::Fk(a) => commands::fk::run(a),
        Command::Ik(a) => commands::ik::run(a),
        Command::Paper(a) => commands::paper::run(a),
        Command::Plan(a) => commands::plan::run(a),
        Command::Sweep(a) => commands::sweep::run(a),
        Command::Merge(a) => commands::sweep::merge(a),
        Command::Report(a) => commands::report::run(a),
    };
    match result {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("urkin: {}", error.to_string().replace('\n', " "));
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}
