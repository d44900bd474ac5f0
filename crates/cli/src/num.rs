//! Fast fixed-point number formatting for the CSV writers.
//!
//! [`push_fixed`] appends a number with a fixed count of decimals to a byte
//! buffer. It gives exactly the digits of `format!("{:.N}", x)` — the exact
//! binary value rounded half-to-even — for every finite `|x| < 2^63`,
//! with one deliberate difference: **a value that rounds to
//! zero is written without a sign** (`-0.000000` becomes `0.000000`), because
//! a "negative zero" toolface or bias in a survey file only confuses readers
//! and text comparisons. Larger magnitudes and more than 9 decimals fall
//! back to `format!` (with the same sign rule). **Non-finite values are
//! refused** ([`NotFinite`]): nothing is written, and no magfix output ever
//! holds `NaN` or `inf`.
//!
//! How it is fast (the output rows of `magfix correct` are mostly digits):
//! rounding is exact integer arithmetic on the bits of `x` (one 64×64→128
//! multiplication for `|x| ≥ 2^-11`); integer parts below 10^8 and up to 7
//! decimals are converted 8 digits at a time in one word (SWAR) and stored
//! as whole words, with no loop or branch on the digit count; and
//! `output::push_row` writes all numeric cells of a row into one window
//! reserved for the row (`RowCells`), falling back to cell-by-cell writing
//! only for a row holding a value the fast path does not cover.
//!
//! ```
//! use magfix_cli::num::push_fixed;
//! let mut out = Vec::new();
//! push_fixed(&mut out, -12.3456789, 3);
//! out.push(b' ');
//! push_fixed(&mut out, -1e-9, 6);
//! assert_eq!(out, b"-12.346 0.000000");
//! ```

use std::io::Write as _;

/// A value that is not a finite number (NaN, ±infinity) reached the
/// formatter, which refuses to write it.
///
/// ```
/// use magfix_cli::num::{push_fixed, NotFinite};
/// let mut out = b"x=".to_vec();
/// assert_eq!(push_fixed(&mut out, f64::NAN, 3), Err(NotFinite));
/// assert_eq!(push_fixed(&mut out, f64::NEG_INFINITY, 3), Err(NotFinite));
/// assert_eq!(out, b"x="); // nothing written
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("not a finite number")]
pub struct NotFinite;

/// Largest count of decimals the fast path handles (`2^64 · 10^9 < 2^128`,
/// and 9 decimals of a `u64` fraction fit its 31-byte window).
const MAX_FAST_DECIMALS: usize = 9;

/// Two-digit lookup table "00".."99".
const DIGITS2: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// `10^k` for `k` in `0..=19`: every power of ten a `u64` holds.
const POW10_U64: [u64; 20] = {
    let mut t = [1u64; 20];
    let mut k = 1;
    while k < 20 {
        t[k] = t[k - 1] * 10;
        k += 1;
    }
    t
};

/// The rounded value `sign · (int + frac / 10^decimals)` of a finite `x`,
/// exactly as `format!` rounds (half to even on the exact binary value).
/// `None` when `x` is not finite, its integer part does not fit in a `u64`,
/// or `decimals` exceeds the fast path.
///
/// With `|x| = m · 2^-s`, the fractional bits are aligned as a 64-bit binary
/// fraction `F` (exact for `s < 64`, i.e. `|x| ≥ 2^-11`), so one 64×64→128
/// multiplication `F · 10^decimals` gives the truncated decimals in its high
/// word and the exact remainder, against a half of `2^63`, in its low word.
#[inline(always)]
fn fixed_parts(x: f64, decimals: usize) -> Option<(bool, u64, u64)> {
    if decimals > MAX_FAST_DECIMALS {
        return None;
    }
    let bits = x.to_bits();
    let neg = bits >> 63 == 1;
    let exp_bits = ((bits >> 52) & 0x7ff) as i32;
    // exp_bits 0 (zero, subnormals) gives s = 1075 here: the tiny path.
    let s = 1075 - exp_bits;
    if !(1..64).contains(&s) {
        return fixed_parts_wide(neg, bits, exp_bits, decimals);
    }
    let m = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    let pow = POW10_U64[decimals];
    let int = m >> s;
    // The fraction bits, left-aligned: |x| - int = f / 2^64 exactly.
    let f = m << (64 - s);
    let wide = u128::from(f) * u128::from(pow);
    let (mut q, rem) = ((wide >> 64) as u64, wide as u64);
    const HALF: u64 = 1 << 63;
    let last_odd = if decimals == 0 { int & 1 } else { q & 1 } == 1;
    q += u64::from(rem > HALF || (rem == HALF && last_odd));
    // q == pow: the decimals carried into the integer part.
    Some(if q == pow {
        (neg, int + 1, 0)
    } else {
        (neg, int, q)
    })
}

/// [`fixed_parts`] for integers (`s ≤ 0`), tiny values (`|x| < 2^-11`,
/// subnormals and zero included) and non-finite values.
#[inline(never)]
fn fixed_parts_wide(
    neg: bool,
    bits: u64,
    exp_bits: i32,
    decimals: usize,
) -> Option<(bool, u64, u64)> {
    if exp_bits == 0x7ff {
        return None;
    }
    let frac_bits = bits & ((1u64 << 52) - 1);
    // |x| = m · 2^e exactly.
    let (m, e) = if exp_bits == 0 {
        (frac_bits, -1074)
    } else {
        (frac_bits | (1u64 << 52), exp_bits - 1075)
    };
    if e >= 0 {
        // An integer; m < 2^53, so m << e fits a u64 while e <= 10.
        if e > 10 {
            return None;
        }
        return Some((neg, m << e, 0));
    }
    let s = (-e) as u32;
    if s >= 128 {
        // |x| < 2^53 · 2^-128: rounds to zero for any decimals <= 9.
        return Some((neg, 0, 0));
    }
    // Here s >= 64: no integer part, and the exact product m · 10^decimals
    // (< 2^83) is compared against half of 2^s.
    let scaled = u128::from(m) * u128::from(POW10_U64[decimals]);
    let mut q = (scaled >> s) as u64;
    let rem = scaled & ((1u128 << s) - 1);
    let half = 1u128 << (s - 1);
    // decimals == 0: the last digit is the integer part, 0, even.
    let last_odd = decimals > 0 && q & 1 == 1;
    if rem > half || (rem == half && last_odd) {
        q += 1;
    }
    Some(if q == POW10_U64[decimals] {
        (neg, 1, 0)
    } else {
        (neg, 0, q)
    })
}

/// Width of the stack buffer one number is built in: sign, 20 integer
/// digits, point and 9 decimals fit.
const NUM_BUF: usize = 32;

/// The two ASCII digits of `d < 100`.
#[inline(always)]
fn pair(d: u64) -> [u8; 2] {
    let i = (d as usize % 100) * 2;
    [DIGITS2[i], DIGITS2[i + 1]]
}

/// The count of decimal digits of `v` (1 for 0), without a loop or
/// division: the binary length gives the answer to within one.
#[inline(always)]
fn digit_count(v: u64) -> usize {
    let lg2 = 63 - (v | 1).leading_zeros() as usize;
    // floor(lg2 · log10 2), exact for lg2 < 64; 10^(guess + 1) <= 10^19.
    let guess = (lg2 * 1233) >> 12;
    guess + 1 + usize::from(v >= POW10_U64[(guess + 1) % 20])
}

/// Writes the last `nd` digits of `v` to `buf[at..at + nd]`, zero padded,
/// two digits a step from the right. (Indices are reduced modulo the buffer
/// width, a no-op as numbers are at most 31 bytes, so no bounds checks are
/// emitted.)
#[inline(always)]
fn write_int(buf: &mut [u8; NUM_BUF], at: usize, nd: usize, mut v: u64) {
    let mut i = at + nd;
    while i >= at + 2 {
        i -= 2;
        let p = pair(v % 100);
        v /= 100;
        buf[i % NUM_BUF] = p[0];
        buf[(i + 1) % NUM_BUF] = p[1];
    }
    if i > at {
        buf[(i - 1) % NUM_BUF] = b'0' + (v % 10) as u8;
    }
}

/// Appends `NUM_BUF` zero bytes (a constant-size store the compiler
/// inlines) and returns them, for a number to be written straight into the
/// output; the caller truncates the unused rest. Writing in place avoids
/// both a variable-length copy per number and the store-to-load stall of
/// copying a freshly written stack buffer.
#[inline(always)]
fn window(out: &mut Vec<u8>) -> Option<&mut [u8; NUM_BUF]> {
    let start = out.len();
    out.extend_from_slice(&[0u8; NUM_BUF]);
    out.get_mut(start..)
        .and_then(|s| <&mut [u8; NUM_BUF]>::try_from(s).ok())
}

/// The 8 decimal digits of `v < 10^8`, zero padded, as byte values 0..=9
/// in one word, most significant digit in the lowest byte (so that
/// `to_le_bytes` gives them in reading order). SWAR: the word is split into
/// two 32-bit lanes (`v / 10^4`, `v % 10^4`), each lane into two 16-bit
/// lanes (`/ 100`, `% 100`), each of those into two bytes (`/ 10`, `% 10`),
/// with the divisions done as multiply-shifts that are exact in range
/// (`⌊n · 10486 / 2^20⌋ = ⌊n / 100⌋` for `n < 10^4`, `⌊n · 103 / 2^10⌋ =
/// ⌊n / 10⌋` for `n < 100`) and never carry across lanes.
#[inline(always)]
fn swar8(v: u64) -> u64 {
    let x = (v / 10_000) | ((v % 10_000) << 32);
    let hundreds = ((x * 10_486) >> 20) & 0x0000_007f_0000_007f;
    let x = ((x - hundreds * 100) << 16) | hundreds;
    let tens = ((x * 103) >> 10) & 0x000f_000f_000f_000f;
    ((x - tens * 10) << 8) | tens
}

/// Eight ASCII `'0'`s in a word: `swar8(v) | ASCII_ZEROS` is text.
const ASCII_ZEROS: u64 = 0x3030_3030_3030_3030;

/// Stores the 8 bytes of `w` (little-endian) at `buf[at..at + 8]`.
#[inline(always)]
fn store8(buf: &mut [u8; NUM_BUF], at: usize, w: u64) {
    if let Some(slot) = buf.get_mut(at..at + 8) {
        slot.copy_from_slice(&w.to_le_bytes());
    }
}

/// Writes `sign · (int + frac / 10^decimals)` to the start of `buf` and
/// returns its length (at most 31 bytes for `decimals <= 9`). Integer parts
/// below 10^8 and up to 7 decimals — all columns of a survey file — are
/// converted without a loop or a branch on the digit count: 8 digits at
/// once ([`swar8`]), stored as one word shifted past the leading zeros,
/// and the point with the decimals as a second word.
#[inline(always)]
fn write_parts(buf: &mut [u8; NUM_BUF], neg: bool, int: u64, frac: u64, decimals: usize) -> usize {
    buf[0] = b'-';
    let mut pos = usize::from(neg && (int | frac) != 0);
    if int < 100_000_000 {
        let digits = swar8(int);
        // Leading zero digits are the low zero bytes; zero keeps one digit.
        let lead = ((digits.trailing_zeros() / 8) as usize).min(7);
        store8(buf, pos, (digits | ASCII_ZEROS) >> (8 * lead));
        pos += 8 - lead;
    } else {
        let nd = digit_count(int);
        write_int(buf, pos, nd, int);
        pos += nd;
    }
    if decimals == 0 {
        return pos;
    }
    if decimals <= 7 {
        // frac < 10^decimals: its last `decimals` of 8 digits, after '.'.
        let text = (swar8(frac) | ASCII_ZEROS) >> (8 * (8 - decimals));
        store8(buf, pos, (text << 8) | u64::from(b'.'));
    } else {
        buf[pos % NUM_BUF] = b'.';
        write_int(buf, pos + 1, decimals, frac);
    }
    pos + 1 + decimals
}

#[inline(always)]
fn push_parts(out: &mut Vec<u8>, neg: bool, int: u64, frac: u64, decimals: usize) {
    let start = out.len();
    let len = match window(out) {
        Some(buf) => write_parts(buf, neg, int, frac, decimals),
        None => 0,
    };
    out.truncate(start + len);
}

#[cold]
fn push_fallback(out: &mut Vec<u8>, x: f64, decimals: usize) -> Result<(), NotFinite> {
    if !x.is_finite() {
        return Err(NotFinite);
    }
    let start = out.len();
    // Writing to a Vec cannot fail.
    let _ = write!(out, "{x:.decimals$}");
    // The same sign rule as the fast path: no "-0.000".
    if out[start..].first() == Some(&b'-')
        && out[start + 1..].iter().all(|&b| b == b'0' || b == b'.')
    {
        out.remove(start);
    }
    Ok(())
}

/// Appends `x` with exactly `decimals` digits after the point (none and no
/// point for 0), like `format!("{x:.decimals$}")` but without the sign of a
/// value that rounds to zero. See the [module docs](self). A non-finite `x`
/// is refused: nothing is written.
///
/// ```
/// use magfix_cli::num::push_fixed;
/// let mut out = Vec::new();
/// push_fixed(&mut out, 0.0078125, 6)?; // an exact tie: half to even
/// assert_eq!(out, b"0.007812");
/// assert!(push_fixed(&mut out, f64::INFINITY, 6).is_err());
/// # Ok::<(), magfix_cli::num::NotFinite>(())
/// ```
#[inline(always)]
pub fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize) -> Result<(), NotFinite> {
    match fixed_parts(x, decimals) {
        Some((neg, int, frac)) => {
            push_parts(out, neg, int, frac, decimals);
            Ok(())
        }
        None => push_fallback(out, x, decimals),
    }
}

/// Appends an angle in [0, 360) degrees with `decimals` digits; a value that
/// rounds up to 360 is written as 0 (so the text stays in [0, 360) too).
///
/// ```
/// use magfix_cli::num::push_angle;
/// let mut out = Vec::new();
/// push_angle(&mut out, 359.9999999, 6)?;
/// assert_eq!(out, b"0.000000");
/// assert!(push_angle(&mut out, f64::NAN, 6).is_err());
/// # Ok::<(), magfix_cli::num::NotFinite>(())
/// ```
#[inline(always)]
pub fn push_angle(out: &mut Vec<u8>, x: f64, decimals: usize) -> Result<(), NotFinite> {
    match fixed_parts(x, decimals) {
        Some((false, 360, 0)) => push_parts(out, false, 0, 0, decimals),
        Some((neg, int, frac)) => push_parts(out, neg, int, frac, decimals),
        None => return push_fallback(out, x, decimals),
    }
    Ok(())
}

/// Appends a signed integer.
///
/// ```
/// use magfix_cli::num::push_i64;
/// let mut out = Vec::new();
/// push_i64(&mut out, -17);
/// assert_eq!(out, b"-17");
/// ```
#[inline]
pub fn push_i64(out: &mut Vec<u8>, v: i64) {
    let start = out.len();
    let len = match window(out) {
        Some(buf) => write_i64(buf, v),
        None => 0,
    };
    out.truncate(start + len);
}

/// Writes `v` to the start of `buf` and returns its length (at most 20).
#[inline(always)]
fn write_i64(buf: &mut [u8; NUM_BUF], v: i64) -> usize {
    let pos = usize::from(v < 0);
    buf[0] = b'-';
    let nd = digit_count(v.unsigned_abs());
    write_int(buf, pos, nd, v.unsigned_abs());
    pos + nd
}

/// Where the cells of an output row go: a `Vec<u8>` (any finite value,
/// through [`push_fixed`] and friends; the caller checks finiteness first,
/// as `output::push_row` does, since a refused value writes nothing) or a
/// [`RowCells`] (fast-path values only, into one window reserved for the
/// row).
pub(crate) trait CellSink {
    /// One byte (a delimiter).
    fn byte(&mut self, b: u8);
    /// Some bytes (a short constant).
    fn bytes(&mut self, s: &[u8]);
    /// Like [`push_fixed`].
    fn fixed(&mut self, x: f64, decimals: usize);
    /// Like [`push_angle`].
    fn angle(&mut self, x: f64, decimals: usize);
    /// Like [`push_i64`].
    fn int(&mut self, v: i64);
}

impl CellSink for Vec<u8> {
    #[inline(always)]
    fn byte(&mut self, b: u8) {
        self.push(b);
    }
    #[inline(always)]
    fn bytes(&mut self, s: &[u8]) {
        self.extend_from_slice(s);
    }
    #[inline(always)]
    fn fixed(&mut self, x: f64, decimals: usize) {
        // Non-finite values were refused before (see the trait's docs).
        let _ = push_fixed(self, x, decimals);
    }
    #[inline(always)]
    fn angle(&mut self, x: f64, decimals: usize) {
        let _ = push_angle(self, x, decimals);
    }
    #[inline(always)]
    fn int(&mut self, v: i64) {
        push_i64(self, v);
    }
}

/// Bytes a [`RowCells`] window holds: the fixed columns of a survey row
/// need about 120; a row that does not fit (huge values) takes the slow
/// path.
pub(crate) const ROW_CELLS: usize = 256;

/// Writes the cells of one row into a window of [`ROW_CELLS`] bytes
/// appended to the output once per row, so a cell costs no capacity check,
/// no length update and no truncation of its own. A value the fast path
/// does not handle (non-finite, huge, more than 9 decimals) or a row that
/// overflows the window marks the writer failed: [`RowCells::finish`] then
/// removes the window and the caller writes the row again through the
/// `Vec<u8>` sink.
///
/// ```text
/// let start = out.len();
/// let done = RowCells::append_to(out).and_then(|mut c| { c.fixed(x, 6); c.len() });
/// RowCells::finish(out, start, done); // or redo the row on `false`
/// ```
pub(crate) struct RowCells<'a> {
    buf: &'a mut [u8; ROW_CELLS],
    pos: usize,
    ok: bool,
}

impl<'a> RowCells<'a> {
    /// Appends the window (zeroed) to `out` and returns a writer into it;
    /// `None` only if the window cannot be borrowed back (never).
    #[inline(always)]
    pub(crate) fn append_to(out: &'a mut Vec<u8>) -> Option<RowCells<'a>> {
        let start = out.len();
        out.resize(start + ROW_CELLS, 0);
        let buf = out
            .get_mut(start..)
            .and_then(|s| <&mut [u8; ROW_CELLS]>::try_from(s).ok())?;
        Some(RowCells {
            buf,
            pos: 0,
            ok: true,
        })
    }

    /// The bytes written, or `None` if a cell did not take the fast path.
    #[inline(always)]
    pub(crate) fn len(&self) -> Option<usize> {
        self.ok.then_some(self.pos)
    }

    /// Cuts `out` (whose window started at `start`) down to the `len` bytes
    /// written; removes the whole window and returns `false` for `None`.
    #[inline(always)]
    pub(crate) fn finish(out: &mut Vec<u8>, start: usize, len: Option<usize>) -> bool {
        out.truncate(start + len.unwrap_or(0));
        len.is_some()
    }

    /// The number window at the current position, if it fits.
    #[inline(always)]
    fn num_window(&mut self) -> Option<&mut [u8; NUM_BUF]> {
        let w = self
            .buf
            .get_mut(self.pos..self.pos + NUM_BUF)
            .and_then(|s| <&mut [u8; NUM_BUF]>::try_from(s).ok());
        if w.is_none() {
            self.ok = false;
        }
        w
    }

    #[inline(always)]
    fn parts(&mut self, parts: Option<(bool, u64, u64)>, decimals: usize) {
        let Some((neg, int, frac)) = parts else {
            self.ok = false;
            return;
        };
        if let Some(w) = self.num_window() {
            let n = write_parts(w, neg, int, frac, decimals);
            self.pos += n;
        }
    }
}

impl CellSink for RowCells<'_> {
    #[inline(always)]
    fn byte(&mut self, b: u8) {
        match self.buf.get_mut(self.pos) {
            Some(slot) => {
                *slot = b;
                self.pos += 1;
            }
            None => self.ok = false,
        }
    }
    #[inline(always)]
    fn bytes(&mut self, s: &[u8]) {
        match self.buf.get_mut(self.pos..self.pos + s.len()) {
            Some(slot) => {
                slot.copy_from_slice(s);
                self.pos += s.len();
            }
            None => self.ok = false,
        }
    }
    #[inline(always)]
    fn fixed(&mut self, x: f64, decimals: usize) {
        self.parts(fixed_parts(x, decimals), decimals);
    }
    #[inline(always)]
    fn angle(&mut self, x: f64, decimals: usize) {
        let parts = match fixed_parts(x, decimals) {
            Some((false, 360, 0)) => Some((false, 0, 0)),
            p => p,
        };
        self.parts(parts, decimals);
    }
    #[inline(always)]
    fn int(&mut self, v: i64) {
        if let Some(w) = self.num_window() {
            let n = write_i64(w, v);
            self.pos += n;
        }
    }
}

/// `x` as a string with `decimals` digits (convenience over [`push_fixed`]);
/// `None` for a non-finite `x`.
///
/// ```
/// assert_eq!(magfix_cli::num::fixed(2.5, 0).as_deref(), Some("2"));
/// assert_eq!(magfix_cli::num::fixed(f64::NAN, 0), None);
/// ```
pub fn fixed(x: f64, decimals: usize) -> Option<String> {
    let mut out = Vec::with_capacity(24);
    push_fixed(&mut out, x, decimals).ok()?;
    Some(String::from_utf8_lossy(&out).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

    /// What `push_fixed` must print: Rust's own formatting, minus the sign of
    /// a value that rounds to zero (the documented decision).
    fn expected(x: f64, d: usize) -> String {
        let s = format!("{x:.d$}");
        match s.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
            _ => s,
        }
    }

    /// The previous implementation (u128 scaled arithmetic, digit loops),
    /// kept verbatim as the reference the faster one must match byte for
    /// byte, including fallbacks and rounding ties.
    mod reference {
        use super::super::MAX_FAST_DECIMALS;

        const POW10: [u64; MAX_FAST_DECIMALS + 1] = [
            1,
            10,
            100,
            1_000,
            10_000,
            100_000,
            1_000_000,
            10_000_000,
            100_000_000,
            1_000_000_000,
        ];
        const DIGITS2: &[u8; 200] = b"0001020304050607080910111213141516171819\
        2021222324252627282930313233343536373839\
        4041424344454647484950515253545556575859\
        6061626364656667686970717273747576777879\
        8081828384858687888990919293949596979899";
        #[inline]
        fn fixed_parts(x: f64, decimals: usize) -> Option<(bool, u64, u64)> {
            if decimals > MAX_FAST_DECIMALS {
                return None;
            }
            let bits = x.to_bits();
            let neg = bits >> 63 == 1;
            let exp_bits = ((bits >> 52) & 0x7ff) as i32;
            if exp_bits == 0x7ff {
                return None;
            }
            let frac_bits = bits & ((1u64 << 52) - 1);
            // |x| = m · 2^e exactly.
            let (m, e) = if exp_bits == 0 {
                (frac_bits, -1074)
            } else {
                (frac_bits | (1u64 << 52), exp_bits - 1075)
            };
            let pow = POW10[decimals];
            if e >= 0 {
                // An integer; m < 2^53, so m << e fits a u64 while e <= 10.
                if e > 10 {
                    return None;
                }
                return Some((neg, m << e, 0));
            }
            let s = (-e) as u32;
            if s >= 128 {
                // |x| < 2^53 · 2^-128: rounds to zero for any decimals <= 9.
                return Some((neg, 0, 0));
            }
            let (int, fbits) = if s < 64 {
                (m >> s, (m & ((1u64 << s) - 1)) as u128)
            } else {
                (0, m as u128)
            };
            let scaled = fbits * pow as u128; // < 2^53 · 10^9 < 2^83
            let mut q = (scaled >> s) as u64;
            let rem = scaled & ((1u128 << s) - 1);
            let half = 1u128 << (s - 1);
            let last_odd = if decimals == 0 {
                int & 1 == 1
            } else {
                q & 1 == 1
            };
            if rem > half || (rem == half && last_odd) {
                q += 1;
            }
            if decimals == 0 {
                // q is 0 or 1: a carry into the integer part.
                return Some((neg, int + q, 0));
            }
            if q == pow {
                Some((neg, int + 1, 0))
            } else {
                Some((neg, int, q))
            }
        }
        const NUM_BUF: usize = 32;
        #[inline]
        fn write_digits(slot: &mut [u8], mut v: u64) {
            let pair = |d: u64| -> [u8; 2] {
                let i = d as usize * 2;
                [DIGITS2[i], DIGITS2[i + 1]]
            };
            // The widths of the output columns, unrolled: no loop, no division by
            // anything but constants.
            if slot.len() == 3 && v < 1_000 {
                slot[0] = b'0' + (v / 100) as u8;
                slot[1..3].copy_from_slice(&pair(v % 100));
                return;
            }
            if slot.len() == 6 && v < 1_000_000 {
                let (hi, lo) = (v / 10_000, v % 10_000);
                slot[0..2].copy_from_slice(&pair(hi));
                slot[2..4].copy_from_slice(&pair(lo / 100));
                slot[4..6].copy_from_slice(&pair(lo % 100));
                return;
            }
            let mut i = slot.len();
            while v >= 100 && i >= 2 {
                i -= 2;
                slot[i..i + 2].copy_from_slice(&pair(v % 100));
                v /= 100;
            }
            while i > 0 {
                i -= 1;
                slot[i] = b'0' + (v % 10) as u8;
                v /= 10;
            }
        }

        #[inline]
        fn digit_count(v: u64) -> usize {
            if v == 0 { 1 } else { v.ilog10() as usize + 1 }
        }
        #[inline]
        fn push_with(out: &mut Vec<u8>, write: impl FnOnce(&mut [u8; NUM_BUF]) -> usize) {
            let start = out.len();
            out.extend_from_slice(&[0u8; NUM_BUF]);
            let len = match out
                .get_mut(start..start + NUM_BUF)
                .and_then(|s| <&mut [u8; NUM_BUF]>::try_from(s).ok())
            {
                Some(buf) => write(buf),
                None => 0,
            };
            out.truncate(start + len);
        }

        #[inline]
        fn push_parts(out: &mut Vec<u8>, neg: bool, int: u64, frac: u64, decimals: usize) {
            push_with(out, |buf| {
                let mut pos = 0;
                if neg && (int != 0 || frac != 0) {
                    buf[0] = b'-';
                    pos = 1;
                }
                let nd = digit_count(int);
                write_digits(&mut buf[pos..pos + nd], int);
                pos += nd;
                if decimals > 0 {
                    buf[pos] = b'.';
                    pos += 1;
                    write_digits(&mut buf[pos..pos + decimals], frac);
                    pos += decimals;
                }
                pos
            });
        }

        #[inline]
        pub(super) fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize) {
            match fixed_parts(x, decimals) {
                Some((neg, int, frac)) => push_parts(out, neg, int, frac, decimals),
                None => push_fallback(out, x, decimals),
            }
        }
        /// The old fallback (`format!`, which printed non-finite values;
        /// the comparison skips those).
        fn push_fallback(out: &mut Vec<u8>, x: f64, decimals: usize) {
            let start = out.len();
            let _ = std::io::Write::write_fmt(out, format_args!("{x:.decimals$}"));
            if out[start..].first() == Some(&b'-')
                && out[start + 1..].iter().all(|&b| b == b'0' || b == b'.')
            {
                out.remove(start);
            }
        }
        #[inline]
        pub(super) fn push_angle(out: &mut Vec<u8>, x: f64, decimals: usize) {
            match fixed_parts(x, decimals) {
                Some((false, 360, 0)) => push_parts(out, false, 0, 0, decimals),
                Some((neg, int, frac)) => push_parts(out, neg, int, frac, decimals),
                None => push_fallback(out, x, decimals),
            }
        }
    }

    fn runner(cases: u32) -> TestRunner {
        let config = Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        };
        // Fixed seed: the same cases on every run.
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]))
    }

    #[test]
    // Literals with more digits than an f64 holds are the point here.
    #[allow(clippy::excessive_precision)]
    fn edge_values() {
        let cases = [
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            5e-324,
            0.5,
            1.5,
            2.5,
            -2.5,
            0.0078125,
            0.125,
            0.375,
            0.9999995,
            0.99999949999,
            9.9999995,
            359.9999995,
            1e12 - 1e-4,
            -1e12 + 1e-4,
            123456789.123456789,
            4503599627370495.5,
            9007199254740993.0,
            1.8e19,
            2e19,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for &x in &cases {
            for d in [0, 1, 2, 3, 6, 9, 12] {
                let mut out = Vec::new();
                let r = push_fixed(&mut out, x, d);
                if x.is_finite() {
                    assert_eq!(r, Ok(()));
                    assert_eq!(
                        String::from_utf8(out).unwrap(),
                        expected(x, d),
                        "x = {x:e}, d = {d}"
                    );
                } else {
                    assert_eq!((r, &out[..]), (Err(NotFinite), &b""[..]), "x = {x:e}");
                }
            }
        }
        // Refused, never printed: NaN, infinities, as number and as angle.
        for x in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut out = b"kept".to_vec();
            assert_eq!(push_fixed(&mut out, x, 3), Err(NotFinite));
            assert_eq!(push_angle(&mut out, x, 6), Err(NotFinite));
            assert_eq!(out, b"kept");
            assert_eq!(fixed(x, 2), None);
        }
    }

    #[test]
    fn matches_format_for_random_magnitudes() {
        // Uniform over orders of magnitude 1e-12 .. 1e12 and both signs, so
        // small, tie-prone and large values are all sampled.
        let strat = (-12.0f64..12.0, any::<bool>(), 0usize..=9)
            .prop_map(|(e, neg, d)| (if neg { -1.0 } else { 1.0 } * 10f64.powf(e), d));
        runner(4000)
            .run(&strat, |(x, d)| {
                let mut out = Vec::new();
                push_fixed(&mut out, x, d).unwrap();
                prop_assert_eq!(String::from_utf8(out).unwrap(), expected(x, d));
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn matches_format_for_random_bit_patterns() {
        // Arbitrary finite doubles below 1e12 in magnitude, including
        // subnormals and exact binary fractions.
        let strat = (any::<u64>(), prop_oneof![Just(3usize), Just(6usize)])
            .prop_map(|(b, d)| (f64::from_bits(b), d))
            .prop_filter("finite, |x| < 1e12", |(x, _)| {
                x.is_finite() && x.abs() < 1e12
            });
        runner(4000)
            .run(&strat, |(x, d)| {
                let mut out = Vec::new();
                push_fixed(&mut out, x, d).unwrap();
                prop_assert_eq!(String::from_utf8(out).unwrap(), expected(x, d));
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn matches_format_near_ties() {
        // k/10^6 ± a few ulps and (2k+1)/2·10^-6: the rounding boundary.
        let strat = (-1_000_000_000i64..1_000_000_000, -3i64..=3, any::<bool>());
        runner(4000)
            .run(&strat, |(k, ulps, half)| {
                let base = k as f64 / 1e6 + if half { 5e-7 } else { 0.0 };
                let x = f64::from_bits((base.to_bits() as i64 + ulps) as u64);
                let mut out = Vec::new();
                push_fixed(&mut out, x, 6).unwrap();
                prop_assert_eq!(String::from_utf8(out).unwrap(), expected(x, 6));
                Ok(())
            })
            .unwrap();
    }

    /// The text of `x` from the new code: `push_fixed`/`push_angle`, and the
    /// row window (which declines fallback values), checked to agree;
    /// `None` when refused (checked to write nothing).
    fn new_text(x: f64, d: usize, angle: bool) -> Option<Vec<u8>> {
        let mut out = b"prefix".to_vec();
        let r = if angle {
            push_angle(&mut out, x, d)
        } else {
            push_fixed(&mut out, x, d)
        };
        let mut cells = b"prefix".to_vec();
        let len = RowCells::append_to(&mut cells).and_then(|mut w| {
            w.byte(b',');
            if angle {
                w.angle(x, d);
            } else {
                w.fixed(x, d);
            }
            w.byte(b',');
            w.len()
        });
        let fast = RowCells::finish(&mut cells, 6, len);
        if r.is_err() {
            assert!(!x.is_finite() && !fast, "x = {x:e}, d = {d}");
            assert_eq!((&out[..], &cells[..]), (&b"prefix"[..], &b"prefix"[..]));
            return None;
        }
        let text = out.split_off(6);
        if fast {
            assert_eq!(
                cells[6..],
                [b",", &text[..], b","].concat()[..],
                "x = {x:e}, d = {d}"
            );
        } else {
            // Declined: the window is gone, and only for what the fast
            // path cannot write (the text is then `format!`'s).
            assert_eq!(cells, b"prefix");
            assert!(
                !x.is_finite() || x.abs() >= 2f64.powi(63) || d > 9,
                "x = {x:e}, d = {d}"
            );
        }
        Some(text)
    }

    fn old_text(x: f64, d: usize, angle: bool) -> Vec<u8> {
        let mut out = Vec::new();
        if angle {
            reference::push_angle(&mut out, x, d);
        } else {
            reference::push_fixed(&mut out, x, d);
        }
        out
    }

    /// New against old, as fixed number and as angle, as text for messages;
    /// a non-finite value, which the old code printed, is refused.
    fn same_as_reference(x: f64, d: usize) -> Result<(), TestCaseError> {
        for angle in [false, true] {
            let (new, old) = (new_text(x, d, angle), old_text(x, d, angle));
            let Some(new) = new else {
                prop_assert!(!x.is_finite(), "x = {:e} refused", x);
                continue;
            };
            prop_assert!(x.is_finite(), "x = {:e} written", x);
            prop_assert_eq!(
                String::from_utf8_lossy(&new),
                String::from_utf8_lossy(&old),
                "x = {:e} ({:#018x}), d = {}, angle = {}",
                x,
                x.to_bits(),
                d,
                angle
            );
        }
        Ok(())
    }

    #[test]
    // Literals with more digits than an f64 holds are the point here.
    #[allow(clippy::excessive_precision)]
    fn matches_reference_on_edge_values() {
        let p2 = |k: i32| 2f64.powi(k);
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            -2.5,
            0.0625,
            0.0005,
            0.9995,
            9.9999995,
            9.99999949999999,
            -0.0000004,
            -0.0000005,
            -0.0000006,
            0.0000005,
            359.9999995,
            359.9999996,
            359.99999949999996,
            359.9995,
            360.0,
            360.4,
            -359.9999996,
            1e15,
            1e15 + 0.5,
            -1e15 - 0.25,
            99_999_999.999_999_5,
            99_999_999.5,
            100_000_000.0,
            123_456_789.5,
            9_999_999_999.999_999,
            5e-324,
            -5e-324,
            2.225_073_858_507_201e-308,
            f64::MIN_POSITIVE,
            1e-300,
            p2(-11),
            p2(-12),
            p2(-64),
            p2(-127),
            p2(-128),
            p2(51),
            p2(52),
            p2(53),
            p2(62),
            p2(63),
            p2(64),
            1.8e19,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        // Neighbours one and two ulps away, both signs.
        for x in cases.clone() {
            for step in [-2i64, -1, 1, 2] {
                let y = f64::from_bits(x.to_bits().wrapping_add_signed(step));
                cases.extend([y, -y]);
            }
        }
        for &x in &cases {
            for d in 0..=12 {
                same_as_reference(x, d).unwrap();
            }
        }
    }

    #[test]
    fn matches_reference_for_random_bit_patterns() {
        // Every f64: NaNs, infinities, huge, subnormal; all decimals the
        // fast path has and some beyond (the fallback).
        let strat = (any::<u64>(), 0usize..=12).prop_map(|(b, d)| (f64::from_bits(b), d));
        runner(3000)
            .run(&strat, |(x, d)| same_as_reference(x, d))
            .unwrap();
    }

    #[test]
    fn matches_reference_for_random_magnitudes() {
        // Uniform over orders of magnitude 1e-15 .. 1e20 (across the 2^-11
        // and 2^63 path boundaries), both signs.
        let strat = (-15.0f64..20.0, any::<bool>(), 0usize..=12)
            .prop_map(|(e, neg, d)| (if neg { -1.0 } else { 1.0 } * 10f64.powf(e), d));
        runner(3000)
            .run(&strat, |(x, d)| same_as_reference(x, d))
            .unwrap();
    }

    #[test]
    fn matches_reference_near_ties() {
        // (k + 1/2) · 10^-d ± a few ulps for the output widths: the values
        // whose rounding direction the exact remainder decides, including
        // carries into the integer part and angles just below 360.
        let strat = (
            0i64..400_000_000,
            -3i64..=3,
            prop_oneof![Just(3usize), Just(6usize)],
            any::<bool>(),
        );
        runner(3000)
            .run(&strat, |(k, ulps, d, neg)| {
                let unit = 10f64.powi(-(d as i32));
                let base = (k as f64 + 0.5) * unit;
                let x = f64::from_bits(base.to_bits().wrapping_add_signed(ulps));
                same_as_reference(if neg { -x } else { x }, d)?;
                let near_360 = 360.0 - (k % 1000) as f64 * unit - 0.5 * unit;
                same_as_reference(
                    f64::from_bits(near_360.to_bits().wrapping_add_signed(ulps)),
                    d,
                )
            })
            .unwrap();
    }

    #[test]
    fn swar8_gives_the_eight_digits() {
        let text = |v: u64| (swar8(v) | ASCII_ZEROS).to_le_bytes();
        // The two 4-digit lanes are independent: each runs through all its
        // values against a few values of the other.
        for a in 0..10_000u64 {
            for b in [0u64, 1, 5_050, 9_999] {
                for v in [a * 10_000 + b, b * 10_000 + a] {
                    assert_eq!(text(v), *format!("{v:08}").as_bytes(), "v = {v}");
                }
            }
        }
    }

    #[test]
    fn digit_count_at_the_boundaries() {
        let mut values = vec![0u64, u64::MAX];
        for p in POW10_U64 {
            values.extend([p - 1, p, p + 1]);
        }
        for b in 0..64 {
            let p = 1u64 << b;
            values.extend([p - 1, p, p + 1]);
        }
        for v in values {
            assert_eq!(digit_count(v), v.to_string().len(), "v = {v}");
        }
    }

    #[test]
    fn row_window_declines_a_row_with_one_slow_value() {
        let mut out = b"raw".to_vec();
        let len = RowCells::append_to(&mut out).and_then(|mut w| {
            w.fixed(1.5, 3);
            w.byte(b',');
            w.fixed(f64::NAN, 3);
            w.int(-12);
            w.len()
        });
        assert!(!RowCells::finish(&mut out, 3, len));
        assert_eq!(out, b"raw");
        // A fast row: exactly the cells, nothing of the window left.
        let len = RowCells::append_to(&mut out).and_then(|mut w| {
            w.fixed(1.5, 3);
            w.byte(b',');
            w.angle(359.99999999, 6);
            w.bytes(b",x,");
            w.int(i64::MIN);
            w.len()
        });
        assert!(RowCells::finish(&mut out, 3, len));
        assert_eq!(out, b"raw1.500,0.000000,x,-9223372036854775808");
    }

    #[test]
    fn angles_stay_below_360() {
        let mut out = Vec::new();
        push_angle(&mut out, 359.9999996, 6).unwrap();
        assert_eq!(out, b"0.000000");
        out.clear();
        push_angle(&mut out, 359.9999994, 6).unwrap();
        assert_eq!(out, b"359.999999");
    }

    #[test]
    fn integers() {
        let mut values = vec![0i64, 7, -7, 10, 99, 100, -101, i64::MAX, i64::MIN];
        for k in 1..19 {
            let p = 10i64.pow(k);
            values.extend([p - 1, p, p + 1, -p + 1, -p, -p - 1]);
        }
        for v in values {
            let mut out = Vec::new();
            push_i64(&mut out, v);
            assert_eq!(String::from_utf8(out).unwrap(), v.to_string());
        }
    }
}
