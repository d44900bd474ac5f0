//! What the binary prints to the terminal: messages on standard error,
//! command output on standard output, and usage errors (exit status 2,
//! printed by `main` with the subcommand's usage line).

use anyhow::{Context, Result};
use magfix_cli::opts::UsageError;
use std::io::Write as _;

/// A usage error (exit status 2) as an `anyhow` error.
pub(crate) fn usage(msg: impl Into<String>) -> anyhow::Error {
    UsageError(msg.into()).into()
}

/// Writes one line to standard error. A closed or failing standard error is
/// ignored: a message must never abort a run (`eprintln!` panics on a
/// closed pipe, and the output would then never be put in place).
pub(crate) fn say(line: std::fmt::Arguments) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Writes `text` to standard output. A closed pipe (`magfix qc … | head`)
/// ends the output quietly; other write errors are errors.
pub(crate) fn print_stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to standard output"),
    }
}
