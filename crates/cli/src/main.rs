//! `urkin`: the command-line front end. Parsing and printing only; the work is in the libraries.
// The argument docs are clap's help text, where `<name>` stands for a value, not an HTML tag.
#![allow(rustdoc::invalid_html_tags)]

mod args;
mod commands;
mod inputs;
mod markdown;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

use crate::args::{Cli, Command};

/// Exit code for bad input (a usage error, a malformed number or file, an impossible setting).
const EXIT_BAD_INPUT: u8 = 2;

/// Exit code after SIGINT, SIGTERM or SIGHUP: 128 + SIGINT's number, as a shell reports it.
const EXIT_INTERRUPTED: i32 = 130;

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        // A panic is a bug in urkin; keep the one-line promise even then.
        let message = info.to_string().replace('\n', " ");
        eprintln!("urkin: internal error (please report): {message}");
    }));
    // An interrupted run unwinds nothing: remove its unfinished files before exiting, so that
    // only complete outputs (renamed into place) and the targets' old contents remain.
    let interrupted = ctrlc::set_handler(|| {
        let removed = urkin_atomic_files::remove_staged();
        eprintln!("urkin: interrupted; removed {removed} unfinished file(s), kept earlier outputs");
        std::process::exit(EXIT_INTERRUPTED);
    });
    if let Err(error) = interrupted {
        eprintln!(
            "urkin: warning: cannot handle interrupts ({error}); an interrupted run may leave hidden .tmp files"
        );
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => {
            use clap::error::ErrorKind;
            if matches!(
                error.kind(),
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
            ) {
                return print_stdout(&error.to_string());
            }
            eprintln!("urkin: {}", usage_error_line(&error.to_string()));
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
        Command::Calibration(a) => commands::calibration::run(a),
    };
    match result {
        Ok(text) => print_stdout(&text),
        Err(error) => {
            eprintln!("urkin: {}", error.to_string().replace('\n', " "));
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

/// Writes a command's output to standard output. A reader that closed the pipe early (`urkin
/// paper | head`) wanted no more, so that ends the run quietly, as the shell's tools do; any
/// other failure (a full disk) is an error, because the output did not arrive.
fn print_stdout(text: &str) -> ExitCode {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("urkin: writing to standard output: {error}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

/// clap's usage error as one line: its message with the lines that complete it (the missing
/// arguments, for instance), without the usage block and the pointer to `--help` after them.
fn usage_error_line(rendered: &str) -> String {
    let message: Vec<&str> = rendered
        .lines()
        .take_while(|line| !line.trim().is_empty())
        .map(str::trim)
        .collect();
    let line = message.join(" ");
    let line = line.trim_start_matches("error: ");
    if line.is_empty() {
        "invalid arguments".to_owned()
    } else {
        line.to_owned()
    }
}
