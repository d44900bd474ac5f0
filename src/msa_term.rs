//! The terms of Brooks MSA, by name (in the summary and the warnings).

use std::fmt;

/// A term of Brooks MSA, in the order of
/// [`magfix_fit::msa::ALL_TERM_NAMES`]; serialized as its name.
///
/// ```
/// use magfix::MsaTerm;
/// assert_eq!(MsaTerm::Sxy.to_string(), "sxy");
/// assert!(MsaTerm::Bz.is_bias() && !MsaTerm::Sx.is_bias());
/// assert_eq!(MsaTerm::ALL.map(|t| t.name()), ["bx", "by", "bz", "sx", "sy", "sz", "sxy"]);
/// # assert_eq!(MsaTerm::ALL.map(|t| t.name()), magfix_fit::msa::ALL_TERM_NAMES);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum MsaTerm {
    /// Bias on x, nT.
    Bx,
    /// Bias on y, nT.
    By,
    /// Bias on z (the axial term), nT.
    Bz,
    /// Scale factor on x.
    Sx,
    /// Scale factor on y.
    Sy,
    /// Scale factor on z.
    Sz,
    /// Symmetric x–y cross-coupling.
    Sxy,
}

impl MsaTerm {
    /// Every term, in the fit's parameter order.
    ///
    /// ```
    /// assert_eq!(magfix::MsaTerm::ALL.len(), 7);
    /// ```
    pub const ALL: [MsaTerm; 7] = [
        MsaTerm::Bx,
        MsaTerm::By,
        MsaTerm::Bz,
        MsaTerm::Sx,
        MsaTerm::Sy,
        MsaTerm::Sz,
        MsaTerm::Sxy,
    ];

    /// The term's name (`bx` … `sxy`).
    ///
    /// ```
    /// assert_eq!(magfix::MsaTerm::By.name(), "by");
    /// ```
    pub fn name(self) -> &'static str {
        ["bx", "by", "bz", "sx", "sy", "sz", "sxy"][self as usize]
    }

    /// `true` for the biases (values in nT); the others are dimensionless.
    ///
    /// ```
    /// assert!(magfix::MsaTerm::Bx.is_bias());
    /// ```
    pub fn is_bias(self) -> bool {
        matches!(self, MsaTerm::Bx | MsaTerm::By | MsaTerm::Bz)
    }
}

impl fmt::Display for MsaTerm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
