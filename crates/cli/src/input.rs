//! Reading survey CSV files into typed records, batch by batch.
//!
//! The reader follows `conventions.md`: a header row is required; column
//! names are matched case-insensitively with surrounding spaces ignored; the
//! required columns are `gx, gy, gz, bx, by, bz`; `station`, `group` and `md`
//! are optional and have a meaning; every other column is carried through.
//! Input is UTF-8 with or without a byte-order mark, with LF, CRLF (or CR)
//! line ends.
//!
//! The raw bytes of every data row are kept (one buffer per [`Batch`], not one
//! allocation per row), so writers can copy the input columns through
//! byte for byte, quoting included.
//!
//! **Line numbers** in errors are the lines an editor shows: the header is
//! line 1 (blank lines and line breaks inside quoted fields count).
//!
//! Streaming: in [`Mode::Stream`] the reader returns batches of *complete*
//! groups, cutting only where the group label changes; memory is bounded by
//! the batch size or the largest group. A group that reappears after its batch
//! was returned ends streaming with [`InputError::GroupReappears`]: then the
//! whole file is needed ([`Mode::Whole`]).
//!
//! ```
//! use magfix_cli::input::{ReadOptions, SurveyReader};
//! let csv = "group,gx,gy,gz,bx,by,bz,note\n\
//!            A,0,0,1,20000,0,40000,\"first, quoted\"\n\
//!            B,0,-0.5,0.8660254,20000,0,40000,x\n";
//! let mut reader = SurveyReader::new(csv.as_bytes(), ReadOptions::default())?;
//! let batch = reader.next_batch()?.expect("one batch");
//! assert_eq!(batch.len(), 2);
//! assert_eq!(batch.groups[1].label, "B");
//! assert_eq!(batch.raw_row(0), b"A,0,0,1,20000,0,40000,\"first, quoted\"");
//! assert_eq!(batch.line(1), 3);
//! assert!(reader.next_batch()?.is_none());
//! # Ok::<(), magfix_cli::input::InputError>(())
//! ```

use magfix_core::{AxisMap, Sample, SurveyRecord, Vector3};
use std::collections::{HashMap, HashSet};
use std::io::Read;

/// Names of the required columns, in the order of [`Columns::required`].
///
/// ```
/// use magfix_cli::input::{read_survey, InputError, ReadOptions, REQUIRED};
/// assert_eq!(REQUIRED.join(","), "gx,gy,gz,bx,by,bz");
/// // A header without `bz` is refused, naming the column.
/// let err = read_survey("gx,gy,gz,bx,by\n".as_bytes(), ReadOptions::default()).unwrap_err();
/// assert!(matches!(err, InputError::MissingColumn { ref column, .. } if column == REQUIRED[5]));
/// ```
pub const REQUIRED: [&str; 6] = ["gx", "gy", "gz", "bx", "by", "bz"];

/// Bytes read from the source at a time.
const READ_BLOCK: usize = 1 << 20;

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

/// Whether the reader may cut the file into batches.
///
/// ```
/// use magfix_cli::input::{InputError, Mode, ReadOptions, SurveyReader};
/// // Tiny batches: every change of group label ends a batch.
/// let opts = ReadOptions {
///     mode: Mode::Stream { batch_bytes: 1, first_batch_bytes: 1 },
///     ..ReadOptions::default()
/// };
/// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\nA,0,0,1,1,0,1\n";
/// let mut reader = SurveyReader::new(csv.as_bytes(), opts)?;
/// assert_eq!(reader.next_batch()?.map(|b| b.groups[0].label.clone()).as_deref(), Some("A"));
/// // Group A comes back after its batch was returned: streaming cannot go on.
/// let err = loop {
///     match reader.next_batch() {
///         Ok(Some(_)) => continue,
///         Ok(None) => panic!("expected an error"),
///         Err(e) => break e,
///     }
/// };
/// assert!(matches!(err, InputError::GroupReappears { ref group, .. } if group == "A"));
/// // Read whole, the same file is fine.
/// let mut whole = SurveyReader::new(csv.as_bytes(), ReadOptions { mode: Mode::Whole, ..ReadOptions::default() })?;
/// assert_eq!(whole.next_batch()?.map(|b| b.groups.len()), Some(2));
/// # Ok::<(), InputError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Return a batch once it holds at least `batch_bytes` of input
    /// (`first_batch_bytes` for the first one) and the group label changes.
    /// Groups must then be contiguous — except within the first batch, which
    /// is why it may be larger: files smaller than it are read whole.
    Stream {
        /// Input bytes per batch (at least; a batch always holds whole groups).
        batch_bytes: usize,
        /// Input bytes of the first batch.
        first_batch_bytes: usize,
    },
    /// Read the whole input as one batch; groups may be interleaved.
    Whole,
}

/// Default batch size of [`Mode::Stream`]: 8 MiB of input (about 100 000
/// rows: enough work to share between threads, little memory).
///
/// ```
/// use magfix_cli::input::{Mode, DEFAULT_BATCH_BYTES, DEFAULT_FIRST_BATCH_BYTES};
/// assert_eq!(DEFAULT_BATCH_BYTES, 8 * 1024 * 1024);
/// assert!(DEFAULT_BATCH_BYTES <= DEFAULT_FIRST_BATCH_BYTES);
/// let _streaming = Mode::Stream {
///     batch_bytes: DEFAULT_BATCH_BYTES,
///     first_batch_bytes: DEFAULT_FIRST_BATCH_BYTES,
/// };
/// ```
pub const DEFAULT_BATCH_BYTES: usize = 8 << 20;

/// Default size of the first batch of [`Mode::Stream`] when the input cannot
/// be read twice (standard input, or output to standard output): 16 MiB of
/// input (about 200 000 rows). Groups may interleave freely within it.
///
/// ```
/// use magfix_cli::input::{DEFAULT_BATCH_BYTES, DEFAULT_FIRST_BATCH_BYTES};
/// assert_eq!(DEFAULT_FIRST_BATCH_BYTES, 16 * 1024 * 1024);
/// assert_eq!(DEFAULT_FIRST_BATCH_BYTES, 2 * DEFAULT_BATCH_BYTES);
/// ```
pub const DEFAULT_FIRST_BATCH_BYTES: usize = 16 << 20;

/// Size of the first batch when the input can be read a second time (a file
/// path, written to a file): 2 MiB of input (about 27 000 rows). Nothing is
/// corrected before the first batch is read, so a small one gets both cores
/// to work early (on a 1M-row file: 0.91 → 0.78 s, and a lower peak
/// memory). Interleaved groups then show up early, and the file is read
/// again whole ([`crate::run::run`]), having wasted at most this much
/// parsing.
///
/// ```
/// use magfix_cli::input::{DEFAULT_BATCH_BYTES, REREADABLE_FIRST_BATCH_BYTES};
/// assert_eq!(REREADABLE_FIRST_BATCH_BYTES, 2 * 1024 * 1024);
/// assert!(REREADABLE_FIRST_BATCH_BYTES < DEFAULT_BATCH_BYTES);
/// ```
pub const REREADABLE_FIRST_BATCH_BYTES: usize = 2 << 20;

/// Options of [`SurveyReader`].
///
/// ```
/// use magfix_cli::input::{Mode, ReadOptions};
/// let o = ReadOptions::default();
/// assert_eq!(o.delimiter, b',');
/// assert_eq!(o.mode, Mode::Whole);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadOptions {
    /// Field delimiter (ASCII), `,` by default.
    pub delimiter: u8,
    /// Column whose values define the groups; `None` = the `group` column
    /// when present, else one group named "".
    pub group_by: Option<String>,
    /// Batching.
    pub mode: Mode,
    /// How the file's gx, gy, gz map onto magfix's tool frame (applied as
    /// each record is built; identity by default).
    pub g_axes: AxisMap,
    /// How the file's bx, by, bz map onto magfix's tool frame.
    pub b_axes: AxisMap,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            delimiter: b',',
            group_by: None,
            mode: Mode::Whole,
            g_axes: AxisMap::IDENTITY,
            b_axes: AxisMap::IDENTITY,
        }
    }
}

/// Positions (0-based field indices) of the columns with a meaning.
///
/// ```
/// use magfix_cli::input::{ReadOptions, SurveyReader};
/// let r = SurveyReader::new("Station,gx,gy,gz,bx,by,bz,MD\n".as_bytes(), ReadOptions::default())?;
/// let c = &r.header().columns;
/// assert_eq!(c.required, [1, 2, 3, 4, 5, 6]);
/// assert_eq!(c.station, Some(0));
/// assert_eq!(c.md, Some(7));
/// assert_eq!(c.group, None);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// `gx, gy, gz, bx, by, bz`.
    pub required: [usize; 6],
    /// `station`.
    pub station: Option<usize>,
    /// `md`.
    pub md: Option<usize>,
    /// The grouping column (`--group-by`, or `group`).
    pub group: Option<usize>,
}

/// The header row.
///
/// ```
/// use magfix_cli::input::{ReadOptions, SurveyReader};
/// // A byte-order mark and a blank line before the header.
/// let r = SurveyReader::new("\u{feff}\n GX ,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default())?;
/// let h = r.header();
/// assert_eq!(h.raw, b" GX ,gy,gz,bx,by,bz");
/// assert_eq!(h.names[0], "GX");
/// assert_eq!(h.line, 2);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// Raw bytes of the header row as in the file (no BOM, no line end).
    pub raw: Vec<u8>,
    /// Column names, surrounding spaces removed, case as written.
    pub names: Vec<String>,
    /// Where the meaningful columns are.
    pub columns: Columns,
    /// Line of the header (1 unless blank lines precede it).
    pub line: u64,
}

impl Header {
    /// 0-based index of a column by name (case-insensitive, spaces ignored).
    ///
    /// ```
    /// # use magfix_cli::input::{ReadOptions, SurveyReader};
    /// let r = SurveyReader::new(" GX ,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default())?;
    /// assert_eq!(r.header().find("gx"), Some(0));
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn find(&self, name: &str) -> Option<usize> {
        find_column(&self.names, name)
    }
}

/// The header rules: finds the required columns, `station`, `md` and the
/// grouping column (`group_by`, else `group`) among `names` (the header's
/// names, surrounding spaces removed), which must be unique
/// case-insensitively. `line` is the header's line, for the errors. The
/// reader applies this to a file's header; a caller with columns from
/// elsewhere (a data frame) applies the same rules.
///
/// ```
/// use magfix_cli::input::{resolve_columns, InputError};
/// let names: Vec<String> = ["Well", "GX", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let c = resolve_columns(&names, 1, Some("well"))?;
/// assert_eq!((c.required[0], c.group), (1, Some(0)));
/// let dup: Vec<String> = ["gx", "Gx"].map(String::from).into();
/// assert!(matches!(resolve_columns(&dup, 1, None), Err(InputError::DuplicateColumn { .. })));
/// # Ok::<(), InputError>(())
/// ```
pub fn resolve_columns(
    names: &[String],
    line: u64,
    group_by: Option<&str>,
) -> Result<Columns, InputError> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, n) in names.iter().enumerate() {
        if n.is_empty() {
            continue;
        }
        if let Some(&first) = seen.get(&n.to_ascii_lowercase()) {
            return Err(InputError::DuplicateColumn {
                line,
                name: names[first].clone(),
                first: first + 1,
                second: i + 1,
            });
        }
        seen.insert(n.to_ascii_lowercase(), i);
    }
    let find = |name: &str| find_column(names, name);
    let found = || names.join(", ");
    let mut required = [0; 6];
    for (slot, name) in required.iter_mut().zip(REQUIRED) {
        *slot = find(name).ok_or_else(|| InputError::MissingColumn {
            line,
            column: name.to_string(),
            why: String::new(),
            found: found(),
        })?;
    }
    let group = match group_by {
        Some(g) => Some(find(g).ok_or_else(|| InputError::MissingColumn {
            line,
            column: g.trim().to_string(),
            why: "--group-by".to_string(),
            found: found(),
        })?),
        None => find("group"),
    };
    Ok(Columns {
        required,
        station: find("station"),
        md: find("md"),
        group,
    })
}

/// 0-based index of a column by name among `names` (case-insensitive,
/// surrounding spaces of `name` ignored).
fn find_column(names: &[String], name: &str) -> Option<usize> {
    let want = name.trim();
    names.iter().position(|n| n.eq_ignore_ascii_case(want))
}

/// One correction group of a batch: its records in input order and its
/// station labels.
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// let csv = "station,gx,gy,gz,bx,by,bz\n S1 ,0,0,1,1,0,1\nS2,0,0,1,1,0,1\nS1,0,0,1,1,0,1\n,0,0,1,1,0,1\n";
/// let s = read_survey(csv.as_bytes(), ReadOptions::default())?;
/// let g = &s.batch.groups[0];
/// assert_eq!(g.label, "");
/// assert_eq!(g.stations, ["S1", "S2"]);
/// let ids: Vec<_> = g.records.iter().map(|r| r.station).collect();
/// assert_eq!(ids, [Some(0), Some(1), Some(0), None]);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Group label (the `--group-by` cell, spaces trimmed; "" without one).
    pub label: String,
    /// The group's records, in input order. `row` is the 0-based data row
    /// index in the file; `station` a dense id into [`Group::stations`].
    pub records: Vec<SurveyRecord>,
    /// Station labels by id (spaces trimmed; an empty cell has no station).
    pub stations: Vec<String>,
    station_ids: HashMap<String, u32>,
    last_station: Option<u32>,
}

impl Group {
    fn new(label: String) -> Self {
        Self {
            label,
            records: Vec::new(),
            stations: Vec::new(),
            station_ids: HashMap::new(),
            last_station: None,
        }
    }

    /// A group of records built elsewhere (from a data frame's columns):
    /// each record's `station` must be `None` or an index into `stations`.
    ///
    /// ```
    /// use magfix_cli::input::Group;
    /// let g = Group::from_parts("A".into(), Vec::new(), vec!["S1".into()]);
    /// assert_eq!((g.label.as_str(), g.stations.len()), ("A", 1));
    /// ```
    pub fn from_parts(label: String, records: Vec<SurveyRecord>, stations: Vec<String>) -> Self {
        Self {
            label,
            records,
            stations,
            station_ids: HashMap::new(),
            last_station: None,
        }
    }

    /// Interns a station label; `Ok(None)` for an empty one.
    #[inline]
    fn station_id(&mut self, label: &[u8]) -> Option<Option<u32>> {
        if label.is_empty() {
            return Some(None);
        }
        // Consecutive rows usually repeat the station: compare bytes.
        if let Some(id) = self.last_station {
            if self
                .stations
                .get(id as usize)
                .is_some_and(|s| s.as_bytes() == label)
            {
                return Some(Some(id));
            }
        }
        // The record was checked to be UTF-8, so this borrows.
        let label = String::from_utf8_lossy(label);
        let label = label.as_ref();
        let id = match self.station_ids.get(label) {
            Some(&id) => id,
            None => {
                let id = u32::try_from(self.stations.len()).ok()?;
                self.stations.push(label.to_string());
                self.station_ids.insert(label.to_string(), id);
                id
            }
        };
        self.last_station = Some(id);
        Some(Some(id))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct RowRef {
    start: usize,
    end: usize,
    line: u64,
    group: u32,
    index: u32,
}

/// A run of complete groups read from the input: typed records per group, and
/// the raw bytes and line of every row, in input order.
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// // Interleaved groups: the batch keeps both the file order and the groups.
/// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,2,0,1\nA,0,0,1,3,0,1\n";
/// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
/// assert_eq!(batch.first_row, 0);
/// assert_eq!(batch.groups.len(), 2);
/// assert_eq!(batch.groups[0].records.len(), 2);
/// assert_eq!(batch.groups[0].records[1].row, 2);
/// assert_eq!(batch.raw_row(1), b"B,0,0,1,2,0,1");
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    raw: Vec<u8>,
    rows: Vec<RowRef>,
    /// The groups, in order of first appearance.
    pub groups: Vec<Group>,
    /// 0-based data row index (in the file) of the batch's first row.
    pub first_row: usize,
    group_ids: HashMap<String, u32>,
}

impl Batch {
    fn new(raw: Vec<u8>, first_row: usize) -> Self {
        Self {
            raw,
            rows: Vec::new(),
            groups: Vec::new(),
            first_row,
            group_ids: HashMap::new(),
        }
    }

    /// Count of data rows.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n0,0,1,1,0,1\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.len(), 2);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// `true` without data rows.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let header_only = read_survey("gx,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default())?;
    /// assert!(header_only.batch.is_empty());
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The raw bytes of row `i` (0-based within the batch) as in the file,
    /// without the line end.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// // CRLF line ends are not part of the row; quoting is kept as written.
    /// let csv = "gx,gy,gz,bx,by,bz,note\r\n0,0,1,1,0,1,\"a, b\"\r\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.raw_row(0), b"0,0,1,1,0,1,\"a, b\"");
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn raw_row(&self, i: usize) -> &[u8] {
        let r = &self.rows[i];
        &self.raw[r.start..r.end]
    }

    /// The line (editor numbering, header = 1) where row `i` starts.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// // A line break inside a quoted field counts, as in an editor.
    /// let csv = "gx,gy,gz,bx,by,bz,note\n0,0,1,1,0,1,\"two\nlines\"\n0,0,1,1,0,1,x\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.line(0), 2);
    /// assert_eq!(batch.line(1), 4);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn line(&self, i: usize) -> u64 {
        self.rows[i].line
    }

    /// Group index (into [`Batch::groups`]) and position within the group's
    /// records of row `i`.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\nA,0,0,1,1,0,1\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.row_group(1), (1, 0)); // group B, its first record
    /// assert_eq!(batch.row_group(2), (0, 1)); // group A, its second record
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn row_group(&self, i: usize) -> (usize, usize) {
        let r = &self.rows[i];
        (r.group as usize, r.index as usize)
    }

    /// The line of the row with 0-based file data row index `row`, when it
    /// is in this batch.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n\n0,0,1,1,0,1\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.line_of_row(1), Some(4)); // after a blank line
    /// assert_eq!(batch.line_of_row(2), None);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn line_of_row(&self, row: usize) -> Option<u64> {
        let i = row.checked_sub(self.first_row)?;
        self.rows.get(i).map(|r| r.line)
    }
}

/// A fresh csv_core parser for reading on from a record boundary inside the
/// file. csv_core drops a UTF-8 BOM at the start of a parser's first input
/// (the file's BOM); here those bytes would be data, the start of a row's
/// first cell. A blank line, which csv_core skips without a record, is fed
/// first so that it has already read.
fn mid_file_parser(delimiter: u8) -> csv_core::Reader {
    let mut core = csv_core::ReaderBuilder::new().delimiter(delimiter).build();
    let _ = core.read_record(b"\n", &mut [], &mut []);
    core
}

/// Counts line breaks — LF, CRLF and a lone CR each count once — carrying
/// whether the previous byte was a CR across calls.
#[inline]
fn count_breaks(bytes: &[u8], prev_cr: &mut bool) -> u64 {
    let Some(&last) = bytes.last() else {
        return 0;
    };
    // The common case, a record's content without line breaks (SIMD scan).
    if memchr::memchr2(b'\n', b'\r', bytes).is_none() {
        *prev_cr = false;
        return 0;
    }
    let lf = memchr::memchr_iter(b'\n', bytes).count() as u64;
    let cr = memchr::memchr_iter(b'\r', bytes).count() as u64;
    let n = if cr == 0 {
        lf - u64::from(*prev_cr && bytes[0] == b'\n')
    } else {
        let mut n = 0;
        let mut p = *prev_cr;
        for &b in bytes {
            n += u64::from(b == b'\r' || (b == b'\n' && !p));
            p = b == b'\r';
        }
        n
    };
    *prev_cr = last == b'\r';
    n
}

/// Where a quoted field that `record` (one record's bytes, as csv_core read
/// them, from its first content byte) leaves open begins: the offset of its
/// opening quote and the field's 0-based index; `None` when every quoted
/// field is closed. Follows csv_core's rules: a quote opens a quoted field
/// only as a field's first byte, `""` inside one is a literal quote, and
/// after the closing quote the field continues unquoted.
fn open_quote(record: &[u8], delimiter: u8) -> Option<(usize, usize)> {
    #[derive(PartialEq)]
    enum State {
        Start,
        Plain,
        Quoted,
        QuoteInQuoted,
    }
    if memchr::memchr(b'"', record).is_none() {
        return None;
    }
    let (mut state, mut field, mut opened) = (State::Start, 0usize, 0usize);
    for (i, &b) in record.iter().enumerate() {
        state = match state {
            State::Start | State::Plain if b == delimiter => {
                field += 1;
                State::Start
            }
            State::Start if b == b'"' => {
                opened = i;
                State::Quoted
            }
            State::Start | State::Plain => State::Plain,
            State::Quoted if b == b'"' => State::QuoteInQuoted,
            State::Quoted => State::Quoted,
            State::QuoteInQuoted if b == b'"' => State::Quoted,
            State::QuoteInQuoted if b == delimiter => {
                field += 1;
                State::Start
            }
            State::QuoteInQuoted => State::Plain,
        };
    }
    (state == State::Quoted).then_some((opened, field))
}

/// Exact powers of ten representable in an f64 (10^22 is the largest).
const POW10_F64: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a plain decimal (`[+-]digits[.digits]`, no exponent) whose digits
/// form an integer m ≤ 2^53 with at most 22 decimals: the value is then
/// m / 10^k with both operands exact, and one IEEE division rounds it
/// correctly (Clinger's fast path) — the same f64 as `str::parse`. Returns
/// `None` for anything else, which the caller hands to `str::parse`.
///
/// Digits are read eight at a time (SWAR) when the number is 8 to 16 bytes
/// long with at most 8 digits on either side of the point — the common form
/// of survey readings — and one at a time otherwise; both give the same
/// mantissa and count of decimals.
#[inline]
fn parse_plain_decimal(b: &[u8]) -> Option<f64> {
    let (neg, s) = match b.first()? {
        b'-' => (true, &b[1..]),
        b'+' => (false, &b[1..]),
        _ => (false, b),
    };
    let (mant, decimals) = match plain_digits_swar(s) {
        Some(md) => md,
        None => plain_digits(s)?,
    };
    if mant > 1 << 53 {
        return None;
    }
    let v = mant as f64 / *POW10_F64.get(decimals)?;
    Some(if neg { -v } else { v })
}

/// Exact powers of ten up to 10^8 as integers.
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// `true` when all eight bytes of `w` are ASCII digits.
#[inline(always)]
fn eight_digits(w: u64) -> bool {
    const F0: u64 = 0xf0f0_f0f0_f0f0_f0f0;
    (w & F0) | (((w.wrapping_add(0x0606_0606_0606_0606)) & F0) >> 4) == 0x3333_3333_3333_3333
}

/// The value of eight ASCII digits, the first in the lowest byte.
#[inline(always)]
fn eight_digits_value(w: u64) -> u64 {
    const MASK: u64 = 0x0000_00ff_0000_00ff;
    const MUL1: u64 = 100 + (1_000_000 << 32);
    const MUL2: u64 = 1 + (10_000 << 32);
    let v = w.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    (v & MASK)
        .wrapping_mul(MUL1)
        .wrapping_add(((v >> 16) & MASK).wrapping_mul(MUL2))
        >> 32
}

/// Mantissa and count of decimals of `digits[.digits]` (the sign taken off),
/// read eight bytes at a time; `None` when `s` is not of that fast form (the
/// caller then uses [`plain_digits`], which also refuses what is invalid).
#[inline]
fn plain_digits_swar(s: &[u8]) -> Option<(u64, usize)> {
    const ZEROS: u64 = 0x3030_3030_3030_3030;
    let len = s.len();
    if !(8..=16).contains(&len) {
        return None;
    }
    let head = u64::from_le_bytes(s.get(..8)?.try_into().ok()?);
    let tail = u64::from_le_bytes(s.get(len - 8..)?.try_into().ok()?);
    // The point: the first in `head`, else in `tail` (a second one is not a
    // digit and fails the checks below).
    let in_head = eq_bytes(head, b'.');
    let dot = if in_head != 0 {
        (in_head.trailing_zeros() / 8) as usize
    } else {
        let in_tail = eq_bytes(tail, b'.');
        if in_tail == 0 {
            return None;
        }
        len - 8 + (in_tail.trailing_zeros() / 8) as usize
    };
    let (int, frac) = (dot, len - dot - 1);
    if int > 8 || frac > 8 {
        return None;
    }
    // Right-align each run of digits in a word of eight, '0'-filled.
    let fill = |k: usize| if k == 0 { 0 } else { u64::MAX >> (64 - 8 * k) };
    let hi = match int {
        0 => ZEROS,
        k => (head << (8 * (8 - k))) | (ZEROS & fill(8 - k)),
    };
    let lo = (tail & !fill(8 - frac)) | (ZEROS & fill(8 - frac));
    if !eight_digits(hi) || !eight_digits(lo) || int + frac == 0 {
        return None;
    }
    let mant = eight_digits_value(hi) * POW10_U64[frac] + eight_digits_value(lo);
    Some((mant, frac))
}

/// Mantissa and count of decimals of `digits[.digits]` (the sign taken off)
/// with 1 to 19 digits in all; `None` for anything else.
#[inline]
fn plain_digits(s: &[u8]) -> Option<(u64, usize)> {
    let mut mant: u64 = 0;
    let mut i = 0;
    // Wrapping: more than 19 digits (which could overflow) are refused below.
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        mant = mant.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    let int_digits = i;
    let mut decimals = 0;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let f0 = i;
        while let Some(&c) = s.get(i) {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            mant = mant.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        decimals = i - f0;
    }
    let n = int_digits + decimals;
    if i != s.len() || n == 0 || n > 19 {
        return None;
    }
    Some((mant, decimals))
}

/// `Ok` when `raw` is UTF-8, `ascii` saying it is already known to be.
#[inline]
fn check_utf8(ascii: bool, raw: &[u8]) -> Result<(), std::str::Utf8Error> {
    if ascii || raw.is_ascii() {
        return Ok(());
    }
    std::str::from_utf8(raw).map(|_| ())
}

/// Bytes equal to `b` in the word `w`: 0x80 in each such byte, 0 elsewhere
/// (exact: no carry crosses bytes).
#[inline(always)]
fn eq_bytes(w: u64, b: u8) -> u64 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    let v = w ^ (0x0101_0101_0101_0101 * u64::from(b));
    !(((v & LOW7) + LOW7) | v | LOW7)
}

/// Splits a line at the start of `s` on `delim` when it has no quote byte
/// and ends with CR or LF within `s` (which must not start with one):
/// returns the terminator's index, the count of fields (their ends, relative
/// to `s`, in `ends`) and whether the line is ASCII. `None` otherwise.
#[inline]
fn split_line(s: &[u8], delim: u8, ends: &mut Vec<usize>) -> Option<(usize, usize, bool)> {
    const HIGH: u64 = 0x8080_8080_8080_8080;
    #[inline(always)]
    fn push(ends: &mut Vec<usize>, n: &mut usize, at: usize) {
        if *n == ends.len() {
            ends.resize(2 * *n + 8, 0);
        }
        ends[*n] = at;
        *n += 1;
    }
    let mut n = 0;
    let mut high = 0u64;
    let mut words = s.chunks_exact(8);
    let mut i = 0;
    for chunk in &mut words {
        let mut a = [0u8; 8];
        a.copy_from_slice(chunk);
        let w = u64::from_le_bytes(a);
        let stop = eq_bytes(w, b'\n') | eq_bytes(w, b'\r') | eq_bytes(w, b'"');
        let mut dl = eq_bytes(w, delim);
        let mut t = None;
        let mut w = w;
        if stop != 0 {
            let k = (stop.trailing_zeros() / 8) as usize;
            // Only the bytes before the stop belong to the line.
            let below = (1u64 << (8 * k)) - 1;
            dl &= below;
            w &= below;
            t = Some(i + k);
        }
        high |= w;
        while dl != 0 {
            push(ends, &mut n, i + (dl.trailing_zeros() / 8) as usize);
            dl &= dl - 1;
        }
        if let Some(t) = t {
            if s[t] == b'"' {
                return None;
            }
            push(ends, &mut n, t);
            return Some((t, n, high & HIGH == 0));
        }
        i += 8;
    }
    let mut ascii = high & HIGH == 0;
    for (j, &c) in words.remainder().iter().enumerate() {
        let t = i + j;
        match c {
            b'\r' | b'\n' => {
                push(ends, &mut n, t);
                return Some((t, n, ascii));
            }
            b'"' => return None,
            c if c == delim => push(ends, &mut n, t),
            c => ascii &= c.is_ascii(),
        }
    }
    None
}

fn shorten(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    if s.chars().count() > MAX_QUOTED {
        let mut t: String = s.chars().take(MAX_QUOTED).collect();
        t.push('…');
        t
    } else {
        s.into_owned()
    }
}

/// Reads a survey CSV: the header at construction, then [`Batch`]es.
///
/// ```
/// use magfix_cli::input::{ReadOptions, SurveyReader};
/// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,20000,0,40000\n";
/// let mut reader = SurveyReader::new(csv.as_bytes(), ReadOptions::default())?;
/// let mut rows = 0;
/// while let Some(batch) = reader.next_batch()? {
///     rows += batch.len();
///     reader.recycle(batch);
/// }
/// assert_eq!(rows, 1);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
pub struct SurveyReader<R> {
    src: R,
    opts: ReadOptions,
    core: csv_core::Reader,
    buf: Vec<u8>,
    pos: usize,
    eof: bool,
    fields: Vec<u8>,
    ends: Vec<usize>,
    /// Where the last record's fields are: `None` in `fields`/`ends` as
    /// csv_core wrote them; `Some(c0)` in `buf` from `c0` on, `ends` then
    /// holding each field's end relative to `c0` (fields are separated by
    /// one delimiter byte).
    in_buf: Option<usize>,
    /// Whether `core` has not read yet: its first read strips the file's
    /// BOM, so the file's first record is left to it.
    core_fresh: bool,
    /// Whether [`Self::split_plain`] may be used (`false` in tests that
    /// compare it with csv_core).
    plain_fast: bool,
    line: u64,
    prev_cr: bool,
    header: Header,
    next_row: usize,
    done: bool,
    returned_groups: HashSet<String>,
    spare: Spare,
}

/// Buffers of batches handed back with [`SurveyReader::recycle`], reused so
/// that streaming does not map fresh memory for every batch.
#[derive(Default)]
struct Spare {
    raw: Vec<Vec<u8>>,
    rows: Vec<Vec<RowRef>>,
    records: Vec<Vec<SurveyRecord>>,
}

/// The spans of one parsed record.
struct Parsed {
    /// Start of the consumed bytes (the previous record's end).
    start: usize,
    /// Start and end of the record's content (line ends trimmed).
    content: (usize, usize),
    /// Line of the content's start.
    line: u64,
    /// Line counter and CR state before the record, to rewind.
    before: (u64, bool),
    /// The content is known to be ASCII (`false`: not checked).
    ascii: bool,
}

impl<R: Read> SurveyReader<R> {
    /// Reads and checks the header.
    ///
    /// Errors: empty input, not UTF-8, duplicate names, a required column
    /// missing, the `--group-by` column missing.
    ///
    /// ```
    /// use magfix_cli::input::{InputError, ReadOptions, SurveyReader};
    /// let ok = SurveyReader::new("gx,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default());
    /// assert!(ok.is_ok());
    /// let dup = SurveyReader::new("gx,GX,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default());
    /// assert!(matches!(dup, Err(InputError::DuplicateColumn { first: 1, second: 2, .. })));
    /// let empty = SurveyReader::new("".as_bytes(), ReadOptions::default());
    /// assert!(matches!(empty, Err(InputError::Empty)));
    /// let opts = ReadOptions { group_by: Some("well".into()), ..ReadOptions::default() };
    /// let no_group = SurveyReader::new("gx,gy,gz,bx,by,bz\n".as_bytes(), opts);
    /// assert!(matches!(no_group, Err(InputError::MissingColumn { ref why, .. }) if why == "--group-by"));
    /// ```
    pub fn new(src: R, opts: ReadOptions) -> Result<Self, InputError> {
        let core = csv_core::ReaderBuilder::new()
            .delimiter(opts.delimiter)
            .build();
        // Reserve (not touch) room for the first batch: no regrowth copies.
        let capacity = match opts.mode {
            Mode::Stream {
                first_batch_bytes, ..
            } => first_batch_bytes.saturating_add(2 * READ_BLOCK),
            Mode::Whole => 2 * READ_BLOCK,
        };
        let mut r = Self {
            src,
            opts,
            core,
            buf: Vec::with_capacity(capacity),
            pos: 0,
            eof: false,
            fields: vec![0; 1024],
            ends: vec![0; 64],
            in_buf: None,
            core_fresh: true,
            plain_fast: true,
            line: 1,
            prev_cr: false,
            header: Header {
                raw: Vec::new(),
                names: Vec::new(),
                columns: Columns {
                    required: [0; 6],
                    station: None,
                    md: None,
                    group: None,
                },
                line: 1,
            },
            next_row: 0,
            done: false,
            returned_groups: HashSet::new(),
            spare: Spare::default(),
        };
        r.fill()?;
        if r.buf.starts_with(b"\xEF\xBB\xBF") {
            r.pos = 3;
        }
        let Some((p, nfields)) = r.parse_record()? else {
            return Err(InputError::Empty);
        };
        let raw = &r.buf[p.content.0..p.content.1];
        if let Err(e) = check_utf8(p.ascii, raw) {
            return Err(r.utf8_error(&p, e.valid_up_to(), nfields, None));
        }
        let mut names = Vec::with_capacity(nfields);
        for i in 0..nfields {
            let f = r.field(i);
            names.push(String::from_utf8_lossy(f).trim().to_string());
        }
        r.header.raw = raw.to_vec();
        r.header.line = p.line;
        r.header.names = names;
        r.header.columns = r.resolve_columns()?;
        Ok(r)
    }

    fn resolve_columns(&self) -> Result<Columns, InputError> {
        resolve_columns(
            &self.header.names,
            self.header.line,
            self.opts.group_by.as_deref(),
        )
    }

    /// The header.
    ///
    /// ```
    /// # use magfix_cli::input::{ReadOptions, SurveyReader};
    /// let opts = ReadOptions { delimiter: b';', ..ReadOptions::default() };
    /// let r = SurveyReader::new("gx;gy;gz;bx;by;bz;group\n".as_bytes(), opts)?;
    /// assert_eq!(r.header().names.len(), 7);
    /// assert_eq!(r.header().columns.group, Some(6));
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Reads up to one more block; sets `eof` when the source is exhausted.
    fn fill(&mut self) -> Result<(), InputError> {
        if self.eof {
            return Ok(());
        }
        let n = (&mut self.src)
            .take(READ_BLOCK as u64)
            .read_to_end(&mut self.buf)?;
        if n == 0 {
            self.eof = true;
        }
        Ok(())
    }

    /// Field `i` of the last parsed record.
    #[inline(always)]
    fn field(&self, i: usize) -> &[u8] {
        match self.in_buf {
            Some(c0) => {
                let start = if i == 0 { 0 } else { self.ends[i - 1] + 1 };
                &self.buf[c0 + start..c0 + self.ends[i]]
            }
            None => {
                let start = if i == 0 { 0 } else { self.ends[i - 1] };
                &self.fields[start..self.ends[i]]
            }
        }
    }

    /// The fast path of [`Self::parse_record`]: a line without quote bytes,
    /// complete in the buffer, split in place. It reads exactly what
    /// csv_core would (at a record boundary csv_core skips line-end bytes,
    /// ends the record at the next CR or LF and consumes that byte; without
    /// a quote byte nothing else is special). `None` leaves the line to
    /// csv_core (quotes, the end of the buffer, the file's first record, a
    /// delimiter that is itself special).
    #[inline]
    fn split_plain(&mut self) -> Option<(Parsed, usize)> {
        let d = self.opts.delimiter;
        if self.core_fresh || !self.plain_fast || !d.is_ascii() || matches!(d, b'"' | b'\r' | b'\n')
        {
            return None;
        }
        let start = self.pos;
        let rest = &self.buf[start..];
        let lead = rest
            .iter()
            .take_while(|b| matches!(b, b'\r' | b'\n'))
            .count();
        let line = &rest[lead..];
        let (term, n, ascii) = split_line(line, d, &mut self.ends)?;
        let before = (self.line, self.prev_cr);
        if lead > 0 {
            self.line += count_breaks(&rest[..lead], &mut self.prev_cr);
        }
        let at = self.line;
        // The content (not empty, no line break) then its terminator.
        self.line += 1;
        self.prev_cr = line[term] == b'\r';
        let c0 = start + lead;
        self.pos = c0 + term + 1;
        self.in_buf = Some(c0);
        Some((
            Parsed {
                start,
                content: (c0, c0 + term),
                line: at,
                before,
                ascii,
            },
            n,
        ))
    }

    /// Parses the next record into `fields`/`ends`; `None` at the end.
    fn parse_record(&mut self) -> Result<Option<(Parsed, usize)>, InputError> {
        if let Some(r) = self.split_plain() {
            return Ok(Some(r));
        }
        self.in_buf = None;
        self.core_fresh = false;
        let start = self.pos;
        let before = (self.line, self.prev_cr);
        let (mut nout, mut nend) = (0usize, 0usize);
        loop {
            // csv_core reads an empty slice as the end of the input: never
            // hand it one while the source has more (regression: a record
            // ending exactly at a read-block boundary silently ended the file).
            if self.pos == self.buf.len() && !self.eof {
                self.fill()?;
                continue;
            }
            let input = &self.buf[self.pos..];
            let (res, nin, o, e) =
                self.core
                    .read_record(input, &mut self.fields[nout..], &mut self.ends[nend..]);
            self.pos += nin;
            nout += o;
            nend += e;
            match res {
                csv_core::ReadRecordResult::InputEmpty => {
                    if self.eof {
                        // An empty input makes csv_core finish the record.
                        continue;
                    }
                    self.fill()?;
                }
                csv_core::ReadRecordResult::OutputFull => {
                    let n = self.fields.len() * 2;
                    self.fields.resize(n, 0);
                }
                csv_core::ReadRecordResult::OutputEndsFull => {
                    let n = self.ends.len() * 2;
                    self.ends.resize(n, 0);
                }
                csv_core::ReadRecordResult::Record => {
                    let end = self.pos;
                    let bytes = &self.buf[start..end];
                    let lead = bytes
                        .iter()
                        .take_while(|b| matches!(b, b'\r' | b'\n'))
                        .count();
                    let trail = bytes[lead..]
                        .iter()
                        .rev()
                        .take_while(|b| matches!(b, b'\r' | b'\n'))
                        .count();
                    let c0 = start + lead;
                    let c1 = end - trail;
                    self.line += count_breaks(&self.buf[start..c0], &mut self.prev_cr);
                    let line = self.line;
                    // Only a record that the end of the input finished can
                    // hold a quote still open (off the hot path).
                    if self.eof && end == self.buf.len() {
                        if let Some((at, field)) =
                            open_quote(&self.buf[c0..end], self.opts.delimiter)
                        {
                            return Err(self.unclosed_quote(line, &self.buf[c0..c0 + at], field));
                        }
                    }
                    self.line += count_breaks(&self.buf[c0..end], &mut self.prev_cr);
                    return Ok(Some((
                        Parsed {
                            start,
                            content: (c0, c1),
                            line,
                            before,
                            ascii: false,
                        },
                        nend,
                    )));
                }
                csv_core::ReadRecordResult::End => return Ok(None),
            }
        }
    }

    /// The error for a quote opened after `before` (the record's content up
    /// to it, from line `line`) in field `field` (0-based).
    #[cold]
    fn unclosed_quote(&self, line: u64, before: &[u8], field: usize) -> InputError {
        let mut cr = false;
        let line = line + count_breaks(before, &mut cr);
        let column = match self.header.names.get(field) {
            Some(n) => format!("column '{n}' (field {})", field + 1),
            None => format!("field {}", field + 1),
        };
        InputError::UnclosedQuote { line, column }
    }

    /// The error for invalid UTF-8 at byte `valid` of the record's content.
    fn utf8_error(
        &self,
        p: &Parsed,
        valid: usize,
        nfields: usize,
        names: Option<&[String]>,
    ) -> InputError {
        let mut cr = false;
        let line = p.line + count_breaks(&self.buf[p.content.0..p.content.0 + valid], &mut cr);
        let column = (0..nfields)
            .find(|&i| std::str::from_utf8(self.field(i)).is_err())
            .map(|i| match names.and_then(|n| n.get(i)) {
                Some(n) => n.clone(),
                None => format!("field {}", i + 1),
            });
        InputError::NotUtf8 { line, column }
    }

    /// Reads the next batch of complete groups; `None` after the last.
    ///
    /// Errors name the line and column. In [`Mode::Stream`], a group label
    /// already returned in an earlier batch gives
    /// [`InputError::GroupReappears`].
    ///
    /// ```
    /// # use magfix_cli::input::{InputError, ReadOptions, SurveyReader};
    /// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n0,0,0,1,0,1\n";
    /// let mut r = SurveyReader::new(csv.as_bytes(), ReadOptions::default())?;
    /// let err = r.next_batch().unwrap_err();
    /// assert!(matches!(err, InputError::ZeroGravity { line: 3, .. }));
    /// # Ok::<(), InputError>(())
    /// ```
    pub fn next_batch(&mut self) -> Result<Option<Batch>, InputError> {
        if self.done {
            return Ok(None);
        }
        // Row spans index the reader's buffer, which the batch takes over at
        // the end; `base` is where this batch's bytes begin.
        let base = self.pos;
        let mut batch = Batch::new(Vec::new(), self.next_row);
        batch.rows = self.spare.rows.pop().unwrap_or_default();
        let result = self.fill_batch(&mut batch, base);
        // Hand the batch its bytes; keep the unparsed tail for the next one,
        // in a buffer big enough for a whole batch (no regrowth copies).
        let cut = self.pos;
        let want = match self.opts.mode {
            Mode::Stream { batch_bytes, .. } => batch_bytes.saturating_add(2 * READ_BLOCK),
            Mode::Whole => READ_BLOCK,
        };
        let mut tail = match self.spare.raw.pop() {
            Some(v) if v.capacity() >= want => v,
            _ => Vec::with_capacity(want),
        };
        tail.extend_from_slice(self.buf.get(cut..).unwrap_or_default());
        self.buf.truncate(cut);
        batch.raw = std::mem::replace(&mut self.buf, tail);
        self.pos = 0;
        result?;
        if batch.is_empty() {
            return Ok(None);
        }
        for g in &batch.groups {
            self.returned_groups.insert(g.label.clone());
        }
        batch.group_ids = HashMap::new();
        Ok(Some(batch))
    }

    /// Hands a processed batch back so its buffers are reused for later
    /// batches (optional: a dropped batch just frees them).
    ///
    /// ```
    /// # use magfix_cli::input::{Mode, ReadOptions, SurveyReader};
    /// let opts = ReadOptions {
    ///     mode: Mode::Stream { batch_bytes: 1, first_batch_bytes: 1 },
    ///     ..ReadOptions::default()
    /// };
    /// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\n";
    /// let mut r = SurveyReader::new(csv.as_bytes(), opts)?;
    /// let mut labels = Vec::new();
    /// while let Some(batch) = r.next_batch()? {
    ///     labels.push(batch.groups[0].label.clone());
    ///     r.recycle(batch); // its buffers serve the next batch
    /// }
    /// assert_eq!(labels, ["A", "B"]);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn recycle(&mut self, batch: Batch) {
        let Batch {
            mut raw,
            mut rows,
            groups,
            ..
        } = batch;
        raw.clear();
        rows.clear();
        // Two of each are in flight at most (one read while one is processed).
        if self.spare.raw.len() < 2 {
            self.spare.raw.push(raw);
        }
        if self.spare.rows.len() < 2 {
            self.spare.rows.push(rows);
        }
        for g in groups {
            if self.spare.records.len() >= 256 {
                break;
            }
            let mut r = g.records;
            r.clear();
            self.spare.records.push(r);
        }
    }

    fn fill_batch(&mut self, batch: &mut Batch, base: usize) -> Result<(), InputError> {
        let ncols = self.header.names.len();
        let cols = self.header.columns.clone();
        let mut last_group: Option<u32> = None;
        loop {
            let Some((p, nfields)) = self.parse_record()? else {
                self.done = true;
                return Ok(());
            };
            // Group label first: it decides whether the batch ends here.
            let label: &[u8] = match cols.group {
                Some(gc) if gc < nfields => self.field(gc).trim_ascii(),
                _ => b"",
            };
            let same =
                last_group.is_some_and(|g| batch.groups[g as usize].label.as_bytes() == label);
            if !same {
                if let Mode::Stream {
                    batch_bytes,
                    first_batch_bytes,
                } = self.opts.mode
                {
                    let limit = if batch.first_row == 0 {
                        first_batch_bytes
                    } else {
                        batch_bytes
                    };
                    if !batch.is_empty() && p.start - base >= limit {
                        // Rewind: this record starts the next batch. A fresh
                        // parser at a record boundary reads it the same way.
                        self.pos = p.start;
                        (self.line, self.prev_cr) = p.before;
                        // It has read already (no BOM to strip): the fast
                        // path may take this record, as csv_core would.
                        self.core = mid_file_parser(self.opts.delimiter);
                        return Ok(());
                    }
                }
            }
            let raw = &self.buf[p.content.0..p.content.1];
            if let Err(e) = check_utf8(p.ascii, raw) {
                return Err(self.utf8_error(
                    &p,
                    e.valid_up_to(),
                    nfields,
                    Some(&self.header.names),
                ));
            }
            if nfields != ncols {
                return Err(InputError::Ragged {
                    line: p.line,
                    found: nfields,
                    expected: ncols,
                    missing: self.header.names.get(nfields).cloned(),
                });
            }
            let gid = if same {
                last_group.unwrap_or(0)
            } else {
                let label = String::from_utf8_lossy(label);
                match batch.group_ids.get(label.as_ref()) {
                    Some(&g) => g,
                    None => {
                        if self.returned_groups.contains(label.as_ref()) {
                            return Err(InputError::GroupReappears {
                                line: p.line,
                                column: cols
                                    .group
                                    .map(|c| self.header.names[c].clone())
                                    .unwrap_or_default(),
                                group: label.into_owned(),
                            });
                        }
                        let g = batch.groups.len() as u32;
                        let label = label.into_owned();
                        let mut group = Group::new(label.clone());
                        group.records = self.spare.records.pop().unwrap_or_default();
                        batch.groups.push(group);
                        batch.group_ids.insert(label, g);
                        g
                    }
                }
            };
            last_group = Some(gid);
            let record = self.typed_record(&p, &cols)?;
            let group = &mut batch.groups[gid as usize];
            let station = match cols.station {
                Some(sc) => group
                    .station_id(self.field(sc).trim_ascii())
                    .ok_or_else(|| InputError::TooManyStations {
                        line: p.line,
                        column: self.header.names[sc].clone(),
                        group: group.label.clone(),
                    })?,
                None => None,
            };
            let index = group.records.len() as u32;
            group.records.push(SurveyRecord { station, ..record });
            batch.rows.push(RowRef {
                start: p.content.0,
                end: p.content.1,
                line: p.line,
                group: gid,
                index,
            });
            self.next_row += 1;
        }
    }

    #[inline]
    fn number(&self, i: usize, line: u64) -> Result<f64, InputError> {
        let f = self.field(i).trim_ascii();
        // The common case; its values are always finite.
        if let Some(v) = parse_plain_decimal(f) {
            return Ok(v);
        }
        self.number_slow(i, f, line)
    }

    /// [`Self::number`] for cells that are not plain short decimals.
    #[cold]
    #[inline(never)]
    fn number_slow(&self, i: usize, f: &[u8], line: u64) -> Result<f64, InputError> {
        number_slow(f, line, i + 1, || self.header.names[i].clone())
    }

    #[inline]
    fn typed_record(&self, p: &Parsed, cols: &Columns) -> Result<SurveyRecord, InputError> {
        let mut v = [0.0; 6];
        for (slot, &c) in v.iter_mut().zip(&cols.required) {
            *slot = self.number(c, p.line)?;
        }
        let mut r = record(v, self.next_row, p.line, &self.opts, |i| {
            self.header.names[cols.required[i]].as_str()
        })?;
        r.md = match cols.md {
            Some(mc) if !self.field(mc).trim_ascii().is_empty() => Some(self.number(mc, p.line)?),
            _ => None,
        };
        Ok(r)
    }
}

/// Parses one numeric cell as the reader does (surrounding spaces ignored;
/// an empty cell, text that is not a number and a non-finite number are
/// errors naming `line`, `column` and its 1-based `field`). For callers
/// whose cells are text from elsewhere (a data frame's text column).
///
/// ```
/// use magfix_cli::input::{parse_number, InputError};
/// assert_eq!(parse_number(b" 1.5e3 ", 2, "bx", 4)?, 1500.0);
/// let e = parse_number(b"inf", 7, "bz", 6).unwrap_err();
/// assert_eq!(e.to_string(), "line 7, column 'bz' (field 6): 'inf' is not a finite number");
/// assert!(matches!(parse_number(b"", 3, "gx", 1), Err(InputError::EmptyCell { line: 3, .. })));
/// # Ok::<(), InputError>(())
/// ```
pub fn parse_number(cell: &[u8], line: u64, column: &str, field: usize) -> Result<f64, InputError> {
    let f = cell.trim_ascii();
    if let Some(v) = parse_plain_decimal(f) {
        return Ok(v);
    }
    number_slow(f, line, field, || column.to_string())
}

/// A cell that is not a plain short decimal (`f` trimmed): the general
/// parse, and the errors.
#[cold]
#[inline(never)]
fn number_slow(
    f: &[u8],
    line: u64,
    field: usize,
    column: impl Fn() -> String,
) -> Result<f64, InputError> {
    if f.is_empty() {
        return Err(InputError::EmptyCell {
            line,
            column: column(),
            field,
        });
    }
    let v = std::str::from_utf8(f)
        .ok()
        .and_then(|s| s.parse::<f64>().ok());
    match v {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(InputError::NonFinite {
            line,
            column: column(),
            field,
            text: shorten(f),
        }),
        None => Err(InputError::NotNumber {
            line,
            column: column(),
            field,
            text: shorten(f),
        }),
    }
}

/// The record of one row from its six readings `v` (gx, gy, gz, bx, by,
/// bz as the input has them): an all-zero G or B is an error naming
/// `line` and the three columns (`name(i)` names reading `i`); the axis
/// maps of `opts` put G and B in magfix's tool frame. `row` is the 0-based
/// data row. The station and md are left for the caller (the reader
/// parses md after these checks).
///
/// ```
/// use magfix_cli::input::{record, InputError, ReadOptions};
/// let names = ["gx", "gy", "gz", "bx", "by", "bz"];
/// let r = record([0.0, 0.0, 1.0, 2e4, 0.0, 4e4], 5, 7, &ReadOptions::default(), |i| names[i])?;
/// assert_eq!((r.row, r.md, r.sample.b.x), (5, None, 2e4));
/// let e = record([0.0; 6], 0, 2, &ReadOptions::default(), |i| names[i]).unwrap_err();
/// assert!(matches!(e, InputError::ZeroGravity { line: 2, .. }));
/// # Ok::<(), InputError>(())
/// ```
#[inline]
pub fn record<'a>(
    v: [f64; 6],
    row: usize,
    line: u64,
    opts: &ReadOptions,
    name: impl Fn(usize) -> &'a str,
) -> Result<SurveyRecord, InputError> {
    let names = |idx: std::ops::Range<usize>| idx.map(&name).collect::<Vec<_>>().join(", ");
    if v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0 {
        return Err(InputError::ZeroGravity {
            line,
            columns: names(0..3),
        });
    }
    if v[3] == 0.0 && v[4] == 0.0 && v[5] == 0.0 {
        return Err(InputError::ZeroField {
            line,
            columns: names(3..6),
        });
    }
    let mut g = Vector3::new(v[0], v[1], v[2]);
    let mut b = Vector3::new(v[3], v[4], v[5]);
    if !opts.g_axes.is_identity() {
        g = opts.g_axes.apply(&g);
    }
    if !opts.b_axes.is_identity() {
        b = opts.b_axes.apply(&b);
    }
    Ok(SurveyRecord {
        row,
        station: None,
        md: None,
        sample: Sample::new(g, b),
    })
}

/// A whole survey read at once: header and one batch.
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// let s = read_survey("gx,gy,gz,bx,by,bz,md\n0,0,1,1,0,1,12.5\n".as_bytes(), ReadOptions::default())?;
/// assert_eq!(s.header.columns.md, Some(6));
/// assert_eq!(s.batch.groups[0].records[0].md, Some(12.5));
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// The header.
    pub header: Header,
    /// All rows.
    pub batch: Batch,
}

/// Reads a whole survey (groups may be interleaved).
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// let s = read_survey("gx,gy,gz,bx,by,bz\n0,0,1,1,2,3\n".as_bytes(), ReadOptions::default())?;
/// assert_eq!(s.batch.groups[0].records[0].sample.b.z, 3.0);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
pub fn read_survey<R: Read>(src: R, opts: ReadOptions) -> Result<Survey, InputError> {
    let mut r = SurveyReader::new(
        src,
        ReadOptions {
            mode: Mode::Whole,
            ..opts
        },
    )?;
    let batch = r.next_batch()?.unwrap_or_else(|| Batch::new(Vec::new(), 0));
    Ok(Survey {
        header: r.header.clone(),
        batch,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &[u8]) -> Result<Survey, InputError> {
        read_survey(s, ReadOptions::default())
    }

    #[test]
    fn plain_decimals_parse_exactly_like_std() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
        for s in [
            "0",
            "-0",
            "-0.0",
            "+1.5",
            ".5",
            "5.",
            "-4.246404",
            "9007199254740992",
            "0.000000123456789012",
        ] {
            let want: f64 = s.parse().unwrap();
            assert_eq!(
                parse_plain_decimal(s.as_bytes()).map(f64::to_bits),
                Some(want.to_bits()),
                "{s}"
            );
        }
        for s in [
            "",
            "-",
            ".",
            "1e5",
            "1.2.3",
            "nan",
            "inf",
            "1,5",
            "9007199254740993",
            "12345678901234567890",
        ] {
            assert_eq!(parse_plain_decimal(s.as_bytes()), None, "{s}");
        }
        // Random digit strings with a sign and a point anywhere: the fast
        // path, when it answers, gives std's bits. Fixed seed.
        let strat = (
            any::<bool>(),
            prop::collection::vec(0u8..10, 1..22),
            0usize..22,
        );
        let config = Config {
            cases: 3000,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[3u8; 32]));
        runner
            .run(&strat, |(neg, digits, dot)| {
                let mut s = String::from(if neg { "-" } else { "" });
                for (i, d) in digits.iter().enumerate() {
                    if i == dot.min(digits.len()) {
                        s.push('.');
                    }
                    s.push((b'0' + d) as char);
                }
                let want: f64 = s.parse().unwrap();
                if let Some(v) = parse_plain_decimal(s.as_bytes()) {
                    prop_assert_eq!(v.to_bits(), want.to_bits(), "{}", s);
                }
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn swar_digits_agree_with_the_digit_loop() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
        // Hand-picked: both runs at their limits, points at either end, bytes
        // next to '0' and '9' in ASCII, two points, signs inside.
        for s in [
            "12345678.87654321",
            "12345678.",
            ".12345678",
            "00000000.00000001",
            "99999999.99999999",
            "1234567.8",
            "123456789.1",
            "1.23456789",
            "1234.567",
            "12345678",
            "1234/678.1",
            "1234:678.1",
            "1.2.34567",
            "123-5678.0",
            "........",
        ] {
            let b = s.as_bytes();
            if let Some(v) = plain_digits_swar(b) {
                assert_eq!(Some(v), plain_digits(b), "{s}");
            }
        }
        assert_eq!(
            plain_digits_swar(b"12345678.7654321"),
            Some((123456787654321, 7))
        );
        assert_eq!(plain_digits_swar(b"12345678.87654321"), None, "too long");
        assert_eq!(
            plain_digits_swar(b"-0.49969"),
            None,
            "a sign is not a digit"
        );
        // Random strings of digits and the bytes around them: when the SWAR
        // path answers it agrees with the loop, and it answers for every
        // string of its form. Fixed seed.
        let strat =
            prop::collection::vec(prop::sample::select(b"0123456789./:-e ".to_vec()), 6..20);
        let config = Config {
            cases: 3000,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[5u8; 32]));
        runner
            .run(&strat, |mut b| {
                // Mostly digits with one point, sometimes anything.
                if b[0] != b' ' {
                    for c in b.iter_mut() {
                        if !c.is_ascii_digit() {
                            *c = b'7';
                        }
                    }
                    let k = usize::from(b[1] - b'0') * b.len() / 10;
                    b[k] = b'.';
                }
                let fast = plain_digits_swar(&b);
                let slow = plain_digits(&b);
                if fast.is_some() {
                    prop_assert_eq!(fast, slow, "{:?}", String::from_utf8_lossy(&b));
                }
                let dot = b.iter().position(|&c| c == b'.');
                let form = (8..=16).contains(&b.len())
                    && slow.is_some()
                    && dot.is_some_and(|d| d <= 8 && b.len() - d - 1 <= 8);
                prop_assert_eq!(fast.is_some(), form, "{:?}", String::from_utf8_lossy(&b));
                Ok(())
            })
            .unwrap();
    }

    /// One parsed record: fields, start, content start, line, line counter
    /// and CR state after it; or the error that ended the parse.
    type Seen = Result<(Vec<Vec<u8>>, usize, usize, u64, u64, bool), String>;

    /// Every record of `body` (after a header) as parsed with the in-place
    /// fast path and with csv_core alone: fields, spans, lines.
    fn records_both_ways(body: &[u8]) -> [Vec<Seen>; 2] {
        let mut input = b"gx,gy,gz,bx,by,bz\n".to_vec();
        input.extend_from_slice(body);
        [true, false].map(|fast| {
            let mut r = SurveyReader::new(&input[..], ReadOptions::default()).unwrap();
            r.plain_fast = fast;
            let mut out = Vec::new();
            loop {
                match r.parse_record() {
                    Ok(Some((p, n))) => {
                        let fields = (0..n).map(|i| r.field(i).to_vec()).collect();
                        out.push(Ok((
                            fields,
                            p.start,
                            p.content.0,
                            p.line,
                            r.line,
                            r.prev_cr,
                        )));
                        assert_eq!(r.pos, r.buf.len().min(r.pos));
                    }
                    Ok(None) => return out,
                    Err(e) => {
                        out.push(Err(e.to_string()));
                        return out;
                    }
                }
            }
        })
    }

    #[test]
    fn in_place_split_reads_like_csv_core() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
        for body in [
            &b"1,2\r\n3,4\r\n"[..],
            b"1,2\r3,4\r\r5,6",
            b"1,2\n\n\r\n3,\"a\r\nb\"\n4,5\n",
            b"\"q\"\"x\",2\n1,a\"b\n,\n",
            b"\xEF\xBB\xBFa,b\n\xC3\xA9,\xFF\n",
            b"12345678,123456789012345678\r\n",
        ] {
            let [fast, slow] = records_both_ways(body);
            assert_eq!(fast, slow, "{:?}", String::from_utf8_lossy(body));
        }
        // Random bodies of the bytes that matter. Fixed seed.
        let strat = prop::collection::vec(
            prop::sample::select(b"1a,,\"\r\n\n \xC3\xA9\xFF".to_vec()),
            0..60,
        );
        let config = Config {
            cases: 2000,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]));
        runner
            .run(&strat, |body| {
                let [fast, slow] = records_both_ways(&body);
                prop_assert_eq!(fast, slow, "{:?}", String::from_utf8_lossy(&body));
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn in_place_split_across_read_blocks() {
        // More than one read block of CRLF rows (one with a quoted line
        // break), so rows straddle the block boundary.
        let mut body = Vec::new();
        let mut i = 0;
        while body.len() < READ_BLOCK + 4096 {
            if i % 5000 == 17 {
                body.extend_from_slice(b"\"x\r\ny\",2\r\n");
            }
            body.extend_from_slice(format!("{i},-0.{i:07}\r\n").as_bytes());
            i += 1;
        }
        let [fast, slow] = records_both_ways(&body);
        assert_eq!(fast.len(), slow.len());
        assert!(fast == slow, "the two readers differ");
    }

    #[test]
    fn ascii_fast_path_keeps_utf8_errors() {
        // The bad byte after quoted CRLF: its line and column are named.
        let e = read(b"gx,gy,gz,bx,by,bz,n\n0,0,1,1,1,1,\"a\r\n\xFF\"\n").unwrap_err();
        assert!(
            matches!(e, InputError::NotUtf8 { line: 3, ref column } if column.as_deref() == Some("n")),
            "{e}"
        );
        // Unquoted, in the fast path.
        let e =
            read(b"gx,gy,gz,bx,by,bz,n\r\n0,0,1,1,1,1,ok\r\n0,0,1,1,1,1,\xC3(\r\n").unwrap_err();
        assert!(
            matches!(e, InputError::NotUtf8 { line: 3, ref column } if column.as_deref() == Some("n")),
            "{e}"
        );
        // Valid non-ASCII text is fine.
        let s = read("gx,gy,gz,bx,by,bz,n\n0,0,1,1,1,1,défaut\n".as_bytes()).unwrap();
        assert_eq!(s.batch.raw_row(0), "0,0,1,1,1,1,défaut".as_bytes());
    }

    #[test]
    fn lone_cr_and_double_bom() {
        let s = read(b"gx,gy,gz,bx,by,bz\r0,0,1,1,1,1\r\r0,0,1,2,2,2\r").unwrap();
        assert_eq!(s.batch.len(), 2);
        assert_eq!(s.batch.line(0), 2);
        assert_eq!(
            s.batch.line(1),
            4,
            "a lone CR is a line break, an empty line counts"
        );
        assert_eq!(s.batch.groups[0].records[1].sample.b.x, 2.0);
        // csv_core strips a second BOM on its first read: the header is
        // always left to it, so this stays as it was.
        let s = read(b"\xEF\xBB\xBF\xEF\xBB\xBFgx,gy,gz,bx,by,bz\n0,0,1,1,1,1\n").unwrap();
        assert_eq!(s.header.names[0], "gx");
    }

    #[test]
    fn stations_repeat_and_change() {
        let s = read(b"station,gx,gy,gz,bx,by,bz\nS1,0,0,1,1,1,1\nS1,0,0,1,1,1,1\n\"S2\",0,0,1,1,1,1\nS1 ,0,0,1,1,1,1\n  ,0,0,1,1,1,1\nS2,0,0,1,1,1,1\n").unwrap();
        let g = &s.batch.groups[0];
        let st: Vec<_> = g.records.iter().map(|r| r.station).collect();
        assert_eq!(st, [Some(0), Some(0), Some(1), Some(0), None, Some(1)]);
        assert_eq!(g.stations, ["S1", "S2"]);
    }

    #[test]
    fn line_breaks_counted_like_an_editor() {
        let mut cr = false;
        assert_eq!(count_breaks(b"a\r\nb\nc\rd", &mut cr), 3);
        assert!(!cr);
        assert_eq!(count_breaks(b"x\r", &mut cr), 1);
        assert!(cr);
        assert_eq!(
            count_breaks(b"\ny", &mut cr),
            0,
            "LF after CR of the previous span"
        );
    }

    #[test]
    fn crlf_bom_and_quoted_newlines() {
        let s = read(
            b"\xEF\xBB\xBFgx,gy,gz,bx,by,bz,c\r\n0,0,1,1,1,1,\"a\r\nb\"\r\n\r\n0,0,1,2,2,2,z\r\n",
        )
        .unwrap();
        assert_eq!(s.header.raw, b"gx,gy,gz,bx,by,bz,c");
        assert_eq!(s.batch.raw_row(0), b"0,0,1,1,1,1,\"a\r\nb\"");
        assert_eq!(s.batch.line(0), 2);
        // Row 1 starts after the quoted line break and a blank line.
        assert_eq!(s.batch.line(1), 5);
        assert_eq!(s.batch.raw_row(1), b"0,0,1,2,2,2,z");
    }

    #[test]
    fn no_trailing_newline() {
        let s = read(b"gx,gy,gz,bx,by,bz\n0,0,1,1,1,1").unwrap();
        assert_eq!(s.batch.len(), 1);
        assert_eq!(s.batch.raw_row(0), b"0,0,1,1,1,1");
    }

    #[test]
    fn stations_interned_per_group() {
        let s = read(b"group,station,gx,gy,gz,bx,by,bz\nA,s1,0,0,1,1,1,1\nA,s2,0,0,1,1,1,1\nB,s2,0,0,1,1,1,1\nA,s1,0,0,1,1,1,1\nA,,0,0,1,1,1,1\n").unwrap();
        let a = &s.batch.groups[0];
        let st: Vec<_> = a.records.iter().map(|r| r.station).collect();
        assert_eq!(st, vec![Some(0), Some(1), Some(0), None]);
        assert_eq!(s.batch.groups[1].records[0].station, Some(0));
        assert_eq!(s.batch.row_group(3), (0, 2));
        assert_eq!(a.records[2].row, 3);
    }

    #[test]
    fn streaming_cuts_at_group_changes_only() {
        let mut csv = b"group,gx,gy,gz,bx,by,bz\n".to_vec();
        for g in ["A", "B", "C"] {
            for _ in 0..5 {
                csv.extend_from_slice(format!("{g},0,0,1,1,1,1\n").as_bytes());
            }
        }
        let opts = ReadOptions {
            mode: Mode::Stream {
                batch_bytes: 1,
                first_batch_bytes: 1,
            },
            ..Default::default()
        };
        let mut r = SurveyReader::new(&csv[..], opts).unwrap();
        let mut labels = Vec::new();
        let mut lines = Vec::new();
        while let Some(b) = r.next_batch().unwrap() {
            assert_eq!(b.groups.len(), 1);
            labels.push(b.groups[0].label.clone());
            lines.push(b.line(0));
            assert_eq!(
                b.raw_row(0),
                format!("{},0,0,1,1,1,1", b.groups[0].label).as_bytes()
            );
        }
        assert_eq!(labels, ["A", "B", "C"]);
        assert_eq!(lines, [2, 7, 12]);
    }

    /// A data row starting with a BOM (U+FEFF in its first cell) right at a
    /// streaming batch boundary: the fresh csv_core parser made for the rewind
    /// took it for a file's BOM and dropped it from that row's cells only, so
    /// one group split into two ("B" and "\u{feff}B").
    #[test]
    fn a_bom_in_a_row_at_a_batch_boundary_is_data() {
        let bom_b = "\u{feff}B";
        let mut csv = b"group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,1,1\n".to_vec();
        for _ in 0..3 {
            csv.extend_from_slice(format!("{bom_b},0,0,1,1,1,1\n").as_bytes());
        }
        let opts = ReadOptions {
            mode: Mode::Stream {
                batch_bytes: 1,
                first_batch_bytes: 1,
            },
            ..Default::default()
        };
        let mut r = SurveyReader::new(&csv[..], opts).unwrap();
        let mut groups = Vec::new();
        while let Some(b) = r.next_batch().unwrap() {
            for g in &b.groups {
                groups.push((g.label.clone(), g.records.len()));
            }
        }
        assert_eq!(groups, [("A".to_string(), 1), (bom_b.to_string(), 3)]);
    }

    #[test]
    fn streaming_detects_reappearing_group() {
        let csv = b"group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,1,1\nB,0,0,1,1,1,1\nA,0,0,1,1,1,1\n";
        let opts = ReadOptions {
            mode: Mode::Stream {
                batch_bytes: 1,
                first_batch_bytes: 1,
            },
            ..Default::default()
        };
        let mut r = SurveyReader::new(&csv[..], opts).unwrap();
        r.next_batch().unwrap();
        r.next_batch().unwrap();
        let e = r.next_batch().unwrap_err();
        assert!(
            matches!(e, InputError::GroupReappears { line: 4, .. }),
            "{e}"
        );
        // The whole file handles it.
        let s = read(csv).unwrap();
        assert_eq!(s.batch.groups.len(), 2);
        assert_eq!(s.batch.row_group(2), (0, 1));
    }

    #[test]
    fn header_only_gives_no_batch() {
        let s = read(b"gx,gy,gz,bx,by,bz\n").unwrap();
        assert!(s.batch.is_empty());
        assert!(matches!(read(b"").unwrap_err(), InputError::Empty));
        assert!(matches!(
            read(b"\xEF\xBB\xBF\n\n").unwrap_err(),
            InputError::Empty
        ));
    }
}

/// Review tests: the whole reader, fast paths on and off, and an
/// independent reference built on the `csv` crate and `str::parse`.
#[cfg(test)]
mod review_tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    use std::fmt::Write as _;

    fn bits(v: &Vector3<f64>) -> [u64; 3] {
        [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
    }

    /// Everything one batch holds, as text (floats as bits).
    fn render_batch(b: &Batch, out: &mut String) {
        let _ = writeln!(out, "batch first_row={}", b.first_row);
        for i in 0..b.len() {
            let _ = writeln!(
                out,
                "row {:?} line {} at {:?}",
                String::from_utf8_lossy(b.raw_row(i)),
                b.line(i),
                b.row_group(i)
            );
            assert_eq!(b.line_of_row(b.first_row + i), Some(b.line(i)));
        }
        for g in &b.groups {
            let _ = writeln!(out, "group {:?} stations {:?}", g.label, g.stations);
            for r in &g.records {
                let _ = writeln!(
                    out,
                    "  rec {} {:?} {:?} {:?} {:?}",
                    r.row,
                    r.station,
                    r.md.map(f64::to_bits),
                    bits(&r.sample.g),
                    bits(&r.sample.b)
                );
            }
        }
    }

    fn render_err(e: &InputError, out: &mut String) {
        let _ = writeln!(out, "error {e} / {e:?}");
    }

    /// The reader's whole output for `input`, with the in-place split on or
    /// off: header, every batch, the first error.
    fn outcome(input: &[u8], opts: &ReadOptions, fast: bool) -> String {
        let mut out = String::new();
        let mut r = match SurveyReader::new(input, opts.clone()) {
            Ok(r) => r,
            Err(e) => {
                render_err(&e, &mut out);
                return out;
            }
        };
        r.plain_fast = fast;
        let _ = writeln!(out, "header {:?}", r.header());
        loop {
            match r.next_batch() {
                Ok(Some(b)) => {
                    render_batch(&b, &mut out);
                    r.recycle(b);
                }
                Ok(None) => break,
                Err(e) => {
                    render_err(&e, &mut out);
                    break;
                }
            }
        }
        out
    }

    /// Editor line breaks in `s[..end]` (LF, CRLF, lone CR), looking at
    /// `s[end]` for a CR at the end.
    fn ref_breaks(s: &[u8], from: usize, end: usize) -> u64 {
        let mut n = 0;
        for i in from..end {
            n += u64::from(s[i] == b'\n' || (s[i] == b'\r' && s.get(i + 1) != Some(&b'\n')));
        }
        n
    }

    fn ref_number(f: &[u8], line: u64, i: usize, names: &[String]) -> Result<f64, InputError> {
        let f = f.trim_ascii();
        let column = names[i].clone();
        if f.is_empty() {
            return Err(InputError::EmptyCell {
                line,
                column,
                field: i + 1,
            });
        }
        match std::str::from_utf8(f)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
        {
            Some(v) if v.is_finite() => Ok(v),
            Some(_) => Err(InputError::NonFinite {
                line,
                column,
                field: i + 1,
                text: shorten(f),
            }),
            None => Err(InputError::NotNumber {
                line,
                column,
                field: i + 1,
                text: shorten(f),
            }),
        }
    }

    /// What [`outcome`] gives in [`Mode::Whole`], computed independently:
    /// records and positions from the `csv` crate, numbers from
    /// `str::parse`. `None` when the header is not one it handles.
    fn reference(input: &[u8], delimiter: u8) -> Option<String> {
        let body = input.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(input);
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .delimiter(delimiter)
            .from_reader(body);
        let mut recs = Vec::new();
        let mut rec = csv::ByteRecord::new();
        loop {
            let start = rdr.position().byte() as usize;
            if !rdr.read_byte_record(&mut rec).ok()? {
                break;
            }
            let end = rdr.position().byte() as usize;
            let c0 = start
                + body[start..end]
                    .iter()
                    .take_while(|b| matches!(b, b'\r' | b'\n'))
                    .count();
            let trail = body[c0..end]
                .iter()
                .rev()
                .take_while(|b| matches!(b, b'\r' | b'\n'))
                .count();
            recs.push((c0, end - trail, rec.clone()));
        }
        let open = open_at_end(body, delimiter, &recs);
        let mut out = String::new();
        if let (Some(e), 1) = (&open, recs.len()) {
            render_err(e, &mut out);
            return Some(out);
        }
        let (h0, h1, head) = recs.first()?;
        std::str::from_utf8(&body[*h0..*h1]).ok()?;
        let names: Vec<String> = head
            .iter()
            .map(|f| String::from_utf8_lossy(f).trim().to_string())
            .collect();
        let find = |n: &str| names.iter().position(|x| x.eq_ignore_ascii_case(n));
        let required: Vec<usize> = REQUIRED.iter().map(|n| find(n)).collect::<Option<_>>()?;
        let (gc, sc, mc) = (find("group"), find("station"), find("md"));
        let header = Header {
            raw: body[*h0..*h1].to_vec(),
            names: names.clone(),
            columns: Columns {
                required: required.clone().try_into().ok()?,
                station: sc,
                md: mc,
                group: gc,
            },
            line: 1 + ref_breaks(body, 0, *h0),
        };
        let _ = writeln!(out, "header {header:?}");
        // (label, stations, records)
        let mut groups: Vec<(String, Vec<String>, Vec<String>)> = Vec::new();
        let mut rows = Vec::new();
        let mut err = None;
        // Lines counted incrementally (`line` is that of byte `at`).
        let (mut at, mut line) = (*h0, header.line);
        for (k, (c0, c1, rec)) in recs.iter().enumerate().skip(1) {
            let row = k - 1;
            line += ref_breaks(body, at, *c0);
            at = *c0;
            let line = line;
            let content = &body[*c0..*c1];
            if let (Some(e), true) = (&open, k + 1 == recs.len()) {
                let InputError::UnclosedQuote { line, .. } = e else {
                    unreachable!()
                };
                // Named by the header (the open field is the record's last).
                let i = rec.len() - 1;
                let column = match names.get(i) {
                    Some(n) => format!("column '{n}' (field {})", i + 1),
                    None => format!("field {}", i + 1),
                };
                err = Some(InputError::UnclosedQuote {
                    line: *line,
                    column,
                });
                break;
            }
            if let Err(e) = std::str::from_utf8(content) {
                let column = (0..rec.len())
                    .find(|&i| std::str::from_utf8(&rec[i]).is_err())
                    .map(|i| names.get(i).cloned().unwrap_or(format!("field {}", i + 1)));
                let line = line + ref_breaks(content, 0, e.valid_up_to());
                err = Some(InputError::NotUtf8 { line, column });
                break;
            }
            if rec.len() != names.len() {
                err = Some(InputError::Ragged {
                    line,
                    found: rec.len(),
                    expected: names.len(),
                    missing: names.get(rec.len()).cloned(),
                });
                break;
            }
            let label = gc.map_or(String::new(), |g| {
                String::from_utf8_lossy(rec[g].trim_ascii()).into_owned()
            });
            let gi = match groups.iter().position(|g| g.0 == label) {
                Some(g) => g,
                None => {
                    groups.push((label, Vec::new(), Vec::new()));
                    groups.len() - 1
                }
            };
            let mut v = [0.0; 6];
            let mut bad = None;
            for (slot, &c) in v.iter_mut().zip(&required) {
                match ref_number(&rec[c], line, c, &names) {
                    Ok(x) => *slot = x,
                    Err(e) => {
                        bad = Some(e);
                        break;
                    }
                }
            }
            let join = |idx: &[usize]| {
                idx.iter()
                    .map(|&i| names[i].as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            if bad.is_none() && v[..3].iter().all(|&x| x == 0.0) {
                bad = Some(InputError::ZeroGravity {
                    line,
                    columns: join(&required[..3]),
                });
            }
            if bad.is_none() && v[3..].iter().all(|&x| x == 0.0) {
                bad = Some(InputError::ZeroField {
                    line,
                    columns: join(&required[3..]),
                });
            }
            let mut md = None;
            if bad.is_none() {
                if let Some(m) = mc.filter(|&m| !rec[m].trim_ascii().is_empty()) {
                    match ref_number(&rec[m], line, m, &names) {
                        Ok(x) => md = Some(x),
                        Err(e) => bad = Some(e),
                    }
                }
            }
            if let Some(e) = bad {
                err = Some(e);
                break;
            }
            let g = &mut groups[gi];
            let station = sc.and_then(|s| {
                let t = String::from_utf8_lossy(rec[s].trim_ascii()).into_owned();
                (!t.is_empty()).then(|| match g.1.iter().position(|x| *x == t) {
                    Some(id) => id as u32,
                    None => {
                        g.1.push(t);
                        (g.1.len() - 1) as u32
                    }
                })
            });
            let g_ = Vector3::new(v[0], v[1], v[2]);
            let b_ = Vector3::new(v[3], v[4], v[5]);
            let index = g.2.len();
            g.2.push(format!(
                "  rec {} {:?} {:?} {:?} {:?}",
                row,
                station,
                md.map(f64::to_bits),
                bits(&g_),
                bits(&b_)
            ));
            rows.push(format!(
                "row {:?} line {} at {:?}",
                String::from_utf8_lossy(content),
                line,
                (gi, index)
            ));
        }
        if let Some(e) = err {
            render_err(&e, &mut out);
            return Some(out);
        }
        if rows.is_empty() {
            return Some(out);
        }
        let _ = writeln!(out, "batch first_row=0");
        for r in rows {
            let _ = writeln!(out, "{r}");
        }
        for (label, stations, recs) in groups {
            let _ = writeln!(out, "group {label:?} stations {stations:?}");
            for r in recs {
                let _ = writeln!(out, "{r}");
            }
        }
        Some(out)
    }

    /// The error [`reference`] expects when the last of `recs` (records of
    /// `body` read by the `csv` crate) ends inside a quoted field, found
    /// without a state machine of our own: appending `"`, the delimiter and
    /// a letter to the input leaves that record's fields as they were plus
    /// one field holding the letter exactly when the appended quote closes
    /// an open field (after an unquoted byte it would be literal; at a
    /// field's start it would open a field; after a closing quote it would
    /// be an escaped quote; after a line end it would start a record). The
    /// quote opened where the open field's text (as read) begins. The
    /// column is given as `field N` (the header's names are not known here;
    /// the caller names data columns).
    fn open_at_end(
        body: &[u8],
        delimiter: u8,
        recs: &[(usize, usize, csv::ByteRecord)],
    ) -> Option<InputError> {
        let (_, _, last) = recs.last()?;
        let letter = if delimiter == b'z' { b'y' } else { b'z' };
        let mut more = body.to_vec();
        more.extend_from_slice(&[b'"', delimiter, letter]);
        let reread: Vec<csv::ByteRecord> = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .delimiter(delimiter)
            .from_reader(&more[..])
            .byte_records()
            .collect::<Result<_, _>>()
            .ok()?;
        let mut expected: Vec<&[u8]> = last.iter().collect();
        let letter = [letter];
        expected.push(&letter);
        let closed = reread.len() == recs.len()
            && reread
                .last()
                .is_some_and(|r| r.iter().eq(expected.iter().copied()));
        if !closed {
            return None;
        }
        let field = &last[last.len() - 1];
        let line = 1 + ref_breaks(body, 0, body.len()) - ref_breaks(field, 0, field.len());
        Some(InputError::UnclosedQuote {
            line,
            column: format!("field {}", last.len()),
        })
    }

    /// A number cell: mostly plain decimals of every length and form (the
    /// SWAR and digit-loop paths, and past them), sometimes anything
    /// `str::parse` might see.
    fn number_cell() -> impl Strategy<Value = Vec<u8>> {
        let plain = (
            prop::sample::select(vec!["", "", "-", "+"]),
            prop::collection::vec(0u8..10, 0..12),
            prop::sample::select(vec![
                None,
                Some(0usize),
                Some(1),
                Some(3),
                Some(8),
                Some(17),
            ]),
            prop::sample::select(vec!["", "", "", " ", "\t", "  "]),
            prop::sample::select(vec!["", "", "", " ", "\t"]),
        )
            .prop_map(|(sign, digits, dot, pre, post)| {
                let mut s = format!("{pre}{sign}");
                for (i, d) in digits.iter().enumerate() {
                    if dot == Some(i) {
                        s.push('.');
                    }
                    s.push((b'0' + d) as char);
                }
                if dot.is_some_and(|d| d >= digits.len()) {
                    s.push('.');
                }
                s.push_str(post);
                s.into_bytes()
            });
        let odd = prop::sample::select(vec![
            &b""[..],
            b" ",
            b".",
            b"-",
            b"+",
            b"+-1",
            b"--1",
            b".5",
            b"-.5",
            b"5.",
            b"+.5e1",
            b"1e5",
            b"1E-3",
            b"2e308",
            b"1e-400",
            b"inf",
            b"-inf",
            b"+infinity",
            b"NaN",
            b"nan",
            b"0x10",
            b"1_0",
            b"1.2.3",
            b"12345678.87654321",
            b"99999999.99999999",
            b"00000000.00000001",
            b"9007199254740993",
            b"9007199254740992.5",
            b"123456789012345678901234",
            b"0.1234567890123456789012",
            b"\"1.5\"",
            b"\" -2 \"",
            b"\"1\n2\"",
            b"\"3\r\n\"",
            b"1\"5",
            b"\xEF\xBC\x91",
            b"\xC3\xA9",
            b"\xFF",
            b"\x0c1\x0c",
            b"\xEF\xBB\xBF1",
        ])
        .prop_map(|s| s.to_vec());
        prop_oneof![6 => plain, 1 => odd]
    }

    /// A plain decimal that parses (at least one digit).
    fn clean_number() -> impl Strategy<Value = Vec<u8>> {
        (
            prop::sample::select(vec!["", "", "-", "+"]),
            prop::collection::vec(0u8..10, 1..18),
            prop::sample::select(vec![None, Some(0usize), Some(1), Some(2), Some(5), Some(8)]),
        )
            .prop_map(|(sign, digits, dot)| {
                let mut s = sign.to_string();
                for (i, d) in digits.iter().enumerate() {
                    if dot == Some(i) {
                        s.push('.');
                    }
                    s.push((b'0' + d) as char);
                }
                s.into_bytes()
            })
    }

    fn text_cell(choices: Vec<&'static [u8]>) -> impl Strategy<Value = Vec<u8>> {
        prop::sample::select(choices).prop_map(|s| s.to_vec())
    }

    /// One data row: group, station, seven numbers (gx..bz, md), note;
    /// what ends it; a blank line before it; a cell dropped or added.
    type Row = (
        Vec<u8>,
        Vec<u8>,
        Vec<Vec<u8>>,
        Vec<u8>,
        &'static [u8],
        &'static [u8],
        u8,
    );

    fn row() -> impl Strategy<Value = Row> {
        (
            text_cell(vec![b"A", b"A", b"B", b" A ", b"\"A\"", b"", b"\xC3\xA9"]),
            text_cell(vec![
                b"S1",
                b"S1",
                b"S1",
                b"S2",
                b" S1",
                b"",
                b"\"S2\"",
                b"\xC3\xA9",
                b"S1 ",
            ]),
            prop_oneof![
                1 => prop::collection::vec(number_cell(), 7),
                6 => prop::collection::vec(clean_number(), 7),
            ],
            text_cell(vec![
                b"x",
                b"a b",
                b"",
                b"\"q,\"\"x\"\"\"",
                b"\"two\nlines\"",
                b"\"cr\rlf\r\n\"",
                b"d\xC3\xA9faut",
                b"\xC3(",
                b"12345678",
                b"x",
                b"x",
                b"x",
                b"x",
                b"x",
                b"y",
                b"y",
                b"y",
                b"a\"b",
            ]),
            prop::sample::select(vec![&b"\n"[..], b"\n", b"\r\n", b"\r\n", b"\r"]),
            prop::sample::select(vec![&b""[..], b"", b"", b"", b"\n", b"\r\n\r\n", b"\r"]),
            0u8..40,
        )
    }

    /// Column order variants of the header (names of the `Row` parts).
    const HEADERS: [&[&str]; 3] = [
        &[
            "group", "station", "gx", "gy", "gz", "bx", "by", "bz", "md", "note",
        ],
        &[" GX ", "gy", "gz", "bx", "by", "bz"],
        &[
            "note", "bz", "by", "bx", "gz", "gy", "gx", "Station", "MD", "Group",
        ],
    ];

    /// A file: header variant, delimiter, rows, whether the last row has its
    /// line end, a BOM. Cells holding the delimiter byte are kept only
    /// sometimes (a digit or '.' delimiter would otherwise split every
    /// number).
    fn build(h: usize, delim: u8, rows: &[Row], last_end: bool, bom: bool) -> Vec<u8> {
        let mut out = Vec::new();
        if bom {
            out.extend_from_slice(b"\xEF\xBB\xBF");
        }
        let names = HEADERS[h];
        out.extend_from_slice(names.join(&(delim as char).to_string()).as_bytes());
        out.extend_from_slice(b"\n");
        for (k, (group, station, nums, note, end, blank, ragged)) in rows.iter().enumerate() {
            out.extend_from_slice(blank);
            let mut cells: Vec<Vec<u8>> = names
                .iter()
                .map(|n| match n.trim().to_ascii_lowercase().as_str() {
                    "group" => group.clone(),
                    "station" => station.clone(),
                    "note" => note.clone(),
                    n => {
                        let i = ["gx", "gy", "gz", "bx", "by", "bz", "md"]
                            .iter()
                            .position(|x| *x == n)
                            .unwrap_or(0);
                        nums[i].clone()
                    }
                })
                .collect();
            if *ragged != 0 {
                // Mostly: no delimiter bytes inside cells.
                for c in cells.iter_mut() {
                    c.retain(|&b| b != delim);
                }
            }
            match ragged {
                1 => {
                    cells.pop();
                }
                2 => cells.push(b"extra".to_vec()),
                _ => {}
            }
            out.extend_from_slice(&cells.join(&delim));
            if k + 1 < rows.len() || last_end {
                out.extend_from_slice(end);
            }
        }
        out
    }

    const DELIMS: [u8; 8] = [b',', b',', b';', b'\t', b' ', b'1', b'.', b'-'];

    fn check(input: &[u8], delim: u8) -> Result<(), TestCaseError> {
        let whole = ReadOptions {
            delimiter: delim,
            ..ReadOptions::default()
        };
        let fast = outcome(input, &whole, true);
        let slow = outcome(input, &whole, false);
        prop_assert_eq!(
            &fast,
            &slow,
            "fast vs csv_core: {:?}",
            String::from_utf8_lossy(input)
        );
        if let Some(want) = reference(input, delim) {
            prop_assert_eq!(
                &fast,
                &want,
                "reader vs reference: {:?}",
                String::from_utf8_lossy(input)
            );
        }
        // Streaming: rewinds at group changes (a fresh csv_core each time).
        for (batch_bytes, first) in [(1, 1), (40, 90)] {
            let stream = ReadOptions {
                delimiter: delim,
                mode: Mode::Stream {
                    batch_bytes,
                    first_batch_bytes: first,
                },
                ..ReadOptions::default()
            };
            let fast = outcome(input, &stream, true);
            let slow = outcome(input, &stream, false);
            prop_assert_eq!(
                fast,
                slow,
                "stream {}: {:?}",
                batch_bytes,
                String::from_utf8_lossy(input)
            );
        }
        Ok(())
    }

    #[test]
    fn whole_reader_matches_csv_core_and_a_csv_crate_reference() {
        // Hand-written nasty files first.
        for (input, d) in [
            (&b"gx,gy,gz,bx,by,bz\n1,2,3,4,5,6"[..], b','),
            (b"gx;gy;gz;bx;by;bz\r\n 1 ;+2;.5;5.;-0;1e3\r\n\r\n", b';'),
            (b"gx.gy.gz.bx.by.bz\n1.2.3.4.5.6\n", b'.'),
            (b"gx1gy1gz1bx1by1bz\n213141516171\r", b'1'),
            (b"gx-gy-gz-bx-by-bz\n1-2-3-4-5-6\n", b'-'),
            (
                b"gx\tgy\tgz\tbx\tby\tbz\n1\t\"2\n\"\t3\t4\t5\t6\n7\t8\t9\t1\t2\t3\n",
                b'\t',
            ),
            (
                b"\xEF\xBB\xBFgx,gy,gz,bx,by,bz\r1,2,3,4,5,6\r\r1,2,3,4,5,\xFF\r",
                b',',
            ),
            (b"gx,gy,gz,bx,by,bz\n0,0,0,1,1,1\n", b','),
            (b"gx,gy,gz,bx,by,bz\n1,1,1,nan,1,1\n", b','),
            (b"gx,gy,gz,bx,by,bz\n1,1,1,1,1,\n", b','),
            (b"gx,gy,gz,bx,by,bz\n1,1,1,1,1\n", b','),
            (b"gx,gy,gz,bx,by,bz\n\"1,1,1,1,1,1\n", b','),
            (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"a\"\"\r\nb\r\n", b','),
            (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"a\"\"\"", b','),
            (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,a\"", b','),
            (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,", b','),
            (b"gx,gy,\"gz,bx,by,bz\n1,1,1,1,1,1\n", b','),
        ] {
            check(input, d).unwrap();
        }
        let strat = (
            0..HEADERS.len(),
            prop::sample::select(DELIMS.to_vec()),
            prop::collection::vec(row(), 0..10),
            any::<bool>(),
            prop::bool::weighted(0.2),
            // Sometimes the file is cut short: anywhere, or just after a
            // quote byte (an opening one leaves the quote open).
            prop::option::weighted(0.4, (any::<bool>(), any::<prop::sample::Index>())),
        );
        let config = Config {
            cases: 400,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner = TestRunner::new_with_rng(
            config,
            TestRng::from_seed(RngAlgorithm::ChaCha, &[11u8; 32]),
        );
        runner
            .run(&strat, |(h, d, rows, last_end, bom, cut)| {
                let mut input = build(h, d, &rows, last_end, bom);
                if let Some((after_quote, at)) = cut {
                    let quotes: Vec<usize> =
                        (0..input.len()).filter(|&i| input[i] == b'"').collect();
                    let len = match quotes.len() {
                        n if after_quote && n > 0 => quotes[at.index(n)] + 1,
                        _ => at.index(input.len() + 1),
                    };
                    input.truncate(len);
                }
                check(&input, d)
            })
            .unwrap();
    }

    /// An unclosed quote at the end of the file was accepted: the rest of
    /// the file became one cell. It is an error naming the line and column
    /// where the quote opened; the reference finds the same.
    #[test]
    fn an_unclosed_quote_is_an_error_where_it_opened() {
        for (input, line, column) in [
            (
                &b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"open\n1,1,1,1,1,1,x\n"[..],
                2,
                "column 'n' (field 7)",
            ),
            (
                b"gx,gy,gz,bx,by,bz,n\r\n\r\n1,1,1,1,1,1,\"a\r\nb\"\"\r\n",
                3,
                "column 'n' (field 7)",
            ),
            (
                b"gx,gy,gz,bx,by,bz\n\"1,1,1,1,1,1\n\n",
                2,
                "column 'gx' (field 1)",
            ),
            (
                b"\xEF\xBB\xBFgx,gy,\"gz,bx,by,bz\n1,1,1,1,1,1\n",
                1,
                "field 3",
            ),
        ] {
            let err = read_survey(input, ReadOptions::default()).unwrap_err();
            let text = err.to_string();
            assert!(
                matches!(&err, InputError::UnclosedQuote { line: l, column: c } if *l == line && c == column),
                "{text}"
            );
            assert!(
                text.starts_with(&format!("line {line}, {column}: the quoted field")),
                "{text}"
            );
            assert!(reference(input, b',').is_some_and(|r| r.contains("UnclosedQuote")));
            check(input, b',').unwrap();
        }
        // Closed quotes at the end are fine, a literal quote inside an
        // unquoted cell too.
        for input in [
            &b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"a\"\"\"\n"[..],
            b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,a\"",
            b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"\"",
        ] {
            assert!(read_survey(input, ReadOptions::default()).is_ok());
            assert!(reference(input, b',').is_some_and(|r| !r.contains("error")));
        }
    }

    #[test]
    fn nasty_rows_straddling_the_read_block_boundary() {
        // Long plain rows up to a little before 1 MiB, then random rows: the
        // block boundary falls inside them (quoted line breaks, CRLF split
        // between blocks, a number cut in two...). Fixed seed, few cases:
        // each reads ~1 MiB five times.
        let strat = (
            0usize..100,
            prop::sample::select(vec![b',', b';', b'.']),
            prop::collection::vec(row(), 1..12),
            any::<bool>(),
        );
        let config = Config {
            cases: 8,
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner = TestRunner::new_with_rng(
            config,
            TestRng::from_seed(RngAlgorithm::ChaCha, &[13u8; 32]),
        );
        runner
            .run(&strat, |(off, d, rows, last_end)| {
                let mut input = build(0, d, &[], true, false);
                let dc = d as char;
                let note = "n".repeat(230);
                // The filler ends (CRLF) at `READ_BLOCK + 1 − off`: for
                // `off = 0` its CR ends the first block, its LF starts the
                // second; for `off = 1` the random rows start the second.
                let target = READ_BLOCK + 1 - off;
                let mut k = 0u64;
                loop {
                    let head = format!("A{dc}S{}{dc}0{dc}0{dc}1{dc}2{dc}0{dc}3{dc}{k}{dc}", k % 3);
                    let room = target - input.len() - head.len() - 2;
                    let last = room < 2 * note.len();
                    input.extend_from_slice(head.as_bytes());
                    let cell = if last { "n".repeat(room) } else { note.clone() };
                    input.extend_from_slice(cell.as_bytes());
                    input.extend_from_slice(b"\r\n");
                    k += 1;
                    if last {
                        break;
                    }
                }
                assert_eq!(input.len(), target);
                let tail = build(0, d, &rows, last_end, false);
                let skip = tail.iter().position(|&b| b == b'\n').unwrap_or(0) + 1;
                input.extend_from_slice(&tail[skip..]);
                check(&input, d)
            })
            .unwrap();
    }
}
