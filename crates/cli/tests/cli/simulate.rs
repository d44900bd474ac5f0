//! `magfix simulate`: determinism and the files it writes.

use crate::util::*;

fn sim(dir: &std::path::Path, tag: &str, args: &[&str]) -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let o = dir.join(format!("{tag}.csv"));
    let t = dir.join(format!("{tag}_truth.csv"));
    let p = dir.join(format!("{tag}_params.json"));
    let mut a = args.to_vec();
    a.extend(["-o", s(&o), "--truth", s(&t), "--params", s(&p)]);
    run_ok(&a, None);
    (
        std::fs::read(o).unwrap(),
        std::fs::read(t).unwrap(),
        std::fs::read(p).unwrap(),
    )
}

#[test]
fn rotation_is_deterministic_for_a_seed() {
    let dir = tempdir();
    let args = [
        "simulate",
        "rotation",
        "--azimuths-deg",
        "30,150",
        "--samples-per-station",
        "2",
        "--seed",
        "11",
    ];
    let a = sim(dir.path(), "a", &args);
    let b = sim(dir.path(), "b", &args);
    assert!(a == b, "same seed, different bytes");
    let mut other = args.to_vec();
    let last = other.len() - 1;
    other[last] = "12";
    let c = sim(dir.path(), "c", &other);
    assert!(
        a.0 != c.0 && a.1 != c.1,
        "a different seed must change readings and truth"
    );
    // Readings: one row per sample, one group per azimuth.
    let text = String::from_utf8(a.0).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("group,station,sample,gx,gy,gz,bx,by,bz"));
    assert_eq!(lines.clone().count(), 2 * 72 * 2);
    assert!(lines.clone().next().unwrap().starts_with("azi030,0,0,"));
    assert!(lines.last().unwrap().starts_with("azi150,71,1,"));
    // Truth: same rows; about 0.6 % spikes and one burst of 6.
    let truth = String::from_utf8(a.1).unwrap();
    let kinds: Vec<&str> = truth
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(7).unwrap())
        .collect();
    assert_eq!(kinds.len(), 288);
    assert_eq!(kinds.iter().filter(|k| **k == "burst").count(), 6);
    let spikes = kinds.iter().filter(|k| **k == "spike").count();
    // round(0.006 * 288) = 2 drawn, a burst may cover one of them.
    assert!((1..=2).contains(&spikes), "{spikes}");
    let params: serde_json::Value = serde_json::from_slice(&a.2).unwrap();
    assert_eq!(params["seed"], 11);
    assert_eq!(params["spec"]["geometry"], "rotation");
    assert_eq!(
        params["groups"][0]["hard_iron_nt"],
        serde_json::json!([120.0, -80.0, 650.0])
    );
}

#[test]
fn well_with_disturbance_and_runs() {
    let dir = tempdir();
    let args = [
        "simulate",
        "well",
        "--stations",
        "40",
        "--runs",
        "2",
        "--disturbed-stations",
        "3",
        "--disturbed-start",
        "10",
        "--g-unit",
        "mps2",
        "--hard-iron-random",
        "--seed",
        "3",
    ];
    let (readings, truth, params) = sim(dir.path(), "w", &args);
    let text = String::from_utf8(readings).unwrap();
    assert_eq!(
        text.lines().next(),
        Some("group,station,md,gx,gy,gz,bx,by,bz")
    );
    assert_eq!(text.lines().count(), 41);
    assert!(text.lines().nth(1).unwrap().starts_with("run1,0,300.000,"));
    assert!(
        text.lines()
            .nth(40)
            .unwrap()
            .starts_with("run2,39,1470.000,")
    );
    let truth = String::from_utf8(truth).unwrap();
    let disturbed: Vec<usize> = truth
        .lines()
        .skip(1)
        .enumerate()
        .filter(|(_, l)| l.split(',').nth(7) == Some("disturbed"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(disturbed, [10, 11, 12]);
    let params: serde_json::Value = serde_json::from_slice(&params).unwrap();
    // Random hard iron per run: the two runs differ.
    assert_ne!(
        params["groups"][0]["hard_iron_nt"],
        params["groups"][1]["hard_iron_nt"]
    );
    // The readings correct cleanly with the m/s² unit detected.
    let inp = dir.path().join("w.csv");
    let o = run_ok(
        &[
            "qc",
            s(&inp),
            "--method",
            "none",
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
        ],
        None,
    );
    assert!(o.stdout_str().contains("mps2"), "{}", o.stdout_str());
}

#[test]
fn invalid_simulation_parameters_fail_cleanly() {
    let dir = tempdir();
    let out = dir.path().join("x.csv");
    let o = run(
        &[
            "simulate",
            "rotation",
            "-o",
            s(&out),
            "--spike-fraction",
            "1.5",
        ],
        None,
    );
    assert_usage_error(&o, "--spike-fraction");
    assert!(o.stderr.contains("valid: [0, 1]"), "{}", o.stderr);
    let o = run(
        &[
            "simulate",
            "well",
            "-o",
            s(&out),
            "--stations",
            "5",
            "--burst-len",
            "9",
            "--bursts",
            "1",
        ],
        None,
    );
    assert_usage_error(
        &o,
        "--bursts, --burst-len: 1 bursts of 9 samples need 9 samples, more than the 5 rows",
    );
    assert!(
        o.stderr.contains("Usage: magfix simulate well"),
        "{}",
        o.stderr
    );
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn fixtures_are_reproducible() {
    // The commands of fixtures/README.md must regenerate the fixtures byte
    // for byte.
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let dir = tempdir();
    let (r, rt, rp) = sim(
        dir.path(),
        "rotation",
        &[
            "simulate",
            "rotation",
            "--seed",
            "7",
            "--inc-deg",
            "20",
            "--azimuths-deg",
            "60,150,240,330",
            "--hard-iron-nt",
            "420,-310,1150",
            "--soft-iron-scale",
            "1.03,1.015",
            "--soft-iron-cross",
            "0.006",
            "--noise-nt",
            "20",
            "--spike-fraction",
            "0.02",
            "--bursts",
            "2",
            "--burst-len",
            "8",
        ],
    );
    let (w, wt, wp) = sim(
        dir.path(),
        "well",
        &[
            "simulate",
            "well",
            "--seed",
            "11",
            "--disturbed-start",
            "40",
            "--disturbed-stations",
            "3",
            "--disturbed-ned-nt",
            "600,0,900",
        ],
    );
    let (b, bt, bp) = sim(
        dir.path(),
        "bench",
        &[
            "simulate",
            "rotation",
            "--seed",
            "15",
            "--inc-deg",
            "70",
            "--field-nt",
            "50050",
            "--dip-deg",
            "45.2",
            "--azimuths-deg",
            "30,60,68.8,120,150,210,240,291.2,300,330",
            "--hard-iron-nt",
            "420,-310,1150",
            "--soft-iron-scale",
            "1.03,1.03",
            "--soft-iron-cross",
            "0.005",
            "--spike-fraction",
            "0",
            "--bursts",
            "0",
            "--samples-per-station",
            "4",
        ],
    );
    for (name, bytes) in [
        ("bench.csv", b),
        ("bench_truth.csv", bt),
        ("bench_params.json", bp),
        ("rotation.csv", r),
        ("rotation_truth.csv", rt),
        ("rotation_params.json", rp),
        ("well.csv", w),
        ("well_truth.csv", wt),
        ("well_params.json", wp),
    ] {
        let want =
            std::fs::read(fixtures.join(name)).unwrap_or_else(|e| panic!("fixtures/{name}: {e}"));
        assert!(
            want == bytes,
            "fixtures/{name} differs from what its command in fixtures/README.md makes"
        );
    }
}

/// `simulate rotation --earth-field-nt`: a field fixed in the earth frame in
/// every group (issue 15 §3). In the bearing frame (the default) 1 500 nT
/// along a 30° bearing is the NED vector 1500·(cos 30°, sin 30°, 0); the
/// parameters record it, the truth marks every row disturbed, and the
/// frame option alone is a usage error.
#[test]
fn rotation_earth_field_in_either_frame() {
    let dir = tempdir();
    let base = [
        "simulate",
        "rotation",
        "--inc-deg",
        "70",
        "--azimuths-deg",
        "30",
        "--samples-per-station",
        "1",
        "--noise-nt",
        "0",
        "--spike-fraction",
        "0",
        "--bursts",
        "0",
        "--soft-iron-scale",
        "1,1",
        "--soft-iron-cross",
        "0",
    ];
    let with = |extra: &[&'static str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        a
    };
    let (plain, _, plain_p) = sim(dir.path(), "plain", &base);
    let (bearing, truth, params) = sim(dir.path(), "b", &with(&["--earth-field-nt", "1500,0,0"]));
    let (ned, _, _) = sim(
        dir.path(),
        "n",
        &with(&[
            "--earth-field-nt",
            "1299.0381057,750,0",
            "--earth-field-frame",
            "ned",
        ]),
    );
    let p: serde_json::Value = serde_json::from_slice(&params).unwrap();
    assert_eq!(
        p["spec"]["earth_field"],
        serde_json::json!({"nt": [1500.0, 0.0, 0.0], "frame": "bearing"})
    );
    assert!(!String::from_utf8(plain_p).unwrap().contains("earth_field"));
    let truth = String::from_utf8(truth).unwrap();
    assert!(
        truth.lines().skip(1).all(|l| l.contains("disturbed")),
        "{truth}"
    );
    let nums = |b: &[u8]| -> Vec<f64> {
        std::str::from_utf8(b)
            .unwrap()
            .lines()
            .skip(1)
            .flat_map(|l| {
                l.split(',')
                    .skip(3)
                    .map(|x| x.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let (b, n, p0) = (nums(&bearing), nums(&ned), nums(&plain));
    assert_eq!(b.len(), 72 * 6);
    // The same vector: equal to the printed digits (1e-3 nT, 1e-7 g).
    assert!(b.iter().zip(&n).all(|(x, y)| (x - y).abs() <= 2e-3));
    // And not the undisturbed readings: |ΔB| = 1500 nT on every row.
    for (row_b, row_p) in b.chunks(6).zip(p0.chunks(6)) {
        let d: f64 = (3..6)
            .map(|k| (row_b[k] - row_p[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((d - 1500.0).abs() < 0.01, "{d}");
    }
    let o = run(
        &[
            "simulate",
            "rotation",
            "--earth-field-frame",
            "ned",
            "-o",
            "x.csv",
        ],
        None,
    );
    assert_usage_error(&o, "--earth-field-nt");
}
