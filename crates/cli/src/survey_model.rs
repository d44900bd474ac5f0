//! The error-model side of `magfix survey`: choosing the tool code, and
//! formatting the library's uncertainty (`magfix::survey::propagate`).

use crate::args::{SurveyArgs, ToolCodeArg};
use crate::reference::usage;
use crate::survey_cmd::StationFlag;
use anyhow::Result;
use magfix::core::Reference;
use magfix::survey::Trajectory;

/// The columns an error model adds, in order.
pub const UNCERTAINTY_COLUMNS: [&str; 14] = [
    "cov_nn",
    "cov_ee",
    "cov_vv",
    "cov_ne",
    "cov_nv",
    "cov_ev",
    "sigma_h",
    "sigma_l",
    "sigma_a",
    "ellipse_major",
    "ellipse_minor",
    "ellipse_azi_deg",
    "tool_code",
    "qc",
];

/// The error model asked for.
pub struct ErrorModelChoice {
    _tool: ToolCodeArg,
}

/// The field, dip, declination and gravity the weighting functions use.
pub struct Env {
    _reference: Reference,
    _gravity_mps2: f64,
}

/// The environment of the error model.
pub fn environment(r: &Reference, a: &SurveyArgs) -> Env {
    Env {
        _reference: r.clone(),
        _gravity_mps2: a.gravity_mps2.unwrap_or(9.80665),
    }
}

/// The list printed by `--list-tool-codes`.
pub fn tool_code_list() -> String {
    String::new()
}

impl ErrorModelChoice {
    /// `None` for `--tool-code none`.
    pub fn new(tool: &ToolCodeArg, _a: &SurveyArgs) -> Result<Option<Self>> {
        match tool {
            ToolCodeArg::None => Ok(None),
            _ => Err(usage(
                "the ISCWSA error model is not available in this build: give --tool-code none",
            )),
        }
    }

    /// Propagates the model along a group's trajectories.
    pub fn run(
        &self,
        _g: &crate::survey_cmd::GroupView,
        _traj: &Trajectory,
        _raw: Option<&Trajectory>,
        _env: &Env,
        _a: &SurveyArgs,
    ) -> Result<GroupUnc> {
        unreachable!("no model is constructed")
    }
}

/// One group's uncertainty, ready to print.
pub struct GroupUnc {}

/// The summary's ellipses at the last station.
#[derive(serde::Serialize)]
pub struct BottomEllipses {}

/// The summary's tool code.
pub type ToolCodeOut = crate::survey_cmd::ToolCodeOut;

impl GroupUnc {
    /// Appends the uncertainty cells of station `i`.
    pub fn push_cells(
        &self,
        _row: &mut Vec<u8>,
        _i: usize,
        _flags: &[StationFlag],
        _cell: &mut dyn FnMut(&mut Vec<u8>, &str, f64, usize) -> Result<()>,
    ) -> Result<()> {
        Ok(())
    }

    /// The model's flags of station `i`.
    pub fn flags(&self, _i: usize) -> Vec<StationFlag> {
        Vec::new()
    }

    /// The summary's tool code.
    pub fn tool_code(&self) -> ToolCodeOut {
        unreachable!()
    }

    /// The summary's ellipses.
    pub fn bottom_ellipses(&self) -> BottomEllipses {
        BottomEllipses {}
    }
}
