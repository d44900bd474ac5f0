//! # magfix-cli
//!
//! The file formats and the plumbing of the `magfix` command: survey CSV
//! reading ([`input`]), the `magfix correct` CSV writer and atomic files
//! ([`output`]), fast fixed-point numbers ([`num`]), the valid range of every
//! option ([`opts`]) and the batched, parallel run over a file ([`run`]). No numerics live here: the corrections come from
//! the `magfix` facade. [`frame`] reads the same survey from columns (a
//! data frame, for the Python binding) and [`refspec`] resolves the
//! reference field the commands take; [`sim_spec`] holds what `magfix
//! simulate` and the binding's `simulate` share.
//!
//! ```
//! use magfix_cli::input::{read_survey, ReadOptions};
//! let survey = read_survey("GX ,gy,gz,bx,by,bz\n0,0,1,20000,0,40000\n".as_bytes(), ReadOptions::default())?;
//! assert_eq!(survey.header.names[0], "GX");
//! assert_eq!(survey.batch.len(), 1);
//! # Ok::<(), magfix_cli::input::InputError>(())
//! ```
#![warn(missing_docs)]
#![warn(unreachable_pub)]

pub mod frame;
pub mod input;
pub mod num;
pub mod opts;
pub mod output;
pub mod refspec;
pub mod report;
pub mod run;
pub mod sim_spec;
pub mod survey;
