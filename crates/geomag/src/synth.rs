//! Geodetic → geocentric conversion and spherical-harmonic synthesis.
//!
//! Notation follows the WMM2025 technical report (NOAA/BGS): geocentric
//! spherical coordinates (r, φ′, λ), Schmidt semi-normalised associated Legendre
//! functions P̆ₙᵐ(sin φ′), reference radius a = 6371.2 km, and the local
//! geocentric components X′ (north), Y′ (east), Z′ (down) rotated by the
//! difference of geodetic and geocentric latitude into geodetic X, Y, Z.

use crate::coeffs::{Gauss, MAX_DEGREE, N_SLOTS, idx};

/// WGS84 semi-major axis, km.
pub(crate) const WGS84_A_KM: f64 = 6378.137;
/// WGS84 flattening.
pub(crate) const WGS84_F: f64 = 1.0 / 298.257223563;
/// Geomagnetic reference radius of WMM and IGRF, km (not the mean radius).
pub(crate) const REFERENCE_RADIUS_KM: f64 = 6371.2;

/// A point in geocentric spherical coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Geocentric {
    /// Distance from the Earth's centre, km.
    pub r_km: f64,
    /// sin of geocentric latitude = cos of colatitude θ.
    pub sin_lat: f64,
    /// cos of geocentric latitude = sin θ (≥ 0; tiny but positive at the poles).
    pub cos_lat: f64,
    /// Geocentric latitude, radians.
    pub lat_rad: f64,
}

/// WGS84 geodetic latitude (radians) and height above the ellipsoid (km) to
/// geocentric spherical coordinates, via the Earth-centred Cartesian point.
pub(crate) fn geodetic_to_geocentric(lat_rad: f64, height_km: f64) -> Geocentric {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (s, c) = lat_rad.sin_cos();
    // Prime-vertical radius of curvature.
    let rn = WGS84_A_KM / (1.0 - e2 * s * s).sqrt();
    let p = (rn + height_km) * c; // distance from the rotation axis
    let z = (rn * (1.0 - e2) + height_km) * s;
    let r = p.hypot(z);
    Geocentric {
        r_km: r,
        sin_lat: z / r,
        cos_lat: p / r,
        lat_rad: z.atan2(p),
    }
}

/// Schmidt semi-normalised associated Legendre functions of cos θ = sin φ′,
/// their θ-derivatives, and Pₙᵐ / sin θ for m ≥ 1 (finite at the poles).
#[derive(Debug, Clone)]
pub(crate) struct Legendre {
    /// Pₙᵐ(cos θ).
    pub p: [f64; N_SLOTS],
    /// dPₙᵐ/dθ.
    pub dp: [f64; N_SLOTS],
    /// Pₙᵐ / sin θ for m ≥ 1 (0 for m = 0). Computed by its own recursion, so it
    /// stays finite and exact when sin θ = 0.
    pub s: [f64; N_SLOTS],
}

impl Legendre {
    /// Standard recursions (WMM report eq. 6–7 / Langel 1987): diagonal terms from
    /// P_m^m = √((2m−1)/(2m)) sin θ P_{m−1}^{m−1} (P₁¹ = sin θ), then upward in n
    /// P_n^m = [(2n−1) cos θ P_{n−1}^m − √((n−1)²−m²) P_{n−2}^m] / √(n²−m²).
    pub(crate) fn new(cos_theta: f64, sin_theta: f64, nmax: usize) -> Self {
        let (ct, st) = (cos_theta, sin_theta);
        let nmax = nmax.min(MAX_DEGREE);
        let mut p = [0.0; N_SLOTS];
        let mut dp = [0.0; N_SLOTS];
        let mut s = [0.0; N_SLOTS];
        p[idx(0, 0)] = 1.0;
        for m in 0..=nmax {
            let d = idx(m, m);
            if m == 1 {
                s[d] = 1.0;
                p[d] = st;
                dp[d] = ct;
            } else if m >= 2 {
                let k = ((2 * m - 1) as f64 / (2 * m) as f64).sqrt();
                let prev = idx(m - 1, m - 1);
                s[d] = k * st * s[prev];
                p[d] = k * st * p[prev];
                dp[d] = k * (ct * p[prev] + st * dp[prev]);
            }
            for n in (m + 1)..=nmax {
                let nm2 = (n * n - m * m) as f64;
                let k1 = (2 * n - 1) as f64 / nm2.sqrt();
                let a = idx(n - 1, m);
                let (p2, dp2, s2, k2) = if n >= m + 2 {
                    let b = idx(n - 2, m);
                    let k2 = (((n - 1) * (n - 1) - m * m) as f64 / nm2).sqrt();
                    (p[b], dp[b], s[b], k2)
                } else {
                    (0.0, 0.0, 0.0, 0.0)
                };
                let k = idx(n, m);
                p[k] = k1 * ct * p[a] - k2 * p2;
                dp[k] = k1 * (ct * dp[a] - st * p[a]) - k2 * dp2;
                if m >= 1 {
                    s[k] = k1 * ct * s[a] - k2 * s2;
                }
            }
        }
        Legendre { p, dp, s }
    }
}

/// Field components, nT, in a local north-east-down frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ned {
    pub north: f64,
    pub east: f64,
    pub down: f64,
}

/// Main-field synthesis to degree `nmax` at geocentric point `gc` and east
/// longitude `lon_rad`; result in the geocentric local frame (X′, Y′, Z′).
pub(crate) fn synthesise(coef: &Gauss, nmax: usize, gc: &Geocentric, lon_rad: f64) -> Ned {
    let nmax = nmax.min(MAX_DEGREE);
    let leg = Legendre::new(gc.sin_lat, gc.cos_lat, nmax);
    let mut cos_m = [0.0; MAX_DEGREE + 1];
    let mut sin_m = [0.0; MAX_DEGREE + 1];
    for m in 0..=nmax {
        let (s, c) = (m as f64 * lon_rad).sin_cos();
        sin_m[m] = s;
        cos_m[m] = c;
    }
    let ratio = REFERENCE_RADIUS_KM / gc.r_km;
    let mut rn = ratio * ratio; // (a/r)^(n+2) after the multiply below
    let (mut x, mut y, mut z) = (0.0, 0.0, 0.0);
    for n in 1..=nmax {
        rn *= ratio;
        let (mut xn, mut yn, mut zn) = (0.0, 0.0, 0.0);
        for m in 0..=n {
            let k = idx(n, m);
            let (g, h) = (coef.g[k], coef.h[k]);
            let gc_ = g * cos_m[m] + h * sin_m[m];
            xn += gc_ * leg.dp[k];
            zn += gc_ * leg.p[k];
            if m > 0 {
                yn += m as f64 * (g * sin_m[m] - h * cos_m[m]) * leg.s[k];
            }
        }
        x += rn * xn;
        y += rn * yn;
        z -= rn * (n + 1) as f64 * zn;
    }
    Ned {
        north: x,
        east: y,
        down: z,
    }
}

/// Rotates geocentric-frame components into the geodetic frame; `delta_rad` is
/// geodetic minus geocentric latitude (positive in the northern hemisphere).
pub(crate) fn to_geodetic(v: Ned, delta_rad: f64) -> Ned {
    let (s, c) = delta_rad.sin_cos();
    Ned {
        north: v.north * c + v.down * s,
        east: v.east,
        down: v.down * c - v.north * s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

    fn runner(cases: u32) -> TestRunner {
        let config = Config {
            cases,
            rng_algorithm: RngAlgorithm::ChaCha,
            failure_persistence: None,
            ..Config::default()
        };
        TestRunner::new_with_rng(
            config,
            TestRng::from_seed(RngAlgorithm::ChaCha, &[42u8; 32]),
        )
    }

    #[test]
    fn wgs84_equator_and_pole_radii() {
        // Equator: r = a exactly (up to rounding ~1e-12 km).
        let g = geodetic_to_geocentric(0.0, 0.0);
        assert!((g.r_km - WGS84_A_KM).abs() < 1e-9);
        assert!(g.lat_rad.abs() < 1e-15);
        // Pole: r = b = a(1 − f) = 6356.752314245 km.
        let g = geodetic_to_geocentric(std::f64::consts::FRAC_PI_2, 0.0);
        assert!((g.r_km - 6356.752314245).abs() < 1e-6);
        assert!((g.lat_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        // 45°: geocentric latitude is smaller by 11.5 arc-minutes (0.19242°).
        let g = geodetic_to_geocentric(45f64.to_radians(), 0.0);
        assert!((45.0 - g.lat_rad.to_degrees() - 0.19242).abs() < 1e-4);
    }

    #[test]
    fn legendre_low_degree_closed_forms() {
        let th: f64 = 0.7;
        let (ct, st) = (th.cos(), th.sin());
        let l = Legendre::new(ct, st, 3);
        let r3 = 3f64.sqrt();
        // Schmidt semi-normalised closed forms; tolerance is a few ulps of O(1) values.
        let cases = [
            (1, 0, ct, -st),
            (1, 1, st, ct),
            (2, 0, 1.5 * ct * ct - 0.5, -3.0 * ct * st),
            (2, 1, r3 * ct * st, r3 * (ct * ct - st * st)),
            (2, 2, 0.5 * r3 * st * st, r3 * st * ct),
        ];
        for (n, m, p, dp) in cases {
            let k = idx(n, m);
            assert!((l.p[k] - p).abs() < 1e-14, "P{n}{m}");
            assert!((l.dp[k] - dp).abs() < 1e-14, "dP{n}{m}");
            if m > 0 {
                assert!((l.s[k] * st - p).abs() < 1e-14, "S{n}{m}");
            }
        }
    }

    // Addition theorem for Schmidt semi-normalised functions:
    // Σ_{m=0..n} [Pₙᵐ(cos θ)]² = 1 for every n and θ. It fails for any wrong
    // normalisation factor; rounding after 13 recursion steps is ~1e-14.
    #[test]
    fn legendre_schmidt_sum_rule() {
        runner(64)
            .run(&(0.0f64..std::f64::consts::PI), |th| {
                let l = Legendre::new(th.cos(), th.sin(), MAX_DEGREE);
                for n in 0..=MAX_DEGREE {
                    let sum: f64 = (0..=n).map(|m| l.p[idx(n, m)].powi(2)).sum();
                    prop_assert!((sum - 1.0).abs() < 1e-12, "n={} sum={}", n, sum);
                }
                Ok(())
            })
            .unwrap();
    }

    // dP/dθ against a central difference: step 1e-5 gives truncation ~1e-10 ×
    // P''' (≤ ~n³ ≈ 2e3) plus rounding 1e-16/1e-5, so 1e-6 is a safe bound.
    #[test]
    fn legendre_derivative_matches_finite_difference() {
        runner(32)
            .run(&(0.01f64..(std::f64::consts::PI - 0.01)), |th| {
                let e = 1e-5;
                let l = Legendre::new(th.cos(), th.sin(), MAX_DEGREE);
                let lp = Legendre::new((th + e).cos(), (th + e).sin(), MAX_DEGREE);
                let lm = Legendre::new((th - e).cos(), (th - e).sin(), MAX_DEGREE);
                for k in 0..N_SLOTS {
                    let fd = (lp.p[k] - lm.p[k]) / (2.0 * e);
                    prop_assert!(
                        (fd - l.dp[k]).abs() < 1e-6,
                        "k={} fd={} dp={}",
                        k,
                        fd,
                        l.dp[k]
                    );
                }
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn pole_ratio_is_finite() {
        // At θ = 0 exactly only m = 1 survives in P/sin θ, with S_n^1 = √(n(n+1)/2)
        // (the θ→0 limit of P_n^1/θ for Schmidt normalisation).
        let l = Legendre::new(1.0, 0.0, MAX_DEGREE);
        for n in 1..=MAX_DEGREE {
            let want = ((n * (n + 1)) as f64 / 2.0).sqrt();
            assert!((l.s[idx(n, 1)] - want).abs() < 1e-12 * want, "n={n}");
            for m in 2..=n {
                assert_eq!(l.s[idx(n, m)], 0.0);
            }
        }
    }
}
