//! Tool-frame conventions (issue 10): --axes / --g-axes / --b-axes undo swapped or reversed axes,
//! the frame warnings, and the README's convention check.

use super::{added_cells, correct_frame, fixture_text};
use crate::util::{run_ok, s, tempdir, write};

/// A fixture rewritten in another tool-frame convention: each of `g` and
/// `b` lists, for the file's x, y, z, which magfix axis it holds, signed
/// (so the file's x = sign × magfix's axis). Exact: only signs and order
/// change.
fn reframe_fixture(name: &str, g: [(usize, bool); 3], b: [(usize, bool); 3]) -> String {
    let text = fixture_text(name);
    let mut out = String::new();
    for (i, l) in text.lines().enumerate() {
        if i == 0 {
            out.push_str(l);
            out.push('\n');
            continue;
        }
        let c: Vec<&str> = l.split(',').collect();
        let neg = |s: &str| match s.strip_prefix('-') {
            Some(p) => p.to_string(),
            None => format!("-{s}"),
        };
        let pick = |base: usize, m: [(usize, bool); 3], k: usize| {
            let (axis, flip) = m[k];
            let v = c[base + axis];
            if flip { neg(v) } else { v.to_string() }
        };
        let mut cells: Vec<String> = c[..3].iter().map(|s| s.to_string()).collect();
        cells.extend((0..3).map(|k| pick(3, g, k)));
        cells.extend((0..3).map(|k| pick(6, b, k)));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

const ID: [(usize, bool); 3] = [(0, false), (1, false), (2, false)];

/// A vendor whose x and y are swapped (a mirror) gave a mirrored azimuth
/// that no QC can see: G·B and |B| do not change. `--axes y,x,z` maps the
/// file back, and then every added column is the original's (the `_corr`
/// columns are in magfix's frame); without it the azimuths come out
/// mirrored (A → 360° − A), QC passes alike and nothing warns — which is
/// why the README asks for a check against the test vector.
#[test]
fn swapped_x_and_y_corrected_with_axes_equal_the_original() {
    let swap = [(1, false), (0, false), (2, false)];
    let want = correct_frame(&fixture_text("rotation.csv"), &[]).0;
    let csv = reframe_fixture("rotation.csv", swap, swap);
    for extra in [
        &["--axes", "y,x,z"][..],
        &["--g-axes", "y,x,z", "--b-axes=y,x,z"],
    ] {
        assert_eq!(correct_frame(&csv, extra).0, want, "{extra:?}");
    }
    let (got, sum, err) = correct_frame(&csv, &[]);
    // A mirrored convention cannot be seen: no frame warning. (The fixture's
    // 2.2 % isotropic soft iron carries the earth-frame warning, which a
    // mirror does not change.)
    let frame_free = |w: &str| w.contains("possible external (earth-frame) disturbance");
    assert!(
        err.lines()
            .filter(|l| l.contains("warning"))
            .all(frame_free),
        "{err}"
    );
    assert!(sum.as_array().unwrap().iter().all(|g| {
        g["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .all(|w| frame_free(w.as_str().unwrap()))
    }));
    for (g, w) in got.iter().zip(&want) {
        // inc_deg identical; azi_raw_deg mirrored to the printed digit.
        assert_eq!(g[0], w[0]);
        let (a, b): (f64, f64) = (g[1].parse().unwrap(), w[1].parse().unwrap());
        assert!(
            ((a + b) % 360.0).abs() <= 1.5e-6 || ((a + b) % 360.0 - 360.0).abs() <= 1.5e-6,
            "{a} {b}"
        );
        assert_eq!((&g[14], &g[12]), (&w[14], &w[12]), "qc and noise alike");
    }
}

/// y and z reversed (a rotation by 180° about x): every inclination I reads
/// 180° − I and the azimuth A + 180°. In a well whose md increases down the
/// file that betrays itself (the tool would point up hole everywhere): it is
/// now a warning, and `--axes x,-y,-z` gives the original's columns.
#[test]
fn reversed_z_warns_in_a_well_and_axes_undo_it() {
    let yz = [(0, false), (1, true), (2, true)];
    let want = correct_frame(&fixture_text("well.csv"), &[]);
    assert!(!want.2.contains("above 90°"), "{}", want.2);
    let csv = reframe_fixture("well.csv", yz, yz);
    let (got, _, err) = correct_frame(&csv, &["--axes", "x,-y,-z"]);
    assert_eq!(got, want.0);
    assert_eq!(err, want.2);
    let (got, sum, err) = correct_frame(&csv, &[]);
    assert!(err.contains("every inclination is above 90°"), "{err}");
    let w = sum[0]["warnings"].as_array().unwrap();
    assert!(
        w.iter().any(|w| w.as_str().unwrap().contains("z axis")),
        "{w:?}"
    );
    for (g, w) in got.iter().zip(&want.0) {
        let (a, b): (f64, f64) = (g[0].parse().unwrap(), w[0].parse().unwrap());
        assert!((a + b - 180.0).abs() <= 1.5e-6, "inc {a} {b}");
    }
}

/// G and B in different frames (x and y swapped in B only) change G·B, so
/// the dip: with a reference, a median dip far from it now warns; the right
/// `--b-axes` gives the original's columns.
#[test]
fn g_and_b_in_different_frames_warn_through_the_dip() {
    let swap = [(1, false), (0, false), (2, false)];
    let want = correct_frame(&fixture_text("well.csv"), &[]).0;
    let csv = reframe_fixture("well.csv", ID, swap);
    assert_eq!(correct_frame(&csv, &["--b-axes", "y,x,z"]).0, want);
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", csv.as_bytes());
    let o = crate::util::run(
        &[
            "correct",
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
    assert!(o.ok(), "{}", o.stderr);
    assert!(
        o.stderr.contains("G and B are in different frames"),
        "{}",
        o.stderr
    );
}

/// An axis mapping that is not a signed permutation is a usage error, as is
/// --axes with --g-axes.
#[test]
fn bad_axis_mappings_are_usage_errors() {
    let dir = tempdir();
    let inp = write(dir.path(), "in.csv", crate::util::GOOD.as_bytes());
    for bad in [
        &["--axes", "x,x,z"][..],
        &["--axes", "x,y"],
        &["--b-axes", "x,y,w"],
        &["--axes", "x,y,z", "--g-axes", "x,y,z"],
    ] {
        let mut args = vec!["correct", s(&inp)];
        args.extend_from_slice(bad);
        let o = crate::util::run(&args, None);
        assert_eq!(o.code, Some(2), "{bad:?}: {}", o.stderr);
    }
    let o = crate::util::run(&["correct", s(&inp), "--axes", "x,x,z"], None);
    assert!(o.stderr.contains("axis x appears twice"), "{}", o.stderr);
}

/// The README's convention check: the test vector written by a tool with x
/// and y swapped reads mirrored without `--axes` and as the vector's
/// attitude (I 60°, A 79°, T 30°) with `--axes y,x,z`; the numbers are the
/// README's.
#[test]
fn readme_convention_check_numbers() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "tv.csv",
        b"gx,gy,gz,bx,by,bz\n-0.75,-0.433013,0.5,-41971.515,-6718.952,26329.595\n",
    );
    let cells = |extra: &[&str]| {
        let mut args = vec!["correct", s(&inp), "--method", "none"];
        args.extend_from_slice(extra);
        let c = added_cells(&run_ok(&args, None).stdout).remove(0);
        (c[0].clone(), c[1].clone(), c[5].clone())
    };
    let readme = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"),
    )
    .unwrap();
    let (i, a, t) = cells(&[]);
    assert_eq!(
        (i.as_str(), a.as_str(), t.as_str()),
        ("60.000004", "281.000012", "59.999983")
    );
    let (i2, a2, t2) = cells(&["--axes", "y,x,z"]);
    assert_eq!(
        (i2.as_str(), a2.as_str(), t2.as_str()),
        ("60.000004", "78.999988", "30.000017")
    );
    for n in [i, a, t, a2, t2] {
        assert!(readme.contains(&format!("{n}°")), "README lacks {n}°");
    }
}
