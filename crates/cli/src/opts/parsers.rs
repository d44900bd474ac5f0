//! The range types and the clap value parsers that enforce them.

use clap::builder::TypedValueParser;
use clap::{Arg, Command};
use magfix::EpsChoice;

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
