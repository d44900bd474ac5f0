//! Mutations of a fixture: of its CSV grid (cells, rows, columns, header)
//! and of its bytes.

use super::case::*;
use super::rng::Rng;

/// The data as a grid (the base fixtures have no quotes).
pub(super) fn grid(bytes: &[u8]) -> Vec<Vec<String>> {
    String::from_utf8_lossy(bytes)
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

pub(super) fn ungrid(g: &[Vec<String>]) -> Vec<u8> {
    let mut s = String::new();
    for r in g {
        s.push_str(&r.join(","));
        s.push('\n');
    }
    s.into_bytes()
}

pub(super) fn col(g: &[Vec<String>], name: &str) -> Option<usize> {
    g.first()?.iter().position(|c| c.eq_ignore_ascii_case(name))
}

/// One structural mutation of the grid; returns its description.
pub(super) fn mutate_grid(g: &mut Vec<Vec<String>>, r: &mut Rng) -> String {
    let n_rows = g.len();
    let n_cols = g.first().map_or(0, Vec::len);
    if n_rows < 2 || n_cols == 0 {
        g.push(vec!["1".into(); n_cols.max(1)]);
        return "appended a row of 1s".into();
    }
    let row = 1 + r.below(n_rows - 1);
    let c = r.below(n_cols);
    match r.below(17) {
        0..=3 => {
            let v = r.pick(NASTY_NUMBERS).to_string();
            // Mostly a numeric column.
            let c = if r.chance(0.8) {
                let names = ["gx", "gy", "gz", "bx", "by", "bz"];
                col(g, names[r.below(names.len())]).unwrap_or(c)
            } else {
                c
            };
            let rows = if r.chance(0.2) { n_rows - 1 } else { 1 };
            for k in 0..rows {
                let rr = if rows == 1 { row } else { 1 + k };
                if let Some(cell) = g[rr].get_mut(c) {
                    *cell = v.clone();
                }
            }
            format!(
                "set column {c} of {} row(s) from line {} to {v:?}",
                rows,
                row + 1
            )
        }
        4 => {
            for r_ in g.iter_mut() {
                if c < r_.len() {
                    r_.remove(c);
                }
            }
            format!("deleted column {c}")
        }
        5 => {
            for r_ in g.iter_mut() {
                if c < r_.len() {
                    let v = r_[c].clone();
                    r_.insert(c, v);
                }
            }
            format!("duplicated column {c}")
        }
        6 => {
            let name = r.pick(NASTY_NAMES).to_string();
            g[0][c] = name.clone();
            format!("renamed column {c} to {name:?}")
        }
        7 => {
            g.remove(row);
            format!("deleted line {}", row + 1)
        }
        8 => {
            let k = 1 + r.below(3);
            for _ in 0..k {
                let v = g[row].clone();
                g.insert(row, v);
            }
            format!("duplicated line {} ×{k}", row + 1)
        }
        9 => {
            // Interleave: move a block of rows elsewhere.
            let len = 1 + r.below(((n_rows - 1) / 4).max(1));
            let start = 1 + r.below(n_rows - len);
            let block: Vec<Vec<String>> = g.drain(start..start + len).collect();
            let at = 1 + r.below(g.len());
            for (k, b) in block.into_iter().enumerate() {
                g.insert(at + k, b);
            }
            format!(
                "moved {len} lines from line {} to line {}",
                start + 1,
                at + 1
            )
        }
        10 => {
            if r.chance(0.5) {
                g[row].pop();
                format!("line {} one cell short", row + 1)
            } else {
                g[row].push("extra".into());
                format!("line {} one cell long", row + 1)
            }
        }
        11 => match col(g, "station") {
            Some(s) => {
                let v = r.pick(NASTY_IDS).to_string();
                let all = r.chance(0.5);
                for (i, r_) in g.iter_mut().enumerate().skip(1) {
                    if all || i == row {
                        if let Some(cell) = r_.get_mut(s) {
                            *cell = if all && v.parse::<u64>().is_ok() {
                                // Sparse ids near the value.
                                (v.parse::<u64>().unwrap().saturating_sub((i % 3) as u64))
                                    .to_string()
                            } else {
                                v.clone()
                            };
                        }
                    }
                }
                format!(
                    "station ids {} set near {v:?}",
                    if all { "all" } else { "one" }
                )
            }
            None => {
                g[0].push("station".into());
                let v = r.pick(NASTY_IDS).to_string();
                for r_ in g.iter_mut().skip(1) {
                    r_.push(v.clone());
                }
                format!("added a station column of {v:?}")
            }
        },
        12 => match col(g, "group") {
            Some(gc) => {
                let v = r.pick(NASTY_LABELS).to_string();
                g[row][gc] = v.clone();
                format!("group of line {} set to {v:?}", row + 1)
            }
            None => "no group column".into(),
        },
        13 => {
            // Unit games: B in µT or gauss, G in m/s² or mg.
            let (names, f): (&[&str], f64) = *r.pick(&[
                (&["bx", "by", "bz"][..], 1e-3),
                (&["bx", "by", "bz"][..], 1e-5),
                (&["bx", "by", "bz"][..], 1e3),
                (&["gx", "gy", "gz"][..], 9.80665),
                (&["gx", "gy", "gz"][..], 1000.0),
                (&["gx", "gy", "gz"][..], 1e-3),
            ]);
            for name in names {
                if let Some(k) = col(g, name) {
                    for r_ in g.iter_mut().skip(1) {
                        if let Some(v) = r_.get(k).and_then(|v| v.parse::<f64>().ok()) {
                            r_[k] = format!("{}", v * f);
                        }
                    }
                }
            }
            format!("scaled {names:?} by {f}")
        }
        14 => {
            // Huge md range (or a md column where there is none).
            let k = match col(g, "md") {
                Some(k) => k,
                None => {
                    g[0].push("md".into());
                    for (i, r_) in g.iter_mut().enumerate().skip(1) {
                        r_.push(format!("{}", i as f64 * 10.0));
                    }
                    g[0].len() - 1
                }
            };
            let v = *r.pick(&["1.7e308", "-1.7e308", "1e300", "nan", "inf", "-1e-300"]);
            g[row][k] = v.into();
            if r.chance(0.5) {
                let other = 1 + r.below(n_rows - 1);
                g[other][k] = if v.starts_with('-') {
                    "1.7e308".into()
                } else {
                    "-1.7e308".into()
                };
            }
            format!("md of line {} set to {v}", row + 1)
        }
        15 => {
            g.truncate(1);
            "header only".into()
        }
        _ => {
            // Many one-row groups.
            if let Some(gc) = col(g, "group") {
                for (i, r_) in g.iter_mut().enumerate().skip(1) {
                    r_[gc] = format!("g{i}");
                }
                "one group per row".into()
            } else {
                "no group column".into()
            }
        }
    }
}

/// One byte-level mutation; returns its description.
pub(super) fn mutate_bytes(b: &mut Vec<u8>, r: &mut Rng) -> String {
    let len = b.len();
    match r.below(10) {
        0 | 1 if len > 0 => {
            let p = r.below(len);
            let v = (r.next() & 0xff) as u8;
            b[p] = v;
            format!("byte {p} set to {v:#04x}")
        }
        2 | 3 => {
            let p = if len > 0 { r.below(len + 1) } else { 0 };
            let ins = r.pick(INSERTS);
            b.splice(p..p, ins.iter().copied());
            format!("inserted {:?} at byte {p}", String::from_utf8_lossy(ins))
        }
        4 if len > 0 => {
            let p = r.below(len);
            let n = (1 + r.below(20)).min(len - p);
            b.drain(p..p + n);
            format!("deleted bytes {p}..{}", p + n)
        }
        5 if len > 0 => {
            let p = r.below(len);
            b.truncate(p);
            format!("truncated at byte {p}")
        }
        6 => {
            let mut out = Vec::with_capacity(len + len / 20);
            let cr_only = r.chance(0.3);
            for &c in b.iter() {
                if c == b'\n' {
                    if cr_only {
                        out.push(b'\r');
                    } else {
                        out.extend_from_slice(b"\r\n");
                    }
                } else {
                    out.push(c);
                }
            }
            *b = out;
            if cr_only {
                "CR line ends".into()
            } else {
                "CRLF line ends".into()
            }
        }
        7 => {
            b.splice(0..0, b"\xEF\xBB\xBF".iter().copied());
            "BOM".into()
        }
        8 => {
            // An unclosed quote opening a cell on one of the last lines.
            let starts: Vec<usize> = (0..len)
                .filter(|&i| i == 0 || b[i - 1] == b',' || b[i - 1] == b'\n')
                .collect();
            if starts.is_empty() {
                b.push(b'"');
                return "a lone quote".into();
            }
            let tail = &starts[starts.len().saturating_sub(20)..];
            let p = *r.pick(tail);
            b.insert(p, b'"');
            format!("unclosed quote at byte {p}")
        }
        _ => {
            if b.last() == Some(&b'\n') {
                b.pop();
                "no final line end".into()
            } else {
                b.extend_from_slice(b"\n\n\n");
                "blank lines at the end".into()
            }
        }
    }
}

/// Odd option values: (flag, values). Valid values are among them.
pub(super) const ODD_OPTIONS: &[(&str, &[&str])] = &[
    (
        "--field-nt",
        &[
            "50000", "0", "-1", "1e-320", "1e23", "nan", "inf", "999", "100001", "abc",
        ],
    ),
    ("--dip-deg", &["65", "90", "-90", "91", "nan", "1e300"]),
    (
        "--declination-deg",
        &["3.5", "1e20", "-180", "181", "nan", "inf"],
    ),
    ("--grid-convergence-deg", &["1", "1e20", "-181", "nan"]),
    ("--tol-g-mg", &["2.5", "0", "-2.5", "1e300", "nan"]),
    ("--tol-b-nt", &["300", "0", "-300", "1e300", "inf"]),
    ("--tol-dip-deg", &["0.45", "0", "-1", "1e300"]),
    (
        "--eps-nt",
        &["auto", "0", "-5", "1e300", "nan", "1e-300", "40"],
    ),
    (
        "--min-samples",
        &["0", "1", "5", "4294967296", "-1", "99999999"],
    ),
    ("--threads", &["0", "1", "2", "64", "-1", "99999"]),
    ("--g-unit", &["g", "mps2", "mg", "kg", ""]),
    ("--b-unit", &["nt", "ut", "gauss", "tesla"]),
    ("--group-by", &["station", "nonexistent", "", "gx", "md"]),
    ("--min-inc-deg", &["0.25", "0", "91", "-1", "nan", "180"]),
    (
        "--msa-terms",
        &["biases", "biases+scales", "biases+scales+cross", "all"],
    ),
    ("--delimiter", &[",", ";", "\t", "ab", ""]),
    (
        "--method",
        &["auto", "paper", "msa", "short-collar", "none", "bogus"],
    ),
    ("--lat", &["60", "91", "nan"]),
];
