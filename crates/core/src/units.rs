//! The units of the readings: the accelerometer's (`GUnit`, with standard
//! gravity) and the magnetometer's (`BUnit`).

use std::fmt;

/// Standard gravity, m/s².
///
/// ```
/// use magfix_core::{G_STANDARD, GUnit};
/// assert_eq!(G_STANDARD, 9.80665);
/// assert_eq!(GUnit::Mps2.one_g(), G_STANDARD);
/// ```
pub const G_STANDARD: f64 = 9.80665;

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

/// Unit of the magnetometer columns. magfix works in nT; readings in another
/// unit are converted on the way in ([`BUnit::nt_per_unit`]).
///
/// The Earth's field is 22 000–67 000 nT everywhere (20 000–70 000 with a
/// margin), i.e. 20–70 µT or 0.2–0.7 gauss. [`BUnit::detect`] accepts a
/// group's median |B| within a factor 4 below and 3 above that (for
/// interference): 5 000–200 000 nT, 5–200 µT, 0.05–2 gauss. The windows are
/// disjoint (each spans a factor 40, the units differ by 100 and 1000), so a
/// detected unit is never ambiguous; a median between them (e.g. 1 000, or
/// 2–5) is no plausible unit and the group is refused. Milligauss (200–700
/// for the Earth's field) would overlap the µT window and is not detected.
///
/// ```
/// use magfix_core::BUnit;
/// assert_eq!(BUnit::detect(49_870.0), Some(BUnit::Nt));
/// assert_eq!(BUnit::detect(49.87), Some(BUnit::Ut));
/// assert_eq!(BUnit::detect(0.4987), Some(BUnit::Gauss));
/// assert_eq!(BUnit::detect(1_000.0), None); // between the µT and nT windows
/// assert_eq!(BUnit::Ut.nt_per_unit(), 1_000.0);
/// assert_eq!("µT".parse::<BUnit>(), Ok(BUnit::Ut));
/// assert_eq!(BUnit::Gauss.to_string(), "gauss");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BUnit {
    /// Nanotesla (|B| ≈ 50 000).
    Nt,
    /// Microtesla (|B| ≈ 50).
    Ut,
    /// Gauss (|B| ≈ 0.5; 1 gauss = 100 000 nT).
    Gauss,
}

impl BUnit {
    /// Every unit, in the order detection tries them.
    ///
    /// ```
    /// use magfix_core::BUnit;
    /// assert_eq!(BUnit::ALL, [BUnit::Nt, BUnit::Ut, BUnit::Gauss]);
    /// ```
    pub const ALL: [BUnit; 3] = [BUnit::Nt, BUnit::Ut, BUnit::Gauss];

    /// The Earth's field range the detection windows are built on, nT.
    ///
    /// ```
    /// use magfix_core::BUnit;
    /// // The Earth's field in any unit is detected as that unit, at both ends.
    /// let (lo, hi) = BUnit::EARTH_FIELD_NT;
    /// for u in BUnit::ALL {
    ///     assert_eq!(BUnit::detect(lo / u.nt_per_unit()), Some(u));
    ///     assert_eq!(BUnit::detect(hi / u.nt_per_unit()), Some(u));
    /// }
    /// ```
    pub const EARTH_FIELD_NT: (f64, f64) = (20_000.0, 70_000.0);
    /// The detection window, nT: the median |B| of a group, converted to nT,
    /// must lie within it (the Earth's field ÷ 4 to about × 2.9).
    ///
    /// ```
    /// use magfix_core::BUnit;
    /// let (e, w) = (BUnit::EARTH_FIELD_NT, BUnit::WINDOW_NT);
    /// assert_eq!(w.0, e.0 / 4.0);
    /// assert!(w.1 > 2.85 * e.1 && w.1 < 2.9 * e.1);
    /// assert_eq!(BUnit::detect(w.0), Some(BUnit::Nt));
    /// assert_eq!(BUnit::detect(w.1), Some(BUnit::Nt));
    /// // Just outside, no unit fits (µT or gauss would be far out too).
    /// assert_eq!(BUnit::detect(w.1 + 1.0), None);
    /// ```
    pub const WINDOW_NT: (f64, f64) = (5_000.0, 200_000.0);

    /// nT in one unit.
    ///
    /// ```
    /// # use magfix_core::BUnit;
    /// assert_eq!(BUnit::Nt.nt_per_unit(), 1.0);
    /// assert_eq!(BUnit::Gauss.nt_per_unit(), 100_000.0);
    /// ```
    pub fn nt_per_unit(self) -> f64 {
        match self {
            BUnit::Nt => 1.0,
            BUnit::Ut => 1_000.0,
            BUnit::Gauss => 100_000.0,
        }
    }

    /// The unit in which a typical |B| (e.g. a group's median) lies within
    /// [`BUnit::WINDOW_NT`]; `None` when no unit does (NaN included).
    ///
    /// ```
    /// # use magfix_core::BUnit;
    /// assert_eq!(BUnit::detect(4_999.0), None);
    /// assert_eq!(BUnit::detect(200.0), Some(BUnit::Ut));
    /// assert_eq!(BUnit::detect(f64::NAN), None);
    /// ```
    pub fn detect(typical_b_total: f64) -> Option<BUnit> {
        let (lo, hi) = Self::WINDOW_NT;
        BUnit::ALL.into_iter().find(|u| {
            let nt = typical_b_total * u.nt_per_unit();
            (lo..=hi).contains(&nt)
        })
    }
}

impl std::str::FromStr for BUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_lowercase().as_str() {
            "nt" => Ok(BUnit::Nt),
            "ut" | "µt" | "μt" => Ok(BUnit::Ut),
            "gauss" | "gs" => Ok(BUnit::Gauss),
            other => Err(format!(
                "unknown magnetometer unit '{other}' (expected nt, ut or gauss)"
            )),
        }
    }
}

impl fmt::Display for BUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BUnit::Nt => "nt",
            BUnit::Ut => "ut",
            BUnit::Gauss => "gauss",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_cover_the_earth_field_in_each_unit_and_are_disjoint() {
        let (lo, hi) = BUnit::EARTH_FIELD_NT;
        for u in [BUnit::Nt, BUnit::Ut, BUnit::Gauss] {
            for nt in [lo, 50_000.0, hi, lo / 3.9, hi * 2.8] {
                assert_eq!(BUnit::detect(nt / u.nt_per_unit()), Some(u), "{u} {nt}");
            }
        }
        // Every raw value is detected as at most one unit: scan 1e-3..1e7.
        let mut x = 1e-3_f64;
        while x < 1e7 {
            let n = [BUnit::Nt, BUnit::Ut, BUnit::Gauss]
                .iter()
                .filter(|u| {
                    let nt = x * u.nt_per_unit();
                    (BUnit::WINDOW_NT.0..=BUnit::WINDOW_NT.1).contains(&nt)
                })
                .count();
            assert!(n <= 1, "{x} fits {n} units");
            x *= 1.01;
        }
        for gap in [2.5, 1_000.0, 3e5, 0.01, 0.0, -50_000.0, f64::INFINITY] {
            assert_eq!(BUnit::detect(gap), None, "{gap}");
        }
    }
}
