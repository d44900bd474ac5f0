//! Fast fixed-point number formatting for the CSV writers.
//!
//! [`push_fixed`] appends a number with a fixed count of decimals to a byte
//! buffer. It gives exactly the digits of `format!("{:.N}", x)` — the exact
//! binary value rounded half-to-even — for every finite `x` whose integer part
//! fits in 64 bits, with one deliberate difference: **a value that rounds to
//! zero is written without a sign** (`-0.000000` becomes `0.000000`), because
//! a "negative zero" toolface or bias in a survey file only confuses readers
//! and text comparisons. Larger magnitudes, more than 9 decimals and
//! non-finite values fall back to `format!` (with the same sign rule).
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

/// Largest count of decimals the fast path handles (10⁹ × 2⁵³ < 2¹²⁸).
const MAX_FAST_DECIMALS: usize = 9;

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

/// Two-digit lookup table "00".."99".
const DIGITS2: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// The rounded value `sign · (int + frac / 10^decimals)` of a finite `x`,
/// exactly as `format!` rounds (half to even on the exact binary value).
/// `None` when `x` is not finite, its integer part does not fit in a `u64`,
/// or `decimals` exceeds the fast path.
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

/// Width of the stack buffer one number is built in: sign, 20 integer
/// digits, point and 9 decimals fit.
const NUM_BUF: usize = 32;

/// Writes the decimal digits of `v` right-aligned into `slot` (which has
/// exactly the digit count of `v`, or more for zero padding).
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

/// Appends a number written straight into the output: `NUM_BUF` zero bytes
/// are appended (a constant-size store the compiler inlines), `write` fills
/// a prefix of them and returns its length, the rest is truncated. Writing
/// in place avoids both a variable-length copy per number and the
/// store-to-load stall of copying a freshly written stack buffer.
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

#[cold]
fn push_fallback(out: &mut Vec<u8>, x: f64, decimals: usize) {
    let start = out.len();
    // Writing to a Vec cannot fail.
    let _ = write!(out, "{x:.decimals$}");
    // The same sign rule as the fast path: no "-0.000".
    if out[start..].first() == Some(&b'-')
        && out[start + 1..].iter().all(|&b| b == b'0' || b == b'.')
    {
        out.remove(start);
    }
}

/// Appends `x` with exactly `decimals` digits after the point (none and no
/// point for 0), like `format!("{x:.decimals$}")` but without the sign of a
/// value that rounds to zero. See the [module docs](self).
///
/// ```
/// use magfix_cli::num::push_fixed;
/// let mut out = Vec::new();
/// push_fixed(&mut out, 0.0078125, 6); // an exact tie: half to even
/// assert_eq!(out, b"0.007812");
/// ```
#[inline]
pub fn push_fixed(out: &mut Vec<u8>, x: f64, decimals: usize) {
    match fixed_parts(x, decimals) {
        Some((neg, int, frac)) => push_parts(out, neg, int, frac, decimals),
        None => push_fallback(out, x, decimals),
    }
}

/// Appends an angle in [0, 360) degrees with `decimals` digits; a value that
/// rounds up to 360 is written as 0 (so the text stays in [0, 360) too).
///
/// ```
/// use magfix_cli::num::push_angle;
/// let mut out = Vec::new();
/// push_angle(&mut out, 359.9999999, 6);
/// assert_eq!(out, b"0.000000");
/// ```
#[inline]
pub fn push_angle(out: &mut Vec<u8>, x: f64, decimals: usize) {
    match fixed_parts(x, decimals) {
        Some((false, 360, 0)) => push_parts(out, false, 0, 0, decimals),
        Some((neg, int, frac)) => push_parts(out, neg, int, frac, decimals),
        None => push_fallback(out, x, decimals),
    }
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
    push_with(out, |buf| {
        let pos = usize::from(v < 0);
        buf[0] = b'-';
        let nd = digit_count(v.unsigned_abs());
        write_digits(&mut buf[pos..pos + nd], v.unsigned_abs());
        pos + nd
    });
}

/// `x` as a string with `decimals` digits (convenience over [`push_fixed`]).
///
/// ```
/// assert_eq!(magfix_cli::num::fixed(2.5, 0), "2");
/// ```
pub fn fixed(x: f64, decimals: usize) -> String {
    let mut out = Vec::with_capacity(24);
    push_fixed(&mut out, x, decimals);
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

    /// What `push_fixed` must print: Rust's own formatting, minus the sign of
    /// a value that rounds to zero (the documented decision).
    fn expected(x: f64, d: usize) -> String {
        let s = format!("{x:.d$}");
        match s.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
            _ => s,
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
                push_fixed(&mut out, x, d);
                assert_eq!(
                    String::from_utf8(out).unwrap(),
                    expected(x, d),
                    "x = {x:e}, d = {d}"
                );
            }
        }
        let mut out = Vec::new();
        push_fixed(&mut out, f64::NAN, 3);
        assert_eq!(out, b"NaN");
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
                push_fixed(&mut out, x, d);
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
                push_fixed(&mut out, x, d);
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
                push_fixed(&mut out, x, 6);
                prop_assert_eq!(String::from_utf8(out).unwrap(), expected(x, 6));
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn angles_stay_below_360() {
        let mut out = Vec::new();
        push_angle(&mut out, 359.9999996, 6);
        assert_eq!(out, b"0.000000");
        out.clear();
        push_angle(&mut out, 359.9999994, 6);
        assert_eq!(out, b"359.999999");
    }

    #[test]
    fn integers() {
        for v in [0i64, 7, -7, 10, 99, 100, -101, i64::MAX, i64::MIN] {
            let mut out = Vec::new();
            push_i64(&mut out, v);
            assert_eq!(String::from_utf8(out).unwrap(), v.to_string());
        }
    }
}
