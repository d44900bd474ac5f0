//! Station reduction: repeated readings of one station become one station.

use std::collections::HashMap;
use std::hash::Hash;

use magfix_core::stats::{CircularMean, Mean};
use serde::Serialize;

use crate::error::{StationField, SurveyError};
use crate::mincurv::Station;

/// One reading (one sample row) of a station.
///
/// ```
/// use magfix_survey::Reading;
/// let r = Reading { station: "S1", md: 1200.0, inc_deg: 30.0, azi_deg: Some(45.0), excluded: false };
/// assert!(!r.excluded);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reading<K> {
    /// The station this reading belongs to (readings sharing it are
    /// repeated readings at one attitude).
    pub station: K,
    /// Measured depth.
    pub md: f64,
    /// Inclination, degrees.
    pub inc_deg: f64,
    /// Azimuth, degrees; `None` where it is undefined (a vertical tool).
    pub azi_deg: Option<f64>,
    /// Screened out (noise): kept in the count, not in the means.
    pub excluded: bool,
}

/// The reduced station: means and scatter of its usable readings.
///
/// ```
/// use magfix_survey::{reduce_stations, Reading};
/// let r = |azi: f64| Reading { station: 7u32, md: 100.0, inc_deg: 10.0, azi_deg: Some(azi), excluded: false };
/// let out = reduce_stations(&[r(359.0), r(1.0)])?;
/// let s = &out.stations[0];
/// assert!(s.azi_deg.unwrap() < 1e-9 || s.azi_deg.unwrap() > 360.0 - 1e-9);
/// assert_eq!(s.count, 2);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReducedStation<K> {
    /// The station key.
    pub station: K,
    /// Index of its first reading in the input.
    pub first_reading: usize,
    /// Mean md of the usable readings.
    pub md: f64,
    /// Mean inclination, degrees.
    pub inc_deg: f64,
    /// Standard deviation of the inclination (n − 1 in the denominator;
    /// 0 for one reading), degrees.
    pub inc_std_deg: f64,
    /// Circular mean azimuth in [0, 360); `None` when no usable reading
    /// has an azimuth or the azimuths have no mean direction.
    pub azi_deg: Option<f64>,
    /// Circular standard deviation √(−2 ln R) of the azimuths, degrees;
    /// `None` when no usable reading has an azimuth.
    pub azi_std_deg: Option<f64>,
    /// Largest minus smallest md of the usable readings.
    pub md_spread: f64,
    /// Usable readings that entered the means.
    pub count: usize,
    /// Readings screened out (`excluded`).
    pub excluded: usize,
}

impl<K> ReducedStation<K> {
    /// The station for [`crate::minimum_curvature`]. Where the azimuth is
    /// undefined (vertical) it is 0°: at zero inclination the position does
    /// not depend on it.
    ///
    /// ```
    /// use magfix_survey::{reduce_stations, Reading};
    /// let r = Reading { station: 1u8, md: 5.0, inc_deg: 0.0, azi_deg: None, excluded: false };
    /// let s = reduce_stations(&[r])?.stations[0].station();
    /// assert_eq!((s.md, s.inc_deg, s.azi_deg), (5.0, 0.0, 0.0));
    /// # Ok::<(), magfix_survey::SurveyError>(())
    /// ```
    pub fn station(&self) -> Station {
        Station::new(self.md, self.inc_deg, self.azi_deg.unwrap_or(0.0))
    }
}

/// A station every reading of which was screened out.
///
/// ```
/// use magfix_survey::{reduce_stations, Reading};
/// let r = Reading { station: 'a', md: 5.0, inc_deg: 1.0, azi_deg: Some(2.0), excluded: true };
/// let out = reduce_stations(&[r])?;
/// assert!(out.stations.is_empty());
/// assert_eq!(out.unusable[0].readings, 1);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnusableStation<K> {
    /// The station key.
    pub station: K,
    /// Index of its first reading in the input.
    pub first_reading: usize,
    /// How many readings it had (all excluded).
    pub readings: usize,
}

/// Result of [`reduce_stations`]: the usable stations in md order, and the
/// stations with no usable reading (kept, in order of first appearance).
///
/// ```
/// let r: magfix_survey::StationReduction<u32> = Default::default();
/// assert!(r.stations.is_empty() && r.unusable.is_empty());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StationReduction<K> {
    /// Usable stations sorted by md (ties keep their order of appearance).
    pub stations: Vec<ReducedStation<K>>,
    /// Stations whose readings were all excluded.
    pub unusable: Vec<UnusableStation<K>>,
}

impl<K> Default for StationReduction<K> {
    fn default() -> Self {
        Self {
            stations: Vec::new(),
            unusable: Vec::new(),
        }
    }
}

#[derive(Default)]
struct Acc {
    first: usize,
    md: Mean,
    md_min: f64,
    md_max: f64,
    inc: Vec<f64>,
    azi: CircularMean,
    excluded: usize,
}

/// Reduces repeated readings of a station to one station: mean md, mean
/// inclination with its standard deviation, circular mean azimuth with its
/// circular standard deviation, and the count. Readings are grouped by
/// `station` key wherever they appear; excluded (noise) readings are
/// counted but do not enter the means. Non-finite md or inclination of a
/// usable reading is an error naming its index (a non-finite azimuth
/// likewise; `None` is the way to say "undefined").
///
/// ```
/// use magfix_survey::{reduce_stations, Reading};
/// let r = |st: u32, md: f64, inc: f64, azi: f64, excluded: bool|
///     Reading { station: st, md, inc_deg: inc, azi_deg: Some(azi), excluded };
/// let out = reduce_stations(&[
///     r(2, 200.0, 20.0, 10.0, false),
///     r(1, 100.0, 10.0, 350.0, false),
///     r(1, 100.0, 12.0, 10.0, false),
///     r(1, 100.0, 80.0, 200.0, true), // a spike, screened out
/// ])?;
/// assert_eq!(out.stations.len(), 2);
/// let s1 = &out.stations[0]; // sorted by md
/// assert_eq!((s1.station, s1.count, s1.excluded), (1, 2, 1));
/// assert!((s1.inc_deg - 11.0).abs() < 1e-12);
/// assert!((s1.inc_std_deg - 2f64.sqrt()).abs() < 1e-12);
/// assert!(s1.azi_deg.unwrap() < 1e-9 || s1.azi_deg.unwrap() > 360.0 - 1e-9);
/// # Ok::<(), magfix_survey::SurveyError>(())
/// ```
pub fn reduce_stations<K: Clone + Eq + Hash>(
    readings: &[Reading<K>],
) -> Result<StationReduction<K>, SurveyError> {
    let mut index: HashMap<K, usize> = HashMap::new();
    let mut accs: Vec<(K, Acc)> = Vec::new();
    for (i, r) in readings.iter().enumerate() {
        let slot = *index.entry(r.station.clone()).or_insert_with(|| {
            accs.push((
                r.station.clone(),
                Acc {
                    first: i,
                    md_min: f64::INFINITY,
                    md_max: f64::NEG_INFINITY,
                    ..Acc::default()
                },
            ));
            accs.len() - 1
        });
        let acc = &mut accs[slot].1;
        if r.excluded {
            acc.excluded += 1;
            continue;
        }
        for (v, field) in [
            (r.md, StationField::Md),
            (r.inc_deg, StationField::Inclination),
        ] {
            if !v.is_finite() {
                return Err(SurveyError::NotFinite { index: i, field });
            }
        }
        if let Some(a) = r.azi_deg {
            if !a.is_finite() {
                return Err(SurveyError::NotFinite {
                    index: i,
                    field: StationField::Azimuth,
                });
            }
            acc.azi.add(a);
        }
        if !(0.0..=180.0).contains(&r.inc_deg) {
            return Err(SurveyError::InclinationOutOfRange {
                index: i,
                inc_deg: r.inc_deg,
            });
        }
        acc.md.add(r.md);
        acc.md_min = acc.md_min.min(r.md);
        acc.md_max = acc.md_max.max(r.md);
        acc.inc.push(r.inc_deg);
    }
    let mut out = StationReduction::default();
    for (station, acc) in accs {
        let Some(md) = acc.md.mean() else {
            out.unusable.push(UnusableStation {
                station,
                first_reading: acc.first,
                readings: acc.excluded,
            });
            continue;
        };
        let n = acc.inc.len();
        let mut m = Mean::default();
        acc.inc.iter().for_each(|&x| m.add(x));
        let inc_mean = m.mean().unwrap_or(0.0);
        let inc_std_deg = if n > 1 {
            let ss: f64 = acc.inc.iter().map(|x| (x - inc_mean).powi(2)).sum();
            (ss / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        out.stations.push(ReducedStation {
            station,
            first_reading: acc.first,
            md,
            inc_deg: inc_mean,
            inc_std_deg,
            azi_deg: acc.azi.mean_deg(),
            azi_std_deg: acc.azi.std_deg(),
            md_spread: acc.md_max - acc.md_min,
            count: n,
            excluded: acc.excluded,
        });
    }
    out.stations.sort_by(|a, b| a.md.total_cmp(&b.md));
    Ok(out)
}
