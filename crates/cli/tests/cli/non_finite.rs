//! No output holds `NaN` or `inf`: the report's guard against a printed
//! non-finite number sees every number the report formats (the HTML
//! escaping once rewrote `NaN` in any escaped text, captions and tables
//! included, hiding it from the guard), and the user's text that reads like
//! one (a group named `NaN`) is shown without tripping it.

use magfix::{CorrectOptions, Method};
use magfix_cli::output::find_non_finite_text;
use magfix_cli::report::{GroupData, ReportInput, escape, render_report, user_text};
use magfix_core::{Reference, SurveyRecord, TrueAttitude, forward};
use proptest::prelude::*;

fn reference() -> Reference {
    Reference::new(50_000.0, 65.0).unwrap()
}

/// A rotation test: 24 toolface stations of 3 samples, a hard iron and a
/// deterministic ±10 nT wobble.
fn rotation_records() -> Vec<SurveyRecord> {
    let r = reference();
    let mut out = Vec::new();
    for s in 0..24 {
        for k in 0..3 {
            let mut sample = forward(
                &TrueAttitude {
                    inc_deg: 30.0,
                    azi_deg: 100.0,
                    gtf_deg: 15.0 * s as f64,
                },
                &r,
                1.0,
            );
            let w = ((s * 31 + k * 17) % 21) as f64 - 10.0;
            sample.b += magfix_core::Vector3::new(150.0 + w, -90.0 - w, 500.0);
            out.push(SurveyRecord {
                row: out.len(),
                station: Some(s as u32),
                md: None,
                sample,
            });
        }
    }
    out
}

fn options(method: Method) -> CorrectOptions {
    CorrectOptions {
        method,
        reference: Some(reference()),
        ..Default::default()
    }
}

/// The text a browser shows for `html`: the five entities and numeric
/// character references decoded.
fn shown(html: &str) -> String {
    let mut out = String::new();
    let mut rest = html;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..].find(';').expect("an entity ends with ;") + i;
        let name = &rest[i + 1..end];
        out.push(match name {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "#39" => '\'',
            n => char::from_u32(n.strip_prefix('#').unwrap().parse().unwrap()).unwrap(),
        });
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    out
}

/// The defect: a caption or table cell holding a NaN the report formatted
/// went through `escape`, which wrote it `&#78;aN`, so the page's guard
/// never saw it. Now only the user's text is kept from the guard.
#[test]
fn escape_leaves_a_formatted_non_finite_number_visible_to_the_guard() {
    for (x, token) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
    ] {
        let caption = format!("Offset removed ({x:.1}, 12.0) nT.");
        let html = escape(&caption);
        let t = find_non_finite_text(&html).unwrap_or_else(|| panic!("{html}"));
        assert_eq!((t.token.as_str(), t.column), (token, 17), "{html}");
        // After the user's text too, which alone is not flagged.
        let caption = format!("Group {}: centre {x} nT", user_text("NaN"));
        let html = escape(&caption);
        assert!(html.starts_with("Group &#78;aN: centre "), "{html}");
        let t = find_non_finite_text(&html).unwrap_or_else(|| panic!("{html}"));
        assert_eq!(t.token, token);
        assert_eq!(t.column, "Group &#78;aN: centre ".len() + 1);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Any user text (built of the pieces that make a non-finite token and
    /// those the escaping rewrites) is shown as it is, and never trips the
    /// guard; a non-finite number formatted next to it always does.
    #[test]
    fn user_text_is_shown_unchanged_and_never_taken_for_a_number(
        parts in proptest::collection::vec(
            proptest::sample::select(vec![
                "NaN", "inf", "-", "+", "N", "a", "i", "nf", "x", "_", "7", ".", " ", "&", "<", "'", "\"", "é", ",",
            ]),
            0..12,
        ),
        x in proptest::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
    ) {
        let label: String = parts.concat();
        let html = escape(&user_text(&label));
        prop_assert_eq!(find_non_finite_text(&html), None, "{} -> {}", label, html);
        prop_assert_eq!(shown(&html), label.clone());
        let html = escape(&format!("'{}' {x}", user_text(&label)));
        let t = find_non_finite_text(&html);
        prop_assert!(t.is_some(), "{} -> {}", label, html);
    }
}

/// A library caller's truth holding non-finite azimuths: a true azimuth
/// that is not a finite number counts as none (as a truth file's cell that
/// is not a number does), so the azimuth error is over the finite ones and
/// a station's mean truth is not NaN; nothing non-finite is shown.
#[test]
fn a_non_finite_truth_is_no_truth() {
    let records = rotation_records();
    let n = records.len();
    let mut g = GroupData::new("A", records);
    // Every other row's truth is not finite; the others are the true 100°.
    let truth: Vec<Option<f64>> = (0..n)
        .map(|i| {
            Some(match i % 4 {
                0 => f64::NAN,
                2 => f64::INFINITY,
                _ => 100.0,
            })
        })
        .collect();
    g.truth.azi_deg = Some(("true_azi_deg".into(), truth.clone()));
    g.truth.azi_noise_only_deg = Some(("azi_noise_only_deg".into(), truth));
    let mut input = ReportInput::new("t.csv", vec![g]);
    input.options = options(Method::None);
    input.compare.clear();
    let html = render_report(&input).unwrap();
    assert_eq!(find_non_finite_text(&html), None);
    assert!(!html.contains("&#78;aN") && !html.contains("&#105;nf"));
    // The error is over the n/2 finite truths (n = 72: 36), for the raw
    // run and the noise floor.
    assert_eq!(
        html.matches(&format!("(n = {})", n / 2)).count(),
        2,
        "{}",
        &html[html.find("Methods compared").unwrap()..][..1500]
    );
}

/// The user's text everywhere it is shown (group, station, file and truth
/// column names, the refusal that quotes the group, the warnings that name
/// groups) reads like a non-finite number: the report is written (the
/// guard takes none of it for a number) and shows each as it is.
#[test]
fn labels_that_read_as_non_finite_numbers_are_shown_not_refused() {
    let mut a = GroupData::new("NaN", rotation_records());
    a.stations = (0..24)
        .map(|i| {
            if i % 2 == 0 {
                "inf".into()
            } else {
                format!("-inf {i}")
            }
        })
        .collect();
    let n = a.records.len();
    a.truth.azi_deg = Some(("-inf".into(), vec![Some(100.0); n]));
    // Too few samples for DBSCAN: the paper method refuses, quoting the
    // group.
    let b = GroupData::new("inf", rotation_records()[..3].to_vec());
    let mut input = ReportInput::new("NaN", vec![a, b]);
    input.options = options(Method::Paper);
    input.compare = vec![Method::Msa];
    let html = render_report(&input).unwrap();
    assert_eq!(find_non_finite_text(&html), None);
    let text = shown(&html);
    for wanted in [
        "Group NaN",
        "Group inf",
        "magfix report — NaN",
        "group 'inf'",
        "(column -inf)",
    ] {
        assert!(text.contains(wanted), "{wanted}");
    }
    for s in html.split("<svg").skip(1) {
        let svg = format!("<svg{}", &s[..s.find("</svg>").unwrap() + 6]);
        roxmltree::Document::parse(&svg).unwrap();
    }
}
