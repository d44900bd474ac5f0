use crate::CoreError;

/// The reference geomagnetic field at the well: total field, dip and,
/// optionally, declination and grid convergence.
///
/// ```
/// use magfix_core::Reference;
/// let r = Reference::new(50_000.0, 72.0)?.with_declination(-4.0);
/// assert!((r.bv_nt() - 47_552.826).abs() < 1e-3);
/// assert!((r.bh_nt() - 15_450.850).abs() < 1e-3);
/// # Ok::<(), magfix_core::CoreError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reference {
    /// Total field F, nT (> 0).
    pub total_nt: f64,
    /// Dip D, degrees, positive down, in [−90, 90].
    pub dip_deg: f64,
    /// Declination δ, degrees, positive east; `None` when unknown.
    pub declination_deg: Option<f64>,
    /// Grid convergence, degrees (grid azimuth = true azimuth − convergence).
    pub grid_convergence_deg: Option<f64>,
}

impl Reference {
    /// A reference from total field (nT) and dip (degrees); checks the ranges.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// assert!(Reference::new(-1.0, 60.0).is_err());
    /// assert!(Reference::new(48_000.0, 91.0).is_err());
    /// ```
    pub fn new(total_nt: f64, dip_deg: f64) -> Result<Self, CoreError> {
        if !(total_nt.is_finite() && total_nt > 0.0) {
            return Err(CoreError::InvalidReference(format!(
                "total field must be a positive number of nT, got {total_nt}"
            )));
        }
        if !(dip_deg.is_finite() && (-90.0..=90.0).contains(&dip_deg)) {
            return Err(CoreError::InvalidReference(format!(
                "dip must be within [-90, 90] degrees, got {dip_deg}"
            )));
        }
        Ok(Self {
            total_nt,
            dip_deg,
            declination_deg: None,
            grid_convergence_deg: None,
        })
    }

    /// The same reference with a declination (degrees, positive east).
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0).unwrap().with_declination(-4.0);
    /// assert_eq!(r.declination_deg, Some(-4.0));
    /// ```
    pub fn with_declination(mut self, declination_deg: f64) -> Self {
        self.declination_deg = Some(declination_deg);
        self
    }

    /// The same reference with a grid convergence (degrees).
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0).unwrap().with_grid_convergence(1.5);
    /// assert_eq!(r.grid_convergence_deg, Some(1.5));
    /// ```
    pub fn with_grid_convergence(mut self, convergence_deg: f64) -> Self {
        self.grid_convergence_deg = Some(convergence_deg);
        self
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
    /// let r = Reference::new(50_000.0, 72.0).unwrap().with_declination(-4.0);
    /// assert_eq!(r.true_azimuth_deg(79.0), Some(75.0));
    /// assert_eq!(r.true_azimuth_deg(2.0), Some(358.0));
    /// ```
    pub fn true_azimuth_deg(&self, magnetic_deg: f64) -> Option<f64> {
        self.declination_deg
            .map(|d| crate::wrap_deg(magnetic_deg + d))
    }

    /// Grid azimuth (true − convergence), when both are known.
    ///
    /// ```
    /// # use magfix_core::Reference;
    /// let r = Reference::new(50_000.0, 72.0).unwrap().with_declination(-4.0).with_grid_convergence(1.0);
    /// assert_eq!(r.grid_azimuth_deg(79.0), Some(74.0));
    /// ```
    pub fn grid_azimuth_deg(&self, magnetic_deg: f64) -> Option<f64> {
        let t = self.true_azimuth_deg(magnetic_deg)?;
        self.grid_convergence_deg.map(|c| crate::wrap_deg(t - c))
    }
}
