//! The errors of reading a survey file and how their messages are worded.

/// Longest cell text quoted in an error message.
const MAX_QUOTED: usize = 40;

/// Errors of reading a survey file. Each names the line (an editor's line
/// number, header = line 1) and the column where it applies; the file name is
/// added by the caller.
///
/// ```
/// use magfix_cli::input::{read_survey, InputError, ReadOptions};
/// let err = read_survey("gx,gy,gz,bx,by,bz\n0,0,1,1,x,3\n".as_bytes(), ReadOptions::default())
///     .unwrap_err();
/// assert!(matches!(err, InputError::NotNumber { line: 2, field: 5, .. }));
/// assert_eq!(err.to_string(), "line 2, column 'by' (field 5): 'x' is not a number");
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// Reading the source failed.
    #[error("cannot read the input")]
    Io(#[from] std::io::Error),
    /// No header row.
    #[error(
        "the file is empty: a header row naming the columns (gx, gy, gz, bx, by, bz, ...) is required"
    )]
    Empty,
    /// A byte sequence that is not UTF-8.
    #[error("line {line}{}: not valid UTF-8 text (the whole file must be UTF-8)", column_suffix(.column))]
    NotUtf8 {
        /// Line of the bad byte.
        line: u64,
        /// Column containing it, when known.
        column: Option<String>,
    },
    /// A required (or requested) column is absent.
    #[error("line {line}: no column '{column}'{}; the header has: {found}", why_suffix(.why))]
    MissingColumn {
        /// Line of the header.
        line: u64,
        /// The column looked for.
        column: String,
        /// Why it is needed (e.g. "--group-by"), empty for required columns.
        why: String,
        /// The header's columns, comma-separated.
        found: String,
    },
    /// Two header names equal case-insensitively.
    #[error(
        "line {line}: column '{name}' appears twice (fields {first} and {second}); column names are case-insensitive and must be unique"
    )]
    DuplicateColumn {
        /// Line of the header.
        line: u64,
        /// The name (as first written).
        name: String,
        /// 1-based field number of the first occurrence.
        first: usize,
        /// 1-based field number of the second occurrence.
        second: usize,
    },
    /// A row with a different count of fields than the header.
    #[error("line {line}: {found} field(s), but the header has {expected}{}", ragged_hint(*.found, *.expected, .missing))]
    Ragged {
        /// Line of the row.
        line: u64,
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
        /// First header column the row lacks (when it has too few).
        missing: Option<String>,
    },
    /// An empty cell where a number is required.
    #[error("line {line}, column '{column}' (field {field}): empty cell; a number is required")]
    EmptyCell {
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// 1-based field number.
        field: usize,
    },
    /// A cell that is not a number.
    #[error("line {line}, column '{column}' (field {field}): '{text}' is not a number")]
    NotNumber {
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// 1-based field number.
        field: usize,
        /// The cell (shortened).
        text: String,
    },
    /// NaN or infinite.
    #[error("line {line}, column '{column}' (field {field}): '{text}' is not a finite number")]
    NonFinite {
        /// Line of the row.
        line: u64,
        /// Column name.
        column: String,
        /// 1-based field number.
        field: usize,
        /// The cell (shortened).
        text: String,
    },
    /// Gx = Gy = Gz = 0.
    #[error(
        "line {line}, columns {columns}: the gravity vector has zero length (no inclination or toolface exists)"
    )]
    ZeroGravity {
        /// Line of the row.
        line: u64,
        /// The G column names, comma-separated.
        columns: String,
    },
    /// Bx = By = Bz = 0.
    #[error(
        "line {line}, columns {columns}: the magnetic vector has zero length (no azimuth or dip exists)"
    )]
    ZeroField {
        /// Line of the row.
        line: u64,
        /// The B column names, comma-separated.
        columns: String,
    },
    /// More distinct station labels in one group than ids exist.
    #[error(
        "line {line}, column '{column}': more than 4294967295 distinct stations in group '{group}'"
    )]
    TooManyStations {
        /// Line of the row.
        line: u64,
        /// Station column name.
        column: String,
        /// Group label.
        group: String,
    },
    /// A quoted field still open at the end of the file: a closing `"` is
    /// missing, and the rest of the file would have become one cell.
    #[error(
        "line {line}, {column}: the quoted field opened here is never closed (a closing '\"' is missing: the rest of the file would become one cell)"
    )]
    UnclosedQuote {
        /// Line of the opening quote.
        line: u64,
        /// Its column: `column 'NAME' (field N)`, or `field N` in the header.
        column: String,
    },
    /// In streaming mode, a group label appears again after the batch
    /// holding its earlier rows was already returned: groups are not
    /// contiguous and the whole file is needed.
    #[error(
        "line {line}, column '{column}': group '{group}' appears again after other groups; non-contiguous groups need the whole file"
    )]
    GroupReappears {
        /// Line of the row.
        line: u64,
        /// Group column name.
        column: String,
        /// Group label.
        group: String,
    },
}

fn column_suffix(c: &Option<String>) -> String {
    c.as_ref()
        .map(|c| format!(", column '{c}'"))
        .unwrap_or_default()
}

fn why_suffix(why: &str) -> String {
    if why.is_empty() {
        String::new()
    } else {
        format!(" (needed by {why})")
    }
}

fn ragged_hint(found: usize, expected: usize, missing: &Option<String>) -> String {
    match missing {
        Some(m) if found < expected => format!(" (column '{m}' and after are missing)"),
        _ => String::new(),
    }
}

pub(super) fn shorten(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    if s.chars().count() > MAX_QUOTED {
        let mut t: String = s.chars().take(MAX_QUOTED).collect();
        t.push('…');
        t
    } else {
        s.into_owned()
    }
}
