//! Number parsing of plain decimals: a SWAR fast path for up to eight
//! digits at a time, exact where std's parser is; everything else goes to
//! std's `f64::from_str`.

use super::error::{InputError, shorten};
use super::scan::eq_bytes;

/// Exact powers of ten representable in an f64 (10^22 is the largest).
const POW10_F64: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a plain decimal (`[+-]digits[.digits]`, no exponent) whose digits
/// form an integer m ≤ 2^53 with at most 22 decimals: the value is then
/// m / 10^k with both operands exact, and one IEEE division rounds it
/// correctly (Clinger's fast path) — the same f64 as `str::parse`. Returns
/// `None` for anything else, which the caller hands to `str::parse`.
///
/// Digits are read eight at a time (SWAR) when the number is 8 to 16 bytes
/// long with at most 8 digits on either side of the point — the common form
/// of survey readings — and one at a time otherwise; both give the same
/// mantissa and count of decimals.
#[inline]
pub(super) fn parse_plain_decimal(b: &[u8]) -> Option<f64> {
    let (neg, s) = match b.first()? {
        b'-' => (true, &b[1..]),
        b'+' => (false, &b[1..]),
        _ => (false, b),
    };
    let (mant, decimals) = match plain_digits_swar(s) {
        Some(md) => md,
        None => plain_digits(s)?,
    };
    if mant > 1 << 53 {
        return None;
    }
    let v = mant as f64 / *POW10_F64.get(decimals)?;
    Some(if neg { -v } else { v })
}

/// Exact powers of ten up to 10^8 as integers.
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// `true` when all eight bytes of `w` are ASCII digits.
#[inline(always)]
fn eight_digits(w: u64) -> bool {
    const F0: u64 = 0xf0f0_f0f0_f0f0_f0f0;
    (w & F0) | (((w.wrapping_add(0x0606_0606_0606_0606)) & F0) >> 4) == 0x3333_3333_3333_3333
}

/// The value of eight ASCII digits, the first in the lowest byte.
#[inline(always)]
fn eight_digits_value(w: u64) -> u64 {
    const MASK: u64 = 0x0000_00ff_0000_00ff;
    const MUL1: u64 = 100 + (1_000_000 << 32);
    const MUL2: u64 = 1 + (10_000 << 32);
    let v = w.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    (v & MASK)
        .wrapping_mul(MUL1)
        .wrapping_add(((v >> 16) & MASK).wrapping_mul(MUL2))
        >> 32
}

/// Mantissa and count of decimals of `digits[.digits]` (the sign taken off),
/// read eight bytes at a time; `None` when `s` is not of that fast form (the
/// caller then uses [`plain_digits`], which also refuses what is invalid).
#[inline]
pub(super) fn plain_digits_swar(s: &[u8]) -> Option<(u64, usize)> {
    const ZEROS: u64 = 0x3030_3030_3030_3030;
    let len = s.len();
    if !(8..=16).contains(&len) {
        return None;
    }
    let head = u64::from_le_bytes(s.get(..8)?.try_into().ok()?);
    let tail = u64::from_le_bytes(s.get(len - 8..)?.try_into().ok()?);
    // The point: the first in `head`, else in `tail` (a second one is not a
    // digit and fails the checks below).
    let in_head = eq_bytes(head, b'.');
    let dot = if in_head != 0 {
        (in_head.trailing_zeros() / 8) as usize
    } else {
        let in_tail = eq_bytes(tail, b'.');
        if in_tail == 0 {
            return None;
        }
        len - 8 + (in_tail.trailing_zeros() / 8) as usize
    };
    let (int, frac) = (dot, len - dot - 1);
    if int > 8 || frac > 8 {
        return None;
    }
    // Right-align each run of digits in a word of eight, '0'-filled.
    let fill = |k: usize| if k == 0 { 0 } else { u64::MAX >> (64 - 8 * k) };
    let hi = match int {
        0 => ZEROS,
        k => (head << (8 * (8 - k))) | (ZEROS & fill(8 - k)),
    };
    let lo = (tail & !fill(8 - frac)) | (ZEROS & fill(8 - frac));
    if !eight_digits(hi) || !eight_digits(lo) || int + frac == 0 {
        return None;
    }
    let mant = eight_digits_value(hi) * POW10_U64[frac] + eight_digits_value(lo);
    Some((mant, frac))
}

/// Mantissa and count of decimals of `digits[.digits]` (the sign taken off)
/// with 1 to 19 digits in all; `None` for anything else.
#[inline]
pub(super) fn plain_digits(s: &[u8]) -> Option<(u64, usize)> {
    let mut mant: u64 = 0;
    let mut i = 0;
    // Wrapping: more than 19 digits (which could overflow) are refused below.
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        mant = mant.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    let int_digits = i;
    let mut decimals = 0;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let f0 = i;
        while let Some(&c) = s.get(i) {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            mant = mant.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        decimals = i - f0;
    }
    let n = int_digits + decimals;
    if i != s.len() || n == 0 || n > 19 {
        return None;
    }
    Some((mant, decimals))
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
    if let Some(v) = parse_plain_decimal(f) {
        return Ok(v);
    }
    number_slow(f, line, field, || column.to_string())
}

/// A cell that is not a plain short decimal (`f` trimmed): the general
/// parse, and the errors.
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
