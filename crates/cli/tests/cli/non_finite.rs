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
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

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

/// The summary JSON's guard (`to_json_checked`, as `correct --summary`,
/// `qc --format json` and the Python binding write it) checked every float
/// but not the numbers a warning's sentence (or an estimability's text)
/// prints: `Warning::PoorlyConditioned { sigma_deg: NaN, .. }` was written
/// as the string "… NaN° …". It is refused now, naming where; a group
/// named `NaN` in a warning is still the user's text.
#[test]
fn a_warning_printing_a_non_finite_number_is_refused_in_the_summary() {
    use magfix::Warning;
    use magfix_cli::output::to_json_checked;
    let records = rotation_records();
    let mut summary = magfix::correct_group("A", &records, &options(Method::None))
        .unwrap()
        .summary;
    let good = to_json_checked(&[&summary]).unwrap();
    summary.warnings.push(Warning::SharedInterferenceRejected {
        chi2: 30.0,
        dof: 4,
        p_value: 1e-5,
        groups: vec!["NaN".into(), "-inf".into()],
    });
    let named = String::from_utf8(to_json_checked(&[&summary]).unwrap()).unwrap();
    assert!(named.contains("NaN, -inf disagree"), "{named}");
    assert!(named.len() > good.len());
    for (x, token) in [(f64::NAN, "NaN"), (f64::INFINITY, "inf")] {
        let mut s = summary.clone();
        s.warnings.push(Warning::PoorlyConditioned {
            sigma_deg: x,
            noise_deg: 0.1,
            conditioning: 12.0,
        });
        let e = to_json_checked(&[&s]).unwrap_err();
        let cause = std::error::Error::source(&e).map(ToString::to_string);
        let at = s.warnings.len() - 1;
        assert_eq!(
            (e.to_string(), cause),
            (
                "cannot encode JSON".to_string(),
                Some(format!(
                    "[0].warnings[{at}]: a warning would print '{token}', not a finite number"
                ))
            ),
        );
        // serde_json itself, for a library caller, refuses it too.
        assert!(serde_json::to_string(&s).is_err());
    }
}

/// Found auditing the writers: `magfix report` on a reading outside the
/// physical range said the cause twice ("… of a survey reading: bz = …:
/// |B| = … of a survey reading"), the pipeline error's text and its
/// source both printed, and named the data row ("group '', data row 1")
/// where `correct` names the line and column. It says what `correct` says
/// now, once; nothing is written.
#[test]
fn a_report_refusing_a_reading_says_why_once() {
    let dir = crate::util::tempdir();
    let inp = crate::util::write(
        dir.path(),
        "big.csv",
        b"gx,gy,gz,bx,by,bz\n0,-0.5,0.8660254,20000,0,40000\n0,-0.5,0.8660254,2e299,0,40000\n",
    );
    let out = dir.path().join("r.html");
    let o = crate::util::run(
        &["report", crate::util::s(&inp), "-o", crate::util::s(&out)],
        None,
    );
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert_eq!(
        o.stderr.matches("outside the physical range").count(),
        1,
        "{}",
        o.stderr
    );
    let said =
        "big.csv: line 3, column 'bx' (field 4) (group ''): bx = 2e299: |B| = 2e299 nT is outside";
    assert!(o.stderr.contains(said), "{}", o.stderr);
    assert!(!out.exists());
    let c = crate::util::run(
        &[
            "correct",
            crate::util::s(&inp),
            "-o",
            crate::util::s(&dir.path().join("o.csv")),
        ],
        None,
    );
    assert_eq!(c.stderr, o.stderr, "report and correct say the same");
}

/// The writers' inputs at the edges of what the library accepts: |G| from
/// 1e-6 to 10 g and |B| from 1e-3 to 1e6 nT (scaled readings), a reference
/// field anywhere in [1000, 100000] nT and dip in [-90, 90]° (whatever the
/// readings' own field), one row, duplicated rows (repeated exactly or
/// with a scatter of 1e-6 to 1e3 nT), md from 1e-300 to 1e300 or none,
/// with or without stations. Every method
/// either refuses with a typed error or gives rows and a summary the CSV
/// writer, the data frames and the summary JSON accept (no non-finite
/// value), and the report renders (or refuses the group) with no non-finite
/// number shown. A panic fails the test.
#[test]
fn extreme_but_accepted_inputs_reach_every_writer_finite() {
    use magfix::core::Vector3;
    use magfix_cli::output::{AddedColumns, push_row, to_json_checked};
    let methods = [
        Method::Auto,
        Method::Paper,
        Method::Msa,
        Method::ShortCollar,
        Method::None,
    ];
    let (corrected, rendered) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    // Deterministic: the same 40 cases in every run.
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        ProptestConfig {
            cases: 40,
            failure_persistence: None,
            ..ProptestConfig::default()
        },
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    let strategy = (
        (1usize..24, 1usize..4, 0.0f64..180.0, 0.0f64..360.0),
        (-5.9f64..0.99, -7.6f64..0.8, -2e4f64..2e4, 3.0f64..5.0),
        (
            -90.0f64..90.0,
            0usize..5,
            proptest::option::of(-300.0f64..300.0),
            any::<bool>(),
            proptest::option::of(-6.0f64..3.0),
        ),
    );
    runner
        .run(
            &strategy,
            |(
                (n, dup, inc, azi),
                (g_exp, b_exp, hard, f_exp),
                (dip, m, md_exp, stations, noise),
            )| {
                let reference = Reference::new(10f64.powf(f_exp), dip).unwrap();
                let earth = Reference::new(5e4, dip).unwrap();
                let mut records = Vec::new();
                for k in 0..n {
                    let mut s = forward(
                        &TrueAttitude {
                            inc_deg: inc,
                            azi_deg: azi,
                            gtf_deg: 360.0 * k as f64 / n as f64,
                        },
                        &earth,
                        1.0,
                    );
                    s.g *= 10f64.powf(g_exp);
                    s.b = (s.b + Vector3::new(hard, -hard / 2.0, hard / 3.0)) * 10f64.powf(b_exp);
                    for d in 0..dup {
                        // Repeated exactly, or with a deterministic scatter of
                        // 1e-6 to 1e3 nT (and 1e-4 of G).
                        let mut sample = s;
                        if let Some(e) = noise {
                            let w = |j: usize| {
                                ((k * 7919 + d * 104_729 + j * 15_485_863) % 2001) as f64 / 1000.0
                                    - 1.0
                            };
                            sample.b += Vector3::new(w(1), w(2), w(3)) * 10f64.powf(e + b_exp);
                            sample.g += Vector3::new(w(4), w(5), w(6)) * 1e-4 * 10f64.powf(g_exp);
                        }
                        records.push(SurveyRecord {
                            row: records.len(),
                            station: stations.then_some(k as u32),
                            md: md_exp.map(|e| 10f64.powf(e) * (k + 1) as f64),
                            sample,
                        });
                    }
                }
                let opts = CorrectOptions {
                    method: methods[m],
                    reference: Some(reference),
                    g_unit: Some(magfix::core::GUnit::G),
                    b_unit: Some(magfix::core::BUnit::Nt),
                    ..Default::default()
                };
                let what = format!("{:?} on {} rows", methods[m], records.len());
                if let Ok(out) = magfix::correct_group("g", &records, &opts) {
                    corrected.set(corrected.get() + 1);
                    let mut cols = AddedColumns::with_capacity(out.rows.len());
                    let mut line = Vec::new();
                    for r in &out.rows {
                        prop_assert!(cols.push(r).is_ok(), "{what}: {r:?}");
                        prop_assert!(push_row(&mut line, b"x", r, b',').is_ok(), "{what}");
                    }
                    let json = to_json_checked(&[&out.summary]);
                    prop_assert!(json.is_ok(), "{what}: {:?}", json.err());
                }
                let mut input = ReportInput::new("x.csv", vec![GroupData::new("g", records)]);
                input.options = opts;
                input.compare.clear();
                match render_report(&input) {
                    Ok(html) => {
                        rendered.set(rendered.get() + 1);
                        prop_assert_eq!(find_non_finite_text(&html), None, "{}", what)
                    }
                    Err(magfix_cli::report::ReportError::Pipeline(_)) => {}
                    Err(e) => prop_assert!(false, "{what}: {e}"),
                }
                Ok(())
            },
        )
        .unwrap();
    // Not a test of refusals only: most cases reach the writers.
    assert!(
        corrected.get() >= 20 && rendered.get() >= 30,
        "{} corrected, {} rendered of 40",
        corrected.get(),
        rendered.get()
    );
}

/// Found by the property test above: noise-free samples (repeating exactly)
/// of a rotation test made `auto`'s poor-conditioning warning divide by a
/// per-sample noise of 0: "… (1.0527°, 1σ) is inf % of the per-sample
/// azimuth noise (0.0000°)", written into the `--summary` JSON and printed.
/// The sentence says what is so instead; nothing prints inf.
#[test]
fn noise_free_samples_give_no_infinite_percentage() {
    let dir = crate::util::tempdir();
    let sim = dir.path().join("nf.csv");
    crate::util::run_ok(
        &[
            "simulate",
            "rotation",
            "--noise-nt",
            "0",
            "--noise-g",
            "0",
            "--spike-fraction",
            "0",
            "--bursts",
            "0",
            "--azimuths-deg",
            "30",
            "-o",
            crate::util::s(&sim),
        ],
        None,
    );
    let (out, summary) = (dir.path().join("o.csv"), dir.path().join("s.json"));
    let o = crate::util::run_ok(
        &[
            "correct",
            crate::util::s(&sim),
            "--field-nt",
            "50000",
            "--dip-deg",
            "65",
            "-o",
            crate::util::s(&out),
            "--summary",
            crate::util::s(&summary),
        ],
        None,
    );
    let json = std::fs::read_to_string(&summary).unwrap();
    let said = "is not small against the per-sample azimuth noise, which is 0.0000° (the samples repeat exactly)";
    assert!(json.contains(said) && o.stderr.contains(said), "{json}");
    for text in [&json, &o.stderr, &std::fs::read_to_string(&out).unwrap()] {
        assert_eq!(find_non_finite_text(text), None);
    }
}

/// `magfix survey`'s writers (the CSV, the columns the Python binding
/// hands on, the summary JSON) on station lists at the edges of what is
/// accepted: md steps from 1e-300 to 1e12, inclinations 0–180° (vertical,
/// horizontal, up hole), any azimuth, one station, with and without the
/// error model and a vertical section. Each run is refused with an error
/// or gives only finite numbers; nothing panics.
#[test]
fn extreme_station_lists_reach_the_survey_writers_finite() {
    use magfix_cli::output::to_json_checked;
    use magfix_cli::survey::{ColumnValues, SurveyOptions, TextSource, ToolCodeArg, survey};
    let (ok, runs) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        ProptestConfig {
            cases: 60,
            failure_persistence: None,
            ..ProptestConfig::default()
        },
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    let station = (
        -300.0f64..12.0,
        proptest::sample::select(vec![0.0, 90.0, 180.0, 1e-9, 179.999_999, 45.0]),
        0.0f64..180.0,
        0.0f64..360.0,
        any::<bool>(),
    );
    let strategy = (
        proptest::collection::vec(station, 1..12),
        any::<bool>(),
        proptest::option::of(0.0f64..360.0),
    );
    runner
        .run(&strategy, |(stations, model, vs)| {
            let mut text = String::from("md,inc,azi\n");
            let mut md = 0.0f64;
            for (step_exp, pick, inc, azi, exact) in &stations {
                let inc = if *exact { *pick } else { *inc };
                text.push_str(&format!("{md:e},{inc},{azi}\n"));
                // A step too small to change md would repeat it (refused).
                md += 10f64.powf(*step_exp).max(md * 1e-12);
            }
            let o = SurveyOptions {
                tool_code: model.then(|| ToolCodeArg::Code("MWD+SRGM+AX".into())),
                reference: Some(
                    Reference::new(50_000.0, 70.0)
                        .unwrap()
                        .with_declination(3.0)
                        .unwrap(),
                ),
                vs_azimuth_deg: vs,
                ..SurveyOptions::default()
            };
            let input = TextSource::Text {
                name: "s.csv".into(),
                text: text.clone(),
            };
            runs.set(runs.get() + 1);
            if let Ok(out) = survey(&o, &input) {
                ok.set(ok.get() + 1);
                let csv = String::from_utf8(out.csv).unwrap();
                prop_assert_eq!(find_non_finite_text(&csv), None, "{}", text);
                for (name, v) in &out.columns {
                    if let ColumnValues::Numbers(v) = v {
                        prop_assert!(v.iter().all(|x| x.is_finite()), "{name}: {text}");
                    }
                }
                prop_assert!(to_json_checked(&out.summaries).is_ok(), "{}", text);
            }
            Ok(())
        })
        .unwrap();
    assert!(
        ok.get() >= runs.get() / 2,
        "{} of {} ran",
        ok.get(),
        runs.get()
    );
}
