//! The errors of building a report.

use crate::input::InputError;
use magfix::PipelineError;

/// Errors of building a report.
///
/// ```
/// use magfix_cli::input::InputError;
/// use magfix_cli::report::{read_report_input, ReportError};
/// use magfix_cli::run::InputSource;
/// let dir = tempfile::tempdir()?;
/// let path = dir.path().join("in.csv");
/// std::fs::write(&path, "gx,gy,gz,bx,by\n")?;
/// let err = read_report_input(&InputSource::Path(path.clone()), Default::default(), None).unwrap_err();
/// assert!(matches!(err, ReportError::Input { source: InputError::MissingColumn { .. }, .. }));
/// // The message names the file; the cause is the source, said once.
/// assert_eq!(err.to_string(), path.display().to_string());
/// let cause = std::error::Error::source(&err).map(|c| c.to_string()).unwrap_or_default();
/// assert!(cause.contains("no column 'bz'"), "{cause}");
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Reading or parsing the survey. Displays the file name; what went
    /// wrong is the [`source`](std::error::Error::source) (an error
    /// reporter such as anyhow's `{:#}` prints "name: what").
    #[error("{name}")]
    Input {
        /// File name.
        name: String,
        /// What went wrong.
        source: InputError,
    },
    /// Reading the truth file, or joining it to the survey.
    #[error("truth file {name}: {why}")]
    Truth {
        /// File name.
        name: String,
        /// What went wrong.
        why: String,
    },
    /// A group cannot be shown at all: even the uncorrected attitude (`none`)
    /// failed (a bad record, an unknown G unit). The message names the group
    /// and the data row (for a file whose places are known, an error about
    /// one record is [`ReportError::Record`] instead).
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// A record of the file cannot be corrected (a reading outside the
    /// physical range): named by its line and column, as `magfix
    /// correct`'s errors are ([`ReportInput::places`](crate::report::ReportInput::places)
    /// known; otherwise the error is [`ReportError::Pipeline`], naming the
    /// data row).
    #[error(transparent)]
    Record(Box<crate::run::RunError>),
    /// The pipeline returned a different number of rows than records (a
    /// broken contract of [`magfix::correct_group`]).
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
    /// Drawing a figure failed (a plotters error).
    #[error("cannot draw figure '{figure}': {why}")]
    Plot {
        /// Figure name.
        figure: String,
        /// The backend's message.
        why: String,
    },
    /// A summary of a method's run holds a number that is not finite, or a
    /// text (a warning) that would print one (the pipeline never gives
    /// one for valid input): refused before any of it is formatted, as
    /// `magfix correct` refuses such a summary, naming the group, the
    /// method and the field. Nothing is written.
    #[error(
        "internal error: group '{group}': method {method}: the summary's {what}; nothing is written (please report this input)"
    )]
    NonFiniteSummary {
        /// Group label.
        group: String,
        /// The method whose summary it is.
        method: magfix::Method,
        /// The field and what it would be (`radial.centre_nt[0] would be
        /// NaN, not a finite number`).
        what: String,
    },
    /// The page would show a number that is not finite (the second line of
    /// defence, after [`ReportError::NonFiniteSummary`]: every number the
    /// report formatted is visible to it, the user's text that reads like
    /// one is not — see [`user_text`](crate::report::user_text)). Nothing
    /// is written.
    #[error(
        "internal error: the report would show {0}; nothing is written (please report this input)"
    )]
    NonFiniteText(crate::output::NonFiniteText),
    /// Writing the report.
    #[error("cannot write the report")]
    Write(#[source] std::io::Error),
}
