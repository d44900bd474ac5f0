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
mod survey_cmd;
mod terminal;

use args::{Cli, Command, SimulateCommand};
use clap::{CommandFactory, Parser};
use magfix_cli::opts::UsageError;
use std::process::ExitCode;

/// Exit status when `magfix qc --fail-on-qc` finds failing rows.
const EXIT_QC_FAIL: u8 = 3;

/// Prints a [`UsageError`] like clap's own (`error: …`, the usage line of
/// the subcommand, the `--help` hint) and exits with status 2.
fn usage_exit(path: &[&str], msg: &str) -> ! {
    let mut cmd = Cli::command();
    cmd.build();
    // The deepest subcommand the path names (the path is one of `main`'s
    // literals; should one not name a subcommand, the usage line is the
    // parent's). Cloned: this runs once, on the way out.
    let mut sub = cmd;
    for name in path {
        match sub.find_subcommand(name) {
            Some(s) => sub = s.clone(),
            None => break,
        }
    }
    clap::Error::raw(clap::error::ErrorKind::ValueValidation, msg)
        .format(&mut sub)
        .exit()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let path: &[&str] = match &cli.command {
        Command::Correct(_) => &["correct"],
        Command::Qc(_) => &["qc"],
        Command::Reference(_) => &["reference"],
        Command::Simulate(SimulateCommand::Rotation(_)) => &["simulate", "rotation"],
        Command::Simulate(SimulateCommand::Well(_)) => &["simulate", "well"],
        Command::Report(_) => &["report"],
        Command::Survey(_) => &["survey"],
    };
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
        Command::Survey(a) => survey_cmd::command(&a).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            if let Some(u) = e.chain().find_map(|c| c.downcast_ref::<UsageError>()) {
                usage_exit(path, &u.0);
            }
            terminal::say(format_args!("magfix: error: {e:#}"));
            ExitCode::FAILURE
        }
    }
}
