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
///     "x,30.000000,0.000000,0.000000,,,0.000000,0.000,20000.000,40000.000,1.000000,44721.360,33.434949,false,,\n"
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

/// Where output goes: standard output, a temporary file beside the target
/// that becomes the target only on [`Sink::finish`], or (for a character
/// device or a FIFO) the target itself. A sink dropped without `finish`
/// deletes its temporary file, so a failed run leaves no partial output
/// file.
///
/// What [`Sink::create`] does with each kind of target:
///
/// | target | written to |
/// |---|---|
/// | `None`, `-` | standard output |
/// | a regular file, or nothing yet | a temporary file in the same directory, renamed onto it on `finish` (the old file keeps its permissions) |
/// | a symbolic link | the file it points to, the same way (the link stays a link) |
/// | a character device (`/dev/null`), a FIFO | directly: no temporary file, no rename (nothing to rewind) |
/// | a read-only file (no write permission bit, or not writable by this user) | refused: `PermissionDenied` |
/// | a directory, a block device, a socket | refused |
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
        /// The final path (symbolic links resolved: the file they point to).
        target: PathBuf,
    },
    /// A character device or a FIFO, written directly.
    Direct {
        /// The open target.
        file: std::fs::File,
        /// Its path (symbolic links resolved).
        target: PathBuf,
    },
    /// Discard everything (for commands that only read).
    Null,
}

impl Sink {
    /// Standard output for `None` or `-`; else the target as the table of
    /// [`Sink`] says. A FIFO is opened here, so this waits for its reader.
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
    /// // A directory is not a place to write to.
    /// assert!(magfix_cli::output::Sink::create(Some(dir.path())).is_err());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn create(path: Option<&Path>) -> io::Result<Sink> {
        let p = match path {
            None => return Ok(Sink::Stdout(io::stdout())),
            Some(p) if p.as_os_str() == "-" => return Ok(Sink::Stdout(io::stdout())),
            Some(p) => p,
        };
        let target = resolve_links(p)?;
        match std::fs::metadata(&target) {
            Ok(m) => {
                let ft = m.file_type();
                if ft.is_dir() {
                    return Err(io::Error::new(
                        io::ErrorKind::IsADirectory,
                        "is a directory",
                    ));
                }
                if is_stream_device(&ft) {
                    let file = std::fs::OpenOptions::new().write(true).open(&target)?;
                    return Ok(Sink::Direct { file, target });
                }
                if !ft.is_file() {
                    return Err(io::Error::new(
                        io::ErrorKind::Unsupported,
                        "not a regular file, character device or FIFO (magfix writes only those)",
                    ));
                }
                check_writable(&target, &m)?;
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let tmp = tempfile::Builder::new()
            .prefix(".magfix-")
            .suffix(".tmp")
            .tempfile_in(&dir)?;
        Ok(Sink::File { tmp, target })
    }

    /// `true` when the output can be rewound ([`Sink::rewind`]).
    ///
    /// ```
    /// # use magfix_cli::output::Sink;
    /// assert!(!Sink::create(None)?.can_rewind());
    /// assert!(!Sink::create(Some("-".as_ref()))?.can_rewind());
    /// assert!(Sink::Null.can_rewind());
    /// # #[cfg(unix)]
    /// assert!(!Sink::create(Some("/dev/null".as_ref()))?.can_rewind());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn can_rewind(&self) -> bool {
        matches!(self, Sink::File { .. } | Sink::Null)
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
            Sink::Direct { .. } => Err(io::Error::other(
                "a character device or FIFO cannot be rewound",
            )),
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
            Sink::Direct { mut file, .. } => file.flush(),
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

/// Follows symbolic links from `p` to the path they end at (which need not
/// exist: a dangling link names the file to create). Relative links are
/// resolved against the link's directory.
fn resolve_links(p: &Path) -> io::Result<PathBuf> {
    let mut p = p.to_path_buf();
    // The kernel's own limit (ELOOP after 40 links).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

#[cfg(unix)]
fn is_stream_device(ft: &std::fs::FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    ft.is_char_device() || ft.is_fifo()
}

#[cfg(not(unix))]
fn is_stream_device(_: &std::fs::FileType) -> bool {
    false
}

/// Refuses to replace a file the user could not write in place, as `cp`
/// would: one without any write permission bit (checked on the bits, so
/// that it holds for root too, whom the kernel lets write anything), or one
/// this user cannot open for writing. Nothing is written or truncated.
fn check_writable(target: &Path, m: &std::fs::Metadata) -> io::Result<()> {
    let denied = |why: String| io::Error::new(io::ErrorKind::PermissionDenied, why);
    if m.permissions().readonly() {
        return Err(denied(format!(
            "Permission denied: the file is read-only{}; magfix does not replace it",
            mode_suffix(m)
        )));
    }
    match std::fs::OpenOptions::new().write(true).open(target) {
        Ok(_) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::PermissionDenied => Err(denied(format!(
            "Permission denied: this user cannot write the file{}; magfix does not replace it",
            mode_suffix(m)
        ))),
        Err(e) => Err(e),
    }
}

#[cfg(unix)]
fn mode_suffix(m: &std::fs::Metadata) -> String {
    use std::os::unix::fs::PermissionsExt;
    format!(" (mode {:04o})", m.permissions().mode() & 0o7777)
}

#[cfg(not(unix))]
fn mode_suffix(_: &std::fs::Metadata) -> String {
    String::new()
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
            Sink::Direct { file, .. } => file.write(buf),
            Sink::Null => Ok(buf.len()),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.lock().write_all(buf),
            Sink::File { tmp, .. } => tmp.write_all(buf),
            Sink::Direct { file, .. } => file.write_all(buf),
            Sink::Null => Ok(()),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File { tmp, .. } => tmp.flush(),
            Sink::Direct { file, .. } => file.flush(),
            Sink::Null => Ok(()),
        }
    }
}

/// Writes `bytes` to `path` atomically (temporary file beside it, renamed on
/// success; see [`Sink::create`] for links and special files).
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

/// One file a command reads or writes, for [`check_distinct`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileArg<'a> {
    /// A path as given on the command line (`-` is standard input for an
    /// input, standard output for an output).
    Path(&'a Path),
    /// Standard input.
    Stdin,
    /// Standard output.
    Stdout,
}

impl<'a> FileArg<'a> {
    /// An input argument: `-` is standard input.
    ///
    /// ```
    /// use magfix_cli::output::FileArg;
    /// assert_eq!(FileArg::input("-".as_ref()), FileArg::Stdin);
    /// ```
    pub fn input(p: &'a Path) -> Self {
        if p.as_os_str() == "-" {
            FileArg::Stdin
        } else {
            FileArg::Path(p)
        }
    }

    /// An output argument: absent or `-` is standard output.
    ///
    /// ```
    /// use magfix_cli::output::FileArg;
    /// assert_eq!(FileArg::output(None), FileArg::Stdout);
    /// assert_eq!(FileArg::output(Some("-".as_ref())), FileArg::Stdout);
    /// ```
    pub fn output(p: Option<&'a Path>) -> Self {
        match p {
            Some(p) if p.as_os_str() != "-" => FileArg::Path(p),
            _ => FileArg::Stdout,
        }
    }
}

/// A file of a command with its role, for [`check_distinct`].
#[derive(Debug, Clone)]
pub struct Endpoint<'a> {
    /// How messages name it, e.g. `the input in.csv` or `--summary s.json`.
    pub name: String,
    /// The file.
    pub file: FileArg<'a>,
    /// `true` for a file the command writes.
    pub output: bool,
}

impl<'a> Endpoint<'a> {
    /// An input, named `the input NAME` (or `standard input`).
    ///
    /// ```
    /// use magfix_cli::output::Endpoint;
    /// assert_eq!(Endpoint::input("in.csv".as_ref()).name, "the input in.csv");
    /// assert_eq!(Endpoint::input("-".as_ref()).name, "standard input");
    /// ```
    pub fn input(p: &'a Path) -> Self {
        Self::input_as("the input", p)
    }

    /// An input named `WHAT NAME` (e.g. `the --truth file t.csv`).
    ///
    /// ```
    /// use magfix_cli::output::Endpoint;
    /// assert_eq!(Endpoint::input_as("--truth", "t.csv".as_ref()).name, "--truth t.csv");
    /// ```
    pub fn input_as(what: &str, p: &'a Path) -> Self {
        let file = FileArg::input(p);
        let name = match file {
            FileArg::Path(p) => format!("{what} {}", p.display()),
            _ => "standard input".to_string(),
        };
        Self {
            name,
            file,
            output: false,
        }
    }

    /// An output given by option `flag` (`None` or `-`: standard output).
    ///
    /// ```
    /// use magfix_cli::output::Endpoint;
    /// assert_eq!(Endpoint::output("-o", Some("out.csv".as_ref())).name, "-o out.csv");
    /// assert_eq!(Endpoint::output("-o", None).name, "standard output");
    /// assert_eq!(Endpoint::output("--summary", Some("-".as_ref())).name, "--summary - (standard output)");
    /// ```
    pub fn output(flag: &str, p: Option<&'a Path>) -> Self {
        let file = FileArg::output(p);
        let name = match (file, p) {
            (FileArg::Path(p), _) => format!("{flag} {}", p.display()),
            (_, Some(_)) => format!("{flag} - (standard output)"),
            (_, None) => "standard output".to_string(),
        };
        Self {
            name,
            file,
            output: true,
        }
    }
}

/// Two files of a command that are one file, where one of them is written.
///
/// ```
/// use magfix_cli::output::{check_distinct, Endpoint};
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("in.csv");
/// std::fs::write(&input, "gx,gy,gz,bx,by,bz\n")?;
/// let same = dir.path().join(".").join("in.csv");
/// let err = check_distinct(&[Endpoint::input(&input), Endpoint::output("-o", Some(&same))]).unwrap_err();
/// assert!(err.overwrites_input);
/// assert!(err.to_string().contains("is the same file as the input"));
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", same_file_message(self))]
pub struct SameFile {
    /// The earlier of the two (as [`Endpoint::name`]).
    pub first: String,
    /// The later one (always an output).
    pub second: String,
    /// `true` when `first` is an input.
    pub overwrites_input: bool,
}

fn same_file_message(e: &SameFile) -> String {
    if e.overwrites_input {
        format!(
            "{} is the same file as {}: refusing to overwrite an input (write the output to another file)",
            e.second, e.first
        )
    } else {
        format!(
            "{} and {} are the same file: each output needs a file of its own",
            e.first, e.second
        )
    }
}

/// What identifies a file: its device and inode when it exists, else the
/// path it would be created at (canonical directory and name).
#[derive(Debug, Clone, PartialEq, Eq)]
enum FileKey {
    /// An existing file. Character devices (`/dev/null`, a terminal) may be
    /// shared: nothing kept in them can be overwritten.
    Node { dev: u64, ino: u64, shareable: bool },
    /// A path that does not exist yet.
    New(PathBuf),
}

#[cfg(unix)]
fn node_key(m: &std::fs::Metadata) -> FileKey {
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    FileKey::Node {
        dev: m.dev(),
        ino: m.ino(),
        shareable: m.file_type().is_char_device(),
    }
}

/// The key of a path, following links; `None` when it cannot be known (a
/// missing directory: opening or creating it fails later with its own
/// message).
fn path_key(p: &Path) -> Option<FileKey> {
    #[cfg(unix)]
    if let Ok(m) = std::fs::metadata(p) {
        return Some(node_key(&m));
    }
    #[cfg(not(unix))]
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(FileKey::New(c));
    }
    let real = resolve_links(p).ok()?;
    let name = real.file_name()?;
    let dir = match real.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(FileKey::New(std::fs::canonicalize(dir).ok()?.join(name)))
}

/// The key of standard input or output (`fd` 0 or 1).
#[cfg(unix)]
fn stdio_key(stdout: bool) -> Option<FileKey> {
    use std::os::fd::AsFd;
    let fd = if stdout {
        io::stdout().as_fd().try_clone_to_owned()
    } else {
        io::stdin().as_fd().try_clone_to_owned()
    };
    let m = std::fs::File::from(fd.ok()?).metadata().ok()?;
    Some(node_key(&m))
}

#[cfg(not(unix))]
fn stdio_key(_: bool) -> Option<FileKey> {
    None
}

fn key(f: FileArg) -> Option<FileKey> {
    match f {
        FileArg::Path(p) => path_key(p),
        FileArg::Stdin => stdio_key(false),
        FileArg::Stdout => stdio_key(true),
    }
}

/// Refuses, before anything is read or written, an output that is the same
/// file as an input or as another output: the same device and inode
/// (whatever the spelling: `./in.csv`, a symbolic link, a hard link;
/// standard input or output redirected from or to the file included), or,
/// for outputs that do not exist yet, the same canonical directory and name.
/// Two outputs to standard output clash too. Character devices such as
/// `/dev/null` or a terminal may be shared; inputs may share a file.
///
/// ```
/// use magfix_cli::output::{check_distinct, Endpoint};
/// let dir = tempfile::tempdir()?;
/// let a = dir.path().join("x.csv");
/// let b = dir.path().join(".").join("x.csv");
/// // Neither exists yet, but both would be the same new file.
/// let err = check_distinct(&[Endpoint::output("-o", Some(&a)), Endpoint::output("--summary", Some(&b))]).unwrap_err();
/// assert!(!err.overwrites_input);
/// // Distinct files are fine.
/// let c = dir.path().join("s.json");
/// check_distinct(&[Endpoint::output("-o", Some(&a)), Endpoint::output("--summary", Some(&c))])?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check_distinct(files: &[Endpoint]) -> Result<(), SameFile> {
    let keys: Vec<Option<FileKey>> = files.iter().map(|f| key(f.file)).collect();
    for (j, b) in files.iter().enumerate() {
        for (i, a) in files[..j].iter().enumerate() {
            if !a.output && !b.output {
                continue;
            }
            let both_stdout =
                a.output && b.output && a.file == FileArg::Stdout && b.file == FileArg::Stdout;
            let same = both_stdout
                || match (&keys[i], &keys[j]) {
                    (
                        Some(FileKey::Node {
                            shareable: true, ..
                        }),
                        _,
                    ) => false,
                    (Some(ka), Some(kb)) => ka == kb,
                    _ => false,
                };
            if same {
                // An input is named first.
                let (first, second) = if b.output { (a, b) } else { (b, a) };
                return Err(SameFile {
                    first: first.name.clone(),
                    second: second.name.clone(),
                    overwrites_input: !first.output,
                });
            }
        }
    }
    Ok(())
}

/// A number printed as `NaN` or `inf` in a text output (the HTML report).
///
/// ```
/// use magfix_cli::output::find_non_finite_text;
/// let t = find_non_finite_text("<td>1.5</td>\n<td>-inf</td>").unwrap();
/// assert_eq!((t.line, t.column, t.token.as_str()), (2, 5, "-inf"));
/// // Words holding the letters are not numbers.
/// assert!(find_non_finite_text("information, isNaN(x), Infinity, infinite").is_none());
/// assert!(find_non_finite_text("x=\"NaN\"").is_some());
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{token}' (line {line}, column {column}), a number that is not finite")]
pub struct NonFiniteText {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in bytes).
    pub column: usize,
    /// The token, with its sign.
    pub token: String,
    /// Byte offset of the token (its sign included) in the text.
    pub offset: usize,
}

/// The first `NaN`, `inf` or `-inf` standing alone in `text` (no letter,
/// digit or `_` touching it), as `format!` prints non-finite floats; `None`
/// when there is none. A guard for outputs formatted outside [`crate::num`].
pub fn find_non_finite_text(text: &str) -> Option<NonFiniteText> {
    let b = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut first: Option<(usize, usize)> = None;
    for needle in ["NaN", "inf"] {
        for at in memchr::memmem::find_iter(b, needle.as_bytes()) {
            if first.is_some_and(|(f, _)| f < at) {
                break;
            }
            let end = at + needle.len();
            let alone = (at == 0 || !word(b[at - 1])) && b.get(end).is_none_or(|&c| !word(c));
            if alone {
                let start = if at > 0 && matches!(b[at - 1], b'-' | b'+') {
                    at - 1
                } else {
                    at
                };
                first = Some((start, end));
                break;
            }
        }
    }
    let (start, end) = first?;
    let line_start = memchr::memrchr(b'\n', &b[..start]).map_or(0, |i| i + 1);
    Some(NonFiniteText {
        line: 1 + memchr::memchr_iter(b'\n', &b[..start]).count(),
        column: 1 + start - line_start,
        token: text[start..end].to_string(),
        offset: start,
    })
}

/// A value that is not a finite number inside a JSON document about to be
/// written (the summary): serde_json would write it as `null`, silently, and
/// a `null` also means "not known" in the summary. [`to_json_checked`]
/// refuses it instead, naming where it is.
///
/// ```
/// let e = magfix_cli::output::NonFiniteJson { path: "[0].qc_after.worst_b_nt".into(), value: f64::NAN };
/// assert_eq!(e.to_string(), "[0].qc_after.worst_b_nt would be NaN, not a finite number");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path} would be {value}, not a finite number")]
pub struct NonFiniteJson {
    /// Where: `[index]` for a list element, `.name` for a field.
    pub path: String,
    /// The value refused.
    pub value: f64,
}

/// Serializes `value` as pretty JSON (with a final line break), refusing
/// any float that is not finite ([`NonFiniteJson`]) instead of letting it
/// become `null`. `Option::None` stays `null`.
///
/// ```
/// use magfix_cli::output::to_json_checked;
/// #[derive(serde::Serialize)]
/// struct S { a: f64, b: Option<f64>, c: Vec<[f64; 2]> }
/// let ok = to_json_checked(&S { a: 1.5, b: None, c: vec![[0.0, 1.0]] })?;
/// assert!(String::from_utf8(ok)?.contains("\"b\": null"));
/// let err = to_json_checked(&S { a: 1.0, b: None, c: vec![[0.0, 1.0], [f64::INFINITY, 0.0]] }).unwrap_err();
/// assert_eq!(err.to_string(), "internal error: .c[1][0] would be inf, not a finite number");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn to_json_checked<T: serde::Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, JsonError> {
    check_finite(value).map_err(|e| match e {
        CheckError::NotFinite(e) => JsonError::NotFinite(e),
        CheckError::Other(m) => JsonError::Encode(serde::ser::Error::custom(m)),
    })?;
    let mut out = serde_json::to_vec_pretty(value).map_err(JsonError::Encode)?;
    out.push(b'\n');
    Ok(out)
}

/// Checks that every float `value` serializes is finite (what
/// [`to_json_checked`] does before writing), without writing anything.
///
/// ```
/// use magfix_cli::output::{check_finite, CheckError};
/// assert!(check_finite(&[1.0, 2.0]).is_ok());
/// assert!(check_finite(&(Some(1.0), None::<f64>)).is_ok());
/// let Err(CheckError::NotFinite(e)) = check_finite(&[1.0, f64::NAN]) else { panic!() };
/// assert_eq!(e.path, "[1]");
/// ```
pub fn check_finite<T: serde::Serialize + ?Sized>(value: &T) -> Result<(), CheckError> {
    value
        .serialize(&mut finite::Checker::default())
        .map_err(|e| match e {
            finite::Error::NotFinite(e) => CheckError::NotFinite(e),
            finite::Error::Custom(m) => CheckError::Other(m),
        })
}

/// Errors of [`check_finite`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// A non-finite float.
    #[error(transparent)]
    NotFinite(NonFiniteJson),
    /// The value's own `Serialize` failed.
    #[error("{0}")]
    Other(String),
}

/// Errors of [`to_json_checked`].
#[derive(Debug, thiserror::Error)]
pub enum JsonError {
    /// A non-finite float.
    #[error("internal error: {0}")]
    NotFinite(NonFiniteJson),
    /// serde_json failed.
    #[error("cannot encode JSON")]
    Encode(#[source] serde_json::Error),
}

/// A serializer that writes nothing and only checks every float is finite,
/// tracking the path for the message.
mod finite {
    use super::NonFiniteJson;
    use serde::ser::{self, Serialize};

    #[derive(Debug)]
    pub(super) enum Error {
        NotFinite(NonFiniteJson),
        Custom(String),
    }

    impl std::fmt::Display for Error {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            match self {
                Error::NotFinite(e) => e.fmt(f),
                Error::Custom(m) => f.write_str(m),
            }
        }
    }

    impl std::error::Error for Error {}

    impl ser::Error for Error {
        fn custom<T: std::fmt::Display>(msg: T) -> Self {
            Error::Custom(msg.to_string())
        }
    }

    /// The path so far, as segments (`[3]`, `.name`).
    #[derive(Default)]
    pub(super) struct Checker {
        path: Vec<String>,
        /// Index of the next element of each open sequence.
        index: Vec<usize>,
    }

    impl Checker {
        fn float(&self, v: f64) -> Result<(), Error> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::NotFinite(NonFiniteJson {
                    path: self.path.concat(),
                    value: v,
                }))
            }
        }

        fn nested<T: Serialize + ?Sized>(&mut self, seg: String, v: &T) -> Result<(), Error> {
            self.path.push(seg);
            let r = v.serialize(&mut *self);
            self.path.pop();
            r
        }

        fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            let i = self.index.last_mut().map_or(0, |i| {
                *i += 1;
                *i - 1
            });
            self.nested(format!("[{i}]"), v)
        }

        fn open(&mut self) -> &mut Self {
            self.index.push(0);
            self
        }

        fn close(&mut self) -> Result<(), Error> {
            self.index.pop();
            Ok(())
        }
    }

    impl<'a> ser::Serializer for &'a mut Checker {
        type Ok = ();
        type Error = Error;
        type SerializeSeq = Self;
        type SerializeTuple = Self;
        type SerializeTupleStruct = Self;
        type SerializeTupleVariant = Self;
        type SerializeMap = Self;
        type SerializeStruct = Self;
        type SerializeStructVariant = Self;

        fn serialize_bool(self, _: bool) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i8(self, _: i8) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i16(self, _: i16) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i32(self, _: i32) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i64(self, _: i64) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u8(self, _: u8) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u16(self, _: u16) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u32(self, _: u32) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u64(self, _: u64) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_f32(self, v: f32) -> Result<(), Error> {
            self.float(f64::from(v))
        }
        fn serialize_f64(self, v: f64) -> Result<(), Error> {
            self.float(v)
        }
        fn serialize_char(self, _: char) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_str(self, _: &str) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_bytes(self, _: &[u8]) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_none(self) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Error> {
            v.serialize(self)
        }
        fn serialize_unit(self) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_unit_struct(self, _: &'static str) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_unit_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
        ) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_newtype_struct<T: Serialize + ?Sized>(
            self,
            _: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            v.serialize(self)
        }
        fn serialize_newtype_variant<T: Serialize + ?Sized>(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            self.nested(format!(".{variant}"), v)
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_tuple(self, _: usize) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
            _: usize,
        ) -> Result<Self, Error> {
            self.path.push(format!(".{variant}"));
            Ok(self.open())
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
            _: usize,
        ) -> Result<Self, Error> {
            self.path.push(format!(".{variant}"));
            Ok(self.open())
        }
    }

    impl ser::SerializeSeq for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeTuple for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeTupleStruct for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeTupleVariant for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.path.pop();
            self.close()
        }
    }

    impl ser::SerializeMap for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Error> {
            // Keys are checked too (a float key is a string in JSON).
            k.serialize(&mut **self)
        }
        fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeStruct for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(
            &mut self,
            key: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            self.nested(format!(".{key}"), v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeStructVariant for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(
            &mut self,
            key: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            self.nested(format!(".{key}"), v)
        }
        fn end(self) -> Result<(), Error> {
            self.path.pop();
            self.close()
        }
    }
}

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
}
