//! Evaluation of eps rules on synthetic rotation tests and well-like data.
//!
//! `eps_rule_evaluation_supports_the_default` reruns (on a reduced grid; the
//! full one with `MAGFIX_EPS_EVAL=full`) the comparison used to choose the
//! rule and asserts its conclusions; the other tests hold the chosen rule to
//! the acceptance criteria.
#![allow(clippy::needless_range_loop)]

mod common;

use magfix_cluster::{Dbscan, auto_eps, default_min_samples, k_distances};

/// Kneedle: index maximising (normalised) distance below the chord.
fn kneedle(c: &[f64]) -> usize {
    let n = c.len();
    let (y0, y1) = (c[0], c[n - 1]);
    let mut best = (f64::NEG_INFINITY, n - 1);
    for (i, &y) in c.iter().enumerate() {
        let v = i as f64 / (n - 1) as f64 - (y - y0) / (y1 - y0);
        if v > best.0 {
            best = (v, i);
        }
    }
    best.1
}

fn median(c: &[f64]) -> f64 {
    c[c.len() / 2]
}

/// (caught spikes / spikes, flagged clean / clean, clusters).
fn score(points: &[[f64; 2]], bad: &[bool], eps: f64, ms: usize) -> (f64, f64, usize) {
    let c = Dbscan::new(eps, ms).unwrap().fit(points).unwrap();
    let (mut tp, mut nb, mut fp, mut nc) = (0, 0, 0, 0);
    for i in 0..points.len() {
        let noise = c.labels[i] == -1;
        if bad[i] {
            nb += 1;
            tp += noise as usize;
        } else {
            nc += 1;
            fp += noise as usize;
        }
    }
    (
        tp as f64 / nb.max(1) as f64,
        fp as f64 / nc.max(1) as f64,
        c.n_clusters,
    )
}

type Rule = (&'static str, fn(&[f64]) -> f64);

/// Knee of the curve restricted to values <= cap.
fn knee_capped(c: &[f64], cap: f64) -> f64 {
    let m = c.partition_point(|&v| v <= cap).max(3).min(c.len());
    c[kneedle(&c[..m])]
}

fn rules() -> Vec<Rule> {
    vec![
        ("knee", |c| c[kneedle(c)]),
        ("knee(log)", |c| {
            let l: Vec<f64> = c.iter().map(|v| (v.max(1e-300)).ln()).collect();
            c[kneedle(&l)]
        }),
        ("knee<=10med", |c| knee_capped(c, 10.0 * median(c))),
        ("knee<=20med", |c| knee_capped(c, 20.0 * median(c))),
        ("3*median", |c| 3.0 * median(c)),
        ("4*median", |c| 4.0 * median(c)),
        ("2*p90", |c| 2.0 * c[c.len() * 9 / 10]),
        ("library", |_| f64::NAN),
    ]
}

struct Scenario {
    name: &'static str,
    radius: f64,
    sigma: f64,
    spikes: f64,
    bursts: f64,
    extreme: bool,
}

fn scenarios() -> Vec<Scenario> {
    let base = |name, spikes, bursts| Scenario {
        name,
        radius: 20000.0,
        sigma: 20.0,
        spikes,
        bursts,
        extreme: false,
    };
    vec![
        base("2%+1%burst", 0.02, 0.01),
        base("3%spikes", 0.03, 0.0),
        base("clean", 0.0, 0.0),
        base("5%+2%burst", 0.05, 0.02),
        Scenario {
            extreme: true,
            ..base("2%+1e6 glitch", 0.02, 0.01)
        },
        Scenario {
            radius: 5000.0,
            ..base("R=5000", 0.02, 0.01)
        },
        Scenario {
            sigma: 5.0,
            ..base("sigma=5", 0.02, 0.01)
        },
    ]
}

/// What DBSCAN at a given eps should achieve on one data set of a scenario
/// (72 stations, isotropic Gaussian noise sigma; lengths in units of sigma
/// below), from the Gaussian model of the clean samples and the known
/// placement of the outliers:
///
/// - A clean sample at distance r from the centre of a station with m clean
///   samples has `Bin(m − 1, P(r))` others within eps, `P(r)` the Gaussian
///   mass of the eps disc around it. It is core while the expected count
///   `1 + (m − 1)·P(r)` reaches `min_samples`, out to the core radius `r_c`.
///   It is flagged when it is not core itself (binomial tail) and none of
///   the m − 1 others falls in the part of its eps disc inside `r_c`
///   (`(1 − Q(r))^(m−1)`); averaged over the 2-D radial density
///   `r·exp(−r²/2)` this is the expected flagged fraction of that station.
/// - A spike (magnitude uniform on 200–3000 nT, direction uniform) is missed
///   when it lands within eps of a core sample of another station, i.e.
///   within `a = min(r_c, √(2 ln m)) + eps` of its centre (core samples
///   reach no further than the outermost clean sample, about `√(2 ln m)`):
///   station j steps away, at distance `d_j = 2R sin(πj/stations)`, takes a
///   fraction `a²σ² / (2 · 2800 · d_j)` of them when `d_j` is within the
///   magnitude range, from each side.
/// - Counts are held to `count_upper`: the expectation plus 4 standard
///   deviations of a Poisson count, plus one event for small counts.
///
/// Clean samples whose station keeps fewer than `min_samples` clean ones
/// (a burst took the rest) are flagged whatever eps is; they are counted
/// apart ("forced") and not held to this model.
struct Model {
    /// Expected number of clean samples flagged, forced ones excluded.
    clean_flagged: f64,
    /// Expected fraction of spikes missed.
    missed: f64,
}

/// Gaussian (unit sigma, 2-D) mass of the disc of radius `e` centred `r`
/// away from the mean, restricted to within `inside` of the mean, by the
/// midpoint rule in polar coordinates about the disc's centre.
fn disc_mass(r: f64, e: f64, inside: f64) -> f64 {
    let (nr, nt) = (40, 48);
    let (dr, dt) = (e / nr as f64, std::f64::consts::TAU / nt as f64);
    let mut m = 0.0;
    for i in 0..nr {
        let rho = (i as f64 + 0.5) * dr;
        for j in 0..nt {
            let th = (j as f64 + 0.5) * dt;
            let q = r * r + rho * rho + 2.0 * r * rho * th.cos();
            if q < inside * inside {
                m += (-0.5 * q).exp() * rho * dr * dt;
            }
        }
    }
    m / std::f64::consts::TAU
}

/// P(Bin(n, p) <= k).
fn binomial_cdf(n: usize, p: f64, k: usize) -> f64 {
    if k >= n {
        return 1.0;
    }
    let p = p.clamp(0.0, 1.0 - 1e-12);
    let mut term = (1.0 - p).powi(n as i32);
    let mut sum = 0.0;
    for i in 0..=k.min(n) {
        sum += term;
        term *= (n - i) as f64 / (i + 1) as f64 * p / (1.0 - p);
    }
    sum.min(1.0)
}

/// Core radius (units of sigma) of a station of `m` clean samples.
fn core_radius(m: usize, ms: usize, e: f64) -> f64 {
    let count = |r: f64| 1.0 + (m as f64 - 1.0) * disc_mass(r, e, f64::INFINITY);
    if count(0.0) < ms as f64 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, 12.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if count(mid) >= ms as f64 {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

/// Expected flagged fraction of a station of `m >= ms` clean samples.
fn station_flagged(m: usize, ms: usize, e: f64) -> f64 {
    let rc = core_radius(m, ms, e);
    let (steps, rmax) = (120, 10.0);
    let dr = rmax / steps as f64;
    let mut f = 0.0;
    for i in 0..steps {
        let r = (i as f64 + 0.5) * dr;
        let not_core = binomial_cdf(m - 1, disc_mass(r, e, f64::INFINITY), ms - 2);
        let no_core_near = (1.0 - disc_mass(r, e, rc)).powi(m as i32 - 1);
        f += r * (-0.5 * r * r).exp() * not_core * no_core_near * dr;
    }
    f
}

impl Model {
    fn new(sc: &Scenario, bad: &[bool], n: usize, ms: usize, eps: f64) -> Self {
        let e = eps / sc.sigma;
        let mut by_m = std::collections::BTreeMap::new();
        for st in bad.chunks(n) {
            let m = st.iter().filter(|&&b| !b).count();
            if m >= ms {
                *by_m.entry(m).or_insert(0usize) += 1;
            }
        }
        let clean_flagged = by_m
            .iter()
            .map(|(&m, &k)| (k * m) as f64 * station_flagged(m, ms, e))
            .sum();
        let m_typ = (n as f64 * (1.0 - sc.spikes - sc.bursts)).round() as usize;
        // Core samples exist only out to about the outermost clean sample,
        // sqrt(2 ln m) sigma (the radius a fraction 1/m of them exceeds).
        let m_typ = m_typ.max(2);
        let reach = core_radius(m_typ, ms, e).min((2.0 * (m_typ as f64).ln()).sqrt());
        let a = (reach + e) * sc.sigma;
        let stations = 72usize;
        let mut missed = 0.0;
        for j in 1..=stations / 2 {
            let d = 2.0 * sc.radius * (std::f64::consts::PI * j as f64 / stations as f64).sin();
            if (200.0..=3000.0).contains(&d) {
                let sides = if 2 * j == stations { 1.0 } else { 2.0 };
                missed += sides * a * a / (2.0 * 2800.0 * d);
            }
        }
        Self {
            clean_flagged,
            missed,
        }
    }
}

/// Upper 4-sigma count for a Poisson/binomial count of mean `lambda`, plus
/// one event for the discreteness of small counts.
fn count_upper(lambda: f64) -> f64 {
    lambda + 4.0 * lambda.sqrt() + 1.0
}

/// Pooled and worst-configuration figures of one rule on one scenario.
#[derive(Default, Clone, Copy)]
struct Tally {
    tp: f64,
    nb: f64,
    fp: f64,
    nc: f64,
    worst_recall: f64,
    worst_fp: f64,
    eps_ratio_min: f64,
    eps_ratio_max: f64,
    /// Clean samples flagged by force (their station keeps fewer than
    /// `min_samples` clean ones), summed.
    forced: f64,
    /// Sum of eps over the data sets of one configuration.
    eps_sum: f64,
    runs: f64,
    /// Model's expected clean samples flagged (forced excluded) and spikes
    /// missed, summed over one configuration's data sets.
    model_fp: f64,
    model_miss: f64,
}

impl Tally {
    fn new() -> Self {
        Self {
            worst_recall: 1.0,
            eps_ratio_min: f64::INFINITY,
            ..Self::default()
        }
    }
    fn recall(&self) -> f64 {
        if self.nb > 0.0 {
            self.tp / self.nb
        } else {
            f64::NAN
        }
    }
    fn fp(&self) -> f64 {
        self.fp / self.nc
    }
}

/// The evaluation behind the choice of `4 × median` (the table in the
/// crate README), as a test of the conclusions drawn from it. In every
/// configuration (N, min_samples) the default rule's flagged clean samples
/// beyond those a burst forces out, and its missed spikes, are held to a 4σ
/// count of what the Gaussian/outlier model (`Model`) expects at the eps the
/// rule picked; at those eps the model must expect the acceptance criteria
/// (≥ 95 % of spikes caught, ≤ 0.5 % of keepable clean samples flagged; the
/// recall one at R = 20 000 nT only). Scaling DBSCAN's eps by 0.75 (more
/// clean flagged) or by 2 (spikes merged into clusters) fails these checks.
/// The full-curve knee collapses with one 10⁶ nT glitch; the knee rules flag
/// more than 0.5 % of clean data when there are no outliers.
///
/// By default a reduced grid (N ∈ {20, 50}, one seed; a few seconds in a
/// debug build). `MAGFIX_EPS_EVAL=full` runs the README's grid (N ∈ {20, 50,
/// 100}, 3 seeds) and prints the table:
/// `MAGFIX_EPS_EVAL=full cargo test --release -p magfix-cluster --test auto_eps eps_rule_evaluation -- --nocapture`.
#[test]
fn eps_rule_evaluation_supports_the_default() {
    let full = std::env::var("MAGFIX_EPS_EVAL").is_ok_and(|v| v == "full");
    let (ns, seeds): (&[usize], u64) = if full {
        (&[20, 50, 100], 3)
    } else {
        (&[20, 50], 1)
    };
    let rules = rules();
    let idx = |name: &str| rules.iter().position(|r| r.0 == name).unwrap();
    println!("cell = pooled recall% / pooled clean-FP% (worst-config recall% / worst-config FP%)");
    for sc in scenarios() {
        println!(
            "\n== {} (radius {}, sigma {})",
            sc.name, sc.radius, sc.sigma
        );
        let mut tally = vec![Tally::new(); rules.len()];
        for &n in ns {
            for ms in [default_min_samples(Some(n), 2), 10, 5] {
                let mut cfg = vec![Tally::new(); rules.len()];
                for seed in 0..seeds {
                    let mut s = common::rotation_test(
                        100 + seed,
                        72,
                        n,
                        sc.radius,
                        sc.sigma,
                        sc.spikes,
                        sc.bursts,
                    );
                    if sc.extreme {
                        s.points[7][0] += 1e6;
                        s.bad[7] = true;
                    }
                    // One curve per data set, shared by every rule.
                    let curve = k_distances(&s.points, ms).unwrap();
                    let med = median(&curve);
                    let nbad = s.bad.iter().filter(|&&b| b).count() as f64;
                    let nclean = s.points.len() as f64 - nbad;
                    let forced: usize = s
                        .bad
                        .chunks(n)
                        .map(|st| st.iter().filter(|&&b| !b).count())
                        .filter(|&c| c < ms)
                        .sum();
                    for (k, (name, rule)) in rules.iter().enumerate() {
                        let eps = if *name == "library" {
                            auto_eps(&s.points, ms).unwrap().eps
                        } else {
                            rule(&curve)
                        };
                        let t = &mut tally[k];
                        t.eps_ratio_min = t.eps_ratio_min.min(eps / med);
                        t.eps_ratio_max = t.eps_ratio_max.max(eps / med);
                        let (r, f, _) = score(&s.points, &s.bad, eps, ms);
                        let c = &mut cfg[k];
                        c.forced += forced as f64;
                        c.eps_sum += eps;
                        c.runs += 1.0;
                        if *name == "library" {
                            let model = Model::new(&sc, &s.bad, n, ms, eps);
                            c.model_fp += model.clean_flagged;
                            c.model_miss += model.missed * nbad;
                        }
                        c.tp += r * nbad;
                        c.nb += nbad;
                        c.fp += f * nclean;
                        c.nc += nclean;
                    }
                }
                let c = &cfg[idx("library")];
                // Held to the model: flagged clean samples beyond the forced
                // ones, and missed spikes, each within a 4-sigma count of
                // what the model expects at the rule's eps.
                let excess = c.fp - c.forced;
                let missed = c.nb - c.tp;
                println!(
                    "  N={n} ms={ms}: eps/sigma {:.2}; clean flagged beyond forced {excess:.0} (model {:.2}, max {:.1}); spikes missed {missed:.0} of {:.0} (model {:.2}, max {:.1})",
                    c.eps_sum / c.runs / sc.sigma,
                    c.model_fp,
                    count_upper(c.model_fp),
                    c.nb,
                    c.model_miss,
                    count_upper(c.model_miss),
                );
                assert!(
                    excess <= count_upper(c.model_fp) + 1e-9,
                    "{} N={n} ms={ms}: {excess} clean flagged beyond forced, model {}",
                    sc.name,
                    c.model_fp
                );
                assert!(
                    missed <= count_upper(c.model_miss) + 1e-9,
                    "{} N={n} ms={ms}: {missed} spikes missed, model {}",
                    sc.name,
                    c.model_miss
                );
                for (t, c) in tally.iter_mut().zip(&cfg) {
                    if c.nb > 0.0 {
                        t.worst_recall = t.worst_recall.min(c.tp / c.nb);
                    }
                    t.worst_fp = t.worst_fp.max(c.fp / c.nc);
                    t.forced += c.forced;
                    t.model_fp += c.model_fp;
                    t.model_miss += c.model_miss;
                    t.tp += c.tp;
                    t.nb += c.nb;
                    t.fp += c.fp;
                    t.nc += c.nc;
                }
            }
        }
        for ((name, _), t) in rules.iter().zip(&tally) {
            println!(
                "{:<12} {:>7.2} / {:>6.3}   ({:>6.2} / {:>6.3})   eps/median {:.1}..{:.1}",
                name,
                100.0 * t.recall(),
                100.0 * t.fp(),
                100.0 * t.worst_recall,
                100.0 * t.worst_fp,
                t.eps_ratio_min,
                t.eps_ratio_max
            );
        }
        let lib = tally[idx("library")];
        // The library's rule is 4 × median (its median averages the two
        // middle values, this file's takes the upper one: ratios within 1 %,
        // so the two columns may differ by a sample at a cluster's edge).
        assert!(
            (lib.eps_ratio_min - 4.0).abs() < 0.04 && (lib.eps_ratio_max - 4.0).abs() < 0.04,
            "{}: eps {}..{} × median",
            sc.name,
            lib.eps_ratio_min,
            lib.eps_ratio_max
        );
        // (No pooled count check: the configurations of one N share their
        // data sets, so one rare spike landing in a neighbouring cloud counts
        // once per min_samples and the pooled counts are not binomial.)
        // The rule's choice: at the eps it picks, the model expects the
        // acceptance criteria (>= 95 % of spikes caught, <= 0.5 % of the
        // clean samples a station can keep flagged) on every scenario; at
        // R = 5000 nT the stations are 436 nT apart and the model expects
        // spikes landing on them to be missed at any usable eps, so recall
        // is held to the model alone there.
        assert!(
            lib.model_fp <= 0.005 * (lib.nc - lib.forced),
            "{}: model clean flagged {}",
            sc.name,
            lib.model_fp
        );
        if sc.radius == 20000.0 && lib.nb > 0.0 {
            assert!(
                lib.model_miss <= 0.05 * lib.nb,
                "{}: model missed {} of {}",
                sc.name,
                lib.model_miss,
                lib.nb
            );
        }
        // Why not the others.
        if sc.extreme {
            let knee = tally[idx("knee")];
            assert!(
                knee.recall() < 0.05,
                "full-curve knee with a glitch: recall {}",
                knee.recall()
            );
            assert!(
                knee.eps_ratio_min > 20.0,
                "knee eps {} × median",
                knee.eps_ratio_min
            );
        }
        if sc.spikes + sc.bursts == 0.0 {
            for name in ["knee", "knee(log)", "knee<=10med", "knee<=20med"] {
                let t = tally[idx(name)];
                assert!(
                    t.worst_fp > 0.005,
                    "{name} on clean data: worst clean flagged {}",
                    t.worst_fp
                );
            }
        }
    }
    // Well-like data: a usable eps (a few station spacings), one cluster,
    // no clean sample flagged.
    let s = common::well_arc(5, 300, 0.02);
    let ms = default_min_samples(None, 2);
    let a = auto_eps(&s.points, ms).unwrap();
    let (_, f, cl) = score(&s.points, &s.bad, a.eps, ms);
    println!(
        "\nwell-like data: eps {:.1} nT, clean flagged {:.2} %, clusters {cl}",
        a.eps,
        100.0 * f
    );
    assert!((2000.0..10000.0).contains(&a.eps), "eps {}", a.eps);
    assert_eq!((f, cl), (0.0, 1));
}

/// `auto_eps` and DBSCAN over independent seeds of one configuration,
/// pooled, with the Gaussian/outlier model's expectations ([`Model`]) at
/// the eps the rule picked. `eps_factor` scales the eps DBSCAN runs with
/// (1 for the real checks; the mutation tests scale it, the model staying
/// at the rule's eps).
#[derive(Debug, Default)]
struct Pooled {
    /// Spikes, and spikes caught.
    nb: usize,
    tp: usize,
    /// Clean samples, flagged ones, and those a burst forces out (their
    /// station keeps fewer than `min_samples` clean ones).
    nc: usize,
    fp: usize,
    forced: usize,
    /// The model's expected clean samples flagged (forced excluded) and
    /// spikes missed, summed over the seeds.
    model_fp: f64,
    model_miss: f64,
}

fn pooled(
    seeds: std::ops::Range<u64>,
    n: usize,
    ms: usize,
    (radius, spikes, bursts): (f64, f64, f64),
    eps_factor: f64,
) -> Pooled {
    let sc = Scenario {
        name: "pooled",
        radius,
        sigma: 20.0,
        spikes,
        bursts,
        extreme: false,
    };
    let mut p = Pooled::default();
    for seed in seeds {
        let s = common::rotation_test(seed, 72, n, radius, sc.sigma, spikes, bursts);
        let a = auto_eps(&s.points, ms).unwrap();
        let c = Dbscan::new(eps_factor * a.eps, ms)
            .unwrap()
            .fit(&s.points)
            .unwrap();
        let nbad = s.bad.iter().filter(|&&b| b).count();
        for i in 0..s.points.len() {
            let noise = c.labels[i] == -1;
            if s.bad[i] {
                p.tp += noise as usize;
            } else {
                p.fp += noise as usize;
            }
        }
        p.nb += nbad;
        p.nc += s.points.len() - nbad;
        p.forced += s
            .bad
            .chunks(n)
            .map(|st| st.iter().filter(|&&b| !b).count())
            .filter(|&c| c < ms)
            .sum::<usize>();
        let model = Model::new(&sc, &s.bad, n, ms, a.eps);
        p.model_fp += model.clean_flagged;
        p.model_miss += model.missed * nbad as f64;
    }
    p
}

/// The default rule against the model and the task's acceptance criteria
/// (≥ 95 % of spikes caught, ≤ 0.5 % of clean samples flagged), pooled over
/// seeds. The seeds are independent data sets, so the pooled counts are
/// sums of independent (Poisson-)binomial counts and [`count_upper`] (the
/// model's expectation + 4√λ + 1) bounds them as it does one configuration
/// of the evaluation; the acceptance criteria are what the model expects at
/// the rule's eps, which it must, and are then met with the measured counts
/// within the model's: flagged clean samples beyond the forced ones, and
/// missed spikes, each within `count_upper` of the model's expectation. The
/// fixed 95 % / 0.5 % held on the measured counts, as before, is a limit
/// the counts sit far inside (measured ≥ 99.3 % / 0 % over 100 seeds), which
/// DBSCAN at 0.4× or 1.5× the rule's eps still passed
/// ([`pooled_checks_fail_at_a_wrong_eps`]).
fn assert_pooled(p: &Pooled, what: &str) {
    let excess = (p.fp - p.forced) as f64;
    let missed = (p.nb - p.tp) as f64;
    eprintln!(
        "{what}: {} spikes, {missed} missed (model {:.2}, max {:.1}); {} clean, {} flagged, \
         {} forced, {excess} beyond (model {:.2}, max {:.1})",
        p.nb,
        p.model_miss,
        count_upper(p.model_miss),
        p.nc,
        p.fp,
        p.forced,
        p.model_fp,
        count_upper(p.model_fp)
    );
    // The model expects the acceptance criteria at the rule's eps.
    assert!(
        p.model_fp <= 0.005 * (p.nc - p.forced) as f64,
        "{what}: model flags {} clean of {}",
        p.model_fp,
        p.nc - p.forced
    );
    assert!(
        p.model_miss <= 0.05 * p.nb as f64,
        "{what}: model misses {} of {} spikes",
        p.model_miss,
        p.nb
    );
    // And the data are what the model expects.
    assert!(
        excess <= count_upper(p.model_fp),
        "{what}: {excess} clean flagged beyond the forced, model {:.2}",
        p.model_fp
    );
    assert!(
        missed <= count_upper(p.model_miss),
        "{what}: {missed} spikes missed, model {:.2}",
        p.model_miss
    );
}

/// The rotation tests of the acceptance criteria: N = 50 at the default
/// min_samples with 2 % spikes and 1 % bursts, N = 20 at min_samples 10
/// with 3 % spikes, 4 seeds each ([`assert_pooled`]).
fn rotation_criteria(seeds: u64, eps_factor: f64) -> [Pooled; 2] {
    let ms = default_min_samples(Some(50), 2);
    [
        pooled(200..200 + seeds, 50, ms, (20000.0, 0.02, 0.01), eps_factor),
        pooled(210..210 + seeds, 20, 10, (20000.0, 0.03, 0.0), eps_factor),
    ]
}

#[test]
fn default_rule_meets_criteria_on_rotation_tests() {
    let [a, b] = rotation_criteria(4, 1.0);
    assert_pooled(&a, "N=50");
    assert_pooled(&b, "N=20");
}

/// Clean data: nothing to catch, and almost nothing may be flagged — what
/// the model expects at the rule's eps, within [`count_upper`] (the README's
/// evaluation measured 0.032 % pooled).
#[test]
fn default_rule_on_clean_data_flags_almost_nothing() {
    let ms = default_min_samples(Some(50), 2);
    assert_pooled(&pooled(220..224, 50, ms, (20000.0, 0.0, 0.0), 1.0), "clean");
}

/// The checks above fail when DBSCAN's eps is 0.4× the rule's (clean
/// samples flagged: 3 of 14 400 on clean data against at most 1;
/// the 0.5 % limit passed this: 0.02 %) or 1.5× (13 spikes missed at N = 50
/// against at most 10.9; the 95 % limit passed this: 97 %), the model kept
/// at the rule's eps. Down to 0.5× nothing more is flagged at the default
/// min_samples: there the clean side is insensitive to eps, as the model
/// says.
#[test]
fn pooled_checks_fail_at_a_wrong_eps() {
    let fails = |p: Pooled| std::panic::catch_unwind(|| assert_pooled(&p, "mutant")).is_err();
    let ms = default_min_samples(Some(50), 2);
    let clean = pooled(220..224, 50, ms, (20000.0, 0.0, 0.0), 0.4);
    assert!(fails(clean), "eps × 0.4 passes the clean check");
    let [a, _] = rotation_criteria(4, 1.5);
    assert!(fails(a), "eps × 1.5 passes the N = 50 check");
}

/// 100 seeds of each configuration: the measured counts within the model's
/// (run with `-- --ignored --nocapture` to see them). Measured: N = 50,
/// 66 of 10 777 spikes missed (model 75.1, at most 110.8), no clean sample
/// of 349 223 flagged (model 0.00); N = 20, 31 of 4 300 missed (model 26.4,
/// at most 48.0), none of 139 700 flagged; clean data, none of 360 000.
#[test]
#[ignore = "100 seeds per configuration"]
fn pooled_criteria_sweep() {
    let [a, b] = rotation_criteria(100, 1.0);
    assert_pooled(&a, "N=50");
    assert_pooled(&b, "N=20");
    let ms = default_min_samples(Some(50), 2);
    assert_pooled(
        &pooled(2200..2300, 50, ms, (20000.0, 0.0, 0.0), 1.0),
        "clean",
    );
}

/// One saturated reading 10^6 nT away must not change eps (the median does not
/// move) — the full-curve knee fails exactly here.
#[test]
fn default_rule_ignores_an_extreme_glitch() {
    let s = common::rotation_test(230, 72, 30, 20000.0, 20.0, 0.02, 0.0);
    let a = auto_eps(&s.points, 15).unwrap();
    let mut p = s.points.clone();
    p[3][0] += 1e6;
    let b = auto_eps(&p, 15).unwrap();
    // Moving one point changes at most a handful of k-distances by the
    // sample spacing; the median moves by far less than 5%.
    assert!(
        (b.eps / a.eps - 1.0).abs() < 0.05,
        "eps {} -> {}",
        a.eps,
        b.eps
    );
    // The knee diagnostic is searched below 20 x median, so it stays put too.
    assert!(b.knee_value <= 20.0 * b.median);
}

/// Well-like data: one sample per station. The rule must return a usable eps
/// that keeps the survey together (no mass flagging) rather than an error or
/// an absurd value.
#[test]
fn default_rule_is_sane_on_well_data() {
    let s = common::well_arc(9, 300, 0.02);
    let ms = default_min_samples(None, 2);
    let a = auto_eps(&s.points, ms).unwrap();
    assert!(a.eps.is_finite() && a.eps > 0.0);
    // Stations are ~1000-2000 nT apart on a 15 000-25 000 nT arc: eps must be
    // of that order, far below the arc's extent.
    assert!(a.eps > 100.0 && a.eps < 20000.0, "eps {}", a.eps);
    let c = Dbscan::new(a.eps, ms).unwrap().fit(&s.points).unwrap();
    assert!(
        c.n_noise() * 20 <= s.points.len(),
        "{} of {} flagged",
        c.n_noise(),
        s.points.len()
    );
}

#[test]
fn diagnostics_are_consistent() {
    let s = common::rotation_test(240, 72, 20, 20000.0, 20.0, 0.02, 0.0);
    let a = auto_eps(&s.points, 10).unwrap();
    let curve = k_distances(&s.points, 10).unwrap();
    // n = 1440 is even: the median is the mean of the two middle values.
    let m = curve.len() / 2;
    assert_eq!(a.median, 0.5 * (curve[m - 1] + curve[m]));
    assert_eq!(a.knee_value, curve[a.knee_index]);
    assert!(a.curve.len() <= magfix_cluster::AUTO_EPS_CURVE_POINTS);
    assert_eq!(a.curve.first().map(|c| c.0), Some(0));
    assert_eq!(a.curve.last().map(|c| c.0), Some(curve.len() - 1));
    assert!(a.curve.iter().any(|&(i, _)| i == a.knee_index));
    assert!(
        a.curve
            .windows(2)
            .all(|w| w[0].0 < w[1].0 && w[0].1 <= w[1].1)
    );
    assert!(a.curve.iter().all(|&(i, v)| curve[i] == v));
    assert_eq!(a.eps, 4.0 * a.median);
    assert!(!a.degenerate);

    // All points duplicated k times: every k-distance is 0.
    let dup: Vec<[f64; 2]> = (0..30).map(|i| [(i / 10) as f64 * 100.0, 0.0]).collect();
    let d = auto_eps(&dup, 10).unwrap();
    assert!(d.degenerate);
    assert_eq!(d.eps, magfix_cluster::EPS_MIN);
    let c = Dbscan::new(d.eps, 10).unwrap().fit(&dup).unwrap();
    assert_eq!(c.n_clusters, 3);
}
