//! Propagation of an error model along a trajectory (ISCWSA, SPE 67616):
//! the NEV covariance of every station, its HLA form and its horizontal
//! ellipse.
//!
//! For a term of magnitude σ and weighting function w = (w_D, w_I, w_A), the
//! error of station k moves the two courses that meet there; with the
//! balanced-tangential derivatives
//!
//! ```text
//! e_k  = σ [ w_D (½(t_{k−1}+t_k) − ½(t_k+t_{k+1})) + (L_k + L_{k+1})/2 (w_I h_k + w_A sin I_k l_k) ]
//! e*_k = σ [ w_D ½(t_{k−1}+t_k)                     +  L_k/2          (w_I h_k + w_A sin I_k l_k) ]
//! ```
//!
//! (t the unit direction, h = ∂t/∂I the high side, l = (−sin A, cos A, 0) the
//! lateral, L_k the course length ending at k). e*_k is the error of the
//! last station, which moves only the course behind it. At station K the
//! covariance of a random term is Σ_{k<K} e_k e_kᵀ + e*_K e*_Kᵀ; of a
//! systematic, well-by-well or global term (Σ_{k<K} e_k + e*_K)(…)ᵀ; the
//! total is the sum over terms. The tie-on carries no error; the first
//! station's inclination and azimuth errors act over the whole first course
//! (factor 2 on its L_1/2), as the ISCWSA Rev 5 workbook computes it.
//!
//! At a vertical station (sin I < 10⁻⁴) the terms whose azimuth weight
//! divides by sin I use their singularity formulas: ABXY-TI2/ABIXY-TI2 give
//! the lateral vector (−sin A, cos A, 0)/g, XYM3E (1, 0, 0) and XYM4E
//! (0, 1, 0) times the XYM course-length factor, each over the same course
//! lengths. The course-length terms XCLA and XCLH are tangential: their
//! vector of station k is σ L_k max(|ΔA| sin I_k, τ L_k) l_k and
//! σ L_k max(|ΔI|, τ L_k) h_k (τ the XCL tortuosity; the azimuth change
//! of a course that starts vertical is not a turn and counts 0), random,
//! with e*_k = e_k.

use serde::Serialize;

use crate::error::{EnvironmentField, SurveyError};
use crate::mincurv::{LengthUnit, Trajectory, direction};
use crate::model::{ErrorModel, Propagation, Term, WeightingFunction};

/// Which north the trajectory's azimuths are measured from.
///
/// ```
/// assert_eq!(magfix_survey::AzimuthReference::default(), magfix_survey::AzimuthReference::True);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AzimuthReference {
    /// True north.
    #[default]
    True,
    /// Grid north (true = grid + convergence).
    Grid,
    /// Magnetic north (true = magnetic + declination).
    Magnetic,
}

/// Where the well is: the geomagnetic and gravity field that enter the
/// weighting functions, and the azimuth reference of the trajectory.
/// Covariances are in the trajectory's own frame (grid north if its
/// azimuths are grid).
///
/// ```
/// use magfix_survey::Environment;
/// let env = Environment::new(50_000.0, 72.0, -4.0);
/// assert_eq!(env.gravity_mps2, 9.80665);
/// assert!(env.validate().is_ok());
/// let bad = Environment { dip_deg: 90.0, ..env };
/// assert!(bad.validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Environment {
    /// Total magnetic field, nT (> 0).
    pub field_nt: f64,
    /// Magnetic dip, degrees, |dip| < 90.
    pub dip_deg: f64,
    /// Declination (true − magnetic), degrees.
    pub declination_deg: f64,
    /// Grid convergence (true − grid), degrees.
    pub grid_convergence_deg: f64,
    /// Gravity, m/s² (> 0).
    pub gravity_mps2: f64,
    /// The north of the trajectory's azimuths.
    pub azimuth_reference: AzimuthReference,
}

impl Environment {
    /// Field, dip and declination; gravity 9.80665 m/s², no grid
    /// convergence, true azimuths.
    ///
    /// ```
    /// let env = magfix_survey::Environment::new(48_000.0, 70.0, 1.5);
    /// assert_eq!(env.grid_convergence_deg, 0.0);
    /// ```
    pub fn new(field_nt: f64, dip_deg: f64, declination_deg: f64) -> Self {
        Self {
            field_nt,
            dip_deg,
            declination_deg,
            grid_convergence_deg: 0.0,
            gravity_mps2: 9.80665,
            azimuth_reference: AzimuthReference::True,
        }
    }

    /// Checks every value is finite and physical (field and gravity > 0,
    /// |dip| < 90°, |declination|, |convergence| ≤ 180°).
    ///
    /// ```
    /// let e = magfix_survey::Environment::new(-1.0, 70.0, 0.0);
    /// assert!(e.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), SurveyError> {
        use EnvironmentField as F;
        let checks = [
            (F::FieldNt, self.field_nt, self.field_nt > 0.0),
            (F::DipDeg, self.dip_deg, self.dip_deg.abs() < 90.0),
            (
                F::DeclinationDeg,
                self.declination_deg,
                self.declination_deg.abs() <= 180.0,
            ),
            (
                F::GridConvergenceDeg,
                self.grid_convergence_deg,
                self.grid_convergence_deg.abs() <= 180.0,
            ),
            (F::GravityMps2, self.gravity_mps2, self.gravity_mps2 > 0.0),
        ];
        for (field, value, ok) in checks {
            if !(value.is_finite() && ok) {
                return Err(SurveyError::InvalidEnvironment { field, value });
            }
        }
        Ok(())
    }

    /// True azimuth (radians) from the trajectory's azimuth (degrees).
    fn true_azimuth_rad(&self, azi_deg: f64) -> f64 {
        match self.azimuth_reference {
            AzimuthReference::True => azi_deg,
            AzimuthReference::Grid => azi_deg + self.grid_convergence_deg,
            AzimuthReference::Magnetic => azi_deg + self.declination_deg,
        }
        .to_radians()
    }
}

/// A symmetric 3×3 covariance, by its six entries. In NEV form the axes
/// are north, east, vertical (down); in HLA form high side, lateral, along
/// hole (the fields then hold HH, LL, AA, HL, HA, LA).
///
/// ```
/// use magfix_survey::Cov3;
/// let c = Cov3 { nn: 4.0, ee: 1.0, ..Cov3::default() };
/// assert_eq!(c.trace(), 5.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Cov3 {
    /// Variance of the first axis.
    pub nn: f64,
    /// Variance of the second axis.
    pub ee: f64,
    /// Variance of the third axis.
    pub vv: f64,
    /// Covariance of the first and second axes.
    pub ne: f64,
    /// Covariance of the first and third axes.
    pub nv: f64,
    /// Covariance of the second and third axes.
    pub ev: f64,
}

/// A horizontal ellipse: semi-axes (length unit of the survey) and the
/// azimuth of the major axis, degrees clockwise from north in [0, 180).
///
/// ```
/// use magfix_survey::Cov3;
/// let e = Cov3 { nn: 1.0, ee: 4.0, ..Cov3::default() }.horizontal_ellipse(2.0);
/// assert!((e.semi_major - 4.0).abs() < 1e-12 && (e.semi_minor - 2.0).abs() < 1e-12);
/// assert!((e.azimuth_deg - 90.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Ellipse {
    /// Semi-major axis.
    pub semi_major: f64,
    /// Semi-minor axis.
    pub semi_minor: f64,
    /// Azimuth of the major axis, [0, 180) degrees.
    pub azimuth_deg: f64,
}

impl Cov3 {
    #[inline]
    fn add_outer(&mut self, v: [f64; 3]) {
        self.nn += v[0] * v[0];
        self.ee += v[1] * v[1];
        self.vv += v[2] * v[2];
        self.ne += v[0] * v[1];
        self.nv += v[0] * v[2];
        self.ev += v[1] * v[2];
    }

    #[inline]
    fn add(&mut self, o: &Cov3) {
        self.nn += o.nn;
        self.ee += o.ee;
        self.vv += o.vv;
        self.ne += o.ne;
        self.nv += o.nv;
        self.ev += o.ev;
    }

    /// Every entry multiplied by `k`.
    ///
    /// ```
    /// let c = magfix_survey::Cov3 { nn: 1.0, ne: 2.0, ..Default::default() }.scaled(3.0);
    /// assert_eq!((c.nn, c.ne), (3.0, 6.0));
    /// ```
    pub fn scaled(&self, k: f64) -> Cov3 {
        Cov3 {
            nn: self.nn * k,
            ee: self.ee * k,
            vv: self.vv * k,
            ne: self.ne * k,
            nv: self.nv * k,
            ev: self.ev * k,
        }
    }

    /// Sum of the variances.
    ///
    /// ```
    /// assert_eq!(magfix_survey::Cov3 { vv: 2.0, ..Default::default() }.trace(), 2.0);
    /// ```
    pub fn trace(&self) -> f64 {
        self.nn + self.ee + self.vv
    }

    /// The entries as a row-major 3×3 matrix.
    ///
    /// ```
    /// let m = magfix_survey::Cov3 { ne: 1.0, ..Default::default() }.matrix();
    /// assert_eq!((m[0][1], m[1][0]), (1.0, 1.0));
    /// ```
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [
            [self.nn, self.ne, self.nv],
            [self.ne, self.ee, self.ev],
            [self.nv, self.ev, self.vv],
        ]
    }

    /// The NEV covariance in the high-side / lateral / along-hole frame of
    /// a station at inclination `inc_deg` and azimuth `azi_deg`:
    /// H = (cos I cos A, cos I sin A, −sin I), L = (−sin A, cos A, 0),
    /// A = (sin I cos A, sin I sin A, cos I); result T C Tᵀ.
    ///
    /// ```
    /// use magfix_survey::Cov3;
    /// // Vertical hole heading north: H = north, L = east, A = down.
    /// let c = Cov3 { nn: 1.0, ee: 2.0, vv: 3.0, ..Cov3::default() };
    /// let h = c.hla(0.0, 0.0);
    /// assert!((h.nn - 1.0).abs() < 1e-15 && (h.ee - 2.0).abs() < 1e-15 && (h.vv - 3.0).abs() < 1e-15);
    /// ```
    pub fn hla(&self, inc_deg: f64, azi_deg: f64) -> Cov3 {
        let (si, ci) = inc_deg.to_radians().sin_cos();
        let (sa, ca) = azi_deg.to_radians().sin_cos();
        let t = [
            [ci * ca, ci * sa, -si],
            [-sa, ca, 0.0],
            [si * ca, si * sa, ci],
        ];
        let m = self.matrix();
        let mut tm = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                tm[i][j] = (0..3).map(|k| t[i][k] * m[k][j]).sum();
            }
        }
        let r = |i: usize, j: usize| (0..3).map(|k| tm[i][k] * t[j][k]).sum::<f64>();
        Cov3 {
            nn: r(0, 0),
            ee: r(1, 1),
            vv: r(2, 2),
            ne: r(0, 1),
            nv: r(0, 2),
            ev: r(1, 2),
        }
    }

    /// The horizontal (north–east) ellipse at `k` standard deviations:
    /// semi-axes k·√λ of the 2×2 block's eigenvalues (negative rounding
    /// residue clamped to 0) and the major axis's azimuth.
    ///
    /// ```
    /// use magfix_survey::Cov3;
    /// // Equal variances, correlation 0.5: major axis at 45°.
    /// let e = Cov3 { nn: 1.0, ee: 1.0, ne: 0.5, ..Cov3::default() }.horizontal_ellipse(1.0);
    /// assert!((e.semi_major - 1.5f64.sqrt()).abs() < 1e-12);
    /// assert!((e.semi_minor - 0.5f64.sqrt()).abs() < 1e-12);
    /// assert!((e.azimuth_deg - 45.0).abs() < 1e-9);
    /// ```
    pub fn horizontal_ellipse(&self, k: f64) -> Ellipse {
        let (a, b, c) = (self.nn, self.ne, self.ee);
        let mean = 0.5 * (a + c);
        let r = (0.5 * (a - c)).hypot(b);
        let l1 = (mean + r).max(0.0);
        let l2 = (mean - r).max(0.0);
        let theta = 0.5 * (2.0 * b).atan2(a - c);
        let mut azi = theta.to_degrees().rem_euclid(180.0);
        if azi >= 180.0 {
            azi = 0.0;
        }
        Ellipse {
            semi_major: k * l1.sqrt(),
            semi_minor: k * l2.sqrt(),
            azimuth_deg: azi,
        }
    }
}

/// Per-station verdict of the error model.
///
/// ```
/// assert_eq!(magfix_survey::StationQc::ExclusionBand.to_string(), "exclusion_band");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StationQc {
    /// The model applies.
    #[default]
    Ok,
    /// The station is inside the model's horizontal east/west exclusion
    /// band: its errors come from the fallback model's terms.
    ExclusionBand,
}

impl std::fmt::Display for StationQc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StationQc::Ok => "ok",
            StationQc::ExclusionBand => "exclusion_band",
        })
    }
}

/// The uncertainty of one station: NEV covariance (survey length unit
/// squared), the 1σ high-side, lateral and along-hole errors, and the QC
/// verdict.
///
/// ```
/// # use magfix_survey::*;
/// let t = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(1000.0, 0.0, 0.0)],
///                           &TieOn::default(), LengthUnit::Metre)?;
/// let u = propagate(&t, &ErrorModel::builtin("MWD+SRGM")?, &Environment::new(50_000.0, 72.0, -4.0))?;
/// let s = &u.stations[1];
/// assert!(s.sigma_a > 0.0 && s.cov.vv > 0.0);
/// assert!((s.sigma_a * s.sigma_a - s.cov.vv).abs() < 1e-12); // vertical: along-hole = TVD
/// assert!(s.ellipse(2.0).semi_major > 0.0);
/// # Ok::<(), SurveyError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StationUncertainty {
    /// Measured depth.
    pub md: f64,
    /// NEV covariance, survey unit².
    pub cov: Cov3,
    /// 1σ high side.
    pub sigma_h: f64,
    /// 1σ lateral.
    pub sigma_l: f64,
    /// 1σ along hole.
    pub sigma_a: f64,
    /// The model's verdict at this station.
    pub qc: StationQc,
}

impl StationUncertainty {
    /// The horizontal ellipse at `k` σ (see [`Cov3::horizontal_ellipse`]).
    ///
    /// ```
    /// let s = magfix_survey::StationUncertainty {
    ///     md: 0.0, cov: magfix_survey::Cov3 { nn: 1.0, ee: 1.0, ..Default::default() },
    ///     sigma_h: 1.0, sigma_l: 1.0, sigma_a: 0.0, qc: Default::default() };
    /// assert!((s.ellipse(3.0).semi_major - 3.0).abs() < 1e-12);
    /// ```
    pub fn ellipse(&self, k: f64) -> Ellipse {
        self.cov.horizontal_ellipse(k)
    }
}

/// The result of [`propagate`]: one [`StationUncertainty`] per trajectory
/// point, and what was done where the model did not apply.
///
/// ```
/// # use magfix_survey::*;
/// let t = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(100.0, 90.0, 90.0)],
///                           &TieOn::default(), LengthUnit::Metre)?;
/// let u = propagate(&t, &ErrorModel::builtin("MWD+SRGM+AX")?, &Environment::new(50_000.0, 72.0, 0.0))?;
/// // Horizontal, magnetic east: inside the 15° band; MWD+SRGM's terms were used there.
/// assert_eq!(u.stations[1].qc, StationQc::ExclusionBand);
/// assert_eq!(u.flagged, 1);
/// assert_eq!(u.fallback.as_deref(), Some("MWD+SRGM"));
/// assert!(u.stations[1].cov.trace().is_finite());
/// # Ok::<(), SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Uncertainty {
    /// Tool code of the model.
    pub code: String,
    /// Tool code whose terms were used inside the exclusion band (when
    /// any station was inside it).
    pub fallback: Option<String>,
    /// Stations inside the exclusion band.
    pub flagged: usize,
    /// Length unit of md and of the covariances (unit²).
    pub unit: LengthUnit,
    /// One entry per trajectory point.
    pub stations: Vec<StationUncertainty>,
}

/// The NEV covariance of one term at every trajectory point (survey
/// unit²), from [`propagate_terms`].
///
/// ```
/// # use magfix_survey::*;
/// let t = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(1000.0, 0.0, 0.0)],
///                           &TieOn::default(), LengthUnit::Metre)?;
/// let (_, terms) = propagate_terms(&t, &ErrorModel::builtin("MWD+SRGM")?, &Environment::new(50_000.0, 72.0, -4.0))?;
/// let dref = terms.iter().find(|t| t.code == "DRFR").unwrap();
/// assert!((dref.cov[1].vv - 0.35 * 0.35).abs() < 1e-12);
/// # Ok::<(), SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TermCovariance {
    /// Term code.
    pub code: String,
    /// Its propagation.
    pub propagation: Propagation,
    /// Covariance at each trajectory point.
    pub cov: Vec<Cov3>,
}

/// Below this sin I a station is vertical for the singularity formulas.
const VERTICAL_SIN: f64 = 1e-4;

/// Geometry of one station of the propagation (metres, radians).
#[derive(Clone, Copy)]
struct Geo {
    md: f64,
    tvd: f64,
    inc: f64,
    azi: f64,
    azt: f64,
    azm: f64,
}

/// Per-station inputs of a weighting function.
struct Ctx {
    si: f64,
    ci: f64,
    sam: f64,
    cam: f64,
    sat: f64,
    cat: f64,
    /// Trajectory-frame azimuth.
    sa: f64,
    ca: f64,
    td: f64,
    bh: f64,
    b: f64,
    g: f64,
    md: f64,
    tvd: f64,
    den: f64,
    xym: f64,
    vertical: bool,
}

/// What a term does at a station.
enum Weight {
    /// Depth, inclination, azimuth weights.
    Dia([f64; 3]),
    /// A lateral NEV vector per unit course length (singularity formula).
    Nev([f64; 3]),
}

fn weight(f: WeightingFunction, c: &Ctx) -> Weight {
    use WeightingFunction::*;
    let r2 = std::f64::consts::SQRT_2;
    let Ctx {
        si,
        ci,
        sam,
        cam,
        sat,
        cat,
        td,
        bh,
        b,
        g,
        md,
        tvd,
        den,
        xym,
        ..
    } = *c;
    let cot = if c.vertical { 0.0 } else { ci / si };
    let inv_si = if c.vertical { 0.0 } else { 1.0 / si };
    let lateral = [-c.sa / g, c.ca / g, 0.0];
    let w = match f {
        Dref => [1.0, 0.0, 0.0],
        Dsf => [md, 0.0, 0.0],
        Dst => [md * tvd, 0.0, 0.0],
        AbxyTi1 => [0.0, -ci / g, td * ci * sam / g],
        AbxyTi2 | AbixyTi2 if c.vertical => return Weight::Nev(lateral),
        AbxyTi2 => [0.0, 0.0, (cot - td * cam) / g],
        Abz => [0.0, -si / g, td * si * sam / g],
        AsxyTi1 => [0.0, si * ci / r2, -td * si * ci * sam / r2],
        AsxyTi2 => [0.0, si * ci / 2.0, -td * si * ci * sam / 2.0],
        AsxyTi3 => [0.0, 0.0, (td * si * cam - ci) / 2.0],
        Asz => [0.0, -si * ci, td * si * ci * sam],
        MbxyTi1 => [0.0, 0.0, -ci * sam / bh],
        MbxyTi2 => [0.0, 0.0, cam / bh],
        Mbz => [0.0, 0.0, -si * sam / bh],
        MsxyTi1 => [0.0, 0.0, si * sam * (td * ci + si * cam) / r2],
        MsxyTi2 => [0.0, 0.0, sam * (td * si * ci - ci * ci * cam - cam) / 2.0],
        MsxyTi3 => [
            0.0,
            0.0,
            (ci * cam * cam - ci * sam * sam - td * si * cam) / 2.0,
        ],
        Msz => [0.0, 0.0, -(si * cam + td * ci) * si * sam],
        AbixyTi1 => [
            0.0,
            -ci / g,
            ci * ci * sam * (td * ci + si * cam) / (g * den),
        ],
        AbixyTi2 => [0.0, 0.0, -(td * cam - cot) / (g * den)],
        Abiz => [0.0, -si / g, si * ci * sam * (td * ci + si * cam) / den / g],
        AsixyTi1 => [
            0.0,
            si * ci / r2,
            -(si * ci * ci * sam * (td * ci + si * cam)) / (r2 * den),
        ],
        AsixyTi2 => [
            0.0,
            si * ci / 2.0,
            -(si * ci * ci * sam * (td * ci + si * cam)) / (2.0 * den),
        ],
        AsixyTi3 => [0.0, 0.0, (td * si * cam - ci) / (2.0 * den)],
        Asiz => [
            0.0,
            -si * ci,
            si * ci * ci * sam * (td * ci + si * cam) / den,
        ],
        MbixyTi1 => [0.0, 0.0, -ci * sam / (bh * den)],
        MbixyTi2 => [0.0, 0.0, cam / (bh * den)],
        MsixyTi1 => [0.0, 0.0, si * sam * (td * ci + si * cam) / (r2 * den)],
        MsixyTi2 => [
            0.0,
            0.0,
            sam * (td * si * ci - ci * ci * cam - cam) / (2.0 * den),
        ],
        MsixyTi3 => [
            0.0,
            0.0,
            (ci * cam * cam - ci * sam * sam - td * si * cam) / (2.0 * den),
        ],
        Az => [0.0, 0.0, 1.0],
        Dbh => [0.0, 0.0, 1.0 / bh],
        Amil => [0.0, 0.0, si * sam / bh],
        Mdi => [0.0, 0.0, -si * sam * (ci - td * si * cam) / den],
        Mfi => [0.0, 0.0, -si * sam * (td * ci + si * cam) / den / b],
        Sage => [0.0, si.max(0.0).powf(0.25), 0.0],
        Xym1 => [0.0, si.abs(), 0.0],
        Xym2 => [0.0, 0.0, -1.0],
        Xym3e if c.vertical => return Weight::Nev([xym, 0.0, 0.0]),
        Xym3e => [0.0, ci * cat * xym, -ci * sat * inv_si * xym],
        Xym4e if c.vertical => return Weight::Nev([0.0, xym, 0.0]),
        Xym4e => [0.0, ci * sat * xym, ci * cat * inv_si * xym],
        // Tangential terms are handled by the caller.
        Xcla | Xclh => [0.0, 0.0, 0.0],
    };
    Weight::Dia(w)
}

/// One term slot: the term of the primary model and of the fallback.
struct Slot<'a> {
    code: &'a str,
    propagation: Propagation,
    primary: Option<&'a Term>,
    fallback: Option<&'a Term>,
}

/// Propagates `model` along `trajectory` in `env`: the total NEV
/// covariance, σH/σL/σA and QC of every point. Cost is linear in the
/// number of stations (one pass, running sums per term).
///
/// Stations inside the model's horizontal east/west exclusion band (the
/// tool axis within `exclusion_band_deg` of magnetic east–west, where the
/// `+AX` weighting functions divide by zero) are flagged
/// [`StationQc::ExclusionBand`] and take their errors from the fallback
/// model's terms (for a built-in `+AX` code, the same code without `+AX`);
/// a systematic term keeps its correlation along the well, contributing
/// only at the stations of the model it belongs to. Without a fallback a
/// station in the band is an error. No value is ever NaN or infinite: a
/// covariance that overflows (lengths so large that their squares do, e.g.
/// md 1e150) is [`SurveyError::CovarianceNotFinite`].
///
/// ```
/// use magfix_survey::*;
/// let stations: Vec<Station> = (0..=40).map(|k| Station::new(30.0 * k as f64, (k as f64 * 2.0).min(60.0), 75.0)).collect();
/// let t = minimum_curvature(&stations, &TieOn::default(), LengthUnit::Metre)?;
/// let u = propagate(&t, &ErrorModel::builtin("MWD+SRGM")?, &Environment::new(50_000.0, 72.0, -4.0))?;
/// assert_eq!(u.stations.len(), 41);
/// assert_eq!(u.stations[0].cov, Cov3::default()); // the tie-on
/// let last = u.stations.last().unwrap();
/// assert!(last.sigma_l > last.sigma_h); // azimuth errors dominate
/// # Ok::<(), SurveyError>(())
/// ```
pub fn propagate(
    trajectory: &Trajectory,
    model: &ErrorModel,
    env: &Environment,
) -> Result<Uncertainty, SurveyError> {
    run(trajectory, model, env, false).map(|(u, _)| u)
}

/// [`propagate`], and the covariance of every term at every point (the
/// per-source table of the ISCWSA workbooks).
///
/// ```
/// use magfix_survey::*;
/// let t = minimum_curvature(&[Station::new(0.0, 0.0, 0.0), Station::new(500.0, 30.0, 45.0)],
///                           &TieOn::default(), LengthUnit::Metre)?;
/// let (u, terms) = propagate_terms(&t, &ErrorModel::builtin("MWD+SRGM")?, &Environment::new(50_000.0, 72.0, -4.0))?;
/// let sum: f64 = terms.iter().map(|t| t.cov[1].nn).sum();
/// assert!((sum - u.stations[1].cov.nn).abs() < 1e-9 * u.stations[1].cov.nn);
/// # Ok::<(), SurveyError>(())
/// ```
pub fn propagate_terms(
    trajectory: &Trajectory,
    model: &ErrorModel,
    env: &Environment,
) -> Result<(Uncertainty, Vec<TermCovariance>), SurveyError> {
    run(trajectory, model, env, true)
}

fn run(
    trajectory: &Trajectory,
    model: &ErrorModel,
    env: &Environment,
    keep_terms: bool,
) -> Result<(Uncertainty, Vec<TermCovariance>), SurveyError> {
    env.validate()?;
    let points = &trajectory.points;
    if points.is_empty() {
        return Err(SurveyError::Empty);
    }
    let m_per = trajectory.unit.metres();
    let dec = env.declination_deg.to_radians();
    let geo_of = |md: f64, tvd: f64, inc_deg: f64, azi_deg: f64| {
        let azt = env.true_azimuth_rad(azi_deg);
        Geo {
            md: md * m_per,
            tvd: tvd * m_per,
            inc: inc_deg.to_radians(),
            azi: azi_deg.to_radians(),
            azt,
            azm: azt - dec,
        }
    };
    // The tie-on is station 0 (no error); when the first point is deeper,
    // it is a virtual station before it.
    let tie = &trajectory.tie_on;
    let virtual_tie = points[0].md > tie.md;
    let mut geo: Vec<Geo> = Vec::with_capacity(points.len() + 1);
    if virtual_tie {
        geo.push(geo_of(tie.md, tie.tvd, tie.inc_deg, tie.azi_deg));
    }
    geo.extend(
        points
            .iter()
            .map(|p| geo_of(p.md, p.tvd, p.inc_deg, p.azi_deg)),
    );
    let offset = usize::from(virtual_tie);
    let n = geo.len();

    let fallback_model = model.fallback_model()?;
    let band = model.exclusion_band_deg;
    let cos_band = band.to_radians().cos();
    let in_band = |g: &Geo| {
        if band <= 0.0 {
            return false;
        }
        let s = (g.inc.sin() * g.azm.sin()).abs();
        s > cos_band || 1.0 - s * s < 1e-9
    };
    let flags: Vec<bool> = geo
        .iter()
        .enumerate()
        .map(|(k, g)| k > 0 && in_band(g))
        .collect();
    let flagged = flags.iter().filter(|&&f| f).count();
    if flagged > 0 && fallback_model.is_none() {
        let k = flags.iter().position(|&f| f).unwrap_or(0);
        return Err(SurveyError::InsideExclusionBand {
            index: k - offset,
            md: points[k - offset].md,
            code: model.code.clone(),
            band_deg: band,
        });
    }
    let mut slots: Vec<Slot> = model
        .terms
        .iter()
        .map(|t| Slot {
            code: &t.code,
            propagation: t.propagation,
            primary: Some(t),
            fallback: None,
        })
        .collect();
    if flagged > 0 {
        if let Some(fb) = &fallback_model {
            for t in &fb.terms {
                match slots.iter_mut().find(|s| s.code == t.code) {
                    Some(s) => s.fallback = Some(t),
                    None => slots.push(Slot {
                        code: &t.code,
                        propagation: t.propagation,
                        primary: None,
                        fallback: Some(t),
                    }),
                }
            }
        }
    }

    let g = env.gravity_mps2;
    let b = env.field_nt;
    let dip = env.dip_deg.to_radians();
    let (td, bh) = (dip.tan(), b * dip.cos());
    let unit2 = 1.0 / (m_per * m_per);

    let ns = slots.len();
    let mut sum_e = vec![[0.0f64; 3]; ns];
    let mut sum_cov = vec![Cov3::default(); ns];
    let mut term_cov: Vec<Vec<Cov3>> = if keep_terms {
        vec![Vec::with_capacity(points.len()); ns]
    } else {
        Vec::new()
    };
    let mut stations = Vec::with_capacity(points.len());
    if !virtual_tie {
        stations.push(station_result(
            points[0].md,
            Cov3::default(),
            &geo[0],
            false,
        ));
        if keep_terms {
            term_cov.iter_mut().for_each(|v| v.push(Cov3::default()));
        }
    }
    let dirs: Vec<[f64; 3]> = geo
        .iter()
        .map(|g| direction(g.inc.to_degrees(), g.azi.to_degrees()))
        .collect();

    for k in 1..n {
        let gk = &geo[k];
        let l_in = gk.md - geo[k - 1].md;
        let l_out = if k + 1 < n {
            geo[k + 1].md - gk.md
        } else {
            0.0
        };
        let first = if k == 1 { 2.0 } else { 1.0 };
        let (si, ci) = gk.inc.sin_cos();
        let (sa, ca) = gk.azi.sin_cos();
        let h = [ci * ca, ci * sa, -si];
        let lat = [-sa, ca, 0.0];
        let t_prev = dirs[k - 1];
        let t_k = dirs[k];
        let a_in = [
            0.5 * (t_prev[0] + t_k[0]),
            0.5 * (t_prev[1] + t_k[1]),
            0.5 * (t_prev[2] + t_k[2]),
        ];
        let a_out = if k + 1 < n {
            let t_next = dirs[k + 1];
            [
                -0.5 * (t_k[0] + t_next[0]),
                -0.5 * (t_k[1] + t_next[1]),
                -0.5 * (t_k[2] + t_next[2]),
            ]
        } else {
            [0.0; 3]
        };
        let len_full = 0.5 * (first * l_in + l_out);
        let len_star = 0.5 * first * l_in;
        let vertical = si.abs() < VERTICAL_SIN;
        let ctx = Ctx {
            si,
            ci,
            sam: gk.azm.sin(),
            cam: gk.azm.cos(),
            sat: gk.azt.sin(),
            cat: gk.azt.cos(),
            sa,
            ca,
            td,
            bh,
            b,
            g,
            md: gk.md,
            tvd: gk.tvd,
            den: 1.0 - (si * gk.azm.sin()).powi(2),
            xym: 1.0f64.max((model.min_course_length_m / l_in).sqrt()),
            vertical,
        };
        // Tangential course-length terms.
        let prev_vertical = geo[k - 1].inc.sin().abs() < VERTICAL_SIN;
        let dazi = crate::mincurv::wrap_pi(gk.azt - geo[k - 1].azt);
        let tau_l = model.xcl_tortuosity_rad_per_m * l_in;
        let xcla_w = l_in
            * (if prev_vertical {
                0.0
            } else {
                (si * dazi).abs()
            })
            .max(tau_l);
        let xclh_w = l_in * (gk.inc - geo[k - 1].inc).abs().max(tau_l);

        let flagged_k = flags[k];
        let mut total = Cov3::default();
        for (j, slot) in slots.iter().enumerate() {
            let term = if flagged_k {
                slot.fallback
            } else {
                slot.primary
            };
            let (e, e_star) = match term {
                None => ([0.0; 3], [0.0; 3]),
                Some(t) => {
                    let s = t.magnitude;
                    match t.function {
                        WeightingFunction::Xcla => {
                            let v = [s * xcla_w * lat[0], s * xcla_w * lat[1], 0.0];
                            (v, v)
                        }
                        WeightingFunction::Xclh => {
                            let v = [s * xclh_w * h[0], s * xclh_w * h[1], s * xclh_w * h[2]];
                            (v, v)
                        }
                        f => match weight(f, &ctx) {
                            Weight::Nev(v) => (
                                [
                                    s * len_full * v[0],
                                    s * len_full * v[1],
                                    s * len_full * v[2],
                                ],
                                [
                                    s * len_star * v[0],
                                    s * len_star * v[1],
                                    s * len_star * v[2],
                                ],
                            ),
                            Weight::Dia([wd, wi, wa]) => {
                                let ang = |len: f64| {
                                    let (ki, ka) = (s * wi * len, s * wa * len * si);
                                    [ki * h[0] + ka * lat[0], ki * h[1] + ka * lat[1], ki * h[2]]
                                };
                                let (ef, es) = (ang(len_full), ang(len_star));
                                let d = s * wd;
                                (
                                    [
                                        ef[0] + d * (a_in[0] + a_out[0]),
                                        ef[1] + d * (a_in[1] + a_out[1]),
                                        ef[2] + d * (a_in[2] + a_out[2]),
                                    ],
                                    [
                                        es[0] + d * a_in[0],
                                        es[1] + d * a_in[1],
                                        es[2] + d * a_in[2],
                                    ],
                                )
                            }
                        },
                    }
                }
            };
            let mut c = Cov3::default();
            if slot.propagation.is_correlated() {
                let se = &mut sum_e[j];
                c.add_outer([se[0] + e_star[0], se[1] + e_star[1], se[2] + e_star[2]]);
                se[0] += e[0];
                se[1] += e[1];
                se[2] += e[2];
            } else {
                c = sum_cov[j];
                c.add_outer(e_star);
                sum_cov[j].add_outer(e);
            }
            if k >= offset {
                total.add(&c);
                if keep_terms {
                    term_cov[j].push(c.scaled(unit2));
                }
            }
        }
        if k >= offset {
            let cov = total.scaled(unit2);
            let entries = [cov.nn, cov.ee, cov.vv, cov.ne, cov.nv, cov.ev];
            if !entries.iter().all(|v| v.is_finite()) {
                return Err(SurveyError::CovarianceNotFinite {
                    index: k - offset,
                    md: points[k - offset].md,
                });
            }
            stations.push(station_result(points[k - offset].md, cov, gk, flagged_k));
        }
    }
    let terms = if keep_terms {
        slots
            .iter()
            .zip(term_cov)
            .map(|(s, cov)| TermCovariance {
                code: s.code.to_string(),
                propagation: s.propagation,
                cov,
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok((
        Uncertainty {
            code: model.code.clone(),
            fallback: if flagged > 0 {
                model.fallback.clone()
            } else {
                None
            },
            flagged,
            unit: trajectory.unit,
            stations,
        },
        terms,
    ))
}

fn station_result(md: f64, cov: Cov3, g: &Geo, flagged: bool) -> StationUncertainty {
    let hla = cov.hla(g.inc.to_degrees(), g.azi.to_degrees());
    StationUncertainty {
        md,
        cov,
        sigma_h: hla.nn.max(0.0).sqrt(),
        sigma_l: hla.ee.max(0.0).sqrt(),
        sigma_a: hla.vv.max(0.0).sqrt(),
        qc: if flagged {
            StationQc::ExclusionBand
        } else {
            StationQc::Ok
        },
    }
}
