//! Which OWSG set-A MWD tool code describes a survey, from what was done
//! to its magnetic azimuths and the quality of its geomagnetic reference.
//!
//! Set A has codes for an uncorrected survey (`MWD+SRGM`, `MWD+IFR1`), an
//! axial correction (`+AX`) and multi-station analysis (`+MS`, defined only
//! with IFR); it has no plain IFR2 codes (those carry sag correction). Where
//! the code that fits is missing, the nearest one is used and the
//! [`Substitution`] says which and why.

use serde::Serialize;

/// What was done to a survey's magnetic azimuths.
///
/// ```
/// use magfix_survey::MagneticCorrection;
/// assert_eq!(MagneticCorrection::MultiStation.to_string(), "Brooks multi-station analysis");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MagneticCorrection {
    /// No correction.
    Nothing,
    /// An axial (short-collar) or rotation-test correction.
    Axial,
    /// Brooks multi-station analysis.
    MultiStation,
}

impl std::fmt::Display for MagneticCorrection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            MagneticCorrection::Nothing => "no magnetic correction",
            MagneticCorrection::Axial => "an axial magnetic correction",
            MagneticCorrection::MultiStation => "Brooks multi-station analysis",
        })
    }
}

/// The geomagnetic reference a survey was computed against.
///
/// ```
/// use magfix_survey::ReferenceQuality;
/// assert_eq!(ReferenceQuality::Srgm.to_string(), "a standard-resolution geomagnetic model");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceQuality {
    /// A standard-resolution global model (BGGM, MVSD, IGRF, WMM).
    #[default]
    Srgm,
    /// In-field referencing, IFR1.
    Ifr1,
    /// In-field referencing with interpolation, IFR2.
    Ifr2,
}

impl std::fmt::Display for ReferenceQuality {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ReferenceQuality::Srgm => "a standard-resolution geomagnetic model",
            ReferenceQuality::Ifr1 => "IFR1",
            ReferenceQuality::Ifr2 => "IFR2",
        })
    }
}

/// A code used in place of the one that fits, which set A does not have.
///
/// ```
/// use magfix_survey::Substitution;
/// assert!(Substitution::MultiStationOnlyWithIfr.to_string().contains("MWD+IFR1+MS"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Substitution {
    /// IFR2 without a correction: no `MWD+IFR2` code without sag
    /// correction; IFR1's (a larger reference error) is used.
    Ifr1ForIfr2,
    /// IFR2 with an axial correction: no `MWD+IFR2+AX`; IFR1's is used.
    Ifr1ForIfr2Axial,
    /// IFR2 with MSA: no `MWD+IFR2+MS` without sag correction; IFR1's is
    /// used.
    Ifr1ForIfr2MultiStation,
    /// MSA with a standard model: `+MS` exists only with IFR, so
    /// `MWD+IFR1+MS` is used and its reference terms are smaller than the
    /// survey's.
    MultiStationOnlyWithIfr,
}

impl std::fmt::Display for Substitution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Substitution::Ifr1ForIfr2 => {
                "OWSG set A has no MWD+IFR2 code without sag correction, so the IFR1 code (a larger reference error) is used"
            }
            Substitution::Ifr1ForIfr2Axial => {
                "OWSG set A has no MWD+IFR2+AX code, so the IFR1 code (a larger reference error) is used"
            }
            Substitution::Ifr1ForIfr2MultiStation => {
                "OWSG set A has no MWD+IFR2+MS code without sag correction, so the IFR1 code is used"
            }
            Substitution::MultiStationOnlyWithIfr => {
                "OWSG defines the multi-station code only with IFR (MWD+IFR1+MS), which is used although the reference is SRGM, so its reference terms are smaller than this survey's"
            }
        })
    }
}

/// The tool code chosen by [`owsg_mwd_code`].
///
/// ```
/// use magfix_survey::{owsg_mwd_code, MagneticCorrection, ReferenceQuality};
/// let c = owsg_mwd_code(MagneticCorrection::Axial, ReferenceQuality::Ifr1);
/// assert_eq!((c.code, c.substitution), ("MWD+IFR1+AX", None));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ToolChoice {
    /// The built-in code ([`crate::ErrorModel::builtin`]).
    pub code: &'static str,
    /// Set when the code that fits does not exist in set A.
    pub substitution: Option<Substitution>,
}

/// The OWSG set-A MWD code for a survey corrected as `c` against a
/// reference of quality `q`: nothing → `MWD+SRGM` / `MWD+IFR1`, an axial
/// correction → `+AX`, multi-station analysis → `MWD+IFR1+MS`; IFR2 takes
/// IFR1's codes (set A's IFR2 codes all carry sag correction).
///
/// ```
/// use magfix_survey::{owsg_mwd_code, ErrorModel, MagneticCorrection as C, ReferenceQuality as Q, Substitution};
/// assert_eq!(owsg_mwd_code(C::Nothing, Q::Srgm).code, "MWD+SRGM");
/// let ms = owsg_mwd_code(C::MultiStation, Q::Srgm);
/// assert_eq!(ms.code, "MWD+IFR1+MS");
/// assert_eq!(ms.substitution, Some(Substitution::MultiStationOnlyWithIfr));
/// // Every choice is a built-in code.
/// for c in [C::Nothing, C::Axial, C::MultiStation] {
///     for q in [Q::Srgm, Q::Ifr1, Q::Ifr2] {
///         assert!(ErrorModel::builtin(owsg_mwd_code(c, q).code).is_ok());
///     }
/// }
/// ```
pub fn owsg_mwd_code(c: MagneticCorrection, q: ReferenceQuality) -> ToolChoice {
    use MagneticCorrection as C;
    use ReferenceQuality as Q;
    let (code, substitution) = match (c, q) {
        (C::Nothing, Q::Srgm) => ("MWD+SRGM", None),
        (C::Nothing, Q::Ifr1) => ("MWD+IFR1", None),
        (C::Nothing, Q::Ifr2) => ("MWD+IFR1", Some(Substitution::Ifr1ForIfr2)),
        (C::Axial, Q::Srgm) => ("MWD+SRGM+AX", None),
        (C::Axial, Q::Ifr1) => ("MWD+IFR1+AX", None),
        (C::Axial, Q::Ifr2) => ("MWD+IFR1+AX", Some(Substitution::Ifr1ForIfr2Axial)),
        (C::MultiStation, Q::Srgm) => ("MWD+IFR1+MS", Some(Substitution::MultiStationOnlyWithIfr)),
        (C::MultiStation, Q::Ifr1) => ("MWD+IFR1+MS", None),
        (C::MultiStation, Q::Ifr2) => ("MWD+IFR1+MS", Some(Substitution::Ifr1ForIfr2MultiStation)),
    };
    ToolChoice { code, substitution }
}
