use crate::{FieldComponents, GUnit, Reference};
use std::fmt;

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
