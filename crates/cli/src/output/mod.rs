//! Writing the `magfix correct` CSV rows; output files ([`Sink`], in
//! `sink.rs`) and the non-finite guards (`finite.rs`) are re-exported here.
//!
//! Every output row is the input row's raw bytes (so carried-through columns
//! are byte-identical, quoting included), the delimiter, then the added
//! columns of `conventions.md` in [`ADDED_COLUMNS`] order. Lines end with LF.
//!
//! Number formats: degrees with 6 decimals, nT with 3, `g_total` with 6; an
//! empty cell where a value is undefined (azimuth of a vertical tool, true or
//! grid azimuth without declination or convergence); `noise` is
//! `true`/`false`; `cluster` is empty when no screening ran. A value that
//! rounds to zero is written without a minus sign, and an azimuth or toolface
//! that would round up to 360 is written as 0 (see [`crate::num`]).
//!
//! ```
//! use magfix_cli::output::ADDED_COLUMNS;
//! assert_eq!(ADDED_COLUMNS[0], "inc_deg");
//! assert_eq!(ADDED_COLUMNS.last(), Some(&"azi_sigma_deg"));
//! ```

use crate::num::{CellSink, RowCells};
use magfix::RowResult;
use magfix::core::QcFlags;
use std::borrow::Cow;

/// The columns `magfix correct` appends, in order. `azi_grid_deg` (grid
/// azimuth: true azimuth minus grid convergence) and `azi_sigma_deg` (the
/// 1σ of `azi_deg` where the method states one per station: MSA,
/// short-collar; empty otherwise) are magfix's additions to the stable
/// list of `conventions.md`.
///
/// ```
/// use magfix_cli::output::{header_line, ADDED_COLUMNS};
/// assert_eq!(ADDED_COLUMNS.len(), 16);
/// assert_eq!(ADDED_COLUMNS[4], "azi_grid_deg");
/// assert_eq!(ADDED_COLUMNS[15], "azi_sigma_deg");
/// let header = header_line(b"gx,gy,gz,bx,by,bz", b';');
/// let expected = format!("gx,gy,gz,bx,by,bz;{}\n", ADDED_COLUMNS.join(";"));
/// assert_eq!(String::from_utf8(header).unwrap(), expected);
/// ```
pub const ADDED_COLUMNS: [&str; 16] = [
    "inc_deg",
    "azi_raw_deg",
    "azi_deg",
    "azi_true_deg",
    "azi_grid_deg",
    "gtf_deg",
    "bx_corr",
    "by_corr",
    "bz_corr",
    "g_total",
    "b_total",
    "dip_deg",
    "noise",
    "cluster",
    "qc",
    "azi_sigma_deg",
];

/// Decimals of angles (degrees).
///
/// ```
/// use magfix_cli::num::fixed;
/// use magfix_cli::output::DEG_DECIMALS;
/// assert_eq!(fixed(33.4349488, DEG_DECIMALS).as_deref(), Some("33.434949"));
/// ```
pub const DEG_DECIMALS: usize = 6;
/// Decimals of magnetic values (nT).
///
/// ```
/// use magfix_cli::num::fixed;
/// use magfix_cli::output::NT_DECIMALS;
/// assert_eq!(fixed(44721.35955, NT_DECIMALS).as_deref(), Some("44721.360"));
/// ```
pub const NT_DECIMALS: usize = 3;
/// Decimals of `g_total`.
///
/// ```
/// use magfix_cli::num::fixed;
/// use magfix_cli::output::G_DECIMALS;
/// assert_eq!(fixed(0.99999949, G_DECIMALS).as_deref(), Some("0.999999"));
/// ```
pub const G_DECIMALS: usize = 6;

/// The output header: the input header's raw bytes and the added columns.
///
/// ```
/// let h = magfix_cli::output::header_line(b"gx,gy,gz,bx,by,bz", b',');
/// assert!(h.starts_with(b"gx,gy,gz,bx,by,bz,inc_deg,azi_raw_deg,"));
/// assert!(h.ends_with(b",qc,azi_sigma_deg\n"));
/// ```
pub fn header_line(raw_header: &[u8], delimiter: u8) -> Vec<u8> {
    let mut out = raw_header.to_vec();
    for c in ADDED_COLUMNS {
        out.push(delimiter);
        out.extend_from_slice(c.as_bytes());
    }
    out.push(b'\n');
    out
}

#[inline(always)]
fn push_opt_angle(out: &mut impl CellSink, v: Option<f64>) {
    if let Some(v) = v {
        out.angle(v, DEG_DECIMALS);
    }
}

/// A row holding a value that is not a finite number: the formatter
/// refuses it ([`push_row`]), so that no output holds `NaN` or `inf`. The
/// library never gives one for valid input; this is an internal error.
///
/// ```
/// use magfix_cli::output::NonFiniteCell;
/// let e = NonFiniteCell { column: "b_total", value: f64::INFINITY };
/// assert_eq!(e.to_string(), "column 'b_total' would be inf, not a finite number");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("column '{column}' would be {value}, not a finite number")]
pub struct NonFiniteCell {
    /// The added column (one of [`ADDED_COLUMNS`]).
    pub column: &'static str,
    /// The value refused.
    pub value: f64,
}

/// The first added cell of `r` that is not a finite number.
pub(crate) fn non_finite_cell(r: &RowResult) -> Option<NonFiniteCell> {
    let opt = |v: Option<f64>| v.unwrap_or(0.0);
    [
        ("inc_deg", r.inc_deg),
        ("azi_raw_deg", opt(r.azi_raw_deg)),
        ("azi_deg", opt(r.azi_deg)),
        ("azi_true_deg", opt(r.azi_true_deg)),
        ("azi_grid_deg", opt(r.azi_grid_deg)),
        ("azi_sigma_deg", opt(r.azi_sigma_deg)),
        ("gtf_deg", r.gtf_deg),
        ("bx_corr", r.b_corr.x),
        ("by_corr", r.b_corr.y),
        ("bz_corr", r.b_corr.z),
        ("g_total", r.g_total),
        ("b_total", r.b_total),
        ("dip_deg", r.dip_deg),
    ]
    .into_iter()
    .find(|(_, v)| !v.is_finite())
    .map(|(column, value)| NonFiniteCell { column, value })
}

/// Appends one output row: `raw`, then the added cells, then LF. A row
/// holding a non-finite value is refused ([`NonFiniteCell`]) and nothing of
/// it is written; the check costs nothing on the fast path, whose window
/// declines such values anyway.
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// use magfix::core::{Sample, SurveyRecord, Vector3};
/// let rec = SurveyRecord { row: 0, station: None, md: None,
///     sample: Sample::new(Vector3::new(0.0, -0.5, 0.75f64.sqrt()), Vector3::new(0.0, 20_000.0, 40_000.0)) };
/// let out = correct_group("", &[rec], &CorrectOptions { method: Method::None, ..Default::default() })?;
/// let mut line = Vec::new();
/// magfix_cli::output::push_row(&mut line, b"x", &out.rows[0], b',').unwrap();
/// // Inclination 30°, heading north, toolface 0; no reference: no true
/// // azimuth and an empty qc cell; no screening: an empty cluster cell.
/// assert_eq!(
///     String::from_utf8(line).unwrap(),
///     "x,30.000000,0.000000,0.000000,,,0.000000,0.000,20000.000,40000.000,1.000000,44721.360,33.434949,false,,,\n"
/// );
/// // A NaN is never written: the row is refused, naming the column.
/// let mut bad = out.rows[0].clone();
/// bad.dip_deg = f64::NAN;
/// let mut line = Vec::new();
/// let err = magfix_cli::output::push_row(&mut line, b"x", &bad, b',').unwrap_err();
/// assert_eq!((err.column, line.len()), ("dip_deg", 0));
/// # Ok::<(), magfix::PipelineError>(())
/// ```
#[inline]
pub fn push_row(out: &mut Vec<u8>, raw: &[u8], r: &RowResult, d: u8) -> Result<(), NonFiniteCell> {
    // Everything up to the `qc` cell, in one go on any sink.
    #[inline(always)]
    fn cells(out: &mut impl CellSink, r: &RowResult, d: u8) {
        out.byte(d);
        out.fixed(r.inc_deg, DEG_DECIMALS);
        out.byte(d);
        push_opt_angle(out, r.azi_raw_deg);
        out.byte(d);
        push_opt_angle(out, r.azi_deg);
        out.byte(d);
        push_opt_angle(out, r.azi_true_deg);
        out.byte(d);
        push_opt_angle(out, r.azi_grid_deg);
        out.byte(d);
        out.angle(r.gtf_deg, DEG_DECIMALS);
        out.byte(d);
        out.fixed(r.b_corr.x, NT_DECIMALS);
        out.byte(d);
        out.fixed(r.b_corr.y, NT_DECIMALS);
        out.byte(d);
        out.fixed(r.b_corr.z, NT_DECIMALS);
        out.byte(d);
        out.fixed(r.g_total, G_DECIMALS);
        out.byte(d);
        out.fixed(r.b_total, NT_DECIMALS);
        out.byte(d);
        out.fixed(r.dip_deg, DEG_DECIMALS);
        out.byte(d);
        out.bytes(if r.noise { b"true" } else { b"false" });
        out.byte(d);
        if let Some(c) = r.cluster {
            out.int(i64::from(c));
        }
        out.byte(d);
    }
    // The slow path, out of line: the fast one stays small.
    #[cold]
    #[inline(never)]
    fn slow_cells(
        out: &mut Vec<u8>,
        r: &RowResult,
        d: u8,
        row_start: usize,
    ) -> Result<(), NonFiniteCell> {
        if let Some(e) = non_finite_cell(r) {
            out.truncate(row_start);
            return Err(e);
        }
        cells(out, r, d);
        Ok(())
    }
    if let Some(v) = r.azi_sigma_deg.filter(|v| !v.is_finite()) {
        return Err(NonFiniteCell {
            column: "azi_sigma_deg",
            value: v,
        });
    }
    let row_start = out.len();
    out.extend_from_slice(raw);
    // Fast path: all cells into one window reserved for the row; a value
    // the fast path does not handle redoes the row cell by cell.
    let start = out.len();
    let len = RowCells::append_to(out).and_then(|mut w| {
        cells(&mut w, r, d);
        w.len()
    });
    if !RowCells::finish(out, start, len) {
        slow_cells(out, r, d, row_start)?;
    }
    push_qc(out, r, d);
    out.push(d);
    if let Some(s) = r.azi_sigma_deg {
        // Finite (checked above), so the formatter cannot refuse it.
        let _ = crate::num::push_fixed(out, s, DEG_DECIMALS);
    }
    out.push(b'\n');
    Ok(())
}

/// The text of the QC checks alone (`QcFlags`' display: `pass` or the
/// failed checks in the fixed order `g_total;b_total;dip`), without
/// formatting machinery or allocation.
#[inline]
fn checks_text(c: &QcFlags) -> &'static str {
    match (c.g_total, c.b_total, c.dip) {
        (false, false, false) => "pass",
        (true, false, false) => "g_total",
        (false, true, false) => "b_total",
        (false, false, true) => "dip",
        (true, true, false) => "g_total;b_total",
        (true, false, true) => "g_total;dip",
        (false, true, true) => "b_total;dip",
        (true, true, true) => "g_total;b_total;dip",
    }
}

#[inline]
fn push_text_cell(out: &mut Vec<u8>, text: &str, d: u8) {
    if text
        .bytes()
        .any(|b| b == d || b == b'"' || b == b'\n' || b == b'\r')
    {
        out.push(b'"');
        out.extend_from_slice(text.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(text.as_bytes());
    }
}

/// The text of a row's `qc` cell: `None` for an empty cell (no reference
/// to check against and no note), else `pass` or the failed checks and
/// notes joined by `;`. Borrowed (no allocation) when there are no notes.
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// use magfix::core::{Reference, Sample, SurveyRecord, Vector3};
/// let rec = SurveyRecord { row: 0, station: None, md: None,
///     sample: Sample::new(Vector3::new(0.0, -0.5, 0.75f64.sqrt()), Vector3::new(0.0, 20_000.0, 40_000.0)) };
/// let none = CorrectOptions { method: Method::None, ..Default::default() };
/// let out = correct_group("", &[rec.clone()], &none)?;
/// assert_eq!(magfix_cli::output::qc_cell(&out.rows[0]), None);
/// let checked = CorrectOptions { reference: Some(Reference::new(44_721.36, 33.43)?), ..none };
/// let out = correct_group("", &[rec], &checked)?;
/// assert_eq!(magfix_cli::output::qc_cell(&out.rows[0]).as_deref(), Some("pass"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[inline]
pub fn qc_cell(r: &RowResult) -> Option<Cow<'static, str>> {
    let q = &r.qc;
    if q.notes.is_empty() {
        // The common case: the checks alone (or nothing without a reference).
        return q.checks.as_ref().map(|c| Cow::Borrowed(checks_text(c)));
    }
    Some(Cow::Owned(q.to_string()))
}

#[inline]
fn push_qc(out: &mut Vec<u8>, r: &RowResult, d: u8) {
    if let Some(text) = qc_cell(r) {
        push_text_cell(out, &text, d);
    }
}

mod columns;
mod finite;
mod sink;

pub use columns::*;
pub use finite::*;
pub use sink::*;

#[cfg(test)]
mod tests {
    use super::*;
    use magfix::{RowNotes, RowQc};

    /// serde_json writes a non-finite float as `null`, silently (a summary
    /// field that is `null` because it is unknown reads the same): the
    /// summary writer refuses it instead, naming the field.
    #[test]
    fn a_non_finite_summary_value_is_refused_not_written_as_null() {
        use magfix::core::{Sample, SurveyRecord, Vector3};
        use magfix::{CorrectOptions, Method, correct_group};
        let rec = SurveyRecord {
            row: 0,
            station: None,
            md: None,
            sample: Sample::new(
                Vector3::new(0.0, -0.5, 0.75f64.sqrt()),
                Vector3::new(0.0, 20_000.0, 40_000.0),
            ),
        };
        let opts = CorrectOptions {
            method: Method::None,
            ..Default::default()
        };
        let mut summary = correct_group("g", &[rec], &opts).unwrap().summary;
        let good = to_json_checked(&[&summary]).unwrap();
        assert_eq!(
            good,
            [
                serde_json::to_vec_pretty(&[&summary]).unwrap(),
                b"\n".to_vec()
            ]
            .concat()
        );
        assert!(
            String::from_utf8(good)
                .unwrap()
                .contains("\"azimuth_sigma_deg\": null")
        );
        summary.azimuth_sigma_deg = Some(f64::NAN);
        // What serde_json alone would do: the same `null` as "unknown".
        assert!(
            serde_json::to_string(&summary)
                .unwrap()
                .contains("\"azimuth_sigma_deg\":null")
        );
        let err = to_json_checked(&[&summary]).unwrap_err();
        let JsonError::NotFinite(e) = &err else {
            panic!("{err}")
        };
        assert_eq!(e.path, "[0].azimuth_sigma_deg");
        assert!(e.value.is_nan());
    }

    #[test]
    fn fast_qc_text_is_the_display() {
        for bits in 0..8u8 {
            let c = QcFlags {
                g_total: bits & 1 != 0,
                b_total: bits & 2 != 0,
                dip: bits & 4 != 0,
            };
            let q = RowQc {
                checks: Some(c),
                notes: RowNotes::default(),
            };
            assert_eq!(checks_text(&c), q.to_string());
        }
    }

    #[test]
    fn a_row_with_a_slow_value_is_written_cell_by_cell() {
        use magfix::core::{Sample, SurveyRecord, Vector3};
        use magfix::{CorrectOptions, Method, correct_group};
        let rec = SurveyRecord {
            row: 0,
            station: None,
            md: None,
            sample: Sample::new(
                Vector3::new(0.0, -0.5, 0.75f64.sqrt()),
                Vector3::new(0.0, 20_000.0, 40_000.0),
            ),
        };
        let opts = CorrectOptions {
            method: Method::None,
            ..Default::default()
        };
        let mut row = correct_group("", &[rec], &opts).unwrap().rows.remove(0);
        let cells = |row: &magfix::RowResult| {
            let mut line = b"before\n".to_vec();
            let r = push_row(&mut line, b"x", row, b',');
            // A refused row leaves the buffer as it was.
            (r, String::from_utf8(line).unwrap())
        };
        // The fast row (the same line as the `push_row` example).
        assert_eq!(
            cells(&row),
            (
                Ok(()),
                "before\nx,30.000000,0.000000,0.000000,,,0.000000,0.000,20000.000,40000.000,\
                 1.000000,44721.360,33.434949,false,,,\n"
                    .to_string()
            )
        );
        // A huge value: the slow path writes the row cell by cell.
        row.b_corr.y = -1e300;
        row.cluster = Some(-1);
        assert_eq!(
            cells(&row).1,
            format!(
                "before\nx,30.000000,0.000000,0.000000,,,0.000000,0.000,{:.3},40000.000,\
                 1.000000,44721.360,33.434949,false,-1,,\n",
                -1e300
            )
        );
        // A non-finite value anywhere: the row is refused, naming the first
        // such column, and nothing of it is written.
        let before = row;
        for (column, set) in [
            (
                "inc_deg",
                &(|r: &mut magfix::RowResult| r.inc_deg = f64::NAN) as &dyn Fn(&mut _),
            ),
            ("azi_true_deg", &|r: &mut magfix::RowResult| {
                r.azi_true_deg = Some(f64::INFINITY)
            }),
            ("azi_sigma_deg", &|r: &mut magfix::RowResult| {
                r.azi_sigma_deg = Some(f64::NAN)
            }),
            ("gtf_deg", &|r: &mut magfix::RowResult| r.gtf_deg = f64::NAN),
            ("bz_corr", &|r: &mut magfix::RowResult| {
                r.b_corr.z = f64::NEG_INFINITY
            }),
            ("dip_deg", &|r: &mut magfix::RowResult| r.dip_deg = f64::NAN),
        ] {
            let mut bad = before;
            set(&mut bad);
            let (r, text) = cells(&bad);
            let e = r.unwrap_err();
            assert_eq!(e.column, column);
            assert!(!e.value.is_finite());
            assert_eq!(text, "before\n");
        }
    }
}
