use crate::{FieldComponents, G_STANDARD, Reference};
use std::fmt;

/// Unit of the accelerometer columns.
///
/// ```
/// use magfix_core::GUnit;
/// assert_eq!(GUnit::detect(9.81), Some(GUnit::Mps2));
/// assert_eq!(GUnit::detect(1.001), Some(GUnit::G));
/// assert_eq!(GUnit::detect(998.0), Some(GUnit::Mg));
/// assert_eq!(GUnit::detect(4.0), None);
/// assert_eq!("mps2".parse::<GUnit>(), Ok(GUnit::Mps2));
/// assert_eq!("mg".parse::<GUnit>(), Ok(GUnit::Mg));
/// ```
///
/// Detection windows (median |G| of a group): g 0.8–1.2, m/s² 7.85–11.8,
/// milli-g 800–1200 (1 g ± 20 % in each unit; the windows are disjoint).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GUnit {
    /// Standard gravities (a tool at rest reads |G| ≈ 1).
    G,
    /// Metres per second squared (|G| ≈ 9.80665).
    Mps2,
    /// Milli-g (|G| ≈ 1000).
    Mg,
}

impl GUnit {
    /// Every unit, in the order detection tries them.
    ///
    /// ```
    /// # use magfix_core::GUnit;
    /// assert_eq!(GUnit::ALL, [GUnit::G, GUnit::Mps2, GUnit::Mg]);
    /// ```
    pub const ALL: [GUnit; 3] = [GUnit::G, GUnit::Mps2, GUnit::Mg];

    /// One standard gravity in this unit.
    ///
    /// ```
    /// # use magfix_core::GUnit;
    /// assert_eq!(GUnit::G.one_g(), 1.0);
    /// ```
    pub fn one_g(self) -> f64 {
        match self {
            GUnit::G => 1.0,
            GUnit::Mps2 => G_STANDARD,
            GUnit::Mg => 1000.0,
        }
    }

    /// The unit whose 1 g lies within 20 % of a typical |G| (e.g. the median
    /// over a file); `None` when neither does (then ask the user).
    ///
    /// ```
    /// # use magfix_core::GUnit;
    /// assert_eq!(GUnit::detect(f64::NAN), None);
    /// ```
    pub fn detect(typical_g_total: f64) -> Option<GUnit> {
        GUnit::ALL
            .into_iter()
            .find(|u| (typical_g_total / u.one_g() - 1.0).abs() <= 0.2)
    }
}

impl std::str::FromStr for GUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "g" => Ok(GUnit::G),
            "mps2" | "m/s2" | "m/s^2" => Ok(GUnit::Mps2),
            "mg" => Ok(GUnit::Mg),
            other => Err(format!(
                "unknown gravity unit '{other}' (expected g, mps2 or mg)"
            )),
        }
    }
}

impl GUnit {
    /// The unit's name as written on the command line and in summaries
    /// (`g`, `mps2`, `mg`; the same as `Display`).
    ///
    /// ```
    /// assert_eq!(magfix_core::GUnit::Mps2.symbol(), "mps2");
    /// ```
    pub fn symbol(self) -> &'static str {
        match self {
            GUnit::G => "g",
            GUnit::Mps2 => "mps2",
            GUnit::Mg => "mg",
        }
    }
}

impl fmt::Display for GUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// QC tolerances. Defaults: G ±2.5 mg, B ±300 nT, dip ±0.45° (the ISCWSA
/// raw-data check is 300 nT and 0.25°: use [`QcTolerances::iscwsa`]).
///
/// ```
/// use magfix_core::QcTolerances;
/// let t = QcTolerances::default();
/// assert_eq!((t.g_mg, t.b_nt, t.dip_deg), (2.5, 300.0, 0.45));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QcTolerances {
    /// |G − 1 g| limit, milli-g.
    pub g_mg: f64,
    /// |B − F| limit, nT.
    pub b_nt: f64,
    /// |dip − D| limit, degrees.
    pub dip_deg: f64,
}

impl Default for QcTolerances {
    fn default() -> Self {
        Self {
            g_mg: 2.5,
            b_nt: 300.0,
            dip_deg: 0.45,
        }
    }
}

impl QcTolerances {
    /// The ISCWSA raw-data limits for B and dip (300 nT, 0.25°), G ±2.5 mg.
    ///
    /// ```
    /// # use magfix_core::QcTolerances;
    /// assert_eq!(QcTolerances::iscwsa().dip_deg, 0.25);
    /// ```
    pub fn iscwsa() -> Self {
        Self {
            g_mg: 2.5,
            b_nt: 300.0,
            dip_deg: 0.25,
        }
    }
}

/// Outcome of the per-sample QC checks.
///
/// Displayed as `pass` or the failed checks joined by `;` in the fixed order
/// `g_total;b_total;dip` — the `qc` column of the output.
///
/// ```
/// use magfix_core::{field_components, QcFlags, QcTolerances, Reference, GUnit, Vector3};
/// let r = Reference::new(50_000.0, 53.13010235415598).unwrap();
/// let f = field_components(&Vector3::z(), &Vector3::new(30_000.0, 0.0, 40_000.0)).unwrap();
/// let q = QcFlags::check(&f, &r, GUnit::G, &QcTolerances::default());
/// assert!(q.is_pass());
/// assert_eq!(q.to_string(), "pass");
/// let f = field_components(&Vector3::z(), &Vector3::new(30_000.0, 0.0, 41_000.0)).unwrap();
/// assert_eq!(QcFlags::check(&f, &r, GUnit::G, &QcTolerances::default()).to_string(), "b_total;dip");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct QcFlags {
    /// G-total outside tolerance.
    pub g_total: bool,
    /// B-total outside tolerance.
    pub b_total: bool,
    /// Dip outside tolerance.
    pub dip: bool,
}

impl QcFlags {
    /// Checks one sample's QC quantities against a reference.
    ///
    /// ```
    /// # use magfix_core::{field_components, QcFlags, QcTolerances, Reference, GUnit, Vector3};
    /// let r = Reference::new(50_000.0, 53.13010235415598).unwrap();
    /// let f = field_components(&Vector3::new(0.0, 0.0, 1.01), &Vector3::new(30_000.0, 0.0, 40_000.0)).unwrap();
    /// assert!(QcFlags::check(&f, &r, GUnit::G, &QcTolerances::default()).g_total);
    /// ```
    // `!(dev <= tol)` on purpose: a NaN deviation fails the check.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn check(
        f: &FieldComponents,
        reference: &Reference,
        unit: GUnit,
        tol: &QcTolerances,
    ) -> Self {
        let g_dev_mg = (f.g_total / unit.one_g() - 1.0) * 1000.0;
        Self {
            g_total: !(g_dev_mg.abs() <= tol.g_mg),
            b_total: !((f.b_total - reference.total_nt()).abs() <= tol.b_nt),
            dip: !((f.dip_deg - reference.dip_deg()).abs() <= tol.dip_deg),
        }
    }

    /// `true` when no check failed.
    ///
    /// ```
    /// # use magfix_core::QcFlags;
    /// assert!(QcFlags::default().is_pass());
    /// ```
    pub fn is_pass(&self) -> bool {
        !(self.g_total || self.b_total || self.dip)
    }
}

impl fmt::Display for QcFlags {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_pass() {
            return f.write_str("pass");
        }
        let mut first = true;
        for (failed, name) in [
            (self.g_total, "g_total"),
            (self.b_total, "b_total"),
            (self.dip, "dip"),
        ] {
            if failed {
                if !first {
                    f.write_str(";")?;
                }
                f.write_str(name)?;
                first = false;
            }
        }
        Ok(())
    }
}
