//! A case (fixture, command, options, output sink) and the fixtures and
//! odd values the mutations draw from.

use std::path::Path;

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

pub(super) const NASTY_NUMBERS: &[&str] = &[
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

pub(super) const NASTY_IDS: &[&str] = &[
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

pub(super) const NASTY_LABELS: &[&str] = &[
    "",
    " ",
    "\"quoted, label\"",
    "ünïcödé",
    "a\"b",
    "group",
    "\"\"",
    "x\ty",
];

pub(super) const NASTY_NAMES: &[&str] = &[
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

pub(super) const INSERTS: &[&[u8]] = &[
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
