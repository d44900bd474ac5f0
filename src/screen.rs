//! Stage 1: DBSCAN screening of the raw (Bx, By) samples.

use crate::{EpsChoice, NoiseKind, PipelineError, ScreenSummary, Stage};
use magfix_cluster::{Clustering, Dbscan, EpsRule, auto_eps_sampled, default_min_samples};
use magfix_core::SurveyRecord;

/// The screened group: per record, the DBSCAN label and whether it is noise.
///
/// ```
/// use magfix::{screen, EpsChoice};
/// use magfix::core::{forward, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 60.0).unwrap();
/// let recs: Vec<SurveyRecord> = (0..720)
///     .map(|i| SurveyRecord {
///         row: i,
///         station: Some((i / 10) as u32),
///         md: None,
///         sample: forward(&TrueAttitude { inc_deg: 60.0, azi_deg: 30.0, gtf_deg: 5.0 * (i / 10) as f64 }, &r, 1.0),
///     })
///     .collect();
/// let s = screen("g", &recs, EpsChoice::Fixed(40.0), None)?;
/// assert_eq!(s.summary.n_clusters, 72);
/// assert_eq!(s.summary.n_noise, 0);
/// # Ok::<(), magfix::PipelineError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Screened {
    /// DBSCAN labels per record (−1 noise) and core flags.
    pub clustering: Clustering,
    /// The stage's diagnostics.
    pub summary: ScreenSummary,
}

impl Screened {
    /// Noise kind per record (`Some(Dbscan)` for DBSCAN noise).
    ///
    /// ```
    /// # use magfix::{screen, EpsChoice};
    /// let s = screen("g", &[], EpsChoice::Auto, None).unwrap();
    /// assert!(s.noise_kinds().is_empty());
    /// ```
    pub fn noise_kinds(&self) -> Vec<Option<NoiseKind>> {
        self.clustering
            .labels
            .iter()
            .map(|&l| (l < 0).then_some(NoiseKind::Dbscan))
            .collect()
    }

    /// Inlier mask (`true` = kept).
    ///
    /// ```
    /// # use magfix::{screen, EpsChoice};
    /// let s = screen("g", &[], EpsChoice::Auto, None).unwrap();
    /// assert!(s.inliers().is_empty());
    /// ```
    pub fn inliers(&self) -> Vec<bool> {
        self.clustering.labels.iter().map(|&l| l >= 0).collect()
    }
}

/// Median number of samples per station, when records carry stations.
pub(crate) fn samples_per_station(records: &[SurveyRecord]) -> Option<usize> {
    // Sort the ids and count runs: no table sized by the largest id (a
    // library caller may use sparse ids).
    let mut ids: Vec<u32> = records.iter().filter_map(|r| r.station).collect();
    if ids.is_empty() {
        return None;
    }
    ids.sort_unstable();
    let mut counts: Vec<usize> = ids.chunk_by(|a, b| a == b).map(<[u32]>::len).collect();
    // The upper median: a count that occurs.
    magfix_core::stats::upper_median_by(&mut counts, Ord::cmp)
}

/// Runs DBSCAN on the raw (Bx, By) of a group.
///
/// `min_samples`: `None` applies `magfix_cluster::default_min_samples` to the
/// median samples per station (half a station's samples, so a station of
/// repeated readings is one cluster while an isolated spike is noise).
/// `eps`: [`EpsChoice::Auto`] uses the knee of the k-distance curve.
///
/// ```
/// use magfix::{screen, EpsChoice};
/// assert!(screen("g", &[], EpsChoice::Fixed(-1.0), None).is_err());
/// ```
pub fn screen(
    group: &str,
    records: &[SurveyRecord],
    eps: EpsChoice,
    min_samples: Option<usize>,
) -> Result<Screened, PipelineError> {
    let cluster = |stage: Stage| {
        move |source| PipelineError::Cluster {
            group: group.to_string(),
            stage,
            source,
        }
    };
    let sps = samples_per_station(records);
    let (min_samples, min_samples_rule) = match min_samples {
        Some(k) => (k, "given".to_string()),
        None => {
            let k = default_min_samples(sps, 2);
            let rule = match sps {
                Some(n) if n >= 2 => format!("half the median samples per station ({n})"),
                _ => "2 × dimension (no repeated samples per station)".to_string(),
            };
            (k, rule)
        }
    };
    let points: Vec<[f64; 2]> = records
        .iter()
        .map(|r| [r.sample.b.x, r.sample.b.y])
        .collect();
    // A fixed eps is checked even when there is nothing to cluster (an
    // invalid option is an error whatever the data).
    if let EpsChoice::Fixed(e) = eps {
        Dbscan::new(e, min_samples.max(1)).map_err(cluster(Stage::Screening))?;
    }
    if points.is_empty() {
        let clustering = Clustering {
            labels: Vec::new(),
            core: Vec::new(),
            n_clusters: 0,
        };
        let summary = ScreenSummary {
            eps_nt: 0.0,
            eps_rule: "no samples".to_string(),
            min_samples,
            min_samples_rule,
            n_clusters: 0,
            n_noise: 0,
            n_readmitted: 0,
            k_distance_curve: Vec::new(),
        };
        return Ok(Screened {
            clustering,
            summary,
        });
    }
    if points.len() < min_samples {
        return Err(PipelineError::TooFewSamples {
            group: group.to_string(),
            n: points.len(),
            min_samples,
        });
    }
    let (eps_nt, eps_rule, curve) = match eps {
        EpsChoice::Fixed(e) => (e, "fixed".to_string(), Vec::new()),
        EpsChoice::Auto => {
            let a = auto_eps_sampled(
                &points,
                min_samples,
                EpsRule::default(),
                AUTO_EPS_MAX_QUERIES,
            )
            .map_err(cluster(Stage::AutoEps))?;
            let n = a.n_queries.max(1) as f64;
            let curve = a.curve.iter().map(|&(i, d)| [i as f64 / n, d]).collect();
            let rule = match a.rule {
                EpsRule::MedianMultiple(f) => {
                    format!(
                        "auto: {f} × the median {}-distance ({:.3} nT)",
                        a.k, a.median
                    )
                }
                EpsRule::Knee => format!("auto: knee of the {}-distance curve", a.k),
            };
            (a.eps, rule, curve)
        }
    };
    let db = Dbscan::new(eps_nt, min_samples).map_err(cluster(Stage::Screening))?;
    let clustering = db.fit(&points).map_err(cluster(Stage::Screening))?;
    let summary = ScreenSummary {
        eps_nt,
        eps_rule,
        min_samples,
        min_samples_rule,
        n_clusters: clustering.n_clusters,
        n_noise: clustering.n_noise(),
        n_readmitted: 0,
        k_distance_curve: curve,
    };
    Ok(Screened {
        clustering,
        summary,
    })
}

/// Largest number of query points of the auto-eps k-distance curve.
///
/// Groups up to this size get `magfix_cluster::auto_eps` exactly (every
/// point's k-distance); larger groups the exact k-distances of an even,
/// deterministic subset of this many points (`magfix_cluster::auto_eps_sampled`,
/// which says why the median rule needs no more). This caps the curve's cost
/// (k-NN with k = min_samples, typically 70) at O(2048 · k) per group.
const AUTO_EPS_MAX_QUERIES: usize = 2048;

#[cfg(test)]
mod tests {
    use super::*;

    /// A library caller's sparse station ids (e.g. u32::MAX) are counted
    /// without a table sized by the largest id (which would be 32 GiB).
    #[test]
    fn sparse_station_ids_are_fine() {
        use magfix_core::{Sample, Vector3};
        let rec = |row: usize, station: u32| SurveyRecord {
            row,
            station: Some(station),
            md: None,
            sample: Sample::new(Vector3::z(), Vector3::new(20_000.0, 0.0, 40_000.0)),
        };
        let recs: Vec<SurveyRecord> = (0..9)
            .map(|i| rec(i, if i < 6 { u32::MAX } else { 7 }))
            .collect();
        assert_eq!(samples_per_station(&recs), Some(6));
        // Ids in station order and interleaved count the same: stations
        // 0..4 with 3, 5, 5, 2 samples.
        let counts = [3, 5, 5, 2];
        let ordered: Vec<u32> = (0..4u32)
            .flat_map(|s| std::iter::repeat_n(s, counts[s as usize]))
            .collect();
        let mut shuffled = ordered.clone();
        shuffled.rotate_left(4);
        shuffled.swap(1, 9);
        for ids in [ordered, shuffled] {
            let recs: Vec<SurveyRecord> = ids.iter().enumerate().map(|(i, &s)| rec(i, s)).collect();
            // Median of {2, 3, 5, 5}: the upper middle, 5.
            assert_eq!(samples_per_station(&recs), Some(5));
        }
    }
    use crate::simulate::{RotationSpec, simulate_rotation};
    use magfix_cluster::{AUTO_EPS_CURVE_POINTS, auto_eps};

    #[test]
    fn sampled_eps_matches_the_full_rule_on_a_large_group() {
        let spec = RotationSpec {
            azimuths_deg: vec![40.0],
            samples_per_station: 140,
            ..RotationSpec::default()
        };
        let sim = simulate_rotation(&spec, 3).unwrap();
        let pts: Vec<[f64; 2]> = sim
            .rows
            .iter()
            .map(|r| [r.reading.b.x, r.reading.b.y])
            .collect();
        assert!(pts.len() > AUTO_EPS_MAX_QUERIES);
        let full = auto_eps(&pts, 70).unwrap();
        let part = auto_eps_sampled(&pts, 70, EpsRule::default(), AUTO_EPS_MAX_QUERIES).unwrap();
        assert!(
            part.n_queries <= AUTO_EPS_MAX_QUERIES && part.n_queries > AUTO_EPS_MAX_QUERIES / 2
        );
        // The median of ~2000 of the 10 080 k-distances: relative standard
        // error ≈ 1.4 % (see auto_eps_sampled); 5 % is > 3σ.
        let rel = (part.eps / full.eps - 1.0).abs();
        assert!(
            rel < 0.05,
            "sampled eps {} vs full {} ({rel:.4})",
            part.eps,
            full.eps
        );
        // The screening they give: the same samples flagged as noise but for a
        // handful at the margin (spikes are 800–4000 nT off, far outside
        // either eps; clean samples sit well inside both).
        let noise = |eps: f64| {
            Dbscan::new(eps, 70)
                .unwrap()
                .fit(&pts)
                .unwrap()
                .labels
                .iter()
                .map(|&l| l < 0)
                .collect::<Vec<_>>()
        };
        let (a, b) = (noise(full.eps), noise(part.eps));
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert!(differ <= pts.len() / 1000, "{differ} noise flags differ");
        assert!(part.curve.len() <= AUTO_EPS_CURVE_POINTS + 1);
        // Small groups: exactly the full rule.
        let small = &pts[..1500];
        assert_eq!(
            auto_eps_sampled(small, 70, EpsRule::default(), AUTO_EPS_MAX_QUERIES)
                .unwrap()
                .eps,
            auto_eps(small, 70).unwrap().eps
        );
    }
}
