//! The `magfix` command. See `magfix --help`.

/// `outln!(text, …)`: appends a formatted line to the `String` `text`
/// (writing to a `String` cannot fail); `outln!(text)` an empty line.
macro_rules! outln {
    ($s:expr) => {
        $s.push('\n')
    };
    ($s:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($s, $($arg)*);
    }};
}

mod args;
mod commands;
mod reference;
mod simulate;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

/// Exit status when `magfix qc --fail-on-qc` finds failing rows.
const EXIT_QC_FAIL: u8 = 3;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Correct(a) => commands::correct(&a).map(|()| ExitCode::SUCCESS),
        Command::Qc(a) => commands::qc(&a).map(|pass| {
            if pass {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(EXIT_QC_FAIL)
            }
        }),
        Command::Reference(a) => reference::command(&a).map(|()| ExitCode::SUCCESS),
        Command::Simulate(a) => simulate::command(&a).map(|()| ExitCode::SUCCESS),
        Command::Report(a) => commands::report(&a).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            commands::say(format_args!("magfix: error: {e:#}"));
            ExitCode::FAILURE
        }
    }
}
