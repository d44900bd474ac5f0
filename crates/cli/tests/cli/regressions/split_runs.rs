//! A BHA change inside one group: warned by `correct`, and split into runs by `--split-runs` in
//! `correct` and `report`.

use crate::util::{read_json, run_ok, s, tempdir, write};

/// Issue 14 §3: a file without a group column in which the BHA changed
/// halfway (axial bias 400 → 1300 nT at station 150 of 300) was corrected as
/// one run with no warning. Now the change is warned with its md and
/// evidence and suggests --split-runs; with --split-runs the summary has the
/// two runs `#1` and `#2` (the file's one group has the empty label), split
/// where the axial bias changed, and the output rows are as many as the input
/// rows, in order.
#[test]
fn bha_change_is_warned_and_split_with_split_runs() {
    use magfix::simulate::{BhaChange, ErrorSpec, HardIronSpec, WellSpec, simulate_well};
    let spec = WellSpec {
        stations: 300,
        md_step_m: 10.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        turn_deg_per_30m: 0.5,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        bha_change: Some(BhaChange {
            station: 150,
            hard_iron_nt: [80.0, -60.0, 1300.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 1).unwrap();
    let mut csv = String::from("md,gx,gy,gz,bx,by,bz\n");
    for r in &sim.rows {
        let (g, b) = (r.reading.g, r.reading.b);
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            r.md.unwrap(),
            g.x,
            g.y,
            g.z,
            b.x,
            b.y,
            b.z
        );
    }
    let dir = tempdir();
    let input = write(dir.path(), "two_runs.csv", csv.as_bytes());
    let field = format!("{}", spec.reference.total_nt());
    let dip = format!("{}", spec.reference.dip_deg());
    let md_150 = format!("md {}", sim.rows[150].md.unwrap());
    for split in [false, true] {
        let summary = dir.path().join(format!("s{split}.json"));
        let out = dir.path().join(format!("o{split}.csv"));
        let mut args = vec![
            "correct",
            s(&input),
            "-o",
            s(&out),
            "--summary",
            s(&summary),
            "--field-nt",
            &field,
            "--dip-deg",
            &dip,
        ];
        if split {
            args.push("--split-runs");
        }
        run_ok(&args, None);
        let j = read_json(&summary);
        let groups = j.as_array().unwrap();
        let rows = std::fs::read_to_string(&out).unwrap();
        assert_eq!(rows.lines().count(), 301);
        let text = groups[0]["warnings"].to_string();
        if split {
            let labels: Vec<&str> = groups
                .iter()
                .map(|g| g["group"].as_str().unwrap())
                .collect();
            assert_eq!(labels, ["#1", "#2"], "{j}");
            assert_eq!(groups[0]["n_samples"], 150);
            let second = groups[1]["warnings"].to_string();
            assert!(
                second.contains("run 2 of 2") && second.contains(&md_150),
                "{second}"
            );
        } else {
            assert_eq!(groups.len(), 1);
            assert!(
                text.contains("--split-runs") && text.contains(&md_150) && text.contains("√F"),
                "{text}"
            );
        }
    }
}

/// Issue 14 §3: `report --split-runs` shows the runs `correct --split-runs`
/// corrects, not the group corrected as one run (whose bz, ≈ 850 nT, lies
/// between the two BHAs' 400 and 1 300): each run is a group of the report,
/// `#1` and `#2`, with its own sections, figures and table rows, and the
/// axial bias each run's MSA found (≈ 400 and ≈ 1 300 nT, within 4σ of the
/// truth).
#[test]
fn report_with_split_runs_shows_each_run() {
    use magfix::simulate::{BhaChange, ErrorSpec, HardIronSpec, WellSpec, simulate_well};
    let spec = WellSpec {
        stations: 300,
        md_step_m: 10.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        turn_deg_per_30m: 0.5,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        bha_change: Some(BhaChange {
            station: 150,
            hard_iron_nt: [80.0, -60.0, 1300.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 1).unwrap();
    let mut csv = String::from("md,gx,gy,gz,bx,by,bz\n");
    for r in &sim.rows {
        let (g, b) = (r.reading.g, r.reading.b);
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            r.md.unwrap(),
            g.x,
            g.y,
            g.z,
            b.x,
            b.y,
            b.z
        );
    }
    let dir = tempdir();
    let input = write(dir.path(), "two_runs.csv", csv.as_bytes());
    let field = format!("{}", spec.reference.total_nt());
    let dip = format!("{}", spec.reference.dip_deg());
    let mut htmls = Vec::new();
    for split in [false, true] {
        let out = dir.path().join(format!("r{split}.html"));
        let mut args = vec![
            "report",
            s(&input),
            "-o",
            s(&out),
            "--method",
            "msa",
            "--no-compare",
            "--field-nt",
            &field,
            "--dip-deg",
            &dip,
        ];
        if split {
            args.push("--split-runs");
        }
        run_ok(&args, None);
        htmls.push(std::fs::read_to_string(&out).unwrap());
    }
    // The summary table's MSA estimates, "…; bz V ± S; …", in group order.
    let bz = |html: &str| -> Vec<(f64, f64)> {
        html.split("; bz ")
            .skip(1)
            .map(|rest| {
                let mut w = rest.split_whitespace();
                let v: f64 = w.next().unwrap().parse().unwrap();
                assert_eq!(w.next(), Some("±"));
                let s: f64 = w.next().unwrap().trim_end_matches(';').parse().unwrap();
                (v, s)
            })
            .collect()
    };
    let (one, split) = (&htmls[0], &htmls[1]);
    assert!(!one.contains("<h2>Group #"), "one run drawn as runs");
    assert!(
        split.contains("<h2>Group #1") && split.contains("<h2>Group #2"),
        "each run its own section"
    );
    // One run: a single bz between the two BHAs'; split: each run's own.
    let b1 = bz(one);
    assert!(b1.iter().all(|&(v, _)| v < 1000.0), "{b1:?}");
    let b2 = bz(split);
    assert!(b2.len() >= 2, "{b2:?}");
    for (&(v, s), truth) in b2.iter().zip([400.0, 1300.0]) {
        assert!((v - truth).abs() <= 4.0 * s, "bz {v} ± {s} against {truth}");
    }
}

/// `report --split-runs`: a group whose correction failed was silently
/// shown unsplit, and a truth shorter than the records was sliced into
/// empty per-run truths without a word. Both now keep the group whole with
/// a note in its section saying why.
#[test]
fn report_split_runs_says_why_a_group_stays_whole() {
    use magfix::core::{Sample, SurveyRecord, Vector3};
    use magfix::simulate::{BhaChange, ErrorSpec, HardIronSpec, WellSpec, simulate_well};
    use magfix::{CorrectOptions, Method};
    use magfix_cli::report::{GroupData, ReportInput, render_report, split_runs};
    // A correction that fails: short-collar without a reference.
    let recs: Vec<SurveyRecord> = (0..6)
        .map(|i| SurveyRecord {
            row: i,
            station: None,
            md: None,
            sample: Sample::new(
                Vector3::new(0.5, 0.0, 0.866_025_4),
                Vector3::new(20_000.0, 1_000.0 * i as f64, 40_000.0),
            ),
        })
        .collect();
    let mut input = ReportInput::new("x.csv", vec![GroupData::new("g", recs)]);
    input.options = CorrectOptions {
        method: Method::ShortCollar,
        split_runs: true,
        ..CorrectOptions::default()
    };
    input.compare.clear();
    let out = split_runs(&input).unwrap();
    assert_eq!(out.groups.len(), 1);
    let note = &out.groups[0].notes;
    assert!(
        note.len() == 1 && note[0].contains("not split") && note[0].contains("failed"),
        "{note:?}"
    );
    let html = render_report(&input).unwrap();
    assert!(
        html.contains("[report] --split-runs: not split"),
        "no note in the section"
    );

    // A well the split cuts in two, with a truth of 10 values for 300 records.
    let spec = WellSpec {
        stations: 300,
        md_step_m: 10.0,
        build_deg_per_30m: 1.0,
        max_inc_deg: 75.0,
        turn_deg_per_30m: 0.5,
        errors: ErrorSpec {
            hard_iron: HardIronSpec::Fixed([80.0, -60.0, 400.0]),
            noise_nt: 30.0,
            spike_fraction: 0.0,
            bursts: 0,
            ..ErrorSpec::default()
        },
        bha_change: Some(BhaChange {
            station: 150,
            hard_iron_nt: [80.0, -60.0, 1300.0],
        }),
        ..WellSpec::default()
    };
    let sim = simulate_well(&spec, 1).unwrap();
    let recs: Vec<SurveyRecord> = sim
        .rows
        .iter()
        .enumerate()
        .map(|(i, r)| SurveyRecord {
            row: i,
            station: None,
            md: r.md,
            sample: r.reading,
        })
        .collect();
    let mut g = GroupData::new("well", recs);
    let opts = CorrectOptions {
        method: Method::Msa,
        reference: Some(spec.reference),
        split_runs: true,
        ..CorrectOptions::default()
    };
    let mut input = ReportInput::new("w.csv", vec![g.clone()]);
    input.options = opts.clone();
    // With a full truth the group is split (the case is one that splits).
    g.truth.azi_deg = Some(("azi_true".into(), vec![Some(1.0); 300]));
    input.groups = vec![g.clone()];
    let out = split_runs(&input).unwrap();
    assert!(out.groups.len() >= 2, "{}", out.groups.len());
    assert!(out.groups.iter().all(|g| g.notes.is_empty()));
    g.truth.azi_deg = Some(("azi_true".into(), vec![Some(1.0); 10]));
    input.groups = vec![g];
    let out = split_runs(&input).unwrap();
    assert_eq!(out.groups.len(), 1, "a short truth split anyway");
    let note = &out.groups[0].notes;
    assert!(
        note.len() == 1 && note[0].contains("'azi_true' has 10 values for 300 records"),
        "{note:?}"
    );
}
