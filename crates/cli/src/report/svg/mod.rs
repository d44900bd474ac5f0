//! The report's figures: the plot engine ([`engine`], written out by
//! [`writer`]), the styles ([`style`]), what the figures share ([`figure`])
//! and one file per figure of a group (`fig_*.rs`).

mod engine;
mod fig_azimuth;
mod fig_kdist;
mod fig_msa;
mod fig_qc;
mod fig_radial;
mod fig_raw_xy;
mod fig_trajectory;
mod fig_variance;
mod figure;
mod style;
mod writer;

pub(crate) use fig_azimuth::azimuth;
pub(crate) use fig_kdist::kdist;
pub(crate) use fig_msa::msa_residuals;
pub(crate) use fig_qc::qc;
pub(crate) use fig_radial::radial;
pub(crate) use fig_raw_xy::raw_xy;
pub(crate) use fig_trajectory::trajectory;
pub(crate) use fig_variance::variance;
pub(crate) use figure::{Figure, fmt_sig};
