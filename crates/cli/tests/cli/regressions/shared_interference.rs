//! `--shared-interference`: where it is refused, determinism across threads, and a group next to a
//! casing left out of the shared fit.

/// `--shared-interference` (issue 15 §2): refused with status 2 where it
/// cannot apply (another method, no reference, a well), and with it the
/// output and summary are byte-identical with 1 and 2 threads.
#[test]
fn shared_interference_refusals_and_determinism() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let rot = root.join("fixtures/rotation.csv");
    let well = root.join("fixtures/well.csv");
    let (rot, well) = (rot.to_str().unwrap(), well.to_str().unwrap());
    let o = crate::util::run(
        &[
            "correct",
            rot,
            "--method",
            "paper",
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--shared-interference",
        ],
        None,
    );
    crate::util::assert_usage_error(&o, "--shared-interference");
    let o = crate::util::run(&["correct", rot, "--shared-interference"], None);
    crate::util::assert_usage_error(&o, "--shared-interference");
    let o = crate::util::run(
        &[
            "correct",
            well,
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "--shared-interference",
        ],
        None,
    );
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(
        o.stderr.contains("not a rotation test") && o.stderr.contains("--shared-interference"),
        "{}",
        o.stderr
    );
    let dir = crate::util::tempdir();
    let mut outs = Vec::new();
    for t in ["1", "2"] {
        let (csv, js) = (
            dir.path().join(format!("o{t}.csv")),
            dir.path().join(format!("s{t}.json")),
        );
        crate::util::run_ok(
            &[
                "correct",
                rot,
                "--field-nt",
                "50000",
                "--dip-deg",
                "65",
                "--shared-interference",
                "--threads",
                t,
                "-o",
                csv.to_str().unwrap(),
                "--summary",
                js.to_str().unwrap(),
            ],
            None,
        );
        outs.push((std::fs::read(&csv).unwrap(), std::fs::read(&js).unwrap()));
    }
    assert!(outs[0] == outs[1], "threads 1 and 2 differ");
    let s: serde_json::Value = serde_json::from_slice(&outs[0].1).unwrap();
    for g in s.as_array().unwrap() {
        let sh = &g["shared_interference"];
        assert_eq!(sh["groups"].as_array().unwrap().len(), 4);
        assert!(sh["agreement"]["dof"].as_u64().unwrap() == 18, "{sh}");
        assert!(g["azimuth_sigma_deg"].as_f64().unwrap() < 0.01, "{g}");
    }
}

/// `--shared-interference` with one group next to a casing (issue 15
/// §3(3)): the shared-iron bench (`fixtures/bench.csv`) and one more group
/// simulated with a field of 1 500 nT fixed in the earth frame along its
/// bearing. Before, the casing group was corrected with the fit it had
/// pulled off (and pulled every other bearing off with it), its rows said
/// nothing and its σ was a few thousandths of a degree; now the summary
/// names it as left out, its rows say `external_disturbance` in `qc`, its
/// warning says why, and its σ includes the unexplained field.
#[test]
fn shared_interference_names_a_group_next_to_a_casing() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let bench = std::fs::read_to_string(root.join("fixtures/bench.csv")).unwrap();
    let dir = crate::util::tempdir();
    let one = dir.path().join("one.csv");
    let args = [
        &["simulate"],
        crate::util::CASING_ROTATION,
        &["-o", one.to_str().unwrap()],
    ];
    crate::util::run_ok(&args.concat(), None);
    let one = std::fs::read_to_string(&one).unwrap();
    let mut csv = bench.clone();
    for l in one.lines().skip(1) {
        csv.push_str(&l.replacen("azi150,", "casing150,", 1));
        csv.push('\n');
    }
    let input = crate::util::write(dir.path(), "in.csv", csv.as_bytes());
    let (out, js) = (dir.path().join("o.csv"), dir.path().join("s.json"));
    let o = crate::util::run_ok(
        &[
            "correct",
            input.to_str().unwrap(),
            "--field-nt",
            "50050",
            "--dip-deg",
            "45.2",
            "--shared-interference",
            "-o",
            out.to_str().unwrap(),
            "--summary",
            js.to_str().unwrap(),
        ],
        None,
    );
    assert!(
        o.stderr
            .contains("group 'casing150': possible external (earth-frame) disturbance")
            && o.stderr.contains("left out of the shared fit"),
        "{}",
        o.stderr
    );
    let summary = crate::util::read_json(&js);
    let groups = summary
        .get("groups")
        .unwrap_or(&summary)
        .as_array()
        .unwrap()
        .clone();
    assert_eq!(groups.len(), 11);
    for g in &groups {
        let name = g["group"].as_str().unwrap();
        let s = &g["shared_interference"];
        assert_eq!(s["agreement"]["excluded"], serde_json::json!(["casing150"]));
        assert_eq!(s["agreement"]["agree"], true);
        assert_eq!(s["excluded"], name == "casing150", "{name}");
        let sigma = g["azimuth_sigma_deg"].as_f64().unwrap();
        if name == "casing150" {
            assert!(sigma > 0.5, "{name}: σ {sigma}");
        } else {
            assert!(sigma < 0.01, "{name}: σ {sigma}");
        }
    }
    let text = String::from_utf8(std::fs::read(&out).unwrap()).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let qc = header.iter().position(|h| *h == "qc").unwrap();
    let (mut casing, mut others) = (0, 0);
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        let noted = cells[qc].split(';').any(|n| n == "external_disturbance");
        if cells[0] == "casing150" {
            assert!(noted, "{l}");
            casing += 1;
        } else {
            assert!(!noted, "{l}");
            others += 1;
        }
    }
    assert_eq!((casing, others), (288, 2880));
}
