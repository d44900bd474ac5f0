//! The library as a service embeds it: options and references are checked,
//! states are types, every reading is bounded, errors name the row and the
//! column and no command-line flag (issue 10).

use magfix::Estimability;
use magfix::core::{Column, CoreError, Reference, Sample, SurveyRecord, Vector3};
use magfix::simulate::{Disturbance, WellSpec, simulate_well};
use magfix::{
    CorrectOptions, Method, MsaTerm, OptionsError, PipelineError, ReferenceSource, Stage,
    Tolerance, Warning, correct_group,
};

fn well_records(spec: &WellSpec, seed: u64, row0: usize) -> Vec<SurveyRecord> {
    let sim = simulate_well(spec, seed).unwrap();
    sim.rows
        .iter()
        .enumerate()
        .map(|(i, r)| SurveyRecord {
            row: row0 + i,
            station: Some(r.station as u32),
            md: r.md,
            sample: r.reading,
        })
        .collect()
}

fn opts(method: Method, reference: Option<Reference>) -> CorrectOptions {
    CorrectOptions {
        method,
        reference,
        ..CorrectOptions::default()
    }
}

/// `with_declination(NaN)` gave `azi_true_deg = Some(NaN)`; a reference
/// with a negative field could be deserialized or built by a literal.
#[test]
fn a_reference_cannot_hold_invalid_values() {
    let r = Reference::new(50_000.0, 65.0).unwrap();
    for bad in [f64::NAN, f64::INFINITY, 1e20, 180.5, -181.0] {
        assert!(r.with_declination(bad).is_err(), "declination {bad}");
        assert!(r.with_grid_convergence(bad).is_err(), "convergence {bad}");
    }
    assert!(r.with_declination(-180.0).is_ok() && r.with_declination(180.0).is_ok());
    for text in [
        r#"{"total_nt": -1.0, "dip_deg": 65.0, "declination_deg": null, "grid_convergence_deg": null}"#,
        r#"{"total_nt": 50000.0, "dip_deg": 95.0, "declination_deg": null, "grid_convergence_deg": null}"#,
        r#"{"total_nt": 50000.0, "dip_deg": 65.0, "declination_deg": 1e20, "grid_convergence_deg": null}"#,
        r#"{"total_nt": 50000.0, "dip_deg": 65.0, "declination_deg": 4.0, "grid_convergence_deg": 400.0}"#,
    ] {
        assert!(serde_json::from_str::<Reference>(text).is_err(), "{text}");
    }
    // The serialized form is the one the summary always had, and reads back.
    let r = r.with_declination(-4.5).unwrap();
    let json = serde_json::to_string(&r).unwrap();
    assert_eq!(
        json,
        r#"{"total_nt":50000.0,"dip_deg":65.0,"declination_deg":-4.5,"grid_convergence_deg":null}"#
    );
    assert_eq!(serde_json::from_str::<Reference>(&json).unwrap(), r);
}

/// `correct_group` ran with tolerances, thresholds and eps the command line
/// refuses (a service calling the library got a result).
#[test]
fn correct_group_validates_its_options() {
    let spec = WellSpec {
        stations: 20,
        ..WellSpec::default()
    };
    let recs = well_records(&spec, 3, 0);
    let base = opts(Method::None, Some(spec.reference));
    let mut cases: Vec<(CorrectOptions, OptionsError)> = Vec::new();
    for (which, v) in [
        (Tolerance::G, -2.5),
        (Tolerance::B, f64::NAN),
        (Tolerance::Dip, 0.0),
        (Tolerance::B, f64::INFINITY),
    ] {
        let mut o = base.clone();
        match which {
            Tolerance::G => o.tolerances.g_mg = v,
            Tolerance::B => o.tolerances.b_nt = v,
            Tolerance::Dip => o.tolerances.dip_deg = v,
        }
        cases.push((o, OptionsError::Tolerance { which, value: v }));
    }
    for v in [91.0, 90.0, -0.1] {
        cases.push((
            CorrectOptions {
                min_inc_deg: v,
                ..base.clone()
            },
            OptionsError::MinInclination { value: v },
        ));
    }
    cases.push((
        CorrectOptions {
            min_samples: Some(0),
            ..base.clone()
        },
        OptionsError::MinSamples,
    ));
    for (o, want) in cases {
        match correct_group("g", &recs, &o) {
            // NaN != NaN: compare the variant and the message.
            Err(PipelineError::InvalidOptions(e)) => {
                assert_eq!(e.to_string(), want.to_string());
                assert!(!e.to_string().contains("--"), "names a flag: {e}");
            }
            other => panic!("{want}: expected a refusal, got {other:?}"),
        }
    }
    let o = CorrectOptions {
        eps: magfix::EpsChoice::Fixed(-5.0),
        ..base.clone()
    };
    assert!(matches!(
        correct_group("g", &recs, &o),
        Err(PipelineError::InvalidOptions(OptionsError::Eps(_)))
    ));
    // A reference no Earth field can be (positive, so `Reference` holds it).
    for f in [1e23, 1e-320, 999.0] {
        let o = CorrectOptions {
            reference: Some(Reference::new(f, 65.0).unwrap()),
            ..base.clone()
        };
        assert_eq!(
            correct_group("g", &recs, &o).unwrap_err(),
            PipelineError::InvalidOptions(OptionsError::ReferenceField { value: f })
        );
    }
    assert!(correct_group("g", &recs, &base).is_ok());
}

/// States were strings: `estimable` ("no: …", decided on with
/// `starts_with("no")`), `termination`, `reference_source`, `warnings`,
/// "station starting at data row N (line N+2)" and `[f64; 4]` short-collar
/// rows with the index in the group as a float.
#[test]
fn summary_states_are_types() {
    // A well whose station 10 sees casing: MSA excludes it.
    let spec = WellSpec {
        stations: 20,
        disturbance: Some(Disturbance {
            start: 10,
            count: 1,
            ned_nt: [3000.0, 0.0, 3000.0],
        }),
        ..WellSpec::default()
    };
    // Rows numbered from 100, as in a file whose earlier rows are another group.
    let recs = well_records(&spec, 3, 100);
    let out = correct_group("run1", &recs, &opts(Method::Msa, Some(spec.reference))).unwrap();
    let s = &out.summary;
    assert_eq!(s.reference_source, ReferenceSource::External);
    let msa = s.msa.as_ref().unwrap();
    assert!(msa.termination.is_converged(), "{}", msa.termination);
    let names: Vec<MsaTerm> = msa.estimates.iter().map(|e| e.name).collect();
    assert_eq!(names, [MsaTerm::Bx, MsaTerm::By, MsaTerm::Bz]);
    assert!(
        msa.estimates
            .iter()
            .all(|e| e.estimable == Estimability::Yes)
    );
    assert_eq!(msa.excluded_stations.len(), 1);
    let x = &msa.excluded_stations[0];
    assert_eq!((x.station, x.first_data_row), (Some(10), 110));
    // The exclusion, then (20 stations from 2° to 30°: too little attitude
    // variation to tell a reference error from bz) the reference
    // correction's ΔF stated prior-dominated, as a typed warning.
    assert_eq!(s.warnings[0], Warning::StationsExcluded { n: 1 });
    assert!(
        s.warnings[1..].iter().all(|w| matches!(
            w,
            Warning::ReferenceTerm {
                estimable: Estimability::PoorlyConditioned { .. },
                ..
            }
        )),
        "{:?}",
        s.warnings
    );
    // The JSON keeps the strings.
    let v = serde_json::to_value(s).unwrap();
    assert_eq!(v["reference_source"], "external");
    assert_eq!(v["msa"]["estimates"][2]["name"], "bz");
    assert_eq!(v["msa"]["estimates"][2]["estimable"], "yes");
    assert_eq!(
        v["msa"]["termination"],
        msa.termination.to_string().as_str()
    );
    assert!(
        v["msa"]["termination"]
            .as_str()
            .unwrap()
            .starts_with("converged: ")
    );
    assert_eq!(
        v["warnings"][0],
        "1 station(s) excluded from the MSA solve as outliers (B-total/dip residuals)"
    );
    assert_eq!(v["msa"]["excluded_stations"][0]["station"], 10);

    // Short-collar: each corrected row carries its data row.
    let out = correct_group(
        "run1",
        &recs,
        &opts(Method::ShortCollar, Some(spec.reference)),
    )
    .unwrap();
    let sc = out.summary.short_collar.unwrap();
    assert_eq!(sc.per_row.len(), sc.n_corrected);
    let rows: Vec<usize> = sc.per_row.iter().map(|r| r.row).collect();
    let want: Vec<usize> = recs
        .iter()
        .zip(&out.rows)
        .filter(|(_, o)| !o.qc.notes.short_collar_forbidden)
        .map(|(r, _)| r.row)
        .collect();
    assert_eq!(rows, want);
    assert_eq!(rows[0], 100);
}

/// The auto method's choice of MSA model is taken on `Estimability`, not on
/// a message: with terms structurally not estimable (all stations at one
/// inclination and toolface), it falls back to biases and says why.
#[test]
fn auto_falls_back_on_the_estimability_value() {
    let r = Reference::new(50_000.0, 65.0).unwrap();
    use magfix::core::{TrueAttitude, forward};
    // Azimuths vary, inclination and toolface do not: the scale and
    // cross-coupling terms are not all determined.
    let recs: Vec<SurveyRecord> = (0..30)
        .map(|i| SurveyRecord {
            row: i,
            station: Some(i as u32),
            md: None,
            sample: forward(
                &TrueAttitude {
                    inc_deg: 45.0,
                    azi_deg: 12.0 * i as f64,
                    gtf_deg: 30.0,
                },
                &r,
                1.0,
            ),
        })
        .collect();
    let out = correct_group("w", &recs, &opts(Method::Auto, Some(r))).unwrap();
    let sel = out
        .summary
        .msa
        .as_ref()
        .unwrap()
        .model_selection
        .clone()
        .unwrap();
    assert_eq!(sel.chosen, "biases", "{}", out.summary.method_detail);
    // The richer candidates were rejected for a term not estimable.
    assert!(
        sel.candidates[1..]
            .iter()
            .all(|c| c.rejected.as_ref().is_some_and(|r| matches!(
                r,
                magfix::Rejection::NotEstimable { .. }
            ) && r
                .to_string()
                .contains("not estimable"))),
        "{sel:?}"
    );
    // The fallback was needed: the richest model has a term that is No.
    let rich = CorrectOptions {
        msa_terms: magfix::MsaTermsChoice::BiasesScalesCross,
        ..opts(Method::Msa, Some(r))
    };
    let msa = correct_group("w", &recs, &rich)
        .unwrap()
        .summary
        .msa
        .unwrap();
    assert!(
        msa.estimates
            .iter()
            .any(|e| matches!(e.estimable, Estimability::No { .. }))
    );
    // A well at varied attitudes determines every term: the richest model.
    let spec = WellSpec {
        stations: 40,
        ..WellSpec::default()
    };
    let recs = well_records(&spec, 3, 0);
    let out = correct_group("w", &recs, &opts(Method::Auto, Some(spec.reference))).unwrap();
    let msa = out.summary.msa.unwrap();
    assert_eq!(
        msa.model_selection.as_ref().unwrap().chosen,
        "biases, scale factors and x–y cross-coupling",
        "{}",
        out.summary.method_detail
    );
    assert_eq!(msa.estimates.len(), 7);
    // Every term determined but sz, which the reference correction carries
    // (a common scale of the axes is a total-field error to the data).
    for e in &msa.estimates {
        assert_eq!(
            matches!(e.estimable, Estimability::No { .. }),
            e.name == MsaTerm::Sz,
            "{e:?}"
        );
    }
}

/// A record whose G is exactly zero reached the joint fit and came back as
/// a group refusal without a row.
#[test]
fn zero_gravity_is_a_bad_record_with_its_row() {
    let spec = magfix::simulate::RotationSpec::default();
    let sim = magfix::simulate::simulate_rotation(&spec, 5).unwrap();
    let (mut recs, _) = crate::util::group(&sim, 0);
    let row = recs[37].row;
    recs[37].sample.g = Vector3::zeros();
    for method in [
        Method::Auto,
        Method::Paper,
        Method::Msa,
        Method::ShortCollar,
        Method::None,
    ] {
        match correct_group("bench", &recs, &opts(method, Some(spec.reference))) {
            Err(PipelineError::BadRecord {
                row: r,
                source: CoreError::ZeroGravity,
                ..
            }) => assert_eq!(r, row),
            other => panic!("{method}: {other:?}"),
        }
    }
}

/// Huge but finite readings gave `g_total = inf`, `dip_deg = NaN` in a
/// successful output, or an error naming no row.
#[test]
fn readings_beyond_the_physical_bounds_name_row_and_column() {
    let spec = WellSpec {
        stations: 20,
        ..WellSpec::default()
    };
    let base = well_records(&spec, 3, 0);
    let cases: [(Column, f64); 6] = [
        (Column::Gz, 1e308),
        (Column::Gx, 1e200),
        (Column::Bx, 1e160),
        (Column::By, -2e6),
        (Column::Gy, 10.5),
        (Column::Bz, f64::NAN),
    ];
    for (col, v) in cases {
        let mut recs = base.clone();
        let i = 7;
        let s = &mut recs[i].sample;
        match col.index() {
            k @ 0..3 => s.g[k] = v,
            k => s.b[k - 3] = v,
        }
        for method in [Method::Auto, Method::Msa, Method::ShortCollar, Method::None] {
            let e = correct_group("w", &recs, &opts(method, Some(spec.reference))).unwrap_err();
            assert_eq!(
                (e.row(), e.column()),
                (Some(i), Some(col)),
                "{method} {col}={v}: {e}"
            );
            assert!(matches!(e, PipelineError::BadRecord { .. }), "{e:?}");
        }
    }
    // Readings at the bounds are accepted: 10 g, 10⁶ nT.
    let mut recs = base.clone();
    recs[3].sample = Sample::new(Vector3::new(0.0, 0.0, 10.0), Vector3::new(1e6, 0.0, 0.0));
    let out = correct_group("w", &recs, &opts(Method::None, Some(spec.reference))).unwrap();
    assert_eq!(out.rows[3].g_total, 10.0);
    assert!(
        out.rows
            .iter()
            .all(|r| r.dip_deg.is_finite() && r.b_total.is_finite())
    );
}

/// Library errors named command-line flags ("give --g-unit g|mps2", "give a
/// reference: --field-nt F …"); the fit's error was flattened to a string.
#[test]
fn errors_name_no_flags_and_keep_the_fit_error() {
    let spec = WellSpec {
        stations: 20,
        ..WellSpec::default()
    };
    let mut recs = well_records(&spec, 3, 0);
    let e = correct_group("w", &recs, &opts(Method::Msa, None)).unwrap_err();
    assert!(e.needs_reference() && !e.to_string().contains("--"), "{e}");
    // |G| = 4 in every record: neither g nor m/s².
    for r in &mut recs {
        r.sample.g *= 4.0;
    }
    let e = correct_group("w", &recs, &opts(Method::None, None)).unwrap_err();
    assert!(matches!(e, PipelineError::UnknownGUnit { .. }));
    assert!(!e.to_string().contains("--"), "{e}");
    // Too few stations for MSA: the fit's typed error is the source.
    let recs = well_records(
        &WellSpec {
            stations: 4,
            ..spec.clone()
        },
        3,
        0,
    );
    let e = correct_group("w", &recs, &opts(Method::Msa, Some(spec.reference))).unwrap_err();
    match &e {
        PipelineError::Fit {
            stage: Stage::Msa,
            source,
            ..
        } => {
            let src = std::error::Error::source(&e).expect("a source");
            assert_eq!(src.to_string(), source.to_string());
            assert!(
                matches!(source, magfix::FitError::TooFew { .. }),
                "{source:?}"
            );
        }
        other => panic!("{other:?}"),
    }
}
