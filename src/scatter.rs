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
