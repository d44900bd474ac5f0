//! Station reduction: grouping, circular means across north, screened-out
//! readings, errors.

use magfix_survey::{Reading, StationField, SurveyError, reduce_stations};

fn r(st: &str, md: f64, inc: f64, azi: Option<f64>, excluded: bool) -> Reading<String> {
    Reading {
        station: st.to_string(),
        md,
        inc_deg: inc,
        azi_deg: azi,
        excluded,
    }
}

#[test]
fn repeated_readings_become_one_station_with_their_scatter() {
    // Azimuths symmetric about north: mean 0 (a linear mean would say 180).
    let readings = vec![
        r("B", 530.0, 44.0, Some(20.0), false),
        r("A", 500.0, 40.0, Some(355.0), false),
        r("A", 500.0, 42.0, Some(5.0), false),
        r("A", 500.0, 41.0, Some(0.0), false),
        r("A", 500.0, 10.0, Some(120.0), true),
        r("B", 530.2, 46.0, Some(22.0), false),
    ];
    let out = reduce_stations(&readings).unwrap();
    assert_eq!(out.stations.len(), 2);
    let a = &out.stations[0];
    assert_eq!(
        (a.station.as_str(), a.count, a.excluded, a.first_reading),
        ("A", 3, 1, 1)
    );
    assert!((a.inc_deg - 41.0).abs() < 1e-12);
    assert!((a.inc_std_deg - 1.0).abs() < 1e-12);
    let azi = a.azi_deg.unwrap();
    assert!(azi.min(360.0 - azi) < 1e-9, "{azi}");
    // R = (1 + 2 cos 5°)/3, circular σ = √(−2 ln R).
    let rr: f64 = (1.0 + 2.0 * 5f64.to_radians().cos()) / 3.0;
    assert!((a.azi_std_deg.unwrap() - (-2.0 * rr.ln()).sqrt().to_degrees()).abs() < 1e-9);
    let b = &out.stations[1];
    assert_eq!((b.station.as_str(), b.count, b.first_reading), ("B", 2, 0));
    assert!((b.md - 530.1).abs() < 1e-9 && (b.md_spread - 0.2).abs() < 1e-9);
    assert!((b.azi_deg.unwrap() - 21.0).abs() < 1e-9);
}

#[test]
fn vertical_and_fully_screened_stations_are_kept_not_invented() {
    let readings = vec![
        r("top", 0.0, 0.0, None, false),
        r("top", 0.0, 0.0, None, false),
        r("spike", 50.0, 3.0, Some(1.0), true),
    ];
    let out = reduce_stations(&readings).unwrap();
    assert_eq!(out.stations.len(), 1);
    assert_eq!(out.stations[0].azi_deg, None);
    assert_eq!(out.stations[0].azi_std_deg, None);
    assert_eq!(out.stations[0].station().azi_deg, 0.0);
    assert_eq!(out.unusable.len(), 1);
    assert_eq!(
        (
            out.unusable[0].station.as_str(),
            out.unusable[0].readings,
            out.unusable[0].first_reading
        ),
        ("spike", 1, 2)
    );
}

#[test]
fn bad_readings_name_their_index() {
    let e = reduce_stations(&[
        r("a", 1.0, 1.0, Some(1.0), false),
        r("a", f64::NAN, 1.0, None, false),
    ])
    .unwrap_err();
    assert_eq!(
        e,
        SurveyError::NotFinite {
            index: 1,
            field: StationField::Md
        }
    );
    let e = reduce_stations(&[r("a", 1.0, 181.0, Some(1.0), false)]).unwrap_err();
    assert_eq!(
        e,
        SurveyError::InclinationOutOfRange {
            index: 0,
            inc_deg: 181.0
        }
    );
    let e = reduce_stations(&[r("a", 1.0, 1.0, Some(f64::INFINITY), false)]).unwrap_err();
    assert_eq!(
        e,
        SurveyError::NotFinite {
            index: 0,
            field: StationField::Azimuth
        }
    );
    // A screened-out reading is not judged.
    assert!(reduce_stations(&[r("a", f64::NAN, 999.0, None, true)]).is_ok());
}
