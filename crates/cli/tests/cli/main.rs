//! Integration tests of the `magfix` binary (one test binary).

mod bad_input;
mod commands;
mod csv_io;
mod formulas;
mod fuzz;
mod non_finite;
mod readme;
mod regressions;
mod report;
mod simulate;
mod survey;
mod survey_errors;
mod survey_frame;
mod util;
mod warning_options;
