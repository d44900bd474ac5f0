//! Stations: the samples of one station averaged (G and B), with their
//! count and scatter, from samples or from survey records.

use crate::FitError;
use magfix_core::{Sample, SurveyRecord, Vector3};
use std::collections::BTreeMap;

/// One survey station: the mean of its repeated samples and their count.
///
/// ```
/// use magfix_core::{Sample, Vector3};
/// use magfix_fit::msa::Station;
/// let s = Station::from_samples(Some(7), 0, &[
///     Sample::new(Vector3::z(), Vector3::new(100.0, 0.0, 40_000.0)),
///     Sample::new(Vector3::z(), Vector3::new(102.0, 0.0, 40_000.0)),
/// ])?;
/// assert_eq!(s.n_samples, 2);
/// assert_eq!(s.b.x, 101.0);
/// assert_eq!(s.b_scatter_ss, 2.0);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Station id of the input, when it has one.
    pub station: Option<u32>,
    /// 0-based row of the station's first sample in the input.
    pub first_row: usize,
    /// Number of samples averaged (the station's weight).
    pub n_samples: usize,
    /// Mean gravity on the tool axes.
    pub g: Vector3<f64>,
    /// Mean magnetic field on the tool axes, nT.
    pub b: Vector3<f64>,
    /// Σ over the samples of |B − mean B|², nT² (0 for a single sample).
    pub b_scatter_ss: f64,
}

impl Station {
    /// A single-sample station (no id, row 0).
    ///
    /// ```
    /// # use magfix_core::Vector3;
    /// # use magfix_fit::msa::Station;
    /// assert_eq!(Station::new(Vector3::z(), Vector3::x()).n_samples, 1);
    /// ```
    pub fn new(g: Vector3<f64>, b: Vector3<f64>) -> Self {
        Self {
            station: None,
            first_row: 0,
            n_samples: 1,
            g,
            b,
            b_scatter_ss: 0.0,
        }
    }

    /// The mean of repeated samples at one attitude.
    ///
    /// Errors: no samples, or a non-finite component.
    ///
    /// ```
    /// # use magfix_fit::msa::Station;
    /// assert!(Station::from_samples(None, 0, &[]).is_err());
    /// ```
    pub fn from_samples(
        station: Option<u32>,
        first_row: usize,
        samples: &[Sample],
    ) -> Result<Self, FitError> {
        let mut acc = Acc::default();
        for s in samples {
            acc.push(s)?;
        }
        acc.finish(station, first_row)
    }
}

/// Shifted-sum accumulator (sums of deviations from the first sample, so a
/// million samples of 5e4 nT lose no precision).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Acc {
    n: usize,
    first_row: usize,
    g0: Vector3<f64>,
    b0: Vector3<f64>,
    sg: Vector3<f64>,
    sb: Vector3<f64>,
    sbb: f64,
}

impl Acc {
    fn push(&mut self, s: &Sample) -> Result<(), FitError> {
        if !s.is_finite() {
            return Err(FitError::NonFinite {
                what: "sample".into(),
            });
        }
        if self.n == 0 {
            self.g0 = s.g;
            self.b0 = s.b;
        }
        let db = s.b - self.b0;
        self.sg += s.g - self.g0;
        self.sb += db;
        self.sbb += db.norm_squared();
        self.n += 1;
        Ok(())
    }

    fn finish(&self, station: Option<u32>, first_row: usize) -> Result<Station, FitError> {
        if self.n == 0 {
            return Err(FitError::TooFew {
                what: "samples in a station".into(),
                needed: 1,
                got: 0,
            });
        }
        let n = self.n as f64;
        let mb = self.sb / n;
        Ok(Station {
            station,
            first_row,
            n_samples: self.n,
            g: self.g0 + self.sg / n,
            b: self.b0 + mb,
            b_scatter_ss: (self.sbb - n * mb.norm_squared()).max(0.0),
        })
    }
}

/// Groups records into stations by their `station` id (records without an id
/// are stations of their own), in order of first appearance, averaging the
/// repeated samples.
///
/// Errors: a non-finite sample.
///
/// ```
/// use magfix_core::{Sample, SurveyRecord, Vector3};
/// use magfix_fit::msa::stations_from_records;
/// let rec = |row, station| SurveyRecord { row, station, md: None,
///     sample: Sample::new(Vector3::z(), Vector3::new(row as f64, 0.0, 4e4)) };
/// let st = stations_from_records(&[rec(0, Some(1)), rec(1, Some(0)), rec(2, Some(1)), rec(3, None)])?;
/// assert_eq!(st.len(), 3);
/// assert_eq!((st[0].station, st[0].n_samples, st[0].b.x), (Some(1), 2, 1.0));
/// assert_eq!(st[2].first_row, 3);
/// # Ok::<(), magfix_fit::FitError>(())
/// ```
pub fn stations_from_records(records: &[SurveyRecord]) -> Result<Vec<Station>, FitError> {
    // Station ids are dense (assigned by the reader): index a vector when
    // they are, fall back to a map when they are not.
    let max_id = records.iter().filter_map(|r| r.station).max();
    let dense = max_id.is_some_and(|m| (m as usize) <= 2 * records.len() + 1024);
    // (first appearance order, accumulator)
    let mut accs: Vec<(Option<u32>, Acc)> = Vec::new();
    let mut slot_dense: Vec<usize> = if dense {
        vec![usize::MAX; max_id.map_or(0, |m| m as usize + 1)]
    } else {
        Vec::new()
    };
    let mut slot_map: BTreeMap<u32, usize> = BTreeMap::new();
    for r in records {
        let existing = match r.station {
            None => None,
            Some(id) if dense => {
                let s = slot_dense[id as usize];
                (s != usize::MAX).then_some(s)
            }
            Some(id) => slot_map.get(&id).copied(),
        };
        let k = match existing {
            Some(k) => k,
            None => {
                let k = accs.len();
                accs.push((
                    r.station,
                    Acc {
                        first_row: r.row,
                        ..Acc::default()
                    },
                ));
                if let Some(id) = r.station {
                    if dense {
                        slot_dense[id as usize] = k;
                    } else {
                        slot_map.insert(id, k);
                    }
                }
                k
            }
        };
        accs[k].1.push(&r.sample)?;
    }
    accs.iter()
        .map(|(id, a)| a.finish(*id, a.first_row))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_group_sparse_ids() {
        let rec = |row, station| SurveyRecord {
            row,
            station,
            md: None,
            sample: Sample::new(Vector3::z(), Vector3::new(row as f64, 0.0, 4e4)),
        };
        // Ids far beyond the record count use the map path.
        let st = stations_from_records(&[
            rec(0, Some(4_000_000_000)),
            rec(1, Some(5)),
            rec(2, Some(4_000_000_000)),
        ])
        .unwrap();
        assert_eq!(st.len(), 2);
        assert_eq!(
            (st[0].n_samples, st[0].b.x, st[0].b_scatter_ss),
            (2, 1.0, 2.0)
        );
        let nan = SurveyRecord {
            sample: Sample::new(Vector3::z(), Vector3::new(f64::NAN, 0.0, 0.0)),
            ..rec(0, None)
        };
        assert!(stations_from_records(&[nan]).is_err());
    }
}
