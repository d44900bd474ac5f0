//! Ellipses to draw and points to test against them: the outline of a
//! horizontal ellipse, the stations at regular intervals along a
//! trajectory, and how many σ a point lies from a station.

use crate::mincurv::Trajectory;
use crate::propagate::{Cov3, Ellipse};

impl Ellipse {
    /// `n` points (north, east) of the ellipse's outline around the centre
    /// (`north`, `east`), the first repeated at the end to close it; from
    /// the major axis's end on the azimuth side, clockwise seen from
    /// above. Fewer than 3 points give 3.
    ///
    /// ```
    /// use magfix_survey::Ellipse;
    /// // 4 × 1 with its major axis north-east.
    /// let e = Ellipse { semi_major: 4.0, semi_minor: 1.0, azimuth_deg: 45.0 };
    /// let pts = e.outline(100.0, 200.0, 36);
    /// assert_eq!(pts.len(), 37);
    /// assert_eq!(pts[0], pts[36]);
    /// let h = 4.0 / 2f64.sqrt();
    /// assert!((pts[0].0 - (100.0 + h)).abs() < 1e-12 && (pts[0].1 - (200.0 + h)).abs() < 1e-12);
    /// // Every point is on the ellipse: its distance in σ is the ellipse's.
    /// for &(n, e_) in &pts {
    ///     let (dn, de) = (n - 100.0, e_ - 200.0);
    ///     let (u, v) = (dn * h / 4.0 + de * h / 4.0, -dn * h / 4.0 + de * h / 4.0);
    ///     assert!(((u / 4.0).powi(2) + v.powi(2) - 1.0).abs() < 1e-12);
    /// }
    /// ```
    pub fn outline(&self, north: f64, east: f64, n: usize) -> Vec<(f64, f64)> {
        let n = n.max(3);
        let (s, c) = self.azimuth_deg.to_radians().sin_cos();
        // Major axis (north, east) = (cos θ, sin θ); minor (−sin θ, cos θ).
        let mut pts: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let phi = std::f64::consts::TAU * k as f64 / n as f64;
                let (sp, cp) = phi.sin_cos();
                let (a, b) = (self.semi_major * cp, self.semi_minor * sp);
                (north + a * c - b * s, east + a * s + b * c)
            })
            .collect();
        pts.push(pts[0]);
        pts
    }
}

impl Cov3 {
    /// How many σ the horizontal offset (`d_north`, `d_east`) lies from
    /// the centre: √(dᵀ C⁻¹ d) over the north–east block, the k of the
    /// [`Cov3::horizontal_ellipse`] through the point. `None` when the
    /// block is singular (a zero-width ellipse) or not finite.
    ///
    /// ```
    /// use magfix_survey::Cov3;
    /// let c = Cov3 { nn: 4.0, ee: 1.0, ..Cov3::default() };
    /// assert!((c.horizontal_sigma_distance(2.0, 0.0).unwrap() - 1.0).abs() < 1e-12);
    /// assert!((c.horizontal_sigma_distance(0.0, 3.0).unwrap() - 3.0).abs() < 1e-12);
    /// assert_eq!(Cov3::default().horizontal_sigma_distance(1.0, 0.0), None);
    /// ```
    pub fn horizontal_sigma_distance(&self, d_north: f64, d_east: f64) -> Option<f64> {
        let det = self.nn * self.ee - self.ne * self.ne;
        let scale = self.nn.abs().max(self.ee.abs());
        if !(det > 1e-12 * scale * scale) || !det.is_finite() {
            return None;
        }
        let q = (self.ee * d_north * d_north - 2.0 * self.ne * d_north * d_east
            + self.nn * d_east * d_east)
            / det;
        let k = q.max(0.0).sqrt();
        k.is_finite().then_some(k)
    }

    /// How many σ the offset `d` = (north, east, down) lies from the
    /// centre in three dimensions: √(dᵀ C⁻¹ d), the k of the ellipsoid
    /// through the point. `None` when the covariance is singular or not
    /// finite.
    ///
    /// ```
    /// use magfix_survey::Cov3;
    /// let c = Cov3 { nn: 4.0, ee: 1.0, vv: 9.0, ..Cov3::default() };
    /// let k = c.sigma_distance([2.0, 1.0, 3.0]).unwrap();
    /// assert!((k - 3f64.sqrt()).abs() < 1e-12);
    /// // Correlated: along the long diagonal of nn = ee = 1, ne = 0.5.
    /// let c = Cov3 { nn: 1.0, ee: 1.0, vv: 1.0, ne: 0.5, ..Cov3::default() };
    /// let d = 1.5f64.sqrt() / 2f64.sqrt();
    /// assert!((c.sigma_distance([d, d, 0.0]).unwrap() - 1.0).abs() < 1e-12);
    /// ```
    pub fn sigma_distance(&self, d: [f64; 3]) -> Option<f64> {
        let m = self.matrix();
        // Cofactors of the symmetric matrix.
        let c00 = m[1][1] * m[2][2] - m[1][2] * m[1][2];
        let c01 = m[0][2] * m[1][2] - m[0][1] * m[2][2];
        let c02 = m[0][1] * m[1][2] - m[0][2] * m[1][1];
        let c11 = m[0][0] * m[2][2] - m[0][2] * m[0][2];
        let c12 = m[0][1] * m[0][2] - m[0][0] * m[1][2];
        let c22 = m[0][0] * m[1][1] - m[0][1] * m[0][1];
        let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
        let scale = self.trace().abs();
        if !(det > 1e-15 * scale * scale * scale) || !det.is_finite() {
            return None;
        }
        let q = (c00 * d[0] * d[0]
            + c11 * d[1] * d[1]
            + c22 * d[2] * d[2]
            + 2.0 * (c01 * d[0] * d[1] + c02 * d[0] * d[2] + c12 * d[1] * d[2]))
            / det;
        let k = q.max(0.0).sqrt();
        k.is_finite().then_some(k)
    }
}

impl Cov3 {
    /// The covariance in the frame of a vertical section along
    /// `azimuth_deg`: first axis along the section (horizontal, at that
    /// azimuth), second axis down, third the horizontal normal to the
    /// section (90° clockwise from it). Its
    /// [`horizontal_ellipse`](Cov3::horizontal_ellipse) is then the ellipse
    /// in the section's plane, its azimuth the major axis's angle from the
    /// section axis toward down, and [`Ellipse::outline`] gives (section,
    /// down) points.
    ///
    /// ```
    /// use magfix_survey::Cov3;
    /// // North 9, east 4, down 1: a section along east sees 4 and 1.
    /// let c = Cov3 { nn: 9.0, ee: 4.0, vv: 1.0, ..Cov3::default() };
    /// let s = c.in_vertical_section(90.0);
    /// assert!((s.nn - 4.0).abs() < 1e-12 && (s.ee - 1.0).abs() < 1e-12 && (s.vv - 9.0).abs() < 1e-12);
    /// let e = s.horizontal_ellipse(2.0);
    /// assert!((e.semi_major - 4.0).abs() < 1e-12 && (e.semi_minor - 2.0).abs() < 1e-12);
    /// assert!(e.azimuth_deg.abs() < 1e-9); // along the section
    /// ```
    pub fn in_vertical_section(&self, azimuth_deg: f64) -> Cov3 {
        let (s, c) = azimuth_deg.to_radians().sin_cos();
        let axes = [[c, s, 0.0], [0.0, 0.0, 1.0], [-s, c, 0.0]];
        let m = self.matrix();
        let q = |i: usize, j: usize| {
            let (a, b) = (axes[i], axes[j]);
            (0..3)
                .map(|r| a[r] * (0..3).map(|k| m[r][k] * b[k]).sum::<f64>())
                .sum::<f64>()
        };
        Cov3 {
            nn: q(0, 0),
            ee: q(1, 1),
            vv: q(2, 2),
            ne: q(0, 1),
            nv: q(0, 2),
            ev: q(1, 2),
        }
    }
}

impl Trajectory {
    /// Indices of about `count` points at regular measured-depth
    /// intervals, for drawing ellipses along the well: for each of
    /// `count` depths spaced evenly from the first point's md (excluded)
    /// to the last's, the nearest point; in order, without repeats; the
    /// last point always included. Empty for an empty trajectory or
    /// `count` 0.
    ///
    /// ```
    /// use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
    /// let s: Vec<Station> = (0..=100).map(|k| Station::new(10.0 * k as f64, 0.0, 0.0)).collect();
    /// let t = minimum_curvature(&s, &TieOn::default(), LengthUnit::Metre)?;
    /// assert_eq!(t.regular_indices(4), [25, 50, 75, 100]);
    /// assert_eq!(t.regular_indices(1000).len(), 100); // every point after the first
    /// # Ok::<(), magfix_survey::SurveyError>(())
    /// ```
    pub fn regular_indices(&self, count: usize) -> Vec<usize> {
        let p = &self.points;
        let (Some(first), Some(last)) = (p.first(), p.last()) else {
            return Vec::new();
        };
        if count == 0 {
            return Vec::new();
        }
        let span = last.md - first.md;
        let mut out: Vec<usize> = Vec::with_capacity(count);
        for j in 1..=count {
            let target = first.md + span * j as f64 / count as f64;
            let k = p.partition_point(|q| q.md < target).min(p.len() - 1);
            let k = if k > 0 && (target - p[k - 1].md) < (p[k].md - target) {
                k - 1
            } else {
                k
            };
            if (p.len() == 1 || k > 0) && out.last() != Some(&k) {
                out.push(k);
            }
        }
        if out.last() != Some(&(p.len() - 1)) {
            out.push(p.len() - 1);
        }
        out
    }
}
