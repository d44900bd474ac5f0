//! Running the methods on a group and keeping what the figures draw:
//! deterministic decimation, station aggregates, truth comparisons.
//!
//! Nothing here is a correction: every corrected value comes from
//! [`magfix::correct_group`]. What is chosen here is presentation — which
//! points to draw, which rows make a station — and the statistics of them
//! (per-station circular and plain means, quantiles, toolface sectors, the
//! azimuth error against the truth the input carries) come from
//! [`magfix_core::stats`].

use super::data::{GroupData, ReportInput, XAxis};
use super::error::ReportError;
use magfix::{CorrectOptions, GroupSummary, Method, RowResult, correct_group};
use magfix_core::SurveyRecord;
use magfix_core::stats::{
    CircularMean, ErrorStats, Mean, Residuals, occupied_sectors, quantile_sorted,
};

/// Inclination spread (5–95 % range, degrees) up to which a group counts as
/// a rotation test: the paper's experiment holds inclination fixed.
const ROTATION_MAX_INC_SPREAD_DEG: f64 = 3.0;
/// Toolface sectors (of 12 × 30°) a rotation test must occupy.
const ROTATION_MIN_SECTORS: usize = 9;

/// Indices `⌊k·n/cap⌋`, k = 0..cap: an even, deterministic subset of `0..n`
/// in order (all of them when `n ≤ cap`).
pub(crate) fn stride(n: usize, cap: usize) -> Vec<usize> {
    if n <= cap {
        return (0..n).collect();
    }
    (0..cap)
        .map(|k| ((k as u128 * n as u128) / cap as u128) as usize)
        .collect()
}

/// `x` wrapped to [−180, 180) ([`magfix_core::stats::wrap180_deg`]).
pub(crate) use magfix_core::stats::wrap180_deg as wrap180;

/// Largest station id, beyond the number of records, for which stations are
/// looked up in a table indexed by id (the CLI assigns dense ids 0, 1, …
/// per group); sparser ids (a library caller's) go through an ordered map.
/// The same rule as the facade's station scatter (`src/methods.rs`).
const DENSE_ID_SLACK: usize = 1024;

/// Station id → dense index, in order of first appearance: a table indexed
/// by id when the ids are dense, an ordered map otherwise, so that memory
/// follows the number of stations, not the largest id.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct StationIndex {
    table: Vec<u32>,
    map: std::collections::BTreeMap<u32, u32>,
    dense: bool,
    n: usize,
}

impl StationIndex {
    /// Indexes the stations of `records` (records without one are skipped).
    pub(crate) fn new(records: &[SurveyRecord]) -> Self {
        let max_id = records.iter().filter_map(|r| r.station).max();
        let dense =
            max_id.is_some_and(|m| (m as usize) < records.len().saturating_add(DENSE_ID_SLACK));
        let mut ix = StationIndex {
            table: if dense {
                vec![u32::MAX; max_id.map_or(0, |m| m as usize + 1)]
            } else {
                Vec::new()
            },
            map: Default::default(),
            dense,
            n: 0,
        };
        for id in records.iter().filter_map(|r| r.station) {
            let next = ix.n as u32;
            let slot = if dense {
                &mut ix.table[id as usize]
            } else {
                ix.map.entry(id).or_insert(u32::MAX)
            };
            if *slot == u32::MAX {
                *slot = next;
                ix.n += 1;
            }
        }
        ix
    }

    /// The dense index of station `id`.
    pub(crate) fn get(&self, id: u32) -> Option<usize> {
        let k = if self.dense {
            *self.table.get(id as usize)?
        } else {
            *self.map.get(&id)?
        };
        (k != u32::MAX).then_some(k as usize)
    }

    /// Distinct stations.
    pub(crate) fn len(&self) -> usize {
        self.n
    }
}

/// What the x axis of figures 5 and 6 shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum XKind {
    /// Gravity toolface, degrees.
    Toolface,
    /// Measured depth (file units).
    Md,
    /// Data row (1-based) or station order.
    Row,
}

/// The group's layout: rotation test or well, and why.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    pub rotation: bool,
    pub x: XKind,
    pub why: String,
}

/// The points of figures 5 and 6: stations (per-station means) or samples.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Units {
    pub by_station: bool,
    /// x of every drawn unit, ascending.
    pub x: Vec<f64>,
    /// The group's stations (by station).
    stations: StationIndex,
    /// Dense station index → drawn unit (by station).
    station_unit: Vec<Option<u32>>,
    /// Record index of each drawn unit (by sample).
    sample_rows: Vec<usize>,
    /// Stations or samples in the group.
    pub n_total: usize,
}

impl Units {
    fn unit_of(&self, station: Option<u32>) -> Option<usize> {
        if self.by_station {
            station
                .and_then(|s| self.stations.get(s))
                .and_then(|k| self.station_unit.get(k).copied().flatten())
                .map(|u| u as usize)
        } else {
            None
        }
    }
}

/// Values of one run at the drawn units.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct UnitVals {
    pub azi: Vec<Option<f64>>,
    pub b_total: Vec<Option<f64>>,
    pub dip: Vec<Option<f64>>,
}

/// A screened-out sample kept for drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NoisePt {
    pub raw: (f64, f64),
    pub corr: (f64, f64),
    pub kind: &'static str,
}

/// Screening against the truth's outlier kinds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Confusion {
    /// Truth outliers flagged.
    pub hit: usize,
    /// Truth outliers not flagged.
    pub missed: usize,
    /// Clean rows flagged.
    pub false_flags: usize,
}

/// Azimuth error against the truth, degrees (RMS, largest, mean, count).
pub(crate) type AziError = ErrorStats;

/// What is kept of one method's outcome.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Extract {
    pub summary: GroupSummary,
    /// Corrected (Bx, By) at the selected samples.
    pub sel_corr: Vec<(f64, f64)>,
    /// Noise kind at the selected samples.
    pub sel_kind: Vec<Option<&'static str>>,
    /// Screened-out samples kept for drawing (capped).
    pub noise: Vec<NoisePt>,
    /// Screened-out samples in all, by kind.
    pub noise_by_kind: Vec<(&'static str, usize)>,
    pub n_noise: usize,
    pub units: UnitVals,
    pub azi_error: Option<AziError>,
    pub confusion: Option<Confusion>,
    /// Rows with an undefined corrected azimuth.
    pub n_azi_undefined: usize,
    /// A well's trajectory from this run's azimuths (stations reduced from
    /// the rows the method kept, minimum curvature from a vertical tie-on
    /// at md 0, true azimuths when the declination is known), or why there
    /// is none; `None` for a rotation test or without md.
    pub track: Option<Result<super::track::Track, String>>,
    /// The md of each MSA station (`summary.msa.stations`, same order),
    /// from its first record; empty without MSA.
    pub msa_station_md: Vec<Option<f64>>,
}

/// One method run on a group.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Run {
    pub method: Method,
    /// The extract, or why the method refused the group.
    pub outcome: Result<Extract, String>,
}

/// Truth of a group, as drawn.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct TruthView {
    pub azi_column: Option<String>,
    pub kind_column: Option<String>,
    pub kind_names: Vec<String>,
    /// Truth kind at the selected samples (when kinds are known).
    pub sel_kind: Vec<Option<u16>>,
    /// Truth outliers kept for drawing (capped): raw (Bx, By), kind.
    pub outliers: Vec<((f64, f64), u16)>,
    pub n_outliers: usize,
    pub n_outliers_by_kind: Vec<usize>,
    /// True azimuth at the drawn units.
    pub unit_azi: Vec<Option<f64>>,
    /// Error of the noise-floor azimuth against the truth, and its column.
    pub floor_error: Option<(String, AziError)>,
}

/// Everything the HTML of one group needs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct GroupReport {
    pub label: String,
    pub n_samples: usize,
    pub n_stations: usize,
    /// Station labels by station id (as the file writes them), to name
    /// the stations a summary refers to by id.
    pub station_labels: Vec<String>,
    pub layout: Layout,
    /// Raw (Bx, By) at the selected samples.
    pub sel_raw: Vec<(f64, f64)>,
    pub units: Units,
    /// Runs in the order of [`ReportInput::methods`] (`none` first).
    pub runs: Vec<Run>,
    /// Index in `runs` of the requested method.
    pub primary: usize,
    pub truth: TruthView,
    /// The cap on noise points drawn.
    pub noise_cap: usize,
    /// Standard deviations of the trajectory's ellipses.
    pub sigma: f64,
    /// The report's notes on the group ([`GroupData::notes`]).
    pub notes: Vec<String>,
}

impl GroupReport {
    /// The requested run.
    pub(crate) fn primary(&self) -> &Run {
        &self.runs[self.primary]
    }

    /// The first successful run (requested first, then the others in order)
    /// whose summary has what `pick` looks for.
    pub(crate) fn provider<T>(
        &self,
        pick: impl Fn(&GroupSummary) -> Option<&T>,
    ) -> Option<(&Run, &Extract, &T)> {
        let order = std::iter::once(self.primary)
            .chain((0..self.runs.len()).filter(|&i| i != self.primary));
        for i in order {
            let run = &self.runs[i];
            if let Ok(e) = &run.outcome {
                if let Some(t) = pick(&e.summary) {
                    return Some((run, e, t));
                }
            }
        }
        None
    }
}

fn percentile_range(mut v: Vec<f64>, lo: f64, hi: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    match (quantile_sorted(&v, lo), quantile_sorted(&v, hi)) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}

/// Decides rotation test or well from the uncorrected rows.
fn classify(g: &GroupData, rows: &[RowResult], choice: XAxis) -> Layout {
    let inc_spread = percentile_range(rows.iter().map(|r| r.inc_deg).collect(), 0.05, 0.95);
    let n_sectors = occupied_sectors(rows.iter().map(|r| r.gtf_deg), 12);
    let mds: Vec<f64> = g.records.iter().filter_map(|r| r.md).collect();
    let md_range = mds
        .iter()
        .copied()
        .fold(None, |acc: Option<(f64, f64)>, m| {
            Some(acc.map_or((m, m), |(a, b)| (a.min(m), b.max(m))))
        });
    let md_varies = md_range.is_some_and(|(a, b)| b > a);
    let rotation = inc_spread <= ROTATION_MAX_INC_SPREAD_DEG
        && n_sectors >= ROTATION_MIN_SECTORS
        && !md_varies;
    let md_text = match md_range {
        None => "no measured depth".to_string(),
        Some((a, b)) if b > a => format!("measured depth {} to {}", fmt_g(a), fmt_g(b)),
        Some((a, _)) => format!("constant measured depth {}", fmt_g(a)),
    };
    let why = format!(
        "inclination spread {inc_spread:.2}° (5–95 %), toolface in {n_sectors} of 12 30° sectors, {md_text}: {}",
        if rotation {
            "a rotation test"
        } else {
            "a well"
        }
    );
    let has_md = !mds.is_empty();
    let x = match choice {
        XAxis::Toolface => XKind::Toolface,
        XAxis::Md if has_md => XKind::Md,
        XAxis::Md | XAxis::Row => XKind::Row,
        XAxis::Auto if rotation => XKind::Toolface,
        XAxis::Auto if has_md => XKind::Md,
        XAxis::Auto => XKind::Row,
    };
    Layout { rotation, x, why }
}

/// A compact number for captions.
pub(crate) fn fmt_g(v: f64) -> String {
    if v.abs() >= 1e9 {
        format!("{v:.3e}")
    } else if v == v.trunc() {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// Chooses the drawn units and their x from the uncorrected rows.
fn build_units(
    g: &GroupData,
    rows: &[RowResult],
    x: XKind,
    cap: usize,
    stations: StationIndex,
) -> Units {
    let n = g.records.len();
    let by_station = n > 0 && g.records.iter().all(|r| r.station.is_some());
    if by_station {
        // Dense indices are in order of first appearance.
        let n_st = stations.len();
        let mut gtf = vec![CircularMean::default(); n_st];
        let mut md = vec![Mean::default(); n_st];
        for (rec, row) in g.records.iter().zip(rows) {
            let Some(s) = rec.station.and_then(|id| stations.get(id)) else {
                continue;
            };
            gtf[s].add(row.gtf_deg);
            if let Some(m) = rec.md {
                md[s].add(m);
            }
        }
        let mut xs: Vec<(f64, usize)> = (0..n_st)
            .map(|s| {
                let v = match x {
                    XKind::Toolface => gtf[s].mean_deg().unwrap_or(0.0),
                    XKind::Md => md[s].mean().unwrap_or(f64::NAN),
                    XKind::Row => (s + 1) as f64,
                };
                (v, s)
            })
            .filter(|(v, _)| v.is_finite())
            .collect();
        xs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let keep = stride(xs.len(), cap);
        let mut station_unit = vec![None; n_st];
        let mut out_x = Vec::with_capacity(keep.len());
        for (u, &k) in keep.iter().enumerate() {
            station_unit[xs[k].1] = Some(u as u32);
            out_x.push(xs[k].0);
        }
        return Units {
            by_station,
            x: out_x,
            stations,
            station_unit,
            sample_rows: Vec::new(),
            n_total: n_st,
        };
    }
    let mut xs: Vec<(f64, usize)> = (0..n)
        .filter_map(|i| {
            let v = match x {
                XKind::Toolface => rows[i].gtf_deg,
                XKind::Md => g.records[i].md?,
                XKind::Row => (g.records[i].row + 1) as f64,
            };
            Some((v, i))
        })
        .collect();
    let n_total = xs.len();
    // Decimate in input order (even over the file), then sort by x.
    let keep = stride(xs.len(), cap);
    let mut kept: Vec<(f64, usize)> = keep.iter().map(|&k| xs[k]).collect();
    xs.clear();
    kept.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    Units {
        by_station: false,
        x: kept.iter().map(|k| k.0).collect(),
        stations: StationIndex::default(),
        station_unit: Vec::new(),
        sample_rows: kept.iter().map(|k| k.1).collect(),
        n_total,
    }
}

/// The truth's azimuths and kinds as drawn.
fn truth_view(g: &GroupData, units: &Units, sel: &[usize], noise_cap: usize) -> TruthView {
    let mut t = TruthView::default();
    if let Some((col, azi)) = &g.truth.azi_deg {
        t.azi_column = Some(col.clone());
        if units.by_station {
            let mut acc = vec![CircularMean::default(); units.x.len()];
            for (i, rec) in g.records.iter().enumerate() {
                if let (Some(u), Some(a)) = (units.unit_of(rec.station), truth_at(azi, i)) {
                    acc[u].add(a);
                }
            }
            t.unit_azi = acc.iter().map(CircularMean::mean_deg).collect();
        } else {
            t.unit_azi = units
                .sample_rows
                .iter()
                .map(|&i| truth_at(azi, i))
                .collect();
        }
    }
    if let Some((col, kinds)) = &g.truth.outlier_kind {
        t.kind_column = Some(col.clone());
        t.kind_names = kinds.names.clone();
        t.sel_kind = sel
            .iter()
            .map(|&i| kinds.per_record.get(i).copied().flatten())
            .collect();
        let idx: Vec<usize> = (0..g.records.len())
            .filter(|&i| kinds.per_record.get(i).copied().flatten().is_some())
            .collect();
        t.n_outliers = idx.len();
        t.n_outliers_by_kind = vec![0; kinds.names.len()];
        for &i in &idx {
            if let Some(Some(k)) = kinds.per_record.get(i) {
                if let Some(c) = t.n_outliers_by_kind.get_mut(*k as usize) {
                    *c += 1;
                }
            }
        }
        t.outliers = stride(idx.len(), noise_cap)
            .into_iter()
            .filter_map(|k| {
                let i = idx[k];
                let b = g.records[i].sample.b;
                kinds.per_record[i].map(|kind| ((b.x, b.y), kind))
            })
            .collect();
    }
    t
}

/// The true value of record `i`: none where the truth has none, or one
/// that is not a finite number (a library caller's; a truth file's cell
/// that is not a finite number is none already), so that no statistic of
/// the truth is NaN.
fn truth_at(values: &[Option<f64>], i: usize) -> Option<f64> {
    values.get(i).copied().flatten().filter(|v| v.is_finite())
}

/// Error of azimuths `azi(i)` against the truth, over the rows the truth
/// calls clean (every row with a true azimuth when kinds are unknown): the
/// same rows for every method.
fn azi_error(g: &GroupData, azi: impl Fn(usize) -> Option<f64>) -> Option<AziError> {
    let (_, truth) = g.truth.azi_deg.as_ref()?;
    let kinds = g.truth.outlier_kind.as_ref().map(|(_, k)| k);
    let mut r = Residuals::default();
    for i in 0..truth.len().min(g.records.len()) {
        let clean = kinds.is_none_or(|k| k.per_record.get(i).copied().flatten().is_none());
        if let (true, Some(a), Some(t)) = (clean, azi(i), truth_at(truth, i)) {
            r.add(wrap180(a - t));
        }
    }
    r.finish()
}

/// Keeps what the figures need of one outcome.
fn extract(
    g: &GroupData,
    summary: GroupSummary,
    rows: &[RowResult],
    raw_method: bool,
    units: &Units,
    sel: &[usize],
    noise_cap: usize,
    well: Option<&magfix_core::Reference>,
    is_well: bool,
    quality: (magfix::survey::ReferenceQuality, bool),
) -> Extract {
    let sel_corr = sel
        .iter()
        .map(|&i| (rows[i].b_corr.x, rows[i].b_corr.y))
        .collect();
    let sel_kind = sel
        .iter()
        .map(|&i| rows[i].noise_kind.map(|k| k.as_str()))
        .collect();
    let noise_idx: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].noise).collect();
    let mut noise_by_kind: Vec<(&'static str, usize)> = Vec::new();
    for &i in &noise_idx {
        let k = rows[i].noise_kind.map_or("unspecified", |k| k.as_str());
        match noise_by_kind.iter_mut().find(|(n, _)| *n == k) {
            Some((_, c)) => *c += 1,
            None => noise_by_kind.push((k, 1)),
        }
    }
    let noise = stride(noise_idx.len(), noise_cap)
        .into_iter()
        .map(|k| {
            let i = noise_idx[k];
            let b = g.records[i].sample.b;
            NoisePt {
                raw: (b.x, b.y),
                corr: (rows[i].b_corr.x, rows[i].b_corr.y),
                kind: rows[i].noise_kind.map_or("unspecified", |k| k.as_str()),
            }
        })
        .collect();
    // Values at the units: per-station means over the rows the method kept
    // (all rows for the raw data), or the selected samples themselves.
    let keep_row = |r: &RowResult| raw_method || !r.noise;
    let units_vals = if units.by_station {
        let m = units.x.len();
        let (mut azi, mut bt, mut dip) = (
            vec![CircularMean::default(); m],
            vec![Mean::default(); m],
            vec![Mean::default(); m],
        );
        for (rec, r) in g.records.iter().zip(rows) {
            let Some(u) = units.unit_of(rec.station) else {
                continue;
            };
            if !keep_row(r) {
                continue;
            }
            let a = if raw_method { r.azi_raw_deg } else { r.azi_deg };
            if let Some(a) = a {
                azi[u].add(a);
            }
            bt[u].add(r.b_total);
            dip[u].add(r.dip_deg);
        }
        UnitVals {
            azi: azi.iter().map(CircularMean::mean_deg).collect(),
            b_total: bt.iter().map(Mean::mean).collect(),
            dip: dip.iter().map(Mean::mean).collect(),
        }
    } else {
        let pick = |f: &dyn Fn(&RowResult) -> Option<f64>| -> Vec<Option<f64>> {
            units
                .sample_rows
                .iter()
                .map(|&i| {
                    if keep_row(&rows[i]) {
                        f(&rows[i])
                    } else {
                        None
                    }
                })
                .collect()
        };
        UnitVals {
            azi: pick(&|r| if raw_method { r.azi_raw_deg } else { r.azi_deg }),
            b_total: pick(&|r| Some(r.b_total)),
            dip: pick(&|r| Some(r.dip_deg)),
        }
    };
    // Against the truth: the azimuth error, and the screening against the
    // truth's outliers.
    let kinds = g.truth.outlier_kind.as_ref().map(|(_, k)| k);
    let azi_error = azi_error(g, |i| {
        let r = rows.get(i)?;
        if raw_method { r.azi_raw_deg } else { r.azi_deg }
    });
    let confusion = match kinds {
        Some(k) if !raw_method => {
            let mut c = Confusion::default();
            for (i, r) in rows.iter().enumerate() {
                let truth_out = k.per_record.get(i).copied().flatten().is_some();
                match (truth_out, r.noise) {
                    (true, true) => c.hit += 1,
                    (true, false) => c.missed += 1,
                    (false, true) => c.false_flags += 1,
                    (false, false) => {}
                }
            }
            Some(c)
        }
        _ => None,
    };
    let n_azi_undefined = rows.iter().filter(|r| r.azi_deg.is_none()).count();
    // Records are in file order within a group: found by their data row.
    let md_of_row = |row: usize| {
        let k = g.records.partition_point(|r| r.row < row);
        g.records.get(k).filter(|r| r.row == row).and_then(|r| r.md)
    };
    let msa_station_md = summary
        .msa
        .as_ref()
        .map(|m| {
            m.stations
                .iter()
                .map(|s| md_of_row(s.first_data_row))
                .collect()
        })
        .unwrap_or_default();
    let track = (is_well && g.records.iter().all(|r| r.md.is_some()) && !g.records.is_empty())
        .then(|| {
            let correction = super::track::correction_of(&summary, raw_method);
            super::track::track(g, rows, raw_method, well, correction, quality)
        });
    Extract {
        track,
        msa_station_md,
        n_noise: noise_idx.len(),
        summary,
        sel_corr,
        sel_kind,
        noise,
        noise_by_kind,
        units: units_vals,
        azi_error,
        confusion,
        n_azi_undefined,
    }
}

/// Runs every method on a group and keeps what the report draws. With
/// shared interference, `shared` is the group's outcome of
/// [`magfix::correct_groups`] (the default method over every group); the
/// other methods correct the group alone.
pub(crate) fn prepare(
    g: &GroupData,
    input: &ReportInput,
    methods: &[Method],
    shared: Option<&magfix::GroupOutcome>,
    progress: &dyn Progress,
) -> Result<GroupReport, ReportError> {
    let cap = input.max_points.max(100);
    let noise_cap = cap / 2;
    let series_cap = (cap / 4).max(50);
    let label = if g.label.is_empty() {
        "(all rows)".to_string()
    } else {
        format!("group {}", g.label)
    };
    let run = |m: Method| {
        let opts = CorrectOptions {
            method: m,
            shared_interference: false,
            ..input.options.clone()
        };
        let out = match shared.filter(|_| m == Method::Auto) {
            Some(o) => Ok(o.clone()),
            None => correct_group(&g.label, &g.records, &opts).map_err(ReportError::from),
        }
        .and_then(|o| {
            // No number of the summary may be shown unless it is finite:
            // checked here, before any is formatted, as `correct` checks
            // the summaries it writes.
            if let Err(e) = crate::output::check_finite(&o.summary) {
                return Err(ReportError::NonFiniteSummary {
                    group: g.label.clone(),
                    method: m,
                    what: match e {
                        crate::output::CheckError::NotFinite(e) => format!(
                            "{} would be {}, not a finite number",
                            e.path.trim_start_matches('.'),
                            e.value
                        ),
                        crate::output::CheckError::Other(m) => m,
                    },
                });
            }
            // The pipeline's contract: one row per record, in order.
            if o.rows.len() == g.records.len() {
                Ok(o)
            } else {
                Err(ReportError::RowCount {
                    group: g.label.clone(),
                    records: g.records.len(),
                    rows: o.rows.len(),
                })
            }
        });
        progress.tick(&format!("{label}: {m}"));
        out
    };
    // The uncorrected run first: it gives the attitude every figure uses.
    let none = run(Method::None)?;
    let layout = classify(g, &none.rows, input.x_axis);
    let stations = StationIndex::new(&g.records);
    let n_stations = stations.len();
    let units = build_units(g, &none.rows, layout.x, series_cap, stations);
    let sel = stride(g.records.len(), cap);
    let sel_raw = sel
        .iter()
        .map(|&i| (g.records[i].sample.b.x, g.records[i].sample.b.y))
        .collect();
    let mut truth = truth_view(g, &units, &sel, noise_cap);
    if let Some((col, floor)) = &g.truth.azi_noise_only_deg {
        truth.floor_error = azi_error(g, |i| truth_at(floor, i)).map(|e| (col.clone(), e));
    }
    let mut runs = Vec::with_capacity(methods.len());
    let mut none = Some(none);
    for &m in methods {
        let outcome = if m == Method::None {
            match none.take() {
                Some(o) => Ok(o),
                None => run(m),
            }
        } else {
            run(m)
        };
        // A non-finite number is refused for the whole report (as
        // `correct` refuses its outputs), not shown as one method's refusal.
        if let Err(e @ ReportError::NonFiniteSummary { .. }) = outcome {
            return Err(e);
        }
        let outcome = outcome
            .map(|o| {
                extract(
                    g,
                    o.summary,
                    &o.rows,
                    m == Method::None,
                    &units,
                    &sel,
                    noise_cap,
                    input.options.reference.as_ref(),
                    !layout.rotation,
                    super::track::reference_quality(&input.options.reference_uncertainty),
                )
            })
            .map_err(|e| {
                // An error about one record names its line, as correct's.
                let why = match input.locate(e) {
                    ReportError::Record(r) => r.to_string(),
                    ReportError::Pipeline(source) => {
                        match crate::run::hint(&source, input.options.reference.is_some()) {
                            Some(h) => format!("{source}; {h}"),
                            None => source.to_string(),
                        }
                    }
                    other => other.to_string(),
                };
                super::text::with_user_label(why, &g.label)
            });
        runs.push(Run { method: m, outcome });
    }
    let primary = runs
        .iter()
        .position(|r| r.method == input.options.method)
        .unwrap_or(0);
    Ok(GroupReport {
        label: g.label.clone(),
        n_samples: g.records.len(),
        n_stations,
        station_labels: g.stations.clone(),
        layout,
        sel_raw,
        units,
        runs,
        primary,
        truth,
        noise_cap,
        sigma: input.sigma,
        notes: g.notes.clone(),
    })
}

/// Progress of a report: one tick per method run on a group.
pub(crate) trait Progress: Sync {
    fn tick(&self, msg: &str);
}

pub(crate) struct NoProgress;
impl Progress for NoProgress {
    fn tick(&self, _: &str) {}
}

impl Progress for indicatif::ProgressBar {
    fn tick(&self, msg: &str) {
        self.set_message(msg.to_string());
        self.inc(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stride_is_even_deterministic_and_capped() {
        assert_eq!(stride(5, 10), vec![0, 1, 2, 3, 4]);
        assert_eq!(stride(10, 4), vec![0, 2, 5, 7]);
        let s = stride(1_000_003, 4000);
        assert_eq!(s.len(), 4000);
        assert!(s.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(s, stride(1_000_003, 4000));
    }

    #[test]
    fn station_index_follows_first_appearance_and_stays_small() {
        use magfix_core::{Sample, Vector3};
        let rec = |row, station| SurveyRecord {
            row,
            station,
            md: None,
            sample: Sample::new(Vector3::z(), Vector3::x()),
        };
        // Dense ids, out of order.
        let recs = [
            rec(0, Some(2)),
            rec(1, Some(0)),
            rec(2, Some(2)),
            rec(3, None),
        ];
        let ix = StationIndex::new(&recs);
        assert_eq!(
            (ix.len(), ix.get(2), ix.get(0), ix.get(1)),
            (2, Some(0), Some(1), None)
        );
        assert!(ix.dense);
        // Ids near u32::MAX: a map, not a table of 4 billion slots.
        let recs = [
            rec(0, Some(u32::MAX)),
            rec(1, Some(u32::MAX - 7)),
            rec(2, Some(u32::MAX)),
        ];
        let ix = StationIndex::new(&recs);
        assert!(!ix.dense && ix.table.is_empty());
        assert_eq!(
            (ix.len(), ix.get(u32::MAX), ix.get(u32::MAX - 7)),
            (2, Some(0), Some(1))
        );
        assert_eq!(ix.get(5), None);
    }
}
