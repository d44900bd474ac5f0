//! Numbers as messages print them ([`Compact`]).

use std::fmt;

/// A number as an error message prints it: the shortest decimal that reads
/// back as the same `f64`, plainly between 1e-4 and 1e15 (and zero), in
/// scientific notation outside (`Display` of `f64` never uses an exponent,
/// so 1e308 would print as 309 digits). A value that is not finite prints
/// as `NaN`, `inf` or `-inf`.
///
/// ```
/// use magfix_core::Compact;
/// assert_eq!(Compact(1200.5).to_string(), "1200.5");
/// assert_eq!(Compact(1e308).to_string(), "1e308");
/// assert_eq!(Compact(-2.5e-300).to_string(), "-2.5e-300");
/// assert_eq!(Compact(0.0).to_string(), "0");
/// assert_eq!(Compact(f64::NAN).to_string(), "NaN");
/// // Either way it reads back as the same number.
/// assert_eq!(Compact(1.0 / 3.0).to_string().parse::<f64>(), Ok(1.0 / 3.0));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compact(pub f64);

/// The plain range's bounds: below `PLAIN_MIN` a plain decimal has four
/// or more leading zeros, from `PLAIN_MAX` on sixteen or more digits
/// before the point.
const PLAIN_MIN: f64 = 1e-4;
const PLAIN_MAX: f64 = 1e15;

impl fmt::Display for Compact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || a == 0.0 || (PLAIN_MIN..PLAIN_MAX).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_numbers_read_back_and_stay_short() {
        // Across the whole finite range, both signs: the text parses back
        // to the same value and is never longer than 24 characters (the
        // longest shortest-round-trip form, `-d.dddddddddddddddde-308`).
        let mut x = f64::MIN_POSITIVE / 4.0;
        let mut n = 0;
        while x.is_finite() {
            for v in [x, -x, x * 1.234_567_890_123_456_7] {
                let t = Compact(v).to_string();
                assert_eq!(t.parse::<f64>(), Ok(v), "{t}");
                assert!(t.len() <= 24, "{t}");
                n += 1;
            }
            x *= 7.3;
        }
        assert!(n > 1000);
        // The bounds: plain inside, scientific outside.
        assert_eq!(Compact(1e-4).to_string(), "0.0001");
        assert_eq!(Compact(9.9e-5).to_string(), "9.9e-5");
        assert_eq!(
            Compact(999_999_999_999_999.0).to_string(),
            "999999999999999"
        );
        assert_eq!(Compact(1e15).to_string(), "1e15");
        assert_eq!(Compact(-0.0).to_string(), "-0");
        assert_eq!(Compact(f64::NEG_INFINITY).to_string(), "-inf");
    }
}
