//! Issue 15 §3(3): with shared interference (`--shared-interference`), a
//! group disturbed by a field fixed in the earth frame — the paper's casing
//! on a stand next to one bearing — is flagged, left out of the shared fit
//! when the other groups agree without it, and its σ widened.

use crate::util::{Score, angle_diff, group};
use magfix::core::{Reference, SurveyRecord};
use magfix::simulate::{
    EarthField, EarthFrame, ErrorSpec, HardIronSpec, RotationSpec, TruthRow, simulate_rotation,
};
use magfix::{CorrectOptions, GroupOutcome, Method, Warning, correct_group, correct_groups};

type Groups = Vec<(String, Vec<SurveyRecord>, Vec<TruthRow>)>;

fn groups_of(spec: &RotationSpec, seed: u64) -> Groups {
    let sim = simulate_rotation(spec, seed).unwrap();
    (0..sim.groups.len())
        .map(|g| {
            let (r, t) = group(&sim, g);
            (sim.groups[g].clone(), r, t)
        })
        .collect()
}

/// Mean signed azimuth error against the true bearing over the group's
/// unflagged rows, degrees.
fn mean_error(out: &GroupOutcome, truth: &[TruthRow]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (row, t) in out.rows.iter().zip(truth) {
        if let (false, Some(a)) = (row.noise, row.azi_deg) {
            s += angle_diff(a, t.attitude.azi_deg);
            n += 1;
        }
    }
    s / n as f64
}

fn shared(gs: &Groups, reference: Reference) -> Vec<GroupOutcome> {
    let input: Vec<(&str, &[SurveyRecord])> = gs
        .iter()
        .map(|(n, r, _)| (n.as_str(), r.as_slice()))
        .collect();
    let opts = CorrectOptions {
        reference: Some(reference),
        shared_interference: true,
        ..CorrectOptions::default()
    };
    correct_groups(&input, &opts).unwrap()
}

fn paper_error(name: &str, recs: &[SurveyRecord], truth: &[TruthRow], r: Reference) -> f64 {
    let opts = CorrectOptions {
        method: Method::Paper,
        reference: Some(r),
        ..CorrectOptions::default()
    };
    mean_error(&correct_group(name, recs, &opts).unwrap(), truth)
}

fn external(o: &GroupOutcome) -> Option<(bool, f64, f64)> {
    o.summary.warnings.iter().find_map(|w| match w {
        Warning::ExternalDisturbance {
            excluded,
            misfit_nt,
            sigma_deg,
            ..
        } => Some((*excluded, *misfit_nt, *sigma_deg)),
        _ => None,
    })
}

/// The shared-iron bench (the paper's eight bearings and the two on the
/// singular curve, one tool's iron) with one more group rotated next to a
/// casing. Before issue 15 §3(3) the casing group's data pulled the shared
/// fit: every clean bearing erred 0.13–0.39° (σ 0.007°), the casing group
/// −1.12° with σ 0.008° (145σ), nothing named it, and every group was
/// reported disagreeing (measured, seeds 5 and 6: casing 1 500 nT along the
/// bearing at 150°; seeds 7 and 8, a (400, 300, 300) nT NED field at 240°:
/// clean bearings to 0.11°, the casing group −0.44° with σ 0.003°).
#[test]
fn a_casing_next_to_one_bearing_is_flagged_and_left_out() {
    let bench = RotationSpec::shared_iron_bench();
    for (seed, azi, field) in [
        (
            5u64,
            150.0,
            EarthField {
                nt: [1500.0, 0.0, 0.0],
                frame: EarthFrame::Bearing,
            },
        ),
        (
            7,
            240.0,
            EarthField {
                nt: [400.0, 300.0, 300.0],
                frame: EarthFrame::Ned,
            },
        ),
    ] {
        let mut gs = groups_of(&bench, seed);
        let mut one = bench.clone();
        one.azimuths_deg = vec![azi];
        one.earth_field = Some(field);
        let mut d = groups_of(&one, seed + 1);
        d[0].0 = format!("casing{azi}");
        gs.extend(d);
        let out = shared(&gs, bench.reference);
        let last = gs.len() - 1;
        for (k, (name, recs, truth)) in gs.iter().enumerate() {
            let o = &out[k];
            let s = o.summary.shared_interference.as_ref().unwrap();
            let e = mean_error(o, truth);
            let sa = o.summary.azimuth_sigma_deg.unwrap();
            let mut score = Score::default();
            score.add(o, truth);
            eprintln!(
                "seed {seed} {name}: error {e:+.4}° σ {sa:.4}° ({:.3}× floor), paper {:+.4}°, {:?}",
                score.ratio(),
                paper_error(name, recs, truth, bench.reference),
                external(o)
            );
            assert_eq!(
                s.agreement.excluded,
                [gs[last].0.clone()],
                "{:?}",
                s.agreement
            );
            assert!(s.agreement.agree, "{:?}", s.agreement);
            let noted = o.rows.iter().filter(|r| r.qc.notes.external_disturbance);
            if k == last {
                // Named, left out, its σ covering its error.
                assert!(s.excluded && s.disagrees);
                let (excluded, misfit, share) = external(o).expect("flagged");
                assert!(excluded && misfit > 100.0, "{misfit}");
                assert!(share > 0.0 && share <= sa);
                assert!(e.abs() <= 3.0 * sa, "{name}: {e:+.4}° > 3σ ({sa:.4}°)");
                assert!(sa <= 20.0 * e.abs(), "{name}: σ {sa}° for {e}°");
                assert_eq!(noted.count(), o.rows.len());
                assert!(
                    o.rows
                        .iter()
                        .all(|r| r.qc.to_string().contains("external_disturbance"))
                );
            } else {
                // The other bearings are corrected as if it were not there:
                // at the noise floor, the two singular ones included.
                assert!(!s.excluded && external(o).is_none(), "{name}");
                assert_eq!(noted.count(), 0);
                assert!(score.ratio() <= 1.05, "{name}: {:.3}×", score.ratio());
            }
        }
    }
}

/// The issue's case: a casing of 1 500 nT along each group's bearing,
/// inclination 70°, four bearings, no tool iron (F 50 050 nT, dip 45.2°),
/// and the southern hemisphere. Every group carries a field the shared
/// model cannot explain and no two agree without it: all are flagged and
/// their σ covers the error. Before: errors 0.18–0.37° with σ
/// 0.008–0.010° (20–40σ), no group flagged. The errors are compared with
/// the paper method's in RMS over an ensemble of casings
/// (`shared_errors_are_no_larger_than_the_papers_in_rms_per_bearing`), not
/// here: on one draw the paper's ΔBz can cancel part of the unseen east
/// component (here 0.32° shared against 0.18° paper at 210°).
#[test]
fn the_issue_case_every_bearing_disturbed() {
    for (seed, dip, azimuths) in [
        (41u64, 45.2, vec![30.0, 120.0, 210.0, 330.0]),
        (42, -45.2, vec![60.0, 150.0, 240.0, 330.0]),
    ] {
        let reference = Reference::new(50_050.0, dip).unwrap();
        let spec = RotationSpec {
            reference,
            inc_deg: 70.0,
            azimuths_deg: azimuths,
            errors: ErrorSpec {
                hard_iron: HardIronSpec::Fixed([0.0; 3]),
                soft_iron_scale: [1.0, 1.0],
                soft_iron_cross: 0.0,
                spike_fraction: 0.0,
                bursts: 0,
                ..ErrorSpec::default()
            },
            earth_field: Some(EarthField {
                nt: [1500.0, 0.0, 0.0],
                frame: EarthFrame::Bearing,
            }),
            ..RotationSpec::default()
        };
        let gs = groups_of(&spec, seed);
        let out = shared(&gs, reference);
        for (k, (name, recs, truth)) in gs.iter().enumerate() {
            let o = &out[k];
            let e = mean_error(o, truth);
            let sa = o.summary.azimuth_sigma_deg.unwrap();
            let p = paper_error(name, recs, truth, reference);
            eprintln!(
                "D {dip} {name}: error {e:+.4}° σ {sa:.4}°, paper {p:+.4}°, {:?} {:?}",
                external(o),
                o.summary
                    .shared_interference
                    .as_ref()
                    .unwrap()
                    .agreement
                    .excluded
            );
            assert!(external(o).is_some(), "{name}: {:?}", o.summary.warnings);
            assert!(o.rows.iter().all(|r| r.qc.notes.external_disturbance));
            assert!(e.abs() <= 3.0 * sa, "{name}: {e:+.4}° > 3σ ({sa:.4}°)");
            // Not wider than the whole field turned into azimuth,
            // |c| / Bh = 2.44°.
            let whole = (1500.0 / reference.bh_nt()).to_degrees();
            assert!(sa <= whole, "{name}: σ {sa}° > {whole}°");
        }
    }
}

/// The casing next to a bearing on the singular curve (68.8°): that group's
/// own fit holds its scale, so the agreement test cannot test it; the test
/// of its mean residual can. Before (with the agreement test alone) it was
/// kept in the fit and pulled it: every other bearing was then flagged as
/// disturbed, and the casing group erred −2.22° with σ 0.07° (32σ), its QC
/// after failing 719 of 720 rows. Now it is the one left out and every other
/// bearing is at the floor. Its σ (0.65°) does not cover its error (2.23°,
/// 3.4σ): the field lies mostly along magnetic east there (1 398 of its
/// 1 500 nT), which the unseen share takes as large as the seen part over √2
/// — the isotropic assumption's limit, stated in the README.
#[test]
fn a_casing_next_to_a_singular_bearing_is_left_out() {
    let bench = RotationSpec::shared_iron_bench();
    let mut gs = groups_of(&bench, 5);
    let mut one = bench.clone();
    one.azimuths_deg = vec![68.8];
    one.earth_field = Some(EarthField {
        nt: [1500.0, 0.0, 0.0],
        frame: EarthFrame::Bearing,
    });
    let mut d = groups_of(&one, 6);
    d[0].0 = "casing68.8".into();
    gs.extend(d);
    let out = shared(&gs, bench.reference);
    let last = gs.len() - 1;
    for (k, (name, _, truth)) in gs.iter().enumerate() {
        let o = &out[k];
        let s = o.summary.shared_interference.as_ref().unwrap();
        let e = mean_error(o, truth);
        let sa = o.summary.azimuth_sigma_deg.unwrap();
        eprintln!("{name}: error {e:+.4}° σ {sa:.4}° {:?}", external(o));
        assert_eq!(s.agreement.excluded, ["casing68.8"], "{:?}", s.agreement);
        assert!(s.agreement.agree);
        if k == last {
            assert!(s.term.is_none() && s.excluded && s.disagrees);
            let t = s.mean_residual_term.expect("tested by its mean residual");
            assert!(t.dof == 2 && t.p_value < 1e-12, "{t:?}");
            let (excluded, misfit, _) = external(o).expect("flagged");
            assert!(excluded && misfit > 100.0);
            assert!(o.rows.iter().all(|r| r.qc.notes.external_disturbance));
            assert!(e.abs() <= 3.0 * sa, "{name}: {e:+.4}° > 3σ ({sa:.4}°)");
        } else {
            let mut score = Score::default();
            score.add(o, truth);
            assert!(
                !s.excluded && !s.disagrees && external(o).is_none(),
                "{name}"
            );
            assert!(score.ratio() <= 1.05, "{name}: {:.3}×", score.ratio());
            if let Some(t) = s.mean_residual_term {
                // The bench's own singular bearings: untested, and their
                // mean residual agrees.
                assert!(t.p_value >= magfix::SHARED_AGREEMENT_ALPHA, "{name}: {t:?}");
            }
        }
    }
}

/// A deterministic generator for the property tests' draws (xorshift64).
pub(crate) struct Draws(pub u64);

impl Draws {
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
    /// An external field of random direction, north/east/down, nT: for even
    /// `k` isotropic Gaussian (900 nT per component), for odd `k` a fixed
    /// magnitude uniform in 500–3000 nT along a uniformly random direction.
    pub fn field(&mut self, k: usize) -> [f64; 3] {
        let v = [self.normal(), self.normal(), self.normal()];
        if k % 2 == 0 {
            v.map(|x| 900.0 * x)
        } else {
            let m = 500.0 + 2500.0 * self.uniform();
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|x| m * x / n)
        }
    }
}

/// The azimuths of the joint fit's singular curve at (I, D),
/// `cos I cos D = sin I cos A sin D`, closed form: `±acos(cot I cot D)`.
fn singular_azimuth(inc_deg: f64, dip_deg: f64) -> f64 {
    let c = inc_deg.to_radians().cos() * dip_deg.to_radians().cos()
        / (inc_deg.to_radians().sin() * dip_deg.to_radians().sin());
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

/// One rotation test of `base`'s tool at `azi`, with an external field
/// `ned` (north, east, down, nT) when given.
fn one_group(
    base: &RotationSpec,
    azi: f64,
    ned: Option<[f64; 3]>,
    seed: u64,
    name: String,
) -> (String, Vec<SurveyRecord>, Vec<TruthRow>) {
    let mut sp = base.clone();
    sp.azimuths_deg = vec![azi];
    sp.earth_field = ned.map(|nt| EarthField {
        nt,
        frame: EarthFrame::Ned,
    });
    let mut g = groups_of(&sp, seed);
    let (_, r, t) = g.remove(0);
    (name, r, t)
}

/// The σ coverage of a casing group left out of the shared fit, over `n`
/// draws from `seed`.
#[derive(Debug, Default)]
struct ExternalCoverage {
    n: usize,
    /// The casing group flagged (`ExternalDisturbance`), and left out.
    flagged: usize,
    excluded: usize,
    /// `|mean error| ≤ 3 azimuth_sigma_deg`.
    covered: usize,
    /// The same with the unseen share at the normal reading (factor 1, the
    /// σ before the Student-t factor): `√(σ² − share²)` ⊕ `share / 3.308`.
    covered_normal: usize,
    /// Clean groups flagged as disturbed.
    clean_flagged: usize,
}

/// The shared-iron bench's tool at six ordinary bearings and one more
/// group next to a casing of random direction at a bearing on, next to or
/// away from the singular curve; inclinations 50–85°, both hemispheres,
/// 3 samples per station.
fn external_coverage(n: usize, seed: u64) -> ExternalCoverage {
    const FACTOR: f64 = 3.308;
    let mut rng = Draws(seed);
    let mut c = ExternalCoverage::default();
    for k in 0..n {
        let inc = [50.0, 60.0, 70.0, 85.0][k % 4];
        let dip = [45.2, -45.2, 60.0, -60.0][(k / 4) % 4];
        let mut bench = RotationSpec::shared_iron_bench();
        bench.inc_deg = inc;
        bench.reference = Reference::new(50_050.0, dip).unwrap();
        bench.samples_per_station = 3;
        let s0 = seed.wrapping_mul(7919) + 1000 * k as u64;
        let mut gs: Groups = [30.0, 120.0, 150.0, 210.0, 240.0, 330.0]
            .iter()
            .enumerate()
            .map(|(j, &a)| one_group(&bench, a, None, s0 + j as u64, format!("azi{a}")))
            .collect();
        // On the curve (either branch), next to it, a few degrees off, or
        // anywhere.
        let a0 = singular_azimuth(inc, dip);
        let branch = if rng.uniform() < 0.5 { a0 } else { 360.0 - a0 };
        let offset = [0.0, 0.5, -1.0, 2.0, -3.0, 7.0][(k / 3) % 6];
        let azi = if k % 3 == 2 {
            360.0 * rng.uniform()
        } else {
            (branch + offset).rem_euclid(360.0)
        };
        let field = rng.field(k);
        gs.push(one_group(
            &bench,
            azi,
            Some(field),
            s0 + 99,
            "casing".into(),
        ));
        let out = shared(&gs, bench.reference);
        let last = out.len() - 1;
        let o = &out[last];
        let e = mean_error(o, &gs[last].2);
        let sa = o.summary.azimuth_sigma_deg.unwrap();
        c.n += 1;
        c.clean_flagged += out[..last].iter().filter(|o| external(o).is_some()).count();
        let normal = match external(o) {
            Some((excluded, _, share)) => {
                c.flagged += 1;
                c.excluded += usize::from(excluded);
                if !excluded {
                    eprintln!(
                        "not left out: k {k} I {inc} D {dip} A {azi:.1} field {field:.0?} nT: {:?}",
                        o.summary.shared_interference.as_ref().map(|s| &s.agreement)
                    );
                }
                (sa * sa - share * share)
                    .max(0.0)
                    .sqrt()
                    .hypot(share / FACTOR)
            }
            None => sa,
        };
        c.covered += usize::from(e.abs() <= 3.0 * sa);
        c.covered_normal += usize::from(e.abs() <= 3.0 * normal);
        if e.abs() > 3.0 * sa {
            // The field's east component against its seen part: t₂ beyond
            // 9.925 (1 % of directions).
            let bh = bench.reference.bh_nt();
            eprintln!(
                "not covered: k {k} I {inc} D {dip} A {azi:.1} field {field:.0?} nT: error {e:+.3}° \
                 (−c_E/Bh {:+.3}°) σ {sa:.3}°",
                -(field[1] / bh).to_degrees()
            );
        }
    }
    eprintln!("{c:?}");
    c
}

/// `N p − 3 √(N p (1 − p))`: the count a calibrated coverage `p` reaches
/// but for three binomial standard deviations.
fn binomial_floor(n: usize, p: f64) -> f64 {
    let n = n as f64;
    n * p - 3.0 * (n * p * (1.0 - p)).sqrt()
}

fn assert_external_coverage(c: &ExternalCoverage) {
    // The casing group is the one flagged and left out (in 1 of the
    // sweep's 2 000 draws the six clean groups without it rejected the
    // shared fit, p = 4e-4 against the test's α = 0.001 — its designed
    // false-alarm rate — and the fit over all stood, every group flagged).
    assert!(c.flagged == c.n, "{c:?}");
    assert!(c.excluded as f64 >= 0.99 * c.n as f64, "{c:?}");
    assert!(
        c.covered as f64 >= binomial_floor(c.n, 0.99),
        "covered {}/{}",
        c.covered,
        c.n
    );
}

/// Issue 15 §1's coverage standard for a group disturbed from outside with
/// `--shared-interference`: the casing group's mean azimuth error within
/// 3σ in 99 % of draws (checked against the binomial floor of a calibrated
/// 99 %). Its error is the field's east component over Bh, which the
/// reference cannot see; the seen part only sets its scale, so the σ is
/// Student-t (2 dof). With the normal reading of the unseen share (the σ
/// before, `m / √2 / Bh`) 3σ covered 90.4 % (1 807 of 2 000 in the
/// sweep; the closed form's 3/√11 = 90.45 %), here 52–55 of 60.
#[test]
fn the_sigma_of_a_group_left_out_covers_a_casing_of_any_direction() {
    let c = external_coverage(60, 0x5eed_0015);
    assert_external_coverage(&c);
    // The old σ fails the same check.
    assert!(
        (c.covered_normal as f64) < binomial_floor(c.n, 0.99),
        "{c:?}"
    );
}

#[test]
#[ignore = "heavier coverage run: cargo test --release --test it shared_earth::heavy -- --ignored"]
fn heavy_external_coverage() {
    let c = external_coverage(2000, 0x1234_5678_9abc_def1);
    assert_external_coverage(&c);
}

/// Per bearing, over an ensemble of draws: Σ e² of the shared, paper and
/// default (group alone) mean errors, and Σ of the paired difference
/// `e_shared² − e_paper²` and its square.
#[derive(Debug, Default, Clone, Copy)]
struct Ensemble {
    n: usize,
    shared: f64,
    paper: f64,
    alone: f64,
    diff: f64,
    diff2: f64,
    /// Groups flagged as externally disturbed, those whose shared mean
    /// error is within 3 `azimuth_sigma_deg`, and Σ σ over them.
    flagged: usize,
    covered: usize,
    sigma: f64,
}

impl Ensemble {
    fn rms(&self, s: f64) -> f64 {
        (s / self.n as f64).sqrt()
    }
    /// The mean paired difference of squared errors and its standard error.
    fn diff_mean_se(&self) -> (f64, f64) {
        let n = self.n as f64;
        let m = self.diff / n;
        (m, ((self.diff2 / n - m * m).max(0.0) / (n - 1.0)).sqrt())
    }
}

/// Four bearings of a tool without iron at I = 70° (the issue's case), each
/// group next to a casing of random direction (`all`) or only the first;
/// per bearing the ensemble over `n` draws. Draws where the paper's method
/// refuses a group (near east–west) are left out of that bearing's sums.
/// Also returns the RMS of the casing group's shared error about the
/// unseen east component's `−c_E / Bh`, over the groups left out of the
/// shared fit, and that component's RMS.
fn ensemble(
    n: usize,
    seed: u64,
    dip: f64,
    azimuths: [f64; 4],
    all: bool,
    with_alone: bool,
) -> ([Ensemble; 4], f64, f64) {
    let reference = Reference::new(50_050.0, dip).unwrap();
    let base = RotationSpec {
        reference,
        inc_deg: 70.0,
        samples_per_station: 3,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([0.0; 3]),
            soft_iron_scale: [1.0, 1.0],
            soft_iron_cross: 0.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        ..RotationSpec::default()
    };
    let mut rng = Draws(seed);
    let mut out = [Ensemble::default(); 4];
    let (mut unseen_resid, mut unseen, mut n_unseen) = (0.0, 0.0, 0usize);
    for k in 0..n {
        let mut fields = [[0.0; 3]; 4];
        let gs: Groups = azimuths
            .iter()
            .enumerate()
            .map(|(j, &a)| {
                let f = (all || j == 0).then(|| rng.field(k));
                fields[j] = f.unwrap_or([0.0; 3]);
                one_group(
                    &base,
                    a,
                    f,
                    seed.wrapping_add(10 * k as u64 + j as u64),
                    format!("azi{a}"),
                )
            })
            .collect();
        let sh = shared(&gs, reference);
        for (j, (name, recs, truth)) in gs.iter().enumerate() {
            let alone = |m| {
                let opts = CorrectOptions {
                    method: m,
                    reference: Some(reference),
                    ..CorrectOptions::default()
                };
                correct_group(name, recs, &opts)
                    .ok()
                    .map(|o| mean_error(&o, truth))
            };
            let es = mean_error(&sh[j], truth);
            if sh[j].summary.shared_interference.as_ref().unwrap().excluded {
                let pred = -(fields[j][1] / reference.bh_nt()).to_degrees();
                unseen_resid += (es - pred).powi(2);
                unseen += pred * pred;
                n_unseen += 1;
            }
            // The default alone is printed for comparison (heavy run only).
            let ea = if with_alone {
                alone(Method::Auto)
            } else {
                Some(0.0)
            };
            let (Some(ep), Some(ea)) = (alone(Method::Paper), ea) else {
                continue;
            };
            let d = es * es - ep * ep;
            let o = &mut out[j];
            if external(&sh[j]).is_some() {
                let sa = sh[j].summary.azimuth_sigma_deg.unwrap();
                o.flagged += 1;
                o.covered += usize::from(es.abs() <= 3.0 * sa);
                o.sigma += sa;
            }
            o.n += 1;
            o.shared += es * es;
            o.paper += ep * ep;
            o.alone += ea * ea;
            o.diff += d;
            o.diff2 += d * d;
        }
    }
    let m = n_unseen.max(1) as f64;
    (out, (unseen_resid / m).sqrt(), (unseen / m).sqrt())
}

/// Issue 15 §3's "with `--shared-interference` the errors are no larger than
/// the paper method's", as it can hold: in RMS over casings of random
/// direction, per bearing, not per draw. At one attitude with the tool's
/// iron known an external field `c` is seen through two components (|B|
/// and dip see its north and down parts) and its east one, `c_E`, turns
/// the azimuth by `−c_E / Bh` unseen. The shared correction (no ΔBz of the
/// group's own) leaves that error and no more; the paper's method picks
/// the group's ΔBz to bring (Bv, Bh) back to the reference, which adds
/// `−ẑ_E (c_ND · ẑ_ND) / |ẑ_ND|²` to the east error (ẑ the tool axis,
/// north/east/down). For an isotropic `c` the two are independent, so the
/// paper's error variance is `σ_c² (1 + ẑ_E² / |ẑ_ND|²) ≥ σ_c²` — equal at
/// north and south bearings (ẑ_E = 0), twice or more near east–west — while
/// on a single draw the added term can cancel part of `c_E` (the issue's
/// fixed case: 0.32° shared against 0.18° paper at 210°). Every bearing
/// disturbed, the shared fit also takes up part of the casings' seen
/// components (its scale and ΔBz), which adds to the error (measured RMS
/// 0.7° over 1.6° of `c_E / Bh`) and still leaves it no larger in RMS than
/// the paper's: per bearing the mean paired difference of squared errors
/// is at most 3 of its standard errors above zero.
#[test]
fn shared_errors_are_no_larger_than_the_papers_in_rms_per_bearing() {
    for (dip, all, seed) in [(45.2, true, 71u64), (-45.2, true, 72), (45.2, false, 73)] {
        let az = [30.0, 120.0, 210.0, 330.0];
        let (e, resid, unseen) = ensemble(24, seed, dip, az, all, false);
        check_ensemble(24, dip, all, &az, &e, resid, unseen);
    }
}

fn check_ensemble(
    n: usize,
    dip: f64,
    all: bool,
    az: &[f64; 4],
    e: &[Ensemble; 4],
    resid: f64,
    unseen: f64,
) {
    for (j, x) in e.iter().enumerate() {
        let (d, se) = x.diff_mean_se();
        eprintln!(
            "D {dip} all {all} A {}: n {} RMS shared {:.3}° paper {:.3}° alone {:.3}° (Δ {d:+.3} ± {se:.3} deg²)",
            az[j],
            x.n,
            x.rms(x.shared),
            x.rms(x.paper),
            x.rms(x.alone)
        );
        if all || j == 0 {
            // The bearings next to a casing (the clean ones of `!all` are
            // at the noise floor either way).
            assert!(x.n as f64 >= 0.75 * n as f64, "A {}: {x:?}", az[j]);
            assert!(
                d <= 3.0 * se,
                "D {dip} all {all} A {}: {d} > 3 × {se}",
                az[j]
            );
        }
    }
    if all {
        // Every group disturbed, no agreeing majority: every group flagged,
        // its σ covering its error in 99 % (the binomial floor), and not
        // wider than the unseen share's design makes it: its mean is
        // E[3.308 m / √2] = 3.308 √(π/2) / √2 = 2.93 times the RMS of
        // c_E / Bh for an isotropic field, plus the fit's part (the σ of
        // the parameters scaled by the Birge ratio before: 21–23° mean for
        // 1.6–2.1° RMS errors, 12×).
        let (n_f, cov, sig, se): (usize, usize, f64, f64) =
            e.iter().fold((0, 0, 0.0, 0.0), |a, x| {
                (
                    a.0 + x.flagged,
                    a.1 + x.covered,
                    a.2 + x.sigma,
                    a.3 + x.shared,
                )
            });
        let n_all: usize = e.iter().map(|x| x.n).sum();
        let (mean_sigma, rms) = (sig / n_f as f64, (se / n_all as f64).sqrt());
        eprintln!(
            "D {dip}: flagged {n_f}/{n_all}, covered {cov}, mean σ {mean_sigma:.3}° for RMS error {rms:.3}°"
        );
        assert!(n_f == n_all, "flagged {n_f}/{n_all}");
        assert!(
            cov as f64 >= binomial_floor(n_f, 0.99),
            "covered {cov}/{n_f}"
        );
        assert!(
            mean_sigma <= 4.0 * rms,
            "mean σ {mean_sigma}° vs RMS {rms}°"
        );
    } else {
        // The group left out errs by its field's unseen east component.
        eprintln!("left out: RMS about −c_E/Bh {resid:.3}° of {unseen:.3}°");
        assert!(unseen > 0.5 && resid <= 0.1 * unseen, "{resid} vs {unseen}");
    }
}

#[test]
#[ignore = "heavier ensemble: cargo test --release --test it shared_earth::heavy_ensemble -- --ignored"]
fn heavy_ensemble() {
    for (dip, all, seed) in [
        (45.2, true, 81u64),
        (-45.2, true, 82),
        (45.2, false, 83),
        (-45.2, false, 84),
    ] {
        for az in [
            [30.0, 120.0, 210.0, 330.0],
            [0.0, 90.0, 180.0, 270.0],
            [10.0, 100.0, 190.0, 280.0],
        ] {
            let (e, resid, unseen) = ensemble(200, seed, dip, az, all, true);
            check_ensemble(200, dip, all, &az, &e, resid, unseen);
        }
    }
}

/// The group whose own term rejects the shared fit most is not always the
/// disturbed one: four bearings at I = 70° in the south (dip −45.2°), no
/// tool iron, a casing (1 100, 1 400, 350) nT north/east/down next to the
/// bearing at 0°. Its seen part pulls the shared scale and ΔBz until the
/// clean bearing at 180° misfits more than the casing group; before, that
/// clean group was left out first, no agreeing majority was found, and
/// the fit over all stood: the clean bearings at 90° and 270° erred
/// ±0.9° and every group was flagged. Each candidate is now left out in
/// turn and the one whose leaving best explains the rest goes.
#[test]
fn the_disturbed_group_is_found_where_a_clean_one_misfits_more() {
    let reference = Reference::new(50_050.0, -45.2).unwrap();
    let base = RotationSpec {
        reference,
        inc_deg: 70.0,
        samples_per_station: 3,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([0.0; 3]),
            soft_iron_scale: [1.0, 1.0],
            soft_iron_cross: 0.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        ..RotationSpec::default()
    };
    let gs: Groups = [0.0, 90.0, 180.0, 270.0]
        .iter()
        .enumerate()
        .map(|(j, &a)| {
            let f = (j == 0).then_some([1100.0, 1400.0, 350.0]);
            one_group(&base, a, f, 134 + j as u64, format!("azi{a}"))
        })
        .collect();
    let out = shared(&gs, reference);
    for (k, (name, _, truth)) in gs.iter().enumerate() {
        let o = &out[k];
        let s = o.summary.shared_interference.as_ref().unwrap();
        let e = mean_error(o, truth);
        let sa = o.summary.azimuth_sigma_deg.unwrap();
        eprintln!("{name}: error {e:+.4}° σ {sa:.4}° {:?}", external(o));
        assert_eq!(s.agreement.excluded, ["azi0"], "{:?}", s.agreement);
        assert!(s.agreement.agree);
        assert!(e.abs() <= 3.0 * sa, "{name}: {e:+.4}° > 3σ ({sa:.4}°)");
        if k == 0 {
            assert!(external(o).is_some_and(|x| x.0));
            // The unseen east component: −c_E / Bh.
            let unseen = -(1400.0 / reference.bh_nt()).to_degrees();
            assert!((e - unseen).abs() < 0.1, "{e} vs {unseen}");
        } else {
            assert!(external(o).is_none(), "{name}");
            assert!(e.abs() < 0.03, "{name}: {e:+.4}°");
        }
    }
}
