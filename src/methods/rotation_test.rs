//! Rotation-test detection: whether a group's records are one attitude with
//! the toolface swept round (the default method's choice between the
//! rotation-test joint fit and a well's MSA).

use magfix_core::{SurveyRecord, Vector3};

/// Whether a group looks like a rotation test: one attitude — nearly one
/// inclination and one azimuth ([`one_azimuth`]) — at one depth
/// ([`one_depth`]), with the toolface swept round (an ellipse is then
/// determined).
///
/// The same answer as [`is_rotation_like_exact`] (which computes every
/// sample's inclination and toolface), at a fraction of the cost:
/// - the inclination percentiles are selected on a monotone key of the
///   inclination (a pseudo-angle, no `atan2`) and only the two selected
///   samples are converted to degrees. The selected values are then within
///   `1e-12`° of the exact order statistics (see [`inclination_key`]), so the
///   `< 3°` decision is the exact one unless the spread lies within
///   [`SPREAD_MARGIN_DEG`] of 3°, where the exact rule decides;
/// - the toolface coverage is first measured on an even subset of the
///   samples: a subset's largest gap is never smaller than the full set's
///   (adding angles only splits or shrinks gaps), so a subset gap below the
///   limit (by a margin far above rounding) settles it; otherwise the full
///   set decides.
pub(crate) fn is_rotation_like(records: &[SurveyRecord]) -> bool {
    if records.len() < 24 || !one_depth(records) {
        return false;
    }
    let n = records.len();
    let mut keys: Vec<(f64, u32)> = Vec::with_capacity(n);
    for (i, r) in records.iter().enumerate() {
        let g = &r.sample.g;
        let k = inclination_key(g);
        // A non-finite key (zero or overflowing G) or an index beyond u32:
        // the exact rule (never met with real surveys).
        let Ok(i) = u32::try_from(i) else {
            return is_rotation_like_exact(records);
        };
        if !k.is_finite() {
            return is_rotation_like_exact(records);
        }
        keys.push((k, i));
    }
    let inc_of = |i: u32| inclination_deg(&records[i as usize].sample.g);
    let by_key = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0);
    let (_, &mut (_, lo), upper) = keys.select_nth_unstable_by(n / 20, by_key);
    let hi_rank = n - 1 - n / 20 - (n / 20 + 1);
    let (_, &mut (_, hi), _) = upper.select_nth_unstable_by(hi_rank, by_key);
    let spread = inc_of(hi) - inc_of(lo);
    if (spread - ROTATION_INC_SPREAD_DEG).abs() <= SPREAD_MARGIN_DEG {
        return is_rotation_like_exact(records);
    }
    if spread >= ROTATION_INC_SPREAD_DEG {
        return false;
    }
    let step = (n / GAP_SUBSET).max(1);
    let subset: Vec<f64> = records
        .iter()
        .step_by(step)
        .map(|r| toolface_deg(&r.sample.g))
        .collect();
    if magfix_fit::ellipse::largest_toolface_gap_deg(&subset)
        <= ROTATION_MAX_GAP_DEG - SPREAD_MARGIN_DEG
    {
        return one_azimuth(records);
    }
    let tf: Vec<f64> = records.iter().map(|r| toolface_deg(&r.sample.g)).collect();
    magfix_fit::ellipse::largest_toolface_gap_deg(&tf) <= ROTATION_MAX_GAP_DEG
        && one_azimuth(records)
}

/// Whether the group's measured depths, where the records carry them, lie
/// within [`ROTATION_MAX_MD_SPAN`] of each other: a rotation test is one
/// attitude at one depth.
///
/// On a bench there is no depth (or one nominal depth for every row); at the
/// rig the tool is hung at one depth and only turned about its axis, so
/// the depth moves by decimetres (pipe stretch, re-spacing) at most. A well's
/// group of 24 or more stations spans hundreds of metres at the usual
/// 30 m / 90 ft spacing and still ~70 m at 3 m. So a depth span over the
/// bound says it is a well, whatever the attitudes say (a hold with little
/// turn can look like one attitude). Records without a depth are left out;
/// a group with none is decided by the attitude rules alone. Station
/// numbers do not tell: a rotation test numbers its toolface positions as
/// stations.
fn one_depth(records: &[SurveyRecord]) -> bool {
    let (lo, hi) = records
        .iter()
        .filter_map(|r| r.md)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), md| {
            (lo.min(md), hi.max(md))
        });
    // No depth at all leaves lo = +inf, hi = -inf: a span of -inf, one depth.
    hi - lo <= ROTATION_MAX_MD_SPAN
}

/// A rotation test's measured depths span at most this (the input file's
/// depth unit): 10 m or 10 ft, above a rig test's decimetres and far below
/// the ≥ ~70 m a well's 24 stations span.
const ROTATION_MAX_MD_SPAN: f64 = 10.0;

/// Samples [`one_azimuth`] uses at most (an even subset of a larger group):
/// enough for five harmonic terms and the 5th–95th percentiles of what they
/// leave, and a small cost beside the group's own correction.
const AZIMUTH_SUBSET: usize = 512;

/// Whether the group's tool axis points one way in azimuth too, as it must
/// in a rotation test (one attitude: the tool only turns about its axis).
///
/// The raw magnetic azimuth of a rotation test varies with toolface through
/// the interference being measured: a cross-axial bias moves it with the
/// first harmonic of the toolface, the x–y soft iron with the second. So the
/// azimuth deviations from their circular mean are fitted with
/// `a₀ + a₁ cos t + b₁ sin t + a₂ cos 2t + b₂ sin 2t`, and what that leaves,
/// as a motion of the tool axis (`sin I · δA`), must span less than
/// [`ROTATION_INC_SPREAD_DEG`] between its 5th and 95th percentiles — the
/// limit the inclination has. A hold in a well (random toolface, one
/// inclination) turns in azimuth along its length, which no function of the
/// toolface explains. Below 24 samples with an azimuth (a near-vertical
/// test) the azimuth cannot tell, and the inclination and toolface rule
/// stands.
fn one_azimuth(records: &[SurveyRecord]) -> bool {
    let step = (records.len() / AZIMUTH_SUBSET).max(1);
    let basis = |t: f64| {
        let (s1, c1) = t.sin_cos();
        nalgebra::SVector::<f64, 5>::new(1.0, c1, s1, c1 * c1 - s1 * s1, 2.0 * s1 * c1)
    };
    // (azimuth, toolface harmonics, sin I) of each sample used.
    let mut pts: Vec<(f64, nalgebra::SVector<f64, 5>, f64)> =
        Vec::with_capacity(records.len().min(2 * AZIMUTH_SUBSET));
    for r in records.iter().step_by(step) {
        let g = &r.sample.g;
        if let Some(a) = magfix_core::azimuth_deg(g, &r.sample.b) {
            let inc = inclination_deg(g).to_radians();
            pts.push((
                a.to_radians(),
                basis(toolface_deg(g).to_radians()),
                inc.sin(),
            ));
        }
    }
    if pts.len() < 24 {
        return true;
    }
    let (sn, cs) = pts
        .iter()
        .fold((0.0, 0.0), |(s, c), p| (s + p.0.sin(), c + p.0.cos()));
    let centre = sn.atan2(cs);
    let wrap = |x: f64| {
        (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let mut ata = nalgebra::SMatrix::<f64, 5, 5>::zeros();
    let mut atb = nalgebra::SVector::<f64, 5>::zeros();
    for (a, x, _) in &pts {
        ata += x * x.transpose();
        atb += x * wrap(a - centre);
    }
    let Some(coef) = ata.cholesky().map(|c| c.solve(&atb)) else {
        // Toolface not spread enough to separate the harmonics: the
        // toolface rule has already said so; keep its answer.
        return true;
    };
    let mut motion: Vec<f64> = pts
        .iter()
        .map(|(a, x, si)| ((wrap(a - centre) - coef.dot(x)) * si).to_degrees())
        .collect();
    let n = motion.len();
    let (_, &mut lo, upper) = motion.select_nth_unstable_by(n / 20, f64::total_cmp);
    let hi_rank = n - 1 - n / 20 - (n / 20 + 1);
    let (_, &mut hi, _) = upper.select_nth_unstable_by(hi_rank, f64::total_cmp);
    hi - lo < ROTATION_INC_SPREAD_DEG
}

/// A rotation test spans less than this many degrees of inclination between
/// its 5th and 95th percentiles.
const ROTATION_INC_SPREAD_DEG: f64 = 3.0;

/// A rotation test's largest toolface gap is at most this, degrees.
const ROTATION_MAX_GAP_DEG: f64 = 100.0;

/// Margin, degrees, within which [`is_rotation_like`]'s fast answers defer to
/// the exact rule: a thousand times the worst rounding of the fast path.
const SPREAD_MARGIN_DEG: f64 = 1e-9;

/// Toolface angles computed for the coverage check's first, subset pass.
const GAP_SUBSET: usize = 1024;

/// Inclination of a sample as [`is_rotation_like_exact`] computes it, degrees.
#[inline]
fn inclination_deg(g: &Vector3<f64>) -> f64 {
    (g.x * g.x + g.y * g.y).sqrt().atan2(g.z).to_degrees()
}

/// Gravity toolface as [`is_rotation_like_exact`] computes it, degrees.
#[inline]
fn toolface_deg(g: &Vector3<f64>) -> f64 {
    magfix_core::wrap_deg((-g.x).atan2(-g.y).to_degrees())
}

/// A pseudo-angle of the inclination: `p = r / (r + z)` for `z ≥ 0` and
/// `1 + |z| / (r + |z|)` below, with `r = √(gx² + gy²)` computed as in
/// [`inclination_deg`]. `p` is strictly increasing in the angle
/// `θ = atan2(r, z)` with `dp/dθ = 1 / (sin θ + |cos θ|)² ∈ [½, 1]`, and is
/// computed to ~1e-15 absolute; so a key order is the inclination order up
/// to ~4e-15 rad (+ the `atan2` rounding): below 1e-12°. NaN for zero G.
#[inline]
fn inclination_key(g: &Vector3<f64>) -> f64 {
    let r = (g.x * g.x + g.y * g.y).sqrt();
    if g.z >= 0.0 {
        r / (r + g.z)
    } else {
        1.0 - g.z / (r - g.z)
    }
}

/// [`is_rotation_like`] computing every sample's inclination and toolface:
/// the rule's definition.
fn is_rotation_like_exact(records: &[SurveyRecord]) -> bool {
    if records.len() < 24 || !one_depth(records) {
        return false;
    }
    let mut inc: Vec<f64> = Vec::with_capacity(records.len());
    let mut tf: Vec<f64> = Vec::with_capacity(records.len());
    for r in records {
        let g = &r.sample.g;
        inc.push(inclination_deg(g));
        tf.push(toolface_deg(g));
    }
    // The 5th and 95th percentiles (order statistics, as from a full sort).
    let n = inc.len();
    let (_, &mut lo, upper) = inc.select_nth_unstable_by(n / 20, f64::total_cmp);
    let hi_rank = n - 1 - n / 20 - (n / 20 + 1);
    let (_, &mut hi, _) = upper.select_nth_unstable_by(hi_rank, f64::total_cmp);
    hi - lo < ROTATION_INC_SPREAD_DEG
        && magfix_fit::ellipse::largest_toolface_gap_deg(&tf) <= ROTATION_MAX_GAP_DEG
        && one_azimuth(records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{RotationSpec, simulate_rotation};
    use magfix_core::{SurveyRecord, Vector3};

    fn records(spec: &RotationSpec, seed: u64) -> Vec<SurveyRecord> {
        let sim = simulate_rotation(spec, seed).unwrap();
        sim.rows
            .iter()
            .enumerate()
            .map(|(i, r)| SurveyRecord {
                row: i,
                station: Some(r.station as u32),
                md: None,
                sample: r.reading,
            })
            .collect()
    }

    /// The fast rule gives the exact rule's answer on rotation tests, on
    /// groups spread in inclination (tilted copies) and with gaps in toolface.
    #[test]
    fn rotation_rule_matches_its_definition() {
        // The default spec's eight bearings pooled: one inclination, the
        // toolface swept, but eight attitudes: not one rotation test.
        let pooled = records(&RotationSpec::default(), 5);
        assert!(!is_rotation_like(&pooled) && !is_rotation_like_exact(&pooled));
        let spec = RotationSpec {
            azimuths_deg: vec![60.0],
            ..RotationSpec::default()
        };
        let recs = records(&spec, 5);
        assert!(is_rotation_like(&recs) && is_rotation_like_exact(&recs));
        // Half the toolface circle removed: a gap of ~180°.
        let half: Vec<SurveyRecord> = recs
            .iter()
            .filter(|r| toolface_deg(&r.sample.g) < 180.0)
            .copied()
            .collect();
        assert!(!is_rotation_like(&half) && !is_rotation_like_exact(&half));
        // Tilting a growing share of the samples by 4° moves the 95th
        // percentile across the 3° limit; both rules flip together.
        for share in [0, 2, 4, 6, 8, 10, 20] {
            let tilted: Vec<SurveyRecord> = recs
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let mut r = *r;
                    if i % 100 < share {
                        let (c, s) = (4f64.to_radians().cos(), 4f64.to_radians().sin());
                        let g = r.sample.g;
                        r.sample.g = Vector3::new(g.x, g.y * c - g.z * s, g.y * s + g.z * c);
                    }
                    r
                })
                .collect();
            assert_eq!(
                is_rotation_like(&tilted),
                is_rotation_like_exact(&tilted),
                "share {share}"
            );
        }
        // Zero G: the key is NaN; the exact rule decides.
        let mut zero = recs.clone();
        zero[3].sample.g = Vector3::zeros();
        assert_eq!(is_rotation_like(&zero), is_rotation_like_exact(&zero));
    }

    /// A rotation test hung at one depth (give or take the rig's
    /// decimetres) stays one; the same readings spread over more than
    /// [`ROTATION_MAX_MD_SPAN`] of depth are a well, in both rules.
    #[test]
    fn a_rotation_test_is_at_one_depth() {
        let spec = RotationSpec {
            azimuths_deg: vec![60.0],
            ..RotationSpec::default()
        };
        let recs = records(&spec, 5);
        let at = |span: f64| -> Vec<SurveyRecord> {
            let n = recs.len() as f64;
            recs.iter()
                .enumerate()
                .map(|(i, r)| SurveyRecord {
                    md: Some(1500.0 + span * i as f64 / (n - 1.0)),
                    ..*r
                })
                .collect()
        };
        for span in [0.0, 0.5, ROTATION_MAX_MD_SPAN] {
            let r = at(span);
            assert!(is_rotation_like(&r) && is_rotation_like_exact(&r), "{span}");
        }
        for span in [ROTATION_MAX_MD_SPAN * 1.01, 100.0] {
            let r = at(span);
            assert!(
                !is_rotation_like(&r) && !is_rotation_like_exact(&r),
                "{span}"
            );
        }
        // Depth on some rows only: the rows that carry one decide.
        let mut some = at(100.0);
        for r in some.iter_mut().skip(2) {
            r.md = None;
        }
        assert!(is_rotation_like(&some));
    }

    /// The pseudo-angle key is increasing in the inclination over the whole
    /// range, including the vertical and horizontal directions.
    #[test]
    fn inclination_key_is_monotone() {
        let keys: Vec<(f64, f64)> = (0..=3600)
            .map(|k| {
                let t = (k as f64 * 0.05).to_radians();
                let g = Vector3::new(0.3 * t.sin(), -0.954 * t.sin(), t.cos());
                (inclination_key(&g), inclination_deg(&g))
            })
            .collect();
        assert!(keys.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 < w[1].1));
    }
}
