//! A batch of rows: their raw bytes in one buffer, their lines, and the
//! typed records by group.

use super::group::Group;
use std::collections::HashMap;

/// One row of a batch: its bytes `raw[start..end]`, its line, its group
/// and its index among the group's records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct RowRef {
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) line: u64,
    pub(super) group: u32,
    pub(super) index: u32,
}

/// A run of complete groups read from the input: typed records per group, and
/// the raw bytes and line of every row, in input order.
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// // Interleaved groups: the batch keeps both the file order and the groups.
/// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,2,0,1\nA,0,0,1,3,0,1\n";
/// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
/// assert_eq!(batch.first_row, 0);
/// assert_eq!(batch.groups.len(), 2);
/// assert_eq!(batch.groups[0].records.len(), 2);
/// assert_eq!(batch.groups[0].records[1].row, 2);
/// assert_eq!(batch.raw_row(1), b"B,0,0,1,2,0,1");
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    pub(super) raw: Vec<u8>,
    pub(super) rows: Vec<RowRef>,
    /// The groups, in order of first appearance.
    pub groups: Vec<Group>,
    /// 0-based data row index (in the file) of the batch's first row.
    pub first_row: usize,
    pub(super) group_ids: HashMap<String, u32>,
}

impl Batch {
    pub(super) fn new(raw: Vec<u8>, first_row: usize) -> Self {
        Self {
            raw,
            rows: Vec::new(),
            groups: Vec::new(),
            first_row,
            group_ids: HashMap::new(),
        }
    }

    /// Count of data rows.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n0,0,1,1,0,1\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.len(), 2);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// `true` without data rows.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let header_only = read_survey("gx,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default())?;
    /// assert!(header_only.batch.is_empty());
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The raw bytes of row `i` (0-based within the batch) as in the file,
    /// without the line end.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// // CRLF line ends are not part of the row; quoting is kept as written.
    /// let csv = "gx,gy,gz,bx,by,bz,note\r\n0,0,1,1,0,1,\"a, b\"\r\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.raw_row(0), b"0,0,1,1,0,1,\"a, b\"");
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn raw_row(&self, i: usize) -> &[u8] {
        let r = &self.rows[i];
        &self.raw[r.start..r.end]
    }

    /// The line (editor numbering, header = 1) where row `i` starts.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// // A line break inside a quoted field counts, as in an editor.
    /// let csv = "gx,gy,gz,bx,by,bz,note\n0,0,1,1,0,1,\"two\nlines\"\n0,0,1,1,0,1,x\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.line(0), 2);
    /// assert_eq!(batch.line(1), 4);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn line(&self, i: usize) -> u64 {
        self.rows[i].line
    }

    /// Group index (into [`Batch::groups`]) and position within the group's
    /// records of row `i`.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\nA,0,0,1,1,0,1\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.row_group(1), (1, 0)); // group B, its first record
    /// assert_eq!(batch.row_group(2), (0, 1)); // group A, its second record
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn row_group(&self, i: usize) -> (usize, usize) {
        let r = &self.rows[i];
        (r.group as usize, r.index as usize)
    }

    /// The line of the row with 0-based file data row index `row`, when it
    /// is in this batch.
    ///
    /// ```
    /// # use magfix_cli::input::{read_survey, ReadOptions};
    /// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n\n0,0,1,1,0,1\n";
    /// let batch = read_survey(csv.as_bytes(), ReadOptions::default())?.batch;
    /// assert_eq!(batch.line_of_row(1), Some(4)); // after a blank line
    /// assert_eq!(batch.line_of_row(2), None);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn line_of_row(&self, row: usize) -> Option<u64> {
        let i = row.checked_sub(self.first_row)?;
        self.rows.get(i).map(|r| r.line)
    }
}
