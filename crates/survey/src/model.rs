//! Error models as data: tool codes, their terms, and the weighting
//! functions the terms select.

use std::sync::OnceLock;

use serde::Serialize;

use crate::error::SurveyError;

const TERMS_CSV: &str = include_str!("../data/owsg_a_mwd_terms.csv");
const PARAMETERS_CSV: &str = include_str!("../data/owsg_a_mwd_parameters.csv");

/// How a term's errors are correlated between stations (SPE 67616).
///
/// For one well, systematic, well-by-well and global terms are all fully
/// correlated from station to station (their errors are summed before they
/// are squared); they differ only between surveys and wells. Random terms
/// are independent at every station (their squares are summed).
///
/// ```
/// use magfix_survey::Propagation;
/// assert_eq!(Propagation::from_code("W"), Some(Propagation::WellByWell));
/// assert!(Propagation::Global.is_correlated());
/// assert!(!Propagation::Random.is_correlated());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Propagation {
    /// `R`: independent from station to station.
    Random,
    /// `S`: constant within one survey leg.
    Systematic,
    /// `W`: constant within one well.
    WellByWell,
    /// `G`: constant across all wells.
    Global,
}

impl Propagation {
    /// From the one-letter code of the OWSG files (`R`, `S`, `W`, `G`).
    ///
    /// ```
    /// assert_eq!(magfix_survey::Propagation::from_code("X"), None);
    /// ```
    pub fn from_code(code: &str) -> Option<Self> {
        match code.trim() {
            "R" => Some(Self::Random),
            "S" => Some(Self::Systematic),
            "W" => Some(Self::WellByWell),
            "G" => Some(Self::Global),
            _ => None,
        }
    }

    /// Errors summed before squaring (everything but random).
    ///
    /// ```
    /// assert!(magfix_survey::Propagation::Systematic.is_correlated());
    /// ```
    pub fn is_correlated(self) -> bool {
        !matches!(self, Self::Random)
    }
}

macro_rules! weighting_functions {
    ($($v:ident => $s:literal),* $(,)?) => {
        /// The weighting functions of the OWSG MWD terms: how a unit error of
        /// the source moves depth, inclination and azimuth at a station.
        /// A term names its function in the `weighting_function` column.
        ///
        /// ```
        /// use magfix_survey::WeightingFunction;
        /// assert_eq!(WeightingFunction::from_name("ABXY-TI1"), Some(WeightingFunction::AbxyTi1));
        /// assert_eq!(WeightingFunction::AbxyTi1.name(), "ABXY-TI1");
        /// assert_eq!(WeightingFunction::from_name("NOPE"), None);
        /// assert_eq!(WeightingFunction::ALL.len(), 41);
        /// ```
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
        #[allow(missing_docs)]
        pub enum WeightingFunction { $($v),* }

        impl WeightingFunction {
            /// Every weighting function known.
            ///
            /// ```
            /// use magfix_survey::WeightingFunction;
            /// let all = WeightingFunction::ALL;
            /// assert_eq!(all.len(), 41);
            /// // Each once, and each found again by its OWSG name.
            /// for (i, w) in all.iter().enumerate() {
            ///     assert_eq!(WeightingFunction::from_name(w.name()), Some(*w));
            ///     assert!(!all[..i].contains(w));
            /// }
            /// ```
            pub const ALL: &'static [WeightingFunction] = &[$(WeightingFunction::$v),*];

            /// The name used in the OWSG files.
            ///
            /// ```
            /// assert_eq!(magfix_survey::WeightingFunction::Dst.name(), "DST");
            /// ```
            pub fn name(self) -> &'static str {
                match self { $(WeightingFunction::$v => $s),* }
            }

            /// The function of an OWSG name (case-insensitive).
            ///
            /// ```
            /// assert!(magfix_survey::WeightingFunction::from_name("xym3e").is_some());
            /// ```
            pub fn from_name(name: &str) -> Option<Self> {
                let n = name.trim();
                $(if n.eq_ignore_ascii_case($s) { return Some(WeightingFunction::$v); })*
                None
            }
        }
    };
}

weighting_functions! {
    Dref => "DREF", Dsf => "DSF", Dst => "DST",
    AbxyTi1 => "ABXY-TI1", AbxyTi2 => "ABXY-TI2", Abz => "ABZ",
    AsxyTi1 => "ASXY-TI1", AsxyTi2 => "ASXY-TI2", AsxyTi3 => "ASXY-TI3", Asz => "ASZ",
    MbxyTi1 => "MBXY-TI1", MbxyTi2 => "MBXY-TI2", Mbz => "MBZ",
    MsxyTi1 => "MSXY-TI1", MsxyTi2 => "MSXY-TI2", MsxyTi3 => "MSXY-TI3", Msz => "MSZ",
    AbixyTi1 => "ABIXY-TI1", AbixyTi2 => "ABIXY-TI2", Abiz => "ABIZ",
    AsixyTi1 => "ASIXY-TI1", AsixyTi2 => "ASIXY-TI2", AsixyTi3 => "ASIXY-TI3", Asiz => "ASIZ",
    MbixyTi1 => "MBIXY-TI1", MbixyTi2 => "MBIXY-TI2",
    MsixyTi1 => "MSIXY-TI1", MsixyTi2 => "MSIXY-TI2", MsixyTi3 => "MSIXY-TI3",
    Az => "AZ", Dbh => "DBH", Amil => "AMIL", Mdi => "MDI", Mfi => "MFI",
    Sage => "SAGE", Xym1 => "XYM1", Xym2 => "XYM2", Xym3e => "XYM3E", Xym4e => "XYM4E",
    Xcla => "XCLA", Xclh => "XCLH",
}

impl WeightingFunction {
    /// Functions of the axial-correction (`+AX`) family, whose azimuth
    /// weights divide by 1 − sin²I sin²Am and so are singular at
    /// inclination 90° and magnetic azimuth 90° or 270°.
    ///
    /// ```
    /// use magfix_survey::WeightingFunction as W;
    /// assert!(W::Mdi.is_axial() && W::AbixyTi1.is_axial());
    /// assert!(!W::Mbz.is_axial());
    /// ```
    pub fn is_axial(self) -> bool {
        use WeightingFunction::*;
        matches!(
            self,
            AbixyTi1
                | AbixyTi2
                | Abiz
                | AsixyTi1
                | AsixyTi2
                | AsixyTi3
                | Asiz
                | MbixyTi1
                | MbixyTi2
                | MsixyTi1
                | MsixyTi2
                | MsixyTi3
                | Mdi
                | Mfi
        )
    }
}

/// One error term of a model: a source (`code`), the weighting function
/// it uses, its 1σ magnitude in SI units (metres, radians, m/s², nT,
/// radian·nT, 1/m, or dimensionless), and its propagation.
///
/// ```
/// let m = magfix_survey::ErrorModel::builtin("MWD+SRGM")?;
/// let t = m.terms.iter().find(|t| t.code == "DRFR").unwrap();
/// assert_eq!(t.magnitude, 0.35);
/// assert_eq!(t.propagation, magfix_survey::Propagation::Random);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Term {
    /// Source code, e.g. `DEC-U`.
    pub code: String,
    /// Its weighting function.
    pub function: WeightingFunction,
    /// 1σ magnitude, SI (angles in radians).
    pub magnitude: f64,
    /// How it is correlated between stations.
    pub propagation: Propagation,
}

/// An error model: a tool code and its terms, plus the parameters that
/// govern where it applies.
///
/// ```
/// use magfix_survey::ErrorModel;
/// let ax = ErrorModel::builtin("MWD+SRGM+AX")?;
/// assert_eq!(ax.exclusion_band_deg, 15.0);
/// assert_eq!(ax.fallback.as_deref(), Some("MWD+SRGM"));
/// assert_eq!(ax.long_name, "OWSG MWD + SRGM + Axial Correction");
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorModel {
    /// Tool code, e.g. `MWD+SRGM`.
    pub code: String,
    /// Long name (the code itself for a user's model without one).
    pub long_name: String,
    /// The terms, in file order.
    pub terms: Vec<Term>,
    /// Half-width of the horizontal east/west exclusion band in degrees
    /// (0: none). A station whose tool axis is within this angle of
    /// magnetic east–west is outside the model's domain.
    pub exclusion_band_deg: f64,
    /// Built-in tool code whose terms are used at stations inside the
    /// exclusion band (for the `+AX` codes: the same code without `+AX`).
    pub fallback: Option<String>,
    /// Course length below which the XYM3E/XYM4E magnitudes grow as
    /// √(length/ΔMD), metres (OWSG: 10 m).
    pub min_course_length_m: f64,
    /// XCL tortuosity, radians per metre (OWSG: 1°/100 ft).
    pub xcl_tortuosity_rad_per_m: f64,
}

/// A built-in tool code and its long name.
///
/// ```
/// let codes = magfix_survey::tool_codes();
/// assert_eq!(codes.len(), 26);
/// assert!(codes.iter().any(|c| c.code == "MWD+IFR1+MS" && c.long_name.contains("Multi-Station")));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToolCode {
    /// The code.
    pub code: String,
    /// OWSG long name.
    pub long_name: String,
}

/// One degree per 100 ft in radians per metre: the OWSG XCL tortuosity of
/// every set-A MWD code.
///
/// ```
/// use magfix_survey::OWSG_XCL_TORTUOSITY_RAD_PER_M as TAU;
/// assert!((TAU * 30.48 - 1f64.to_radians()).abs() < 1e-15);
/// assert_eq!(magfix_survey::ErrorModel::builtin("MWD+SRGM")?.xcl_tortuosity_rad_per_m, TAU);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
pub const OWSG_XCL_TORTUOSITY_RAD_PER_M: f64 = std::f64::consts::PI / 180.0 / 30.48;

fn bad(line: usize, what: impl Into<String>) -> SurveyError {
    SurveyError::ModelCsv {
        line,
        message: what.into(),
    }
}

/// Magnitude in SI from the value and its unit text.
fn to_si(value: f64, unit: &str, line: usize) -> Result<f64, SurveyError> {
    let deg = std::f64::consts::PI / 180.0;
    Ok(match unit.trim() {
        "-" | "" | "m/s2" | "nT" | "m" | "1/m" | "rad" | "rad.nT" => value,
        "deg" | "deg.nT" => value * deg,
        "ft" => value * 0.3048,
        "1/ft" => value / 0.3048,
        other => {
            return Err(SurveyError::ModelUnknownUnit {
                line,
                unit: other.to_string(),
            });
        }
    })
}

fn parse_terms(text: &str) -> Result<Vec<(String, Term)>, SurveyError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = rdr.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
            .ok_or(SurveyError::ModelColumnMissing {
                column: name.to_string(),
            })
    };
    let (c_tool, c_code, c_wf, c_mag, c_units, c_prop) = (
        col("tool_code")?,
        col("code")?,
        col("weighting_function")?,
        col("magnitude")?,
        col("units")?,
        col("propagation")?,
    );
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| bad(line, e.to_string()))?;
        let get = |c: usize| rec.get(c).unwrap_or("");
        let wf_name = get(c_wf);
        let function = WeightingFunction::from_name(wf_name).ok_or_else(|| {
            SurveyError::UnknownWeightingFunction {
                line,
                name: wf_name.to_string(),
            }
        })?;
        let mag_text = get(c_mag);
        let value: f64 = mag_text
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| SurveyError::ModelBadMagnitude {
                line,
                text: mag_text.to_string(),
            })?;
        let prop_text = get(c_prop);
        let propagation =
            Propagation::from_code(prop_text).ok_or_else(|| SurveyError::ModelBadPropagation {
                line,
                text: prop_text.to_string(),
            })?;
        let code = get(c_code).to_string();
        if code.is_empty() {
            return Err(SurveyError::ModelEmptyTermCode { line });
        }
        out.push((
            get(c_tool).to_string(),
            Term {
                code,
                function,
                magnitude: to_si(value, get(c_units), line)?,
                propagation,
            },
        ));
    }
    Ok(out)
}

struct Builtin {
    models: Vec<ErrorModel>,
    codes: Vec<ToolCode>,
}

fn parameter<'a>(
    params: &'a [(String, String, String)],
    code: &str,
    name: &str,
) -> Option<&'a str> {
    params
        .iter()
        .find(|(c, n, _)| c == code && n == name)
        .map(|(_, _, v)| v.as_str())
}

fn leading_number(s: &str) -> Option<f64> {
    s.split_whitespace().next()?.parse().ok()
}

fn models_from_terms(terms: Vec<(String, Term)>) -> Vec<ErrorModel> {
    let mut models: Vec<ErrorModel> = Vec::new();
    for (tool, term) in terms {
        let k = match models.iter().rposition(|m| m.code == tool) {
            Some(k) => k,
            None => {
                models.push(ErrorModel {
                    long_name: tool.clone(),
                    code: tool,
                    terms: Vec::new(),
                    exclusion_band_deg: 0.0,
                    fallback: None,
                    min_course_length_m: 10.0,
                    xcl_tortuosity_rad_per_m: OWSG_XCL_TORTUOSITY_RAD_PER_M,
                });
                models.len() - 1
            }
        };
        let m = &mut models[k];
        if term.function.is_axial() && m.exclusion_band_deg == 0.0 {
            m.exclusion_band_deg = 15.0;
        }
        m.terms.push(term);
    }
    models
}

fn builtin_data() -> &'static Builtin {
    static DATA: OnceLock<Builtin> = OnceLock::new();
    DATA.get_or_init(|| {
        // The embedded files are tested (tests/model.rs): parsing them cannot fail.
        let terms = parse_terms(TERMS_CSV).unwrap_or_default();
        let mut params = Vec::new();
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(PARAMETERS_CSV.as_bytes());
        for r in rdr.records().flatten() {
            if r.len() >= 3 {
                params.push((r[0].to_string(), r[1].to_string(), r[2].to_string()));
            }
        }
        let mut models = models_from_terms(terms);
        let names: Vec<String> = models.iter().map(|m| m.code.clone()).collect();
        for m in &mut models {
            if let Some(n) = parameter(&params, &m.code, "Long Name") {
                m.long_name = n.to_string();
            }
            if let Some(b) =
                parameter(&params, &m.code, "Hor East/West Exclusion").and_then(leading_number)
            {
                m.exclusion_band_deg = b;
            }
            if let Some(l) = parameter(&params, &m.code, "Misalignment Min Course Length")
                .and_then(leading_number)
            {
                m.min_course_length_m = l;
            }
            if m.exclusion_band_deg > 0.0 {
                let base = m.code.replace("+AX", "");
                if base != m.code && names.contains(&base) {
                    m.fallback = Some(base);
                }
            }
        }
        let codes = models
            .iter()
            .map(|m| ToolCode {
                code: m.code.clone(),
                long_name: m.long_name.clone(),
            })
            .collect();
        Builtin { models, codes }
    })
}

/// The built-in tool codes (the 26 OWSG set-A MWD codes) with their long
/// names, in the order of the OWSG file.
///
/// ```
/// assert_eq!(magfix_survey::tool_codes()[0].code, "MWD+SRGM");
/// ```
pub fn tool_codes() -> &'static [ToolCode] {
    &builtin_data().codes
}

impl ErrorModel {
    /// A built-in OWSG tool code (case-insensitive), e.g. `MWD+SRGM`
    /// (= ISCWSA MWD Rev 5.11). An unknown code is an error that lists the
    /// valid ones.
    ///
    /// ```
    /// use magfix_survey::{ErrorModel, SurveyError};
    /// let m = ErrorModel::builtin("mwd+srgm")?;
    /// assert_eq!(m.code, "MWD+SRGM");
    /// assert_eq!(m.terms.len(), 35);
    /// assert!(matches!(ErrorModel::builtin("GYRO"), Err(SurveyError::UnknownToolCode { .. })));
    /// # Ok::<(), SurveyError>(())
    /// ```
    pub fn builtin(code: &str) -> Result<ErrorModel, SurveyError> {
        let data = builtin_data();
        data.models
            .iter()
            .find(|m| m.code.eq_ignore_ascii_case(code.trim()))
            .cloned()
            .ok_or_else(|| SurveyError::UnknownToolCode {
                code: code.to_string(),
                valid: data.models.iter().map(|m| m.code.clone()).collect(),
            })
    }

    /// A user's model from CSV text in the layout of the OWSG terms file
    /// (columns `tool_code`, `code`, `weighting_function`, `magnitude`,
    /// `units`, `propagation`; others are ignored). The file must hold one
    /// tool code. Terms are found by their weighting function; an unknown
    /// one is an error naming it and its line. A model with axial-family
    /// terms gets the OWSG exclusion band of 15° and no fallback (stations
    /// inside the band are then refused by [`crate::propagate`]; set
    /// `fallback` to a built-in code to use its terms there instead).
    ///
    /// ```
    /// use magfix_survey::{ErrorModel, SurveyError};
    /// let csv = "tool_code,code,weighting_function,magnitude,units,propagation\n\
    ///            MINE,DRFR,DREF,0.5,m,R\n\
    ///            MINE,DEC,AZ,0.3,deg,G\n";
    /// let m = ErrorModel::from_csv(csv)?;
    /// assert_eq!((m.code.as_str(), m.terms.len()), ("MINE", 2));
    /// assert!((m.terms[1].magnitude - 0.3f64.to_radians()).abs() < 1e-15);
    /// let bad = "tool_code,code,weighting_function,magnitude,units,propagation\nMINE,X,WOBBLE,1,-,R\n";
    /// assert_eq!(ErrorModel::from_csv(bad).unwrap_err(),
    ///            SurveyError::UnknownWeightingFunction { line: 2, name: "WOBBLE".into() });
    /// # Ok::<(), SurveyError>(())
    /// ```
    pub fn from_csv(text: &str) -> Result<ErrorModel, SurveyError> {
        let mut models = models_from_terms(parse_terms(text)?);
        match models.len() {
            0 => Err(SurveyError::EmptyModel),
            1 => Ok(models.remove(0)),
            _ => Err(SurveyError::SeveralToolCodes {
                codes: models.into_iter().map(|m| m.code).collect(),
            }),
        }
    }

    /// Every model in CSV text of the OWSG layout (several tool codes
    /// allowed), in order of first appearance.
    ///
    /// ```
    /// let all = magfix_survey::ErrorModel::all_from_csv(
    ///     "tool_code,code,weighting_function,magnitude,units,propagation\nA,D,DREF,1,m,R\nB,D,DREF,2,m,R\n")?;
    /// assert_eq!(all.len(), 2);
    /// # Ok::<(), magfix_survey::SurveyError>(())
    /// ```
    pub fn all_from_csv(text: &str) -> Result<Vec<ErrorModel>, SurveyError> {
        let models = models_from_terms(parse_terms(text)?);
        if models.is_empty() {
            Err(SurveyError::EmptyModel)
        } else {
            Ok(models)
        }
    }

    /// The model used inside the exclusion band, if any.
    ///
    /// ```
    /// let ax = magfix_survey::ErrorModel::builtin("MWD+IFR1+AX+SAG")?;
    /// assert_eq!(ax.fallback_model()?.unwrap().code, "MWD+IFR1+SAG");
    /// # Ok::<(), magfix_survey::SurveyError>(())
    /// ```
    pub fn fallback_model(&self) -> Result<Option<ErrorModel>, SurveyError> {
        self.fallback
            .as_deref()
            .map(ErrorModel::builtin)
            .transpose()
    }
}
