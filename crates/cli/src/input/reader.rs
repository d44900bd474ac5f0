//! The reader's state machine: reading blocks, splitting records (the
//! plain fast path or csv_core), and filling batches group by group.

use super::batch::{Batch, RowRef};
use super::error::InputError;
use super::group::Group;
use super::header::{Columns, Header, resolve_columns};
use super::number::{number_slow, parse_finite};
use super::options::{Mode, ReadOptions};
use super::scan::{check_utf8, count_breaks, mid_file_parser, open_quote, split_line};
use magfix_core::{Sample, SurveyRecord, Vector3};
use std::collections::{HashMap, HashSet};
use std::io::Read;

/// Bytes read from the source at a time.
pub(super) const READ_BLOCK: usize = 1 << 20;

/// Reads a survey CSV: the header at construction, then [`Batch`]es.
///
/// ```
/// use magfix_cli::input::{ReadOptions, SurveyReader};
/// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,20000,0,40000\n";
/// let mut reader = SurveyReader::new(csv.as_bytes(), ReadOptions::default())?;
/// let mut rows = 0;
/// while let Some(batch) = reader.next_batch()? {
///     rows += batch.len();
///     reader.recycle(batch);
/// }
/// assert_eq!(rows, 1);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
pub struct SurveyReader<R> {
    src: R,
    opts: ReadOptions,
    core: csv_core::Reader,
    buf: Vec<u8>,
    pos: usize,
    eof: bool,
    fields: Vec<u8>,
    ends: Vec<usize>,
    /// Where the last record's fields are: `None` in `fields`/`ends` as
    /// csv_core wrote them; `Some(c0)` in `buf` from `c0` on, `ends` then
    /// holding each field's end relative to `c0` (fields are separated by
    /// one delimiter byte).
    in_buf: Option<usize>,
    /// Whether `core` has not read yet: its first read strips the file's
    /// BOM, so the file's first record is left to it.
    core_fresh: bool,
    /// Whether [`Self::split_plain`] may be used (`false` in tests that
    /// compare it with csv_core).
    plain_fast: bool,
    line: u64,
    prev_cr: bool,
    header: Header,
    next_row: usize,
    done: bool,
    returned_groups: HashSet<String>,
    spare: Spare,
}

/// Buffers of batches handed back with [`SurveyReader::recycle`], reused so
/// that streaming does not map fresh memory for every batch.
#[derive(Default)]
struct Spare {
    raw: Vec<Vec<u8>>,
    rows: Vec<Vec<RowRef>>,
    records: Vec<Vec<SurveyRecord>>,
}

/// The spans of one parsed record.
struct Parsed {
    /// Start of the consumed bytes (the previous record's end).
    start: usize,
    /// Start and end of the record's content (line ends trimmed).
    content: (usize, usize),
    /// Line of the content's start.
    line: u64,
    /// Line counter and CR state before the record, to rewind.
    before: (u64, bool),
    /// The content is known to be ASCII (`false`: not checked).
    ascii: bool,
}

impl<R: Read> SurveyReader<R> {
    /// Reads and checks the header.
    ///
    /// Errors: empty input, not UTF-8, duplicate names, a required column
    /// missing, the `--group-by` column missing.
    ///
    /// ```
    /// use magfix_cli::input::{InputError, ReadOptions, SurveyReader};
    /// let ok = SurveyReader::new("gx,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default());
    /// assert!(ok.is_ok());
    /// let dup = SurveyReader::new("gx,GX,gy,gz,bx,by,bz\n".as_bytes(), ReadOptions::default());
    /// assert!(matches!(dup, Err(InputError::DuplicateColumn { first: 1, second: 2, .. })));
    /// let empty = SurveyReader::new("".as_bytes(), ReadOptions::default());
    /// assert!(matches!(empty, Err(InputError::Empty)));
    /// let opts = ReadOptions { group_by: Some("well".into()), ..ReadOptions::default() };
    /// let no_group = SurveyReader::new("gx,gy,gz,bx,by,bz\n".as_bytes(), opts);
    /// assert!(matches!(no_group, Err(InputError::MissingColumn { ref why, .. }) if why == "--group-by"));
    /// ```
    pub fn new(src: R, opts: ReadOptions) -> Result<Self, InputError> {
        let core = csv_core::ReaderBuilder::new()
            .delimiter(opts.delimiter)
            .build();
        // Reserve (not touch) room for the first batch: no regrowth copies.
        let capacity = match opts.mode {
            Mode::Stream {
                first_batch_bytes, ..
            } => first_batch_bytes.saturating_add(2 * READ_BLOCK),
            Mode::Whole => 2 * READ_BLOCK,
        };
        let mut r = Self {
            src,
            opts,
            core,
            buf: Vec::with_capacity(capacity),
            pos: 0,
            eof: false,
            fields: vec![0; 1024],
            ends: vec![0; 64],
            in_buf: None,
            core_fresh: true,
            plain_fast: true,
            line: 1,
            prev_cr: false,
            header: Header {
                raw: Vec::new(),
                names: Vec::new(),
                columns: Columns {
                    required: [0; 6],
                    station: None,
                    md: None,
                    group: None,
                },
                line: 1,
            },
            next_row: 0,
            done: false,
            returned_groups: HashSet::new(),
            spare: Spare::default(),
        };
        r.fill()?;
        if r.buf.starts_with(b"\xEF\xBB\xBF") {
            r.pos = 3;
        }
        let Some((p, nfields)) = r.parse_record()? else {
            return Err(InputError::Empty);
        };
        let raw = &r.buf[p.content.0..p.content.1];
        if let Err(e) = check_utf8(p.ascii, raw) {
            return Err(r.utf8_error(&p, e.valid_up_to(), nfields, None));
        }
        let mut names = Vec::with_capacity(nfields);
        for i in 0..nfields {
            let f = r.field(i);
            names.push(String::from_utf8_lossy(f).trim().to_string());
        }
        r.header.raw = raw.to_vec();
        r.header.line = p.line;
        r.header.names = names;
        r.header.columns = resolve_columns(&r.header, r.opts.group_by.as_deref())?;
        Ok(r)
    }

    /// The header.
    ///
    /// ```
    /// # use magfix_cli::input::{ReadOptions, SurveyReader};
    /// let opts = ReadOptions { delimiter: b';', ..ReadOptions::default() };
    /// let r = SurveyReader::new("gx;gy;gz;bx;by;bz;group\n".as_bytes(), opts)?;
    /// assert_eq!(r.header().names.len(), 7);
    /// assert_eq!(r.header().columns.group, Some(6));
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Reads up to one more block; sets `eof` when the source is exhausted.
    fn fill(&mut self) -> Result<(), InputError> {
        if self.eof {
            return Ok(());
        }
        let n = (&mut self.src)
            .take(READ_BLOCK as u64)
            .read_to_end(&mut self.buf)?;
        if n == 0 {
            self.eof = true;
        }
        Ok(())
    }

    /// Field `i` of the last parsed record.
    #[inline(always)]
    fn field(&self, i: usize) -> &[u8] {
        match self.in_buf {
            Some(c0) => {
                let start = if i == 0 { 0 } else { self.ends[i - 1] + 1 };
                &self.buf[c0 + start..c0 + self.ends[i]]
            }
            None => {
                let start = if i == 0 { 0 } else { self.ends[i - 1] };
                &self.fields[start..self.ends[i]]
            }
        }
    }

    /// The fast path of [`Self::parse_record`]: a line without quote bytes,
    /// complete in the buffer, split in place. It reads exactly what
    /// csv_core would (at a record boundary csv_core skips line-end bytes,
    /// ends the record at the next CR or LF and consumes that byte; without
    /// a quote byte nothing else is special). `None` leaves the line to
    /// csv_core (quotes, the end of the buffer, the file's first record, a
    /// delimiter that is itself special).
    #[inline]
    fn split_plain(&mut self) -> Option<(Parsed, usize)> {
        let d = self.opts.delimiter;
        if self.core_fresh || !self.plain_fast || !d.is_ascii() || matches!(d, b'"' | b'\r' | b'\n')
        {
            return None;
        }
        let start = self.pos;
        let rest = &self.buf[start..];
        let lead = rest
            .iter()
            .take_while(|b| matches!(b, b'\r' | b'\n'))
            .count();
        let line = &rest[lead..];
        let (term, n, ascii) = split_line(line, d, &mut self.ends)?;
        let before = (self.line, self.prev_cr);
        if lead > 0 {
            self.line += count_breaks(&rest[..lead], &mut self.prev_cr);
        }
        let at = self.line;
        // The content (not empty, no line break) then its terminator.
        self.line += 1;
        self.prev_cr = line[term] == b'\r';
        let c0 = start + lead;
        self.pos = c0 + term + 1;
        self.in_buf = Some(c0);
        Some((
            Parsed {
                start,
                content: (c0, c0 + term),
                line: at,
                before,
                ascii,
            },
            n,
        ))
    }

    /// Parses the next record into `fields`/`ends`; `None` at the end.
    fn parse_record(&mut self) -> Result<Option<(Parsed, usize)>, InputError> {
        if let Some(r) = self.split_plain() {
            return Ok(Some(r));
        }
        self.in_buf = None;
        self.core_fresh = false;
        let start = self.pos;
        let before = (self.line, self.prev_cr);
        let (mut nout, mut nend) = (0usize, 0usize);
        loop {
            // csv_core reads an empty slice as the end of the input: never
            // hand it one while the source has more (a record ending exactly
            // at a read-block boundary would otherwise end the file).
            if self.pos == self.buf.len() && !self.eof {
                self.fill()?;
                continue;
            }
            let input = &self.buf[self.pos..];
            let (res, nin, o, e) =
                self.core
                    .read_record(input, &mut self.fields[nout..], &mut self.ends[nend..]);
            self.pos += nin;
            nout += o;
            nend += e;
            match res {
                csv_core::ReadRecordResult::InputEmpty => {
                    if self.eof {
                        // An empty input makes csv_core finish the record.
                        continue;
                    }
                    self.fill()?;
                }
                csv_core::ReadRecordResult::OutputFull => {
                    let n = self.fields.len() * 2;
                    self.fields.resize(n, 0);
                }
                csv_core::ReadRecordResult::OutputEndsFull => {
                    let n = self.ends.len() * 2;
                    self.ends.resize(n, 0);
                }
                csv_core::ReadRecordResult::Record => {
                    let end = self.pos;
                    let bytes = &self.buf[start..end];
                    let lead = bytes
                        .iter()
                        .take_while(|b| matches!(b, b'\r' | b'\n'))
                        .count();
                    let trail = bytes[lead..]
                        .iter()
                        .rev()
                        .take_while(|b| matches!(b, b'\r' | b'\n'))
                        .count();
                    let c0 = start + lead;
                    let c1 = end - trail;
                    self.line += count_breaks(&self.buf[start..c0], &mut self.prev_cr);
                    let line = self.line;
                    // Only a record that the end of the input finished can
                    // hold a quote still open (off the hot path).
                    if self.eof && end == self.buf.len() {
                        if let Some((at, field)) =
                            open_quote(&self.buf[c0..end], self.opts.delimiter)
                        {
                            return Err(self.unclosed_quote(line, &self.buf[c0..c0 + at], field));
                        }
                    }
                    self.line += count_breaks(&self.buf[c0..end], &mut self.prev_cr);
                    return Ok(Some((
                        Parsed {
                            start,
                            content: (c0, c1),
                            line,
                            before,
                            ascii: false,
                        },
                        nend,
                    )));
                }
                csv_core::ReadRecordResult::End => return Ok(None),
            }
        }
    }

    /// The error for a quote opened after `before` (the record's content up
    /// to it, from line `line`) in field `field` (0-based).
    #[cold]
    fn unclosed_quote(&self, line: u64, before: &[u8], field: usize) -> InputError {
        let mut cr = false;
        let line = line + count_breaks(before, &mut cr);
        let column = match self.header.names.get(field) {
            Some(n) => format!("column '{n}' (field {})", field + 1),
            None => format!("field {}", field + 1),
        };
        InputError::UnclosedQuote { line, column }
    }

    /// The error for invalid UTF-8 at byte `valid` of the record's content.
    fn utf8_error(
        &self,
        p: &Parsed,
        valid: usize,
        nfields: usize,
        names: Option<&[String]>,
    ) -> InputError {
        let mut cr = false;
        let line = p.line + count_breaks(&self.buf[p.content.0..p.content.0 + valid], &mut cr);
        let column = (0..nfields)
            .find(|&i| std::str::from_utf8(self.field(i)).is_err())
            .map(|i| match names.and_then(|n| n.get(i)) {
                Some(n) => n.clone(),
                None => format!("field {}", i + 1),
            });
        InputError::NotUtf8 { line, column }
    }

    /// Reads the next batch of complete groups; `None` after the last.
    ///
    /// Errors name the line and column. In [`Mode::Stream`], a group label
    /// already returned in an earlier batch gives
    /// [`InputError::GroupReappears`].
    ///
    /// ```
    /// # use magfix_cli::input::{InputError, ReadOptions, SurveyReader};
    /// let csv = "gx,gy,gz,bx,by,bz\n0,0,1,1,0,1\n0,0,0,1,0,1\n";
    /// let mut r = SurveyReader::new(csv.as_bytes(), ReadOptions::default())?;
    /// let err = r.next_batch().unwrap_err();
    /// assert!(matches!(err, InputError::ZeroGravity { line: 3, .. }));
    /// # Ok::<(), InputError>(())
    /// ```
    pub fn next_batch(&mut self) -> Result<Option<Batch>, InputError> {
        if self.done {
            return Ok(None);
        }
        // Row spans index the reader's buffer, which the batch takes over at
        // the end; `base` is where this batch's bytes begin.
        let base = self.pos;
        let mut batch = Batch::new(Vec::new(), self.next_row);
        batch.rows = self.spare.rows.pop().unwrap_or_default();
        let result = self.fill_batch(&mut batch, base);
        // Hand the batch its bytes; keep the unparsed tail for the next one,
        // in a buffer big enough for a whole batch (no regrowth copies).
        let cut = self.pos;
        let want = match self.opts.mode {
            Mode::Stream { batch_bytes, .. } => batch_bytes.saturating_add(2 * READ_BLOCK),
            Mode::Whole => READ_BLOCK,
        };
        let mut tail = match self.spare.raw.pop() {
            Some(v) if v.capacity() >= want => v,
            _ => Vec::with_capacity(want),
        };
        tail.extend_from_slice(self.buf.get(cut..).unwrap_or_default());
        self.buf.truncate(cut);
        batch.raw = std::mem::replace(&mut self.buf, tail);
        self.pos = 0;
        result?;
        if batch.is_empty() {
            return Ok(None);
        }
        for g in &batch.groups {
            self.returned_groups.insert(g.label.clone());
        }
        batch.group_ids = HashMap::new();
        Ok(Some(batch))
    }

    /// Hands a processed batch back so its buffers are reused for later
    /// batches (optional: a dropped batch just frees them).
    ///
    /// ```
    /// # use magfix_cli::input::{Mode, ReadOptions, SurveyReader};
    /// let opts = ReadOptions {
    ///     mode: Mode::Stream { batch_bytes: 1, first_batch_bytes: 1 },
    ///     ..ReadOptions::default()
    /// };
    /// let csv = "group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,0,1\nB,0,0,1,1,0,1\n";
    /// let mut r = SurveyReader::new(csv.as_bytes(), opts)?;
    /// let mut labels = Vec::new();
    /// while let Some(batch) = r.next_batch()? {
    ///     labels.push(batch.groups[0].label.clone());
    ///     r.recycle(batch); // its buffers serve the next batch
    /// }
    /// assert_eq!(labels, ["A", "B"]);
    /// # Ok::<(), magfix_cli::input::InputError>(())
    /// ```
    pub fn recycle(&mut self, batch: Batch) {
        let Batch {
            mut raw,
            mut rows,
            groups,
            ..
        } = batch;
        raw.clear();
        rows.clear();
        // Two of each are in flight at most (one read while one is processed).
        if self.spare.raw.len() < 2 {
            self.spare.raw.push(raw);
        }
        if self.spare.rows.len() < 2 {
            self.spare.rows.push(rows);
        }
        for g in groups {
            if self.spare.records.len() >= 256 {
                break;
            }
            let mut r = g.records;
            r.clear();
            self.spare.records.push(r);
        }
    }

    fn fill_batch(&mut self, batch: &mut Batch, base: usize) -> Result<(), InputError> {
        let ncols = self.header.names.len();
        let cols = self.header.columns.clone();
        let mut last_group: Option<u32> = None;
        loop {
            let Some((p, nfields)) = self.parse_record()? else {
                self.done = true;
                return Ok(());
            };
            // Group label first: it decides whether the batch ends here.
            let label: &[u8] = match cols.group {
                Some(gc) if gc < nfields => self.field(gc).trim_ascii(),
                _ => b"",
            };
            let same =
                last_group.is_some_and(|g| batch.groups[g as usize].label.as_bytes() == label);
            if !same {
                if let Mode::Stream {
                    batch_bytes,
                    first_batch_bytes,
                } = self.opts.mode
                {
                    let limit = if batch.first_row == 0 {
                        first_batch_bytes
                    } else {
                        batch_bytes
                    };
                    if !batch.is_empty() && p.start - base >= limit {
                        // Rewind: this record starts the next batch. A fresh
                        // parser at a record boundary reads it the same way.
                        self.pos = p.start;
                        (self.line, self.prev_cr) = p.before;
                        // It has read already (no BOM to strip): the fast
                        // path may take this record, as csv_core would.
                        self.core = mid_file_parser(self.opts.delimiter);
                        return Ok(());
                    }
                }
            }
            let raw = &self.buf[p.content.0..p.content.1];
            if let Err(e) = check_utf8(p.ascii, raw) {
                return Err(self.utf8_error(
                    &p,
                    e.valid_up_to(),
                    nfields,
                    Some(&self.header.names),
                ));
            }
            if nfields != ncols {
                return Err(InputError::Ragged {
                    line: p.line,
                    found: nfields,
                    expected: ncols,
                    missing: self.header.names.get(nfields).cloned(),
                });
            }
            let gid = if same {
                last_group.unwrap_or(0)
            } else {
                let label = String::from_utf8_lossy(label);
                match batch.group_ids.get(label.as_ref()) {
                    Some(&g) => g,
                    None => {
                        if self.returned_groups.contains(label.as_ref()) {
                            return Err(InputError::GroupReappears {
                                line: p.line,
                                column: cols
                                    .group
                                    .map(|c| self.header.names[c].clone())
                                    .unwrap_or_default(),
                                group: label.into_owned(),
                            });
                        }
                        let g = batch.groups.len() as u32;
                        let label = label.into_owned();
                        let mut group = Group::new(label.clone());
                        group.records = self.spare.records.pop().unwrap_or_default();
                        batch.groups.push(group);
                        batch.group_ids.insert(label, g);
                        g
                    }
                }
            };
            last_group = Some(gid);
            let record = self.typed_record(&p, &cols)?;
            let group = &mut batch.groups[gid as usize];
            let station = match cols.station {
                Some(sc) => group
                    .station_id(self.field(sc).trim_ascii())
                    .ok_or_else(|| InputError::TooManyStations {
                        line: p.line,
                        column: self.header.names[sc].clone(),
                        group: group.label.clone(),
                    })?,
                None => None,
            };
            let index = group.records.len() as u32;
            group.records.push(SurveyRecord { station, ..record });
            batch.rows.push(RowRef {
                start: p.content.0,
                end: p.content.1,
                line: p.line,
                group: gid,
                index,
            });
            self.next_row += 1;
        }
    }

    #[inline]
    fn number(&self, i: usize, line: u64) -> Result<f64, InputError> {
        let f = self.field(i).trim_ascii();
        // The common case: a finite number.
        if let Some(v) = parse_finite(f) {
            return Ok(v);
        }
        self.number_slow(i, f, line)
    }

    /// [`Self::number`] for cells that are not finite numbers.
    #[cold]
    #[inline(never)]
    fn number_slow(&self, i: usize, f: &[u8], line: u64) -> Result<f64, InputError> {
        number_slow(f, line, i + 1, || self.header.names[i].clone())
    }

    #[inline]
    fn typed_record(&self, p: &Parsed, cols: &Columns) -> Result<SurveyRecord, InputError> {
        let mut v = [0.0; 6];
        for (slot, &c) in v.iter_mut().zip(&cols.required) {
            *slot = self.number(c, p.line)?;
        }
        let mut r = record(v, self.next_row, p.line, &self.opts, |i| {
            self.header.names[cols.required[i]].as_str()
        })?;
        r.md = match cols.md {
            Some(mc) if !self.field(mc).trim_ascii().is_empty() => Some(self.number(mc, p.line)?),
            _ => None,
        };
        Ok(r)
    }
}

/// The record of one row from its six readings `v` (gx, gy, gz, bx, by,
/// bz as the input has them): an all-zero G or B is an error naming
/// `line` and the three columns (`name(i)` names reading `i`); the axis
/// maps of `opts` put G and B in magfix's tool frame. `row` is the 0-based
/// data row. The station and md are left for the caller (the reader
/// parses md after these checks).
///
/// ```
/// use magfix_cli::input::{record, InputError, ReadOptions};
/// let names = ["gx", "gy", "gz", "bx", "by", "bz"];
/// let r = record([0.0, 0.0, 1.0, 2e4, 0.0, 4e4], 5, 7, &ReadOptions::default(), |i| names[i])?;
/// assert_eq!((r.row, r.md, r.sample.b.x), (5, None, 2e4));
/// let e = record([0.0; 6], 0, 2, &ReadOptions::default(), |i| names[i]).unwrap_err();
/// assert!(matches!(e, InputError::ZeroGravity { line: 2, .. }));
/// # Ok::<(), InputError>(())
/// ```
#[inline]
pub fn record<'a>(
    v: [f64; 6],
    row: usize,
    line: u64,
    opts: &ReadOptions,
    name: impl Fn(usize) -> &'a str,
) -> Result<SurveyRecord, InputError> {
    let names = |idx: std::ops::Range<usize>| idx.map(&name).collect::<Vec<_>>().join(", ");
    if v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0 {
        return Err(InputError::ZeroGravity {
            line,
            columns: names(0..3),
        });
    }
    if v[3] == 0.0 && v[4] == 0.0 && v[5] == 0.0 {
        return Err(InputError::ZeroField {
            line,
            columns: names(3..6),
        });
    }
    let mut g = Vector3::new(v[0], v[1], v[2]);
    let mut b = Vector3::new(v[3], v[4], v[5]);
    if !opts.g_axes.is_identity() {
        g = opts.g_axes.apply(&g);
    }
    if !opts.b_axes.is_identity() {
        b = opts.b_axes.apply(&b);
    }
    Ok(SurveyRecord {
        row,
        station: None,
        md: None,
        sample: Sample::new(g, b),
    })
}

/// A whole survey read at once: header and one batch.
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// let s = read_survey("gx,gy,gz,bx,by,bz,md\n0,0,1,1,0,1,12.5\n".as_bytes(), ReadOptions::default())?;
/// assert_eq!(s.header.columns.md, Some(6));
/// assert_eq!(s.batch.groups[0].records[0].md, Some(12.5));
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// The header.
    pub header: Header,
    /// All rows.
    pub batch: Batch,
}

/// What the tests of the record splitting look into.
#[cfg(test)]
impl<R: Read> SurveyReader<R> {
    /// Turns the in-place split of plain lines on or off (tests compare
    /// the two paths).
    pub(super) fn set_plain_fast(&mut self, on: bool) {
        self.plain_fast = on;
    }

    /// The next record: its fields, start, content start and line, and
    /// the line counter and CR state after it.
    #[allow(clippy::type_complexity)]
    pub(super) fn next_record_spans(
        &mut self,
    ) -> Result<Option<(Vec<Vec<u8>>, usize, usize, u64, u64, bool)>, InputError> {
        let Some((p, n)) = self.parse_record()? else {
            return Ok(None);
        };
        let fields = (0..n).map(|i| self.field(i).to_vec()).collect();
        assert_eq!(self.pos, self.buf.len().min(self.pos));
        Ok(Some((
            fields,
            p.start,
            p.content.0,
            p.line,
            self.line,
            self.prev_cr,
        )))
    }
}

/// Reads a whole survey (groups may be interleaved).
///
/// ```
/// use magfix_cli::input::{read_survey, ReadOptions};
/// let s = read_survey("gx,gy,gz,bx,by,bz\n0,0,1,1,2,3\n".as_bytes(), ReadOptions::default())?;
/// assert_eq!(s.batch.groups[0].records[0].sample.b.z, 3.0);
/// # Ok::<(), magfix_cli::input::InputError>(())
/// ```
pub fn read_survey<R: Read>(src: R, opts: ReadOptions) -> Result<Survey, InputError> {
    let mut r = SurveyReader::new(
        src,
        ReadOptions {
            mode: Mode::Whole,
            ..opts
        },
    )?;
    let batch = r.next_batch()?.unwrap_or_else(|| Batch::new(Vec::new(), 0));
    Ok(Survey {
        header: r.header.clone(),
        batch,
    })
}
