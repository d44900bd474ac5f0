//! The valid range of every command-line option value, and the clap value
//! parsers that enforce them: the one place where option values are
//! validated.
//!
//! Every numeric option of `magfix` takes its `value_parser` from a constant
//! of this module ([`Real`], [`Count`], [`RealList`], [`EPS_NT`], [`DATE`]),
//! and states the same range in its help as `Valid: <range>` (the binary's
//! tests walk the whole command tree and check both, so a new option without
//! a range fails them). A value outside its range is a usage error: clap
//! prints `invalid value '…' for '--option <V>': … valid: <range>` with the
//! usage line and exits with status 2, before any file is opened.
//! Combinations that clap cannot express are checked after parsing and
//! reported as a [`UsageError`], which the binary prints the same way (also
//! status 2). Status 1 stays for bad input data, refusals and I/O errors.
//!
//! Ranges are intervals: `[a, b]` includes both ends, `(a, b]` excludes `a`,
//! `[a, b)` excludes `b`.
//!
//! ```
//! use clap::Parser;
//! #[derive(Parser)]
//! struct Cli {
//!     #[arg(long, allow_negative_numbers = true, value_parser = magfix_cli::opts::DECLINATION_DEG)]
//!     declination_deg: f64,
//! }
//! assert_eq!(Cli::parse_from(["x", "--declination-deg", "-3.5"]).declination_deg, -3.5);
//! let err = Cli::try_parse_from(["x", "--declination-deg", "1e20"]).err().unwrap();
//! assert_eq!(err.exit_code(), 2);
//! assert!(err.to_string().contains("valid: [-180, 180] degrees"));
//! ```

use clap::builder::TypedValueParser;
use clap::{Arg, Command};
use magfix::EpsChoice;
use magfix::simulate::{self as sim, MAX_ROWS};
use std::ffi::OsStr;
use std::fmt;
use std::marker::PhantomData;

/// Runs a `&str` check as a clap parser, so the error reads like clap's own:
/// `invalid value 'V' for '--option <V>': MESSAGE`.
fn run<T: Clone + Send + Sync + 'static>(
    cmd: &Command,
    arg: Option<&Arg>,
    value: &OsStr,
    check: impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static,
) -> Result<T, clap::Error> {
    check.parse_ref(cmd, arg, value)
}

/// A real number within an interval, with its unit.
///
/// ```
/// use magfix_cli::opts::Real;
/// const TOL: Real = Real::open_closed(0.0, 100.0, "mg");
/// assert_eq!(TOL.check(2.5), Ok(2.5));
/// assert!(TOL.check(0.0).is_err());
/// assert!(TOL.check(f64::NAN).is_err());
/// assert_eq!(TOL.to_string(), "(0, 100] mg");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Real {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
    /// Unit named in messages ("" for none).
    pub unit: &'static str,
}

impl Real {
    /// `[min, max]`.
    ///
    /// ```
    /// assert!(magfix_cli::opts::Real::closed(-1.0, 1.0, "").check(1.0).is_ok());
    /// ```
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            max,
            min_open: false,
            max_open: false,
            unit,
        }
    }

    /// `(min, max]`.
    ///
    /// ```
    /// assert!(magfix_cli::opts::Real::open_closed(0.0, 1.0, "").check(0.0).is_err());
    /// ```
    pub const fn open_closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min_open: true,
            ..Self::closed(min, max, unit)
        }
    }

    /// `[min, max)`.
    ///
    /// ```
    /// assert!(magfix_cli::opts::Real::closed_open(0.0, 90.0, "").check(90.0).is_err());
    /// ```
    pub const fn closed_open(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            max_open: true,
            ..Self::closed(min, max, unit)
        }
    }

    /// `(min, max)`.
    ///
    /// ```
    /// let r = magfix_cli::opts::Real::open(0.0, 180.0, "");
    /// assert!(r.check(0.0).is_err() && r.check(180.0).is_err() && r.check(90.0).is_ok());
    /// ```
    pub const fn open(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min_open: true,
            max_open: true,
            ..Self::closed(min, max, unit)
        }
    }

    /// Whether `v` is within the interval (never for NaN).
    ///
    /// ```
    /// assert!(!magfix_cli::opts::TOL_B_NT.contains(f64::INFINITY));
    /// ```
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        above && below
    }

    /// `v` when within the interval, else the message clap prints.
    ///
    /// ```
    /// let e = magfix_cli::opts::DIP_DEG.check(91.0).unwrap_err();
    /// assert_eq!(e, "91 is out of range; valid: [-90, 90] degrees");
    /// ```
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(format!("{v} is out of range; valid: {self}"))
        }
    }

    /// Parses a number and checks it.
    ///
    /// ```
    /// assert_eq!(magfix_cli::opts::DIP_DEG.parse(" -65.5 "), Ok(-65.5));
    /// assert!(magfix_cli::opts::DIP_DEG.parse("x").unwrap_err().contains("not a number"));
    /// ```
    pub fn parse(&self, s: &str) -> Result<f64, String> {
        match s.trim().parse::<f64>() {
            Ok(v) if self.contains(v) => Ok(v),
            Ok(_) => Err(format!("{} is out of range; valid: {self}", s.trim())),
            Err(_) => Err(format!("'{s}' is not a number; valid: {self}")),
        }
    }
}

impl fmt::Display for Real {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_open { '(' } else { '[' };
        let close = if self.max_open { ')' } else { ']' };
        write!(f, "{open}{}, {}{close}", self.min, self.max)?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

impl TypedValueParser for Real {
    type Value = f64;

    fn parse_ref(
        &self,
        cmd: &Command,
        arg: Option<&Arg>,
        value: &OsStr,
    ) -> Result<f64, clap::Error> {
        let r = *self;
        run(cmd, arg, value, move |s| r.parse(s))
    }
}

/// A whole number within `[min, max]`, parsed into `T` (`usize`, `u16`,
/// `u64`).
///
/// ```
/// use magfix_cli::opts::Count;
/// const N: Count<u16> = Count::new(1, 512, "threads");
/// assert_eq!(N.parse("2"), Ok(2));
/// assert!(N.parse("0").unwrap_err().contains("valid: [1, 512] threads"));
/// assert!(N.parse("-1").is_err());
/// assert!(N.parse("1.5").is_err());
/// ```
#[derive(Debug)]
pub struct Count<T> {
    /// Smallest value.
    pub min: u64,
    /// Largest value.
    pub max: u64,
    /// Unit named in messages ("" for none).
    pub unit: &'static str,
    ty: PhantomData<fn() -> T>,
}

impl<T> Clone for Count<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Count<T> {}

impl<T> Count<T> {
    /// `[min, max]`.
    ///
    /// ```
    /// assert_eq!(magfix_cli::opts::Count::<usize>::new(1, 9, "").to_string(), "[1, 9]");
    /// ```
    pub const fn new(min: u64, max: u64, unit: &'static str) -> Self {
        Self {
            min,
            max,
            unit,
            ty: PhantomData,
        }
    }
}

impl<T: TryFrom<u64>> Count<T> {
    /// Parses a whole number and checks it.
    ///
    /// ```
    /// assert!(magfix_cli::opts::MAX_POINTS.parse("0").is_err());
    /// ```
    pub fn parse(&self, s: &str) -> Result<T, String> {
        let v: i128 = s
            .trim()
            .parse()
            .map_err(|_| format!("'{s}' is not a whole number; valid: {self}"))?;
        if v < i128::from(self.min) || v > i128::from(self.max) {
            return Err(format!("{v} is out of range; valid: {self}"));
        }
        // In range of u64 by the check; T holds max by construction.
        T::try_from(v as u64).map_err(|_| format!("{v} is out of range; valid: {self}"))
    }
}

impl<T> fmt::Display for Count<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", self.min, self.max)?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

impl<T: TryFrom<u64> + Clone + Send + Sync + 'static> TypedValueParser for Count<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &Command, arg: Option<&Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let c = *self;
        run(cmd, arg, value, move |s| c.parse(s))
    }
}

/// `N` comma-separated reals, each within `each`; with `ordered`, the list
/// must not decrease (a MIN,MAX range).
///
/// ```
/// use magfix_cli::opts::SPIKE_NT;
/// assert_eq!(SPIKE_NT.parse("800, 4000"), Ok([800.0, 4000.0]));
/// assert!(SPIKE_NT.parse("4000,800").unwrap_err().contains("MIN <= MAX"));
/// assert!(SPIKE_NT.parse("1,2,3").is_err());
/// ```
#[derive(Debug, Clone, Copy)]
pub struct RealList<const N: usize> {
    /// The range of each number.
    pub each: Real,
    /// Whether the numbers must not decrease.
    pub ordered: bool,
}

impl<const N: usize> RealList<N> {
    /// `v` when each number is in range (and, if `ordered`, ascending).
    ///
    /// ```
    /// let l = magfix_cli::opts::SPIKE_NT;
    /// assert_eq!(l.check([1.0, 2.0]), Ok([1.0, 2.0]));
    /// assert!(l.check([2.0, 1.0]).unwrap_err().contains("not ordered"));
    /// ```
    pub fn check(&self, v: [f64; N]) -> Result<[f64; N], String> {
        if let Some(x) = v.iter().find(|&&x| !self.each.contains(x)) {
            return Err(format!("{x} is out of range; valid: {self}"));
        }
        if self.ordered && v.windows(2).any(|w| w[0] > w[1]) {
            return Err(format!("{v:?} is not ordered; valid: {self}"));
        }
        Ok(v)
    }

    /// Parses and checks the list.
    ///
    /// ```
    /// assert!(magfix_cli::opts::HARD_IRON_NT.parse("1,2,1e9").is_err());
    /// ```
    pub fn parse(&self, s: &str) -> Result<[f64; N], String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != N {
            return Err(format!(
                "expected {N} comma-separated numbers, got '{s}'; valid: {self}"
            ));
        }
        let mut out = [0.0; N];
        for (o, p) in out.iter_mut().zip(parts) {
            *o = p
                .parse::<f64>()
                .ok()
                .filter(|&v| self.each.contains(v))
                .ok_or_else(|| format!("'{p}' is out of range; valid: {self}"))?;
        }
        if self.ordered && out.windows(2).any(|w| w[0] > w[1]) {
            return Err(format!("'{s}' is not ordered; valid: {self}"));
        }
        Ok(out)
    }
}

impl<const N: usize> fmt::Display for RealList<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{N} numbers, each {}", self.each)?;
        if self.ordered {
            write!(f, ", MIN <= MAX")?;
        }
        Ok(())
    }
}

impl<const N: usize> TypedValueParser for RealList<N> {
    type Value = [f64; N];

    fn parse_ref(
        &self,
        cmd: &Command,
        arg: Option<&Arg>,
        value: &OsStr,
    ) -> Result<[f64; N], clap::Error> {
        let l = *self;
        run(cmd, arg, value, move |s| l.parse(s))
    }
}

/// `--eps-nt`: `auto`, or a fixed radius within [`EPS_FIXED_NT`].
///
/// ```
/// use magfix::EpsChoice;
/// use magfix_cli::opts::EPS_NT;
/// assert_eq!(EPS_NT.parse("auto"), Ok(EpsChoice::Auto));
/// assert_eq!(EPS_NT.parse("40"), Ok(EpsChoice::Fixed(40.0)));
/// assert!(EPS_NT.parse("-5").unwrap_err().contains("valid: 'auto' or [0.001, 100000] nT"));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Eps;

/// The parser of `--eps-nt`.
///
/// ```
/// use magfix::EpsChoice;
/// use magfix_cli::opts::EPS_NT;
/// assert_eq!(EPS_NT.to_string(), "'auto' or [0.001, 100000] nT");
/// assert_eq!(EPS_NT.parse(" AUTO "), Ok(EpsChoice::Auto));
/// assert_eq!(EPS_NT.parse("0.001"), Ok(EpsChoice::Fixed(0.001)));
/// assert!(EPS_NT.parse("0").is_err());
/// ```
pub const EPS_NT: Eps = Eps;
/// The range of a fixed `--eps-nt`: from 0.001 nT, far below any
/// magnetometer's resolution (0.1–1 nT), so a smaller radius is a typing
/// error, not a choice, to 100,000 nT (twice the Earth's field).
///
/// ```
/// use magfix_cli::opts::EPS_FIXED_NT;
/// assert_eq!(EPS_FIXED_NT.to_string(), "[0.001, 100000] nT");
/// assert_eq!(EPS_FIXED_NT.parse("0.001"), Ok(0.001));
/// assert!(EPS_FIXED_NT.parse("0.0005").is_err());
/// assert_eq!(EPS_FIXED_NT.parse("100000"), Ok(100000.0));
/// assert!(EPS_FIXED_NT.parse("101000").is_err());
/// ```
pub const EPS_FIXED_NT: Real = Real::closed(0.001, 100_000.0, "nT");

impl Eps {
    /// Parses `auto` or a radius.
    ///
    /// ```
    /// assert!(magfix_cli::opts::EPS_NT.parse("nan").is_err());
    /// ```
    pub fn parse(&self, s: &str) -> Result<EpsChoice, String> {
        if s.trim().eq_ignore_ascii_case("auto") {
            return Ok(EpsChoice::Auto);
        }
        match s.trim().parse::<f64>() {
            Ok(v) if EPS_FIXED_NT.contains(v) => Ok(EpsChoice::Fixed(v)),
            _ => Err(format!("'{s}' is out of range; valid: {self}")),
        }
    }
}

impl fmt::Display for Eps {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "'auto' or {EPS_FIXED_NT}")
    }
}

impl TypedValueParser for Eps {
    type Value = EpsChoice;

    fn parse_ref(
        &self,
        cmd: &Command,
        arg: Option<&Arg>,
        value: &OsStr,
    ) -> Result<EpsChoice, clap::Error> {
        run(cmd, arg, value, |s| EPS_NT.parse(s))
    }
}

/// A survey date, `YYYY-MM-DD`, within the validity of the geomagnetic
/// models (IGRF-14: 1900-01-01 to 2030-01-01).
///
/// ```
/// use magfix_cli::opts::DATE;
/// let d = DATE.parse("2025-07-02")?;
/// assert_eq!(d.text, "2025-07-02");
/// assert!((d.decimal_year - (2025.0 + 182.0 / 365.0)).abs() < 1e-12);
/// assert!(DATE.parse("2031-01-01").unwrap_err().contains("valid: 1900-01-01 to 2030-01-01"));
/// assert!(DATE.parse("2025-02-29").is_err());
/// # Ok::<(), String>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct DateParser;

/// The parser of `--date`.
///
/// ```
/// use magfix_cli::opts::DATE;
/// assert_eq!(DATE.to_string(), "1900-01-01 to 2030-01-01");
/// assert_eq!(DATE.parse("2030-01-01")?.decimal_year, 2030.0);
/// assert!(DATE.parse("1899-12-31").is_err());
/// # Ok::<(), String>(())
/// ```
pub const DATE: DateParser = DateParser;

/// A parsed `--date`.
///
/// ```
/// let d = magfix_cli::opts::DATE.parse("1900-01-01")?;
/// assert_eq!(d.decimal_year, 1900.0);
/// # Ok::<(), String>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Date {
    /// The date as given (trimmed).
    pub text: String,
    /// Its decimal year.
    pub decimal_year: f64,
}

impl DateParser {
    /// Parses and checks a date.
    ///
    /// ```
    /// assert!(magfix_cli::opts::DATE.parse("25-1-1").is_err());
    /// ```
    pub fn parse(&self, s: &str) -> Result<Date, String> {
        let t = s.trim();
        let bad = || format!("'{s}' is not a date as YYYY-MM-DD; valid: {self}");
        let parts: Vec<&str> = t.split('-').collect();
        let [y, m, d] = parts.as_slice() else {
            return Err(bad());
        };
        if y.len() != 4 || m.len() != 2 || d.len() != 2 {
            return Err(bad());
        }
        let num = |p: &str| {
            p.parse::<u32>()
                .ok()
                .filter(|_| p.bytes().all(|b| b.is_ascii_digit()))
        };
        let (Some(year), Some(month), Some(day)) = (num(y), num(m), num(d)) else {
            return Err(bad());
        };
        let year = i32::try_from(year).map_err(|_| bad())?;
        let dy = magfix::geomag::decimal_year(year, month, day).map_err(|_| bad())?;
        let (start, end) = magfix::geomag::Model::Igrf14.valid_range();
        if !(start..=end).contains(&dy) {
            return Err(format!("'{t}' is out of range; valid: {self}"));
        }
        Ok(Date {
            text: t.to_string(),
            decimal_year: dy,
        })
    }
}

impl fmt::Display for DateParser {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (start, end) = magfix::geomag::Model::Igrf14.valid_range();
        write!(f, "{start}-01-01 to {end}-01-01")
    }
}

impl TypedValueParser for DateParser {
    type Value = Date;

    fn parse_ref(
        &self,
        cmd: &Command,
        arg: Option<&Arg>,
        value: &OsStr,
    ) -> Result<Date, clap::Error> {
        run(cmd, arg, value, |s| DATE.parse(s))
    }
}

/// Parses `--msa-terms`: `biases`, `biases+scales` (or `biases-and-scales`)
/// or `biases+scales+cross`, case-insensitively.
///
/// ```
/// use magfix::MsaTermsChoice;
/// use magfix_cli::opts::parse_msa_terms;
/// assert_eq!(parse_msa_terms("Biases+Scales"), Ok(MsaTermsChoice::BiasesAndScales));
/// assert!(parse_msa_terms("all").unwrap_err().contains("expected biases"));
/// ```
pub fn parse_msa_terms(s: &str) -> Result<magfix::MsaTermsChoice, String> {
    use magfix::MsaTermsChoice;
    match s.trim().to_ascii_lowercase().as_str() {
        "biases" => Ok(MsaTermsChoice::Biases),
        "biases+scales" | "biases-and-scales" => Ok(MsaTermsChoice::BiasesAndScales),
        "biases+scales+cross" => Ok(MsaTermsChoice::BiasesScalesCross),
        other => Err(format!(
            "unknown MSA terms '{other}' (expected biases, biases+scales or biases+scales+cross)"
        )),
    }
}

/// `--reference-kind` (`reference_kind=` in Python): an OWSG kind of
/// reference, or an exact reference.
///
/// ```
/// use magfix::ReferenceKind;
/// use magfix_cli::opts::{ReferenceKindChoice, parse_reference_kind};
/// assert_eq!(parse_reference_kind("IFR1"), Ok(ReferenceKindChoice::Owsg(ReferenceKind::Ifr1)));
/// assert_eq!(parse_reference_kind("exact"), Ok(ReferenceKindChoice::Exact));
/// assert!(parse_reference_kind("good").unwrap_err().ends_with(", or exact"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceKindChoice {
    /// No reference correction.
    Exact,
    /// An OWSG kind.
    Owsg(magfix::ReferenceKind),
}

/// Parses `--reference-kind`: `standard-model`, `ifr1`, `ifr2` or `exact`,
/// case-insensitively.
///
/// ```
/// assert!(magfix_cli::opts::parse_reference_kind(" Exact ").is_ok());
/// ```
pub fn parse_reference_kind(s: &str) -> Result<ReferenceKindChoice, String> {
    if s.trim().eq_ignore_ascii_case("exact") {
        return Ok(ReferenceKindChoice::Exact);
    }
    s.parse()
        .map(ReferenceKindChoice::Owsg)
        .map_err(|e: String| format!("{e}, or exact"))
}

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

// ---------------------------------------------------------------------------
// The ranges. Keep `Valid: <range>` in each option's help and the table in
// README.md ("Options and their valid ranges") in step.
// ---------------------------------------------------------------------------

/// `--threads`.
///
/// ```
/// use magfix_cli::opts::THREADS;
/// assert_eq!(THREADS.to_string(), "[1, 256]");
/// assert_eq!(THREADS.parse("1"), Ok(1));
/// assert_eq!(THREADS.parse("256"), Ok(256));
/// assert!(THREADS.parse("0").is_err());
/// assert!(THREADS.parse("257").is_err());
/// ```
pub const THREADS: Count<u16> = Count::new(1, 256, "");
/// `--batch-bytes` (hidden, tuning and tests): up to 1 GiB.
///
/// ```
/// use magfix_cli::opts::BATCH_BYTES;
/// assert_eq!(BATCH_BYTES.to_string(), "[1, 1073741824] bytes");
/// assert_eq!(BATCH_BYTES.parse("1"), Ok(1));
/// assert_eq!(BATCH_BYTES.parse("1073741824"), Ok(1073741824));
/// assert!(BATCH_BYTES.parse("0").is_err());
/// assert!(BATCH_BYTES.parse("1073741825").is_err());
/// ```
pub const BATCH_BYTES: Count<usize> = Count::new(1, 1 << 30, "bytes");

/// `--field-nt`: total field of the reference, what the Earth's main field
/// can be (22 000 to 67 000 nT at the surface) with a wide margin.
///
/// ```
/// use magfix_cli::opts::FIELD_NT;
/// assert_eq!(FIELD_NT.to_string(), "[1000, 100000] nT");
/// assert_eq!(FIELD_NT.parse("1000"), Ok(1000.0));
/// assert!(FIELD_NT.parse("500").is_err());
/// assert_eq!(FIELD_NT.parse("100000"), Ok(100000.0));
/// assert!(FIELD_NT.parse("100990").is_err());
/// ```
pub const FIELD_NT: Real = Real::closed(
    magfix::core::Reference::EARTH_TOTAL_NT.0,
    magfix::core::Reference::EARTH_TOTAL_NT.1,
    "nT",
);
/// `--dip-deg`.
///
/// ```
/// use magfix_cli::opts::DIP_DEG;
/// assert_eq!(DIP_DEG.to_string(), "[-90, 90] degrees");
/// assert_eq!(DIP_DEG.parse("-90"), Ok(-90.0));
/// assert!(DIP_DEG.parse("-91.8").is_err());
/// assert_eq!(DIP_DEG.parse("90"), Ok(90.0));
/// assert!(DIP_DEG.parse("91.8").is_err());
/// ```
pub const DIP_DEG: Real = Real::closed(-90.0, 90.0, "degrees");
/// `--declination-deg`.
///
/// ```
/// use magfix_cli::opts::DECLINATION_DEG;
/// assert_eq!(DECLINATION_DEG.to_string(), "[-180, 180] degrees");
/// assert_eq!(DECLINATION_DEG.parse("-180"), Ok(-180.0));
/// assert!(DECLINATION_DEG.parse("-183.6").is_err());
/// assert_eq!(DECLINATION_DEG.parse("180"), Ok(180.0));
/// assert!(DECLINATION_DEG.parse("183.6").is_err());
/// ```
pub const DECLINATION_DEG: Real = Real::closed(-180.0, 180.0, "degrees");
/// `--grid-convergence-deg`.
///
/// ```
/// use magfix_cli::opts::GRID_CONVERGENCE_DEG;
/// assert_eq!(GRID_CONVERGENCE_DEG.to_string(), "[-180, 180] degrees");
/// assert_eq!(GRID_CONVERGENCE_DEG.parse("-180"), Ok(-180.0));
/// assert!(GRID_CONVERGENCE_DEG.parse("-183.6").is_err());
/// assert_eq!(GRID_CONVERGENCE_DEG.parse("180"), Ok(180.0));
/// assert!(GRID_CONVERGENCE_DEG.parse("183.6").is_err());
/// ```
pub const GRID_CONVERGENCE_DEG: Real = Real::closed(-180.0, 180.0, "degrees");
/// `--lat`.
///
/// ```
/// use magfix_cli::opts::LAT_DEG;
/// assert_eq!(LAT_DEG.to_string(), "[-90, 90] degrees");
/// assert_eq!(LAT_DEG.parse("-90"), Ok(-90.0));
/// assert!(LAT_DEG.parse("-91.8").is_err());
/// assert_eq!(LAT_DEG.parse("90"), Ok(90.0));
/// assert!(LAT_DEG.parse("91.8").is_err());
/// ```
pub const LAT_DEG: Real = Real::closed(-90.0, 90.0, "degrees");
/// `--lon`.
///
/// ```
/// use magfix_cli::opts::LON_DEG;
/// assert_eq!(LON_DEG.to_string(), "[-180, 180] degrees");
/// assert_eq!(LON_DEG.parse("-180"), Ok(-180.0));
/// assert!(LON_DEG.parse("-183.6").is_err());
/// assert_eq!(LON_DEG.parse("180"), Ok(180.0));
/// assert!(LON_DEG.parse("183.6").is_err());
/// ```
pub const LON_DEG: Real = Real::closed(-180.0, 180.0, "degrees");
/// `--altitude-m`: the heights the geomagnetic models accept.
///
/// ```
/// use magfix_cli::opts::ALTITUDE_M;
/// assert_eq!(ALTITUDE_M.to_string(), "[-10000, 1000000] m");
/// assert_eq!(ALTITUDE_M.parse("-10000"), Ok(-10000.0));
/// assert!(ALTITUDE_M.parse("-20100").is_err());
/// assert_eq!(ALTITUDE_M.parse("1000000"), Ok(1000000.0));
/// assert!(ALTITUDE_M.parse("1010100").is_err());
/// ```
pub const ALTITUDE_M: Real = Real::closed(
    magfix::geomag::MIN_HEIGHT_M,
    magfix::geomag::MAX_HEIGHT_M,
    "m",
);

/// `--min-samples`.
///
/// ```
/// use magfix_cli::opts::MIN_SAMPLES;
/// assert_eq!(MIN_SAMPLES.to_string(), "[1, 100000]");
/// assert_eq!(MIN_SAMPLES.parse("1"), Ok(1));
/// assert_eq!(MIN_SAMPLES.parse("100000"), Ok(100000));
/// assert!(MIN_SAMPLES.parse("0").is_err());
/// assert!(MIN_SAMPLES.parse("100001").is_err());
/// ```
pub const MIN_SAMPLES: Count<usize> = Count::new(1, 100_000, "");
/// `--min-inc-deg`.
///
/// ```
/// use magfix_cli::opts::MIN_INC_DEG;
/// assert_eq!(MIN_INC_DEG.to_string(), "[0, 90) degrees");
/// assert_eq!(MIN_INC_DEG.parse("0"), Ok(0.0));
/// assert!(MIN_INC_DEG.parse("-0.9").is_err());
/// assert!(MIN_INC_DEG.parse("90").is_err());
/// ```
pub const MIN_INC_DEG: Real = Real::closed_open(0.0, 90.0, "degrees");
/// `--tol-g-mg`: up to 1 g.
///
/// ```
/// use magfix_cli::opts::TOL_G_MG;
/// assert_eq!(TOL_G_MG.to_string(), "(0, 1000] mg");
/// assert!(TOL_G_MG.parse("0").is_err());
/// assert_eq!(TOL_G_MG.parse("1000"), Ok(1000.0));
/// assert!(TOL_G_MG.parse("1010").is_err());
/// ```
pub const TOL_G_MG: Real = Real::open_closed(0.0, 1_000.0, "mg");
/// `--tol-b-nt`.
///
/// ```
/// use magfix_cli::opts::TOL_B_NT;
/// assert_eq!(TOL_B_NT.to_string(), "(0, 100000] nT");
/// assert!(TOL_B_NT.parse("0").is_err());
/// assert_eq!(TOL_B_NT.parse("100000"), Ok(100000.0));
/// assert!(TOL_B_NT.parse("101000").is_err());
/// ```
pub const TOL_B_NT: Real = Real::open_closed(0.0, 100_000.0, "nT");
/// `--tol-dip-deg`.
///
/// ```
/// use magfix_cli::opts::TOL_DIP_DEG;
/// assert_eq!(TOL_DIP_DEG.to_string(), "(0, 90] degrees");
/// assert!(TOL_DIP_DEG.parse("0").is_err());
/// assert_eq!(TOL_DIP_DEG.parse("90"), Ok(90.0));
/// assert!(TOL_DIP_DEG.parse("90.9").is_err());
/// ```
pub const TOL_DIP_DEG: Real = Real::open_closed(0.0, 90.0, "degrees");
/// `--xy-scale-sigma` (a fraction; the library checks the same range,
/// [`magfix::CorrectOptions::validate`]).
///
/// ```
/// use magfix_cli::opts::XY_SCALE_SIGMA;
/// assert_eq!(XY_SCALE_SIGMA.to_string(), "(0, 0.5]");
/// assert!(XY_SCALE_SIGMA.parse("0").is_err());
/// assert_eq!(XY_SCALE_SIGMA.parse("0.5"), Ok(0.5));
/// assert!(XY_SCALE_SIGMA.parse("0.505").is_err());
/// ```
pub const XY_SCALE_SIGMA: Real = Real::open_closed(0.0, 0.5, "");

/// `--reference-sigma-nt`: up to a fifth of the weakest field.
///
/// ```
/// use magfix_cli::opts::REFERENCE_SIGMA_NT;
/// assert_eq!(REFERENCE_SIGMA_NT.to_string(), "(0, 10000] nT");
/// assert!(REFERENCE_SIGMA_NT.parse("0").is_err());
/// assert_eq!(REFERENCE_SIGMA_NT.parse("10000"), Ok(10000.0));
/// assert!(REFERENCE_SIGMA_NT.parse("10100").is_err());
/// ```
pub const REFERENCE_SIGMA_NT: Real = Real::open_closed(0.0, 10_000.0, "nT");
/// `--reference-dip-sigma-deg`.
///
/// ```
/// use magfix_cli::opts::REFERENCE_SIGMA_DIP_DEG;
/// assert_eq!(REFERENCE_SIGMA_DIP_DEG.to_string(), "(0, 10] degrees");
/// assert!(REFERENCE_SIGMA_DIP_DEG.parse("0").is_err());
/// assert_eq!(REFERENCE_SIGMA_DIP_DEG.parse("10"), Ok(10.0));
/// assert!(REFERENCE_SIGMA_DIP_DEG.parse("10.1").is_err());
/// ```
pub const REFERENCE_SIGMA_DIP_DEG: Real = Real::open_closed(0.0, 10.0, "degrees");

/// `report --max-points`.
///
/// ```
/// use magfix_cli::opts::MAX_POINTS;
/// assert_eq!(MAX_POINTS.to_string(), "[100, 1000000]");
/// assert_eq!(MAX_POINTS.parse("100"), Ok(100));
/// assert_eq!(MAX_POINTS.parse("1000000"), Ok(1000000));
/// assert!(MAX_POINTS.parse("99").is_err());
/// assert!(MAX_POINTS.parse("1000001").is_err());
/// ```
pub const MAX_POINTS: Count<usize> = Count::new(100, 1_000_000, "");
/// `report --figure-groups`: at most the groups the summary table lists.
///
/// ```
/// use magfix_cli::opts::FIGURE_GROUPS;
/// assert_eq!(FIGURE_GROUPS.to_string(), "[0, 10000]");
/// assert_eq!(FIGURE_GROUPS.parse("0"), Ok(0));
/// assert_eq!(FIGURE_GROUPS.parse("10000"), Ok(10000));
/// assert!(FIGURE_GROUPS.parse("10001").is_err());
/// ```
pub const FIGURE_GROUPS: Count<usize> = Count::new(0, 10_000, "");

/// `simulate --seed`: any 64-bit value.
///
/// ```
/// use magfix_cli::opts::SEED;
/// assert_eq!(SEED.to_string(), "[0, 18446744073709551615]");
/// assert_eq!(SEED.parse("0"), Ok(0));
/// assert_eq!(SEED.parse("18446744073709551615"), Ok(18446744073709551615));
/// assert!(SEED.parse("18446744073709551616").is_err());
/// ```
pub const SEED: Count<u64> = Count::new(0, u64::MAX, "");
/// `simulate --field-nt`.
///
/// ```
/// use magfix_cli::opts::SIM_FIELD_NT;
/// assert_eq!(SIM_FIELD_NT.to_string(), "[1000, 100000] nT");
/// assert_eq!(SIM_FIELD_NT.parse("1000"), Ok(1000.0));
/// assert!(SIM_FIELD_NT.parse("500").is_err());
/// assert_eq!(SIM_FIELD_NT.parse("100000"), Ok(100000.0));
/// assert!(SIM_FIELD_NT.parse("100990").is_err());
/// ```
pub const SIM_FIELD_NT: Real = Real::closed(sim::FIELD_NT.0, sim::FIELD_NT.1, "nT");
/// `simulate --dip-deg`.
///
/// ```
/// use magfix_cli::opts::SIM_DIP_DEG;
/// assert_eq!(SIM_DIP_DEG.to_string(), "[-90, 90] degrees");
/// assert_eq!(SIM_DIP_DEG.parse("-90"), Ok(-90.0));
/// assert!(SIM_DIP_DEG.parse("-91.8").is_err());
/// assert_eq!(SIM_DIP_DEG.parse("90"), Ok(90.0));
/// assert!(SIM_DIP_DEG.parse("91.8").is_err());
/// ```
pub const SIM_DIP_DEG: Real = Real::closed(-90.0, 90.0, "degrees");
/// `--hard-iron-nt`, `--disturbed-ned-nt`: each component.
///
/// ```
/// use magfix_cli::opts::HARD_IRON_NT;
/// assert_eq!(HARD_IRON_NT.to_string(), "3 numbers, each [-100000, 100000] nT");
/// assert_eq!(HARD_IRON_NT.parse("-100000,-100000,-100000"), Ok([-100000.0; 3]));
/// assert!(HARD_IRON_NT.parse("-100000,-100000,102000").is_err());
/// ```
pub const HARD_IRON_NT: RealList<3> = RealList {
    each: Real::closed(-sim::MAX_OFFSET_NT, sim::MAX_OFFSET_NT, "nT"),
    ordered: false,
};
/// `--disturbed-ned-nt`.
///
/// ```
/// use magfix_cli::opts::DISTURBED_NED_NT;
/// assert_eq!(DISTURBED_NED_NT.to_string(), "3 numbers, each [-100000, 100000] nT");
/// assert_eq!(DISTURBED_NED_NT.parse("-100000,-100000,-100000"), Ok([-100000.0; 3]));
/// assert!(DISTURBED_NED_NT.parse("-100000,-100000,102000").is_err());
/// ```
pub const DISTURBED_NED_NT: RealList<3> = HARD_IRON_NT;
/// `simulate rotation --earth-field-nt`.
///
/// ```
/// use magfix_cli::opts::EARTH_FIELD_NT;
/// assert_eq!(EARTH_FIELD_NT.to_string(), "3 numbers, each [-100000, 100000] nT");
/// assert_eq!(EARTH_FIELD_NT.parse("-100000,-100000,-100000"), Ok([-100000.0; 3]));
/// assert!(EARTH_FIELD_NT.parse("-100000,-100000,102000").is_err());
/// ```
pub const EARTH_FIELD_NT: RealList<3> = HARD_IRON_NT;
/// `--hard-iron-radial-max-nt`.
///
/// ```
/// use magfix_cli::opts::HARD_IRON_RADIAL_MAX_NT;
/// assert_eq!(HARD_IRON_RADIAL_MAX_NT.to_string(), "[0, 100000] nT");
/// assert_eq!(HARD_IRON_RADIAL_MAX_NT.parse("0"), Ok(0.0));
/// assert!(HARD_IRON_RADIAL_MAX_NT.parse("-1000").is_err());
/// assert_eq!(HARD_IRON_RADIAL_MAX_NT.parse("100000"), Ok(100000.0));
/// assert!(HARD_IRON_RADIAL_MAX_NT.parse("101000").is_err());
/// ```
pub const HARD_IRON_RADIAL_MAX_NT: Real = Real::closed(0.0, sim::MAX_OFFSET_NT, "nT");
/// `--hard-iron-axial-range-nt`.
///
/// ```
/// use magfix_cli::opts::HARD_IRON_AXIAL_RANGE_NT;
/// assert_eq!(HARD_IRON_AXIAL_RANGE_NT.to_string(), "2 numbers, each [-100000, 100000] nT, MIN <= MAX");
/// assert_eq!(HARD_IRON_AXIAL_RANGE_NT.parse("-100000,-100000"), Ok([-100000.0; 2]));
/// assert!(HARD_IRON_AXIAL_RANGE_NT.parse("-100000,102000").is_err());
/// ```
pub const HARD_IRON_AXIAL_RANGE_NT: RealList<2> = RealList {
    each: Real::closed(-sim::MAX_OFFSET_NT, sim::MAX_OFFSET_NT, "nT"),
    ordered: true,
};
/// `--soft-iron-scale`.
///
/// ```
/// use magfix_cli::opts::SOFT_IRON_SCALE;
/// assert_eq!(SOFT_IRON_SCALE.to_string(), "2 numbers, each [0.5, 2]");
/// assert_eq!(SOFT_IRON_SCALE.parse("0.5,0.5"), Ok([0.5; 2]));
/// assert!(SOFT_IRON_SCALE.parse("0.5,2.015").is_err());
/// ```
pub const SOFT_IRON_SCALE: RealList<2> = RealList {
    each: Real::closed(sim::SOFT_IRON_SCALE.0, sim::SOFT_IRON_SCALE.1, ""),
    ordered: false,
};
/// `--soft-iron-cross`.
///
/// ```
/// use magfix_cli::opts::SOFT_IRON_CROSS;
/// assert_eq!(SOFT_IRON_CROSS.to_string(), "[-0.5, 0.5]");
/// assert_eq!(SOFT_IRON_CROSS.parse("-0.5"), Ok(-0.5));
/// assert!(SOFT_IRON_CROSS.parse("-0.51").is_err());
/// assert_eq!(SOFT_IRON_CROSS.parse("0.5"), Ok(0.5));
/// assert!(SOFT_IRON_CROSS.parse("0.51").is_err());
/// ```
pub const SOFT_IRON_CROSS: Real =
    Real::closed(-sim::MAX_SOFT_IRON_CROSS, sim::MAX_SOFT_IRON_CROSS, "");
/// `--noise-nt`.
///
/// ```
/// use magfix_cli::opts::NOISE_NT;
/// assert_eq!(NOISE_NT.to_string(), "[0, 10000] nT");
/// assert_eq!(NOISE_NT.parse("0"), Ok(0.0));
/// assert!(NOISE_NT.parse("-100").is_err());
/// assert_eq!(NOISE_NT.parse("10000"), Ok(10000.0));
/// assert!(NOISE_NT.parse("10100").is_err());
/// ```
pub const NOISE_NT: Real = Real::closed(0.0, sim::MAX_NOISE_NT, "nT");
/// `--noise-g`.
///
/// ```
/// use magfix_cli::opts::NOISE_G;
/// assert_eq!(NOISE_G.to_string(), "[0, 0.1] g");
/// assert_eq!(NOISE_G.parse("0"), Ok(0.0));
/// assert!(NOISE_G.parse("-0.001").is_err());
/// assert_eq!(NOISE_G.parse("0.1"), Ok(0.1));
/// assert!(NOISE_G.parse("0.101").is_err());
/// ```
pub const NOISE_G: Real = Real::closed(0.0, sim::MAX_NOISE_G, "g");
/// `--spike-fraction`.
///
/// ```
/// use magfix_cli::opts::SPIKE_FRACTION;
/// assert_eq!(SPIKE_FRACTION.to_string(), "[0, 1]");
/// assert_eq!(SPIKE_FRACTION.parse("0"), Ok(0.0));
/// assert!(SPIKE_FRACTION.parse("-0.01").is_err());
/// assert_eq!(SPIKE_FRACTION.parse("1"), Ok(1.0));
/// assert!(SPIKE_FRACTION.parse("1.01").is_err());
/// ```
pub const SPIKE_FRACTION: Real = Real::closed(0.0, 1.0, "");
/// `--spike-nt`, `--burst-nt`.
///
/// ```
/// use magfix_cli::opts::SPIKE_NT;
/// assert_eq!(SPIKE_NT.to_string(), "2 numbers, each [0, 100000] nT, MIN <= MAX");
/// assert_eq!(SPIKE_NT.parse("0,0"), Ok([0.0; 2]));
/// assert!(SPIKE_NT.parse("0,101000").is_err());
/// ```
pub const SPIKE_NT: RealList<2> = RealList {
    each: Real::closed(0.0, sim::MAX_OFFSET_NT, "nT"),
    ordered: true,
};
/// `--burst-nt`.
///
/// ```
/// use magfix_cli::opts::BURST_NT;
/// assert_eq!(BURST_NT.to_string(), "2 numbers, each [0, 100000] nT, MIN <= MAX");
/// assert_eq!(BURST_NT.parse("0,0"), Ok([0.0; 2]));
/// assert!(BURST_NT.parse("0,101000").is_err());
/// ```
pub const BURST_NT: RealList<2> = SPIKE_NT;
/// `--bursts` (and bursts × burst length at most the rows).
///
/// ```
/// use magfix_cli::opts::BURSTS;
/// assert_eq!(BURSTS.to_string(), "[0, 2000000]");
/// assert_eq!(BURSTS.parse("0"), Ok(0));
/// assert_eq!(BURSTS.parse("2000000"), Ok(2000000));
/// assert!(BURSTS.parse("2000001").is_err());
/// ```
pub const BURSTS: Count<usize> = Count::new(0, MAX_ROWS as u64, "");
/// `--burst-len`.
///
/// ```
/// use magfix_cli::opts::BURST_LEN;
/// assert_eq!(BURST_LEN.to_string(), "[1, 2000000] samples");
/// assert_eq!(BURST_LEN.parse("1"), Ok(1));
/// assert_eq!(BURST_LEN.parse("2000000"), Ok(2000000));
/// assert!(BURST_LEN.parse("0").is_err());
/// assert!(BURST_LEN.parse("2000001").is_err());
/// ```
pub const BURST_LEN: Count<usize> = Count::new(1, MAX_ROWS as u64, "samples");
/// `rotation --inc-deg`.
///
/// ```
/// use magfix_cli::opts::SIM_INC_DEG;
/// assert_eq!(SIM_INC_DEG.to_string(), "(0, 180) degrees");
/// assert!(SIM_INC_DEG.parse("0").is_err());
/// assert!(SIM_INC_DEG.parse("180").is_err());
/// ```
pub const SIM_INC_DEG: Real = Real::open(0.0, 180.0, "degrees");
/// `rotation --azimuths-deg`, each.
///
/// ```
/// use magfix_cli::opts::SIM_AZIMUTH_DEG;
/// assert_eq!(SIM_AZIMUTH_DEG.to_string(), "[0, 360) degrees");
/// assert_eq!(SIM_AZIMUTH_DEG.parse("0"), Ok(0.0));
/// assert!(SIM_AZIMUTH_DEG.parse("-3.6").is_err());
/// assert!(SIM_AZIMUTH_DEG.parse("360").is_err());
/// ```
pub const SIM_AZIMUTH_DEG: Real = Real::closed_open(0.0, 360.0, "degrees");
/// `rotation --toolface-step-deg` (and the rows at most [`MAX_ROWS`]).
///
/// ```
/// use magfix_cli::opts::TOOLFACE_STEP_DEG;
/// assert_eq!(TOOLFACE_STEP_DEG.to_string(), "(0, 360] degrees");
/// assert!(TOOLFACE_STEP_DEG.parse("0").is_err());
/// assert_eq!(TOOLFACE_STEP_DEG.parse("360"), Ok(360.0));
/// assert!(TOOLFACE_STEP_DEG.parse("363.6").is_err());
/// ```
pub const TOOLFACE_STEP_DEG: Real = Real::open_closed(0.0, 360.0, "degrees");
/// `rotation --toolface-start-deg`.
///
/// ```
/// use magfix_cli::opts::TOOLFACE_START_DEG;
/// assert_eq!(TOOLFACE_START_DEG.to_string(), "[-360, 360] degrees");
/// assert_eq!(TOOLFACE_START_DEG.parse("-360"), Ok(-360.0));
/// assert!(TOOLFACE_START_DEG.parse("-367.2").is_err());
/// assert_eq!(TOOLFACE_START_DEG.parse("360"), Ok(360.0));
/// assert!(TOOLFACE_START_DEG.parse("367.2").is_err());
/// ```
pub const TOOLFACE_START_DEG: Real = Real::closed(-360.0, 360.0, "degrees");
/// `rotation --samples-per-station`.
///
/// ```
/// use magfix_cli::opts::SAMPLES_PER_STATION;
/// assert_eq!(SAMPLES_PER_STATION.to_string(), "[1, 2000000]");
/// assert_eq!(SAMPLES_PER_STATION.parse("1"), Ok(1));
/// assert_eq!(SAMPLES_PER_STATION.parse("2000000"), Ok(2000000));
/// assert!(SAMPLES_PER_STATION.parse("0").is_err());
/// assert!(SAMPLES_PER_STATION.parse("2000001").is_err());
/// ```
pub const SAMPLES_PER_STATION: Count<usize> = Count::new(1, MAX_ROWS as u64, "");
/// `well --stations`.
///
/// ```
/// use magfix_cli::opts::STATIONS;
/// assert_eq!(STATIONS.to_string(), "[1, 2000000]");
/// assert_eq!(STATIONS.parse("1"), Ok(1));
/// assert_eq!(STATIONS.parse("2000000"), Ok(2000000));
/// assert!(STATIONS.parse("0").is_err());
/// assert!(STATIONS.parse("2000001").is_err());
/// ```
pub const STATIONS: Count<usize> = Count::new(1, MAX_ROWS as u64, "");
/// `well --runs` (and at most the stations).
///
/// ```
/// use magfix_cli::opts::RUNS;
/// assert_eq!(RUNS.to_string(), "[1, 2000000]");
/// assert_eq!(RUNS.parse("1"), Ok(1));
/// assert_eq!(RUNS.parse("2000000"), Ok(2000000));
/// assert!(RUNS.parse("0").is_err());
/// assert!(RUNS.parse("2000001").is_err());
/// ```
pub const RUNS: Count<usize> = Count::new(1, MAX_ROWS as u64, "");
/// `well --md-start-m`.
///
/// ```
/// use magfix_cli::opts::MD_START_M;
/// assert_eq!(MD_START_M.to_string(), "[0, 100000] m");
/// assert_eq!(MD_START_M.parse("0"), Ok(0.0));
/// assert!(MD_START_M.parse("-1000").is_err());
/// assert_eq!(MD_START_M.parse("100000"), Ok(100000.0));
/// assert!(MD_START_M.parse("101000").is_err());
/// ```
pub const MD_START_M: Real = Real::closed(0.0, sim::MAX_MD_M, "m");
/// `well --md-step-m`.
///
/// ```
/// use magfix_cli::opts::MD_STEP_M;
/// assert_eq!(MD_STEP_M.to_string(), "(0, 1000] m");
/// assert!(MD_STEP_M.parse("0").is_err());
/// assert_eq!(MD_STEP_M.parse("1000"), Ok(1000.0));
/// assert!(MD_STEP_M.parse("1010").is_err());
/// ```
pub const MD_STEP_M: Real = Real::open_closed(0.0, sim::MAX_MD_STEP_M, "m");
/// `well --start-inc-deg`, `--max-inc-deg`.
///
/// ```
/// use magfix_cli::opts::WELL_INC_DEG;
/// assert_eq!(WELL_INC_DEG.to_string(), "[0, 180] degrees");
/// assert_eq!(WELL_INC_DEG.parse("0"), Ok(0.0));
/// assert!(WELL_INC_DEG.parse("-1.8").is_err());
/// assert_eq!(WELL_INC_DEG.parse("180"), Ok(180.0));
/// assert!(WELL_INC_DEG.parse("181.8").is_err());
/// ```
pub const WELL_INC_DEG: Real = Real::closed(0.0, 180.0, "degrees");
/// `well --build-deg-per-30m`, `--turn-deg-per-30m`.
///
/// ```
/// use magfix_cli::opts::RATE_DEG_PER_30M;
/// assert_eq!(RATE_DEG_PER_30M.to_string(), "[-30, 30] degrees per 30 m");
/// assert_eq!(RATE_DEG_PER_30M.parse("-30"), Ok(-30.0));
/// assert!(RATE_DEG_PER_30M.parse("-30.6").is_err());
/// assert_eq!(RATE_DEG_PER_30M.parse("30"), Ok(30.0));
/// assert!(RATE_DEG_PER_30M.parse("30.6").is_err());
/// ```
pub const RATE_DEG_PER_30M: Real = Real::closed(
    -sim::MAX_RATE_DEG_PER_30M,
    sim::MAX_RATE_DEG_PER_30M,
    "degrees per 30 m",
);
/// `well --start-azi-deg`.
///
/// ```
/// use magfix_cli::opts::WELL_AZIMUTH_DEG;
/// assert_eq!(WELL_AZIMUTH_DEG.to_string(), "[0, 360) degrees");
/// assert_eq!(WELL_AZIMUTH_DEG.parse("0"), Ok(0.0));
/// assert!(WELL_AZIMUTH_DEG.parse("-3.6").is_err());
/// assert!(WELL_AZIMUTH_DEG.parse("360").is_err());
/// ```
pub const WELL_AZIMUTH_DEG: Real = Real::closed_open(0.0, 360.0, "degrees");
/// `well --disturbed-stations`, `--disturbed-start` (within the stations).
///
/// ```
/// use magfix_cli::opts::DISTURBED_STATIONS;
/// assert_eq!(DISTURBED_STATIONS.to_string(), "[0, 2000000]");
/// assert_eq!(DISTURBED_STATIONS.parse("0"), Ok(0));
/// assert_eq!(DISTURBED_STATIONS.parse("2000000"), Ok(2000000));
/// assert!(DISTURBED_STATIONS.parse("2000001").is_err());
/// ```
pub const DISTURBED_STATIONS: Count<usize> = Count::new(0, MAX_ROWS as u64, "");

// `magfix survey`.

/// `survey --gravity-mps2`: the Earth's gravity anywhere a well is drilled
/// (9.78 at the equator to 9.83 m/s² at the poles), with a margin.
///
/// ```
/// use magfix_cli::opts::GRAVITY_MPS2;
/// assert_eq!(GRAVITY_MPS2.to_string(), "[9.7, 9.9] m/s^2");
/// assert_eq!(GRAVITY_MPS2.parse("9.7"), Ok(9.7));
/// assert!(GRAVITY_MPS2.parse("4.85").is_err());
/// assert_eq!(GRAVITY_MPS2.parse("9.9"), Ok(9.9));
/// assert!(GRAVITY_MPS2.parse("9.902").is_err());
/// ```
pub const GRAVITY_MPS2: Real = Real::closed(9.7, 9.9, "m/s^2");
/// `survey --tie-on MD,TVD,N,E`, each, in the survey's length unit.
///
/// ```
/// use magfix_cli::opts::TIE_ON;
/// assert_eq!(TIE_ON.to_string(), "4 numbers, each [-1000000, 1000000] (survey length unit)");
/// assert_eq!(TIE_ON.parse("-1000000,-1000000,-1000000,-1000000"), Ok([-1000000.0; 4]));
/// assert!(TIE_ON.parse("-1000000,-1000000,-1000000,1020000").is_err());
/// ```
pub const TIE_ON: RealList<4> = RealList {
    each: Real::closed(-1.0e6, 1.0e6, "(survey length unit)"),
    ordered: false,
};
/// `survey --vs-azimuth-deg`.
///
/// ```
/// use magfix_cli::opts::VS_AZIMUTH_DEG;
/// assert_eq!(VS_AZIMUTH_DEG.to_string(), "[0, 360) degrees");
/// assert_eq!(VS_AZIMUTH_DEG.parse("0"), Ok(0.0));
/// assert!(VS_AZIMUTH_DEG.parse("-3.6").is_err());
/// assert!(VS_AZIMUTH_DEG.parse("360").is_err());
/// ```
pub const VS_AZIMUTH_DEG: Real = Real::closed_open(0.0, 360.0, "degrees");
/// `survey --sigma` and `report --sigma`: the ellipses' number of standard deviations.
///
/// ```
/// use magfix_cli::opts::SIGMA;
/// assert_eq!(SIGMA.to_string(), "(0, 10]");
/// assert!(SIGMA.parse("0").is_err());
/// assert_eq!(SIGMA.parse("10"), Ok(10.0));
/// assert!(SIGMA.parse("10.1").is_err());
/// ```
pub const SIGMA: Real = Real::open_closed(0.0, 10.0, "");
