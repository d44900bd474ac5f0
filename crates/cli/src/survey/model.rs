//! The error-model side of `magfix survey`: the tool code (given, or
//! `auto` from what was done), the model (built in, or `--error-model`),
//! and formatting the library's uncertainty (`magfix::survey::propagate`).

use super::error::{ModelError, SurveyRunError, usage};
use super::types::{
    Correction, GroupView, ReferenceQuality, StationFlag, SurveyFile, SurveyOptions, ToolCodeArg,
    ToolCodeOut,
};
use magfix::core::Reference;
use magfix::survey::{
    self as sv, AzimuthReference, Ellipse, Environment, ErrorModel, MagneticCorrection, StationQc,
    Trajectory, Uncertainty, owsg_mwd_code, propagate, tool_codes,
};
use serde::Serialize;

/// The columns an error model adds, in order.
pub(crate) const UNCERTAINTY_COLUMNS: [&str; 14] = [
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

/// Decimals of lengths (σ, ellipse axes).
const LEN_DECIMALS: usize = 4;
/// Decimals of covariances (length unit squared).
const COV_DECIMALS: usize = 6;
/// Decimals of the ellipse's azimuth.
const DEG_DECIMALS: usize = 6;

/// The tool code asked for, when an error model is.
enum Tool {
    Auto,
    Code(String),
}

/// The error model asked for.
pub(crate) struct ErrorModelChoice {
    tool: Tool,
    /// The models of `--error-model`, with its name.
    file: Option<(String, Vec<ErrorModel>)>,
    quality: ReferenceQuality,
}

/// The environment of the error model: the reference's field, dip and
/// declination, the grid convergence (0 when not given: the trajectory's
/// azimuths are true), gravity.
pub(crate) fn environment(r: &Reference, a: &SurveyOptions) -> Environment {
    Environment {
        field_nt: r.total_nt(),
        dip_deg: r.dip_deg(),
        declination_deg: r.declination_deg().unwrap_or(0.0),
        grid_convergence_deg: r.grid_convergence_deg().unwrap_or(0.0),
        gravity_mps2: a.gravity_mps2.unwrap_or(9.80665),
        azimuth_reference: AzimuthReference::True,
    }
}

/// The list printed by `magfix survey --list-tool-codes`: every built-in
/// code and its long name, one a line, the codes padded to one width. The
/// binary prints it; it is public for that reason only.
///
/// ```
/// let list = magfix_cli::survey::tool_code_list();
/// assert_eq!(list.lines().count(), magfix::survey::tool_codes().len());
/// let first = list.lines().next().unwrap();
/// assert!(first.starts_with("MWD+SRGM "));
/// assert!(first.ends_with("OWSG MWD + SRGM"));
/// ```
pub fn tool_code_list() -> String {
    let codes = tool_codes();
    let w = codes.iter().map(|c| c.code.len()).max().unwrap_or(0);
    let mut s = String::new();
    for c in codes {
        s.push_str(&format!("{:<w$}  {}\n", c.code, c.long_name));
    }
    s
}

/// The OWSG code for what was done, with the reference's quality, and why
/// (`magfix::survey::owsg_mwd_code`: set A has no plain IFR2 code, and
/// defines +MS only with IFR).
pub(crate) fn auto_code(c: &Correction, q: ReferenceQuality) -> (&'static str, String) {
    let correction = match c {
        Correction::Nothing => MagneticCorrection::Nothing,
        Correction::Axial => MagneticCorrection::Axial,
        Correction::Msa => MagneticCorrection::MultiStation,
    };
    let quality = match q {
        ReferenceQuality::Srgm => sv::ReferenceQuality::Srgm,
        ReferenceQuality::Ifr1 => sv::ReferenceQuality::Ifr1,
        ReferenceQuality::Ifr2 => sv::ReferenceQuality::Ifr2,
    };
    let choice = owsg_mwd_code(correction, quality);
    let why = match choice.substitution {
        None => format!("{c} with {quality}"),
        Some(s) => format!("{c} with {quality}: {s}"),
    };
    (choice.code, why)
}

/// The code of the uncorrected survey with the same reference.
pub(crate) fn uncorrected_code(q: ReferenceQuality) -> &'static str {
    auto_code(&Correction::Nothing, q).0
}

impl ErrorModelChoice {
    /// `None` for `--tool-code none`. A built-in code that does not exist
    /// is a usage error listing the valid ones.
    pub(crate) fn new(
        tool: &ToolCodeArg,
        a: &SurveyOptions,
    ) -> Result<Option<Self>, SurveyRunError> {
        let chosen = match tool {
            ToolCodeArg::None => return Ok(None),
            ToolCodeArg::Auto => Tool::Auto,
            ToolCodeArg::Code(c) => Tool::Code(c.clone()),
        };
        if let (ToolCodeArg::Code(c), None) = (tool, &a.error_model) {
            if let Err(e) = ErrorModel::builtin(c) {
                return Err(usage(format!("--tool-code {c}: {e}")));
            }
        }
        if a.error_model.is_some() && *tool == ToolCodeArg::Auto {
            return Err(usage(
                "--error-model needs --tool-code naming one of its codes (auto picks a built-in code)",
            ));
        }
        Ok(Some(Self {
            tool: chosen,
            file: None,
            quality: a.reference_quality.unwrap_or(ReferenceQuality::Srgm),
        }))
    }

    /// Reads `--error-model` (after the files were checked distinct).
    pub(crate) fn load_file(&mut self, a: &SurveyOptions) -> Result<(), SurveyRunError> {
        if let Some(src) = &a.error_model {
            let file = SurveyFile::ErrorModel(src.name());
            let text = src.read_text(file.clone())?;
            let models =
                ErrorModel::all_from_csv(&text).map_err(|error| SurveyRunError::ModelFile {
                    file: file.clone(),
                    error,
                })?;
            if let Tool::Code(c) = &self.tool {
                if !models.iter().any(|m| m.code.eq_ignore_ascii_case(c)) {
                    return Err(SurveyRunError::NoToolCode {
                        file,
                        code: c.clone(),
                        available: models.iter().map(|m| m.code.clone()).collect(),
                    });
                }
            }
            self.file = Some((src.name(), models));
        }
        Ok(())
    }

    fn model(&self, code: &str) -> Result<ErrorModel, ModelError> {
        if let Some((_, models)) = &self.file {
            if let Some(m) = models.iter().find(|m| m.code.eq_ignore_ascii_case(code)) {
                return Ok(m.clone());
            }
        }
        ErrorModel::builtin(code).map_err(ModelError::Builtin)
    }

    /// Propagates the model along a group's trajectories: the corrected
    /// one under the group's code, the raw one (a `correct` output) under
    /// the uncorrected code.
    pub(crate) fn run(
        &self,
        g: &GroupView,
        traj: &Trajectory,
        raw: Option<&Trajectory>,
        env: &Environment,
        a: &SurveyOptions,
    ) -> Result<GroupUnc, ModelError> {
        let (code, why) = match &self.tool {
            Tool::Code(c) => (c.clone(), "given with --tool-code".to_string()),
            Tool::Auto => match &g.correction {
                Ok(c) => {
                    let (code, why) = auto_code(c, self.quality);
                    (code.to_string(), format!("--tool-code auto: {why}"))
                }
                Err(unknown) => return Err(ModelError::AutoCannotChoose(unknown.clone())),
            },
        };
        let model = self.model(&code)?;
        let u = propagate(traj, &model, env).map_err(|error| ModelError::Propagate {
            code: code.clone(),
            error,
        })?;
        let raw_code = uncorrected_code(self.quality);
        let raw_u = match raw {
            Some(r) => Some(propagate(r, &self.model(raw_code)?, env).map_err(|error| {
                ModelError::Propagate {
                    code: raw_code.to_string(),
                    error,
                }
            })?),
            None => None,
        };
        Ok(GroupUnc {
            code: model.code.clone(),
            why,
            correction: g.correction.clone().ok(),
            u,
            raw: raw_u.map(|u| (raw_code.to_string(), u)),
            sigma: a.sigma,
        })
    }
}

/// One group's uncertainty, ready to print.
pub(crate) struct GroupUnc {
    code: String,
    why: String,
    correction: Option<Correction>,
    u: Uncertainty,
    raw: Option<(String, Uncertainty)>,
    sigma: f64,
}

/// An ellipse at the last station.
#[derive(Serialize)]
pub(crate) struct EllipseOut {
    /// The tool code.
    code: String,
    /// The trajectory it is about (`corrected` or `raw`).
    trajectory: &'static str,
    semi_major: f64,
    semi_minor: f64,
    azimuth_deg: f64,
    sigma_h: f64,
    sigma_l: f64,
    sigma_a: f64,
}

/// The summary's ellipses at the last station.
#[derive(Serialize)]
pub(crate) struct BottomEllipses {
    /// Number of standard deviations (`--sigma`).
    sigma: f64,
    corrected: EllipseOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    raw: Option<EllipseOut>,
    /// Stations inside the `+AX` exclusion band, and the code whose terms
    /// were used there.
    stations_in_exclusion_band: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    exclusion_band_fallback: Option<String>,
}

fn ellipse_out(
    code: &str,
    trajectory: &'static str,
    u: &Uncertainty,
    k: f64,
) -> Option<EllipseOut> {
    let s = u.stations.last()?;
    let e: Ellipse = s.ellipse(k);
    Some(EllipseOut {
        code: code.to_string(),
        trajectory,
        semi_major: e.semi_major,
        semi_minor: e.semi_minor,
        azimuth_deg: e.azimuth_deg,
        sigma_h: s.sigma_h,
        sigma_l: s.sigma_l,
        sigma_a: s.sigma_a,
    })
}

impl GroupUnc {
    /// Appends the uncertainty cells of station `i` (a leading delimiter
    /// before each); returns the two text cells (tool code, qc).
    pub(crate) fn push_cells(
        &self,
        row: &mut Vec<u8>,
        i: usize,
        flags: &[StationFlag],
        cell: &mut dyn FnMut(&mut Vec<u8>, &str, f64, usize) -> Result<(), SurveyRunError>,
    ) -> Result<[String; 2], SurveyRunError> {
        let s = &self.u.stations[i];
        let c = &s.cov;
        for (name, v) in [
            ("cov_nn", c.nn),
            ("cov_ee", c.ee),
            ("cov_vv", c.vv),
            ("cov_ne", c.ne),
            ("cov_nv", c.nv),
            ("cov_ev", c.ev),
        ] {
            cell(row, name, v, COV_DECIMALS)?;
        }
        for (name, v) in [
            ("sigma_h", s.sigma_h),
            ("sigma_l", s.sigma_l),
            ("sigma_a", s.sigma_a),
        ] {
            cell(row, name, v, LEN_DECIMALS)?;
        }
        let e = s.ellipse(self.sigma);
        cell(row, "ellipse_major", e.semi_major, LEN_DECIMALS)?;
        cell(row, "ellipse_minor", e.semi_minor, LEN_DECIMALS)?;
        cell(row, "ellipse_azi_deg", e.azimuth_deg, DEG_DECIMALS)?;
        row.push(b',');
        // Inside the exclusion band the fallback code's terms were used.
        let code = match (s.qc, &self.u.fallback) {
            (StationQc::ExclusionBand, Some(f)) => f.as_str(),
            _ => self.code.as_str(),
        };
        row.extend_from_slice(code.as_bytes());
        row.push(b',');
        let mut all: Vec<StationFlag> = flags.to_vec();
        all.extend(self.flags(i));
        let qc = if all.is_empty() {
            "pass".to_string()
        } else {
            let names: Vec<&str> = all.iter().map(|f| f.as_str()).collect();
            names.join(";")
        };
        row.extend_from_slice(qc.as_bytes());
        Ok([code.to_string(), qc])
    }

    /// The model's flags of station `i`.
    pub(crate) fn flags(&self, i: usize) -> Vec<StationFlag> {
        match self.u.stations[i].qc {
            StationQc::ExclusionBand => vec![StationFlag::AxExclusionBand],
            _ => Vec::new(),
        }
    }

    /// The summary's tool code.
    pub(crate) fn tool_code(&self) -> ToolCodeOut {
        ToolCodeOut {
            code: self.code.clone(),
            correction: self.correction.clone(),
            why: self.why.clone(),
        }
    }

    /// The summary's ellipses at the last station.
    pub(crate) fn bottom_ellipses(&self) -> Option<BottomEllipses> {
        Some(BottomEllipses {
            sigma: self.sigma,
            corrected: ellipse_out(&self.code, "corrected", &self.u, self.sigma)?,
            raw: self
                .raw
                .as_ref()
                .and_then(|(c, u)| ellipse_out(c, "raw", u, self.sigma)),
            stations_in_exclusion_band: self.u.flagged,
            exclusion_band_fallback: self.u.fallback.clone(),
        })
    }
}
