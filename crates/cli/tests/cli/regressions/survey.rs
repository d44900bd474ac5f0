//! `magfix survey` (and the survey part of `report`): lengths beyond the error model are an error,
//! not a NaN.

use super::{non_finite_tokens, run_with_deadline};
use crate::util::{run, run_ok, s, tempdir, write};

/// Lengths whose squares overflow (md of 1e150) made the error model's
/// covariance NaN: `magfix survey` stopped with "internal error … please
/// report this input", and `magfix report` printed a NaN ellipse azimuth in
/// the trajectory caption (hidden from the non-finite guard by the caption's
/// escaping). The library refuses the covariance now: a plain error naming
/// the station, and a report without those ellipses that says why.
#[test]
fn survey_lengths_beyond_the_error_model_are_an_error_not_a_nan() {
    let dir = tempdir();
    let inp = write(
        dir.path(),
        "h.csv",
        b"md,inc,azi\n0,0,0\n1e150,10,20\n2e150,20,30\n",
    );
    let reference = [
        "--field-nt",
        "50000",
        "--dip-deg",
        "65",
        "--declination-deg",
        "0",
    ];
    let mut a = vec!["survey", s(&inp)];
    a.extend(reference);
    let o = run(&a, None);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains("too large for the error model") && !o.stderr.contains("internal error"),
        "{}",
        o.stderr
    );
    // --tool-code none: the positions alone are still given.
    let mut a = vec!["survey", s(&inp), "--tool-code", "none"];
    a.extend(reference);
    run_ok(&a, None);

    let inp = write(
        dir.path(),
        "r.csv",
        b"md,gx,gy,gz,bx,by,bz\n\
          0,0,-0.5,0.8660254,20000,0,40000\n\
          1e150,0.1,-0.5,0.8660254,20000,100,40000\n\
          2e150,0.1,-0.5,0.8660254,20000,100,40000\n",
    );
    let out = dir.path().join("r.html");
    let mut a = vec!["report", s(&inp), "-o", s(&out), "--method", "short-collar"];
    a.extend(reference);
    let o = run_with_deadline(&a, 120);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    let bad = non_finite_tokens(&html);
    assert!(bad.is_empty(), "non-finite numbers in the report: {bad:?}");
    assert!(!html.contains("&#78;aN") && !html.contains("&#105;nf"));
    assert!(
        html.contains("raw: no ellipses (MWD+SRGM: station 1")
            && html.contains("too large for the error model"),
        "the caption says why there are no ellipses"
    );
}
