//! Unit tests of the reader and its parts: the cell parser against std,
//! line counting, header rules, errors, streaming.

use super::number::parse_finite;
use super::reader::READ_BLOCK;
use super::scan::count_breaks;
use super::*;

fn read(s: &[u8]) -> Result<Survey, InputError> {
    read_survey(s, ReadOptions::default())
}

#[test]
fn cells_parse_exactly_like_std() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    // What std makes of a cell: its bits when a finite number, else None.
    let std_finite = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(f64::to_bits)
    };
    for s in [
        "0",
        "-0",
        "-0.0",
        "+1.5",
        ".5",
        "5.",
        "-4.246404",
        "9007199254740992",
        "9007199254740993",
        "12345678901234567890",
        "0.000000123456789012",
        "1e5",
        "1E+5",
        "-2.5e-3",
        "1e-400",
        "4.9e-324",
        "1.7976931348623157e308",
    ] {
        let want = std_finite(s);
        assert!(want.is_some(), "{s}");
        assert_eq!(parse_finite(s.as_bytes()).map(f64::to_bits), want, "{s}");
    }
    for s in [
        "", "-", "+", ".", "-.", "e5", ".e5", "1e", "1e+", "1.2.3", "1,5", "1_000", "0x10", "nan",
        "NaN", "inf", "-inf", "infinity", "1e400", " 1", "1 ", "--1", "+-1", "1d5",
    ] {
        assert_eq!(std_finite(s), None, "{s}");
        assert_eq!(parse_finite(s.as_bytes()), None, "{s}");
    }
    let config = Config {
        cases: 4000,
        failure_persistence: None,
        ..Config::default()
    };
    // Random strings over the bytes of numbers and their neighbours: the
    // same answer as std both ways (accepted with the same bits, or
    // refused). Fixed seed.
    let bytes = prop::collection::vec(
        prop::sample::select(b"0123456789+-.eE /:_,xinfatyINFATY".to_vec()),
        0..14,
    );
    let mut runner = TestRunner::new_with_rng(
        config.clone(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[3u8; 32]),
    );
    runner
        .run(&bytes, |b| {
            let s = String::from_utf8(b).unwrap();
            prop_assert_eq!(
                parse_finite(s.as_bytes()).map(f64::to_bits),
                std_finite(&s),
                "{:?}",
                s
            );
            Ok(())
        })
        .unwrap();
    // Long digit strings with a sign, a point anywhere and an exponent
    // (rounding, beyond 2^53 and 19 digits): std's bits. Fixed seed.
    let numbers = (
        any::<bool>(),
        prop::collection::vec(0u8..10, 1..30),
        0usize..30,
        -330i32..330,
    );
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[5u8; 32]));
    runner
        .run(&numbers, |(neg, digits, dot, exp)| {
            let mut s = String::from(if neg { "-" } else { "" });
            for (i, d) in digits.iter().enumerate() {
                if i == dot.min(digits.len()) {
                    s.push('.');
                }
                s.push((b'0' + d) as char);
            }
            if exp != 0 {
                s.push_str(&format!("e{exp}"));
            }
            prop_assert_eq!(
                parse_finite(s.as_bytes()).map(f64::to_bits),
                std_finite(&s),
                "{}",
                s
            );
            Ok(())
        })
        .unwrap();
}

/// One parsed record: fields, start, content start, line, line counter
/// and CR state after it; or the error that ended the parse.
type Seen = Result<(Vec<Vec<u8>>, usize, usize, u64, u64, bool), String>;

/// Every record of `body` (after a header) as parsed with the in-place
/// fast path and with csv_core alone: fields, spans, lines.
fn records_both_ways(body: &[u8]) -> [Vec<Seen>; 2] {
    let mut input = b"gx,gy,gz,bx,by,bz\n".to_vec();
    input.extend_from_slice(body);
    [true, false].map(|fast| {
        let mut r = SurveyReader::new(&input[..], ReadOptions::default()).unwrap();
        r.set_plain_fast(fast);
        let mut out = Vec::new();
        loop {
            match r.next_record_spans() {
                Ok(Some(seen)) => out.push(Ok(seen)),
                Ok(None) => return out,
                Err(e) => {
                    out.push(Err(e.to_string()));
                    return out;
                }
            }
        }
    })
}

#[test]
fn in_place_split_reads_like_csv_core() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    for body in [
        &b"1,2\r\n3,4\r\n"[..],
        b"1,2\r3,4\r\r5,6",
        b"1,2\n\n\r\n3,\"a\r\nb\"\n4,5\n",
        b"\"q\"\"x\",2\n1,a\"b\n,\n",
        b"\xEF\xBB\xBFa,b\n\xC3\xA9,\xFF\n",
        b"12345678,123456789012345678\r\n",
    ] {
        let [fast, slow] = records_both_ways(body);
        assert_eq!(fast, slow, "{:?}", String::from_utf8_lossy(body));
    }
    // Random bodies of the bytes that matter. Fixed seed.
    let strat = prop::collection::vec(
        prop::sample::select(b"1a,,\"\r\n\n \xC3\xA9\xFF".to_vec()),
        0..60,
    );
    let config = Config {
        cases: 2000,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]));
    runner
        .run(&strat, |body| {
            let [fast, slow] = records_both_ways(&body);
            prop_assert_eq!(fast, slow, "{:?}", String::from_utf8_lossy(&body));
            Ok(())
        })
        .unwrap();
}

#[test]
fn in_place_split_across_read_blocks() {
    // More than one read block of CRLF rows (one with a quoted line
    // break), so rows straddle the block boundary.
    let mut body = Vec::new();
    let mut i = 0;
    while body.len() < READ_BLOCK + 4096 {
        if i % 5000 == 17 {
            body.extend_from_slice(b"\"x\r\ny\",2\r\n");
        }
        body.extend_from_slice(format!("{i},-0.{i:07}\r\n").as_bytes());
        i += 1;
    }
    let [fast, slow] = records_both_ways(&body);
    assert_eq!(fast.len(), slow.len());
    assert!(fast == slow, "the two readers differ");
}

#[test]
fn ascii_fast_path_keeps_utf8_errors() {
    // The bad byte after quoted CRLF: its line and column are named.
    let e = read(b"gx,gy,gz,bx,by,bz,n\n0,0,1,1,1,1,\"a\r\n\xFF\"\n").unwrap_err();
    assert!(
        matches!(e, InputError::NotUtf8 { line: 3, ref column } if column.as_deref() == Some("n")),
        "{e}"
    );
    // Unquoted, in the fast path.
    let e = read(b"gx,gy,gz,bx,by,bz,n\r\n0,0,1,1,1,1,ok\r\n0,0,1,1,1,1,\xC3(\r\n").unwrap_err();
    assert!(
        matches!(e, InputError::NotUtf8 { line: 3, ref column } if column.as_deref() == Some("n")),
        "{e}"
    );
    // Valid non-ASCII text is fine.
    let s = read("gx,gy,gz,bx,by,bz,n\n0,0,1,1,1,1,défaut\n".as_bytes()).unwrap();
    assert_eq!(s.batch.raw_row(0), "0,0,1,1,1,1,défaut".as_bytes());
}

#[test]
fn lone_cr_and_double_bom() {
    let s = read(b"gx,gy,gz,bx,by,bz\r0,0,1,1,1,1\r\r0,0,1,2,2,2\r").unwrap();
    assert_eq!(s.batch.len(), 2);
    assert_eq!(s.batch.line(0), 2);
    assert_eq!(
        s.batch.line(1),
        4,
        "a lone CR is a line break, an empty line counts"
    );
    assert_eq!(s.batch.groups[0].records[1].sample.b.x, 2.0);
    // csv_core strips a second BOM on its first read: the header is
    // always left to it, so this stays as it was.
    let s = read(b"\xEF\xBB\xBF\xEF\xBB\xBFgx,gy,gz,bx,by,bz\n0,0,1,1,1,1\n").unwrap();
    assert_eq!(s.header.names[0], "gx");
}

#[test]
fn stations_repeat_and_change() {
    let s = read(b"station,gx,gy,gz,bx,by,bz\nS1,0,0,1,1,1,1\nS1,0,0,1,1,1,1\n\"S2\",0,0,1,1,1,1\nS1 ,0,0,1,1,1,1\n  ,0,0,1,1,1,1\nS2,0,0,1,1,1,1\n").unwrap();
    let g = &s.batch.groups[0];
    let st: Vec<_> = g.records.iter().map(|r| r.station).collect();
    assert_eq!(st, [Some(0), Some(0), Some(1), Some(0), None, Some(1)]);
    assert_eq!(g.stations, ["S1", "S2"]);
}

#[test]
fn line_breaks_counted_like_an_editor() {
    let mut cr = false;
    assert_eq!(count_breaks(b"a\r\nb\nc\rd", &mut cr), 3);
    assert!(!cr);
    assert_eq!(count_breaks(b"x\r", &mut cr), 1);
    assert!(cr);
    assert_eq!(
        count_breaks(b"\ny", &mut cr),
        0,
        "LF after CR of the previous span"
    );
}

#[test]
fn crlf_bom_and_quoted_newlines() {
    let s =
        read(b"\xEF\xBB\xBFgx,gy,gz,bx,by,bz,c\r\n0,0,1,1,1,1,\"a\r\nb\"\r\n\r\n0,0,1,2,2,2,z\r\n")
            .unwrap();
    assert_eq!(s.header.raw, b"gx,gy,gz,bx,by,bz,c");
    assert_eq!(s.batch.raw_row(0), b"0,0,1,1,1,1,\"a\r\nb\"");
    assert_eq!(s.batch.line(0), 2);
    // Row 1 starts after the quoted line break and a blank line.
    assert_eq!(s.batch.line(1), 5);
    assert_eq!(s.batch.raw_row(1), b"0,0,1,2,2,2,z");
}

#[test]
fn no_trailing_newline() {
    let s = read(b"gx,gy,gz,bx,by,bz\n0,0,1,1,1,1").unwrap();
    assert_eq!(s.batch.len(), 1);
    assert_eq!(s.batch.raw_row(0), b"0,0,1,1,1,1");
}

#[test]
fn stations_interned_per_group() {
    let s = read(b"group,station,gx,gy,gz,bx,by,bz\nA,s1,0,0,1,1,1,1\nA,s2,0,0,1,1,1,1\nB,s2,0,0,1,1,1,1\nA,s1,0,0,1,1,1,1\nA,,0,0,1,1,1,1\n").unwrap();
    let a = &s.batch.groups[0];
    let st: Vec<_> = a.records.iter().map(|r| r.station).collect();
    assert_eq!(st, vec![Some(0), Some(1), Some(0), None]);
    assert_eq!(s.batch.groups[1].records[0].station, Some(0));
    assert_eq!(s.batch.row_group(3), (0, 2));
    assert_eq!(a.records[2].row, 3);
}

#[test]
fn streaming_cuts_at_group_changes_only() {
    let mut csv = b"group,gx,gy,gz,bx,by,bz\n".to_vec();
    for g in ["A", "B", "C"] {
        for _ in 0..5 {
            csv.extend_from_slice(format!("{g},0,0,1,1,1,1\n").as_bytes());
        }
    }
    let opts = ReadOptions {
        mode: Mode::Stream {
            batch_bytes: 1,
            first_batch_bytes: 1,
        },
        ..Default::default()
    };
    let mut r = SurveyReader::new(&csv[..], opts).unwrap();
    let mut labels = Vec::new();
    let mut lines = Vec::new();
    while let Some(b) = r.next_batch().unwrap() {
        assert_eq!(b.groups.len(), 1);
        labels.push(b.groups[0].label.clone());
        lines.push(b.line(0));
        assert_eq!(
            b.raw_row(0),
            format!("{},0,0,1,1,1,1", b.groups[0].label).as_bytes()
        );
    }
    assert_eq!(labels, ["A", "B", "C"]);
    assert_eq!(lines, [2, 7, 12]);
}

/// A data row starting with a BOM (U+FEFF in its first cell) right at a
/// streaming batch boundary: the fresh csv_core parser made for the rewind
/// took it for a file's BOM and dropped it from that row's cells only, so
/// one group split into two ("B" and "\u{feff}B").
#[test]
fn a_bom_in_a_row_at_a_batch_boundary_is_data() {
    let bom_b = "\u{feff}B";
    let mut csv = b"group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,1,1\n".to_vec();
    for _ in 0..3 {
        csv.extend_from_slice(format!("{bom_b},0,0,1,1,1,1\n").as_bytes());
    }
    let opts = ReadOptions {
        mode: Mode::Stream {
            batch_bytes: 1,
            first_batch_bytes: 1,
        },
        ..Default::default()
    };
    let mut r = SurveyReader::new(&csv[..], opts).unwrap();
    let mut groups = Vec::new();
    while let Some(b) = r.next_batch().unwrap() {
        for g in &b.groups {
            groups.push((g.label.clone(), g.records.len()));
        }
    }
    assert_eq!(groups, [("A".to_string(), 1), (bom_b.to_string(), 3)]);
}

#[test]
fn streaming_detects_reappearing_group() {
    let csv = b"group,gx,gy,gz,bx,by,bz\nA,0,0,1,1,1,1\nB,0,0,1,1,1,1\nA,0,0,1,1,1,1\n";
    let opts = ReadOptions {
        mode: Mode::Stream {
            batch_bytes: 1,
            first_batch_bytes: 1,
        },
        ..Default::default()
    };
    let mut r = SurveyReader::new(&csv[..], opts).unwrap();
    r.next_batch().unwrap();
    r.next_batch().unwrap();
    let e = r.next_batch().unwrap_err();
    assert!(
        matches!(e, InputError::GroupReappears { line: 4, .. }),
        "{e}"
    );
    // The whole file handles it.
    let s = read(csv).unwrap();
    assert_eq!(s.batch.groups.len(), 2);
    assert_eq!(s.batch.row_group(2), (0, 1));
}

#[test]
fn header_only_gives_no_batch() {
    let s = read(b"gx,gy,gz,bx,by,bz\n").unwrap();
    assert!(s.batch.is_empty());
    assert!(matches!(read(b"").unwrap_err(), InputError::Empty));
    assert!(matches!(
        read(b"\xEF\xBB\xBF\n\n").unwrap_err(),
        InputError::Empty
    ));
}
