//! Minimum curvature: positions, doglegs and rates from (md, inc, azi)
//! stations, and interpolation along the arcs.
//!
//! Between two stations the well is the circular arc that leaves the first
//! station along its direction t₁ and arrives along t₂. With the dogleg
//! β = ∠(t₁, t₂) and u the unit vector normal to t₁ in the arc's plane
//! (t₂ = cos β t₁ + sin β u), the offset after a fraction s of the course
//! length ΔMD is
//!
//! ```text
//! Δr(s) = ΔMD·s · [ sinc(sβ) t₁ + (sβ/2)·sinc²(sβ/2) u ]
//! ```
//!
//! which at s = 1 is the textbook ΔMD/2 · RF · (t₁ + t₂) with the ratio
//! factor RF = tan(β/2)/(β/2), but stays exact for a dogleg of 180° (where
//! RF is infinite and t₁ + t₂ = 0) and for β → 0 (sinc by its series). β is
//! taken from half-angle identities of the inclination and azimuth
//! differences, accurate at every angle (the arccosine of the dot product
//! loses half the digits of a small dogleg).

use magfix_core::stats::wrap180_deg;
use magfix_core::wrap_deg;
use serde::Serialize;

use crate::error::{StationField, SurveyError};

/// The length unit of md, TVD, north and east.
///
/// ```
/// use magfix_survey::LengthUnit;
/// assert_eq!(LengthUnit::Metre.dls_course_length(), 30.0);
/// assert_eq!(LengthUnit::Foot.dls_course_length(), 100.0);
/// assert_eq!(LengthUnit::Foot.metres(), 0.3048);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Metres; dogleg severity in °/30 m.
    #[default]
    Metre,
    /// International feet (0.3048 m); dogleg severity in °/100 ft.
    Foot,
}

impl LengthUnit {
    /// The course length that dogleg severity, build and turn rates are
    /// expressed per: 30 (m) or 100 (ft).
    ///
    /// ```
    /// assert_eq!(magfix_survey::LengthUnit::Metre.dls_course_length(), 30.0);
    /// ```
    pub const fn dls_course_length(self) -> f64 {
        match self {
            LengthUnit::Metre => 30.0,
            LengthUnit::Foot => 100.0,
        }
    }

    /// Metres in one unit.
    ///
    /// ```
    /// assert_eq!(magfix_survey::LengthUnit::Metre.metres(), 1.0);
    /// ```
    pub const fn metres(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Foot => 0.3048,
        }
    }
}

/// One survey station: measured depth, inclination and azimuth (degrees,
/// azimuth clockwise from north; any finite azimuth is wrapped to [0, 360)).
///
/// ```
/// use magfix_survey::Station;
/// let s = Station::new(1200.0, 30.0, 45.0);
/// assert_eq!((s.md, s.inc_deg, s.azi_deg), (1200.0, 30.0, 45.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Station {
    /// Measured depth.
    pub md: f64,
    /// Inclination, degrees in [0, 180].
    pub inc_deg: f64,
    /// Azimuth, degrees.
    pub azi_deg: f64,
}

impl Station {
    /// A station from md, inclination and azimuth.
    ///
    /// ```
    /// let s = magfix_survey::Station::new(10.0, 0.0, 0.0);
    /// assert_eq!(s.md, 10.0);
    /// ```
    pub const fn new(md: f64, inc_deg: f64, azi_deg: f64) -> Self {
        Self {
            md,
            inc_deg,
            azi_deg,
        }
    }
}

/// The point the survey is tied on to: its md and position, and the
/// attitude there. When the first station is at the tie-on md it takes the
/// tie-on's position (the attitude is then the station's own); when it is
/// deeper, the course from the tie-on to it is a minimum-curvature arc that
/// leaves the tie-on with `inc_deg`/`azi_deg` (default: vertical, the usual
/// surface tie-on). `Default` is the origin at md 0, vertical.
///
/// ```
/// use magfix_survey::TieOn;
/// let t = TieOn::default();
/// assert_eq!((t.md, t.tvd, t.north, t.east, t.inc_deg), (0.0, 0.0, 0.0, 0.0, 0.0));
/// let deep = TieOn { md: 1000.0, tvd: 950.0, north: 120.0, east: -40.0, ..TieOn::default() };
/// assert_eq!(deep.inc_deg, 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TieOn {
    /// Measured depth of the tie-on point.
    pub md: f64,
    /// True vertical depth there.
    pub tvd: f64,
    /// North coordinate there.
    pub north: f64,
    /// East coordinate there.
    pub east: f64,
    /// Inclination at the tie-on (used only when the first station is deeper).
    pub inc_deg: f64,
    /// Azimuth at the tie-on (used only when the first station is deeper).
    pub azi_deg: f64,
}

/// One station of a computed trajectory. Dogleg, dogleg severity and the
/// rates describe the course that *ends* at this station (0 for the first
/// station when it is at the tie-on). Rates are degrees per
/// [`LengthUnit::dls_course_length`] (°/30 m or °/100 ft); the turn rate
/// uses the azimuth change wrapped to [−180°, 180°).
///
/// ```
/// use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
/// let t = minimum_curvature(
///     &[Station::new(0.0, 0.0, 0.0), Station::new(30.0, 3.0, 90.0)],
///     &TieOn::default(),
///     LengthUnit::Metre,
/// )?;
/// let p = &t.points[1];
/// assert!((p.dogleg_deg - 3.0).abs() < 1e-12);
/// assert!((p.dls - 3.0).abs() < 1e-12); // 3° over 30 m
/// assert!((p.build_rate - 3.0).abs() < 1e-12);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SurveyPoint {
    /// Measured depth.
    pub md: f64,
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Azimuth in [0, 360) degrees.
    pub azi_deg: f64,
    /// True vertical depth (positive down).
    pub tvd: f64,
    /// North coordinate.
    pub north: f64,
    /// East coordinate.
    pub east: f64,
    /// Dogleg of the course ending here, degrees in [0, 180].
    pub dogleg_deg: f64,
    /// Dogleg severity (°/30 m or °/100 ft).
    pub dls: f64,
    /// Build rate (inclination change per course length).
    pub build_rate: f64,
    /// Turn rate (azimuth change per course length).
    pub turn_rate: f64,
}

impl SurveyPoint {
    /// Horizontal displacement projected on the azimuth `vs_azimuth_deg`
    /// (north·cos + east·sin), from north = east = 0.
    ///
    /// ```
    /// let p = magfix_survey::SurveyPoint { north: 3.0, east: 4.0, ..Default::default() };
    /// assert!((p.vertical_section(90.0) - 4.0).abs() < 1e-12);
    /// ```
    pub fn vertical_section(&self, vs_azimuth_deg: f64) -> f64 {
        let (s, c) = vs_azimuth_deg.to_radians().sin_cos();
        self.north * c + self.east * s
    }
}

/// A computed trajectory: one [`SurveyPoint`] per input station, in md
/// order, in `unit`.
///
/// ```
/// use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
/// let t = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(100.0, 0.0, 0.0)],
///                           &TieOn::default(), LengthUnit::Foot)?;
/// assert_eq!(t.points.len(), 2);
/// assert_eq!(t.unit, LengthUnit::Foot);
/// assert!((t.points[1].tvd - 100.0).abs() < 1e-12);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    /// The stations with their positions.
    pub points: Vec<SurveyPoint>,
    /// Length unit of md and positions.
    pub unit: LengthUnit,
    /// The tie-on the trajectory was computed from (the error model
    /// starts there: its covariance is zero at the tie-on).
    pub tie_on: TieOn,
}

/// Unit direction (north, east, down) of inclination/azimuth in degrees.
#[inline]
pub(crate) fn direction(inc_deg: f64, azi_deg: f64) -> [f64; 3] {
    let (si, ci) = inc_deg.to_radians().sin_cos();
    let (sa, ca) = azi_deg.to_radians().sin_cos();
    [si * ca, si * sa, ci]
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[inline]
fn axpy(k: f64, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [k * a[0] + b[0], k * a[1] + b[1], k * a[2] + b[2]]
}

/// sin(x)/x, by its series below 1e-4 (error < x⁴/120 ≈ 1e-18).
#[inline]
pub(crate) fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// The minimum-curvature ratio factor tan(β/2)/(β/2) of a dogleg β in
/// radians; `None` at β ≥ π, where it is infinite. Below 1e-4 rad it is
/// the series 1 + β²/12 (next term β⁴/120 < 1e-18), so it tends to exactly
/// 1 without the cancellation of tan(x)/x.
///
/// ```
/// use magfix_survey::ratio_factor;
/// assert_eq!(ratio_factor(0.0), Some(1.0));
/// let b = 1e-6f64;
/// assert!((ratio_factor(b).unwrap() - (1.0 + b * b / 12.0)).abs() < 1e-18);
/// let b = 90f64.to_radians();
/// assert!((ratio_factor(b).unwrap() - 1.0 / (b / 2.0)).abs() < 1e-12); // tan 45° = 1
/// assert_eq!(ratio_factor(std::f64::consts::PI), None);
/// ```
pub fn ratio_factor(dogleg_rad: f64) -> Option<f64> {
    let b = dogleg_rad.abs();
    if !b.is_finite() || b >= std::f64::consts::PI {
        return None;
    }
    if b < 1e-4 {
        Some(1.0 + b * b / 12.0)
    } else {
        let h = b / 2.0;
        Some(h.tan() / h)
    }
}

/// Dogleg between two attitudes (degrees in, radians out) from the
/// half-angle identities
/// sin²(β/2) = sin²(ΔI/2) + sin I₁ sin I₂ sin²(ΔA/2) and
/// cos²(β/2) = cos²(ΔI/2) − sin I₁ sin I₂ sin²(ΔA/2):
/// the differences of the angles enter directly, so a dogleg of 1e-9° keeps
/// its digits (differences of direction vectors would leave ~1e-5 of it).
#[inline]
pub(crate) fn dogleg_rad(inc1: f64, azi1: f64, inc2: f64, azi2: f64) -> f64 {
    let si = (0.5 * (inc2 - inc1).to_radians()).sin_cos();
    let sa = (0.5 * (azi2 - azi1).to_radians()).sin();
    let k = inc1.to_radians().sin() * inc2.to_radians().sin() * sa * sa;
    let s2 = si.0 * si.0 + k;
    let c2 = (si.1 * si.1 - k).max(0.0);
    2.0 * s2.sqrt().atan2(c2.sqrt())
}

/// The circular arc between two directions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Arc {
    pub t1: [f64; 3],
    /// Unit normal to t1 in the arc's plane (zero for a straight course).
    pub u: [f64; 3],
    /// Dogleg, radians in [0, π].
    pub beta: f64,
}

impl Arc {
    /// The arc from (inc1, azi1) to (inc2, azi2), degrees. Exactly opposite
    /// directions define no plane: the arc is then bent towards the
    /// direction at the mean inclination and the second azimuth (a pure
    /// inclination change, e.g. 0° → 180°), or, when that is parallel to
    /// t1, straight down, or else horizontally towards the second azimuth.
    pub(crate) fn new(inc1: f64, azi1: f64, inc2: f64, azi2: f64) -> Self {
        let t1 = direction(inc1, azi1);
        let t2 = direction(inc2, azi2);
        let beta = dogleg_rad(inc1, azi1, inc2, azi2);
        let w = axpy(-dot(t1, t2), t1, t2);
        let nw = norm(w);
        let u = if nw > 1e-12 {
            [w[0] / nw, w[1] / nw, w[2] / nw]
        } else if beta < std::f64::consts::FRAC_PI_2 {
            [0.0; 3]
        } else {
            let candidates = [
                direction(0.5 * (inc1 + inc2), azi2),
                [0.0, 0.0, 1.0],
                direction(90.0, azi2),
            ];
            let mut chosen = [0.0; 3];
            for c in candidates {
                let p = axpy(-dot(c, t1), t1, c);
                let n = norm(p);
                if n >= 0.5 {
                    chosen = [p[0] / n, p[1] / n, p[2] / n];
                    break;
                }
            }
            chosen
        };
        Self { t1, u, beta }
    }

    /// Offset after the fraction `s` of a course of length `dmd`.
    #[inline]
    pub(crate) fn offset(&self, dmd: f64, s: f64) -> [f64; 3] {
        let x = s * self.beta;
        let h = sinc(0.5 * x);
        let a = dmd * s * sinc(x);
        let b = dmd * s * 0.5 * x * h * h;
        [
            a * self.t1[0] + b * self.u[0],
            a * self.t1[1] + b * self.u[1],
            a * self.t1[2] + b * self.u[2],
        ]
    }

    /// Direction after the fraction `s` of the arc.
    #[inline]
    pub(crate) fn direction(&self, s: f64) -> [f64; 3] {
        let (sx, cx) = (s * self.beta).sin_cos();
        if self.u == [0.0; 3] {
            return self.t1;
        }
        [
            cx * self.t1[0] + sx * self.u[0],
            cx * self.t1[1] + sx * self.u[1],
            cx * self.t1[2] + sx * self.u[2],
        ]
    }
}

fn check_station(index: usize, s: &Station) -> Result<(), SurveyError> {
    for (v, field) in [
        (s.md, StationField::Md),
        (s.inc_deg, StationField::Inclination),
        (s.azi_deg, StationField::Azimuth),
    ] {
        if !v.is_finite() {
            return Err(SurveyError::NotFinite { index, field });
        }
    }
    if !(0.0..=180.0).contains(&s.inc_deg) {
        return Err(SurveyError::InclinationOutOfRange {
            index,
            inc_deg: s.inc_deg,
        });
    }
    Ok(())
}

fn check_tie_on(t: &TieOn) -> Result<(), SurveyError> {
    for (v, field) in [
        (t.md, StationField::Md),
        (t.tvd, StationField::Tvd),
        (t.north, StationField::North),
        (t.east, StationField::East),
        (t.inc_deg, StationField::Inclination),
        (t.azi_deg, StationField::Azimuth),
    ] {
        if !v.is_finite() {
            return Err(SurveyError::TieOnNotFinite { field });
        }
    }
    Ok(())
}

/// Validates a survey: not empty, every value finite, inclination in
/// [0, 180], md strictly increasing.
///
/// ```
/// use magfix_survey::{validate_stations, Station, SurveyError};
/// assert!(validate_stations(&[Station::new(0.0, 0.0, 0.0)]).is_ok());
/// assert_eq!(validate_stations(&[]), Err(SurveyError::Empty));
/// let bad = [Station::new(0.0, 0.0, 0.0), Station::new(10.0, 181.0, 0.0)];
/// assert_eq!(validate_stations(&bad),
///            Err(SurveyError::InclinationOutOfRange { index: 1, inc_deg: 181.0 }));
/// let back = [Station::new(10.0, 0.0, 0.0), Station::new(5.0, 0.0, 0.0)];
/// assert_eq!(validate_stations(&back),
///            Err(SurveyError::MdNotIncreasing { index: 1, md: 5.0, previous: 10.0 }));
/// ```
pub fn validate_stations(stations: &[Station]) -> Result<(), SurveyError> {
    if stations.is_empty() {
        return Err(SurveyError::Empty);
    }
    for (i, s) in stations.iter().enumerate() {
        check_station(i, s)?;
        if i > 0 {
            let previous = stations[i - 1].md;
            if s.md == previous {
                return Err(SurveyError::DuplicateMd { index: i, md: s.md });
            }
            if s.md < previous {
                return Err(SurveyError::MdNotIncreasing {
                    index: i,
                    md: s.md,
                    previous,
                });
            }
        }
    }
    Ok(())
}

/// Course quantities of the arc ending at (md2, inc2, azi2).
fn course_point(from: &SurveyPoint, to: &Station, unit: LengthUnit) -> SurveyPoint {
    let dmd = to.md - from.md;
    let azi2 = wrap_deg(to.azi_deg);
    let arc = Arc::new(from.inc_deg, from.azi_deg, to.inc_deg, azi2);
    let d = arc.offset(dmd, 1.0);
    let per = unit.dls_course_length() / dmd;
    let dogleg_deg = arc.beta.to_degrees();
    SurveyPoint {
        md: to.md,
        inc_deg: to.inc_deg,
        azi_deg: azi2,
        north: from.north + d[0],
        east: from.east + d[1],
        tvd: from.tvd + d[2],
        dogleg_deg,
        dls: dogleg_deg * per,
        build_rate: (to.inc_deg - from.inc_deg) * per,
        turn_rate: wrap180_deg(azi2 - from.azi_deg) * per,
    }
}

/// Minimum-curvature trajectory of `stations` (md strictly increasing),
/// tied on at `tie_on`, in `unit`.
///
/// Errors: an empty survey, a non-finite value, an inclination outside
/// 0–180°, a repeated or decreasing md (each naming the station index), a
/// first station above the tie-on, a non-finite tie-on value.
///
/// ```
/// use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
/// // A quarter circle from vertical to horizontal east over 100·π/2 m:
/// // radius 100 m, so it ends 100 m down and 100 m east.
/// let len = 100.0 * std::f64::consts::FRAC_PI_2;
/// let t = minimum_curvature(
///     &[Station::new(0.0, 0.0, 90.0), Station::new(len, 90.0, 90.0)],
///     &TieOn::default(),
///     LengthUnit::Metre,
/// )?;
/// let end = t.points[1];
/// assert!((end.tvd - 100.0).abs() < 1e-9 && (end.east - 100.0).abs() < 1e-9);
/// assert!(end.north.abs() < 1e-9);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
pub fn minimum_curvature(
    stations: &[Station],
    tie_on: &TieOn,
    unit: LengthUnit,
) -> Result<Trajectory, SurveyError> {
    validate_stations(stations)?;
    check_tie_on(tie_on)?;
    let first = &stations[0];
    if first.md < tie_on.md {
        return Err(SurveyError::AboveTieOn {
            md: first.md,
            tie_on_md: tie_on.md,
        });
    }
    if !(0.0..=180.0).contains(&tie_on.inc_deg) {
        return Err(SurveyError::InclinationOutOfRange {
            index: 0,
            inc_deg: tie_on.inc_deg,
        });
    }
    let mut points = Vec::with_capacity(stations.len());
    let origin = SurveyPoint {
        md: tie_on.md,
        inc_deg: tie_on.inc_deg,
        azi_deg: wrap_deg(tie_on.azi_deg),
        tvd: tie_on.tvd,
        north: tie_on.north,
        east: tie_on.east,
        ..SurveyPoint::default()
    };
    if first.md == tie_on.md {
        points.push(SurveyPoint {
            inc_deg: first.inc_deg,
            azi_deg: wrap_deg(first.azi_deg),
            ..origin
        });
    } else {
        points.push(course_point(&origin, first, unit));
    }
    for s in &stations[1..] {
        let p = course_point(points.last().unwrap_or(&origin), s, unit);
        points.push(p);
    }
    Ok(Trajectory {
        points,
        unit,
        tie_on: *tie_on,
    })
}

/// Inclination and azimuth (degrees) of a unit direction; `azi_fallback`
/// when the direction is vertical (no azimuth).
fn angles(t: [f64; 3], azi_fallback: f64) -> (f64, f64) {
    let h = t[0].hypot(t[1]);
    let inc = h.atan2(t[2]).to_degrees();
    let azi = if h > 1e-12 {
        wrap_deg(t[1].atan2(t[0]).to_degrees())
    } else {
        azi_fallback
    };
    (inc, azi)
}

impl Trajectory {
    /// The vertical section of every point on the azimuth `vs_azimuth_deg`
    /// (see [`SurveyPoint::vertical_section`]).
    ///
    /// ```
    /// use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
    /// let t = minimum_curvature(&[Station::new(0.0, 90.0, 45.0), Station::new(10.0, 90.0, 45.0)],
    ///                           &TieOn::default(), LengthUnit::Metre)?;
    /// let vs = t.vertical_section(45.0);
    /// assert!((vs[1] - 10.0).abs() < 1e-12);
    /// # Ok::<(), magfix_survey::SurveyError>(())
    /// ```
    pub fn vertical_section(&self, vs_azimuth_deg: f64) -> Vec<f64> {
        self.points
            .iter()
            .map(|p| p.vertical_section(vs_azimuth_deg))
            .collect()
    }

    /// The point at `md` on the minimum-curvature arcs, between the first
    /// and the last station. Inclination, azimuth and position follow the
    /// arc; the dogleg is the one from the previous station to `md`; dogleg
    /// severity, build and turn rate are those of the course containing
    /// `md` (constant along an arc). At a station's md it is that station.
    ///
    /// ```
    /// use magfix_survey::{minimum_curvature, LengthUnit, Station, TieOn};
    /// let len = 100.0 * std::f64::consts::FRAC_PI_2;
    /// let t = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(len, 90.0, 0.0)],
    ///                           &TieOn::default(), LengthUnit::Metre)?;
    /// let mid = t.interpolate(len / 2.0)?;
    /// assert!((mid.inc_deg - 45.0).abs() < 1e-9);
    /// let r = 100.0 * (1.0 - 45f64.to_radians().cos());
    /// assert!((mid.north - r).abs() < 1e-9);
    /// assert!(t.interpolate(-1.0).is_err());
    /// # Ok::<(), magfix_survey::SurveyError>(())
    /// ```
    pub fn interpolate(&self, md: f64) -> Result<SurveyPoint, SurveyError> {
        let (Some(first), Some(last)) = (self.points.first(), self.points.last()) else {
            return Err(SurveyError::Empty);
        };
        if !(md >= first.md && md <= last.md) {
            return Err(SurveyError::MdOutOfRange {
                md,
                first: first.md,
                last: last.md,
            });
        }
        let k = self.points.partition_point(|p| p.md < md);
        let p2 = &self.points[k];
        if p2.md == md || k == 0 {
            return Ok(*p2);
        }
        let p1 = &self.points[k - 1];
        let dmd = p2.md - p1.md;
        let s = (md - p1.md) / dmd;
        let arc = Arc::new(p1.inc_deg, p1.azi_deg, p2.inc_deg, p2.azi_deg);
        let d = arc.offset(dmd, s);
        let (inc_deg, azi_deg) = angles(arc.direction(s), p1.azi_deg);
        Ok(SurveyPoint {
            md,
            inc_deg,
            azi_deg,
            north: p1.north + d[0],
            east: p1.east + d[1],
            tvd: p1.tvd + d[2],
            dogleg_deg: (s * arc.beta).to_degrees(),
            dls: p2.dls,
            build_rate: p2.build_rate,
            turn_rate: p2.turn_rate,
        })
    }
}

/// An angle in radians wrapped to [−π, π).
#[inline]
pub(crate) fn wrap_pi(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = (x + PI).rem_euclid(TAU) - PI;
    if w >= PI { w - TAU } else { w }
}
