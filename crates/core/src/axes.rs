//! Mapping a vendor's tool-frame axes onto magfix's.

use nalgebra::Vector3;
use std::fmt;

/// A signed permutation of the three tool axes: how a file's x, y, z columns
/// map onto magfix's tool frame (`conventions.md`: z downhole, y to the high
/// side at toolface 0, right-handed).
///
/// Written as three comma-separated axis names, one per magfix axis x, y, z,
/// each optionally signed: `-y,x,z` means magfix x = −(file y), magfix y =
/// file x, magfix z = file z. Every axis appears exactly once.
///
/// A map with [`determinant`](AxisMap::determinant) −1 is a reflection: it
/// mirrors the azimuth and nothing in the data shows it (|G|, |B| and G·B,
/// hence QC and dip, are unchanged by any common rotation or reflection of
/// both sensors), so a convention must be checked against the test vector
/// (README, `conventions.md`).
///
/// ```
/// use magfix_core::{AxisMap, Vector3};
/// let m: AxisMap = "-y,x,z".parse()?;
/// assert_eq!(m.apply(&Vector3::new(1.0, 2.0, 3.0)), Vector3::new(-2.0, 1.0, 3.0));
/// assert_eq!(m.to_string(), "-y,x,z");
/// assert_eq!(m.determinant(), 1); // a rotation by 90° about the tool axis
/// assert_eq!("y,x,z".parse::<AxisMap>()?.determinant(), -1); // a mirror
/// assert!("x,x,z".parse::<AxisMap>().is_err()); // not a permutation
/// assert!(AxisMap::IDENTITY.is_identity());
/// # Ok::<(), magfix_core::AxisMapError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AxisMap {
    /// For each magfix axis, the source axis (0 = x, 1 = y, 2 = z).
    from: [u8; 3],
    /// For each magfix axis, `true` when the source axis is reversed.
    negate: [bool; 3],
}

/// Why an axis mapping was refused.
///
/// ```
/// use magfix_core::{AxisMap, AxisMapError};
/// assert_eq!("x,y".parse::<AxisMap>(), Err(AxisMapError::Count(2)));
/// assert_eq!("x,y,w".parse::<AxisMap>(), Err(AxisMapError::Name("w".into())));
/// assert_eq!("x,-x,z".parse::<AxisMap>(), Err(AxisMapError::Repeated('x')));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum AxisMapError {
    /// Not three entries.
    #[error("an axis mapping names 3 axes (e.g. -y,x,z), got {0}")]
    Count(usize),
    /// An entry is not x, y or z with an optional sign.
    #[error("'{0}' is not an axis: expected x, y or z with an optional + or - sign")]
    Name(String),
    /// An axis is used twice (so another is missing): not a permutation.
    #[error("axis {0} appears twice: each of x, y, z must appear exactly once")]
    Repeated(char),
}

const NAMES: [char; 3] = ['x', 'y', 'z'];

impl AxisMap {
    /// The identity: the file's axes are magfix's.
    ///
    /// ```
    /// use magfix_core::{AxisMap, Vector3};
    /// assert_eq!("x,y,z".parse::<AxisMap>().unwrap(), AxisMap::IDENTITY);
    /// let v = Vector3::new(1.0, -2.0, 3.0);
    /// assert_eq!(AxisMap::IDENTITY.apply(&v), v);
    /// assert_eq!(AxisMap::IDENTITY.inverse(), AxisMap::IDENTITY);
    /// assert_eq!(AxisMap::IDENTITY.determinant(), 1);
    /// ```
    pub const IDENTITY: AxisMap = AxisMap {
        from: [0, 1, 2],
        negate: [false; 3],
    };

    /// `true` for the identity map.
    ///
    /// ```
    /// # use magfix_core::AxisMap;
    /// assert!(!"x,-y,-z".parse::<AxisMap>().unwrap().is_identity());
    /// ```
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// The vector in magfix's frame from one in the file's frame.
    ///
    /// ```
    /// # use magfix_core::{AxisMap, Vector3};
    /// let m: AxisMap = "x,-y,-z".parse().unwrap();
    /// assert_eq!(m.apply(&Vector3::new(1.0, 2.0, 3.0)), Vector3::new(1.0, -2.0, -3.0));
    /// ```
    #[inline]
    pub fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        let c = |i: usize| {
            let x = v[usize::from(self.from[i])];
            if self.negate[i] { -x } else { x }
        };
        Vector3::new(c(0), c(1), c(2))
    }

    /// The inverse map (from magfix's frame back to the file's).
    ///
    /// ```
    /// # use magfix_core::{AxisMap, Vector3};
    /// let m: AxisMap = "-y,z,x".parse().unwrap();
    /// let v = Vector3::new(1.0, 2.0, 3.0);
    /// assert_eq!(m.inverse().apply(&m.apply(&v)), v);
    /// ```
    pub fn inverse(&self) -> AxisMap {
        let mut inv = Self::IDENTITY;
        for i in 0..3 {
            let j = usize::from(self.from[i]);
            inv.from[j] = i as u8;
            inv.negate[j] = self.negate[i];
        }
        inv
    }

    /// Determinant of the map's matrix: +1 for a rotation, −1 for a
    /// reflection (which mirrors the azimuth).
    ///
    /// ```
    /// # use magfix_core::AxisMap;
    /// assert_eq!("-x,-y,z".parse::<AxisMap>().unwrap().determinant(), 1);
    /// assert_eq!("x,-y,z".parse::<AxisMap>().unwrap().determinant(), -1);
    /// ```
    pub fn determinant(&self) -> i8 {
        // Sign of the permutation (count inversions) times the signs.
        let f = self.from;
        let inversions =
            usize::from(f[0] > f[1]) + usize::from(f[0] > f[2]) + usize::from(f[1] > f[2]);
        let flips = self.negate.iter().filter(|&&n| n).count();
        if (inversions + flips) % 2 == 0 { 1 } else { -1 }
    }
}

impl Default for AxisMap {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl std::str::FromStr for AxisMap {
    type Err = AxisMapError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(AxisMapError::Count(parts.len()));
        }
        let mut m = AxisMap::IDENTITY;
        let mut seen = [false; 3];
        for (i, p) in parts.iter().enumerate() {
            let (neg, name) = match p.as_bytes().first() {
                Some(b'-') => (true, &p[1..]),
                Some(b'+') => (false, &p[1..]),
                _ => (false, *p),
            };
            let axis = match name.trim().to_ascii_lowercase().as_str() {
                "x" => 0,
                "y" => 1,
                "z" => 2,
                _ => return Err(AxisMapError::Name((*p).to_string())),
            };
            if seen[axis] {
                return Err(AxisMapError::Repeated(NAMES[axis]));
            }
            seen[axis] = true;
            m.from[i] = axis as u8;
            m.negate[i] = neg;
        }
        Ok(m)
    }
}

impl fmt::Display for AxisMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for i in 0..3 {
            if i > 0 {
                f.write_str(",")?;
            }
            if self.negate[i] {
                f.write_str("-")?;
            }
            write!(f, "{}", NAMES[usize::from(self.from[i])])?;
        }
        Ok(())
    }
}

impl serde::Serialize for AxisMap {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn all_maps() -> Vec<AxisMap> {
        let perms = [
            [0u8, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let mut v = Vec::new();
        for from in perms {
            for bits in 0..8u8 {
                let negate = [bits & 1 != 0, bits & 2 != 0, bits & 4 != 0];
                v.push(AxisMap { from, negate });
            }
        }
        v
    }

    fn matrix(m: &AxisMap) -> Matrix3<f64> {
        Matrix3::from_columns(&[
            m.apply(&Vector3::x()),
            m.apply(&Vector3::y()),
            m.apply(&Vector3::z()),
        ])
    }

    #[test]
    fn all_48_signed_permutations_round_trip_and_have_the_matrix_determinant() {
        let maps = all_maps();
        assert_eq!(maps.len(), 48);
        let v = Vector3::new(1.5, -2.25, 7.0);
        for m in &maps {
            let text = m.to_string();
            assert_eq!(text.parse::<AxisMap>().as_ref(), Ok(m), "{text}");
            assert_eq!(m.inverse().apply(&m.apply(&v)), v, "{text}");
            assert_eq!(m.apply(&m.inverse().apply(&v)), v, "{text}");
            let det = matrix(m).determinant();
            assert_eq!(det, f64::from(m.determinant()), "{text}");
            // Orthogonal: lengths and dot products are kept.
            assert_eq!(m.apply(&v).norm(), v.norm());
        }
        assert_eq!(maps.iter().filter(|m| m.determinant() == -1).count(), 24);
    }

    #[test]
    fn refuses_what_is_not_a_signed_permutation() {
        for bad in [
            "", "x", "x,y", "x,y,z,x", "x,y,y", "z,z,z", "x,y,q", "--x,y,z", "x y z", "1,2,3",
        ] {
            assert!(bad.parse::<AxisMap>().is_err(), "{bad}");
        }
        assert_eq!(
            " +X, -y ,Z".parse::<AxisMap>().unwrap().to_string(),
            "x,-y,z"
        );
    }
}
