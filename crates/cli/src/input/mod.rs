//! Reading survey CSV files into typed records, batch by batch.
//!
//! The reader follows `conventions.md`: a header row is required; column
//! names are matched case-insensitively with surrounding spaces ignored; the
//! required columns are `gx, gy, gz, bx, by, bz`; `station`, `group` and `md`
//! are optional and have a meaning; every other column is carried through.
//! Input is UTF-8 with or without a byte-order mark, with LF, CRLF (or CR)
//! line ends.
//!
//! The raw bytes of every data row are kept (one buffer per [`Batch`], not one
//! allocation per row), so writers can copy the input columns through
//! byte for byte, quoting included.
//!
//! **Line numbers** in errors are the lines an editor shows: the header is
//! line 1 (blank lines and line breaks inside quoted fields count).
//!
//! Streaming: in [`Mode::Stream`] the reader returns batches of *complete*
//! groups, cutting only where the group label changes; memory is bounded by
//! the batch size or the largest group. A group that reappears after its batch
//! was returned ends streaming with [`InputError::GroupReappears`]: then the
//! whole file is needed ([`Mode::Whole`]).
//!
//! ```
//! use magfix_cli::input::{ReadOptions, SurveyReader};
//! let csv = "group,gx,gy,gz,bx,by,bz,note\n\
//!            A,0,0,1,20000,0,40000,\"first, quoted\"\n\
//!            B,0,-0.5,0.8660254,20000,0,40000,x\n";
//! let mut reader = SurveyReader::new(csv.as_bytes(), ReadOptions::default())?;
//! let batch = reader.next_batch()?.expect("one batch");
//! assert_eq!(batch.len(), 2);
//! assert_eq!(batch.groups[1].label, "B");
//! assert_eq!(batch.raw_row(0), b"A,0,0,1,20000,0,40000,\"first, quoted\"");
//! assert_eq!(batch.line(1), 3);
//! assert!(reader.next_batch()?.is_none());
//! # Ok::<(), magfix_cli::input::InputError>(())
//! ```

mod batch;
mod error;
mod group;
mod header;
mod number;
mod options;
mod reader;
#[cfg(test)]
mod review_tests;
mod scan;
#[cfg(test)]
mod tests;

pub use batch::Batch;
pub use error::InputError;
pub use group::Group;
pub use header::{Columns, Header, REQUIRED, resolve_names};
pub use number::parse_number;
pub use options::{
    DEFAULT_BATCH_BYTES, DEFAULT_FIRST_BATCH_BYTES, Mode, REREADABLE_FIRST_BATCH_BYTES, ReadOptions,
};
pub use reader::{Survey, SurveyReader, read_survey, record};
