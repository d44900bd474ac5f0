//! The added columns of `magfix correct` as typed columns rather than text:
//! what the row writer formats, before formatting. For callers that hand
//! the rows on as arrays (the Python binding's data frames).

use super::{NonFiniteCell, non_finite_cell, qc_cell};
use magfix::RowResult;
use std::collections::HashMap;

/// The added columns of a run, one entry per row pushed, in
/// [`super::ADDED_COLUMNS`] order: the same values the CSV writer formats, as
/// `f64` (an empty cell — an azimuth left undefined, a true or grid
/// azimuth without declination or convergence — is NaN; no other value is
/// NaN or infinite: [`AddedColumns::push`] refuses such a row as the
/// writer does), `noise` as `bool`, `cluster` as an `Option`, and `qc` as
/// codes into its distinct texts (`-1` for an empty cell; a survey has few
/// distinct texts, so a caller makes one string of each).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// use magfix::core::{Sample, SurveyRecord, Vector3};
/// use magfix_cli::output::AddedColumns;
/// let rec = SurveyRecord { row: 0, station: None, md: None,
///     sample: Sample::new(Vector3::new(0.0, -0.5, 0.75f64.sqrt()), Vector3::new(0.0, 20_000.0, 40_000.0)) };
/// let out = correct_group("", &[rec], &CorrectOptions { method: Method::None, ..Default::default() })?;
/// let mut cols = AddedColumns::with_capacity(1);
/// cols.push(&out.rows[0])?;
/// assert!((cols.inc_deg[0] - 30.0).abs() < 1e-9);
/// // No declination: the true azimuth's cell is empty.
/// assert!(cols.azi_true_deg[0].is_nan());
/// assert_eq!((cols.noise[0], cols.cluster[0], cols.qc_codes[0]), (false, None, -1));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AddedColumns {
    /// `inc_deg`.
    pub inc_deg: Vec<f64>,
    /// `azi_raw_deg` (NaN: empty).
    pub azi_raw_deg: Vec<f64>,
    /// `azi_deg` (NaN: empty).
    pub azi_deg: Vec<f64>,
    /// `azi_true_deg` (NaN: empty).
    pub azi_true_deg: Vec<f64>,
    /// `azi_grid_deg` (NaN: empty).
    pub azi_grid_deg: Vec<f64>,
    /// `azi_sigma_deg` (NaN: empty, no σ stated).
    pub azi_sigma_deg: Vec<f64>,
    /// `gtf_deg`.
    pub gtf_deg: Vec<f64>,
    /// `bx_corr`, nT.
    pub bx_corr: Vec<f64>,
    /// `by_corr`, nT.
    pub by_corr: Vec<f64>,
    /// `bz_corr`, nT.
    pub bz_corr: Vec<f64>,
    /// `g_total`, in the input's G unit.
    pub g_total: Vec<f64>,
    /// `b_total`, nT.
    pub b_total: Vec<f64>,
    /// `dip_deg`.
    pub dip_deg: Vec<f64>,
    /// `noise`.
    pub noise: Vec<bool>,
    /// `cluster` (`None`: empty, no screening ran).
    pub cluster: Vec<Option<i32>>,
    /// `qc`: index into [`AddedColumns::qc_texts`], `-1` for an empty cell.
    pub qc_codes: Vec<i32>,
    /// The distinct `qc` texts, in order of first appearance.
    pub qc_texts: Vec<String>,
    qc_index: HashMap<String, i32>,
}

impl AddedColumns {
    /// Empty columns with room for `n` rows.
    ///
    /// ```
    /// let c = magfix_cli::output::AddedColumns::with_capacity(10);
    /// assert!(c.is_empty());
    /// ```
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Self {
            inc_deg: v(),
            azi_raw_deg: v(),
            azi_deg: v(),
            azi_true_deg: v(),
            azi_grid_deg: v(),
            azi_sigma_deg: v(),
            gtf_deg: v(),
            bx_corr: v(),
            by_corr: v(),
            bz_corr: v(),
            g_total: v(),
            b_total: v(),
            dip_deg: v(),
            noise: Vec::with_capacity(n),
            cluster: Vec::with_capacity(n),
            qc_codes: Vec::with_capacity(n),
            qc_texts: Vec::new(),
            qc_index: HashMap::new(),
        }
    }

    /// Rows pushed.
    ///
    /// ```
    /// assert_eq!(magfix_cli::output::AddedColumns::default().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.inc_deg.len()
    }

    /// `true` before the first row.
    ///
    /// ```
    /// assert!(magfix_cli::output::AddedColumns::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.inc_deg.is_empty()
    }

    /// Appends one row's cells. A row holding a value that is not finite is
    /// refused, as by the CSV writer, and nothing of it is appended.
    ///
    /// ```
    /// use magfix::{correct_group, CorrectOptions, Method};
    /// use magfix::core::{Sample, SurveyRecord, Vector3};
    /// use magfix_cli::output::AddedColumns;
    /// let rec = SurveyRecord { row: 0, station: None, md: None,
    ///     sample: Sample::new(Vector3::new(0.0, 0.0, 1.0), Vector3::new(2e4, 0.0, 4e4)) };
    /// let mut row = correct_group("", &[rec], &CorrectOptions { method: Method::None, ..Default::default() })?.rows.remove(0);
    /// row.b_total = f64::INFINITY;
    /// let mut cols = AddedColumns::default();
    /// assert_eq!(cols.push(&row).unwrap_err().column, "b_total");
    /// assert!(cols.is_empty());
    /// # Ok::<(), magfix::PipelineError>(())
    /// ```
    pub fn push(&mut self, r: &RowResult) -> Result<(), NonFiniteCell> {
        if let Some(cell) = non_finite_cell(r) {
            return Err(cell);
        }
        let opt = |v: Option<f64>| v.unwrap_or(f64::NAN);
        self.inc_deg.push(r.inc_deg);
        self.azi_raw_deg.push(opt(r.azi_raw_deg));
        self.azi_deg.push(opt(r.azi_deg));
        self.azi_true_deg.push(opt(r.azi_true_deg));
        self.azi_grid_deg.push(opt(r.azi_grid_deg));
        self.azi_sigma_deg.push(opt(r.azi_sigma_deg));
        self.gtf_deg.push(r.gtf_deg);
        self.bx_corr.push(r.b_corr.x);
        self.by_corr.push(r.b_corr.y);
        self.bz_corr.push(r.b_corr.z);
        self.g_total.push(r.g_total);
        self.b_total.push(r.b_total);
        self.dip_deg.push(r.dip_deg);
        self.noise.push(r.noise);
        self.cluster.push(r.cluster);
        let code = match qc_cell(r) {
            None => -1,
            Some(text) => match self.qc_index.get(text.as_ref()) {
                Some(&c) => c,
                None => {
                    let c = i32::try_from(self.qc_texts.len()).unwrap_or(i32::MAX);
                    self.qc_texts.push(text.to_string());
                    self.qc_index.insert(text.into_owned(), c);
                    c
                }
            },
        };
        self.qc_codes.push(code);
        Ok(())
    }
}
