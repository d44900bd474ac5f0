//! The mutation-fuzz engine of the `magfix` binary, shared by the
//! `fuzz` example (long campaigns) and the CI test
//! (`crates/cli/tests/cli/fuzz.rs`).
//!
//! A case is a deterministic function of (seed, index): a base fixture, a
//! few mutations of its bytes and structure, a command with its options,
//! and where the output goes. The case runs the binary in a fresh directory
//! with a timeout and checks the invariants of `Class`. Cases need no
//! earlier case to be regenerated, so every finding has a one-line
//! reproducer (`--seed S --case N`).

#![allow(dead_code)]

mod case;
mod generate;
mod mutate;
mod rng;
mod run;
mod tally;

// The example and the CI test each use part of the engine.
#[allow(unused_imports)]
pub use case::{Case, Fixture, Sink, fixtures};
#[allow(unused_imports)]
pub use generate::generate;
#[allow(unused_imports)]
pub use rng::Rng;
#[allow(unused_imports)]
pub use run::{Class, Outcome, default_bin, run};
#[allow(unused_imports)]
pub use tally::Tally;
