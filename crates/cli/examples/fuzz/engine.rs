//! The mutation-fuzz engine of the `magfix` binary, shared by the
//! `fuzz` example (long campaigns) and the CI test
//! (`crates/cli/tests/cli/fuzz.rs`).
//!
//! A case is a deterministic function of (seed, index): a base fixture, a
//! few mutations of its bytes and structure, a command with its options,
//! and where the output goes. The case runs the binary in a fresh directory
//! with a timeout and checks the invariants of `Class`. Cases need no
//! earlier case to be regenerated, so every finding has a one-line
//! reproducer (`--seed S --case N`).

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// SplitMix64: small, seeded, portable (the same cases on every machine).
#[derive(Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64, index: u64) -> Self {
        let mut r = Rng(seed ^ 0x9E37_79B9_7F4A_7C15);
        r.next();
        r.0 ^= index.wrapping_mul(0xD1B5_4A32_D192_ED03);
        r.next();
        r
    }
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    pub fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// A base survey file.
#[derive(Clone)]
pub struct Fixture {
    pub name: &'static str,
    pub bytes: Vec<u8>,
    /// Options that make the unmutated file succeed with every method
    /// (a reference).
    pub reference: Vec<&'static str>,
}

/// The small fixtures the cases mutate, derived from the shipped ones in
/// `fixtures/` (`root` is the repository root): two rotation groups with 2
/// samples per station (288 rows), the whole well (150 rows), and the
/// rotation fixture's first 12 rows.
pub fn fixtures(root: &Path) -> Vec<Fixture> {
    let rot = std::fs::read_to_string(root.join("fixtures/rotation.csv")).expect("rotation.csv");
    let well = std::fs::read(root.join("fixtures/well.csv")).expect("well.csv");
    let mut lines = rot.lines();
    let header = lines.next().unwrap();
    let mut small = format!("{header}\n");
    let mut tiny = format!("{header}\n");
    for (i, l) in lines.enumerate() {
        let c: Vec<&str> = l.split(',').collect();
        if (c[0] == "azi060" || c[0] == "azi150") && c[2].parse::<u32>().unwrap() < 2 {
            small.push_str(l);
            small.push('\n');
        }
        if i < 12 {
            tiny.push_str(l);
            tiny.push('\n');
        }
    }
    let reference = vec!["--field-nt", "50000", "--dip-deg", "65"];
    vec![
        Fixture {
            name: "rotation2x2",
            bytes: small.into_bytes(),
            reference: reference.clone(),
        },
        Fixture {
            name: "well",
            bytes: well,
            reference: reference.clone(),
        },
        Fixture {
            name: "tiny",
            bytes: tiny.into_bytes(),
            reference,
        },
    ]
}

/// Where the output of `correct` goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sink {
    /// `-o out.csv` (and maybe `--summary s.json`).
    File,
    /// Standard output.
    Stdout,
    /// `-o` onto the input itself (spelled `in.csv` or `./in.csv`).
    OntoInput,
    /// `--summary` onto the input.
    SummaryOntoInput,
    /// `-o out.csv --summary out.csv`.
    SummaryOntoOutput,
}

/// One generated case.
#[derive(Clone, Debug)]
pub struct Case {
    pub seed: u64,
    pub index: u64,
    pub fixture: &'static str,
    /// What was done to the input, in order.
    pub mutations: Vec<String>,
    pub input: Vec<u8>,
    /// Arguments, with paths relative to the case directory.
    pub args: Vec<String>,
    /// The input comes on standard input (`-`).
    pub stdin: bool,
    pub sink: Sink,
    pub command: &'static str,
    pub drop_noise: bool,
}

impl Case {
    /// A shell line reproducing the case in its directory.
    pub fn shell(&self) -> String {
        let q = |a: &str| {
            if !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=,+".contains(c))
            {
                a.to_string()
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        };
        let args: Vec<String> = self.args.iter().map(|a| q(a)).collect();
        format!(
            "magfix {}{}",
            args.join(" "),
            if self.stdin { " < in.csv" } else { "" }
        )
    }
}

const NASTY_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e160",
    "1e200",
    "-1e200",
    "1e300",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "+inf",
    "4.9e-324",
    "1e-310",
    "-2.2250738585072014e-308",
    "0",
    "-0",
    "0.0",
    "",
    " ",
    "1e",
    "e5",
    "0x10",
    "1_000",
    "١٢",
    "1.5.5",
    "--1",
    "+",
    ".",
    "99999999999999999999999999999999999999",
    "1e-320",
    "-",
    "\"1,5\"",
    "\"\"",
    "true",
    "1e23",
    "1e6",
    "-1e6",
    "12345678901234567890.5",
];

const NASTY_IDS: &[&str] = &[
    "4294967295",
    "4294967294",
    "4294967296",
    "0",
    "-1",
    "1e10",
    "18446744073709551615",
    "2147483648",
    "",
    "abc",
    "3.5",
    " 7 ",
];

const NASTY_LABELS: &[&str] = &[
    "",
    " ",
    "\"quoted, label\"",
    "ünïcödé",
    "a\"b",
    "group",
    "\"\"",
    "x\ty",
];

const NASTY_NAMES: &[&str] = &[
    "",
    "GX",
    " gx ",
    "azi_deg",
    "qc",
    "noise",
    "bx_corr",
    "group",
    "station",
    "md",
    "gz",
    "\"bx\"",
    "b x",
    "inc_deg",
    "\u{feff}gx",
];

const INSERTS: &[&[u8]] = &[
    b"\"",
    b"\"\"",
    b",",
    b"\n",
    b"\r\n",
    b"\r",
    b"\xEF\xBB\xBF",
    b"\0",
    b"\xff\xfe",
    b" ",
    b"\t",
    b"\xc3",
    b"\xed\xa0\x80",
    b",,,,",
    b"\"a\nb\"",
    b";",
];

/// The data as a grid (the base fixtures have no quotes).
fn grid(bytes: &[u8]) -> Vec<Vec<String>> {
    String::from_utf8_lossy(bytes)
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn ungrid(g: &[Vec<String>]) -> Vec<u8> {
    let mut s = String::new();
    for r in g {
        s.push_str(&r.join(","));
        s.push('\n');
    }
    s.into_bytes()
}

fn col(g: &[Vec<String>], name: &str) -> Option<usize> {
    g.first()?.iter().position(|c| c.eq_ignore_ascii_case(name))
}

/// One structural mutation of the grid; returns its description.
fn mutate_grid(g: &mut Vec<Vec<String>>, r: &mut Rng) -> String {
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
fn mutate_bytes(b: &mut Vec<u8>, r: &mut Rng) -> String {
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
const ODD_OPTIONS: &[(&str, &[&str])] = &[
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

/// Generates case `index` of `seed`.
pub fn generate(seed: u64, index: u64, fixtures: &[Fixture]) -> Case {
    let mut r = Rng::new(seed, index);
    let fx = r.pick(fixtures).clone();
    let mut mutations = Vec::new();
    let mut g = grid(&fx.bytes);
    // 0–2 structural mutations, then 0–2 byte mutations (none in about
    // half of the cases, so that many runs get far enough to succeed); at
    // least one mutation, unless the options are the mutation.
    let n_grid = r.below(3);
    let n_bytes = if r.chance(0.5) { 0 } else { 1 + r.below(2) };
    for _ in 0..n_grid {
        mutations.push(mutate_grid(&mut g, &mut r));
    }
    let mut input = ungrid(&g);
    for _ in 0..n_bytes {
        mutations.push(mutate_bytes(&mut input, &mut r));
    }
    if r.chance(0.03) {
        input.clear();
        mutations.push("empty file".into());
    }

    // About 6 % of the cases run `simulate` or `reference` with odd values
    // instead (no input file is read).
    if r.chance(0.06) {
        return generate_other(seed, index, fx.name, input, &mut r);
    }
    let command = *r.pick(&[
        "correct", "correct", "correct", "correct", "correct", "qc", "report",
    ]);
    let stdin = command != "report" && r.chance(0.1);
    let mut args: Vec<String> = vec![
        command.into(),
        if stdin { "-".into() } else { "in.csv".into() },
    ];
    let method = *r.pick(&["auto", "auto", "paper", "msa", "short-collar", "none"]);
    args.extend(["--method".into(), method.into()]);
    if r.chance(0.85) {
        args.extend(fx.reference.iter().map(|s| s.to_string()));
    }
    let mut sink = Sink::Stdout;
    let mut drop_noise = false;
    match command {
        "correct" => {
            sink = match r.below(20) {
                0 if !stdin => Sink::OntoInput,
                1 if !stdin => Sink::SummaryOntoInput,
                2 => Sink::SummaryOntoOutput,
                3..=5 => Sink::Stdout,
                _ => Sink::File,
            };
            match sink {
                Sink::File => {
                    args.extend(["-o".into(), "out.csv".into()]);
                    if r.chance(0.6) {
                        args.extend(["--summary".into(), "s.json".into()]);
                    }
                }
                Sink::Stdout => {}
                Sink::OntoInput => {
                    let spelled = *r.pick(&["in.csv", "./in.csv"]);
                    args.extend(["-o".into(), spelled.into()]);
                }
                Sink::SummaryOntoInput => {
                    args.extend([
                        "-o".into(),
                        "out.csv".into(),
                        "--summary".into(),
                        "in.csv".into(),
                    ]);
                }
                Sink::SummaryOntoOutput => {
                    args.extend([
                        "-o".into(),
                        "out.csv".into(),
                        "--summary".into(),
                        "out.csv".into(),
                    ]);
                }
            }
            if r.chance(0.05) {
                args.push("--drop-noise".into());
                drop_noise = true;
            }
        }
        "qc" => {
            if r.chance(0.3) {
                args.push("--fail-on-qc".into());
            }
        }
        _ => {
            sink = Sink::File;
            args.extend(["-o".into(), "out.html".into()]);
            if r.chance(0.2) {
                let v = *r.pick(&["0", "99", "100", "5000", "-1", "1e9"]);
                args.extend(["--max-points".into(), v.into()]);
            }
        }
    }
    // 0–2 odd options (about 40 % of cases).
    if r.chance(0.4) {
        for _ in 0..1 + r.below(2) {
            let (flag, values) = r.pick(ODD_OPTIONS);
            let v = *r.pick(values);
            // An option already given gets the odd value instead (a
            // repeated option is only a usage error).
            if let Some(k) = args.iter().position(|a| a == flag) {
                args[k + 1] = v.to_string();
            } else if r.chance(0.3) {
                args.push(format!("{flag}={v}"));
            } else {
                args.extend([flag.to_string(), v.to_string()]);
            }
            mutations.push(format!("option {flag} {v:?}"));
        }
    }
    Case {
        seed,
        index,
        fixture: fx.name,
        mutations,
        input,
        args,
        stdin,
        sink,
        command,
        drop_noise,
    }
}

/// A table of options and their odd values.
type OptionTable = &'static [(&'static str, &'static [&'static str])];

/// Odd values for `simulate` (either kind) and `reference`.
const SIM_OPTIONS: &[(&str, &[&str])] = &[
    ("--bursts", &["0", "2", "1000000000", "-1"]),
    ("--burst-len", &["8", "0", "100000"]),
    (
        "--toolface-step-deg",
        &["5", "0.001", "0", "360", "400", "nan"],
    ),
    ("--samples-per-station", &["10", "0", "100000000"]),
    ("--stations", &["150", "0", "1", "50000000"]),
    ("--runs", &["1", "0", "200", "4294967296"]),
    ("--azimuths-deg", &["60", "nan", "1e300", ""]),
    ("--inc-deg", &["0", "180", "90", "nan"]),
    ("--field-nt", &["50000", "0", "1e-320", "1e23"]),
    ("--dip-deg", &["65", "-90", "91"]),
    ("--noise-nt", &["20", "-1", "1e300", "nan"]),
    ("--spike-fraction", &["0.02", "1", "2", "-0.1"]),
    ("--seed", &["1", "18446744073709551615", "-1"]),
    ("--soft-iron-scale", &["1.03,1.015", "0,1", "1e300,1"]),
    ("--hard-iron-nt", &["420,-310,1150", "1e308,0,0", "nan,0,0"]),
    ("--disturbed-stations", &["3", "1000"]),
    ("--md-step-m", &["30", "0", "1e308"]),
    ("--g-unit", &["g", "mps2", "mg"]),
];

const REF_OPTIONS: &[(&str, &[&str])] = &[
    ("--lat", &["60", "90", "-90", "91", "nan", "1e300"]),
    ("--lon", &["5", "180", "-180", "540", "inf"]),
    (
        "--date",
        &[
            "2026-06-01",
            "1899-12-31",
            "2030-01-01",
            "2031-01-01",
            "2025-02-29",
            "x",
        ],
    ),
    ("--altitude-m", &["0", "-1e9", "1e9", "nan", "1e6"]),
    ("--model", &["igrf14", "wmm2025", "igrf13"]),
    ("--format", &["text", "json", "xml"]),
];

fn generate_other(
    seed: u64,
    index: u64,
    fixture: &'static str,
    input: Vec<u8>,
    r: &mut Rng,
) -> Case {
    let mut mutations = Vec::new();
    let (command, mut args, table): (&'static str, Vec<String>, OptionTable) = if r.chance(0.7) {
        let kind = *r.pick(&["rotation", "well"]);
        let mut a: Vec<String> = vec![
            "simulate".into(),
            kind.into(),
            "-o".into(),
            "sim.csv".into(),
        ];
        if r.chance(0.5) {
            a.extend([
                "--truth".into(),
                "t.csv".into(),
                "--params".into(),
                "p.json".into(),
            ]);
        }
        ("simulate", a, SIM_OPTIONS)
    } else {
        let a = [
            "reference",
            "--lat",
            "60",
            "--lon",
            "5",
            "--date",
            "2026-06-01",
        ]
        .map(String::from)
        .to_vec();
        ("reference", a, REF_OPTIONS)
    };
    for _ in 0..1 + r.below(2) {
        let (flag, values) = r.pick(table);
        let v = *r.pick(values);
        if let Some(k) = args.iter().position(|a| a == flag) {
            args[k + 1] = v.to_string();
        } else {
            args.extend([flag.to_string(), v.to_string()]);
        }
        mutations.push(format!("option {flag} {v:?}"));
    }
    Case {
        seed,
        index,
        fixture,
        mutations,
        input,
        args,
        stdin: false,
        sink: Sink::File,
        command,
        drop_noise: false,
    }
}

/// The failure classes a case is checked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// Exit 101 or "panicked" on standard error.
    Panic,
    /// Killed by a signal (abort, segfault, out of memory).
    Signal,
    /// Did not finish within the timeout.
    Hang,
    /// An exit code outside {0, 1, 2, 3}.
    ExitCode,
    /// Exit 1 for bad input data without naming a line.
    NoLine,
    /// Success with a number of output rows other than the input's.
    RowCount,
    /// Success with inf or NaN in the output (CSV added columns, JSON, HTML).
    NonFinite,
    /// Failure that left the output, the summary or a temporary file.
    LeftBehind,
    /// The input file changed (an output was written onto it).
    InputDestroyed,
    /// Two outputs onto one file, and the run succeeded (one is lost).
    OutputClash,
    /// An invalid option value, range or combination exited 1, not 2 (the
    /// usage-error status).
    OptionExit,
    /// The message says "internal error": a bug by its own account.
    Internal,
}

impl Class {
    pub const ALL: [Class; 12] = [
        Class::Panic,
        Class::Signal,
        Class::Hang,
        Class::ExitCode,
        Class::NoLine,
        Class::RowCount,
        Class::NonFinite,
        Class::LeftBehind,
        Class::InputDestroyed,
        Class::OutputClash,
        Class::OptionExit,
        Class::Internal,
    ];
}

/// What a case did.
#[derive(Debug)]
pub struct Outcome {
    /// Exit code, `None` on a signal or a hang.
    pub code: Option<i32>,
    pub elapsed: Duration,
    pub stderr: String,
    pub failures: Vec<(Class, String)>,
}

impl Outcome {
    /// The outcome's label for the counts: exit 0..3, or the failure.
    pub fn label(&self) -> String {
        match self.code {
            Some(c) => format!("exit {c}"),
            None if self.failures.iter().any(|f| f.0 == Class::Hang) => "hang".into(),
            None => "signal".into(),
        }
    }
}

/// Exit-1 messages that need no line: a group's refusal, a file-level
/// condition, an output refusal.
fn is_refusal_or_file_level(msg: &str) -> bool {
    const NO_LINE_NEEDED: &[&str] = &[
        "group '",
        "the file is empty",
        "same file",
        "No such file",
        "Permission denied",
        "sort by group",
    ];
    NO_LINE_NEEDED.iter().any(|k| msg.contains(k))
}

/// An exit-1 message about an option (`magfix: error: --flag …`), not an
/// output refusal.
fn is_option_error(msg: &str) -> bool {
    msg.starts_with("magfix: error: --") && !msg.contains("same file")
}

/// Tokens that are not finite numbers.
fn non_finite(cell: &str) -> bool {
    let t = cell
        .trim()
        .trim_start_matches(['+', '-'])
        .to_ascii_lowercase();
    t == "inf" || t == "infinity" || t == "nan"
}

/// Words "NaN", "inf", "Infinity" in text (not inside other words), unless
/// the input has the same word: a label carried through (a group called
/// "NaN") is not a number magfix computed.
fn has_non_finite_word(text: &str, input: &[u8]) -> Option<String> {
    for w in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        if matches!(w, "NaN" | "nan" | "inf" | "Infinity" | "INF")
            && !input.windows(w.len()).any(|x| x == w.as_bytes())
        {
            return Some(w.to_string());
        }
    }
    None
}

/// Records of a CSV as the csv crate reads them (BOM stripped, CR, LF or
/// CRLF, quotes), without the header; `None` when it cannot be read.
fn csv_records(bytes: &[u8], delimiter: u8) -> Option<Vec<csv::ByteRecord>> {
    let mut rd = csv::ReaderBuilder::new()
        .flexible(true)
        .has_headers(true)
        .delimiter(delimiter)
        .from_reader(bytes);
    rd.byte_records().collect::<Result<Vec<_>, _>>().ok()
}

/// Runs one case in `dir` (created empty) and checks it.
pub fn run(bin: &Path, case: &Case, dir: &Path, timeout: Duration) -> Outcome {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).expect("case dir");
    let inp = dir.join("in.csv");
    std::fs::write(&inp, &case.input).expect("write input");
    // Standard output and error go beside the case directory, so that its
    // listing shows only what magfix wrote.
    let out_path = dir.with_extension("stdout");
    let err_path = dir.with_extension("stderr");
    let so = std::fs::File::create(&out_path).unwrap();
    let se = std::fs::File::create(&err_path).unwrap();
    // Under a 2 GB address-space cap, so that a runaway allocation ends as
    // an abort (a signal) instead of taking the machine.
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg("ulimit -v 2000000 2>/dev/null; exec \"$0\" \"$@\"")
        .arg(bin)
        .args(&case.args)
        .current_dir(dir)
        .stdout(so)
        .stderr(se)
        .env("RUST_BACKTRACE", "0");
    cmd.stdin(if case.stdin {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let t0 = Instant::now();
    let mut child = cmd.spawn().expect("spawn magfix");
    if case.stdin {
        let mut si = child.stdin.take().unwrap();
        let data = case.input.clone();
        std::thread::spawn(move || {
            let _ = si.write_all(&data);
        });
    }
    let mut failures = Vec::new();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break Some(s);
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let elapsed = t0.elapsed();
    let stdout = std::fs::read(&out_path).unwrap_or_default();
    let stderr =
        String::from_utf8_lossy(&std::fs::read(&err_path).unwrap_or_default()).into_owned();
    let _ = std::fs::remove_file(&out_path);
    let _ = std::fs::remove_file(&err_path);
    let code = status.and_then(|s| s.code());
    match status {
        None => failures.push((Class::Hang, format!("no exit after {:?}", timeout))),
        Some(s) if s.code().is_none() => {
            #[cfg(unix)]
            let sig = std::os::unix::process::ExitStatusExt::signal(&s);
            #[cfg(not(unix))]
            let sig: Option<i32> = None;
            failures.push((Class::Signal, format!("signal {sig:?}")));
        }
        _ => {}
    }
    if code == Some(101) || stderr.contains("panicked") {
        failures.push((Class::Panic, first_line(&stderr)));
    } else if let Some(c) = code {
        if !(0..=3).contains(&c) {
            failures.push((
                Class::ExitCode,
                format!("exit {c}: {}", first_line(&stderr)),
            ));
        }
    }
    // The input must be intact whatever happened.
    let now = std::fs::read(&inp).unwrap_or_default();
    if !case.stdin && now != case.input {
        failures.push((
            Class::InputDestroyed,
            format!(
                "exit {code:?}; in.csv {} → {} bytes",
                case.input.len(),
                now.len()
            ),
        ));
    }
    let listing: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            let mut v: Vec<String> = d
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        })
        .unwrap_or_default();
    let success = code == Some(0) || (code == Some(3) && case.command == "qc");
    if stderr.contains("internal error") {
        failures.push((Class::Internal, first_line(&stderr)));
    }
    if code == Some(1) && is_option_error(&stderr) {
        failures.push((Class::OptionExit, first_line(&stderr)));
    } else if code == Some(1)
        && matches!(case.command, "correct" | "qc" | "report")
        && !stderr.contains("line")
        && !is_refusal_or_file_level(&stderr)
    {
        failures.push((Class::NoLine, first_line(&stderr)));
    }
    if status.is_some() && !success {
        let extra: Vec<&String> = listing.iter().filter(|n| n.as_str() != "in.csv").collect();
        if !extra.is_empty() {
            failures.push((Class::LeftBehind, format!("exit {code:?} left {extra:?}")));
        }
    }
    if success {
        if matches!(
            case.sink,
            Sink::SummaryOntoOutput | Sink::SummaryOntoInput | Sink::OntoInput
        ) {
            failures.push((Class::OutputClash, format!("{:?} succeeded", case.sink)));
        }
        check_success(case, dir, &stdout, &mut failures);
    }
    Outcome {
        code,
        elapsed,
        stderr,
        failures,
    }
}

fn first_line(s: &str) -> String {
    s.lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .chars()
        .take(200)
        .collect()
}

fn delimiter(case: &Case) -> u8 {
    for (i, a) in case.args.iter().enumerate() {
        let v = if let Some(v) = a.strip_prefix("--delimiter=") {
            Some(v)
        } else if a == "--delimiter" {
            case.args.get(i + 1).map(String::as_str)
        } else {
            None
        };
        if let Some(v) = v {
            if v.len() == 1 {
                return v.as_bytes()[0];
            }
        }
    }
    b','
}

/// Invariants of a successful run.
fn check_success(case: &Case, dir: &Path, stdout: &[u8], failures: &mut Vec<(Class, String)>) {
    match case.command {
        "correct" => {
            let out = match case.sink {
                Sink::Stdout => stdout.to_vec(),
                Sink::OntoInput => std::fs::read(dir.join("in.csv")).unwrap_or_default(),
                _ => std::fs::read(dir.join("out.csv")).unwrap_or_default(),
            };
            let d = delimiter(case);
            let (Some(inp), Some(outr)) = (csv_records(&case.input, d), csv_records(&out, d))
            else {
                failures.push((
                    Class::RowCount,
                    "output or input not readable as CSV".into(),
                ));
                return;
            };
            let rows_ok = if case.drop_noise {
                outr.len() <= inp.len()
            } else {
                outr.len() == inp.len()
            };
            if !rows_ok {
                failures.push((
                    Class::RowCount,
                    format!("{} input rows, {} output rows", inp.len(), outr.len()),
                ));
            }
            // The added columns are the last ones of every row.
            for (i, rec) in outr.iter().enumerate() {
                let n = rec.len();
                for cell in rec
                    .iter()
                    .skip(n.saturating_sub(magfix_cli::output::ADDED_COLUMNS.len()))
                {
                    let cell = String::from_utf8_lossy(cell);
                    if non_finite(&cell) {
                        failures.push((
                            Class::NonFinite,
                            format!("output row {} has {cell:?}", i + 1),
                        ));
                        return;
                    }
                }
            }
            if let Ok(j) = std::fs::read(dir.join("s.json")) {
                let text = String::from_utf8_lossy(&j);
                if let Some(w) = has_non_finite_word(&text, &case.input) {
                    failures.push((Class::NonFinite, format!("summary has {w}")));
                }
            }
        }
        "report" => {
            let html = std::fs::read(dir.join("out.html")).unwrap_or_default();
            let text = String::from_utf8_lossy(&html);
            if let Some(w) = has_non_finite_word(&text, &case.input) {
                failures.push((Class::NonFinite, format!("report has {w}")));
            }
        }
        "simulate" => {
            for f in ["sim.csv", "t.csv", "p.json"] {
                let text = String::from_utf8_lossy(&std::fs::read(dir.join(f)).unwrap_or_default())
                    .into_owned();
                if let Some(w) = has_non_finite_word(&text, &case.input) {
                    failures.push((Class::NonFinite, format!("{f} has {w}")));
                }
            }
        }
        _ => {
            let text = String::from_utf8_lossy(stdout);
            if let Some(w) = has_non_finite_word(&text, &case.input) {
                failures.push((Class::NonFinite, format!("{} output has {w}", case.command)));
            }
        }
    }
}

/// Counts of a campaign: outcome labels, and per failure class the number
/// of cases and the first few reproducers.
#[derive(Default)]
pub struct Tally {
    pub cases: usize,
    pub outcomes: BTreeMap<String, usize>,
    pub failures: BTreeMap<Class, (usize, Vec<(u64, String)>)>,
    pub slowest: Duration,
}

impl Tally {
    pub fn add(&mut self, case: &Case, o: &Outcome) {
        self.cases += 1;
        *self.outcomes.entry(o.label()).or_default() += 1;
        self.slowest = self.slowest.max(o.elapsed);
        let mut seen = Vec::new();
        for (c, why) in &o.failures {
            if seen.contains(c) {
                continue;
            }
            seen.push(*c);
            let e = self.failures.entry(*c).or_default();
            e.0 += 1;
            if e.1.len() < 5 {
                e.1.push((
                    case.index,
                    format!(
                        "{why} | {} | {} | {}",
                        case.fixture,
                        case.mutations.join("; "),
                        case.shell()
                    ),
                ));
            }
        }
    }

    pub fn report(&self, seed: u64) -> String {
        let mut s = format!("{} cases, seed {seed}\noutcomes:\n", self.cases);
        for (k, v) in &self.outcomes {
            s.push_str(&format!("  {k:<8} {v}\n"));
        }
        s.push_str(&format!("slowest case: {:.2?}\n", self.slowest));
        if self.failures.is_empty() {
            s.push_str("no invariant violated\n");
        }
        for (c, (n, ex)) in &self.failures {
            s.push_str(&format!("{c:?}: {n} case(s)\n"));
            for (i, why) in ex {
                s.push_str(&format!("  --case {i}: {why}\n"));
            }
        }
        s
    }
}

/// The default location of the binary: `target/<profile>/magfix` under the
/// repository root, or `$CARGO_TARGET_DIR`.
pub fn default_bin(root: &Path, profile: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    target.join(profile).join("magfix")
}
