//! Input validation, model cross-check, pole handling and the public API.

use magfix_geomag::{
    GeodeticPoint, GeomagError, MAX_HEIGHT_M, MIN_HEIGHT_M, Model, decimal_year, field,
};

fn p(lat: f64, lon: f64, h: f64) -> GeodeticPoint {
    GeodeticPoint::new(lat, lon, h)
}

#[test]
fn dates_outside_validity_are_rejected_with_model_and_range() {
    let here = p(45.0, 10.0, 0.0);
    for (model, bad, good) in [
        (
            Model::Wmm2025,
            [2024.999, 2030.001, 1990.0],
            [2025.0, 2030.0, 2027.5],
        ),
        (
            Model::Igrf14,
            [1899.999, 2030.001, 2035.0],
            [1900.0, 2030.0, 1965.5],
        ),
    ] {
        let (start, end) = model.valid_range();
        for t in bad {
            let e = field(model, here, t).unwrap_err();
            assert_eq!(
                e,
                GeomagError::DateOutOfRange {
                    model,
                    decimal_year: t,
                    start,
                    end
                }
            );
            let msg = e.to_string();
            assert!(msg.contains(&model.to_string()), "{msg}");
            assert!(
                msg.contains(&format!("{start:.1}")) && msg.contains(&format!("{end:.1}")),
                "{msg}"
            );
        }
        for t in good {
            assert!(field(model, here, t).is_ok(), "{model} {t}");
        }
    }
    let e = field(Model::Wmm2025, here, 2024.5).unwrap_err().to_string();
    assert_eq!(
        e,
        "decimal year 2024.5 is outside the validity of WMM2025 (2025.0 to 2030.0)"
    );
}

#[test]
fn bad_coordinates_and_non_finite_inputs_are_rejected() {
    for m in Model::ALL {
        let t = 2026.0;
        for lat in [90.000001, -90.5, 180.0] {
            assert_eq!(
                field(m, p(lat, 0.0, 0.0), t),
                Err(GeomagError::LatitudeOutOfRange(lat))
            );
        }
        assert_eq!(
            field(m, p(0.0, 360.5, 0.0), t),
            Err(GeomagError::LongitudeOutOfRange(360.5))
        );
        for h in [MIN_HEIGHT_M - 1.0, MAX_HEIGHT_M + 1.0] {
            assert_eq!(
                field(m, p(0.0, 0.0, h), t),
                Err(GeomagError::HeightOutOfRange(h))
            );
        }
        assert!(field(m, p(0.0, 0.0, MIN_HEIGHT_M), t).is_ok());
        assert!(field(m, p(0.0, 0.0, MAX_HEIGHT_M), t).is_ok());
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                field(m, p(bad, 0.0, 0.0), t),
                Err(GeomagError::NonFinite("latitude"))
            );
            assert_eq!(
                field(m, p(0.0, bad, 0.0), t),
                Err(GeomagError::NonFinite("longitude"))
            );
            assert_eq!(
                field(m, p(0.0, 0.0, bad), t),
                Err(GeomagError::NonFinite("height"))
            );
            assert_eq!(
                field(m, p(0.0, 0.0, 0.0), bad),
                Err(GeomagError::NonFinite("decimal year"))
            );
        }
    }
}

/// WMM2025 and IGRF-14 are different models, but for epoch 2025 both are fits
/// to the same Swarm-era satellite and observatory data; they differ by degree
/// 13 vs 12 (degree-13 terms are a few nT at the surface), by coefficient
/// rounding (0.1 vs 0.01 nT) and by their secular-variation forecasts over
/// half a year (forecast errors are ~10–20 nT/yr at most). Their vector
/// difference must therefore be far below WMM2025's own 1σ error budget for F
/// (138 nT, which also covers crustal and external fields). We assert
/// |ΔX|, |ΔY|, |ΔZ|, |ΔF| < 100 nT on a 10° grid at the surface, and the
/// declination difference that follows from it, |ΔD| ≤ asin(100 nT / H),
/// i.e. < 1° wherever H > 5730 nT. (Measured: worst component 31 nT.)
#[test]
fn wmm_and_igrf_agree_within_physical_bound_at_2025_5() {
    const BOUND_NT: f64 = 100.0;
    for lat in (-80..=80).step_by(10) {
        for lon in (-180..180).step_by(10) {
            let here = p(f64::from(lat), f64::from(lon), 0.0);
            let a = field(Model::Wmm2025, here, 2025.5).unwrap();
            let b = field(Model::Igrf14, here, 2025.5).unwrap();
            for (x, y) in [
                (a.north_nt, b.north_nt),
                (a.east_nt, b.east_nt),
                (a.down_nt, b.down_nt),
                (a.total_nt, b.total_nt),
            ] {
                assert!((x - y).abs() < BOUND_NT, "({lat},{lon}): {x} vs {y}");
            }
            let dd = (a.declination_deg - b.declination_deg + 540.0).rem_euclid(360.0) - 180.0;
            let allowed = (BOUND_NT / a.horizontal_nt).min(1.0).asin().to_degrees();
            assert!(dd.abs() <= allowed, "({lat},{lon}): ΔD {dd} > {allowed}");
        }
    }
}

/// At a geographic pole the north/east frame depends on the longitude given,
/// but the physical horizontal vector must not. Express it in Earth-fixed
/// axes for several longitudes and compare. This exercises the east
/// component's Pₙᵐ/cos φ′ recursion where cos φ′ ≈ 6e-17. Tolerance 1e-6 nT:
/// the points differ only by rounding (~1e-11 relative).
#[test]
fn field_at_the_poles_is_independent_of_longitude() {
    for m in Model::ALL {
        for pole in [90.0, -90.0] {
            let s: f64 = if pole > 0.0 { -1.0 } else { 1.0 }; // north points toward -r̂ at N pole
            let mut first: Option<[f64; 3]> = None;
            for lon in [0.0, 37.0, 90.0, -135.0, 300.0] {
                let f = field(m, p(pole, lon, 0.0), 2027.0).unwrap();
                let (sl, cl) = f64::to_radians(lon).sin_cos();
                // north = s·(cos λ, sin λ), east = (−sin λ, cos λ) in Earth-fixed x–y.
                let v = [
                    s * f.north_nt * cl - f.east_nt * sl,
                    s * f.north_nt * sl + f.east_nt * cl,
                    f.down_nt,
                ];
                match first {
                    None => first = Some(v),
                    Some(w) => {
                        for k in 0..3 {
                            assert!(
                                (v[k] - w[k]).abs() < 1e-6,
                                "{m} pole {pole} lon {lon}: {v:?} vs {w:?}"
                            );
                        }
                    }
                }
            }
        }
    }
}

/// Approaching the pole is continuous: 1e-6° (0.11 m) away the local frame has
/// turned by 1.7e-8 rad, moving components by ≤ 60 000 nT × 1.7e-8 = 1e-3 nT.
#[test]
fn field_is_continuous_at_the_pole() {
    for m in Model::ALL {
        for (pole, near) in [(90.0, 90.0 - 1e-6), (-90.0, -90.0 + 1e-6)] {
            let a = field(m, p(pole, 25.0, 500.0), 2028.0).unwrap();
            let b = field(m, p(near, 25.0, 500.0), 2028.0).unwrap();
            assert!((a.north_nt - b.north_nt).abs() < 2e-3);
            assert!((a.east_nt - b.east_nt).abs() < 2e-3);
            assert!((a.down_nt - b.down_nt).abs() < 2e-3);
        }
    }
}

/// IGRF is piecewise linear in time, hence continuous at every epoch: across
/// ±1e-9 yr the field moves by ≤ 1e-9 yr × ~150 nT/yr (largest SV) ≈ 2e-7 nT.
#[test]
fn igrf_is_continuous_across_epochs() {
    let here = p(-30.0, 150.0, 0.0);
    for e in (1905..=2025).step_by(5) {
        let e = f64::from(e);
        let a = field(Model::Igrf14, here, e - 1e-9).unwrap();
        let b = field(Model::Igrf14, here, e + 1e-9).unwrap();
        assert!((a.total_nt - b.total_nt).abs() < 1e-5, "epoch {e}");
        assert!(
            (a.declination_deg - b.declination_deg).abs() < 1e-8,
            "epoch {e}"
        );
    }
}

/// IGRF values printed by an independent program, with the derived elements
/// D, I, H, F it computed itself: the testdata of the public repository
/// proway2/go-igrf (`testdata/set1` at commit 6bf9bc55, `testdata/set7` at
/// 4639be4f), tables in the layout of IAGA's Fortran `igrf13` program in its
/// "values at yearly intervals" mode, D and I to 0.01°, H, X, Y, Z, F to
/// 1 nT. They are IGRF-13; IGRF-14 changed no coefficient before its
/// DGRF 2020, so every date before 2015.0 is the same model (2015–2020
/// interpolates towards the revised 2020 coefficients). Rows: decimal year,
/// lat, lon (deg), height (km), D, I (deg), H, X, Y, Z, F (nT).
const YEARLY: [[f64; 11]; 8] = [
    // set1: 59.9 N, 109.9 W, 1.1 km (D ≈ 33° east, I ≈ 82° down).
    [
        1900.5, 59.9, -109.9, 1.1, 33.01, 82.33, 8436.0, 7074.0, 4596.0, 62650.0, 63216.0,
    ],
    [
        1965.5, 59.9, -109.9, 1.1, 26.18, 81.73, 8763.0, 7864.0, 3866.0, 60279.0, 60913.0,
    ],
    [
        2010.5, 59.9, -109.9, 1.1, 15.20, 80.33, 9935.0, 9587.0, 2605.0, 58309.0, 59149.0,
    ],
    [
        2014.5, 59.9, -109.9, 1.1, 14.07, 80.09, 10106.0, 9803.0, 2457.0, 57867.0, 58743.0,
    ],
    // set7: the South Pole, meridian 40° W, 0 km (I negative: field up).
    [
        1900.5, -90.0, -40.0, 0.0, 17.30, -78.00, 13331.0, 12728.0, 3965.0, -62726.0, 64127.0,
    ],
    [
        1965.5, -90.0, -40.0, 0.0, 12.18, -74.25, 15976.0, 15616.0, 3371.0, -56655.0, 58864.0,
    ],
    [
        2010.5, -90.0, -40.0, 0.0, 10.68, -72.46, 16650.0, 16361.0, 3087.0, -52664.0, 55233.0,
    ],
    [
        2014.5, -90.0, -40.0, 0.0, 10.09, -72.30, 16718.0, 16459.0, 2928.0, -52383.0, 54986.0,
    ],
];

/// The derived elements (D, I, H, F) against those printed values, not
/// against our own formulas: within half the last printed digit (0.005°,
/// 0.5 nT) plus the Fortran's single-precision constants (≤ 0.015 nT, see
/// `igrf14_reference.rs`), i.e. 0.0051° and 0.52 nT. A wrong quadrant of D
/// (atan instead of atan2), a sign of I, or H/F from the wrong components
/// moves an element by far more. X, Y, Z are checked too.
#[test]
fn derived_elements_match_independently_printed_values() {
    const TOL_DEG: f64 = 0.0051;
    const TOL_NT: f64 = 0.52;
    let (mut worst_deg, mut worst_nt) = (0.0f64, 0.0f64);
    for [t, lat, lon, h_km, d, i, h, x, y, z, f] in YEARLY {
        let r = field(Model::Igrf14, p(lat, lon, h_km * 1000.0), t).unwrap();
        for (name, got, want) in [("D", r.declination_deg, d), ("I", r.dip_deg, i)] {
            let e = (got - want).abs();
            worst_deg = worst_deg.max(e);
            assert!(
                e <= TOL_DEG,
                "{t} ({lat}, {lon}) {name}: got {got:.4}, printed {want}"
            );
        }
        for (name, got, want) in [
            ("H", r.horizontal_nt, h),
            ("X", r.north_nt, x),
            ("Y", r.east_nt, y),
            ("Z", r.down_nt, z),
            ("F", r.total_nt, f),
        ] {
            let e = (got - want).abs();
            worst_nt = worst_nt.max(e);
            assert!(
                e <= TOL_NT,
                "{t} ({lat}, {lon}) {name}: got {got:.3}, printed {want}"
            );
        }
    }
    eprintln!("IGRF derived elements vs printed: worst {worst_deg:.4}°, {worst_nt:.3} nT");
}

#[test]
fn model_names_parse_display_and_serialise() {
    for (s, m) in [
        ("wmm2025", Model::Wmm2025),
        ("WMM2025", Model::Wmm2025),
        ("Igrf14", Model::Igrf14),
    ] {
        assert_eq!(s.parse::<Model>(), Ok(m));
    }
    for m in Model::ALL {
        assert_eq!(m.to_string().parse::<Model>(), Ok(m));
        assert_eq!(m.id().parse::<Model>(), Ok(m));
        assert_eq!(serde_json::to_value(m).unwrap(), serde_json::json!(m.id()));
    }
    for bad in ["igrf", "wmm", "igrf13", "wmm2020", "", " igrf14"] {
        assert_eq!(
            bad.parse::<Model>(),
            Err(GeomagError::UnknownModel(bad.to_owned()))
        );
    }
    let f = field(Model::Wmm2025, p(80.0, 0.0, 0.0), 2025.0).unwrap();
    let j = serde_json::to_value(f).unwrap();
    for key in [
        "north_nt",
        "east_nt",
        "down_nt",
        "horizontal_nt",
        "total_nt",
        "dip_deg",
        "declination_deg",
        "decimal_year",
    ] {
        assert!(j[key].is_f64(), "{key}");
    }
    assert_eq!(j["model"], "wmm2025");
}

#[test]
fn decimal_year_follows_noaa_convention() {
    // (day_of_year − 1) / days_in_year, exact in binary for these fractions
    // up to 1 ulp of the year (4.5e-13).
    let cases = [
        ((2025, 1, 1), 2025.0),
        ((2025, 12, 31), 2025.0 + 364.0 / 365.0),
        ((2024, 12, 31), 2024.0 + 365.0 / 366.0),
        ((2027, 7, 2), 2027.0 + 182.0 / 365.0),
        ((2028, 7, 2), 2028.0 + 183.0 / 366.0),
        ((2000, 3, 1), 2000.0 + 60.0 / 366.0),
        ((1900, 3, 1), 1900.0 + 59.0 / 365.0),
    ];
    for ((y, m, d), want) in cases {
        let got = decimal_year(y, m, d).unwrap();
        assert!((got - want).abs() < 1e-12, "{y}-{m}-{d}: {got} vs {want}");
    }
    for (y, m, d) in [
        (2025, 2, 29),
        (2100, 2, 29),
        (2025, 0, 1),
        (2025, 13, 1),
        (2025, 6, 31),
        (2025, 1, 0),
    ] {
        assert_eq!(
            decimal_year(y, m, d),
            Err(GeomagError::InvalidDate {
                year: y,
                month: m,
                day: d
            })
        );
    }
    // Monotonic through a year: successive days increase by 1/365.
    let mut prev = decimal_year(2026, 1, 1).unwrap();
    for (m, len) in [31u32, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]
        .iter()
        .enumerate()
    {
        for d in 1..=*len {
            if (m, d) == (0, 1) {
                continue;
            }
            let t = decimal_year(2026, m as u32 + 1, d).unwrap();
            assert!((t - prev - 1.0 / 365.0).abs() < 1e-12);
            prev = t;
        }
    }
}
