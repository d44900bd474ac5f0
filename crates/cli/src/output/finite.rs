//! Guards that no text or JSON output holds a non-finite number
//! ([`find_non_finite_text`], [`to_json_checked`]).

/// A number printed as `NaN` or `inf` in a text output (the HTML report).
///
/// ```
/// use magfix_cli::output::find_non_finite_text;
/// let t = find_non_finite_text("<td>1.5</td>\n<td>-inf</td>").unwrap();
/// assert_eq!((t.line, t.column, t.token.as_str()), (2, 5, "-inf"));
/// // Words holding the letters are not numbers.
/// assert!(find_non_finite_text("information, isNaN(x), Infinity, infinite").is_none());
/// assert!(find_non_finite_text("x=\"NaN\"").is_some());
/// ```
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{token}' (line {line}, column {column}), a number that is not finite")]
pub struct NonFiniteText {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in bytes).
    pub column: usize,
    /// The token, with its sign.
    pub token: String,
    /// Byte offset of the token (its sign included) in the text.
    pub offset: usize,
}

/// The first `NaN`, `inf` or `-inf` standing alone in `text` (no letter,
/// digit or `_` touching it), as `format!` prints non-finite floats; `None`
/// when there is none. A guard for outputs formatted outside [`crate::num`].
///
/// ```
/// use magfix_cli::output::find_non_finite_text;
/// // The first in the text, whichever it is, with its sign.
/// let t = find_non_finite_text("x=1\n+inf NaN").unwrap();
/// assert_eq!((t.line, t.column, t.offset, t.token.as_str()), (2, 1, 4, "+inf"));
/// assert_eq!(find_non_finite_text("a NaN").map(|t| t.offset), Some(2));
/// assert!(find_non_finite_text("1.5e300, -0.0, 1e-320").is_none());
/// ```
pub fn find_non_finite_text(text: &str) -> Option<NonFiniteText> {
    let b = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut first: Option<(usize, usize)> = None;
    for needle in ["NaN", "inf"] {
        for at in memchr::memmem::find_iter(b, needle.as_bytes()) {
            if first.is_some_and(|(f, _)| f < at) {
                break;
            }
            let end = at + needle.len();
            let alone = (at == 0 || !word(b[at - 1])) && b.get(end).is_none_or(|&c| !word(c));
            if alone {
                let start = if at > 0 && matches!(b[at - 1], b'-' | b'+') {
                    at - 1
                } else {
                    at
                };
                first = Some((start, end));
                break;
            }
        }
    }
    let (start, end) = first?;
    let line_start = memchr::memrchr(b'\n', &b[..start]).map_or(0, |i| i + 1);
    Some(NonFiniteText {
        line: 1 + memchr::memchr_iter(b'\n', &b[..start]).count(),
        column: 1 + start - line_start,
        token: text[start..end].to_string(),
        offset: start,
    })
}

/// A value that is not a finite number inside a JSON document about to be
/// written (the summary): serde_json would write it as `null`, silently, and
/// a `null` also means "not known" in the summary. [`to_json_checked`]
/// refuses it instead, naming where it is.
///
/// ```
/// let e = magfix_cli::output::NonFiniteJson { path: "[0].qc_after.worst_b_nt".into(), value: f64::NAN };
/// assert_eq!(e.to_string(), "[0].qc_after.worst_b_nt would be NaN, not a finite number");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path} would be {value}, not a finite number")]
pub struct NonFiniteJson {
    /// Where: `[index]` for a list element, `.name` for a field.
    pub path: String,
    /// The value refused.
    pub value: f64,
}

/// Serializes `value` as pretty JSON (with a final line break), refusing
/// any float that is not finite ([`NonFiniteJson`]) instead of letting it
/// become `null`. `Option::None` stays `null`.
///
/// ```
/// use magfix_cli::output::to_json_checked;
/// #[derive(serde::Serialize)]
/// struct S { a: f64, b: Option<f64>, c: Vec<[f64; 2]> }
/// let ok = to_json_checked(&S { a: 1.5, b: None, c: vec![[0.0, 1.0]] })?;
/// assert!(String::from_utf8(ok)?.contains("\"b\": null"));
/// let err = to_json_checked(&S { a: 1.0, b: None, c: vec![[0.0, 1.0], [f64::INFINITY, 0.0]] }).unwrap_err();
/// assert_eq!(err.to_string(), "internal error: .c[1][0] would be inf, not a finite number");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn to_json_checked<T: serde::Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, JsonError> {
    check_finite(value).map_err(|e| match e {
        CheckError::NotFinite(e) => JsonError::NotFinite(e),
        CheckError::Other(m) => JsonError::Encode(serde::ser::Error::custom(m)),
    })?;
    let mut out = serde_json::to_vec_pretty(value).map_err(JsonError::Encode)?;
    out.push(b'\n');
    Ok(out)
}

/// Checks that every float `value` serializes is finite (what
/// [`to_json_checked`] does before writing), without writing anything.
///
/// ```
/// use magfix_cli::output::{check_finite, CheckError};
/// assert!(check_finite(&[1.0, 2.0]).is_ok());
/// assert!(check_finite(&(Some(1.0), None::<f64>)).is_ok());
/// let Err(CheckError::NotFinite(e)) = check_finite(&[1.0, f64::NAN]) else { panic!() };
/// assert_eq!(e.path, "[1]");
/// ```
pub fn check_finite<T: serde::Serialize + ?Sized>(value: &T) -> Result<(), CheckError> {
    value
        .serialize(&mut finite::Checker::default())
        .map_err(|e| match e {
            finite::Error::NotFinite(e) => CheckError::NotFinite(e),
            finite::Error::Custom(m) | finite::Error::Located(m) => CheckError::Other(m),
        })
}

/// Errors of [`check_finite`]: a closed set (a float that is not finite, or
/// the value's own `Serialize` failing), matched exhaustively by the binary.
///
/// ```
/// use magfix_cli::output::{check_finite, CheckError};
/// let Err(CheckError::NotFinite(e)) = check_finite(&[[0.0, f64::NEG_INFINITY]]) else { panic!() };
/// assert_eq!(e.to_string(), "[0][1] would be -inf, not a finite number");
/// // A value whose own Serialize fails.
/// struct Bad;
/// impl serde::Serialize for Bad {
///     fn serialize<S: serde::Serializer>(&self, _: S) -> Result<S::Ok, S::Error> {
///         Err(serde::ser::Error::custom("cannot"))
///     }
/// }
/// assert_eq!(check_finite(&Bad), Err(CheckError::Other("cannot".into())));
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// A non-finite float.
    #[error(transparent)]
    NotFinite(NonFiniteJson),
    /// The value's own `Serialize` failed, with the path where: among
    /// others a warning's sentence or a state's text that would print a
    /// non-finite number (`magfix::Warning` refuses to serialize it).
    ///
    /// ```
    /// use magfix_cli::output::{check_finite, CheckError};
    /// let w = magfix::Warning::EveryRowUpHole { min_inc_deg: f64::NAN };
    /// let Err(CheckError::Other(m)) = check_finite(&[(1.0, vec![w])]) else { panic!() };
    /// assert_eq!(m, "[0][1][0]: a warning would print 'NaN', not a finite number");
    /// ```
    #[error("{0}")]
    Other(String),
}

/// Errors of [`to_json_checked`]: a closed set, as [`CheckError`]'s.
///
/// ```
/// use magfix_cli::output::{to_json_checked, JsonError};
/// let err = to_json_checked(&[f64::NAN]).unwrap_err();
/// assert!(matches!(&err, JsonError::NotFinite(e) if e.path == "[0]"));
/// assert_eq!(err.to_string(), "internal error: [0] would be NaN, not a finite number");
/// struct Bad;
/// impl serde::Serialize for Bad {
///     fn serialize<S: serde::Serializer>(&self, _: S) -> Result<S::Ok, S::Error> {
///         Err(serde::ser::Error::custom("cannot"))
///     }
/// }
/// let err = to_json_checked(&Bad).unwrap_err();
/// assert!(matches!(err, JsonError::Encode(_)));
/// assert_eq!(err.to_string(), "cannot encode JSON");
/// ```
#[derive(Debug, thiserror::Error)]
pub enum JsonError {
    /// A non-finite float.
    #[error("internal error: {0}")]
    NotFinite(NonFiniteJson),
    /// serde_json failed.
    #[error("cannot encode JSON")]
    Encode(#[source] serde_json::Error),
}

/// A serializer that writes nothing and only checks every float is finite,
/// tracking the path for the message.
mod finite {
    use super::NonFiniteJson;
    use serde::ser::{self, Serialize};

    #[derive(Debug)]
    pub(super) enum Error {
        NotFinite(NonFiniteJson),
        Custom(String),
        /// A [`Error::Custom`] with the path it came from.
        Located(String),
    }

    impl std::fmt::Display for Error {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            match self {
                Error::NotFinite(e) => e.fmt(f),
                Error::Custom(m) | Error::Located(m) => f.write_str(m),
            }
        }
    }

    impl std::error::Error for Error {}

    impl ser::Error for Error {
        fn custom<T: std::fmt::Display>(msg: T) -> Self {
            Error::Custom(msg.to_string())
        }
    }

    /// The path so far, as segments (`[3]`, `.name`).
    #[derive(Default)]
    pub(super) struct Checker {
        path: Vec<String>,
        /// Index of the next element of each open sequence.
        index: Vec<usize>,
    }

    impl Checker {
        fn float(&self, v: f64) -> Result<(), Error> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::NotFinite(NonFiniteJson {
                    path: self.path.concat(),
                    value: v,
                }))
            }
        }

        fn nested<T: Serialize + ?Sized>(&mut self, seg: String, v: &T) -> Result<(), Error> {
            self.path.push(seg);
            let r = v.serialize(&mut *self).map_err(|e| match e {
                // Where the value's own serialization refused (a warning's
                // sentence printing NaN): said once, at the deepest path.
                Error::Custom(m) => Error::Located(format!(
                    "{}: {m}",
                    self.path.concat().trim_start_matches('.')
                )),
                e => e,
            });
            self.path.pop();
            r
        }

        fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            let i = self.index.last_mut().map_or(0, |i| {
                *i += 1;
                *i - 1
            });
            self.nested(format!("[{i}]"), v)
        }

        fn open(&mut self) -> &mut Self {
            self.index.push(0);
            self
        }

        fn close(&mut self) -> Result<(), Error> {
            self.index.pop();
            Ok(())
        }
    }

    impl ser::Serializer for &mut Checker {
        type Ok = ();
        type Error = Error;
        type SerializeSeq = Self;
        type SerializeTuple = Self;
        type SerializeTupleStruct = Self;
        type SerializeTupleVariant = Self;
        type SerializeMap = Self;
        type SerializeStruct = Self;
        type SerializeStructVariant = Self;

        fn serialize_bool(self, _: bool) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i8(self, _: i8) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i16(self, _: i16) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i32(self, _: i32) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_i64(self, _: i64) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u8(self, _: u8) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u16(self, _: u16) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u32(self, _: u32) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_u64(self, _: u64) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_f32(self, v: f32) -> Result<(), Error> {
            self.float(f64::from(v))
        }
        fn serialize_f64(self, v: f64) -> Result<(), Error> {
            self.float(v)
        }
        fn serialize_char(self, _: char) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_str(self, _: &str) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_bytes(self, _: &[u8]) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_none(self) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Error> {
            v.serialize(self)
        }
        fn serialize_unit(self) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_unit_struct(self, _: &'static str) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_unit_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
        ) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_newtype_struct<T: Serialize + ?Sized>(
            self,
            _: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            v.serialize(self)
        }
        fn serialize_newtype_variant<T: Serialize + ?Sized>(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            self.nested(format!(".{variant}"), v)
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_tuple(self, _: usize) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
            _: usize,
        ) -> Result<Self, Error> {
            self.path.push(format!(".{variant}"));
            Ok(self.open())
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
            Ok(self.open())
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
            _: usize,
        ) -> Result<Self, Error> {
            self.path.push(format!(".{variant}"));
            Ok(self.open())
        }
    }

    impl ser::SerializeSeq for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeTuple for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeTupleStruct for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeTupleVariant for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.path.pop();
            self.close()
        }
    }

    impl ser::SerializeMap for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Error> {
            // Keys are checked too (a float key is a string in JSON).
            k.serialize(&mut **self)
        }
        fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
            self.element(v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeStruct for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(
            &mut self,
            key: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            self.nested(format!(".{key}"), v)
        }
        fn end(self) -> Result<(), Error> {
            self.close()
        }
    }

    impl ser::SerializeStructVariant for &mut Checker {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: Serialize + ?Sized>(
            &mut self,
            key: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            self.nested(format!(".{key}"), v)
        }
        fn end(self) -> Result<(), Error> {
            self.path.pop();
            self.close()
        }
    }
}
