//! Review tests: the whole reader, fast paths on and off, and an
//! independent reference built on the `csv` crate and `str::parse`.

use super::error::shorten;
use super::reader::READ_BLOCK;
use super::*;
use magfix_core::Vector3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::fmt::Write as _;

fn bits(v: &Vector3<f64>) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

/// Everything one batch holds, as text (floats as bits).
fn render_batch(b: &Batch, out: &mut String) {
    let _ = writeln!(out, "batch first_row={}", b.first_row);
    for i in 0..b.len() {
        let _ = writeln!(
            out,
            "row {:?} line {} at {:?}",
            String::from_utf8_lossy(b.raw_row(i)),
            b.line(i),
            b.row_group(i)
        );
        assert_eq!(b.line_of_row(b.first_row + i), Some(b.line(i)));
    }
    for g in &b.groups {
        let _ = writeln!(out, "group {:?} stations {:?}", g.label, g.stations);
        for r in &g.records {
            let _ = writeln!(
                out,
                "  rec {} {:?} {:?} {:?} {:?}",
                r.row,
                r.station,
                r.md.map(f64::to_bits),
                bits(&r.sample.g),
                bits(&r.sample.b)
            );
        }
    }
}

fn render_err(e: &InputError, out: &mut String) {
    let _ = writeln!(out, "error {e} / {e:?}");
}

/// The reader's whole output for `input`, with the in-place split on or
/// off: header, every batch, the first error.
fn outcome(input: &[u8], opts: &ReadOptions, fast: bool) -> String {
    let mut out = String::new();
    let mut r = match SurveyReader::new(input, opts.clone()) {
        Ok(r) => r,
        Err(e) => {
            render_err(&e, &mut out);
            return out;
        }
    };
    r.set_plain_fast(fast);
    let _ = writeln!(out, "header {:?}", r.header());
    loop {
        match r.next_batch() {
            Ok(Some(b)) => {
                render_batch(&b, &mut out);
                r.recycle(b);
            }
            Ok(None) => break,
            Err(e) => {
                render_err(&e, &mut out);
                break;
            }
        }
    }
    out
}

/// Editor line breaks in `s[..end]` (LF, CRLF, lone CR), looking at
/// `s[end]` for a CR at the end.
fn ref_breaks(s: &[u8], from: usize, end: usize) -> u64 {
    let mut n = 0;
    for i in from..end {
        n += u64::from(s[i] == b'\n' || (s[i] == b'\r' && s.get(i + 1) != Some(&b'\n')));
    }
    n
}

fn ref_number(f: &[u8], line: u64, i: usize, names: &[String]) -> Result<f64, InputError> {
    let f = f.trim_ascii();
    let column = names[i].clone();
    if f.is_empty() {
        return Err(InputError::EmptyCell {
            line,
            column,
            field: i + 1,
        });
    }
    match std::str::from_utf8(f)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(InputError::NonFinite {
            line,
            column,
            field: i + 1,
            text: shorten(f),
        }),
        None => Err(InputError::NotNumber {
            line,
            column,
            field: i + 1,
            text: shorten(f),
        }),
    }
}

/// What [`outcome`] gives in [`Mode::Whole`], computed independently:
/// records and positions from the `csv` crate, numbers from
/// `str::parse`. `None` when the header is not one it handles.
fn reference(input: &[u8], delimiter: u8) -> Option<String> {
    let body = input.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(input);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .from_reader(body);
    let mut recs = Vec::new();
    let mut rec = csv::ByteRecord::new();
    loop {
        let start = rdr.position().byte() as usize;
        if !rdr.read_byte_record(&mut rec).ok()? {
            break;
        }
        let end = rdr.position().byte() as usize;
        let c0 = start
            + body[start..end]
                .iter()
                .take_while(|b| matches!(b, b'\r' | b'\n'))
                .count();
        let trail = body[c0..end]
            .iter()
            .rev()
            .take_while(|b| matches!(b, b'\r' | b'\n'))
            .count();
        recs.push((c0, end - trail, rec.clone()));
    }
    let open = open_at_end(body, delimiter, &recs);
    let mut out = String::new();
    if let (Some(e), 1) = (&open, recs.len()) {
        render_err(e, &mut out);
        return Some(out);
    }
    let (h0, h1, head) = recs.first()?;
    std::str::from_utf8(&body[*h0..*h1]).ok()?;
    let names: Vec<String> = head
        .iter()
        .map(|f| String::from_utf8_lossy(f).trim().to_string())
        .collect();
    let find = |n: &str| names.iter().position(|x| x.eq_ignore_ascii_case(n));
    let required: Vec<usize> = REQUIRED.iter().map(|n| find(n)).collect::<Option<_>>()?;
    let (gc, sc, mc) = (find("group"), find("station"), find("md"));
    let header = Header {
        raw: body[*h0..*h1].to_vec(),
        names: names.clone(),
        columns: Columns {
            required: required.clone().try_into().ok()?,
            station: sc,
            md: mc,
            group: gc,
        },
        line: 1 + ref_breaks(body, 0, *h0),
    };
    let _ = writeln!(out, "header {header:?}");
    // (label, stations, records)
    let mut groups: Vec<(String, Vec<String>, Vec<String>)> = Vec::new();
    let mut rows = Vec::new();
    let mut err = None;
    // Lines counted incrementally (`line` is that of byte `at`).
    let (mut at, mut line) = (*h0, header.line);
    for (k, (c0, c1, rec)) in recs.iter().enumerate().skip(1) {
        let row = k - 1;
        line += ref_breaks(body, at, *c0);
        at = *c0;
        let line = line;
        let content = &body[*c0..*c1];
        if let (Some(e), true) = (&open, k + 1 == recs.len()) {
            let InputError::UnclosedQuote { line, .. } = e else {
                unreachable!()
            };
            // Named by the header (the open field is the record's last).
            let i = rec.len() - 1;
            let column = match names.get(i) {
                Some(n) => format!("column '{n}' (field {})", i + 1),
                None => format!("field {}", i + 1),
            };
            err = Some(InputError::UnclosedQuote {
                line: *line,
                column,
            });
            break;
        }
        if let Err(e) = std::str::from_utf8(content) {
            let column = (0..rec.len())
                .find(|&i| std::str::from_utf8(&rec[i]).is_err())
                .map(|i| names.get(i).cloned().unwrap_or(format!("field {}", i + 1)));
            let line = line + ref_breaks(content, 0, e.valid_up_to());
            err = Some(InputError::NotUtf8 { line, column });
            break;
        }
        if rec.len() != names.len() {
            err = Some(InputError::Ragged {
                line,
                found: rec.len(),
                expected: names.len(),
                missing: names.get(rec.len()).cloned(),
            });
            break;
        }
        let label = gc.map_or(String::new(), |g| {
            String::from_utf8_lossy(rec[g].trim_ascii()).into_owned()
        });
        let gi = match groups.iter().position(|g| g.0 == label) {
            Some(g) => g,
            None => {
                groups.push((label, Vec::new(), Vec::new()));
                groups.len() - 1
            }
        };
        let mut v = [0.0; 6];
        let mut bad = None;
        for (slot, &c) in v.iter_mut().zip(&required) {
            match ref_number(&rec[c], line, c, &names) {
                Ok(x) => *slot = x,
                Err(e) => {
                    bad = Some(e);
                    break;
                }
            }
        }
        let join = |idx: &[usize]| {
            idx.iter()
                .map(|&i| names[i].as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        if bad.is_none() && v[..3].iter().all(|&x| x == 0.0) {
            bad = Some(InputError::ZeroGravity {
                line,
                columns: join(&required[..3]),
            });
        }
        if bad.is_none() && v[3..].iter().all(|&x| x == 0.0) {
            bad = Some(InputError::ZeroField {
                line,
                columns: join(&required[3..]),
            });
        }
        let mut md = None;
        if bad.is_none() {
            if let Some(m) = mc.filter(|&m| !rec[m].trim_ascii().is_empty()) {
                match ref_number(&rec[m], line, m, &names) {
                    Ok(x) => md = Some(x),
                    Err(e) => bad = Some(e),
                }
            }
        }
        if let Some(e) = bad {
            err = Some(e);
            break;
        }
        let g = &mut groups[gi];
        let station = sc.and_then(|s| {
            let t = String::from_utf8_lossy(rec[s].trim_ascii()).into_owned();
            (!t.is_empty()).then(|| match g.1.iter().position(|x| *x == t) {
                Some(id) => id as u32,
                None => {
                    g.1.push(t);
                    (g.1.len() - 1) as u32
                }
            })
        });
        let g_ = Vector3::new(v[0], v[1], v[2]);
        let b_ = Vector3::new(v[3], v[4], v[5]);
        let index = g.2.len();
        g.2.push(format!(
            "  rec {} {:?} {:?} {:?} {:?}",
            row,
            station,
            md.map(f64::to_bits),
            bits(&g_),
            bits(&b_)
        ));
        rows.push(format!(
            "row {:?} line {} at {:?}",
            String::from_utf8_lossy(content),
            line,
            (gi, index)
        ));
    }
    if let Some(e) = err {
        render_err(&e, &mut out);
        return Some(out);
    }
    if rows.is_empty() {
        return Some(out);
    }
    let _ = writeln!(out, "batch first_row=0");
    for r in rows {
        let _ = writeln!(out, "{r}");
    }
    for (label, stations, recs) in groups {
        let _ = writeln!(out, "group {label:?} stations {stations:?}");
        for r in recs {
            let _ = writeln!(out, "{r}");
        }
    }
    Some(out)
}

/// The error [`reference`] expects when the last of `recs` (records of
/// `body` read by the `csv` crate) ends inside a quoted field, found
/// without a state machine of our own: appending `"`, the delimiter and
/// a letter to the input leaves that record's fields as they were plus
/// one field holding the letter exactly when the appended quote closes
/// an open field (after an unquoted byte it would be literal; at a
/// field's start it would open a field; after a closing quote it would
/// be an escaped quote; after a line end it would start a record). The
/// quote opened where the open field's text (as read) begins. The
/// column is given as `field N` (the header's names are not known here;
/// the caller names data columns).
fn open_at_end(
    body: &[u8],
    delimiter: u8,
    recs: &[(usize, usize, csv::ByteRecord)],
) -> Option<InputError> {
    let (_, _, last) = recs.last()?;
    let letter = if delimiter == b'z' { b'y' } else { b'z' };
    let mut more = body.to_vec();
    more.extend_from_slice(&[b'"', delimiter, letter]);
    let reread: Vec<csv::ByteRecord> = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .delimiter(delimiter)
        .from_reader(&more[..])
        .byte_records()
        .collect::<Result<_, _>>()
        .ok()?;
    let mut expected: Vec<&[u8]> = last.iter().collect();
    let letter = [letter];
    expected.push(&letter);
    let closed = reread.len() == recs.len()
        && reread
            .last()
            .is_some_and(|r| r.iter().eq(expected.iter().copied()));
    if !closed {
        return None;
    }
    let field = &last[last.len() - 1];
    let line = 1 + ref_breaks(body, 0, body.len()) - ref_breaks(field, 0, field.len());
    Some(InputError::UnclosedQuote {
        line,
        column: format!("field {}", last.len()),
    })
}

/// A number cell: mostly plain decimals of every length and form (the
/// SWAR and digit-loop paths, and past them), sometimes anything
/// `str::parse` might see.
fn number_cell() -> impl Strategy<Value = Vec<u8>> {
    let plain = (
        prop::sample::select(vec!["", "", "-", "+"]),
        prop::collection::vec(0u8..10, 0..12),
        prop::sample::select(vec![
            None,
            Some(0usize),
            Some(1),
            Some(3),
            Some(8),
            Some(17),
        ]),
        prop::sample::select(vec!["", "", "", " ", "\t", "  "]),
        prop::sample::select(vec!["", "", "", " ", "\t"]),
    )
        .prop_map(|(sign, digits, dot, pre, post)| {
            let mut s = format!("{pre}{sign}");
            for (i, d) in digits.iter().enumerate() {
                if dot == Some(i) {
                    s.push('.');
                }
                s.push((b'0' + d) as char);
            }
            if dot.is_some_and(|d| d >= digits.len()) {
                s.push('.');
            }
            s.push_str(post);
            s.into_bytes()
        });
    let odd = prop::sample::select(vec![
        &b""[..],
        b" ",
        b".",
        b"-",
        b"+",
        b"+-1",
        b"--1",
        b".5",
        b"-.5",
        b"5.",
        b"+.5e1",
        b"1e5",
        b"1E-3",
        b"2e308",
        b"1e-400",
        b"inf",
        b"-inf",
        b"+infinity",
        b"NaN",
        b"nan",
        b"0x10",
        b"1_0",
        b"1.2.3",
        b"12345678.87654321",
        b"99999999.99999999",
        b"00000000.00000001",
        b"9007199254740993",
        b"9007199254740992.5",
        b"123456789012345678901234",
        b"0.1234567890123456789012",
        b"\"1.5\"",
        b"\" -2 \"",
        b"\"1\n2\"",
        b"\"3\r\n\"",
        b"1\"5",
        b"\xEF\xBC\x91",
        b"\xC3\xA9",
        b"\xFF",
        b"\x0c1\x0c",
        b"\xEF\xBB\xBF1",
    ])
    .prop_map(|s| s.to_vec());
    prop_oneof![6 => plain, 1 => odd]
}

/// A plain decimal that parses (at least one digit).
fn clean_number() -> impl Strategy<Value = Vec<u8>> {
    (
        prop::sample::select(vec!["", "", "-", "+"]),
        prop::collection::vec(0u8..10, 1..18),
        prop::sample::select(vec![None, Some(0usize), Some(1), Some(2), Some(5), Some(8)]),
    )
        .prop_map(|(sign, digits, dot)| {
            let mut s = sign.to_string();
            for (i, d) in digits.iter().enumerate() {
                if dot == Some(i) {
                    s.push('.');
                }
                s.push((b'0' + d) as char);
            }
            s.into_bytes()
        })
}

fn text_cell(choices: Vec<&'static [u8]>) -> impl Strategy<Value = Vec<u8>> {
    prop::sample::select(choices).prop_map(|s| s.to_vec())
}

/// One data row: group, station, seven numbers (gx..bz, md), note;
/// what ends it; a blank line before it; a cell dropped or added.
type Row = (
    Vec<u8>,
    Vec<u8>,
    Vec<Vec<u8>>,
    Vec<u8>,
    &'static [u8],
    &'static [u8],
    u8,
);

fn row() -> impl Strategy<Value = Row> {
    (
        text_cell(vec![b"A", b"A", b"B", b" A ", b"\"A\"", b"", b"\xC3\xA9"]),
        text_cell(vec![
            b"S1",
            b"S1",
            b"S1",
            b"S2",
            b" S1",
            b"",
            b"\"S2\"",
            b"\xC3\xA9",
            b"S1 ",
        ]),
        prop_oneof![
            1 => prop::collection::vec(number_cell(), 7),
            6 => prop::collection::vec(clean_number(), 7),
        ],
        text_cell(vec![
            b"x",
            b"a b",
            b"",
            b"\"q,\"\"x\"\"\"",
            b"\"two\nlines\"",
            b"\"cr\rlf\r\n\"",
            b"d\xC3\xA9faut",
            b"\xC3(",
            b"12345678",
            b"x",
            b"x",
            b"x",
            b"x",
            b"x",
            b"y",
            b"y",
            b"y",
            b"a\"b",
        ]),
        prop::sample::select(vec![&b"\n"[..], b"\n", b"\r\n", b"\r\n", b"\r"]),
        prop::sample::select(vec![&b""[..], b"", b"", b"", b"\n", b"\r\n\r\n", b"\r"]),
        0u8..40,
    )
}

/// Column order variants of the header (names of the `Row` parts).
const HEADERS: [&[&str]; 3] = [
    &[
        "group", "station", "gx", "gy", "gz", "bx", "by", "bz", "md", "note",
    ],
    &[" GX ", "gy", "gz", "bx", "by", "bz"],
    &[
        "note", "bz", "by", "bx", "gz", "gy", "gx", "Station", "MD", "Group",
    ],
];

/// A file: header variant, delimiter, rows, whether the last row has its
/// line end, a BOM. Cells holding the delimiter byte are kept only
/// sometimes (a digit or '.' delimiter would otherwise split every
/// number).
fn build(h: usize, delim: u8, rows: &[Row], last_end: bool, bom: bool) -> Vec<u8> {
    let mut out = Vec::new();
    if bom {
        out.extend_from_slice(b"\xEF\xBB\xBF");
    }
    let names = HEADERS[h];
    out.extend_from_slice(names.join(&(delim as char).to_string()).as_bytes());
    out.extend_from_slice(b"\n");
    for (k, (group, station, nums, note, end, blank, ragged)) in rows.iter().enumerate() {
        out.extend_from_slice(blank);
        let mut cells: Vec<Vec<u8>> = names
            .iter()
            .map(|n| match n.trim().to_ascii_lowercase().as_str() {
                "group" => group.clone(),
                "station" => station.clone(),
                "note" => note.clone(),
                n => {
                    let i = ["gx", "gy", "gz", "bx", "by", "bz", "md"]
                        .iter()
                        .position(|x| *x == n)
                        .unwrap_or(0);
                    nums[i].clone()
                }
            })
            .collect();
        if *ragged != 0 {
            // Mostly: no delimiter bytes inside cells.
            for c in cells.iter_mut() {
                c.retain(|&b| b != delim);
            }
        }
        match ragged {
            1 => {
                cells.pop();
            }
            2 => cells.push(b"extra".to_vec()),
            _ => {}
        }
        out.extend_from_slice(&cells.join(&delim));
        if k + 1 < rows.len() || last_end {
            out.extend_from_slice(end);
        }
    }
    out
}

const DELIMS: [u8; 8] = [b',', b',', b';', b'\t', b' ', b'1', b'.', b'-'];

fn check(input: &[u8], delim: u8) -> Result<(), TestCaseError> {
    let whole = ReadOptions {
        delimiter: delim,
        ..ReadOptions::default()
    };
    let fast = outcome(input, &whole, true);
    let slow = outcome(input, &whole, false);
    prop_assert_eq!(
        &fast,
        &slow,
        "fast vs csv_core: {:?}",
        String::from_utf8_lossy(input)
    );
    if let Some(want) = reference(input, delim) {
        prop_assert_eq!(
            &fast,
            &want,
            "reader vs reference: {:?}",
            String::from_utf8_lossy(input)
        );
    }
    // Streaming: rewinds at group changes (a fresh csv_core each time).
    for (batch_bytes, first) in [(1, 1), (40, 90)] {
        let stream = ReadOptions {
            delimiter: delim,
            mode: Mode::Stream {
                batch_bytes,
                first_batch_bytes: first,
            },
            ..ReadOptions::default()
        };
        let fast = outcome(input, &stream, true);
        let slow = outcome(input, &stream, false);
        prop_assert_eq!(
            fast,
            slow,
            "stream {}: {:?}",
            batch_bytes,
            String::from_utf8_lossy(input)
        );
    }
    Ok(())
}

#[test]
fn whole_reader_matches_csv_core_and_a_csv_crate_reference() {
    // Hand-written nasty files first.
    for (input, d) in [
        (&b"gx,gy,gz,bx,by,bz\n1,2,3,4,5,6"[..], b','),
        (b"gx;gy;gz;bx;by;bz\r\n 1 ;+2;.5;5.;-0;1e3\r\n\r\n", b';'),
        (b"gx.gy.gz.bx.by.bz\n1.2.3.4.5.6\n", b'.'),
        (b"gx1gy1gz1bx1by1bz\n213141516171\r", b'1'),
        (b"gx-gy-gz-bx-by-bz\n1-2-3-4-5-6\n", b'-'),
        (
            b"gx\tgy\tgz\tbx\tby\tbz\n1\t\"2\n\"\t3\t4\t5\t6\n7\t8\t9\t1\t2\t3\n",
            b'\t',
        ),
        (
            b"\xEF\xBB\xBFgx,gy,gz,bx,by,bz\r1,2,3,4,5,6\r\r1,2,3,4,5,\xFF\r",
            b',',
        ),
        (b"gx,gy,gz,bx,by,bz\n0,0,0,1,1,1\n", b','),
        (b"gx,gy,gz,bx,by,bz\n1,1,1,nan,1,1\n", b','),
        (b"gx,gy,gz,bx,by,bz\n1,1,1,1,1,\n", b','),
        (b"gx,gy,gz,bx,by,bz\n1,1,1,1,1\n", b','),
        (b"gx,gy,gz,bx,by,bz\n\"1,1,1,1,1,1\n", b','),
        (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"a\"\"\r\nb\r\n", b','),
        (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"a\"\"\"", b','),
        (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,a\"", b','),
        (b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,", b','),
        (b"gx,gy,\"gz,bx,by,bz\n1,1,1,1,1,1\n", b','),
    ] {
        check(input, d).unwrap();
    }
    let strat = (
        0..HEADERS.len(),
        prop::sample::select(DELIMS.to_vec()),
        prop::collection::vec(row(), 0..10),
        any::<bool>(),
        prop::bool::weighted(0.2),
        // Sometimes the file is cut short: anywhere, or just after a
        // quote byte (an opening one leaves the quote open).
        prop::option::weighted(0.4, (any::<bool>(), any::<prop::sample::Index>())),
    );
    let config = Config {
        cases: 400,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[11u8; 32]),
    );
    runner
        .run(&strat, |(h, d, rows, last_end, bom, cut)| {
            let mut input = build(h, d, &rows, last_end, bom);
            if let Some((after_quote, at)) = cut {
                let quotes: Vec<usize> = (0..input.len()).filter(|&i| input[i] == b'"').collect();
                let len = match quotes.len() {
                    n if after_quote && n > 0 => quotes[at.index(n)] + 1,
                    _ => at.index(input.len() + 1),
                };
                input.truncate(len);
            }
            check(&input, d)
        })
        .unwrap();
}

/// An unclosed quote at the end of the file was accepted: the rest of
/// the file became one cell. It is an error naming the line and column
/// where the quote opened; the reference finds the same.
#[test]
fn an_unclosed_quote_is_an_error_where_it_opened() {
    for (input, line, column) in [
        (
            &b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"open\n1,1,1,1,1,1,x\n"[..],
            2,
            "column 'n' (field 7)",
        ),
        (
            b"gx,gy,gz,bx,by,bz,n\r\n\r\n1,1,1,1,1,1,\"a\r\nb\"\"\r\n",
            3,
            "column 'n' (field 7)",
        ),
        (
            b"gx,gy,gz,bx,by,bz\n\"1,1,1,1,1,1\n\n",
            2,
            "column 'gx' (field 1)",
        ),
        (
            b"\xEF\xBB\xBFgx,gy,\"gz,bx,by,bz\n1,1,1,1,1,1\n",
            1,
            "field 3",
        ),
    ] {
        let err = read_survey(input, ReadOptions::default()).unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(&err, InputError::UnclosedQuote { line: l, column: c } if *l == line && c == column),
            "{text}"
        );
        assert!(
            text.starts_with(&format!("line {line}, {column}: the quoted field")),
            "{text}"
        );
        assert!(reference(input, b',').is_some_and(|r| r.contains("UnclosedQuote")));
        check(input, b',').unwrap();
    }
    // Closed quotes at the end are fine, a literal quote inside an
    // unquoted cell too.
    for input in [
        &b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"a\"\"\"\n"[..],
        b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,a\"",
        b"gx,gy,gz,bx,by,bz,n\n1,1,1,1,1,1,\"\"",
    ] {
        assert!(read_survey(input, ReadOptions::default()).is_ok());
        assert!(reference(input, b',').is_some_and(|r| !r.contains("error")));
    }
}

#[test]
fn nasty_rows_straddling_the_read_block_boundary() {
    // Long plain rows up to a little before 1 MiB, then random rows: the
    // block boundary falls inside them (quoted line breaks, CRLF split
    // between blocks, a number cut in two...). Fixed seed, few cases:
    // each reads ~1 MiB five times.
    let strat = (
        0usize..100,
        prop::sample::select(vec![b',', b';', b'.']),
        prop::collection::vec(row(), 1..12),
        any::<bool>(),
    );
    let config = Config {
        cases: 8,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[13u8; 32]),
    );
    runner
        .run(&strat, |(off, d, rows, last_end)| {
            let mut input = build(0, d, &[], true, false);
            let dc = d as char;
            let note = "n".repeat(230);
            // The filler ends (CRLF) at `READ_BLOCK + 1 − off`: for
            // `off = 0` its CR ends the first block, its LF starts the
            // second; for `off = 1` the random rows start the second.
            let target = READ_BLOCK + 1 - off;
            let mut k = 0u64;
            loop {
                let head = format!("A{dc}S{}{dc}0{dc}0{dc}1{dc}2{dc}0{dc}3{dc}{k}{dc}", k % 3);
                let room = target - input.len() - head.len() - 2;
                let last = room < 2 * note.len();
                input.extend_from_slice(head.as_bytes());
                let cell = if last { "n".repeat(room) } else { note.clone() };
                input.extend_from_slice(cell.as_bytes());
                input.extend_from_slice(b"\r\n");
                k += 1;
                if last {
                    break;
                }
            }
            assert_eq!(input.len(), target);
            let tail = build(0, d, &rows, last_end, false);
            let skip = tail.iter().position(|&b| b == b'\n').unwrap_or(0) + 1;
            input.extend_from_slice(&tail[skip..]);
            check(&input, d)
        })
        .unwrap();
}
