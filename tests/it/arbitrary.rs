//! Property test over arbitrary records (issue 10): whatever a service
//! passes to `correct_group` — readings of ±1e300, zeros, subnormals, NaN
//! and infinities, sparse station ids up to `u32::MAX` — every method
//! returns `Ok` or a typed error naming one of the records' rows, never
//! panics, and an `Ok` holds only finite numbers, in every row and in the
//! summary.

use magfix::core::{Reference, Sample, SurveyRecord, TrueAttitude, Vector3, forward};
use magfix::{CorrectOptions, GroupOutcome, Method, PipelineError, correct_group};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// Values that break naive arithmetic.
const SPECIAL: [f64; 16] = [
    0.0,
    -0.0,
    1e300,
    -1e300,
    1e155,
    -1e155,
    1e-155,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    10.000001,
    1.000001e6,
    f64::MAX,
];

/// One record: a plausible reading (forward model at a random attitude and
/// G scale), then up to two of its six components replaced by a special
/// value or an arbitrary one.
fn record() -> impl Strategy<Value = (Sample, Vec<(usize, f64)>)> {
    let att = (0.0f64..180.0, 0.0f64..360.0, 0.0f64..360.0, prop::bool::ANY);
    let value = prop_oneof![
        3 => prop::sample::select(SPECIAL.to_vec()),
        1 => any::<f64>(),
        1 => -1e6f64..1e6,
    ];
    let muts = prop::collection::vec((0usize..6, value), 0..=2);
    (att, muts).prop_map(|((inc, azi, gtf, mps2), muts)| {
        let r = Reference::new(50_000.0, 65.0).unwrap();
        let one_g = if mps2 { 9.80665 } else { 1.0 };
        let s = forward(
            &TrueAttitude {
                inc_deg: inc,
                azi_deg: azi,
                gtf_deg: gtf,
            },
            &r,
            one_g,
        );
        (s, muts)
    })
}

/// Station ids: none, dense, or sparse up to `u32::MAX`.
fn station(kind: u8, i: usize, sparse: u32) -> Option<u32> {
    match kind % 3 {
        0 => None,
        1 => Some((i / 3) as u32),
        _ => Some(if i % 2 == 0 {
            u32::MAX - (i as u32 / 2)
        } else {
            sparse
        }),
    }
}

/// Every non-finite `f64` shows in `Debug` as `NaN`, `inf` or `-inf`.
fn non_finite_in(debug: &str) -> bool {
    debug
        .split(|c: char| !c.is_ascii_alphanumeric())
        .any(|t| t == "NaN" || t == "inf")
}

fn check(records: &[SurveyRecord], opts: &CorrectOptions) -> Result<(), TestCaseError> {
    match correct_group("g", records, opts) {
        Ok(GroupOutcome { rows, summary, .. }) => {
            prop_assert_eq!(rows.len(), records.len());
            for (i, r) in rows.iter().enumerate() {
                let d = format!("{r:?}");
                prop_assert!(!non_finite_in(&d), "row {}: {}", i, d);
            }
            let d = format!("{summary:?}");
            prop_assert!(!non_finite_in(&d), "summary: {}", d);
            // serde_json writes a non-finite number as null: the text
            // checked above is the one that matters, but the JSON must
            // serialize.
            prop_assert!(serde_json::to_string(&summary).is_ok());
        }
        Err(e) => {
            let _: &PipelineError = &e;
            if let Some(row) = e.row() {
                prop_assert!(records.iter().any(|r| r.row == row), "{}", e);
            }
            prop_assert!(!e.to_string().is_empty());
        }
    }
    Ok(())
}

#[test]
fn arbitrary_records_give_ok_or_a_typed_error_and_only_finite_numbers() {
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 48,
            max_shrink_iters: 64,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]),
    );
    let strategy = (
        prop::collection::vec(record(), 0..40),
        any::<u8>(),   // station id kind
        any::<u32>(),  // a sparse id
        any::<bool>(), // reference given
        0usize..1000,  // first row
    );
    runner
        .run(&strategy, |(recs, kind, sparse, with_ref, row0)| {
            let records: Vec<SurveyRecord> = recs
                .iter()
                .enumerate()
                .map(|(i, (s, muts))| {
                    let mut s = *s;
                    for &(k, v) in muts {
                        if k < 3 {
                            s.g[k] = v;
                        } else {
                            s.b[k - 3] = v;
                        }
                    }
                    SurveyRecord {
                        row: row0 + i,
                        station: station(kind, i, sparse),
                        md: Some(i as f64),
                        sample: s,
                    }
                })
                .collect();
            let reference = with_ref.then(|| {
                Reference::new(50_000.0, 65.0)
                    .and_then(|r| r.with_declination(-4.0))
                    .unwrap()
            });
            for method in [
                Method::Auto,
                Method::Paper,
                Method::Msa,
                Method::ShortCollar,
                Method::None,
            ] {
                let opts = CorrectOptions {
                    method,
                    reference,
                    ..CorrectOptions::default()
                };
                check(&records, &opts)?;
            }
            Ok(())
        })
        .unwrap();
}

/// The same over records without any special value: plausible readings at
/// random attitudes, so that the methods run to the end (the test above
/// mostly meets the bounds).
#[test]
fn plausible_records_give_only_finite_numbers() {
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 24,
            max_shrink_iters: 32,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[9u8; 32]),
    );
    let strategy = (
        prop::collection::vec(record(), 1..60),
        any::<u8>(),
        any::<u32>(),
    );
    runner
        .run(&strategy, |(recs, kind, sparse)| {
            let records: Vec<SurveyRecord> = recs
                .iter()
                .enumerate()
                .map(|(i, (s, _))| SurveyRecord {
                    row: i,
                    station: station(kind, i, sparse),
                    md: None,
                    sample: Sample::new(s.g, s.b + Vector3::new(150.0, -80.0, 600.0)),
                })
                .collect();
            let reference = Some(Reference::new(50_000.0, 65.0).unwrap());
            for method in [
                Method::Auto,
                Method::Paper,
                Method::Msa,
                Method::ShortCollar,
                Method::None,
            ] {
                let opts = CorrectOptions {
                    method,
                    reference,
                    ..CorrectOptions::default()
                };
                check(&records, &opts)?;
            }
            Ok(())
        })
        .unwrap();
}
