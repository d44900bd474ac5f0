//! The pipeline's typed error and the stage it names.

use crate::OptionsError;

use magfix_cluster::ClusterError;
use magfix_core::CoreError;
use magfix_fit::FitError;
use std::fmt;

/// The stage of the pipeline an error comes from.
///
/// ```
/// assert_eq!(magfix::Stage::Msa.to_string(), "MSA");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stage {
    /// DBSCAN screening.
    Screening,
    /// The data-driven choice of DBSCAN's eps.
    AutoEps,
    /// The paper's ellipse fit and map to a circle.
    RadialCorrection,
    /// The paper's single-axis MSA for ΔBz.
    AxialCorrection,
    /// The joint radial/axial fit of the default method.
    JointFit,
    /// Brooks multi-station analysis.
    Msa,
    /// The short-collar correction of one row.
    ShortCollar,
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Stage::Screening => "DBSCAN",
            Stage::AutoEps => "auto eps",
            Stage::RadialCorrection => "radial correction",
            Stage::AxialCorrection => "axial correction (single-axis MSA)",
            Stage::JointFit => "joint radial/axial fit",
            Stage::Msa => "MSA",
            Stage::ShortCollar => "short-collar",
        })
    }
}

/// `group 'g'` or `group 'g', data row N`.
fn where_(group: &str, row: &Option<usize>) -> String {
    match row {
        Some(r) => format!("group '{group}', data row {r}"),
        None => format!("group '{group}'"),
    }
}

/// Errors of the pipeline. Each names the group and, where it applies, the
/// input row (0-based data row index of the record) and, for a bad reading,
/// the column ([`PipelineError::column`]). The fit's and the clustering's
/// own errors stay typed as the `source`. No message names a command-line
/// flag: a program embedding the library adds its own hints
/// ([`PipelineError::needs_reference`] says when a reference would help).
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method, PipelineError};
/// use magfix::core::{forward, Column, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let att = TrueAttitude { inc_deg: 30.0, azi_deg: 79.0, gtf_deg: 0.0 };
/// let rec = |row| SurveyRecord { row, station: None, md: None, sample: forward(&att, &r, 1.0) };
/// // MSA fits the readings to a reference field: without one it refuses.
/// let opts = CorrectOptions { method: Method::Msa, ..CorrectOptions::default() };
/// let err = correct_group("run1", &[rec(0)], &opts).unwrap_err();
/// assert!(matches!(&err, PipelineError::NeedsReference { group, .. } if group == "run1"));
/// assert!(err.needs_reference());
/// assert!(err.to_string().starts_with("group 'run1'"));
/// // A non-finite reading is reported with its row and column.
/// let mut bad = rec(7);
/// bad.sample.b.x = f64::NAN;
/// let err = correct_group("run1", &[bad], &CorrectOptions::default()).unwrap_err();
/// assert!(matches!(err, PipelineError::BadRecord { row: 7, .. }));
/// assert_eq!((err.row(), err.column()), (Some(7), Some(Column::Bx)));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// A record's readings are unusable (non-finite, zero or out of the
    /// physical range of [`magfix_core::Sample::check`]).
    #[error("group '{group}', data row {row}: {source}")]
    BadRecord {
        /// Group name.
        group: String,
        /// 0-based data row index.
        row: usize,
        /// What is wrong.
        source: CoreError,
    },
    /// An option is outside its valid range ([`CorrectOptions::validate`](crate::CorrectOptions::validate)).
    #[error("invalid options: {0}")]
    InvalidOptions(#[from] OptionsError),
    /// The G unit could not be detected.
    #[error("group '{group}': cannot tell the unit of G (median |G| = {median})")]
    UnknownGUnit {
        /// Group name.
        group: String,
        /// Median |G| of the group.
        median: f64,
    },
    /// The B unit could not be detected: the group's median |B| lies in
    /// none of the windows of [`BUnit::detect`](magfix_core::BUnit::detect).
    #[error(
        "group '{group}': cannot tell the unit of B (median |B| = {median}; the Earth's field reads 5000–200000 in nT, 5–200 in µT, 0.05–2 in gauss)"
    )]
    UnknownBUnit {
        /// Group name.
        group: String,
        /// Median |B| of the group, in the file's unit.
        median: f64,
    },
    /// The method needs an external reference field and none was given.
    #[error("group '{group}': {why}")]
    NeedsReference {
        /// Group name.
        group: String,
        /// Why the data alone do not suffice.
        why: String,
    },
    /// A fit refused the group's data (or, with `row`, one record's).
    #[error("{}: {stage}: {source}", where_(.group, .row))]
    Fit {
        /// Group name.
        group: String,
        /// The stage that refused.
        stage: Stage,
        /// The record concerned, when the fit is per row (short-collar).
        row: Option<usize>,
        /// The fit's error.
        source: FitError,
    },
    /// DBSCAN or its eps rule refused the group's data.
    #[error("group '{group}': {stage}: {source}")]
    Cluster {
        /// Group name.
        group: String,
        /// The stage ([`Stage::Screening`] or [`Stage::AutoEps`]).
        stage: Stage,
        /// The clustering's error.
        source: ClusterError,
    },
    /// Fewer samples than DBSCAN's `min_samples`.
    #[error("group '{group}': {n} samples are too few for DBSCAN with min_samples {min_samples}")]
    TooFewSamples {
        /// Group name.
        group: String,
        /// Samples in the group.
        n: usize,
        /// DBSCAN's min_samples.
        min_samples: usize,
    },
    /// A method cannot run on this group's data.
    #[error("group '{group}': {why}")]
    Refused {
        /// Group name.
        group: String,
        /// The reason.
        why: String,
    },
    /// Shared interference ([`CorrectOptions::shared_interference`](crate::CorrectOptions::shared_interference)) was
    /// asked for where it does not apply: another method than the default,
    /// or a group that is not a rotation test.
    #[error("group '{group}': shared interference does not apply: {why}")]
    SharedNotApplicable {
        /// Group name (empty when about the options).
        group: String,
        /// Why.
        why: String,
    },
}

impl PipelineError {
    /// The data row the error is about, when it is about one.
    ///
    /// ```
    /// use magfix::PipelineError;
    /// let e = PipelineError::UnknownGUnit { group: "g".into(), median: 4.0 };
    /// assert_eq!(e.row(), None);
    /// ```
    pub fn row(&self) -> Option<usize> {
        match self {
            PipelineError::BadRecord { row, .. } => Some(*row),
            PipelineError::Fit { row, .. } => *row,
            _ => None,
        }
    }

    /// The sensor column the error is about, when it is about one.
    ///
    /// ```
    /// use magfix::PipelineError;
    /// use magfix::core::CoreError;
    /// let e = PipelineError::BadRecord { group: "g".into(), row: 3, source: CoreError::ZeroGravity };
    /// assert_eq!(e.column(), None); // all three G columns
    /// ```
    pub fn column(&self) -> Option<magfix_core::Column> {
        match self {
            PipelineError::BadRecord { source, .. } => source.column(),
            PipelineError::Fit {
                source: FitError::Core(c),
                ..
            } => c.column(),
            _ => None,
        }
    }

    /// `true` when an external reference field would let the group be
    /// corrected: the method needs one, or a term is unobservable from the
    /// data alone (meaningful when no reference was given).
    ///
    /// ```
    /// use magfix::PipelineError;
    /// let e = PipelineError::NeedsReference { group: "g".into(), why: "MSA needs one".into() };
    /// assert!(e.needs_reference());
    /// ```
    pub fn needs_reference(&self) -> bool {
        matches!(
            self,
            PipelineError::NeedsReference { .. }
                | PipelineError::Fit {
                    source: FitError::Unobservable { .. },
                    ..
                }
        )
    }
}
