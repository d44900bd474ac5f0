//! A station table or a `magfix correct` output given as columns (a data
//! frame's, for the Python binding) instead of CSV text: the same header
//! rules, checks and messages as [`read_survey_csv`](super::read_survey_csv),
//! row *i* being line *i* + 2 (the line it has in the frame's CSV, whose
//! header is line 1).
//!
//! ```
//! use magfix_cli::frame::NumberColumn;
//! use magfix_cli::survey::{CsvColumns, SurveyCsv, SurveyFrame, read_survey_frame, survey_frame_needs};
//! let names = ["md".to_string(), "inc".into(), "azi".into()];
//! let needs = survey_frame_needs(&names, &CsvColumns::default())?;
//! assert_eq!((needs.numbers.as_slice(), needs.texts.as_slice()), (&[0, 1, 2][..], &[][..]));
//! let (md, inc, azi) = ([0.0, 100.0], [0.0, 190.0], [0.0, 45.0]);
//! let frame = SurveyFrame {
//!     names: &names,
//!     rows: 2,
//!     columns: vec![(0, NumberColumn::Floats(&md)), (1, NumberColumn::Floats(&inc)), (2, NumberColumn::Floats(&azi))],
//! };
//! let e = read_survey_frame(&frame, &CsvColumns::default()).unwrap_err();
//! assert_eq!(e.to_string(), "line 3, column 'inc': 190 is outside [0, 180] degrees");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::csv_in::{Cell, CsvColumns, Rows, SurveyCsv, SurveyCsvError, header_of, layout};
use crate::frame::{NumberColumn, line_of_row};

/// The columns of a frame the reader needs, by position: those read as
/// numbers (float64, or text cells parsed as a file's) and those read as
/// text (group, and a `correct` output's station, noise and qc).
///
/// ```
/// use magfix_cli::survey::{CsvColumns, survey_frame_needs};
/// let names: Vec<String> = ["md", "inc", "azi"].map(String::from).to_vec();
/// let needs = survey_frame_needs(&names, &CsvColumns::default())?;
/// assert!(needs.texts.is_empty() && needs.numbers == [0, 1, 2]);
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameNeeds {
    /// Read as numbers.
    pub numbers: Vec<usize>,
    /// Read as text.
    pub texts: Vec<usize>,
}

/// Which columns of a frame with these `names` the reader needs (the
/// header's rules; its errors are [`read_survey_frame`]'s, line 1).
///
/// ```
/// use magfix_cli::survey::{CsvColumns, survey_frame_needs};
/// let names = ["well".to_string(), "MD".into(), "inc_deg".into(), "azi".into(), "x".into()];
/// let cols = CsvColumns { group_by: Some("well".into()), ..CsvColumns::default() };
/// let needs = survey_frame_needs(&names, &cols)?;
/// assert_eq!((needs.numbers, needs.texts), (vec![1, 2, 3], vec![0]));
/// # Ok::<(), magfix_cli::survey::SurveyCsvError>(())
/// ```
pub fn survey_frame_needs(
    names: &[String],
    cols: &CsvColumns,
) -> Result<FrameNeeds, SurveyCsvError> {
    let (_, l) = layout(header_of(names), cols)?;
    let (numbers, texts) = l.roles();
    Ok(FrameNeeds { numbers, texts })
}

/// A survey table as columns: the names, the number of rows, and the
/// columns [`survey_frame_needs`] names, by position (others may be left
/// out). A column of floats read as text is written as Rust writes the
/// float (NaN empty); give text columns as text.
///
/// ```
/// use magfix_cli::frame::NumberColumn;
/// use magfix_cli::survey::{CsvColumns, SurveyCsv, SurveyFrame, read_survey_frame};
/// let names: Vec<String> = ["md", "inc", "azi"].map(String::from).to_vec();
/// let cells: Vec<String> = ["0", "12.5"].map(String::from).to_vec();
/// let (md, azi) = ([0.0, 100.0], [f64::NAN, 45.0]);
/// let frame = SurveyFrame {
///     names: &names,
///     rows: 2,
///     columns: vec![(0, NumberColumn::Floats(&md)), (1, NumberColumn::Texts(&cells)), (2, NumberColumn::Floats(&azi))],
/// };
/// // NaN is an empty cell: not a number, at row 0's line.
/// let e = read_survey_frame(&frame, &CsvColumns::default()).unwrap_err();
/// assert_eq!(e.to_string(), "line 2, column 'azi': '' is not a finite number");
/// ```
#[derive(Debug, Clone)]
pub struct SurveyFrame<'a> {
    /// Column names, in order (trimmed as a header's).
    pub names: &'a [String],
    /// Rows.
    pub rows: usize,
    /// `(position, column)`.
    pub columns: Vec<(usize, NumberColumn<'a>)>,
}

/// A frame whose columns do not fit its names: a caller's error, not the
/// data's.
///
/// ```
/// use magfix_cli::frame::NumberColumn;
/// use magfix_cli::survey::{CsvColumns, SurveyFrame, SurveyFrameError, read_survey_frame};
/// let names: Vec<String> = ["md", "inc", "azi"].map(String::from).to_vec();
/// let frame = SurveyFrame { names: &names, rows: 1, columns: vec![(0, NumberColumn::Floats(&[0.0]))] };
/// let Err(SurveyFrameError::Shape(e)) = read_survey_frame(&frame, &CsvColumns::default()) else { panic!() };
/// assert_eq!((e.index, e.name.as_str()), (1, "inc"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("internal error: column {index} ('{name}') of the frame {why}")]
pub struct FrameShapeError {
    /// The column's position.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// What is wrong.
    pub why: &'static str,
}

/// What [`read_survey_frame`] refuses.
///
/// ```
/// use magfix_cli::survey::{CsvColumns, SurveyFrame, SurveyFrameError, read_survey_frame};
/// let names = vec!["depth".to_string()];
/// let frame = SurveyFrame { names: &names, rows: 0, columns: vec![] };
/// let e = read_survey_frame(&frame, &CsvColumns::default()).unwrap_err();
/// assert!(matches!(e, SurveyFrameError::Data(_)), "{e}");
/// assert!(e.to_string().starts_with("line 1: no column 'md'"));
/// ```
#[derive(Debug, thiserror::Error)]
pub enum SurveyFrameError {
    /// The data, as [`read_survey_csv`](super::read_survey_csv) would for
    /// the frame's CSV.
    #[error(transparent)]
    Data(#[from] SurveyCsvError),
    /// The frame's shape.
    #[error(transparent)]
    Shape(#[from] FrameShapeError),
}

struct FrameRows<'a> {
    names: &'a [String],
    rows: usize,
    by_index: Vec<Option<NumberColumn<'a>>>,
    next: usize,
}

impl Rows for FrameRows<'_> {
    fn names(&mut self) -> Result<Option<Vec<String>>, SurveyCsvError> {
        Ok((!self.names.is_empty()).then(|| self.names.to_vec()))
    }

    fn next_row(&mut self) -> Result<Option<u64>, SurveyCsvError> {
        if self.next >= self.rows {
            return Ok(None);
        }
        self.next += 1;
        Ok(Some(line_of_row(self.next - 1)))
    }

    fn cell(&self, i: usize) -> Cell<'_> {
        let r = self.next - 1;
        match self.by_index.get(i).copied().flatten() {
            Some(NumberColumn::Floats(v)) => Cell::Float(v[r]),
            Some(NumberColumn::Texts(t)) => Cell::Text(&t[r]),
            // Checked present before the rows are read.
            None => Cell::Text(""),
        }
    }
}

/// Reads a frame as [`read_survey_csv`](super::read_survey_csv) reads the
/// frame's CSV: the same stations or samples and the same errors (row *i*
/// at line *i* + 2). A needed column missing from `frame.columns`, or of
/// another length than `frame.rows`, is a [`FrameShapeError`] (after the
/// header's own errors).
///
/// ```
/// use magfix_cli::frame::NumberColumn;
/// use magfix_cli::survey::{CsvColumns, SurveyCsv, SurveyFrame, read_survey_frame};
/// let names: Vec<String> = ["md", "inc", "azi"].map(String::from).to_vec();
/// let (md, inc, azi) = ([0.0, 100.0], [0.0, 10.0], [0.0, 45.0]);
/// let frame = SurveyFrame {
///     names: &names,
///     rows: 2,
///     columns: vec![(0, NumberColumn::Floats(&md)), (1, NumberColumn::Floats(&inc)), (2, NumberColumn::Floats(&azi))],
/// };
/// let SurveyCsv::Stations(g) = read_survey_frame(&frame, &CsvColumns::default())? else { panic!() };
/// assert_eq!((g[0].stations[1].inc_deg, g[0].stations[1].line), (10.0, 3));
/// # Ok::<(), magfix_cli::survey::SurveyFrameError>(())
/// ```
pub fn read_survey_frame(
    frame: &SurveyFrame<'_>,
    cols: &CsvColumns,
) -> Result<SurveyCsv, SurveyFrameError> {
    let mut by_index: Vec<Option<NumberColumn<'_>>> = vec![None; frame.names.len()];
    for &(i, c) in &frame.columns {
        if let Some(slot) = by_index.get_mut(i) {
            *slot = Some(c);
        }
    }
    if !frame.names.is_empty() {
        let needs = survey_frame_needs(frame.names, cols)?;
        for &i in needs.numbers.iter().chain(&needs.texts) {
            let why = match by_index[i] {
                None => Some("is needed but was not given"),
                Some(c) if column_len(c) != frame.rows => Some("has another number of rows"),
                Some(_) => None,
            };
            if let Some(why) = why {
                return Err(FrameShapeError {
                    index: i,
                    name: frame.names[i].clone(),
                    why,
                }
                .into());
            }
        }
    }
    let mut rows = FrameRows {
        names: frame.names,
        rows: frame.rows,
        by_index,
        next: 0,
    };
    Ok(super::csv_in::read_rows(&mut rows, cols)?)
}

fn column_len(c: NumberColumn<'_>) -> usize {
    match c {
        NumberColumn::Floats(v) => v.len(),
        NumberColumn::Texts(v) => v.len(),
    }
}
