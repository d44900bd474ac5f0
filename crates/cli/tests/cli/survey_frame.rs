//! `magfix_cli::survey::read_survey_frame`: a table given as columns reads
//! as its CSV does — the same stations or samples, the same errors at the
//! same lines (row i at line i + 2) — whether its numbers come as floats
//! or as text cells.

use magfix_cli::frame::NumberColumn;
use magfix_cli::survey::{
    CsvColumns, SurveyCsv, SurveyFrame, SurveyFrameError, read_survey_csv, read_survey_frame,
    survey_frame_needs,
};

/// The CSV's header and cells (no quoting in these tables).
fn cells(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let names = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (names, rows)
}

/// Reads `text` as a frame; numbers as floats where `floats` and the cell
/// parses (an empty cell as NaN), else as text.
fn as_frame(text: &str, cols: &CsvColumns, floats: bool) -> Result<SurveyCsv, String> {
    let (names, rows) = cells(text);
    let column = |i: usize| -> Vec<String> { rows.iter().map(|r| r[i].clone()).collect() };
    let texts: Vec<Vec<String>> = (0..names.len()).map(column).collect();
    let numbers: Vec<Option<Vec<f64>>> = texts
        .iter()
        .map(|t| {
            t.iter()
                .map(|c| match c.trim() {
                    "" => Some(f64::NAN),
                    c => c.parse().ok(),
                })
                .collect()
        })
        .collect();
    let needs = survey_frame_needs(&names, cols).ok();
    let mut columns = Vec::new();
    for i in 0..names.len() {
        let as_number = needs.as_ref().is_some_and(|n| n.numbers.contains(&i));
        match (&numbers[i], floats && as_number) {
            (Some(v), true) => columns.push((i, NumberColumn::Floats(v))),
            _ => columns.push((i, NumberColumn::Texts(&texts[i]))),
        }
    }
    let frame = SurveyFrame {
        names: &names,
        rows: rows.len(),
        columns,
    };
    read_survey_frame(&frame, cols).map_err(|e| e.to_string())
}

fn same(text: &str, cols: &CsvColumns) {
    let csv = read_survey_csv(text.as_bytes(), cols).map_err(|e| e.to_string());
    for floats in [false, true] {
        assert_eq!(
            as_frame(text, cols, floats),
            csv,
            "{text:?}, floats {floats}"
        );
    }
}

#[test]
fn a_frame_reads_as_its_csv() {
    let d = CsvColumns::default();
    for t in [
        "md,inc,azi\n0,0,0\n100,10.5,45\n250,20,47.25\n",
        "MD , Inc_deg,AZI_deg,x\n0,0,0,a\n100,10,45,b\n",
        "md,inc,azi\n0,0,0\n100,190,0\n",
        "md,inc,azi\n0,0,0\n100,10,0\n90,10,0\n",
        "md,inc,azi\n0,0,0\n0,10,0\n",
        "md,inc,azi\n0,0,0\n100,,0\n",
        "md,inc,azi\n0,0,0\n100,inf,0\n",
        "md,inc,azi\n0,0,0\n100,x,0\n",
        "md,inc,azi\n0,0,0\n100,1,361\n",
        "md,inc\n0,0\n",
        "depth,inc,azi\n0,0,0\n",
        "md,inc,azi\n",
        "md,MD,inc,azi\n0,0,0,0\n",
        "group,md,inc,azi\nA,0,0,0\nB,5,1,2\nA,3,1,1\nB,4,1,1\n",
    ] {
        same(t, &d);
    }
    let named = CsvColumns {
        md: Some("depth".into()),
        inc: Some("i".into()),
        azi: Some("a".into()),
        group_by: Some("well".into()),
        delimiter: None,
    };
    same("well,depth,i,a\nA,1,0,0\nB,5,1,2\nA,2,3,4\n", &named);
    same("well,depth,i,a\nA,1,0,0\nA,0.5,1,2\n", &named);
    same("depth,i,a\n1,0,0\n", &named);
}

#[test]
fn a_correct_output_frame_reads_as_its_csv() {
    let head = format!(
        "group,station,md,gx,gy,gz,bx,by,bz,{}",
        magfix_cli::output::ADDED_COLUMNS.join(",")
    );
    let row = |st: &str, md: &str, azi: &str, noise: &str| {
        format!("r,{st},{md},0,0,1,1,1,1,10.000000,{azi},{azi},,,0,1,1,1,1,1,1,{noise},,pass,")
    };
    let d = CsvColumns::default();
    for rows in [
        vec![
            row("1", "300", "45", "false"),
            row("1", "300", "", "true"),
            row("2", "400", "46", "false"),
        ],
        vec![row("1", "300", "45", "maybe")],
        vec![row("1", "300", "400", "false")],
        vec![row("1", "x", "45", "false")],
    ] {
        same(&format!("{head}\n{}\n", rows.join("\n")), &d);
    }
}

#[test]
fn a_frame_missing_a_needed_column_is_the_callers_error() {
    let names = ["md".to_string(), "inc".into(), "azi".into()];
    let (md, inc) = ([0.0, 1.0], [0.0, 1.0]);
    let short = [0.0];
    let frame = |columns| SurveyFrame {
        names: &names,
        rows: 2,
        columns,
    };
    let e = read_survey_frame(
        &frame(vec![
            (0, NumberColumn::Floats(&md)),
            (1, NumberColumn::Floats(&inc)),
        ]),
        &CsvColumns::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, SurveyFrameError::Shape(ref s) if s.index == 2),
        "{e}"
    );
    let e = read_survey_frame(
        &frame(vec![
            (0, NumberColumn::Floats(&md)),
            (1, NumberColumn::Floats(&inc)),
            (2, NumberColumn::Floats(&short)),
        ]),
        &CsvColumns::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("another number of rows"), "{e}");
    // The header's own errors come first.
    let e = read_survey_frame(
        &frame(vec![]),
        &CsvColumns {
            md: Some("depth".into()),
            ..CsvColumns::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, SurveyFrameError::Data(_)), "{e}");
}
