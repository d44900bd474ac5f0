//! The option combinations clap cannot express, checked after parsing, in
//! the command line's or the Python binding's words.

use super::parsers::ReferenceKindChoice;

/// Whose words a message about options uses: the command line's flags
/// (`--reference-sigma-nt`) or the Python binding's keyword arguments
/// (`reference_sigma_nt`).
///
/// ```
/// use magfix_cli::opts::Words;
/// assert_eq!(Words::Cli.name("--split-runs"), "--split-runs");
/// assert_eq!(Words::Python.name("--split-runs"), "split_runs");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Words {
    /// `--flag-name`.
    Cli,
    /// `flag_name`.
    Python,
}

impl Words {
    /// The name of the option whose flag is `flag` (`--a-b`).
    ///
    /// ```
    /// use magfix_cli::opts::Words;
    /// assert_eq!(Words::Python.name("--reference-sigma-nt"), "reference_sigma_nt");
    /// ```
    pub fn name(self, flag: &str) -> String {
        match self {
            Words::Cli => flag.to_string(),
            Words::Python => flag.trim_start_matches("--").replace('-', "_"),
        }
    }

    /// `text` with every command-line flag (`--a-b`) written as this
    /// side's name of it (`a_b` for Python): for the messages of code
    /// that names flags. A flag is `--` and a lowercase letter at the
    /// start or after a space, `(` or a backquote, as the messages write
    /// them; a `--` inside a word (a file or group name such as
    /// `run--b/s.csv` or `'tool--x'`) is left as it is.
    ///
    /// ```
    /// use magfix_cli::opts::Words;
    /// assert_eq!(Words::Python.translate("--tool-code needs --field-nt F"), "tool_code needs field_nt F");
    /// assert_eq!(Words::Cli.translate("--tool-code x"), "--tool-code x");
    /// assert_eq!(Words::Python.translate("a -- b --"), "a -- b --");
    /// assert_eq!(
    ///     Words::Python.translate("runs/a--b.csv: group 'x--y': give (--correct-summary)"),
    ///     "runs/a--b.csv: group 'x--y': give (correct_summary)"
    /// );
    /// ```
    pub fn translate(self, text: &str) -> String {
        if self == Words::Cli {
            return text.to_string();
        }
        let mut out = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(i) = rest.find("--") {
            out.push_str(&rest[..i]);
            let after = &rest[i + 2..];
            let end = after
                .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
                .unwrap_or(after.len());
            let flag = &after[..end];
            let at_boundary = out
                .chars()
                .next_back()
                .is_none_or(|c| c.is_whitespace() || c == '(' || c == '`');
            if at_boundary && flag.starts_with(|c: char| c.is_ascii_lowercase()) {
                out.push_str(&flag.replace('-', "_"));
            } else {
                out.push_str("--");
                out.push_str(flag);
            }
            rest = &after[end..];
        }
        out.push_str(rest);
        out
    }

    /// This side's name of an option a warning names
    /// ([`magfix::Warning::text`]): the flag, or the keyword argument.
    ///
    /// ```
    /// use magfix::OptionName;
    /// use magfix_cli::opts::Words;
    /// assert_eq!(Words::Cli.option(OptionName::SplitRuns), "--split-runs");
    /// assert_eq!(Words::Python.option(OptionName::SplitRuns), "split_runs");
    /// ```
    pub fn option(self, o: magfix::OptionName) -> &'static str {
        match self {
            Words::Cli => o.flag(),
            Words::Python => o.field(),
        }
    }

    /// How to turn on an option a message suggests (every such option is a
    /// switch): the flag, or the keyword set to `True`.
    ///
    /// ```
    /// use magfix::OptionName;
    /// use magfix_cli::opts::Words;
    /// assert_eq!(Words::Cli.suggestion(OptionName::SharedInterference), "--shared-interference");
    /// assert_eq!(Words::Python.suggestion(OptionName::SharedInterference), "shared_interference=True");
    /// ```
    pub fn suggestion(self, o: magfix::OptionName) -> &'static str {
        use magfix::OptionName;
        match (self, o) {
            (Words::Cli, o) => o.flag(),
            (Words::Python, OptionName::SplitRuns) => "split_runs=True",
            (Words::Python, OptionName::SharedInterference) => "shared_interference=True",
            (Words::Python, o) => o.field(),
        }
    }

    /// A warning's sentence in this side's words, with the option it
    /// suggests after it: `group 'G': …` as the command prints it on
    /// standard error (the Python binding's `MagfixWarning`).
    ///
    /// ```
    /// use magfix::Warning;
    /// use magfix_cli::opts::Words;
    /// let w = Warning::SplitRun { parent: "a--b".into(), run: 1, of: 2, change: None };
    /// assert_eq!(Words::Python.warning("a--b#1", &w), "group 'a--b#1': run 1 of 2 of group 'a--b' (split by split_runs)");
    /// assert_eq!(Words::Cli.warning("a--b#1", &w), format!("group 'a--b#1': {w}"));
    /// ```
    pub fn warning(self, group: &str, w: &magfix::Warning) -> String {
        let name = |o| self.option(o);
        let mut s = format!("group '{group}': {}", w.text(&name));
        if let Some(o) = w.suggests() {
            s.push_str(&format!(" ({})", self.suggestion(o)));
        }
        s
    }

    /// How to give a reference field.
    ///
    /// ```
    /// use magfix_cli::opts::Words;
    /// assert!(Words::Cli.give_reference().contains("--field-nt"));
    /// assert!(Words::Python.give_reference().contains("field_nt"));
    /// ```
    pub fn give_reference(self) -> &'static str {
        match self {
            Words::Cli => "give --field-nt F --dip-deg D, or --lat --lon --date",
            Words::Python => "give field_nt and dip_deg, or lat, lon and date",
        }
    }
}

/// The reference's own uncertainty from `--reference-kind`,
/// `--reference-sigma-nt` and `--reference-dip-sigma-deg` (each already in
/// its range): the kind's OWSG magnitudes, with either replaced where
/// given. The σ do not go with `exact` (a [`UsageError`] naming them).
///
/// ```
/// use magfix::ReferenceUncertainty;
/// use magfix_cli::opts::{ReferenceKindChoice, Words, reference_uncertainty};
/// let u = reference_uncertainty(None, Some(50.0), None, Words::Cli)?;
/// let p = u.prior().unwrap();
/// assert_eq!((p.sigma_total_nt, p.sigma_dip_deg), (50.0, 0.14));
/// assert_eq!(reference_uncertainty(Some(ReferenceKindChoice::Exact), None, None, Words::Cli)?, ReferenceUncertainty::Exact);
/// let e = reference_uncertainty(Some(ReferenceKindChoice::Exact), Some(1.0), None, Words::Python).unwrap_err();
/// assert!(e.0.starts_with("reference_sigma_nt and reference_dip_sigma_deg"));
/// # Ok::<(), magfix_cli::opts::UsageError>(())
/// ```
pub fn reference_uncertainty(
    kind: Option<ReferenceKindChoice>,
    sigma_nt: Option<f64>,
    dip_sigma_deg: Option<f64>,
    words: Words,
) -> Result<magfix::ReferenceUncertainty, UsageError> {
    use magfix::ReferenceUncertainty;
    use magfix::{ReferenceKind, ReferencePrior};
    let kind = match kind {
        Some(ReferenceKindChoice::Exact) => {
            if sigma_nt.is_some() || dip_sigma_deg.is_some() {
                return Err(UsageError(format!(
                    "{} and {} do not go with {}",
                    words.name("--reference-sigma-nt"),
                    words.name("--reference-dip-sigma-deg"),
                    match words {
                        Words::Cli => "--reference-kind exact",
                        Words::Python => "reference_kind='exact'",
                    }
                )));
            }
            return Ok(ReferenceUncertainty::Exact);
        }
        Some(ReferenceKindChoice::Owsg(k)) => k,
        None => ReferenceKind::StandardModel,
    };
    Ok(match (sigma_nt, dip_sigma_deg) {
        (None, None) => ReferenceUncertainty::Owsg(kind),
        (f, d) => {
            let p = kind.prior();
            ReferenceUncertainty::Given(ReferencePrior {
                sigma_total_nt: f.unwrap_or(p.sigma_total_nt),
                sigma_dip_deg: d.unwrap_or(p.sigma_dip_deg),
            })
        }
    })
}

/// `--shared-interference` is the default method's joint fit against a
/// reference: with another method, or without a reference, a
/// [`UsageError`] (before anything is read). Data that are not rotation
/// tests are refused once read, by the library
/// ([`magfix::PipelineError::SharedNotApplicable`]).
///
/// ```
/// use magfix::Method;
/// use magfix_cli::opts::{Words, shared_applies};
/// assert!(shared_applies(true, Some(Method::Auto), true, Words::Cli).is_ok());
/// assert!(shared_applies(false, Some(Method::Paper), false, Words::Cli).is_ok());
/// let e = shared_applies(true, Some(Method::Paper), true, Words::Python).unwrap_err();
/// assert!(e.0.contains("method='paper'"));
/// ```
pub fn shared_applies(
    shared: bool,
    method: Option<magfix::Method>,
    has_reference: bool,
    words: Words,
) -> Result<(), UsageError> {
    if !shared {
        return Ok(());
    }
    let flag = words.name("--shared-interference");
    match method {
        Some(method) if method != magfix::Method::Auto => Err(UsageError(match words {
            Words::Cli => format!(
                "{flag} is the default method's joint fit over several rotation tests; \
                 --method {method} corrects each group on its own (leave out --method, or give --method auto)"
            ),
            Words::Python => format!(
                "{flag} is the default method's joint fit over several rotation tests; \
                 method='{method}' corrects each group on its own (leave out method, or give method='auto')"
            ),
        })),
        _ if !has_reference => Err(UsageError(format!(
            "{flag} fits the interference against the reference field: {}",
            words.give_reference()
        ))),
        _ => Ok(()),
    }
}

/// A combination of options (or a value against another option) that clap
/// cannot check while parsing: the binary prints it with the usage line and
/// exits with status 2, like clap's own errors. The message names the
/// options.
///
/// ```
/// let e = magfix_cli::opts::UsageError("--fail-on-qc needs a reference field".into());
/// assert_eq!(e.to_string(), "--fail-on-qc needs a reference field");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);
