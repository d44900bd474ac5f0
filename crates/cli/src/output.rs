//! Writing the `magfix correct` CSV and writing files atomically.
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
//! assert_eq!(ADDED_COLUMNS.last(), Some(&"qc"));
//! ```

use crate::num::{CellSink, RowCells};
use magfix::RowResult;
use magfix::core::QcFlags;
use std::io::{self, Seek, Write};
use std::path::{Path, PathBuf};

/// The columns `magfix correct` appends, in order. `azi_grid_deg` (grid
/// azimuth: true azimuth minus grid convergence) is magfix's addition to the
/// stable list of `conventions.md`.
///
/// ```
/// use magfix_cli::output::{header_line, ADDED_COLUMNS};
/// assert_eq!(ADDED_COLUMNS.len(), 15);
/// assert_eq!(ADDED_COLUMNS[4], "azi_grid_deg");
/// let header = header_line(b"gx,gy,gz,bx,by,bz", b';');
/// let expected = format!("gx,gy,gz,bx,by,bz;{}\n", ADDED_COLUMNS.join(";"));
/// assert_eq!(String::from_utf8(header).unwrap(), expected);
/// ```
pub const ADDED_COLUMNS: [&str; 15] = [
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
];

/// Decimals of angles (degrees).
///
/// ```
/// use magfix_cli::num::fixed;
/// use magfix_cli::output::DEG_DECIMALS;
/// assert_eq!(fixed(33.4349488, DEG_DECIMALS), "33.434949");
/// ```
pub const DEG_DECIMALS: usize = 6;
/// Decimals of magnetic values (nT).
///
/// ```
/// use magfix_cli::num::fixed;
/// use magfix_cli::output::NT_DECIMALS;
/// assert_eq!(fixed(44721.35955, NT_DECIMALS), "44721.360");
/// ```
pub const NT_DECIMALS: usize = 3;
/// Decimals of `g_total`.
///
/// ```
/// use magfix_cli::num::fixed;
/// use magfix_cli::output::G_DECIMALS;
/// assert_eq!(fixed(0.99999949, G_DECIMALS), "0.999999");
/// ```
pub const G_DECIMALS: usize = 6;

/// The output header: the input header's raw bytes and the added columns.
///
/// ```
/// let h = magfix_cli::output::header_line(b"gx,gy,gz,bx,by,bz", b',');
/// assert!(h.starts_with(b"gx,gy,gz,bx,by,bz,inc_deg,azi_raw_deg,"));
/// assert!(h.ends_with(b",qc\n"));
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

/// Appends one output row: `raw`, then the added cells, then LF.
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// use magfix::core::{Sample, SurveyRecord, Vector3};
/// let rec = SurveyRecord { row: 0, station: None, md: None,
///     sample: Sample::new(Vector3::new(0.0, -0.5, 0.75f64.sqrt()), Vector3::new(0.0, 20_000.0, 40_000.0)) };
/// let out = correct_group("", &[rec], &CorrectOptions { method: Method::None, ..Default::default() })?;
/// let mut line = Vec::new();
/// magfix_cli::output::push_row(&mut line, b"x", &out.rows[0], b',');
/// // Inclination 30°, heading north, toolface 0; no reference: no true
/// // azimuth and an empty qc cell; no screening: an empty cluster cell.
/// assert_eq!(
///     String::from_utf8(line).unwrap(),
///     "x,30.000000,0.000000,0.000000,,,0.000000,0.000,20000.000,40000.000,1.000000,44721.360,33.434949,false,,\n"
/// );
/// # Ok::<(), magfix::PipelineError>(())
/// ```
#[inline]
pub fn push_row(out: &mut Vec<u8>, raw: &[u8], r: &RowResult, d: u8) {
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
    fn slow_cells(out: &mut Vec<u8>, r: &RowResult, d: u8) {
        cells(out, r, d);
    }
    out.extend_from_slice(raw);
    // Fast path: all cells into one window reserved for the row; a value
    // the fast path does not handle redoes the row cell by cell.
    let start = out.len();
    let len = RowCells::append_to(out).and_then(|mut w| {
        cells(&mut w, r, d);
        w.len()
    });
    if !RowCells::finish(out, start, len) {
        slow_cells(out, r, d);
    }
    push_qc(out, r, d);
    out.push(b'\n');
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

#[inline]
fn push_qc(out: &mut Vec<u8>, r: &RowResult, d: u8) {
    let q = &r.qc;
    if q.notes.is_empty() {
        // The common case: the checks alone (or nothing without a reference).
        if let Some(c) = &q.checks {
            push_text_cell(out, checks_text(c), d);
        }
        return;
    }
    push_text_cell(out, &q.to_string(), d);
}

/// Where output goes: standard output, or a temporary file beside the
/// target that becomes the target only on [`Sink::finish`]. A sink dropped
/// without `finish` deletes its temporary file, so a failed run leaves no
/// partial output file.
///
/// ```
/// use magfix_cli::output::Sink;
/// use std::io::Write;
/// let dir = tempfile::tempdir()?;
/// let target = dir.path().join("out.csv");
/// {
///     let mut sink = Sink::create(Some(&target))?;
///     sink.write_all(b"partial\n")?;
///     // Dropped without `finish` (a failed run): no output file.
/// }
/// assert!(!target.exists());
/// assert_eq!(std::fs::read_dir(dir.path())?.count(), 0);
/// # Ok::<(), std::io::Error>(())
/// ```
pub enum Sink {
    /// Standard output.
    Stdout(io::Stdout),
    /// A temporary file and its final path.
    File {
        /// The temporary file (in the target's directory).
        tmp: tempfile::NamedTempFile,
        /// The final path.
        target: PathBuf,
    },
    /// Discard everything (for commands that only read).
    Null,
}

impl Sink {
    /// Standard output for `None` or `-`, else a temporary file beside `path`.
    ///
    /// ```
    /// use std::io::Write;
    /// let dir = tempfile::tempdir()?;
    /// let target = dir.path().join("out.csv");
    /// let mut sink = magfix_cli::output::Sink::create(Some(&target))?;
    /// sink.write_all(b"a\n")?;
    /// assert!(!target.exists());
    /// sink.finish()?;
    /// assert_eq!(std::fs::read(&target)?, b"a\n");
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn create(path: Option<&Path>) -> io::Result<Sink> {
        match path {
            None => Ok(Sink::Stdout(io::stdout())),
            Some(p) if p.as_os_str() == "-" => Ok(Sink::Stdout(io::stdout())),
            Some(p) => {
                let dir = match p.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let tmp = tempfile::Builder::new()
                    .prefix(".magfix-")
                    .suffix(".tmp")
                    .tempfile_in(&dir)?;
                Ok(Sink::File {
                    tmp,
                    target: p.to_path_buf(),
                })
            }
        }
    }

    /// `true` when the output can be rewound ([`Sink::rewind`]).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// assert!(!Sink::create(None)?.can_rewind());
    /// assert!(!Sink::create(Some("-".as_ref()))?.can_rewind());
    /// assert!(Sink::Null.can_rewind());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn can_rewind(&self) -> bool {
        !matches!(self, Sink::Stdout(_))
    }

    /// Discards everything written so far (temporary files only).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// use std::io::Write;
    /// let dir = tempfile::tempdir()?;
    /// let target = dir.path().join("out.csv");
    /// let mut sink = Sink::create(Some(&target))?;
    /// sink.write_all(b"first try\n")?;
    /// sink.rewind()?;
    /// sink.write_all(b"second\n")?;
    /// sink.finish()?;
    /// assert_eq!(std::fs::read(&target)?, b"second\n");
    /// assert!(Sink::create(None)?.rewind().is_err());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn rewind(&mut self) -> io::Result<()> {
        match self {
            Sink::File { tmp, .. } => {
                let f = tmp.as_file_mut();
                f.set_len(0)?;
                f.rewind()?;
                Ok(())
            }
            Sink::Null => Ok(()),
            Sink::Stdout(_) => Err(io::Error::other("standard output cannot be rewound")),
        }
    }

    /// Flushes, and moves a temporary file to its target (keeping the
    /// permissions of a file it replaces, else read/write for the owner and
    /// readable by others).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// use std::io::Write;
    /// let dir = tempfile::tempdir()?;
    /// let target = dir.path().join("out.csv");
    /// std::fs::write(&target, "old contents\n")?;
    /// let mut sink = Sink::create(Some(&target))?;
    /// sink.write_all(b"new\n")?;
    /// // Until `finish`, the old file is untouched.
    /// assert_eq!(std::fs::read(&target)?, b"old contents\n");
    /// sink.finish()?;
    /// assert_eq!(std::fs::read(&target)?, b"new\n");
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn finish(self) -> io::Result<()> {
        match self {
            Sink::Stdout(mut s) => s.flush(),
            Sink::Null => Ok(()),
            Sink::File { mut tmp, target } => {
                tmp.flush()?;
                let perms = match std::fs::metadata(&target) {
                    Ok(m) => Some(m.permissions()),
                    Err(_) => default_permissions(),
                };
                if let Some(p) = perms {
                    tmp.as_file().set_permissions(p)?;
                }
                tmp.persist(&target).map_err(|e| e.error)?;
                Ok(())
            }
        }
    }
}

#[cfg(unix)]
fn default_permissions() -> Option<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Some(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn default_permissions() -> Option<std::fs::Permissions> {
    None
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Sink::Stdout(s) => s.write(buf),
            Sink::File { tmp, .. } => tmp.write(buf),
            Sink::Null => Ok(buf.len()),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.lock().write_all(buf),
            Sink::File { tmp, .. } => tmp.write_all(buf),
            Sink::Null => Ok(()),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File { tmp, .. } => tmp.flush(),
            Sink::Null => Ok(()),
        }
    }
}

/// Writes `bytes` to `path` atomically (temporary file beside it, renamed on
/// success).
///
/// ```
/// let dir = tempfile::tempdir()?;
/// let p = dir.path().join("s.json");
/// magfix_cli::output::write_atomic(&p, b"[]")?;
/// assert_eq!(std::fs::read(&p)?, b"[]");
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut s = Sink::create(Some(path))?;
    s.write_all(bytes)?;
    s.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use magfix::{RowNotes, RowQc};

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
}
