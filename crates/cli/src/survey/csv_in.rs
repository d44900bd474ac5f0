//! Reading a station CSV or a `magfix correct` output for `magfix survey`:
//! the header's rules ([`Header`]'s column choice) and the rows' checks,
//! over any [`Rows`] — the CSV's records here, a data frame's columns in
//! `frame_in.rs` — so both give the same stations and the same errors.

use crate::output::ADDED_COLUMNS;

/// Column choices of the station CSV (`--md-column`, `--inc-column`,
/// `--azi-column`, `--group-by`); `None` takes the defaults: `md`;
/// `inc` or `inc_deg`; `azi` or `azi_deg`; `group` when present.
///
/// ```
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
/// // Other column names, semicolons between fields.
/// let text = "depth;I;A\n100;0;0\n200;12;45\n";
/// let cols = CsvColumns {
///     md: Some("depth".into()), inc: Some("I".into()), azi: Some("A".into()),
///     delimiter: Some(b';'), ..CsvColumns::default()
/// };
/// let SurveyCsv::Stations(g) = read_survey_csv(text.as_bytes(), &cols)? else { panic!("stations") };
/// assert_eq!((g[0].stations[1].md, g[0].stations[1].inc_deg), (200.0, 12.0));
/// // With the defaults the file has no md column.
/// assert!(read_survey_csv(text.as_bytes(), &CsvColumns::default()).is_err());
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct CsvColumns {
    /// The md column.
    pub md: Option<String>,
    /// The inclination column.
    pub inc: Option<String>,
    /// The azimuth column.
    pub azi: Option<String>,
    /// The group column.
    pub group_by: Option<String>,
    /// The field delimiter (default `,`).
    pub delimiter: Option<u8>,
}

/// One station of a station CSV.
///
/// ```
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, InStation, SurveyCsv};
/// let text = "md,inc_deg,azi_deg\n100,0,0\n250,10.5,359.5\n";
/// let SurveyCsv::Stations(g) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
/// assert_eq!(g[0].stations[1], InStation { md: 250.0, inc_deg: 10.5, azi_deg: 359.5, line: 3 });
/// // An inclination out of [0, 180] is refused.
/// assert!(read_survey_csv("md,inc,azi\n100,181,0\n".as_bytes(), &CsvColumns::default()).is_err());
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InStation {
    /// Measured depth.
    pub md: f64,
    /// Inclination, degrees in [0, 180].
    pub inc_deg: f64,
    /// Azimuth, degrees in [0, 360].
    pub azi_deg: f64,
    /// 1-based line of the row (the header is line 1).
    pub line: u64,
}

/// The stations of one group, in file order (md increasing: checked).
///
/// ```
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
/// // Two groups; md increases within each, not across them.
/// let text = "group,md,inc,azi\nA,100,0,0\nB,50,0,0\nA,200,5,10\n";
/// let SurveyCsv::Stations(g) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
/// let names: Vec<&str> = g.iter().map(|g| g.name.as_str()).collect();
/// assert_eq!(names, ["A", "B"]);
/// assert_eq!(g[0].stations.iter().map(|s| s.line).collect::<Vec<_>>(), [2, 4]);
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StationGroup {
    /// The group's value (empty without a group column).
    pub name: String,
    /// Its stations.
    pub stations: Vec<InStation>,
}

/// One row of a `magfix correct` output.
///
/// ```
/// use magfix_cli::output::ADDED_COLUMNS;
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
/// // A `magfix correct` output: md, station and the added columns.
/// fn cell<'a>(c: &str, azi: &'a str) -> &'a str {
///     match c {
///         "inc_deg" => "30", "azi_raw_deg" => "41", "azi_deg" | "azi_true_deg" | "azi_grid_deg" => azi,
///         "noise" => "false", "cluster" => "0", "qc" => "pass", "azi_sigma_deg" => "", _ => "1",
///     }
/// }
/// let row = |md: &str, azi: &str| {
///     let cells: Vec<&str> = ADDED_COLUMNS.iter().map(|c| cell(c, azi)).collect();
///     format!("{md},s1,{}\n", cells.join(","))
/// };
/// let text = format!("md,station,{}\n{}{}", ADDED_COLUMNS.join(","), row("500", "40"), row("500", ""));
/// let SurveyCsv::Corrected(g) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
/// let s = &g[0].samples;
/// assert_eq!(g[0].name, "");
/// assert_eq!((s[0].line, s[0].md, s[0].station.as_deref()), (2, 500.0, Some("s1")));
/// assert_eq!((s[0].inc_deg, s[0].azi_deg, s[0].azi_raw_deg), (30.0, Some(40.0), Some(41.0)));
/// // An empty azimuth (undefined there) is None, not an error.
/// assert_eq!((s[1].azi_deg, s[1].noise, s[1].qc.as_str()), (None, false, "pass"));
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedSample {
    /// 1-based line.
    pub line: u64,
    /// Measured depth.
    pub md: f64,
    /// The `station` cell, when the file has that column.
    pub station: Option<String>,
    /// `inc_deg`.
    pub inc_deg: f64,
    /// `azi_deg` (magnetic, corrected); `None` where the azimuth is undefined.
    pub azi_deg: Option<f64>,
    /// `azi_raw_deg` (magnetic, uncorrected).
    pub azi_raw_deg: Option<f64>,
    /// `noise`: screened out as an outlier.
    pub noise: bool,
    /// The `qc` cell.
    pub qc: String,
}

/// The rows of one group of a `magfix correct` output, in file order.
///
/// ```
/// use magfix_cli::output::ADDED_COLUMNS;
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
/// let cells: Vec<&str> = ADDED_COLUMNS.iter().map(|c| match *c {
///     "noise" => "false", "qc" => "pass", "azi_sigma_deg" => "", _ => "1" }).collect();
/// let row = |g: &str, md: u32| format!("{g},{md},{}\n", cells.join(","));
/// let text = format!("group,md,{}\n{}{}{}", ADDED_COLUMNS.join(","), row("r1", 10), row("r2", 20), row("r1", 30));
/// let SurveyCsv::Corrected(g) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
/// assert_eq!((g[0].name.as_str(), g[0].samples.len()), ("r1", 2));
/// assert_eq!((g[1].name.as_str(), g[1].samples[0].line), ("r2", 3));
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedGroup {
    /// The group's value.
    pub name: String,
    /// Its rows.
    pub samples: Vec<CorrectedSample>,
}

/// What a survey CSV is.
///
/// ```
/// use magfix_cli::output::ADDED_COLUMNS;
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
/// let stations = read_survey_csv("md,inc,azi\n0,0,0\n".as_bytes(), &CsvColumns::default())?;
/// assert!(matches!(stations, SurveyCsv::Stations(_)));
/// // Recognised as a `magfix correct` output by its added columns.
/// let cells: Vec<&str> = ADDED_COLUMNS.iter().map(|c| match *c {
///     "noise" => "false", "qc" => "pass", "azi_sigma_deg" => "", _ => "1" }).collect();
/// let text = format!("md,{}\n0,{}\n", ADDED_COLUMNS.join(","), cells.join(","));
/// assert!(matches!(read_survey_csv(text.as_bytes(), &CsvColumns::default())?, SurveyCsv::Corrected(_)));
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum SurveyCsv {
    /// Stations (`md`, `inc`, `azi`).
    Stations(Vec<StationGroup>),
    /// A `magfix correct` output: samples, to be reduced to stations.
    Corrected(Vec<CorrectedGroup>),
}

/// Errors of [`read_survey_csv`]: each names the line (1-based, the header
/// is line 1) and, for a cell, the column.
///
/// ```
/// use magfix_cli::survey::{read_survey_csv, CsvColumns};
/// let e = read_survey_csv("md,inc,azi\n100,0,0\n90,1,1\n".as_bytes(), &CsvColumns::default()).unwrap_err();
/// assert_eq!(e.to_string(), "line 3, column 'md': md 90 is not greater than the previous station's 100 (line 2): md must increase");
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SurveyCsvError {
    /// The file could not be read.
    #[error("cannot read the input")]
    Io(#[source] std::io::Error),
    /// The file is empty (no header).
    #[error("the file is empty: a header row naming the columns (md, inc, azi) is required")]
    Empty,
    /// A header without data rows.
    #[error("line 1: a header but no stations: an empty survey")]
    NoStations,
    /// A required column is absent.
    #[error("line 1: no column '{column}'{why}; the header has: {found}")]
    MissingColumn {
        /// The column (or the alternatives) looked for.
        column: String,
        /// Why (the option that asked for it), with a leading separator.
        why: String,
        /// The header's columns.
        found: String,
    },
    /// Two header names equal case-insensitively.
    #[error(
        "line 1: column '{0}' appears twice; column names are case-insensitive and must be unique"
    )]
    DuplicateColumn(String),
    /// A CSV syntax or encoding problem.
    #[error("line {line}: {message}")]
    Syntax {
        /// The line.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A cell that is not a finite number (or empty where one is needed).
    #[error("line {line}, column '{column}': '{text}' is not a finite number")]
    NotNumber {
        /// The line.
        line: u64,
        /// The column.
        column: String,
        /// The cell.
        text: String,
    },
    /// A value outside its range.
    #[error("line {line}, column '{column}': {value} is outside {range}")]
    OutOfRange {
        /// The line.
        line: u64,
        /// The column.
        column: String,
        /// The value.
        value: f64,
        /// The valid range, e.g. "[0, 180] degrees".
        range: &'static str,
    },
    /// md equal to the previous station's.
    #[error(
        "line {line}, column '{column}': duplicate md {md} (also line {previous_line}); one row per station"
    )]
    DuplicateMd {
        /// The line.
        line: u64,
        /// The md column.
        column: String,
        /// The md.
        md: f64,
        /// The line of the same md.
        previous_line: u64,
    },
    /// md smaller than the previous station's.
    #[error(
        "line {line}, column '{column}': md {md} is not greater than the previous station's {previous} (line {previous_line}): md must increase"
    )]
    MdNotIncreasing {
        /// The line.
        line: u64,
        /// The md column.
        column: String,
        /// The md.
        md: f64,
        /// The previous station's md.
        previous: f64,
        /// Its line.
        previous_line: u64,
    },
    /// One station id with two mds in a `correct` output.
    #[error(
        "line {line}, column '{column}': station '{station}' has md {md} here but {first} at line {first_line}: the readings of one station share its md"
    )]
    StationMd {
        /// The line.
        line: u64,
        /// The md column.
        column: String,
        /// The station id.
        station: String,
        /// The md here.
        md: f64,
        /// The first md.
        first: f64,
        /// Its line.
        first_line: u64,
    },
    /// A `noise` cell that is neither true nor false.
    #[error("line {line}, column 'noise': '{text}' is neither true nor false")]
    NotBool {
        /// The line.
        line: u64,
        /// The cell.
        text: String,
    },
}

/// A table's header.
pub(super) struct Header {
    names: Vec<String>,
}

impl Header {
    fn find(&self, wanted: &str) -> Option<usize> {
        self.names
            .iter()
            .position(|n| n.trim().eq_ignore_ascii_case(wanted.trim()))
    }

    fn found(&self) -> String {
        self.names.join(", ")
    }

    fn require(
        &self,
        given: Option<&str>,
        defaults: &[&str],
        flag: &str,
    ) -> Result<usize, SurveyCsvError> {
        match given {
            Some(g) => self.find(g).ok_or_else(|| SurveyCsvError::MissingColumn {
                column: g.to_string(),
                why: format!(" (asked for by {flag})"),
                found: self.found(),
            }),
            None => defaults.iter().find_map(|d| self.find(d)).ok_or_else(|| {
                SurveyCsvError::MissingColumn {
                    column: defaults.join("' or '"),
                    why: format!(" (or name it with {flag})"),
                    found: self.found(),
                }
            }),
        }
    }
}

fn syntax(e: csv::Error) -> SurveyCsvError {
    let line = e.position().map_or(0, |p| p.line());
    match e.into_kind() {
        csv::ErrorKind::Io(e) => SurveyCsvError::Io(e),
        csv::ErrorKind::Utf8 { err, .. } => SurveyCsvError::Syntax {
            line,
            message: format!(
                "not valid UTF-8 text in field {} (the whole file must be UTF-8)",
                err.field() + 1
            ),
        },
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => SurveyCsvError::Syntax {
            line,
            message: format!("{len} field(s), but the header has {expected_len}"),
        },
        k => SurveyCsvError::Syntax {
            line,
            message: format!("{k:?}"),
        },
    }
}

/// A cell of a row: a CSV field's text, or a float of a frame's float64
/// column (NaN: an empty cell).
#[derive(Debug, Clone, Copy)]
pub(super) enum Cell<'a> {
    /// Text, parsed as a file's cell.
    Text(&'a str),
    /// A float; NaN is an empty cell.
    Float(f64),
}

impl Cell<'_> {
    fn is_empty(self) -> bool {
        match self {
            Cell::Text(t) => t.trim().is_empty(),
            Cell::Float(v) => v.is_nan(),
        }
    }

    /// The cell as text (a float as Rust writes it, NaN empty).
    fn text(self) -> String {
        match self {
            Cell::Text(t) => t.trim().to_string(),
            Cell::Float(v) if v.is_nan() => String::new(),
            Cell::Float(v) => v.to_string(),
        }
    }
}

/// The rows of a table: the header's names, then row by row the cells.
pub(super) trait Rows {
    /// The header's names as given (trimmed by the reader).
    fn names(&mut self) -> Result<Option<Vec<String>>, SurveyCsvError>;
    /// Moves to the next row; its 1-based line, or `None` at the end.
    fn next_row(&mut self) -> Result<Option<u64>, SurveyCsvError>;
    /// Cell `i` of the current row.
    fn cell(&self, i: usize) -> Cell<'_>;
}

/// A CSV's records.
struct CsvRows<R: std::io::Read> {
    rdr: csv::Reader<R>,
    rec: csv::StringRecord,
}

impl<R: std::io::Read> Rows for CsvRows<R> {
    fn names(&mut self) -> Result<Option<Vec<String>>, SurveyCsvError> {
        if !self.rdr.read_record(&mut self.rec).map_err(syntax)? {
            return Ok(None);
        }
        Ok(Some(self.rec.iter().map(str::to_string).collect()))
    }

    fn next_row(&mut self) -> Result<Option<u64>, SurveyCsvError> {
        if !self.rdr.read_record(&mut self.rec).map_err(syntax)? {
            return Ok(None);
        }
        Ok(Some(self.rec.position().map_or(0, |p| p.line())))
    }

    fn cell(&self, i: usize) -> Cell<'_> {
        Cell::Text(self.rec.get(i).unwrap_or(""))
    }
}

fn number(rows: &dyn Rows, i: usize, line: u64, header: &Header) -> Result<f64, SurveyCsvError> {
    let bad = |text: String| SurveyCsvError::NotNumber {
        line,
        column: header.names[i].clone(),
        text: text.chars().take(40).collect(),
    };
    match rows.cell(i) {
        Cell::Text(t) => match t.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(bad(t.trim().to_string())),
        },
        Cell::Float(v) if v.is_finite() => Ok(v),
        c => Err(bad(c.text())),
    }
}

fn opt_number(
    rows: &dyn Rows,
    i: usize,
    line: u64,
    header: &Header,
) -> Result<Option<f64>, SurveyCsvError> {
    if rows.cell(i).is_empty() {
        Ok(None)
    } else {
        number(rows, i, line, header).map(Some)
    }
}

fn inclination(v: f64, line: u64, column: &str) -> Result<f64, SurveyCsvError> {
    if (0.0..=180.0).contains(&v) {
        Ok(v)
    } else {
        Err(SurveyCsvError::OutOfRange {
            line,
            column: column.to_string(),
            value: v,
            range: "[0, 180] degrees",
        })
    }
}

fn azimuth(v: f64, line: u64, column: &str) -> Result<f64, SurveyCsvError> {
    if (0.0..=360.0).contains(&v) {
        Ok(v)
    } else {
        Err(SurveyCsvError::OutOfRange {
            line,
            column: column.to_string(),
            value: v,
            range: "[0, 360] degrees",
        })
    }
}

/// Checks that each md is greater than the one before (`(md, line)` in
/// station order).
fn check_increasing(
    mds: impl Iterator<Item = (f64, u64)>,
    column: &str,
) -> Result<(), SurveyCsvError> {
    let mut prev: Option<(f64, u64)> = None;
    for (md, line) in mds {
        if let Some((p, pl)) = prev {
            if md == p {
                return Err(SurveyCsvError::DuplicateMd {
                    line,
                    column: column.to_string(),
                    md,
                    previous_line: pl,
                });
            }
            if md < p {
                return Err(SurveyCsvError::MdNotIncreasing {
                    line,
                    column: column.to_string(),
                    md,
                    previous: p,
                    previous_line: pl,
                });
            }
        }
        prev = Some((md, line));
    }
    Ok(())
}

/// Groups in order of first appearance.
fn group_index(
    names: &mut Vec<String>,
    index: &mut std::collections::BTreeMap<String, usize>,
    name: &str,
) -> usize {
    *index.entry(name.to_string()).or_insert_with(|| {
        names.push(name.to_string());
        names.len() - 1
    })
}

/// Whether a header is that of a `magfix correct` output: it holds every
/// column `correct` adds.
///
/// ```
/// let h: Vec<String> = magfix_cli::output::ADDED_COLUMNS.iter().map(|s| s.to_uppercase()).collect();
/// assert!(magfix_cli::survey::is_correct_output(&h));
/// assert!(!magfix_cli::survey::is_correct_output(&["md".into(), "inc_deg".into(), "azi_deg".into()]));
/// ```
pub fn is_correct_output(names: &[String]) -> bool {
    ADDED_COLUMNS
        .iter()
        .all(|c| names.iter().any(|n| n.trim().eq_ignore_ascii_case(c)))
}

/// Reads a station CSV or a `magfix correct` output (recognised by
/// [`is_correct_output`]). Station CSVs are checked row by row: md, inc
/// and azi finite numbers, inc in [0, 180], azi in [0, 360], md increasing
/// within each group. A `correct` output's rows are kept as samples (its
/// md must be a number; the stations are formed and checked by the
/// caller); its azimuths are magnetic.
///
/// ```
/// use magfix_cli::survey::{read_survey_csv, CsvColumns, SurveyCsv};
/// let text = "MD,Inc,Azi\n0,0,0\n100,3,90\n";
/// let SurveyCsv::Stations(g) = read_survey_csv(text.as_bytes(), &CsvColumns::default())? else { panic!() };
/// assert_eq!(g.len(), 1);
/// assert_eq!(g[0].stations[1].azi_deg, 90.0);
/// // A cell that is not a number names its line and column.
/// let e = read_survey_csv("md,inc,azi\n0,x,0\n".as_bytes(), &CsvColumns::default()).unwrap_err();
/// assert!(e.to_string().starts_with("line 2, column 'inc'"), "{e}");
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
pub fn read_survey_csv(
    src: impl std::io::Read,
    cols: &CsvColumns,
) -> Result<SurveyCsv, SurveyCsvError> {
    let rdr = csv::ReaderBuilder::new()
        .delimiter(cols.delimiter.unwrap_or(b','))
        .has_headers(false)
        .flexible(false)
        .from_reader(src);
    read_rows(
        &mut CsvRows {
            rdr,
            rec: csv::StringRecord::new(),
        },
        cols,
    )
}

/// The header's names as the reader takes them: trimmed, a leading byte
/// order mark dropped.
pub(super) fn header_of(names: &[String]) -> Vec<String> {
    names
        .iter()
        .map(|s| s.trim().trim_start_matches('\u{feff}').to_string())
        .collect()
}

/// Which columns a table's rows are read from, by the header's rules.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Layout {
    /// The group column.
    pub(super) group: Option<usize>,
    /// md.
    pub(super) md: usize,
    /// The columns read.
    pub(super) kind: LayoutKind,
}

/// A station table's columns, or a `correct` output's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum LayoutKind {
    /// Stations: inclination, azimuth.
    Stations {
        /// Inclination.
        inc: usize,
        /// Azimuth.
        azi: usize,
    },
    /// A `magfix correct` output.
    Corrected {
        /// `inc_deg`.
        inc: usize,
        /// `azi_deg`.
        azi: usize,
        /// `azi_raw_deg`.
        raw: usize,
        /// `noise`.
        noise: usize,
        /// `qc`.
        qc: usize,
        /// `station`, when there is one.
        station: Option<usize>,
    },
}

impl Layout {
    /// The columns read as numbers and those read as texts.
    pub(super) fn roles(&self) -> (Vec<usize>, Vec<usize>) {
        let mut texts: Vec<usize> = self.group.into_iter().collect();
        let numbers = match &self.kind {
            LayoutKind::Stations { inc, azi } => vec![self.md, *inc, *azi],
            LayoutKind::Corrected {
                inc,
                azi,
                raw,
                noise,
                qc,
                station,
            } => {
                texts.extend([*noise, *qc]);
                texts.extend(*station);
                vec![self.md, *inc, *azi, *raw]
            }
        };
        (numbers, texts)
    }
}

/// The layout of a table whose header is `names` (see [`header_of`]).
pub(super) fn layout(
    names: Vec<String>,
    cols: &CsvColumns,
) -> Result<(Header, Layout), SurveyCsvError> {
    let header = Header { names };
    for (i, n) in header.names.iter().enumerate() {
        if header.names[..i].iter().any(|m| m.eq_ignore_ascii_case(n)) {
            return Err(SurveyCsvError::DuplicateColumn(n.clone()));
        }
    }
    let group = match &cols.group_by {
        Some(g) => Some(
            header
                .find(g)
                .ok_or_else(|| SurveyCsvError::MissingColumn {
                    column: g.clone(),
                    why: " (asked for by --group-by)".into(),
                    found: header.found(),
                })?,
        ),
        None => header.find("group"),
    };
    let md = header.require(cols.md.as_deref(), &["md"], "--md-column")?;
    // A `correct` output (all its added columns present, so these five are
    // found) is read as samples; anything else as stations.
    let added = if is_correct_output(&header.names) && cols.inc.is_none() && cols.azi.is_none() {
        let at = |c: &str| header.find(c);
        match (
            at("inc_deg"),
            at("azi_deg"),
            at("azi_raw_deg"),
            at("noise"),
            at("qc"),
        ) {
            (Some(inc), Some(azi), Some(raw), Some(noise), Some(qc)) => {
                Some((inc, azi, raw, noise, qc))
            }
            _ => None,
        }
    } else {
        None
    };
    let kind = match added {
        Some((inc, azi, raw, noise, qc)) => LayoutKind::Corrected {
            inc,
            azi,
            raw,
            noise,
            qc,
            station: header.find("station"),
        },
        None => LayoutKind::Stations {
            inc: header.require(cols.inc.as_deref(), &["inc", "inc_deg"], "--inc-column")?,
            azi: header.require(cols.azi.as_deref(), &["azi", "azi_deg"], "--azi-column")?,
        },
    };
    Ok((header, Layout { group, md, kind }))
}

/// Reads the rows of a table by the header's rules (see
/// [`read_survey_csv`]).
pub(super) fn read_rows(
    rows: &mut dyn Rows,
    cols: &CsvColumns,
) -> Result<SurveyCsv, SurveyCsvError> {
    let Some(names) = rows.names()? else {
        return Err(SurveyCsvError::Empty);
    };
    let (header, layout) = layout(header_of(&names), cols)?;
    let Layout { group, md, kind } = layout;
    let md_name = header.names[md].clone();
    let mut names = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    fn group_of(rows: &dyn Rows, group: Option<usize>) -> String {
        group.map_or(String::new(), |g| rows.cell(g).text())
    }
    if let LayoutKind::Corrected {
        inc,
        azi,
        raw,
        noise,
        qc,
        station,
    } = kind
    {
        let mut groups: Vec<Vec<CorrectedSample>> = Vec::new();
        while let Some(line) = rows.next_row()? {
            let gi = group_index(&mut names, &mut index, &group_of(rows, group));
            if gi == groups.len() {
                groups.push(Vec::new());
            }
            let noise = match rows.cell(noise).text().as_str() {
                "true" => true,
                "false" => false,
                t => {
                    return Err(SurveyCsvError::NotBool {
                        line,
                        text: t.chars().take(40).collect(),
                    });
                }
            };
            let raw_name = &header.names[raw];
            let azi_name = &header.names[azi];
            groups[gi].push(CorrectedSample {
                line,
                md: number(rows, md, line, &header)?,
                station: station.map(|s| rows.cell(s).text()),
                inc_deg: inclination(number(rows, inc, line, &header)?, line, &header.names[inc])?,
                azi_deg: opt_number(rows, azi, line, &header)?
                    .map(|v| azimuth(v, line, azi_name))
                    .transpose()?,
                azi_raw_deg: opt_number(rows, raw, line, &header)?
                    .map(|v| azimuth(v, line, raw_name))
                    .transpose()?,
                noise,
                qc: rows.cell(qc).text(),
            });
        }
        if groups.is_empty() {
            return Err(SurveyCsvError::NoStations);
        }
        return Ok(SurveyCsv::Corrected(
            names
                .into_iter()
                .zip(groups)
                .map(|(name, samples)| CorrectedGroup { name, samples })
                .collect(),
        ));
    }
    let LayoutKind::Stations { inc, azi } = kind else {
        unreachable!("the corrected layout returned above")
    };
    let mut groups: Vec<Vec<InStation>> = Vec::new();
    while let Some(line) = rows.next_row()? {
        let gi = group_index(&mut names, &mut index, &group_of(rows, group));
        if gi == groups.len() {
            groups.push(Vec::new());
        }
        let s = InStation {
            md: number(rows, md, line, &header)?,
            inc_deg: inclination(number(rows, inc, line, &header)?, line, &header.names[inc])?,
            azi_deg: azimuth(number(rows, azi, line, &header)?, line, &header.names[azi])?,
            line,
        };
        if let Some(p) = groups[gi].last() {
            check_increasing([(p.md, p.line), (s.md, s.line)].into_iter(), &md_name)?;
        }
        groups[gi].push(s);
    }
    if groups.is_empty() {
        return Err(SurveyCsvError::NoStations);
    }
    Ok(SurveyCsv::Stations(
        names
            .into_iter()
            .zip(groups)
            .map(|(name, stations)| StationGroup { name, stations })
            .collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(t: &str) -> Result<SurveyCsv, SurveyCsvError> {
        read_survey_csv(t.as_bytes(), &CsvColumns::default())
    }

    #[test]
    fn bad_rows_name_line_and_column() {
        let e = |t: &str| read(t).unwrap_err().to_string();
        assert_eq!(
            e("md,inc,azi\n1,0,0\n2,181,0\n"),
            "line 3, column 'inc': 181 is outside [0, 180] degrees"
        );
        assert_eq!(
            e("md,inc,azi\n1,0,0\n1,1,0\n"),
            "line 3, column 'md': duplicate md 1 (also line 2); one row per station"
        );
        assert_eq!(
            e("md,inc,azi\n1,0,x\n"),
            "line 2, column 'azi': 'x' is not a finite number"
        );
        assert_eq!(
            e("md,inc,azi\n1,0,inf\n"),
            "line 2, column 'azi': 'inf' is not a finite number"
        );
        assert_eq!(
            e("md,azi\n1,0\n"),
            "line 1: no column 'inc' or 'inc_deg' (or name it with --inc-column); the header has: md, azi"
        );
        assert_eq!(
            e("md,inc,azi\n"),
            "line 1: a header but no stations: an empty survey"
        );
        assert!(matches!(read(""), Err(SurveyCsvError::Empty)));
        assert_eq!(
            e("md,inc,azi\n1,0\n"),
            "line 2: 2 field(s), but the header has 3"
        );
        assert_eq!(
            e("md,inc,azi\n1,0,361\n"),
            "line 2, column 'azi': 361 is outside [0, 360] degrees"
        );
        assert!(e("md,MD,inc,azi\n").contains("'MD' appears twice"));
    }

    #[test]
    fn groups_columns_and_bom() {
        let cols = CsvColumns {
            md: Some("depth".into()),
            inc: Some("i".into()),
            azi: Some("a".into()),
            group_by: Some("well".into()),
            delimiter: Some(b';'),
        };
        let t = "\u{feff}well;depth;i;a\nA;1;0;0\nB;5;1;2\nA;2;3;4\n";
        let SurveyCsv::Stations(g) = read_survey_csv(t.as_bytes(), &cols).unwrap() else {
            panic!()
        };
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].name.as_str(), g[0].stations.len()), ("A", 2));
        assert_eq!(
            g[0].stations[1],
            InStation {
                md: 2.0,
                inc_deg: 3.0,
                azi_deg: 4.0,
                line: 4
            }
        );
        let e = read_survey_csv("md,inc,azi\n".as_bytes(), &cols)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("no column 'well' (asked for by --group-by)"),
            "{e}"
        );
    }

    #[test]
    fn a_correct_output_is_recognised() {
        let head = format!(
            "group,station,md,gx,gy,gz,bx,by,bz,{}",
            ADDED_COLUMNS.join(",")
        );
        let row = |md: &str, azi: &str, noise: &str| {
            format!("r,1,{md},0,0,1,1,1,1,10.000000,{azi},{azi},,,0,1,1,1,1,1,1,{noise},,pass,")
        };
        let t = format!(
            "{head}\n{}\n{}\n",
            row("300", "45", "false"),
            row("300", "", "true")
        );
        let SurveyCsv::Corrected(g) = read(&t).unwrap() else {
            panic!()
        };
        assert_eq!(g[0].samples.len(), 2);
        assert_eq!(g[0].samples[0].azi_deg, Some(45.0));
        assert_eq!(g[0].samples[1].azi_deg, None);
        assert!(g[0].samples[1].noise);
        assert_eq!(g[0].samples[0].station.as_deref(), Some("1"));
        let t = format!("{head}\n{}\n", row("300", "45", "maybe"));
        assert_eq!(
            read(&t).unwrap_err().to_string(),
            "line 2, column 'noise': 'maybe' is neither true nor false"
        );
    }
}
