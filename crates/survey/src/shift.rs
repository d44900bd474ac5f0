//! How far one positioning of a survey's stations lies from another (e.g.
//! the corrected survey from the uncorrected one).

use crate::{SurveyPoint, Trajectory};

/// Horizontal distance between two positions of one station,
/// √(Δnorth² + Δeast²) (`hypot`: no overflow or underflow in between).
///
/// ```
/// use magfix_survey::{horizontal_shift, SurveyPoint};
/// let a = SurveyPoint { north: 3.0, east: 4.0, tvd: 100.0, ..Default::default() };
/// let b = SurveyPoint { tvd: 90.0, ..Default::default() };
/// assert_eq!(horizontal_shift(&a, &b), 5.0);
/// ```
pub fn horizontal_shift(a: &SurveyPoint, b: &SurveyPoint) -> f64 {
    (a.north - b.north).hypot(a.east - b.east)
}

/// [`horizontal_shift`] station by station between two trajectories of the
/// same stations (paired in order; the longer one's extra points are left
/// out).
///
/// ```
/// use magfix_survey::{horizontal_shifts, minimum_curvature, LengthUnit, Station, TieOn};
/// let tie = TieOn::default();
/// let a = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(100.0, 90.0, 0.0)], &tie, LengthUnit::Metre)?;
/// let b = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(100.0, 90.0, 90.0)], &tie, LengthUnit::Metre)?;
/// let s = horizontal_shifts(&a, &b);
/// assert_eq!(s[0], 0.0);
/// // The same arc turned by 90° about the vertical: radius 200/π, chord √2 of it.
/// assert!((s[1] - 200.0 / std::f64::consts::PI * 2f64.sqrt()).abs() < 1e-9);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
pub fn horizontal_shifts(a: &Trajectory, b: &Trajectory) -> Vec<f64> {
    a.points
        .iter()
        .zip(&b.points)
        .map(|(p, q)| horizontal_shift(p, q))
        .collect()
}
