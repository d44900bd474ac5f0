//! `magfix survey`: the options mapped to `magfix_cli::survey`'s, which
//! makes the rows and the summary ([`Survey`]); this checks the files in
//! between and writes them, each file only when all are made, with the
//! errors as `anyhow` chains (a [`SurveyRunError::Usage`] as the
//! [`UsageError`](magfix_cli::opts::UsageError) `main` prints with the
//! usage line).

use crate::args::SurveyArgs;
use crate::reference;
use crate::terminal::print_stdout;
use anyhow::{Context, Result};
use magfix_cli::output::{Endpoint, Sink, check_distinct, to_json_checked};
use magfix_cli::survey::{Survey, SurveyOptions, SurveyRunError, TextSource, tool_code_list};
use std::io::Write;

/// `magfix survey`.
pub fn command(a: &SurveyArgs) -> Result<()> {
    if a.list_tool_codes {
        return print_stdout(&tool_code_list());
    }
    // clap requires IN without --list-tool-codes; said as a usage error all the same.
    let input = a.input.as_deref().ok_or_else(|| {
        magfix_cli::opts::UsageError("give the survey file IN, or --list-tool-codes".into())
    })?;
    // Usage errors first (status 2), then the files.
    let resolved = reference::resolve(&a.reference)?;
    let o = SurveyOptions {
        md_unit: a.md_unit,
        azi_ref: a.azi_ref,
        md_column: a.md_column.clone(),
        inc_column: a.inc_column.clone(),
        azi_column: a.azi_column.clone(),
        group_by: a.group_by.clone(),
        delimiter: a.delimiter,
        correct_summary: a.correct_summary.clone().map(TextSource::File),
        tool_code: a.tool_code.clone(),
        error_model: a.error_model.clone().map(TextSource::File),
        reference_quality: a.reference_quality,
        gravity_mps2: a.gravity_mps2,
        sigma: a.sigma,
        tie_on: a.tie_on,
        vs_azimuth_deg: a.vs_azimuth_deg,
        reference: resolved.map(|(r, _)| r),
    };
    let run = Survey::new(&o).map_err(error)?;
    let mut files = vec![Endpoint::input(input)];
    if let Some(p) = &a.correct_summary {
        files.push(Endpoint::input_as("--correct-summary", p));
    }
    if let Some(p) = &a.error_model {
        files.push(Endpoint::input_as("--error-model", p));
    }
    files.push(Endpoint::output("-o", a.output.as_deref()));
    if let Some(p) = &a.summary {
        files.push(Endpoint::output("--summary", Some(p)));
    }
    check_distinct(&files)?;
    let out = run
        .run(&TextSource::File(input.to_path_buf()))
        .map_err(error)?;
    let out_name = a.output.as_ref().map_or_else(
        || "standard output".to_string(),
        |p| p.display().to_string(),
    );
    let summary = match &a.summary {
        Some(p) => {
            let json = to_json_checked(&out.summaries)
                .with_context(|| format!("cannot write {}", p.display()))?;
            let mut s =
                Sink::create(Some(p)).with_context(|| format!("cannot create {}", p.display()))?;
            s.write_all(&json)
                .with_context(|| format!("cannot write {}", p.display()))?;
            Some((s, p))
        }
        None => None,
    };
    let mut sink = Sink::create(a.output.as_deref())
        .with_context(|| format!("cannot create the output {out_name}"))?;
    sink.write_all(&out.csv)
        .with_context(|| format!("cannot write {out_name}"))?;
    sink.finish()
        .with_context(|| format!("cannot write {out_name}"))?;
    if let Some((s, p)) = summary {
        s.finish()
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

/// A survey's error as the command reports it: a usage error on its own
/// (for `main`'s usage line and status 2), anything else as its chain.
fn error(e: SurveyRunError) -> anyhow::Error {
    match e {
        SurveyRunError::Usage(u) => u.into(),
        e => e.into(),
    }
}
