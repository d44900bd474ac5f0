//! Integration tests of the library pipeline: inject synthetic interference
//! into forward-modelled readings, correct, and recover the truth within a
//! tolerance derived from the noise. One test binary (see `util.rs`).

mod util;

mod api;
mod arbitrary;
mod earth;
mod msa_field;
mod properties;
mod rotation;
mod screening;
mod shared;
mod shared_earth;
mod singular;
mod survey;
mod units;
mod well;
