//! Byte scanning of records: line breaks (SIMD via memchr), quotes, UTF-8,
//! and the SWAR splitting of a plain (unquoted) line into fields.

/// A fresh csv_core parser for reading on from a record boundary inside the
/// file. csv_core drops a UTF-8 BOM at the start of a parser's first input
/// (the file's BOM); here those bytes would be data, the start of a row's
/// first cell. A blank line, which csv_core skips without a record, is fed
/// first so that it has already read.
pub(super) fn mid_file_parser(delimiter: u8) -> csv_core::Reader {
    let mut core = csv_core::ReaderBuilder::new().delimiter(delimiter).build();
    let _ = core.read_record(b"\n", &mut [], &mut []);
    core
}

/// Counts line breaks — LF, CRLF and a lone CR each count once — carrying
/// whether the previous byte was a CR across calls.
#[inline]
pub(super) fn count_breaks(bytes: &[u8], prev_cr: &mut bool) -> u64 {
    let Some(&last) = bytes.last() else {
        return 0;
    };
    // The common case, a record's content without line breaks (SIMD scan).
    if memchr::memchr2(b'\n', b'\r', bytes).is_none() {
        *prev_cr = false;
        return 0;
    }
    let lf = memchr::memchr_iter(b'\n', bytes).count() as u64;
    let cr = memchr::memchr_iter(b'\r', bytes).count() as u64;
    let n = if cr == 0 {
        lf - u64::from(*prev_cr && bytes[0] == b'\n')
    } else {
        let mut n = 0;
        let mut p = *prev_cr;
        for &b in bytes {
            n += u64::from(b == b'\r' || (b == b'\n' && !p));
            p = b == b'\r';
        }
        n
    };
    *prev_cr = last == b'\r';
    n
}

/// Where a quoted field that `record` (one record's bytes, as csv_core read
/// them, from its first content byte) leaves open begins: the offset of its
/// opening quote and the field's 0-based index; `None` when every quoted
/// field is closed. Follows csv_core's rules: a quote opens a quoted field
/// only as a field's first byte, `""` inside one is a literal quote, and
/// after the closing quote the field continues unquoted.
pub(super) fn open_quote(record: &[u8], delimiter: u8) -> Option<(usize, usize)> {
    #[derive(PartialEq)]
    enum State {
        Start,
        Plain,
        Quoted,
        QuoteInQuoted,
    }
    if memchr::memchr(b'"', record).is_none() {
        return None;
    }
    let (mut state, mut field, mut opened) = (State::Start, 0usize, 0usize);
    for (i, &b) in record.iter().enumerate() {
        state = match state {
            State::Start | State::Plain if b == delimiter => {
                field += 1;
                State::Start
            }
            State::Start if b == b'"' => {
                opened = i;
                State::Quoted
            }
            State::Start | State::Plain => State::Plain,
            State::Quoted if b == b'"' => State::QuoteInQuoted,
            State::Quoted => State::Quoted,
            State::QuoteInQuoted if b == b'"' => State::Quoted,
            State::QuoteInQuoted if b == delimiter => {
                field += 1;
                State::Start
            }
            State::QuoteInQuoted => State::Plain,
        };
    }
    (state == State::Quoted).then_some((opened, field))
}

/// `Ok` when `raw` is UTF-8, `ascii` saying it is already known to be.
#[inline]
pub(super) fn check_utf8(ascii: bool, raw: &[u8]) -> Result<(), std::str::Utf8Error> {
    if ascii || raw.is_ascii() {
        return Ok(());
    }
    std::str::from_utf8(raw).map(|_| ())
}

/// Bytes equal to `b` in the word `w`: 0x80 in each such byte, 0 elsewhere
/// (exact: no carry crosses bytes).
#[inline(always)]
pub(super) fn eq_bytes(w: u64, b: u8) -> u64 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    let v = w ^ (0x0101_0101_0101_0101 * u64::from(b));
    !(((v & LOW7) + LOW7) | v | LOW7)
}

/// Splits a line at the start of `s` on `delim` when it has no quote byte
/// and ends with CR or LF within `s` (which must not start with one):
/// returns the terminator's index, the count of fields (their ends, relative
/// to `s`, in `ends`) and whether the line is ASCII. `None` otherwise.
#[inline]
pub(super) fn split_line(
    s: &[u8],
    delim: u8,
    ends: &mut Vec<usize>,
) -> Option<(usize, usize, bool)> {
    const HIGH: u64 = 0x8080_8080_8080_8080;
    #[inline(always)]
    fn push(ends: &mut Vec<usize>, n: &mut usize, at: usize) {
        if *n == ends.len() {
            ends.resize(2 * *n + 8, 0);
        }
        ends[*n] = at;
        *n += 1;
    }
    let mut n = 0;
    let mut high = 0u64;
    let mut words = s.chunks_exact(8);
    let mut i = 0;
    for chunk in &mut words {
        let mut a = [0u8; 8];
        a.copy_from_slice(chunk);
        let w = u64::from_le_bytes(a);
        let stop = eq_bytes(w, b'\n') | eq_bytes(w, b'\r') | eq_bytes(w, b'"');
        let mut dl = eq_bytes(w, delim);
        let mut t = None;
        let mut w = w;
        if stop != 0 {
            let k = (stop.trailing_zeros() / 8) as usize;
            // Only the bytes before the stop belong to the line.
            let below = (1u64 << (8 * k)) - 1;
            dl &= below;
            w &= below;
            t = Some(i + k);
        }
        high |= w;
        while dl != 0 {
            push(ends, &mut n, i + (dl.trailing_zeros() / 8) as usize);
            dl &= dl - 1;
        }
        if let Some(t) = t {
            if s[t] == b'"' {
                return None;
            }
            push(ends, &mut n, t);
            return Some((t, n, high & HIGH == 0));
        }
        i += 8;
    }
    let mut ascii = high & HIGH == 0;
    for (j, &c) in words.remainder().iter().enumerate() {
        let t = i + j;
        match c {
            b'\r' | b'\n' => {
                push(ends, &mut n, t);
                return Some((t, n, ascii));
            }
            b'"' => return None,
            c if c == delim => push(ends, &mut n, t),
            c => ascii &= c.is_ascii(),
        }
    }
    None
}
