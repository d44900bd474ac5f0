//! Number parsing of cells: `fast-float2` for finite numbers (the
//! algorithm std's parser is built on, without its UTF-8 check); std's
//! `f64::from_str` for everything else and the errors.

use super::error::{InputError, shorten};

/// The value of a cell (`f`, trimmed) that is a finite number; `None` for
/// anything else, which the caller hands to [`number_slow`] (std decides
/// what else it is and the error). fast-float2 reads std's grammar and
/// rounds correctly, so the value is the same f64 as `str::parse` gives
/// (tested against std on hand-picked and random strings, both ways).
#[inline]
pub(super) fn parse_finite(f: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(f)
        .ok()
        .filter(|v| v.is_finite())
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
    if let Some(v) = parse_finite(f) {
        return Ok(v);
    }
    number_slow(f, line, field, || column.to_string())
}

/// A cell that is not a finite number by [`parse_finite`] (`f` trimmed):
/// std's parse, and the errors.
#[cold]
#[inline(never)]
pub(super) fn number_slow(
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
