//! Header rules: the required, optional and carried-through columns.

use super::error::InputError;
use std::collections::HashMap;

/// Names of the required columns, in the order of [`Columns::required`].
///
/// ```
/// use magfix_cli::input::{read_survey, InputError, ReadOptions, REQUIRED};
/// assert_eq!(REQUIRED.join(","), "gx,gy,gz,bx,by,bz");
/// // A header without `bz` is refused, naming the column.
/// let err = read_survey("gx,gy,gz,bx,by\n".as_bytes(), ReadOptions::default()).unwrap_err();
/// assert!(matches!(err, InputError::MissingColumn { ref column, .. } if column == REQUIRED[5]));
/// ```
pub const REQUIRED: [&str; 6] = ["gx", "gy", "gz", "bx", "by", "bz"];

/// Positions (0-based field indices) of the columns with a meaning.
///
/// ```
/// use magfix_cli::input::{ReadOptions, SurveyReader};
/// let r = SurveyReader::new("Station,gx,gy,gz,bx,by,bz,MD\n".as_bytes(), ReadOptions::default())?;
/// let c = &r.header().columns;
/// assert_eq!(c.required, [1, 2, 3, 4, 5, 6]);
/// assert_eq!(c.station, Some(0));
/// assert_eq!(c.md, Some(7));
/// assert_eq!(c.group, None);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// `gx, gy, gz, bx, by, bz`.
    pub required: [usize; 6],
    /// `station`.
    pub station: Option<usize>,
    /// `md`.
    pub md: Option<usize>,
    /// The grouping column (`--group-by`, or `group`).
    pub group: Option<usize>,
}

/// The header row.
///
/// ```
/// use magfix_cli::input::{ReadOptions, SurveyReader};
/// // A byte-order mark and a blank line before the header.
/// let r = SurveyReader::new("\u{feff}\n GX ,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default())?;
/// let h = r.header();
/// assert_eq!(h.raw, b" GX ,gy,gz,bx,by,bz");
/// assert_eq!(h.names[0], "GX");
/// assert_eq!(h.line, 2);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// Raw bytes of the header row as in the file (no BOM, no line end).
    pub raw: Vec<u8>,
    /// Column names, surrounding spaces removed, case as written.
    pub names: Vec<String>,
    /// Where the meaningful columns are.
    pub columns: Columns,
    /// Line of the header (1 unless blank lines precede it).
    pub line: u64,
}

impl Header {
    /// 0-based index of a column by name (case-insensitive, spaces ignored).
    ///
    /// ```
    /// # use magfix_cli::input::{ReadOptions, SurveyReader};
    /// let r = SurveyReader::new(" GX ,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default())?;
    /// assert_eq!(r.header().find("gx"), Some(0));
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn find(&self, name: &str) -> Option<usize> {
        let want = name.trim();
        self.names.iter().position(|n| n.eq_ignore_ascii_case(want))
    }
}

/// The columns of a header: duplicate names (case-insensitive) refused, the
/// required ones found, the group column (`group_by`, else `group`).
pub(super) fn resolve_columns(h: &Header, group_by: Option<&str>) -> Result<Columns, InputError> {
    let line = h.line;
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, n) in h.names.iter().enumerate() {
        if n.is_empty() {
            continue;
        }
        if let Some(&first) = seen.get(&n.to_ascii_lowercase()) {
            return Err(InputError::DuplicateColumn {
                line,
                name: h.names[first].clone(),
                first: first + 1,
                second: i + 1,
            });
        }
        seen.insert(n.to_ascii_lowercase(), i);
    }
    let found = || h.names.join(", ");
    let mut required = [0; 6];
    for (slot, name) in required.iter_mut().zip(REQUIRED) {
        *slot = h.find(name).ok_or_else(|| InputError::MissingColumn {
            line,
            column: name.to_string(),
            why: String::new(),
            found: found(),
        })?;
    }
    let group = match group_by {
        Some(g) => Some(h.find(g).ok_or_else(|| InputError::MissingColumn {
            line,
            column: g.trim().to_string(),
            why: "--group-by".to_string(),
            found: found(),
        })?),
        None => h.find("group"),
    };
    Ok(Columns {
        required,
        station: h.find("station"),
        md: h.find("md"),
        group,
    })
}

/// The header rules for column names from elsewhere (a data frame's):
/// `names` with surrounding spaces removed, `line` the header's line for
/// the errors. The reader applies the same rules to a file's header.
///
/// ```
/// use magfix_cli::input::{resolve_names, InputError};
/// let names: Vec<String> = ["Well", "GX", "gy", "gz", "bx", "by", "bz"].map(String::from).into();
/// let c = resolve_names(&names, 1, Some("well"))?;
/// assert_eq!((c.required[0], c.group), (1, Some(0)));
/// let dup: Vec<String> = ["gx", "Gx"].map(String::from).into();
/// assert!(matches!(resolve_names(&dup, 1, None), Err(InputError::DuplicateColumn { .. })));
/// # Ok::<(), InputError>(())
/// ```
pub fn resolve_names(
    names: &[String],
    line: u64,
    group_by: Option<&str>,
) -> Result<Columns, InputError> {
    let h = Header {
        raw: Vec::new(),
        names: names.to_vec(),
        columns: Columns {
            required: [0; 6],
            station: None,
            md: None,
            group: None,
        },
        line,
    };
    resolve_columns(&h, group_by)
}
