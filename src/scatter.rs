//! The pooled within-station azimuth scatter (`azimuth_noise_deg`).

use magfix_core::SurveyRecord;

/// Per-station sums of the unwrapped azimuth: first azimuth, Σd, Σd², count.
type StationSums = (f64, f64, f64, usize);

/// Pooled within-station standard deviation of the corrected azimuth over
/// inliers, degrees: the per-sample azimuth noise. Fed one row at a time in
/// row order ([`StationScatter::wants`], [`StationScatter::push`]);
/// [`StationScatter::finish`] gives `None` without stations with repeated
/// samples.
///
/// The pooled sum is added up in ascending station id, so the result is the
/// same bits on every run. Ids are looked up in a table indexed by id when
/// they are dense (as the CLI assigns them: 0, 1, … per group), in an ordered
/// map otherwise (a library caller's sparse ids); the sums are the same.
pub(crate) struct StationScatter {
    inliers: Vec<bool>,
    sums: Sums,
}

enum Sums {
    /// Indexed by station id (a count of 0: no sample yet).
    Dense(Vec<StationSums>),
    Sparse(std::collections::BTreeMap<u32, StationSums>),
}

/// Dense table when the largest id is below this plus the number of records.
const DENSE_ID_SLACK: usize = 1024;

impl StationScatter {
    /// An accumulator for `records`, with the fit's inlier mask.
    pub(crate) fn new(records: &[SurveyRecord], inliers: Vec<bool>) -> Self {
        let max_id = records.iter().filter_map(|r| r.station).max();
        let sums = match max_id.map(|m| m as usize) {
            Some(m) if m < records.len().saturating_add(DENSE_ID_SLACK) => {
                Sums::Dense(vec![(0.0, 0.0, 0.0, 0); m + 1])
            }
            _ => Sums::Sparse(std::collections::BTreeMap::new()),
        };
        Self { inliers, sums }
    }

    /// The station of row `i` when that row counts (an inlier with a station).
    #[inline]
    pub(crate) fn wants(&self, i: usize, record: &SurveyRecord) -> Option<u32> {
        record
            .station
            .filter(|_| self.inliers.get(i).copied().unwrap_or(false))
    }

    /// Adds a corrected azimuth (degrees) of station `st`.
    #[inline]
    pub(crate) fn push(&mut self, st: u32, a: f64) {
        let e = match &mut self.sums {
            Sums::Dense(v) => match v.get_mut(st as usize) {
                Some(e) => {
                    if e.3 == 0 {
                        *e = (a, 0.0, 0.0, 0);
                    }
                    e
                }
                // Unreachable: the table covers the largest id.
                None => return,
            },
            Sums::Sparse(m) => m.entry(st).or_insert((a, 0.0, 0.0, 0)),
        };
        // Unwrap around the station's first azimuth, then accumulate.
        let d = (a - e.0 + 540.0).rem_euclid(360.0) - 180.0;
        e.1 += d;
        e.2 += d * d;
        e.3 += 1;
    }

    /// The pooled standard deviation, degrees.
    pub(crate) fn finish(&self) -> Option<f64> {
        let (mut ss, mut dof) = (0.0, 0usize);
        let mut add = |(_, s, s2, n): &StationSums| {
            if *n >= 2 {
                ss += s2 - s * s / *n as f64;
                dof += n - 1;
            }
        };
        match &self.sums {
            Sums::Dense(v) => v.iter().for_each(&mut add),
            Sums::Sparse(m) => m.values().for_each(&mut add),
        }
        (dof > 0).then(|| (ss.max(0.0) / dof as f64).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::{RotationSpec, simulate_rotation};
    use magfix_core::Vector3;

    /// Pooled within-station standard deviation of the corrected azimuth over
    /// inliers, degrees: the definition [`StationScatter`] computes row by row.
    fn within_station_azimuth_scatter(
        records: &[SurveyRecord],
        b_corr: &[Vector3<f64>],
        inliers: &[bool],
    ) -> Option<f64> {
        // Ordered map: the pooled sum is added up in station order, so the
        // result is the same bits on every run.
        use std::collections::BTreeMap;
        let mut acc: BTreeMap<u32, (f64, f64, f64, usize)> = BTreeMap::new();
        for (i, r) in records.iter().enumerate() {
            let (Some(st), true) = (r.station, inliers[i]) else {
                continue;
            };
            let Some(a) = magfix_core::azimuth_deg(&r.sample.g, &b_corr[i]) else {
                continue;
            };
            let e = acc.entry(st).or_insert((a, 0.0, 0.0, 0));
            // Unwrap around the station's first azimuth, then accumulate.
            let d = (a - e.0 + 540.0).rem_euclid(360.0) - 180.0;
            e.1 += d;
            e.2 += d * d;
            e.3 += 1;
        }
        let (mut ss, mut dof) = (0.0, 0usize);
        for (_, s, s2, n) in acc.values() {
            if *n >= 2 {
                ss += s2 - s * s / *n as f64;
                dof += n - 1;
            }
        }
        (dof > 0).then(|| (ss.max(0.0) / dof as f64).sqrt())
    }

    fn records(spec: &RotationSpec, seed: u64) -> Vec<SurveyRecord> {
        crate::doc_setup::records(&simulate_rotation(spec, seed).unwrap())
    }

    /// The row-by-row accumulator gives the same bits as the definition, with
    /// dense, sparse and interleaved station ids.
    #[test]
    fn station_scatter_matches_its_definition() {
        let recs = records(&RotationSpec::default(), 9);
        let b: Vec<Vector3<f64>> = recs.iter().map(|r| r.sample.b).collect();
        let inliers: Vec<bool> = (0..recs.len()).map(|i| i % 7 != 3).collect();
        let relabel = |f: &dyn Fn(u32, usize) -> u32| -> Vec<SurveyRecord> {
            recs.iter()
                .enumerate()
                .map(|(i, r)| SurveyRecord {
                    station: r.station.map(|s| f(s, i)),
                    ..*r
                })
                .collect()
        };
        for rs in [
            relabel(&|s, _| s),
            relabel(&|s, _| u32::MAX - 3 * s),
            relabel(&|_, i| (i % 13) as u32),
        ] {
            let mut acc = StationScatter::new(&rs, inliers.clone());
            for (i, r) in rs.iter().enumerate() {
                if let Some(st) = acc.wants(i, r) {
                    if let Some(a) = magfix_core::azimuth_deg(&r.sample.g, &b[i]) {
                        acc.push(st, a);
                    }
                }
            }
            let want = within_station_azimuth_scatter(&rs, &b, &inliers);
            assert!(want.is_some());
            assert_eq!(acc.finish().map(f64::to_bits), want.map(f64::to_bits));
        }
    }
}
