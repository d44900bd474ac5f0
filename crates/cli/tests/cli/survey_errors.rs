//! `magfix_cli::survey`'s typed errors: the place of each problem as data
//! (`SurveyRunError::input_location`), the message equal to what the
//! binary prints for the same file, usage errors before any file is read.

use crate::util::{run, s, tempdir, write};
use magfix::core::Reference;
use magfix_cli::survey::{
    InputLocation, ModelError, Place, ReadError, StationColumn, Survey, SurveyFile, SurveyOptions,
    SurveyRunError, TextSource, ToolCodeArg, survey,
};

fn text(name: &str, t: &str) -> TextSource {
    TextSource::Text {
        name: name.into(),
        text: t.into(),
    }
}

fn at(line: u64, column: Option<&str>) -> Option<InputLocation> {
    Some(InputLocation {
        line,
        column: column.map(str::to_string),
    })
}

/// The error of `survey` on `input` written to a file, checked against the
/// binary's message for that file; returns the error.
fn same_as_binary(name: &str, input: &str, o: &SurveyOptions, args: &[&str]) -> SurveyRunError {
    let dir = tempdir();
    let path = write(dir.path(), name, input.as_bytes());
    let e = survey(o, &TextSource::File(path.clone()))
        .err()
        .expect("an error");
    let mut argv = vec!["survey", s(&path)];
    argv.extend_from_slice(args);
    let out = run(&argv, None);
    assert_eq!(out.code, Some(1), "{}", out.stderr);
    assert_eq!(
        out.stderr.trim_end(),
        format!("magfix: error: {}", chain(&e))
    );
    e
}

/// The error and its causes joined by ": " (what the binary prints after
/// `magfix: error: `, and the Python binding's message).
fn chain(e: &SurveyRunError) -> String {
    let mut parts = vec![e.to_string()];
    let mut src = std::error::Error::source(e);
    while let Some(c) = src {
        parts.push(c.to_string());
        src = c.source();
    }
    parts.join(": ")
}

#[test]
fn csv_errors_carry_their_line_and_column() {
    let o = SurveyOptions::default();
    let e = same_as_binary("a.csv", "md,inc,azi\n0,0,0\n100,190,0\n", &o, &[]);
    assert!(matches!(e, SurveyRunError::Csv { ref file, .. } if file.ends_with("a.csv")));
    assert_eq!(e.input_location(), at(3, Some("inc")));
    // The header's spelling of the column, not the default name.
    let e = same_as_binary("a.csv", "MD,Inc,Azi\n0,0,0\n0,1,1\n", &o, &[]);
    assert_eq!(e.input_location(), at(3, Some("MD")));
    let e = same_as_binary("a.csv", "md,inc,azi\n0,0,0\n5,1,x\n", &o, &[]);
    assert_eq!(e.input_location(), at(3, Some("azi")));
    let e = same_as_binary("a.csv", "md,inc\n0,0\n", &o, &[]);
    assert_eq!(e.input_location(), at(1, None));
    let e = same_as_binary("a.csv", "md,inc,azi\n0,0\n", &o, &[]);
    assert_eq!(e.input_location(), at(2, None));
    // Not UTF-8: a read error of the input, with its line.
    let dir = tempdir();
    let path = write(dir.path(), "u.csv", b"md,inc,azi\n0,0,0\n5,1,\xff\n");
    let e = survey(&o, &TextSource::File(path)).err().unwrap();
    assert!(matches!(
        e,
        SurveyRunError::Read(ReadError::NotUtf8 {
            what: SurveyFile::Input(_),
            line: 3
        })
    ));
    assert_eq!(e.input_location(), at(3, None));
}

#[test]
fn witsml_errors_name_the_element() {
    let doc = |stations: &str| {
        format!(
            "<?xml version=\"1.0\"?>\n<trajectorys><trajectory uid=\"t\">\n{stations}\n</trajectory></trajectorys>\n"
        )
    };
    let st = |uid: &str, md: &str, uom: &str| {
        format!(
            "<trajectoryStation uid=\"{uid}\"><md uom=\"m\">{md}</md><incl uom=\"{uom}\">0</incl><azi uom=\"rad\">0</azi></trajectoryStation>"
        )
    };
    let o = SurveyOptions::default();
    let e = same_as_binary("w.xml", &doc(&st("a", "1", "deg")), &o, &[]);
    assert!(matches!(e, SurveyRunError::Witsml { .. }));
    assert_eq!(e.input_location(), at(3, Some("incl")));
    // md decreasing: the library's station error at the station's <md>.
    let two = format!("{}\n{}", st("a", "10", "rad"), st("b", "5", "rad"));
    let e = same_as_binary("w.xml", &doc(&two), &o, &[]);
    let SurveyRunError::Station {
        place: Some(Place::Xml(ref p)),
        column: Some(StationColumn::Md),
        ref group,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!(
        (p.line, p.uid.as_deref(), group.as_str()),
        (4, Some("b"), "t")
    );
    assert_eq!(e.input_location(), at(4, Some("md")));
    // Not well-formed: no place the reader can state as a station's.
    let e = same_as_binary("w.xml", "<trajectorys><trajectory>", &o, &[]);
    assert_eq!(e.input_location(), None);
}

#[test]
fn a_station_above_the_tie_on_names_its_line() {
    let o = SurveyOptions {
        tie_on: Some([50.0, 0.0, 0.0, 0.0]),
        ..SurveyOptions::default()
    };
    let e = same_as_binary(
        "a.csv",
        "md,inc,azi\n10,0,0\n100,1,0\n",
        &o,
        &["--tie-on", "50,0,0,0"],
    );
    assert!(matches!(
        e,
        SurveyRunError::Station {
            place: Some(Place::Line(2)),
            column: Some(StationColumn::Md),
            ..
        }
    ));
    assert_eq!(e.input_location(), at(2, Some("md")));
}

#[test]
fn usage_errors_come_before_any_file_is_read() {
    let o = SurveyOptions {
        tool_code: Some(ToolCodeArg::Code("MWD+SRGM".into())),
        ..SurveyOptions::default()
    };
    let missing = TextSource::File("/nonexistent/magfix/survey.csv".into());
    assert!(matches!(Survey::new(&o), Err(SurveyRunError::Usage(_))));
    assert!(matches!(
        survey(&o, &missing),
        Err(SurveyRunError::Usage(_))
    ));
    let e = survey(&SurveyOptions::default(), &missing).err().unwrap();
    assert!(matches!(
        e,
        SurveyRunError::Read(ReadError::Io {
            what: SurveyFile::Input(_),
            ..
        })
    ));
    assert_eq!(e.input_location(), None);
}

#[test]
fn model_errors_are_not_places_of_the_input() {
    let reference = Reference::new(50_000.0, 72.0)
        .unwrap()
        .with_declination(4.0)
        .unwrap();
    // An error model without the code asked for.
    let o = SurveyOptions {
        tool_code: Some(ToolCodeArg::Code("X".into())),
        error_model: Some(text(
            "m.csv",
            "tool_code,code,weighting_function,magnitude,units,propagation\n\
             A,DRFR,DREF,0.35,m,R\n",
        )),
        reference: Some(reference),
        ..SurveyOptions::default()
    };
    let input = text("s.csv", "md,inc,azi\n0,0,0\n100,10,0\n");
    let e = survey(&o, &input).err().unwrap();
    let SurveyRunError::NoToolCode {
        file: SurveyFile::ErrorModel(name),
        code,
        available,
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!((name.as_str(), code.as_str()), ("m.csv", "X"));
    assert_eq!(available, &["A"]);
    assert_eq!(
        e.to_string(),
        "--error-model m.csv: no tool code 'X'; the file has: A"
    );
    assert_eq!(e.input_location(), None);
    // `auto` on a corrected output without its summary: the group's
    // model error says why, typed.
    let head = format!(
        "group,station,md,gx,gy,gz,bx,by,bz,{}",
        magfix_cli::output::ADDED_COLUMNS.join(",")
    );
    let row = |md: &str, azi: &str, raw: &str| {
        format!("r,{md},{md},0,0,1,1,1,1,10.000000,{raw},{azi},,,0,1,1,1,1,1,1,false,,pass,")
    };
    let t = format!(
        "{head}\n{}\n{}\n",
        row("0", "45", "44"),
        row("100", "45", "44")
    );
    let o = SurveyOptions {
        reference: Some(reference),
        ..SurveyOptions::default()
    };
    let e = survey(&o, &text("c.csv", &t)).err().unwrap();
    assert!(
        matches!(
            e,
            SurveyRunError::Model {
                error: ModelError::AutoCannotChoose(
                    magfix_cli::survey::CorrectionUnknown::NoSummary
                ),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(format!("{:#}", anyhow::Error::from(e)).starts_with(
        "c.csv: group 'r': --tool-code auto cannot choose a code: the azimuths were corrected"
    ));
}
