//! Evaluation of eps rules on synthetic rotation tests and well-like data.
//!
//! `evaluate_rules` (ignored; run with `--ignored --nocapture`, release
//! recommended) prints the comparison table used to choose the rule; the other
//! tests hold the chosen rule to the acceptance criteria.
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

fn eps_for(name: &str, rule: fn(&[f64]) -> f64, pts: &[[f64; 2]], ms: usize) -> f64 {
    if name == "library" {
        auto_eps(pts, ms).unwrap().eps
    } else {
        rule(&k_distances(pts, ms).unwrap())
    }
}

#[test]
#[ignore]
fn evaluate_rules() {
    println!(
        "rotation tests, 72 stations; configs N in {{20,50,100}} x min_samples in {{ceil(N/2), 10, 5}}; 3 seeds each"
    );
    println!("cell = pooled recall% / pooled clean-FP% (worst-config recall% / worst-config FP%)");
    for sc in scenarios() {
        println!(
            "\n== {} (radius {}, sigma {})",
            sc.name, sc.radius, sc.sigma
        );
        for (name, rule) in rules() {
            let (mut tp, mut nb, mut fp, mut nc) = (0.0, 0.0, 0.0, 0.0);
            let (mut worst_r, mut worst_f) = (1.0f64, 0.0f64);
            let mut eps_ratio: Vec<f64> = Vec::new();
            for n in [20usize, 50, 100] {
                for ms in [default_min_samples(Some(n), 2), 10, 5] {
                    let (mut ctp, mut cnb, mut cfp, mut cnc) = (0.0, 0.0, 0.0, 0.0);
                    for seed in 0..3 {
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
                        let eps = eps_for(name, rule, &s.points, ms);
                        let med = median(&k_distances(&s.points, ms).unwrap());
                        eps_ratio.push(eps / med);
                        let nbad = s.bad.iter().filter(|&&b| b).count() as f64;
                        let (r, f, _) = score(&s.points, &s.bad, eps, ms);
                        let nclean = s.points.len() as f64 - nbad;
                        ctp += r * nbad;
                        cnb += nbad;
                        cfp += f * nclean;
                        cnc += nclean;
                    }
                    if cnb > 0.0 {
                        worst_r = worst_r.min(ctp / cnb);
                    }
                    worst_f = worst_f.max(cfp / cnc);
                    tp += ctp;
                    nb += cnb;
                    fp += cfp;
                    nc += cnc;
                }
            }
            eps_ratio.sort_by(f64::total_cmp);
            println!(
                "{:<12} {:>7.2} / {:>6.3}   ({:>6.2} / {:>6.3})   eps/median {:.1}..{:.1}",
                name,
                if nb > 0.0 { 100.0 * tp / nb } else { f64::NAN },
                100.0 * fp / nc,
                100.0 * worst_r,
                100.0 * worst_f,
                eps_ratio[0],
                eps_ratio[eps_ratio.len() - 1]
            );
        }
    }
    println!(
        "\nwell-like data: 300 stations, one sample each, 120 deg toolface arc, 2% spikes, min_samples 4"
    );
    for (name, rule) in rules() {
        let s = common::well_arc(5, 300, 0.02);
        let ms = default_min_samples(None, 2);
        let eps = eps_for(name, rule, &s.points, ms);
        let (r, f, cl) = score(&s.points, &s.bad, eps, ms);
        println!(
            "{:<12} eps {:>9.1}  recall {:>6.1}%  clean flagged {:>6.2}%  clusters {}",
            name,
            eps,
            100.0 * r,
            100.0 * f,
            cl
        );
    }
}

/// Pooled (recall, clean false-positive rate) of `auto_eps` over seeds.
fn pooled(
    seeds: std::ops::Range<u64>,
    n: usize,
    ms: usize,
    radius: f64,
    spikes: f64,
    bursts: f64,
) -> (f64, f64) {
    let (mut tp, mut nb, mut fp, mut nc) = (0usize, 0usize, 0usize, 0usize);
    for seed in seeds {
        let s = common::rotation_test(seed, 72, n, radius, 20.0, spikes, bursts);
        let a = auto_eps(&s.points, ms).unwrap();
        let c = Dbscan::new(a.eps, ms).unwrap().fit(&s.points).unwrap();
        for i in 0..s.points.len() {
            let noise = c.labels[i] == -1;
            if s.bad[i] {
                nb += 1;
                tp += noise as usize;
            } else {
                nc += 1;
                fp += noise as usize;
            }
        }
    }
    (tp as f64 / nb.max(1) as f64, fp as f64 / nc.max(1) as f64)
}

/// Acceptance criteria of the task: >= 95% of spikes caught, <= 0.5% of clean
/// samples flagged. The evaluation (README) measured 99.85% / 0.045% pooled
/// for this family, so the thresholds leave a wide margin for the handful of
/// seeds used here (about 100 spikes per seed: one missed spike is 1%).
#[test]
fn default_rule_meets_criteria_on_rotation_tests() {
    let ms = default_min_samples(Some(50), 2);
    let (recall, fpr) = pooled(200..202, 50, ms, 20000.0, 0.02, 0.01);
    assert!(
        recall >= 0.95 && fpr <= 0.005,
        "N=50: recall {recall}, clean FP {fpr}"
    );
    let (recall, fpr) = pooled(210..212, 20, 10, 20000.0, 0.03, 0.0);
    assert!(
        recall >= 0.95 && fpr <= 0.005,
        "N=20: recall {recall}, clean FP {fpr}"
    );
}

/// Clean data: nothing to catch, and almost nothing may be flagged (measured
/// 0.034% pooled, 0.14% worst configuration).
#[test]
fn default_rule_on_clean_data_flags_almost_nothing() {
    let (_, fpr) = pooled(220..222, 50, 25, 20000.0, 0.0, 0.0);
    assert!(fpr <= 0.005, "clean FP {fpr}");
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
