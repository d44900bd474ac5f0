//! Published 1σ magnitudes of the OWSG MWD error model (ISCWSA Operator
//! Wellbore Survey Group, tool-group set A, Rev 5.1) that magfix uses as
//! priors: the error of the reference field (total and dip) by the kind of
//! reference, and the sensor terms MSA holds when the data cannot determine
//! them. The values are copied from `data/owsg_a_rev5_1_msa_terms.csv`
//! (provenance in `data/README.md`); the tests check them against that file.
//!
//! ```
//! use magfix_fit::owsg::{ReferenceKind, MBXY_NT};
//! let p = ReferenceKind::StandardModel.prior();
//! assert_eq!((p.sigma_total_nt, p.sigma_dip_deg), (88.0, 0.14));
//! assert_eq!(MBXY_NT, 70.0);
//! ```

/// 1σ of a reference field's total and dip, the Gaussian prior of the MSA
/// reference correction.
///
/// ```
/// use magfix_fit::owsg::ReferencePrior;
/// let p = ReferencePrior { sigma_total_nt: 50.0, sigma_dip_deg: 0.1 };
/// assert!(p.is_valid());
/// assert!(!ReferencePrior { sigma_total_nt: 0.0, ..p }.is_valid());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ReferencePrior {
    /// 1σ of the total field, nT (> 0).
    pub sigma_total_nt: f64,
    /// 1σ of the dip, degrees (> 0).
    pub sigma_dip_deg: f64,
}

impl ReferencePrior {
    /// Both σ finite and positive.
    ///
    /// ```
    /// # use magfix_fit::owsg::ReferenceKind;
    /// assert!(ReferenceKind::Ifr1.prior().is_valid());
    /// ```
    pub fn is_valid(&self) -> bool {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        ok(self.sigma_total_nt) && ok(self.sigma_dip_deg)
    }
}

/// The kind of reference field, which sets its OWSG error magnitude.
///
/// ```
/// use magfix_fit::owsg::ReferenceKind;
/// assert!(ReferenceKind::Ifr2.prior().sigma_dip_deg < ReferenceKind::Ifr1.prior().sigma_dip_deg);
/// assert_eq!("ifr1".parse::<ReferenceKind>(), Ok(ReferenceKind::Ifr1));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceKind {
    /// A standard-resolution global model (IGRF, WMM) or a field given by
    /// the user without further information: OWSG MWD+SRGM+AX (A003Mc)
    /// crustal omission of standard models, MFI-OS 88 nT, MDI-OS 0.14°.
    #[default]
    StandardModel,
    /// In-field referencing (crustal anomaly correction): OWSG MWD+IFR1+AX
    /// (A006Mc), MFI-CI ⊕ MFI-OI = 27 ⊕ 13 nT, MDI-CI ⊕ MDI-OI = 0.06 ⊕ 0.03°.
    Ifr1,
    /// IFR with time-varying corrections: OWSG MWD+IFR2+AX+SAG (A011Mc),
    /// 27 ⊕ 13 nT, 0.05 ⊕ 0.02°.
    Ifr2,
}

impl ReferenceKind {
    /// The OWSG 1σ of this kind of reference.
    ///
    /// ```
    /// # use magfix_fit::owsg::ReferenceKind;
    /// let p = ReferenceKind::Ifr1.prior();
    /// assert!((p.sigma_total_nt - 29.97).abs() < 0.01);
    /// ```
    pub fn prior(self) -> ReferencePrior {
        match self {
            ReferenceKind::StandardModel => ReferencePrior {
                sigma_total_nt: MFI_OS_NT,
                sigma_dip_deg: MDI_OS_DEG,
            },
            ReferenceKind::Ifr1 => ReferencePrior {
                sigma_total_nt: MFI_CI_NT.hypot(MFI_OI_NT),
                sigma_dip_deg: IFR1_MDI_CI_DEG.hypot(MDI_OI_DEG),
            },
            ReferenceKind::Ifr2 => ReferencePrior {
                sigma_total_nt: MFI_CI_NT.hypot(MFI_OI_NT),
                sigma_dip_deg: IFR2_MDI_CI_DEG.hypot(IFR2_MDI_OI_DEG),
            },
        }
    }

    /// The name used on the command line and in summaries.
    ///
    /// ```
    /// # use magfix_fit::owsg::ReferenceKind;
    /// assert_eq!(ReferenceKind::StandardModel.as_str(), "standard-model");
    /// ```
    pub fn as_str(self) -> &'static str {
        match self {
            ReferenceKind::StandardModel => "standard-model",
            ReferenceKind::Ifr1 => "ifr1",
            ReferenceKind::Ifr2 => "ifr2",
        }
    }
}

impl std::str::FromStr for ReferenceKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "standard-model" | "standard" | "igrf" | "wmm" => Ok(ReferenceKind::StandardModel),
            "ifr1" => Ok(ReferenceKind::Ifr1),
            "ifr2" => Ok(ReferenceKind::Ifr2),
            other => Err(format!(
                "unknown reference kind '{other}' (expected standard-model, ifr1 or ifr2)"
            )),
        }
    }
}

/// MFI-OS (A003Mc): total field, crustal omission of standard models, nT.
const MFI_OS_NT: f64 = 88.0;
/// MDI-OS (A003Mc): dip, crustal omission of standard models, degrees.
const MDI_OS_DEG: f64 = 0.14;
/// MFI-CI (A006Mc, A011Mc): total field, crustal commission of IFR models, nT.
const MFI_CI_NT: f64 = 27.0;
/// MFI-OI (A006Mc, A011Mc): total field, crustal omission of IFR models, nT.
const MFI_OI_NT: f64 = 13.0;
/// MDI-CI (A006Mc): dip, crustal commission of IFR1 models, degrees.
const IFR1_MDI_CI_DEG: f64 = 0.06;
/// MDI-OI (A006Mc): dip, crustal omission of IFR1 models, degrees.
const MDI_OI_DEG: f64 = 0.03;
/// MDI-CI (A011Mc): dip, crustal commission of IFR2 models, degrees.
const IFR2_MDI_CI_DEG: f64 = 0.05;
/// MDI-OI (A011Mc): dip, crustal omission of IFR2 models, degrees.
const IFR2_MDI_OI_DEG: f64 = 0.02;

/// MBXY-TI1S / TI2S (A001Mc): x and y magnetometer bias, 1σ, nT.
///
/// ```
/// assert_eq!(magfix_fit::owsg::MBXY_NT, 70.0);
/// ```
pub const MBXY_NT: f64 = 70.0;
/// MBZ (A001Mc): z magnetometer bias, 1σ, nT.
///
/// ```
/// assert_eq!(magfix_fit::owsg::MBZ_NT, 70.0);
/// ```
pub const MBZ_NT: f64 = 70.0;
/// MSXY-TI1S (A001Mc): x and y magnetometer scale factor, 1σ.
///
/// ```
/// assert_eq!(magfix_fit::owsg::MSXY, 0.0016);
/// ```
pub const MSXY: f64 = 0.0016;
/// MSZ (A001Mc): z magnetometer scale factor, 1σ.
///
/// ```
/// assert_eq!(magfix_fit::owsg::MSZ, 0.0016);
/// ```
pub const MSZ: f64 = 0.0016;

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = include_str!("../data/owsg_a_rev5_1_msa_terms.csv");

    /// Magnitude of `code` of `tool` in the shipped OWSG extract.
    fn magnitude(tool: &str, code: &str) -> f64 {
        FILE.lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|f| f[0] == tool && f[3] == code)
            .unwrap_or_else(|| panic!("{tool} {code} not in the file"))[8]
            .parse()
            .unwrap()
    }

    #[test]
    fn constants_are_the_published_magnitudes() {
        assert_eq!(MFI_OS_NT, magnitude("MWD+SRGM+AX", "MFI-OS"));
        assert_eq!(MDI_OS_DEG, magnitude("MWD+SRGM+AX", "MDI-OS"));
        for tool in ["MWD+IFR1+AX", "MWD+IFR2+AX+SAG"] {
            assert_eq!(MFI_CI_NT, magnitude(tool, "MFI-CI"));
            assert_eq!(MFI_OI_NT, magnitude(tool, "MFI-OI"));
        }
        assert_eq!(IFR1_MDI_CI_DEG, magnitude("MWD+IFR1+AX", "MDI-CI"));
        assert_eq!(MDI_OI_DEG, magnitude("MWD+IFR1+AX", "MDI-OI"));
        assert_eq!(IFR2_MDI_CI_DEG, magnitude("MWD+IFR2+AX+SAG", "MDI-CI"));
        assert_eq!(IFR2_MDI_OI_DEG, magnitude("MWD+IFR2+AX+SAG", "MDI-OI"));
        assert_eq!(MBXY_NT, magnitude("MWD+SRGM", "MBXY-TI1S"));
        assert_eq!(MBXY_NT, magnitude("MWD+SRGM", "MBXY-TI2S"));
        assert_eq!(MBZ_NT, magnitude("MWD+SRGM", "MBZ"));
        assert_eq!(MSXY, magnitude("MWD+SRGM", "MSXY-TI1S"));
        assert_eq!(MSZ, magnitude("MWD+SRGM", "MSZ"));
        // The units are the file's.
        assert!(FILE.contains("MFI-OS,MWD: Total Magnetic Field"));
        let units = |tool: &str, code: &str| {
            FILE.lines()
                .map(|l| l.split(',').collect::<Vec<_>>())
                .find(|f| f[0] == tool && f[3] == code)
                .unwrap()[9]
                .to_string()
        };
        assert_eq!(units("MWD+SRGM+AX", "MFI-OS"), "nT");
        assert_eq!(units("MWD+SRGM+AX", "MDI-OS"), "deg");
    }
}
