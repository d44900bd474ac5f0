//! The valid range of every command-line option value, and the clap value
//! parsers that enforce them: the one place where option values are
//! validated.
//!
//! Every numeric option of `magfix` takes its `value_parser` from a constant
//! of this module ([`Real`], [`Count`], [`RealList`], [`EPS_NT`], [`DATE`]),
//! and states the same range in its help as `Valid: <range>` (the binary's
//! tests walk the whole command tree and check both, so a new option without
//! a range fails them). A value outside its range is a usage error: clap
//! prints `invalid value '…' for '--option <V>': … valid: <range>` with the
//! usage line and exits with status 2, before any file is opened.
//! Combinations that clap cannot express are checked after parsing and
//! reported as a [`UsageError`], which the binary prints the same way (also
//! status 2). Status 1 stays for bad input data, refusals and I/O errors.
//!
//! Ranges are intervals: `[a, b]` includes both ends, `(a, b]` excludes `a`,
//! `[a, b)` excludes `b`.
//!
//! ```
//! use clap::Parser;
//! #[derive(Parser)]
//! struct Cli {
//!     #[arg(long, allow_negative_numbers = true, value_parser = magfix_cli::opts::DECLINATION_DEG)]
//!     declination_deg: f64,
//! }
//! assert_eq!(Cli::parse_from(["x", "--declination-deg", "-3.5"]).declination_deg, -3.5);
//! let err = Cli::try_parse_from(["x", "--declination-deg", "1e20"]).err().unwrap();
//! assert_eq!(err.exit_code(), 2);
//! assert!(err.to_string().contains("valid: [-180, 180] degrees"));
//! ```
//!
//! Three parts: `parsers.rs` (the range types and the clap value parsers:
//! [`Real`], [`Count`], [`RealList`], [`Eps`], [`DateParser`], the
//! keyword parsers), `ranges.rs` (every option's range, one constant
//! each) and `words.rs` (the option combinations checked after parsing,
//! [`UsageError`], in the CLI's or Python's [`Words`]).

mod parsers;
mod ranges;
mod words;

pub use parsers::*;
pub use ranges::*;
pub use words::*;
