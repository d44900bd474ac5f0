//! A survey given as columns — a data frame's — instead of CSV text: the
//! same header rules ([`resolve_names`]), cell parsing
//! ([`parse_number`]), record checks and axis maps ([`record`]), grouping
//! and station ids as the file reader, then the same correction
//! ([`correct_groups`]) and the added columns before formatting
//! ([`AddedColumns`]). The Python binding is a thin layer over this.
//!
//! **Rows and lines.** Row `i` (0-based) is reported as line `i + 2`: the
//! line it has when the frame is written as CSV with its header on line 1,
//! so an error's message is the one `magfix correct` prints for that file.
//!
//! **Cells.** A numeric column is either floats, where NaN is an empty
//! cell (as a data frame writes NaN to CSV), or text cells parsed as the
//! reader parses a file's. A label column (`station`, the grouping
//! column) is given as codes into its distinct texts (a data frame's
//! factorisation), a negative code being an empty cell; texts are trimmed
//! as the reader trims cells, so two texts equal after trimming are one
//! label.
//!
//! ```
//! use magfix::{CorrectOptions, Method};
//! use magfix_cli::frame::{correct_frame, read_frame, FrameInput, LabelColumn, NumberColumn};
//! let names: Vec<String> = ["well", "gx", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
//! let gz = [1.0, 0.8660254];
//! let (gx, gy) = ([0.0, 0.0], [0.0, -0.5]);
//! let (bx, by, bz) = ([20000.0, 20000.0], [0.0, 0.0], [40000.0, 40000.0]);
//! let wells: Vec<String> = vec!["A".into(), " B ".into()];
//! let input = FrameInput {
//!     names: &names,
//!     group_by: Some("well"),
//!     readings: [&gx, &gy, &gz, &bx, &by, &bz].map(|c| NumberColumn::Floats(c)),
//!     md: None,
//!     station: None,
//!     group: Some(LabelColumn { codes: &[0, 1], labels: &wells }),
//! };
//! let survey = read_frame(&input, &Default::default())?;
//! let opts = CorrectOptions { method: Method::None, ..Default::default() };
//! let (cols, summaries) = correct_frame(&survey, &opts)?;
//! assert_eq!(cols.len(), 2);
//! assert_eq!(summaries[1].group, "B");
//! assert!((cols.inc_deg[1] - 30.0).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::input::{Columns, Group, InputError, ReadOptions, parse_number, record, resolve_names};
use crate::output::AddedColumns;
use crate::run::{RunError, correct_groups};
use magfix::{CorrectOptions, GroupSummary};
use std::collections::HashMap;

/// The line reported for data row 0: the header is line 1.
///
/// ```
/// use magfix_cli::frame::{line_of_row, FIRST_DATA_LINE};
/// assert_eq!(FIRST_DATA_LINE, 2);
/// assert_eq!(line_of_row(5), FIRST_DATA_LINE + 5);
/// ```
pub const FIRST_DATA_LINE: u64 = 2;

/// The line reported for 0-based data row `row`.
///
/// ```
/// assert_eq!(magfix_cli::frame::line_of_row(0), 2);
/// ```
pub fn line_of_row(row: usize) -> u64 {
    row as u64 + FIRST_DATA_LINE
}

/// A numeric column.
///
/// ```
/// use magfix_cli::frame::{read_frame, FrameInput, NumberColumn};
/// let names: Vec<String> = ["gx", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let (zero, one) = ([0.0, 0.0], [1.0, 1.0]);
/// // bx as text cells, parsed as a file's: spaces around a number are allowed.
/// let bx = vec!["20000".to_string(), " 2.5e4 ".to_string()];
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [NumberColumn::Floats(&zero), NumberColumn::Floats(&zero), NumberColumn::Floats(&one),
///                NumberColumn::Texts(&bx), NumberColumn::Floats(&zero), NumberColumn::Floats(&one)],
///     md: None, station: None, group: None,
/// };
/// let s = read_frame(&input, &Default::default())?;
/// assert_eq!(s.groups[0].records[1].sample.b.x, 25_000.0);
/// // A text that is not a number is refused with its line and column.
/// let bad = vec!["20000".to_string(), "2,5e4".to_string()];
/// let input = FrameInput { readings: [NumberColumn::Floats(&zero), NumberColumn::Floats(&zero),
///     NumberColumn::Floats(&one), NumberColumn::Texts(&bad), NumberColumn::Floats(&zero),
///     NumberColumn::Floats(&one)], ..input };
/// assert!(read_frame(&input, &Default::default()).unwrap_err().to_string().starts_with("line 3, column 'bx'"));
/// # Ok::<(), magfix_cli::frame::FrameError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub enum NumberColumn<'a> {
    /// Floats; NaN is an empty cell.
    Floats(&'a [f64]),
    /// Text cells, parsed as a file's cells are.
    Texts(&'a [String]),
}

impl NumberColumn<'_> {
    fn len(&self) -> usize {
        match self {
            NumberColumn::Floats(v) => v.len(),
            NumberColumn::Texts(v) => v.len(),
        }
    }

    /// The cell of row `i`: `Ok(None)` for an empty one; a text that is not
    /// a finite number and an infinite float are errors, as in a file.
    #[inline]
    fn cell(&self, i: usize, name: &str, field: usize) -> Result<Option<f64>, InputError> {
        let line = line_of_row(i);
        match self {
            NumberColumn::Floats(v) => {
                let x = v[i];
                if x.is_finite() {
                    Ok(Some(x))
                } else if x.is_nan() {
                    Ok(None)
                } else {
                    // As a data frame writes it: "inf" or "-inf".
                    let text = if x > 0.0 { "inf" } else { "-inf" };
                    parse_number(text.as_bytes(), line, name, field).map(Some)
                }
            }
            NumberColumn::Texts(v) => {
                let t = v[i].as_bytes().trim_ascii();
                if t.is_empty() {
                    Ok(None)
                } else {
                    parse_number(t, line, name, field).map(Some)
                }
            }
        }
    }

    /// A required cell: empty is an error.
    #[inline]
    fn required(&self, i: usize, name: &str, field: usize) -> Result<f64, InputError> {
        match self.cell(i, name, field)? {
            Some(v) => Ok(v),
            None => parse_number(b"", line_of_row(i), name, field),
        }
    }
}

/// A cell's text as the reader takes a label: ASCII spaces around it
/// removed.
fn trim_cell(s: &str) -> &str {
    s.trim_matches(|c: char| c.is_ascii_whitespace())
}

/// The header's names as the reader takes them: surrounding spaces
/// removed.
///
/// ```
/// let raw = [" GX ".to_string(), "gy".to_string()];
/// assert_eq!(magfix_cli::frame::header_names(&raw), ["GX", "gy"]);
/// ```
pub fn header_names(raw: &[String]) -> Vec<String> {
    raw.iter().map(|n| n.trim().to_string()).collect()
}

/// A label column: per row a code into `labels`, negative for an empty
/// cell.
///
/// ```
/// use magfix_cli::frame::{read_frame, FrameInput, LabelColumn, NumberColumn};
/// let names: Vec<String> = ["station", "gx", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let (zero, one) = ([0.0; 3], [1.0; 3]);
/// // "s1" and " s1 " are one station once trimmed; code -1 is an empty cell.
/// let labels: Vec<String> = vec!["s1".into(), " s1 ".into()];
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [&zero, &zero, &one, &one, &zero, &one].map(|c| NumberColumn::Floats(c)),
///     md: None, station: Some(LabelColumn { codes: &[0, 1, -1], labels: &labels }), group: None,
/// };
/// let s = read_frame(&input, &Default::default())?;
/// let st: Vec<Option<u32>> = s.groups[0].records.iter().map(|r| r.station).collect();
/// assert_eq!(st, [Some(0), Some(0), None]);
/// assert_eq!(s.groups[0].stations, ["s1"]);
/// # Ok::<(), magfix_cli::frame::FrameError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct LabelColumn<'a> {
    /// Per row, an index into `labels` (negative: an empty cell).
    pub codes: &'a [i64],
    /// The distinct texts.
    pub labels: &'a [String],
}

impl LabelColumn<'_> {
    /// The trimmed label of each code (`None` for an empty one), with codes
    /// whose labels are equal once trimmed mapped to one canonical code.
    fn canonical(&self) -> Vec<Option<u32>> {
        let mut first: HashMap<&str, u32> = HashMap::new();
        self.labels
            .iter()
            .enumerate()
            .map(|(c, l)| {
                let t = trim_cell(l);
                if t.is_empty() {
                    None
                } else {
                    Some(*first.entry(t).or_insert(c as u32))
                }
            })
            .collect()
    }

    /// The canonical code of row `i` (`None`: empty). Out-of-range codes
    /// were refused by [`read_frame`].
    #[inline]
    fn code(&self, canon: &[Option<u32>], i: usize) -> Option<u32> {
        usize::try_from(self.codes[i]).ok().and_then(|c| canon[c])
    }
}

/// The columns of a survey frame. `names` are the column names in order
/// (every column of the frame: they decide the field numbers in errors);
/// the data of the columns with a meaning are given, the others are the
/// caller's to carry through.
///
/// ```
/// use magfix_cli::frame::{read_frame, FrameInput, NumberColumn};
/// // A column without a meaning ("note") is the caller's; it still counts
/// // for the field numbers.
/// let names: Vec<String> = ["note", "gx", "gy", "gz", "bx", "by", "bz", "MD"].map(String::from).into();
/// let (zero, one, md) = ([0.0; 2], [1.0; 2], [100.0, f64::NAN]);
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [&zero, &zero, &one, &one, &zero, &one].map(|c| NumberColumn::Floats(c)),
///     md: Some(NumberColumn::Floats(&md)), station: None, group: None,
/// };
/// let s = read_frame(&input, &Default::default())?;
/// let mds: Vec<Option<f64>> = s.groups[0].records.iter().map(|r| r.md).collect();
/// assert_eq!(mds, [Some(100.0), None]);
/// # Ok::<(), magfix_cli::frame::FrameError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct FrameInput<'a> {
    /// All column names, in order.
    pub names: &'a [String],
    /// The grouping column's name (`None`: `group`, when there is one).
    pub group_by: Option<&'a str>,
    /// gx, gy, gz, bx, by, bz.
    pub readings: [NumberColumn<'a>; 6],
    /// md, when the frame has one.
    pub md: Option<NumberColumn<'a>>,
    /// station, when the frame has one.
    pub station: Option<LabelColumn<'a>>,
    /// The grouping column, when there is one.
    pub group: Option<LabelColumn<'a>>,
}

/// Why a frame cannot be read.
///
/// ```
/// use magfix_cli::frame::{read_frame, FrameError, FrameInput, NumberColumn};
/// let names: Vec<String> = ["gx", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let (two, three) = ([0.0; 2], [1.0; 3]);
/// // Columns of unequal lengths: the caller's mistake, not the data's.
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [&two[..], &two, &three, &two, &two, &two].map(|c| NumberColumn::Floats(c)),
///     md: None, station: None, group: None,
/// };
/// let err = read_frame(&input, &Default::default()).unwrap_err();
/// assert!(matches!(err, FrameError::Mismatch(_)));
/// assert_eq!(err.to_string(), "internal error: column gz has 3 rows, gx has 2");
/// // A zero gravity vector: what a file would be refused for.
/// let input = FrameInput { readings: [&two, &two, &two, &two, &two, &two].map(|c| NumberColumn::Floats(c)), ..input };
/// assert!(matches!(read_frame(&input, &Default::default()), Err(FrameError::Input(_))));
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// What a file with these cells would be refused for.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The given columns do not match the header rules of `names` (the
    /// caller passed the data of other columns than [`resolve_names`]
    /// finds, or of unequal lengths).
    #[error("internal error: {0}")]
    Mismatch(String),
}

/// A survey read from a frame: its groups, and for every row its group and
/// position there.
///
/// ```
/// use magfix_cli::frame::{read_frame, FrameInput, LabelColumn, NumberColumn};
/// let names: Vec<String> = ["gx", "gy", "gz", "bx", "by", "bz", "group"].map(String::from).into();
/// let (zero, one) = ([0.0; 3], [1.0; 3]);
/// let labels: Vec<String> = vec!["A".into(), "B".into()];
/// // Rows of groups A, B, A: A's second record is row 2.
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [&zero, &zero, &one, &one, &zero, &one].map(|c| NumberColumn::Floats(c)),
///     md: None, station: None, group: Some(LabelColumn { codes: &[0, 1, 0], labels: &labels }),
/// };
/// let s = read_frame(&input, &Default::default())?;
/// assert_eq!(s.rows, [(0, 0), (1, 0), (0, 1)]);
/// assert_eq!((s.groups[0].label.as_str(), s.groups[1].label.as_str()), ("A", "B"));
/// assert_eq!(s.groups[0].records[1].row, 2);
/// # Ok::<(), magfix_cli::frame::FrameError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSurvey {
    /// The column names.
    pub names: Vec<String>,
    /// Where the meaningful columns are.
    pub columns: Columns,
    /// The groups, in order of first appearance.
    pub groups: Vec<Group>,
    /// Per row: group index and position within the group's records.
    pub rows: Vec<(u32, u32)>,
}

/// Reads a frame: checks its header, then builds each row's record in row
/// order (so the first bad row is the error, as in a file), grouping rows
/// by the grouping column and numbering each group's stations in order of
/// first appearance.
///
/// ```
/// use magfix_cli::frame::{read_frame, FrameInput, NumberColumn};
/// use magfix_cli::input::InputError;
/// let names: Vec<String> = ["gx", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let ok = [0.0, 0.0];
/// let gz = [1.0, 1.0];
/// let bx = [2e4, f64::NAN]; // an empty cell on the second row
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [&ok, &ok, &gz, &bx, &ok, &gz].map(|c| NumberColumn::Floats(c)),
///     md: None, station: None, group: None,
/// };
/// let err = read_frame(&input, &Default::default()).unwrap_err();
/// assert_eq!(err.to_string(), "line 3, column 'bx' (field 4): empty cell; a number is required");
/// ```
pub fn read_frame(input: &FrameInput<'_>, opts: &ReadOptions) -> Result<FrameSurvey, FrameError> {
    let columns = resolve_names(input.names, 1, input.group_by)?;
    let n = input.readings[0].len();
    let mismatch = |what: &str, len: usize| {
        FrameError::Mismatch(format!("column {what} has {len} rows, gx has {n}"))
    };
    for (r, c) in input.readings.iter().zip(crate::input::REQUIRED) {
        if r.len() != n {
            return Err(mismatch(c, r.len()));
        }
    }
    if input.md.is_some() != columns.md.is_some()
        || input.station.is_some() != columns.station.is_some()
        || input.group.is_some() != columns.group.is_some()
    {
        return Err(FrameError::Mismatch(
            "the columns given are not those the header rules find".into(),
        ));
    }
    if let Some(md) = &input.md {
        if md.len() != n {
            return Err(mismatch("md", md.len()));
        }
    }
    for (what, l) in [("station", &input.station), ("group", &input.group)] {
        if let Some(l) = l {
            if l.codes.len() != n {
                return Err(mismatch(what, l.codes.len()));
            }
            if l.codes.iter().any(|&c| c >= l.labels.len() as i64) {
                return Err(FrameError::Mismatch(format!(
                    "column {what} has a code beyond its {} labels",
                    l.labels.len()
                )));
            }
        }
    }
    let names = input.names;
    let field = |i: usize| columns.required[i];
    let group_canon = input.group.as_ref().map(LabelColumn::canonical);
    let station_canon = input.station.as_ref().map(LabelColumn::canonical);
    let mut groups: Vec<Group> = Vec::new();
    // Per canonical group code (or the one group without a column): index.
    let mut group_of_code: HashMap<Option<u32>, u32> = HashMap::new();
    // Per group: canonical station code → the group's station id.
    let mut station_ids: Vec<HashMap<u32, u32>> = Vec::new();
    let mut rows = Vec::with_capacity(n);
    let mut last: Option<(Option<u32>, u32)> = None;
    for i in 0..n {
        let mut v = [0.0; 6];
        for (k, slot) in v.iter_mut().enumerate() {
            let c = field(k);
            *slot = input.readings[k].required(i, &names[c], c + 1)?;
        }
        let mut rec = record(v, i, line_of_row(i), opts, |k| names[field(k)].as_str())?;
        if let (Some(md), Some(c)) = (&input.md, columns.md) {
            rec.md = md.cell(i, &names[c], c + 1)?;
        }
        let gcode = match (&input.group, &group_canon) {
            (Some(g), Some(canon)) => g.code(canon, i),
            _ => None,
        };
        let gid = match last {
            Some((code, g)) if code == gcode => g,
            _ => *group_of_code.entry(gcode).or_insert_with(|| {
                let label = match (gcode, &input.group) {
                    (Some(c), Some(g)) => trim_cell(&g.labels[c as usize]).to_string(),
                    _ => String::new(),
                };
                groups.push(Group::from_parts(label, Vec::new(), Vec::new()));
                station_ids.push(HashMap::new());
                (groups.len() - 1) as u32
            }),
        };
        last = Some((gcode, gid));
        let group = &mut groups[gid as usize];
        if let (Some(s), Some(canon)) = (&input.station, &station_canon) {
            if let Some(code) = s.code(canon, i) {
                let ids = &mut station_ids[gid as usize];
                let id = match ids.get(&code) {
                    Some(&id) => id,
                    None => {
                        let Ok(id) = u32::try_from(group.stations.len()) else {
                            return Err(InputError::TooManyStations {
                                line: line_of_row(i),
                                column: columns
                                    .station
                                    .map(|c| names[c].clone())
                                    .unwrap_or_default(),
                                group: group.label.clone(),
                            }
                            .into());
                        };
                        group
                            .stations
                            .push(trim_cell(&s.labels[code as usize]).to_string());
                        ids.insert(code, id);
                        id
                    }
                };
                rec.station = Some(id);
            }
        }
        rows.push((gid, group.records.len() as u32));
        group.records.push(rec);
    }
    Ok(FrameSurvey {
        names: names.to_vec(),
        columns,
        groups,
        rows,
    })
}

/// Corrects every group of a frame (in parallel, [`correct_groups`]) and
/// gathers the added columns in row order, with one summary per group.
/// Errors are those of `magfix correct` on the frame written as CSV: the
/// pipeline's, naming the line and the sensor column; a non-finite value
/// (an internal error) naming the line and group.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::frame::{correct_frame, read_frame, FrameInput, NumberColumn};
/// use magfix_cli::run::RunError;
/// let names: Vec<String> = ["gx", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let z = [0.0];
/// let one = [1.0];
/// let huge = [2e6]; // |B| beyond any magnetometer's range
/// let input = FrameInput {
///     names: &names, group_by: None,
///     readings: [&z, &z, &one, &huge, &z, &z].map(|c| NumberColumn::Floats(c)),
///     md: None, station: None, group: None,
/// };
/// let survey = read_frame(&input, &Default::default())?;
/// let err = correct_frame(&survey, &CorrectOptions { method: Method::None, ..Default::default() }).unwrap_err();
/// assert!(matches!(err, RunError::Pipeline { line: Some(2), column: Some((ref c, 4)), .. } if c == "bx"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn correct_frame(
    survey: &FrameSurvey,
    opts: &CorrectOptions,
) -> Result<(AddedColumns, Vec<GroupSummary>), RunError> {
    let n = survey.rows.len();
    let outcomes = correct_groups(&survey.groups, opts, |row| {
        (row < n).then(|| line_of_row(row))
    })
    .map_err(|e| e.with_sensor_column(&survey.names, &survey.columns.required))?;
    let mut cols = AddedColumns::with_capacity(n);
    for (i, &(g, k)) in survey.rows.iter().enumerate() {
        let (g, k) = (g as usize, k as usize);
        cols.push(&outcomes[g].rows[k])
            .map_err(|cell| RunError::NonFinite {
                line: line_of_row(i),
                group: survey.groups[g].label.clone(),
                cell,
            })?;
    }
    // A group split into runs is summarised run by run, as by the run.
    let mut summaries: Vec<GroupSummary> = outcomes
        .into_iter()
        .flat_map(|o| {
            if o.runs.is_empty() {
                vec![o.summary]
            } else {
                o.runs
            }
        })
        .collect();
    // The warnings that compare the groups, as the run adds them at its end
    // (a run with shared interference has none).
    if !opts.shared_interference {
        let mut all: Vec<&mut GroupSummary> = summaries.iter_mut().collect();
        magfix::add_cross_group_warnings(&mut all);
    }
    Ok((cols, summaries))
}
