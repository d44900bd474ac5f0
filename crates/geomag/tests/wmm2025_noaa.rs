//! WMM2025 against NOAA's official test values.
//!
//! Source: NOAA NCEI, `WMM2025_TEST_VALUES.txt` (also `WMM2025testvalues.pdf`),
//! released with WMM2025, <https://www.ncei.noaa.gov/sites/default/files/2025-02/WMM2025_TEST_VALUES.txt>.
//! That file was not reachable from here; the table below was taken from
//! three independent public transcriptions of it that agree digit for digit
//! on all 12 rows and 7 elements (GeoMagSharp `WMM2025ValidationTest.cs`, a
//! Rust crate's `test_noaa_wmm2025_reference_vectors`, and a JavaScript
//! `node:test` file citing the NCEI URL above). The crate README quotes the
//! first row independently (X 6521.6, Y 145.9, Z 54791.5, H 6523.2, F 55178.5,
//! I 83.21, D 1.28).
//!
//! NOAA prints X, Y, Z, H, F to 0.1 nT and I, D to 0.01°, computed in double
//! precision. A correct implementation therefore agrees to within half a unit
//! of the last printed digit (0.05 nT, 0.005°) plus floating-point noise
//! (< 1e-6 nT). We assert that rounding bound with a small margin for
//! values that sit near a rounding boundary: 0.06 nT and 0.006°. That is
//! stricter than the 0.1 nT / 0.01° asked for, and still cannot be met by a
//! wrong ellipsoid, reference radius, Legendre normalisation or time
//! reference (each of those moves at least one element by ≥ 1 nT here).

use magfix_geomag::{GeodeticPoint, Model, field};

/// date, height (km), lat, lon, X, Y, Z, H, F (nT), I, D (deg)
const NOAA: [[f64; 11]; 12] = [
    [
        2025.0, 0.0, 80.0, 0.0, 6521.6, 145.9, 54791.5, 6523.2, 55178.5, 83.21, 1.28,
    ],
    [
        2025.0, 0.0, 0.0, 120.0, 39677.8, -109.6, -10580.2, 39677.9, 41064.3, -14.93, -0.16,
    ],
    [
        2025.0, 0.0, -80.0, 240.0, 6117.5, 15751.9, -52022.5, 16898.1, 54698.2, -72.00, 68.78,
    ],
    [
        2025.0, 100.0, 80.0, 0.0, 6216.0, 92.4, 52598.8, 6216.7, 52964.9, 83.26, 0.85,
    ],
    [
        2025.0, 100.0, 0.0, 120.0, 37688.6, -96.2, -10152.1, 37688.7, 39032.1, -15.08, -0.15,
    ],
    [
        2025.0, 100.0, -80.0, 240.0, 5907.6, 14780.3, -49540.7, 15917.1, 52035.0, -72.19, 68.21,
    ],
    [
        2027.5, 0.0, 80.0, 0.0, 6500.8, 294.5, 54869.4, 6507.5, 55253.9, 83.24, 2.59,
    ],
    [
        2027.5, 0.0, 0.0, 120.0, 39701.6, -167.4, -10381.8, 39702.0, 41036.9, -14.65, -0.24,
    ],
    [
        2027.5, 0.0, -80.0, 240.0, 6200.7, 15730.3, -51783.7, 16908.3, 54474.2, -71.92, 68.49,
    ],
    [
        2027.5, 100.0, 80.0, 0.0, 6196.7, 233.8, 52670.5, 6201.1, 53034.3, 83.29, 2.16,
    ],
    [
        2027.5, 100.0, 0.0, 120.0, 37711.5, -148.7, -9969.8, 37711.8, 39007.4, -14.81, -0.23,
    ],
    [
        2027.5, 100.0, -80.0, 240.0, 5984.0, 14760.1, -49317.7, 15927.0, 51825.7, -72.10, 67.93,
    ],
];

const TOL_NT: f64 = 0.06;
const TOL_DEG: f64 = 0.006;

#[test]
fn wmm2025_matches_all_12_noaa_test_values() {
    let mut worst_nt: f64 = 0.0;
    let mut worst_deg: f64 = 0.0;
    for row in NOAA {
        let [t, h_km, lat, lon, x, y, z, h, f, i, d] = row;
        let p = GeodeticPoint::new(lat, lon, h_km * 1000.0);
        let r = field(Model::Wmm2025, p, t).unwrap();
        let got_nt = [
            r.north_nt,
            r.east_nt,
            r.down_nt,
            r.horizontal_nt,
            r.total_nt,
        ];
        for (k, (g, w)) in got_nt.iter().zip([x, y, z, h, f]).enumerate() {
            let e = (g - w).abs();
            worst_nt = worst_nt.max(e);
            assert!(
                e <= TOL_NT,
                "{t} {h_km}km ({lat},{lon}) element {k}: got {g:.4}, NOAA {w}"
            );
        }
        for (k, (g, w)) in [r.dip_deg, r.declination_deg]
            .iter()
            .zip([i, d])
            .enumerate()
        {
            let e = (g - w).abs();
            worst_deg = worst_deg.max(e);
            assert!(
                e <= TOL_DEG,
                "{t} {h_km}km ({lat},{lon}) angle {k}: got {g:.5}, NOAA {w}"
            );
        }
        assert_eq!(r.model, Model::Wmm2025);
        assert_eq!(r.decimal_year, t);
    }
    eprintln!("WMM2025 vs NOAA: worst |Δ| = {worst_nt:.4} nT, {worst_deg:.5} deg");
}

/// Longitude 240°E and −120°E are the same meridian; NOAA's third point is
/// given as 240. The two must agree to rounding (1e-9 nT is ~1e-14 relative).
#[test]
fn longitude_conventions_agree() {
    let a = field(
        Model::Wmm2025,
        GeodeticPoint::new(-80.0, 240.0, 0.0),
        2025.0,
    )
    .unwrap();
    let b = field(
        Model::Wmm2025,
        GeodeticPoint::new(-80.0, -120.0, 0.0),
        2025.0,
    )
    .unwrap();
    assert!((a.north_nt - b.north_nt).abs() < 1e-9);
    assert!((a.east_nt - b.east_nt).abs() < 1e-9);
    assert!((a.down_nt - b.down_nt).abs() < 1e-9);
}
