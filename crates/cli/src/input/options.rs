//! How a survey file is read: delimiter, tool-frame axes, grouping, and
//! streaming or whole-file mode with its batch sizes.

use magfix_core::AxisMap;

/// Whether the reader may cut the file into batches.
///
/// ```
/// use magfix_cli::input::{InputError, Mode, ReadOptions, SurveyReader};
/// // Tiny batches: every change of group label ends a batch.
/// let opts = ReadOptions {
///     mode: Mode::Stream { batch_bytes: 1, first_batch_bytes: 1 },
///     ..ReadOptions::default()
/// };
/// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\nA,0,0,1,1,0,1\n";
/// let mut reader = SurveyReader::new(csv.as_bytes(), opts)?;
/// assert_eq!(reader.next_batch()?.map(|b| b.groups[0].label.clone()).as_deref(), Some("A"));
/// // Group A comes back after its batch was returned: streaming cannot go on.
/// let err = loop {
///     match reader.next_batch() {
///         Ok(Some(_)) => continue,
///         Ok(None) => panic!("expected an error"),
///         Err(e) => break e,
///     }
/// };
/// assert!(matches!(err, InputError::GroupReappears { ref group, .. } if group == "A"));
/// // Read whole, the same file is fine.
/// let mut whole = SurveyReader::new(csv.as_bytes(), ReadOptions { mode: Mode::Whole, ..ReadOptions::default() })?;
/// assert_eq!(whole.next_batch()?.map(|b| b.groups.len()), Some(2));
/// # Ok::<(), InputError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Return a batch once it holds at least `batch_bytes` of input
    /// (`first_batch_bytes` for the first one) and the group label changes.
    /// Groups must then be contiguous — except within the first batch, which
    /// is why it may be larger: files smaller than it are read whole.
    Stream {
        /// Input bytes per batch (at least; a batch always holds whole groups).
        batch_bytes: usize,
        /// Input bytes of the first batch.
        first_batch_bytes: usize,
    },
    /// Read the whole input as one batch; groups may be interleaved.
    Whole,
}

/// Default batch size of [`Mode::Stream`]: 8 MiB of input (about 100 000
/// rows: enough work to share between threads, little memory).
///
/// ```
/// use magfix_cli::input::{Mode, DEFAULT_BATCH_BYTES, DEFAULT_FIRST_BATCH_BYTES};
/// assert_eq!(DEFAULT_BATCH_BYTES, 8 * 1024 * 1024);
/// assert!(DEFAULT_BATCH_BYTES <= DEFAULT_FIRST_BATCH_BYTES);
/// let _streaming = Mode::Stream {
///     batch_bytes: DEFAULT_BATCH_BYTES,
///     first_batch_bytes: DEFAULT_FIRST_BATCH_BYTES,
/// };
/// ```
pub const DEFAULT_BATCH_BYTES: usize = 8 << 20;

/// Default size of the first batch of [`Mode::Stream`] when the input cannot
/// be read twice (standard input, or output to standard output): 16 MiB of
/// input (about 200 000 rows). Groups may interleave freely within it.
///
/// ```
/// use magfix_cli::input::{DEFAULT_BATCH_BYTES, DEFAULT_FIRST_BATCH_BYTES};
/// assert_eq!(DEFAULT_FIRST_BATCH_BYTES, 16 * 1024 * 1024);
/// assert_eq!(DEFAULT_FIRST_BATCH_BYTES, 2 * DEFAULT_BATCH_BYTES);
/// ```
pub const DEFAULT_FIRST_BATCH_BYTES: usize = 16 << 20;

/// Size of the first batch when the input can be read a second time (a file
/// path, written to a file): 2 MiB of input (about 27 000 rows). Nothing is
/// corrected before the first batch is read, so a small one gets both cores
/// to work early, and peak memory is lower (numbers in
/// `benches/README.md`). Interleaved groups then show up early, and the file is read
/// again whole ([`crate::run::run`]), having wasted at most this much
/// parsing.
///
/// ```
/// use magfix_cli::input::{DEFAULT_BATCH_BYTES, REREADABLE_FIRST_BATCH_BYTES};
/// assert_eq!(REREADABLE_FIRST_BATCH_BYTES, 2 * 1024 * 1024);
/// assert!(REREADABLE_FIRST_BATCH_BYTES < DEFAULT_BATCH_BYTES);
/// ```
pub const REREADABLE_FIRST_BATCH_BYTES: usize = 2 << 20;

/// Options of [`SurveyReader`](super::SurveyReader).
///
/// ```
/// use magfix_cli::input::{Mode, ReadOptions};
/// let o = ReadOptions::default();
/// assert_eq!(o.delimiter, b',');
/// assert_eq!(o.mode, Mode::Whole);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadOptions {
    /// Field delimiter (ASCII), `,` by default.
    pub delimiter: u8,
    /// Column whose values define the groups; `None` = the `group` column
    /// when present, else one group named "".
    pub group_by: Option<String>,
    /// Batching.
    pub mode: Mode,
    /// How the file's gx, gy, gz map onto magfix's tool frame (applied as
    /// each record is built; identity by default).
    pub g_axes: AxisMap,
    /// How the file's bx, by, bz map onto magfix's tool frame.
    pub b_axes: AxisMap,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            delimiter: b',',
            group_by: None,
            mode: Mode::Whole,
            g_axes: AxisMap::IDENTITY,
            b_axes: AxisMap::IDENTITY,
        }
    }
}
