//! Issue 11's property: inject the simulator's BHA interference into a
//! simulated well, correct it, survey it (minimum curvature and the
//! ISCWSA/OWSG model of `magfix::survey`). Over seeds, inclinations,
//! azimuths and hemispheres:
//!
//! - the corrected bottom hole is closer to the true one than the raw one
//!   (with the declination known: a declination error moves both alike);
//! - the true bottom hole lies inside the corrected survey's stated 3σ
//!   horizontal ellipse, and inside its 3σ ellipsoid, in ≥ 99 % of seeds.
//!   The truth carries what the simulator and the model share: noise, the
//!   interference left after the correction, a reference field off by the
//!   IFR1 magnitudes, and declination errors drawn from the code's own
//!   declination terms (well-by-well and global once per well, random per
//!   station). The allowed misses are the binomial tolerance of a 1 % miss
//!   rate at p = 0.001.
//!
//! The raw survey under its own code is outside its 3σ in many seeds: the
//! criterion separates a survey that was corrected from one that was not.
//!
//! A cheap slice runs by default; the full sweep is `#[ignore]`:
//! `cargo test --release --test it survey -- --ignored`.

use crate::util::group;
use magfix::ReferenceKind;
use magfix::core::Reference;
use magfix::simulate::{ErrorSpec, FieldOffset, HardIronSpec, WellSpec, simulate_well};
use magfix::survey::{
    Environment, ErrorModel, LengthUnit, MagneticCorrection, ReferenceQuality, Station, TieOn,
    Trajectory, minimum_curvature, owsg_mwd_code, propagate,
};
use magfix::{CorrectOptions, Method, ReferenceUncertainty, correct_group};

/// SplitMix64: the test's own parameter draws, reproducible per seed.
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn normal(&mut self, sigma: f64) -> f64 {
        let u1 = self.uniform(f64::MIN_POSITIVE, 1.0);
        let u2 = self.uniform(0.0, 1.0);
        sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The 1σ declination errors of a tool code, degrees: the well-by-well
/// and global terms (one draw per well) and the random ones (per
/// station), the DBH terms divided by the horizontal field.
fn declination_sigmas(model: &ErrorModel, bh_nt: f64) -> (f64, f64) {
    let mut systematic = 0.0;
    let mut random = 0.0;
    for t in &model.terms {
        let deg = match t.code.as_str() {
            "DEC-U" | "DEC-OS" | "DEC-OH" | "DEC-OI" | "DEC-CI" | "DECR" => {
                t.magnitude.to_degrees()
            }
            "DBH-U" | "DBH-OS" | "DBH-OH" | "DBH-OI" | "DBH-CI" | "DBHR" => {
                t.magnitude.to_degrees() / bh_nt
            }
            _ => continue,
        };
        if t.propagation.is_correlated() {
            systematic += deg * deg;
        } else {
            random += deg * deg;
        }
    }
    (systematic.sqrt(), random.sqrt())
}

/// One seed's outcome.
#[derive(Debug)]
struct Outcome {
    seed: u64,
    /// Horizontal distance of the raw and the corrected bottom hole from
    /// the truth, declination known (m).
    raw_m: f64,
    corrected_m: f64,
    /// σ-distance of the truth (declination errors included) from the
    /// corrected bottom hole: horizontal ellipse, 3-D ellipsoid.
    corrected_h_sigma: f64,
    corrected_3d_sigma: f64,
    /// The same for the raw bottom hole under the uncorrected code.
    raw_h_sigma: f64,
    /// The corrected survey's 3σ semi-major axis at the bottom hole (m).
    major_3sigma_m: f64,
    /// Rows screened out.
    screened: usize,
    /// The correction that ran (MSA: the tool code is `+MS`).
    correction: MagneticCorrection,
}

fn traj(stations: &[Station]) -> Trajectory {
    minimum_curvature(stations, &TieOn::default(), LengthUnit::Metre).unwrap()
}

/// The truth's offset from a survey's last station (north, east, down),
/// at the same md.
fn horizontal(survey: &Trajectory, truth: &Trajectory) -> (f64, f64, f64) {
    let p = survey.points.last().unwrap();
    let q = truth.points.iter().find(|q| q.md == p.md).unwrap();
    (q.north - p.north, q.east - p.east, q.tvd - p.tvd)
}

fn one_seed(seed: u64) -> Outcome {
    one_seed_with(seed, Method::Msa)
}

/// [`one_seed`] corrected with `method`.
fn one_seed_with(seed: u64, method: Method) -> Outcome {
    let mut d = Draw(seed ^ 0x5EED_0011);
    let south = seed % 2 == 1;
    let dip = d.uniform(50.0, 75.0) * if south { -1.0 } else { 1.0 };
    let field = d.uniform(40_000.0, 60_000.0);
    let reference = Reference::new(field, dip).unwrap();
    let axial = d.uniform(400.0, 1500.0) * if d.next() % 2 == 0 { 1.0 } else { -1.0 };
    let spec = WellSpec {
        reference,
        stations: 150,
        md_step_m: 30.0,
        start_inc_deg: d.uniform(1.0, 5.0),
        build_deg_per_30m: d.uniform(1.0, 3.0),
        max_inc_deg: d.uniform(20.0, 90.0),
        start_azi_deg: d.uniform(0.0, 360.0),
        turn_deg_per_30m: d.uniform(-1.0, 1.0),
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([
                d.uniform(-150.0, 150.0),
                d.uniform(-150.0, 150.0),
                axial,
            ]),
            soft_iron_scale: [1.0, 1.0],
            soft_iron_cross: 0.0,
            noise_nt: 30.0,
            noise_g: 0.0005,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        // The IFR1 reference's 1σ (the MSA prior of ReferenceKind::Ifr1).
        true_field_offset: FieldOffset {
            total_nt: d.normal(30.0),
            dip_deg: d.normal(0.067),
        },
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, seed).unwrap();
    let (recs, truth) = group(&sim, 0);
    let opts = CorrectOptions {
        method,
        reference: Some(reference),
        reference_uncertainty: ReferenceUncertainty::Owsg(ReferenceKind::Ifr1),
        ..CorrectOptions::default()
    };
    let out = correct_group("well", &recs, &opts).unwrap();
    let correction = if out.summary.msa.is_some() {
        MagneticCorrection::MultiStation
    } else {
        MagneticCorrection::Axial
    };
    let code = owsg_mwd_code(correction, ReferenceQuality::Ifr1).code;
    let raw_code = owsg_mwd_code(MagneticCorrection::Nothing, ReferenceQuality::Ifr1).code;
    let model = ErrorModel::builtin(code).unwrap();
    let raw_model = ErrorModel::builtin(raw_code).unwrap();

    // The declination the survey uses, and the truth's: off by the code's
    // systematic error once and its random error per station.
    let declination = d.uniform(-10.0, 10.0);
    let bh = field * dip.to_radians().cos();
    let (sys, rnd) = declination_sigmas(&model, bh);
    let well_error = d.normal(sys);
    let md = |i: usize| recs[i].md.unwrap();
    let mut truth_known = Vec::new();
    let mut truth_real = Vec::new();
    let mut corrected = Vec::new();
    let mut raw = Vec::new();
    let mut screened = 0;
    for (i, (row, t)) in out.rows.iter().zip(&truth).enumerate() {
        let a = t.attitude;
        truth_known.push(Station::new(md(i), a.inc_deg, a.azi_deg + declination));
        let real = a.azi_deg + declination + well_error + d.normal(rnd);
        truth_real.push(Station::new(md(i), a.inc_deg, real.rem_euclid(360.0)));
        // Rows screened out are left out of both surveys, as `magfix
        // survey` does.
        if row.noise {
            screened += 1;
            continue;
        }
        let (Some(az), Some(az_raw)) = (row.azi_deg, row.azi_raw_deg) else {
            panic!("seed {seed}: row {i} has no azimuth");
        };
        let wrap = |x: f64| (x + declination).rem_euclid(360.0);
        corrected.push(Station::new(md(i), row.inc_deg, wrap(az)));
        raw.push(Station::new(md(i), row.inc_deg, wrap(az_raw)));
    }
    for s in &mut truth_known {
        s.azi_deg = s.azi_deg.rem_euclid(360.0);
    }
    let (tk, tr, tc, traw) = (
        traj(&truth_known),
        traj(&truth_real),
        traj(&corrected),
        traj(&raw),
    );
    let env = Environment::new(field, dip, declination);
    let u = propagate(&tc, &model, &env).unwrap();
    let u_raw = propagate(&traw, &raw_model, &env).unwrap();
    let (cov, cov_raw) = (
        u.stations.last().unwrap().cov,
        u_raw.stations.last().unwrap().cov,
    );

    let (dn, de, _) = horizontal(&tc, &tk);
    let (rn, re, _) = horizontal(&traw, &tk);
    let (xn, xe, xv) = horizontal(&tc, &tr);
    let (yn, ye, _) = horizontal(&traw, &tr);
    Outcome {
        seed,
        raw_m: rn.hypot(re),
        corrected_m: dn.hypot(de),
        corrected_h_sigma: cov.horizontal_sigma_distance(xn, xe).unwrap(),
        corrected_3d_sigma: cov.sigma_distance([xn, xe, xv]).unwrap(),
        raw_h_sigma: cov_raw.horizontal_sigma_distance(yn, ye).unwrap(),
        major_3sigma_m: cov.horizontal_ellipse(3.0).semi_major,
        screened,
        correction,
    }
}

/// The largest number of misses out of `n` that a miss rate of `p` gives
/// with probability ≥ `alpha` (the upper tail of the binomial).
fn allowed_misses(n: usize, p: f64, alpha: f64) -> usize {
    let mut pmf = (1.0 - p).powi(n as i32);
    let mut cdf = pmf;
    let mut m = 0;
    while 1.0 - cdf >= alpha && m < n {
        pmf *= (n - m) as f64 / (m + 1) as f64 * p / (1.0 - p);
        cdf += pmf;
        m += 1;
    }
    m
}

fn sweep(seeds: std::ops::Range<u64>) {
    let outcomes: Vec<Outcome> = seeds.map(one_seed).collect();
    let n = outcomes.len();
    let not_closer: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.corrected_m >= o.raw_m)
        .collect();
    let h_miss = outcomes
        .iter()
        .filter(|o| o.corrected_h_sigma > 3.0)
        .count();
    let v_miss = outcomes
        .iter()
        .filter(|o| o.corrected_3d_sigma > 3.0)
        .count();
    let raw_miss = outcomes.iter().filter(|o| o.raw_h_sigma > 3.0).count();
    let allowed = allowed_misses(n, 0.01, 1e-3);
    let not_msa: Vec<(u64, MagneticCorrection)> = outcomes
        .iter()
        .filter(|o| o.correction != MagneticCorrection::MultiStation)
        .map(|o| (o.seed, o.correction))
        .collect();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    eprintln!(
        "{n} seeds: corrected closer in {}; median distance raw {:.2} m, corrected {:.2} m; \
         truth outside 3σ: corrected ellipse {h_miss}, ellipsoid {v_miss} (allowed {allowed}), \
         raw ellipse {raw_miss}; median σ-distance corrected {:.2} (3σ major {:.1} m), raw {:.2}; \
         rows screened out {}; largest σ-distance corrected {:.2} ellipse, {:.2} ellipsoid",
        n - not_closer.len(),
        median(outcomes.iter().map(|o| o.raw_m).collect()),
        median(outcomes.iter().map(|o| o.corrected_m).collect()),
        median(outcomes.iter().map(|o| o.corrected_h_sigma).collect()),
        median(outcomes.iter().map(|o| o.major_3sigma_m).collect()),
        median(outcomes.iter().map(|o| o.raw_h_sigma).collect()),
        outcomes.iter().map(|o| o.screened).sum::<usize>(),
        outcomes
            .iter()
            .map(|o| o.corrected_h_sigma)
            .fold(0.0, f64::max),
        outcomes
            .iter()
            .map(|o| o.corrected_3d_sigma)
            .fold(0.0, f64::max),
    );
    assert!(not_closer.is_empty(), "not closer: {not_closer:?}");
    assert!(
        not_msa.is_empty(),
        "auto did not choose MSA on: {not_msa:?}"
    );
    let worst = |f: fn(&Outcome) -> f64| {
        outcomes
            .iter()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .map(|o| (o.seed, f(o)))
    };
    assert!(
        h_miss <= allowed,
        "{h_miss} of {n} outside the 3σ ellipse (allowed {allowed}); worst {:?}",
        worst(|o| o.corrected_h_sigma)
    );
    assert!(
        v_miss <= allowed,
        "{v_miss} of {n} outside the 3σ ellipsoid (allowed {allowed}); worst {:?}",
        worst(|o| o.corrected_3d_sigma)
    );
    // The criterion has teeth: without the correction it fails.
    assert!(
        raw_miss > allowed,
        "raw outside its 3σ in only {raw_miss} of {n}: the interference is too weak to test"
    );
}

#[test]
fn binomial_tolerance_of_the_miss_count() {
    // P(X ≥ 3 | 16, 0.01) = 5.1e-4 < 0.001 ≤ P(X ≥ 2) = 0.011.
    assert_eq!(allowed_misses(16, 0.01, 1e-3), 2);
    // n = 400: mean 4; P(X ≥ 12) = 8.5e-4 < 0.001 ≤ P(X ≥ 11) = 2.7e-3.
    assert_eq!(allowed_misses(400, 0.01, 1e-3), 11);
}

#[test]
fn corrected_bottom_hole_is_closer_and_inside_its_3_sigma() {
    sweep(0..16);
}

#[test]
#[ignore = "full sweep: cargo test --release --test it survey -- --ignored"]
fn corrected_bottom_hole_is_closer_and_inside_its_3_sigma_full_sweep() {
    sweep(0..400);
}

/// Regression: seed 313's well (MSA's change-point scan around its first
/// guess reached past the last station, and `n - k` overflowed: a panic in
/// debug builds) is corrected and surveyed like the others.
#[test]
fn regression_msa_change_scan_past_the_last_station() {
    let o = one_seed(313);
    assert!(o.corrected_m < o.raw_m, "{o:?}");
}

/// Regression (issue 14): seed 300's well is 150 stations over 4.5 km, its
/// last ~100 a 22° hold with 5° of turn. One inclination, the toolface
/// random and the turn only 1.9° of tool-axis motion: the attitude rules
/// alone took it for a rotation test, and `auto`'s joint fit left the bottom
/// hole 40.7 m off, worse than the raw survey's 21.4 m, where MSA leaves
/// 2.3 m. A rotation
/// test is at one depth; `auto` now runs MSA on it. Bound 1.1× MSA's miss:
/// the same method on the same rows gives the same miss; the margin is for
/// `auto`'s robust station screening, which may exclude a row MSA keeps.
#[test]
fn regression_auto_takes_a_hold_for_a_well() {
    let msa = one_seed_with(300, Method::Msa);
    let auto = one_seed_with(300, Method::Auto);
    eprintln!(
        "seed 300: raw {:.1} m, msa {:.2} m, auto {:.2} m",
        msa.raw_m, msa.corrected_m, auto.corrected_m
    );
    assert_eq!(
        auto.correction,
        MagneticCorrection::MultiStation,
        "{auto:?}"
    );
    assert!(
        auto.corrected_m <= 1.1 * msa.corrected_m,
        "auto {auto:?} against msa {msa:?}"
    );
}
