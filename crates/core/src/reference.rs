use crate::CoreError;

/// The reference geomagnetic field at the well: total field, dip and,
/// optionally, declination and grid convergence.
///
/// The fields are private: a `Reference` is only built by [`Reference::new`]
/// and the `with_*` methods, or deserialized through the same checks, so
/// every value in one is in its range (total field positive and finite, dip
/// within ±90°, declination and grid convergence within ±180°). It serializes
/// as `{"total_nt", "dip_deg", "declination_deg", "grid_convergence_deg"}`.
///
/// ```
/// use magfix_core::Reference;
/// let r = Reference::new(50_000.0, 72.0)?.with_declination(-4.0)?;
/// assert!((r.bv_nt() - 47_552.826).abs() < 1e-3);
/// assert!((r.bh_nt() - 15_450.850).abs() < 1e-3);
/// assert_eq!((r.total_nt(), r.dip_deg(), r.declination_deg()), (50_000.0, 72.0, Some(-4.0)));
/// // Deserializing checks the same ranges.
/// let bad = r#"{"total_nt": -1.0, "dip_deg": 60.0, "declination_deg": null, "grid_convergence_deg": null}"#;
/// assert!(serde_json::from_str::<Reference>(bad).is_err());
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "ReferenceFields")]
pub struct Reference {
    total_nt: f64,
    dip_deg: f64,
    declination_deg: Option<f64>,
    grid_convergence_deg: Option<f64>,
}

/// The serialized form of a [`Reference`], checked by `TryFrom`.
#[derive(serde::Deserialize)]
struct ReferenceFields {
    total_nt: f64,
    dip_deg: f64,
    #[serde(default)]
    declination_deg: Option<f64>,
    #[serde(default)]
    grid_convergence_deg: Option<f64>,
}

impl TryFrom<ReferenceFields> for Reference {
    type Error = CoreError;
    fn try_from(f: ReferenceFields) -> Result<Self, CoreError> {
        let mut r = Reference::new(f.total_nt, f.dip_deg)?;
        if let Some(d) = f.declination_deg {
            r = r.with_declination(d)?;
        }
        if let Some(c) = f.grid_convergence_deg {
            r = r.with_grid_convergence(c)?;
        }
        Ok(r)
    }
}

/// Whether `v` is a valid total field, nT: positive and finite.
const fn total_ok(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Whether `v` is a finite angle within ±`limit` degrees.
const fn angle_ok(v: f64, limit: f64) -> bool {
    v.is_finite() && -limit <= v && v <= limit
}

/// Checks an angle against ±`limit` degrees.
fn angle_within(what: &str, v: f64, limit: f64) -> Result<f64, CoreError> {
    if angle_ok(v, limit) {
        Ok(v)
    } else {
        Err(CoreError::InvalidReference(format!(
            "{what} must be within [-{limit}, {limit}] degrees, got {v}"
        )))
    }
}

impl Reference {
    /// Largest |declination| and |grid convergence| accepted, degrees: an
    /// angle between two norths is at most half a turn.
    ///
    /// ```
    /// assert_eq!(magfix_core::Reference::MAX_ANGLE_DEG, 180.0);
    /// ```
    pub const MAX_ANGLE_DEG: f64 = 180.0;

    /// The range of total field, nT, that the Earth's main field can have
    /// (about 22 000 to 67 000 nT at the surface) with a wide margin: what a
    /// correction accepts as a reference (`magfix::CorrectOptions::validate`).
    /// [`Reference::new`] itself accepts any positive field (e.g. unit
    /// vectors in tests).
    ///
    /// ```
    /// assert_eq!(magfix_core::Reference::EARTH_TOTAL_NT, (1_000.0, 100_000.0));
    /// ```
    pub const EARTH_TOTAL_NT: (f64, f64) = (1_000.0, 100_000.0);

    /// A reference from total field (nT) and dip (degrees); checks the ranges
    /// (total field positive and finite, dip within [−90, 90]).
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert!(Reference::new(-1.0, 60.0).is_err());
    /// assert!(Reference::new(f64::INFINITY, 60.0).is_err());
    /// assert!(Reference::new(48_000.0, 91.0).is_err());
    /// ```
    pub fn new(total_nt: f64, dip_deg: f64) -> Result<Self, CoreError> {
        if !total_ok(total_nt) {
            return Err(CoreError::InvalidReference(format!(
                "total field must be a positive number of nT, got {total_nt}"
            )));
        }
        let dip_deg = angle_within("dip", dip_deg, 90.0)?;
        Ok(Self {
            total_nt,
            dip_deg,
            declination_deg: None,
            grid_convergence_deg: None,
        })
    }

    /// [`Reference::new`] for constants: the same checks in a `const fn`,
    /// `None` where `new` returns an error. In a `const` item, matching
    /// `None` to a `panic!` turns a value out of range into a compile
    /// error, so a literal reference needs no `unwrap` at run time.
    ///
    /// ```
    /// use magfix_core::Reference;
    /// const R: Reference = match Reference::new_const(50_000.0, 65.0) {
    ///     Some(r) => r,
    ///     None => panic!("out of range"),
    /// };
    /// assert_eq!(Some(R), Reference::new(50_000.0, 65.0).ok());
    /// assert_eq!((R.total_nt(), R.dip_deg(), R.declination_deg()), (50_000.0, 65.0, None));
    /// // The ranges of `new`, bounds included.
    /// for (f, d) in [(0.0, 0.0), (-1.0, 10.0), (f64::NAN, 10.0), (f64::INFINITY, 10.0),
    ///                (1.0, 90.000001), (1.0, -91.0), (1.0, f64::NAN)] {
    ///     assert_eq!(Reference::new_const(f, d), None, "{f} {d}");
    ///     assert!(Reference::new(f, d).is_err());
    /// }
    /// assert!(Reference::new_const(f64::MIN_POSITIVE, -90.0).is_some());
    /// assert!(Reference::new_const(f64::MAX, 90.0).is_some());
    /// ```
    ///
    /// A constant out of range does not compile:
    ///
    /// ```compile_fail
    /// use magfix_core::Reference;
    /// const R: Reference = match Reference::new_const(50_000.0, 95.0) {
    ///     Some(r) => r,
    ///     None => panic!("dip out of range"),
    /// };
    /// ```
    pub const fn new_const(total_nt: f64, dip_deg: f64) -> Option<Self> {
        if total_ok(total_nt) && angle_ok(dip_deg, 90.0) {
            Some(Self {
                total_nt,
                dip_deg,
                declination_deg: None,
                grid_convergence_deg: None,
            })
        } else {
            None
        }
    }

    /// The same reference with a declination (degrees, positive east),
    /// within ±180°.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0)?.with_declination(-4.0)?;
    /// assert_eq!(r.declination_deg(), Some(-4.0));
    /// assert!(r.with_declination(f64::NAN).is_err());
    /// assert!(r.with_declination(1e20).is_err());
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn with_declination(mut self, declination_deg: f64) -> Result<Self, CoreError> {
        self.declination_deg = Some(angle_within(
            "declination",
            declination_deg,
            Self::MAX_ANGLE_DEG,
        )?);
        Ok(self)
    }

    /// The same reference with a grid convergence (degrees), within ±180°.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0)?.with_grid_convergence(1.5)?;
    /// assert_eq!(r.grid_convergence_deg(), Some(1.5));
    /// assert!(r.with_grid_convergence(f64::INFINITY).is_err());
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn with_grid_convergence(mut self, convergence_deg: f64) -> Result<Self, CoreError> {
        self.grid_convergence_deg = Some(angle_within(
            "grid convergence",
            convergence_deg,
            Self::MAX_ANGLE_DEG,
        )?);
        Ok(self)
    }

    /// Total field F, nT (positive, finite).
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert_eq!(Reference::new(48_000.0, 60.0)?.total_nt(), 48_000.0);
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn total_nt(&self) -> f64 {
        self.total_nt
    }

    /// Dip D, degrees, positive down, in [−90, 90].
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert_eq!(Reference::new(48_000.0, -60.0)?.dip_deg(), -60.0);
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn dip_deg(&self) -> f64 {
        self.dip_deg
    }

    /// Declination δ, degrees, positive east; `None` when unknown.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert_eq!(Reference::new(48_000.0, 60.0)?.declination_deg(), None);
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn declination_deg(&self) -> Option<f64> {
        self.declination_deg
    }

    /// Grid convergence, degrees (grid azimuth = true azimuth − convergence);
    /// `None` when unknown.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert_eq!(Reference::new(48_000.0, 60.0)?.grid_convergence_deg(), None);
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn grid_convergence_deg(&self) -> Option<f64> {
        self.grid_convergence_deg
    }

    /// Vertical component Bv = F sin D (positive down), nT.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert!((Reference::new(50_000.0, 90.0).unwrap().bv_nt() - 50_000.0).abs() < 1e-9);
    /// ```
    pub fn bv_nt(&self) -> f64 {
        self.total_nt * self.dip_deg.to_radians().sin()
    }

    /// Horizontal component Bh = F cos D, nT.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert!((Reference::new(50_000.0, 0.0).unwrap().bh_nt() - 50_000.0).abs() < 1e-9);
    /// ```
    pub fn bh_nt(&self) -> f64 {
        self.total_nt * self.dip_deg.to_radians().cos()
    }

    /// True azimuth from a magnetic one (adds the declination), when known.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0)?.with_declination(-4.0)?;
    /// assert_eq!(r.true_azimuth_deg(79.0), Some(75.0));
    /// assert_eq!(r.true_azimuth_deg(2.0), Some(358.0));
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn true_azimuth_deg(&self, magnetic_deg: f64) -> Option<f64> {
        self.declination_deg
            .map(|d| crate::wrap_deg(magnetic_deg + d))
    }

    /// Grid azimuth (true − convergence), when both are known.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0)?.with_declination(-4.0)?.with_grid_convergence(1.0)?;
    /// assert_eq!(r.grid_azimuth_deg(79.0), Some(74.0));
    /// # Ok::<(), magfix_core::CoreError>(())
    /// ```
    pub fn grid_azimuth_deg(&self, magnetic_deg: f64) -> Option<f64> {
        let t = self.true_azimuth_deg(magnetic_deg)?;
        self.grid_convergence_deg.map(|c| crate::wrap_deg(t - c))
    }
}
