//! Running the correction over a survey file: read batches of whole groups,
//! correct the groups of a batch in parallel, format the rows in parallel,
//! write them in input order — while a reader thread parses the next batch
//! and a writer thread writes the previous one (with more than one worker
//! thread; with one, the three steps take turns).
//!
//! Output does not depend on the thread count: batches are cut by input size
//! only, each group is corrected on its own, and rows are written in input
//! order.
//!
//! When the groups of a file are contiguous the run streams: memory is
//! bounded by the batch size (or the largest group). When a group reappears
//! after its batch was written, the file is read again whole if the input can
//! be reopened and the output rewound (a file read into a file); otherwise
//! the run stops with [`InputError::GroupReappears`]. The first batch is
//! small (2 MiB, [`REREADABLE_FIRST_BATCH_BYTES`]) when a second reading is
//! possible, so the correction starts early; otherwise it is the 16 MiB
//! window ([`DEFAULT_FIRST_BATCH_BYTES`]) within which groups may
//! interleave. Files smaller than the first batch are always read whole, so
//! this only matters for large inputs.
//!
//! A batch may hold part of a group that reappears later, and a method can
//! refuse such a part (too little toolface coverage) although it accepts the
//! whole group. So when the file can be read again, a refusal does not end
//! the run at once: the rest of the file is read, without correcting, and
//! if a group reappears there the file is read again whole, as without the
//! refusal; otherwise the refusal is the error. Every method thus gives the
//! same bytes file to file as to standard output or from standard input.
//!
//! ```
//! use magfix::{CorrectOptions, Method};
//! use magfix_cli::run::{run, InputSource, RunOptions};
//! use magfix_cli::output::Sink;
//! let dir = tempfile::tempdir()?;
//! let input = dir.path().join("in.csv");
//! std::fs::write(&input, "gx,gy,gz,bx,by,bz\n0,0,1,20000,0,40000\n")?;
//! let out = dir.path().join("out.csv");
//! let mut sink = Sink::create(Some(&out))?;
//! let opts = RunOptions { correct: CorrectOptions { method: Method::None, ..Default::default() }, ..Default::default() };
//! let result = run(&InputSource::Path(input), &mut sink, &opts)?;
//! sink.finish()?;
//! assert_eq!(result.rows, 1);
//! assert_eq!(result.summaries[0].n_samples, 1);
//! assert!(std::fs::read_to_string(&out)?.starts_with("gx,gy,gz,bx,by,bz,inc_deg,"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::input::{
    Batch, DEFAULT_BATCH_BYTES, DEFAULT_FIRST_BATCH_BYTES, Group, InputError, Mode,
    REREADABLE_FIRST_BATCH_BYTES, ReadOptions, SurveyReader,
};
use crate::output::{ADDED_COLUMNS, Sink, header_line, push_row};
use magfix::{CorrectOptions, GroupOutcome, GroupSummary, PipelineError, correct_group};
use rayon::prelude::*;
use std::io::{self, Read, Write};
use std::path::PathBuf;
use std::sync::mpsc;

/// Rows formatted per parallel task.
const FORMAT_CHUNK: usize = 4096;

/// Where the survey comes from.
///
/// ```
/// use magfix_cli::run::InputSource;
/// let file = InputSource::from_arg("survey.csv".as_ref());
/// assert_eq!(file, InputSource::Path("survey.csv".into()));
/// assert_eq!(file.name(), "survey.csv");
/// assert!(file.reopenable());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputSource {
    /// Standard input (`-`).
    Stdin,
    /// A file.
    Path(PathBuf),
}

impl InputSource {
    /// `-` is standard input, anything else a path.
    ///
    /// ```
    /// use magfix_cli::run::InputSource;
    /// assert_eq!(InputSource::from_arg("-".as_ref()), InputSource::Stdin);
    /// ```
    pub fn from_arg(arg: &std::path::Path) -> Self {
        if arg.as_os_str() == "-" {
            InputSource::Stdin
        } else {
            InputSource::Path(arg.to_path_buf())
        }
    }

    /// The name used in messages.
    ///
    /// ```
    /// # use magfix_cli::run::InputSource;
    /// assert_eq!(InputSource::Stdin.name(), "standard input");
    /// ```
    pub fn name(&self) -> String {
        match self {
            InputSource::Stdin => "standard input".to_string(),
            InputSource::Path(p) => p.display().to_string(),
        }
    }

    /// Opens the source.
    ///
    /// ```
    /// use magfix_cli::run::InputSource;
    /// use std::io::Read;
    /// let dir = tempfile::tempdir()?;
    /// let path = dir.path().join("in.csv");
    /// std::fs::write(&path, "gx,gy,gz,bx,by,bz\n")?;
    /// let mut text = String::new();
    /// InputSource::Path(path).open()?.read_to_string(&mut text)?;
    /// assert_eq!(text, "gx,gy,gz,bx,by,bz\n");
    /// // A missing file is an I/O error, not a panic.
    /// assert!(InputSource::Path(dir.path().join("missing.csv")).open().is_err());
    /// # Ok::<(), std::io::Error>(())
    /// ```
    pub fn open(&self) -> io::Result<Box<dyn Read + Send>> {
        match self {
            InputSource::Stdin => Ok(Box::new(io::stdin())),
            InputSource::Path(p) => Ok(Box::new(std::fs::File::open(p)?)),
        }
    }

    /// `true` when it can be read a second time.
    ///
    /// ```
    /// # use magfix_cli::run::InputSource;
    /// assert!(!InputSource::Stdin.reopenable());
    /// assert!(InputSource::Path("in.csv".into()).reopenable());
    /// ```
    pub fn reopenable(&self) -> bool {
        matches!(self, InputSource::Path(_))
    }
}

/// Options of [`run`].
///
/// ```
/// use magfix_cli::input::DEFAULT_BATCH_BYTES;
/// use magfix_cli::run::RunOptions;
/// let o = RunOptions::default();
/// assert_eq!(o.batch_bytes, DEFAULT_BATCH_BYTES);
/// assert_eq!(o.read.delimiter, b',');
/// assert!(o.write_rows && !o.drop_noise);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Delimiter and grouping (the mode is chosen by [`run`] from
    /// `batch_bytes`).
    pub read: ReadOptions,
    /// Input bytes per streaming batch.
    pub batch_bytes: usize,
    /// Input bytes of the first streaming batch (groups may interleave
    /// within it without a second reading). When the input can be read
    /// twice, [`run`] uses at most [`REREADABLE_FIRST_BATCH_BYTES`].
    pub first_batch_bytes: usize,
    /// Correction options.
    pub correct: CorrectOptions,
    /// Leave rows flagged as noise out of the output.
    pub drop_noise: bool,
    /// Write the header and rows to the sink (`false` for QC only).
    pub write_rows: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            read: ReadOptions::default(),
            batch_bytes: DEFAULT_BATCH_BYTES,
            first_batch_bytes: DEFAULT_FIRST_BATCH_BYTES,
            correct: CorrectOptions::default(),
            drop_noise: false,
            write_rows: true,
        }
    }
}

/// What a run did.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::output::Sink;
/// use magfix_cli::run::{run, InputSource, RunOptions};
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("in.csv");
/// // Group A reappears on line 4, after its (tiny) batch was written.
/// std::fs::write(&input, "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\nA,0,0,1,1,0,1\n")?;
/// let mut sink = Sink::create(Some(&dir.path().join("out.csv")))?;
/// let opts = RunOptions {
///     batch_bytes: 1,
///     first_batch_bytes: 1,
///     correct: CorrectOptions { method: Method::None, ..Default::default() },
///     ..Default::default()
/// };
/// let out = run(&InputSource::Path(input), &mut sink, &opts)?;
/// sink.finish()?;
/// // The file was read again whole: output rows are still complete.
/// assert_eq!(out.restarted, Some(("A".to_string(), 4)));
/// assert_eq!((out.rows, out.rows_written), (3, 3));
/// assert_eq!(out.summaries.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunOutput {
    /// One summary per group, in order of first appearance.
    pub summaries: Vec<GroupSummary>,
    /// Data rows read.
    pub rows: usize,
    /// Rows written.
    pub rows_written: usize,
    /// Set when groups were not contiguous and the file was read again
    /// whole: the group and line where that was found.
    pub restarted: Option<(String, u64)>,
}

/// Errors of a run.
///
/// ```
/// use magfix_cli::output::Sink;
/// use magfix_cli::run::{run, InputSource, RunError, RunOptions};
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("out-again.csv");
/// std::fs::write(&input, "gx,gy,gz,bx,by,bz,inc_deg\n0,0,1,1,0,1,0\n")?;
/// let err = run(&InputSource::Path(input), &mut Sink::Null, &RunOptions::default()).unwrap_err();
/// assert!(matches!(err, RunError::ColumnClash { ref name, field: 7 } if name == "inc_deg"));
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// Reading or parsing the input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A group could not be corrected.
    #[error("{}", pipeline_message(.line, .column, .hint, .error))]
    Pipeline {
        /// Line of the row concerned, when the error names one.
        line: Option<u64>,
        /// The column concerned, as the header names it, and its 1-based
        /// field number, when the error names one.
        column: Option<(String, usize)>,
        /// What to give on the command line to get past it ([`hint`]).
        hint: Option<&'static str>,
        /// The pipeline's error (its message is part of this one's).
        error: PipelineError,
    },
    /// An input column has the name of an added column.
    #[error(
        "line 1, column '{name}' (field {field}) has the name of a column magfix adds to the output; rename or remove it (is this file already a magfix output?)"
    )]
    ColumnClash {
        /// The column name.
        name: String,
        /// 1-based field number.
        field: usize,
    },
    /// The pipeline returned a different number of rows than records.
    #[error(
        "internal error: group '{group}' has {records} records but the correction returned {rows} rows"
    )]
    RowCount {
        /// Group label.
        group: String,
        /// Records in.
        records: usize,
        /// Rows out.
        rows: usize,
    },
    /// A corrected row holds a value that is not a finite number, which the
    /// formatter refuses to write (an internal error: the library gives
    /// none for valid input).
    #[error(
        "internal error: line {line}{}: {cell}; nothing is written (please report this input)",
        group_clause(group)
    )]
    NonFinite {
        /// Line of the row.
        line: u64,
        /// Its group.
        group: String,
        /// The column and value refused.
        cell: crate::output::NonFiniteCell,
    },
    /// Writing the output.
    #[error("cannot write the output")]
    Write(#[source] io::Error),
    /// Opening the input.
    #[error("cannot open")]
    Open(#[source] io::Error),
}

/// ` (group 'G')` after a line, or nothing for a file without groups
/// (its one group's name is empty, as is a group cell left empty; the line
/// names the row either way).
fn group_clause(group: &str) -> String {
    if group.is_empty() {
        String::new()
    } else {
        format!(" (group '{group}')")
    }
}

fn pipeline_message(
    line: &Option<u64>,
    column: &Option<(String, usize)>,
    hint: &Option<&'static str>,
    e: &PipelineError,
) -> String {
    let col = column.as_ref().map_or(String::new(), |(name, field)| {
        format!(", column '{name}' (field {field})")
    });
    let mut m = match (line, e) {
        (Some(l), PipelineError::BadRecord { group, source, .. }) => {
            format!("line {l}{col}{}: {source}", group_clause(group))
        }
        (
            Some(l),
            PipelineError::Fit {
                group,
                stage,
                source,
                ..
            },
        ) => format!("line {l}{col}{}: {stage}: {source}", group_clause(group)),
        (Some(l), e) => format!("line {l}: {e}"),
        (None, e) => e.to_string(),
    };
    if let Some(h) = hint {
        m.push_str("; ");
        m.push_str(h);
    }
    m
}

/// What to give on the command line to get past a pipeline error, when
/// there is something: the unit of G, or a reference field (when none was
/// given). The library's messages name no flags; the binary adds these.
///
/// ```
/// use magfix::PipelineError;
/// use magfix_cli::run::hint;
/// let e = PipelineError::UnknownGUnit { group: "g".into(), median: 4.0 };
/// assert_eq!(hint(&e, false), Some("give --g-unit g|mps2|mg"));
/// let e = PipelineError::NeedsReference { group: "g".into(), why: "MSA".into() };
/// assert!(hint(&e, false).is_some_and(|h| h.contains("--field-nt")));
/// assert_eq!(hint(&e, true), None);
/// ```
pub fn hint(e: &PipelineError, reference_given: bool) -> Option<&'static str> {
    match e {
        PipelineError::UnknownGUnit { .. } => Some("give --g-unit g|mps2|mg"),
        PipelineError::UnknownBUnit { .. } => Some("give --b-unit nt|ut|gauss"),
        e if e.needs_reference() && !reference_given => Some(
            "give a reference: --field-nt F --dip-deg D, or --lat --lon --date for a geomagnetic model",
        ),
        _ => None,
    }
}

/// Reads `input`, corrects every group, writes the rows to `sink` (when
/// `opts.write_rows`) and returns the summaries. See the [module docs](self).
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::output::Sink;
/// use magfix_cli::run::{run, InputSource, RunOptions};
/// let dir = tempfile::tempdir()?;
/// let input = dir.path().join("in.csv");
/// std::fs::write(&input, "gx,gy,gz,bx,by,bz\n0,0,1,20000,0,40000\n0,0,1,0,20000,40000\n")?;
/// // QC only: nothing is written.
/// let opts = RunOptions {
///     write_rows: false,
///     correct: CorrectOptions { method: Method::None, ..Default::default() },
///     ..Default::default()
/// };
/// let out = run(&InputSource::Path(input), &mut Sink::Null, &opts)?;
/// assert_eq!((out.rows, out.rows_written), (2, 0));
/// assert_eq!(out.summaries[0].n_samples, 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn run(input: &InputSource, sink: &mut Sink, opts: &RunOptions) -> Result<RunOutput, RunError> {
    // When a second reading is possible, a small first batch starts the
    // correction early; otherwise the whole first window is read first, so
    // that groups may interleave within it.
    let rereadable = input.reopenable() && sink.can_rewind();
    let first_batch_bytes = if rereadable {
        opts.first_batch_bytes.min(REREADABLE_FIRST_BATCH_BYTES)
    } else {
        opts.first_batch_bytes
    };
    let mode = Mode::Stream {
        batch_bytes: opts.batch_bytes.max(1),
        first_batch_bytes: first_batch_bytes.max(1),
    };
    if opts.correct.shared_interference {
        // One fit over every group: the file is one batch.
        return run_once(input, sink, opts, Mode::Whole, false);
    }
    let mut out = match run_once(input, sink, opts, mode, rereadable) {
        Err(RunError::Input(InputError::GroupReappears { group, line, .. })) if rereadable => {
            sink.rewind().map_err(RunError::Write)?;
            let mut out = run_once(input, sink, opts, Mode::Whole, false)?;
            out.restarted = Some((group, line));
            Ok(out)
        }
        other => other,
    }?;
    // Warnings that compare the groups (all of them, across batches).
    let mut all: Vec<&mut GroupSummary> = out.summaries.iter_mut().collect();
    magfix::add_cross_group_warnings(&mut all);
    Ok(out)
}

/// One reading of the input. With `defer_errors`, a batch that cannot be
/// corrected does not end the run at once: the rest of the input is read
/// (not corrected) first, and a group reappearing there is reported instead
/// ([`InputError::GroupReappears`], on which [`run`] reads the file again
/// whole), because the failing group may be one that the batch held only
/// in part.
fn run_once(
    input: &InputSource,
    sink: &mut Sink,
    opts: &RunOptions,
    mode: Mode,
    defer_errors: bool,
) -> Result<RunOutput, RunError> {
    let src = input.open().map_err(RunError::Open)?;
    let reader = SurveyReader::new(
        src,
        ReadOptions {
            mode,
            ..opts.read.clone()
        },
    )?;
    let header = reader.header();
    if opts.write_rows {
        check_no_clash(&header.names)?;
        sink.write_all(&header_line(&header.raw, opts.read.delimiter))
            .map_err(RunError::Write)?;
    }
    let names = header.names.clone();
    let required = header.columns.required;
    let mut out = RunOutput::default();
    let ran = if rayon::current_num_threads() > 1 {
        run_pipelined(reader, sink, opts, &mut out, defer_errors)
    } else {
        run_sequential(reader, sink, opts, &mut out, defer_errors)
    };
    ran.map_err(|e| e.with_sensor_column(&names, &required))?;
    Ok(out)
}

/// Refuses input columns named like a column `magfix correct` adds
/// ([`RunError::ColumnClash`]): the output would hold two of them.
///
/// ```
/// use magfix_cli::run::{check_no_clash, RunError};
/// let names: Vec<String> = ["gx", "Noise"].map(String::from).into();
/// assert!(matches!(check_no_clash(&names), Err(RunError::ColumnClash { field: 2, .. })));
/// ```
pub fn check_no_clash(names: &[String]) -> Result<(), RunError> {
    for (i, n) in names.iter().enumerate() {
        if ADDED_COLUMNS.iter().any(|c| c.eq_ignore_ascii_case(n)) {
            return Err(RunError::ColumnClash {
                name: n.clone(),
                field: i + 1,
            });
        }
    }
    Ok(())
}

impl RunError {
    /// A pipeline error about one of the sensor readings names its column
    /// as the header does: `names` are the header's names and `required`
    /// the fields of gx, gy, gz, bx, by, bz ([`crate::input::Columns`]).
    /// Other errors are returned unchanged.
    ///
    /// ```
    /// use magfix::{CorrectOptions, Method};
    /// use magfix_cli::input::{read_survey, ReadOptions};
    /// use magfix_cli::run::{correct_batch, RunError};
    /// // |B| of 2e6 nT is beyond what a magnetometer reads.
    /// let s = read_survey("id,gx,gy,gz,BX,by,bz\n1,0,0,1,2e6,0,0\n".as_bytes(), ReadOptions::default())?;
    /// let e = correct_batch(&s.batch, &CorrectOptions { method: Method::None, ..Default::default() }).unwrap_err();
    /// let e = e.with_sensor_column(&s.header.names, &s.header.columns.required);
    /// assert!(matches!(e, RunError::Pipeline { column: Some((ref name, 5)), .. } if name == "BX"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_sensor_column(self, names: &[String], required: &[usize; 6]) -> RunError {
        match self {
            RunError::Pipeline {
                line,
                column: None,
                hint,
                error,
            } => RunError::Pipeline {
                line,
                column: error.column().and_then(|c| {
                    let i = *required.get(c.index())?;
                    Some((names.get(i)?.clone(), i + 1))
                }),
                hint,
                error,
            },
            e => e,
        }
    }
}

/// One worker: read, correct, format and write each batch in turn.
fn run_sequential(
    mut reader: SurveyReader<Box<dyn Read + Send>>,
    sink: &mut Sink,
    opts: &RunOptions,
    out: &mut RunOutput,
    defer_errors: bool,
) -> Result<(), RunError> {
    let mut chunks = Vec::new();
    while let Some(batch) = reader.next_batch()? {
        let used = match correct_and_format(&batch, opts, out, &mut chunks) {
            Ok(used) => used,
            Err(e) if defer_errors => {
                reader.recycle(batch);
                return Err(deferred(
                    e,
                    std::iter::from_fn(|| reader.next_batch().transpose()),
                ));
            }
            Err(e) => return Err(e),
        };
        write_chunks(sink, &chunks[..used])?;
        reader.recycle(batch);
    }
    Ok(())
}

/// The error to report for `error`, a batch that could not be corrected,
/// given the batches still to come: a group reappearing among them (the
/// failing group may have been partial), else `error` itself. Reading stops
/// at the first reappearance or input error.
fn deferred(error: RunError, rest: impl Iterator<Item = Result<Batch, InputError>>) -> RunError {
    for b in rest {
        match b {
            Ok(_) => {}
            Err(e @ InputError::GroupReappears { .. }) => return RunError::Input(e),
            Err(_) => break,
        }
    }
    error
}

/// Several workers: a reader thread parses batch k + 1 and a writer thread
/// writes batch k − 1 while the worker pool corrects and formats batch k.
/// Hand-overs are rendezvous channels, so at most one batch waits read and
/// one waits written (memory stays bounded by a few batches); buffers go
/// back to the reader and the formatter for reuse. Batches are corrected
/// and written in input order, so the output is the sequential run's.
fn run_pipelined(
    mut reader: SurveyReader<Box<dyn Read + Send>>,
    sink: &mut Sink,
    opts: &RunOptions,
    out: &mut RunOutput,
    defer_errors: bool,
) -> Result<(), RunError> {
    type Chunks = Vec<Vec<u8>>;
    std::thread::scope(|scope| {
        let (batch_tx, batch_rx) = mpsc::sync_channel::<Result<Batch, InputError>>(0);
        let (recycle_tx, recycle_rx) = mpsc::channel::<Batch>();
        let (write_tx, write_rx) = mpsc::sync_channel::<(Chunks, usize)>(0);
        let (spare_tx, spare_rx) = mpsc::channel::<Chunks>();
        scope.spawn(move || {
            loop {
                for b in recycle_rx.try_iter() {
                    reader.recycle(b);
                }
                match reader.next_batch() {
                    Ok(None) => return,
                    Ok(Some(b)) => {
                        // A closed channel: the worker stopped on an error.
                        if batch_tx.send(Ok(b)).is_err() {
                            return;
                        }
                    }
                    Err(e) => {
                        let _ = batch_tx.send(Err(e));
                        return;
                    }
                }
            }
        });
        let writer = scope.spawn(move || -> Result<(), RunError> {
            for (chunks, used) in write_rx {
                write_chunks(sink, &chunks[..used])?;
                // The worker may have finished: nothing to hand back to.
                let _ = spare_tx.send(chunks);
            }
            Ok(())
        });
        let mut work = || -> Result<(), RunError> {
            while let Ok(batch) = batch_rx.recv() {
                let batch = batch?;
                let mut chunks = spare_rx.try_recv().unwrap_or_default();
                let used = match correct_and_format(&batch, opts, out, &mut chunks) {
                    Ok(used) => used,
                    Err(e) if defer_errors => {
                        // The reader keeps going; its buffers are not needed back.
                        drop(batch);
                        return Err(deferred(e, batch_rx.iter()));
                    }
                    Err(e) => return Err(e),
                };
                // The reader may have finished: the batch is then dropped.
                let _ = recycle_tx.send(batch);
                if opts.write_rows && write_tx.send((chunks, used)).is_err() {
                    // The writer stopped on an error, reported below.
                    break;
                }
            }
            Ok(())
        };
        let worked = work();
        // Closing the channels ends the other two threads (the reader at its
        // next hand-over, the writer after what it was given).
        drop(batch_rx);
        drop(write_tx);
        let written = writer
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        worked.and(written)
    })
}

/// Corrects and (when rows are written) formats one batch into `chunks`;
/// returns how many chunks hold its rows, and counts rows and summaries
/// into `out`.
fn correct_and_format(
    batch: &Batch,
    opts: &RunOptions,
    out: &mut RunOutput,
    chunks: &mut Vec<Vec<u8>>,
) -> Result<usize, RunError> {
    let outcomes = correct_batch(batch, &opts.correct)?;
    out.rows += batch.len();
    let mut used = 0;
    if opts.write_rows {
        used = format_batch_into(
            batch,
            &outcomes,
            opts.read.delimiter,
            opts.drop_noise,
            chunks,
        )?;
        out.rows_written += if opts.drop_noise {
            outcomes
                .iter()
                .map(|o| o.rows.iter().filter(|r| !r.noise).count())
                .sum()
        } else {
            batch.len()
        };
    } else {
        // Not written, but still never reported from a non-finite value
        // (what writing would have refused, with its line).
        check_rows(batch, &outcomes)?;
    }
    // A group split into runs (--split-runs) is summarised run by run.
    out.summaries.extend(outcomes.into_iter().flat_map(|o| {
        if o.runs.is_empty() {
            vec![o.summary]
        } else {
            o.runs
        }
    }));
    Ok(used)
}

/// The first row of `batch` holding a non-finite value, as the error
/// writing it would give.
fn check_rows(batch: &Batch, outcomes: &[GroupOutcome]) -> Result<(), RunError> {
    for i in 0..batch.len() {
        let (g, k) = batch.row_group(i);
        if let Some(cell) = crate::output::non_finite_cell(&outcomes[g].rows[k]) {
            return Err(RunError::NonFinite {
                line: batch.line(i),
                group: batch.groups[g].label.clone(),
                cell,
            });
        }
    }
    Ok(())
}

fn write_chunks(sink: &mut Sink, chunks: &[Vec<u8>]) -> Result<(), RunError> {
    for c in chunks {
        sink.write_all(c).map_err(RunError::Write)?;
    }
    Ok(())
}

/// Corrects every group of a batch (in parallel); outcomes in group order.
///
/// Errors name the line of the row concerned.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::input::{read_survey, ReadOptions};
/// use magfix_cli::run::correct_batch;
/// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,20000,0,40000\nB,0,0,1,20000,0,40000\nA,0,0,1,0,20000,40000\n";
/// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
/// let opts = CorrectOptions { method: Method::None, ..Default::default() };
/// let outcomes = correct_batch(&batch, &opts)?;
/// let sizes: Vec<_> = outcomes.iter().map(|o| (o.summary.group.as_str(), o.rows.len())).collect();
/// assert_eq!(sizes, [("A", 2), ("B", 1)]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn correct_batch(batch: &Batch, opts: &CorrectOptions) -> Result<Vec<GroupOutcome>, RunError> {
    correct_groups(&batch.groups, opts, |row| batch.line_of_row(row))
}

/// Corrects `groups` (in parallel); outcomes in group order. An error
/// names the line `line_of_row` gives for the 0-based data row concerned.
/// [`correct_batch`] is this on a batch read from a file.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix::core::{Sample, SurveyRecord, Vector3};
/// use magfix_cli::input::Group;
/// use magfix_cli::run::correct_groups;
/// let rec = SurveyRecord { row: 0, station: None, md: None,
///     sample: Sample::new(Vector3::new(0.0, 0.0, 1.0), Vector3::new(2e4, 0.0, 4e4)) };
/// let groups = [Group::from_parts("A".into(), vec![rec], Vec::new())];
/// let opts = CorrectOptions { method: Method::None, ..Default::default() };
/// let out = correct_groups(&groups, &opts, |row| Some(row as u64 + 2))?;
/// assert_eq!(out[0].summary.group, "A");
/// # Ok::<(), magfix_cli::run::RunError>(())
/// ```
pub fn correct_groups(
    groups: &[Group],
    opts: &CorrectOptions,
    line_of_row: impl Fn(usize) -> Option<u64>,
) -> Result<Vec<GroupOutcome>, RunError> {
    let results: Vec<Result<GroupOutcome, PipelineError>> = if opts.shared_interference {
        // One fit over all the groups (the whole file: `run` reads it as
        // one batch).
        let parts: Vec<(&str, &[magfix::core::SurveyRecord])> = groups
            .iter()
            .map(|g| (g.label.as_str(), g.records.as_slice()))
            .collect();
        match magfix::correct_groups(&parts, opts) {
            Ok(v) => v.into_iter().map(Ok).collect(),
            Err(e) => vec![Err(e)],
        }
    } else {
        groups
            .par_iter()
            .map(|g| correct_group(&g.label, &g.records, opts))
            .collect()
    };
    let mut outcomes = Vec::with_capacity(results.len());
    for (g, r) in groups.iter().zip(results) {
        let o = r.map_err(|e| RunError::Pipeline {
            line: e.row().and_then(&line_of_row),
            column: None,
            hint: hint(&e, opts.reference.is_some()),
            error: e,
        })?;
        if o.rows.len() != g.records.len() {
            return Err(RunError::RowCount {
                group: g.label.clone(),
                records: g.records.len(),
                rows: o.rows.len(),
            });
        }
        outcomes.push(o);
    }
    Ok(outcomes)
}

/// Formats the output rows of a batch, in input order, as chunks of bytes
/// (formatted in parallel). `outcomes` must come from [`correct_batch`] on
/// the same batch. A row holding a non-finite value is an error
/// ([`RunError::NonFinite`], the first such row in input order).
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::input::{read_survey, ReadOptions};
/// use magfix_cli::run::{correct_batch, format_batch};
/// let csv = "gx,gy,gz,bx,by,bz,id\n0,0,1,20000,0,40000,first\n0,0,1,0,20000,40000,second\n";
/// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
/// let opts = CorrectOptions { method: Method::None, ..Default::default() };
/// let outcomes = correct_batch(&batch, &opts)?;
/// let text = String::from_utf8(format_batch(&batch, &outcomes, b',', false)?.concat())?;
/// let lines: Vec<_> = text.lines().collect();
/// assert_eq!(lines.len(), 2);
/// // Input columns first, byte for byte, then the added ones (inc_deg = 0).
/// assert!(lines[0].starts_with("0,0,1,20000,0,40000,first,0.000000,"));
/// assert!(lines[1].starts_with("0,0,1,0,20000,40000,second,"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn format_batch(
    batch: &Batch,
    outcomes: &[GroupOutcome],
    delimiter: u8,
    drop_noise: bool,
) -> Result<Vec<Vec<u8>>, RunError> {
    let mut chunks = Vec::new();
    let n = format_batch_into(batch, outcomes, delimiter, drop_noise, &mut chunks)?;
    chunks.truncate(n);
    Ok(chunks)
}

/// Like [`format_batch`], reusing the buffers of `chunks` (grown as needed);
/// returns how many of them hold this batch's rows.
///
/// ```
/// use magfix::{CorrectOptions, Method};
/// use magfix_cli::input::{read_survey, ReadOptions};
/// use magfix_cli::run::{correct_batch, format_batch, format_batch_into};
/// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,20000,0,40000\n";
/// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
/// let outcomes = correct_batch(&batch, &CorrectOptions { method: Method::None, ..Default::default() })?;
/// // Stale buffers from an earlier batch are reused and cleared.
/// let mut chunks = vec![b"old".to_vec(), b"older".to_vec()];
/// let used = format_batch_into(&batch, &outcomes, b',', false, &mut chunks)?;
/// assert_eq!(used, 1);
/// assert_eq!(chunks[..used], format_batch(&batch, &outcomes, b',', false)?[..]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn format_batch_into(
    batch: &Batch,
    outcomes: &[GroupOutcome],
    delimiter: u8,
    drop_noise: bool,
    chunks: &mut Vec<Vec<u8>>,
) -> Result<usize, RunError> {
    let n = batch.len();
    let used = n.div_ceil(FORMAT_CHUNK);
    if chunks.len() < used {
        chunks.resize_with(used, Vec::new);
    }
    // Each chunk stops at its first refused row; the first of those in
    // input order is the error (whatever the thread count).
    let refused = chunks[..used]
        .par_iter_mut()
        .enumerate()
        .filter_map(|(c, buf)| {
            let lo = c * FORMAT_CHUNK;
            let hi = (lo + FORMAT_CHUNK).min(n);
            buf.clear();
            buf.reserve((hi - lo) * 256);
            for i in lo..hi {
                let (g, k) = batch.row_group(i);
                let r = &outcomes[g].rows[k];
                if drop_noise && r.noise {
                    continue;
                }
                if let Err(cell) = push_row(buf, batch.raw_row(i), r, delimiter) {
                    return Some((i, g, cell));
                }
            }
            None
        })
        .min_by_key(|&(i, _, _)| i);
    match refused {
        None => Ok(used),
        Some((i, g, cell)) => Err(RunError::NonFinite {
            line: batch.line(i),
            group: batch.groups[g].label.clone(),
            cell,
        }),
    }
}
