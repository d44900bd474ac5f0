//! A case from (seed, index): the fixture, its mutations, the command and
//! its options.

use super::case::*;
use super::mutate::*;
use super::rng::Rng;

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
pub(super) type OptionTable = &'static [(&'static str, &'static [&'static str])];

/// Odd values for `simulate` (either kind) and `reference`.
pub(super) const SIM_OPTIONS: &[(&str, &[&str])] = &[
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

pub(super) const REF_OPTIONS: &[(&str, &[&str])] = &[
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

pub(super) fn generate_other(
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
