//! `magfix correct` and `magfix qc`.

use crate::args::{CorrectArgs, InputArgs, MethodArgs, QcArgs, QcFormat};
use crate::reference;
use crate::terminal::{print_stdout, say, usage};
use anyhow::{Context, Result, anyhow, bail};
use magfix::core::{QcTolerances, Reference};
use magfix::{CorrectOptions, GroupSummary, Method, OptionsError, QcCounts, Tolerance};
use magfix_cli::input::{InputError, ReadOptions};
use magfix_cli::opts::{self, Words};
use magfix_cli::output::{
    CheckError, Endpoint, Sink, check_distinct, check_finite, to_json_checked,
};
use magfix_cli::run::{InputSource, RunError, RunOptions, RunOutput, run};
use std::io::Write;

/// Correction options from the command line. Every value is within its
/// range already: the value parsers of `magfix_cli::opts` checked them.
// The struct update keeps this compiling when the facade adds options.
#[allow(clippy::needless_update)]
pub fn correct_options(
    m: &MethodArgs,
    input: &InputArgs,
    reference: Option<Reference>,
) -> Result<CorrectOptions> {
    let o = CorrectOptions {
        method: m.method.unwrap_or(Method::Auto),
        reference,
        eps: m.eps_nt.unwrap_or_default(),
        min_samples: m.min_samples,
        g_unit: input.g_unit,
        b_unit: input.b_unit,
        tolerances: QcTolerances {
            g_mg: m.tol_g_mg,
            b_nt: m.tol_b_nt,
            dip_deg: m.tol_dip_deg,
        },
        min_inc_deg: m.min_inc_deg,
        msa_terms: m.msa_terms.unwrap_or_default(),
        xy_scale_sigma: m.xy_scale_sigma,
        reference_uncertainty: reference_uncertainty(m)?,
        split_runs: m.split_runs,
        shared_interference: m.shared_interference,
        ..CorrectOptions::default()
    };
    // The library's own check (the source of truth for the physical
    // ranges) as a net under the value parsers; the binary names the flag.
    o.validate()
        .map_err(|e| anyhow!("{}: {e}", option_flag(&e)))?;
    Ok(o)
}

/// How to turn on shared interference, which the refusal of data that
/// are not rotation tests names.
const SHARED: &str = magfix::OptionName::SharedInterference.flag();

/// The command-line flag of an option the library refused.
fn option_flag(e: &OptionsError) -> &'static str {
    match e {
        OptionsError::Tolerance { which, .. } => match which {
            Tolerance::G => "--tol-g-mg",
            Tolerance::B => "--tol-b-nt",
            Tolerance::Dip => "--tol-dip-deg",
        },
        OptionsError::MinInclination { .. } => "--min-inc-deg",
        OptionsError::Eps(_) => "--eps-nt",
        OptionsError::MinSamples => "--min-samples",
        OptionsError::ReferenceField { .. } => "--field-nt",
        OptionsError::XyScaleSigma { .. } => "--xy-scale-sigma",
        _ => "option",
    }
}

/// `--reference-kind`, `--reference-sigma-nt`, `--reference-dip-sigma-deg`.
fn reference_uncertainty(m: &MethodArgs) -> Result<magfix::ReferenceUncertainty> {
    opts::reference_uncertainty(
        m.reference_kind,
        m.reference_sigma_nt,
        m.reference_dip_sigma_deg,
        Words::Cli,
    )
    .map_err(|e| usage(e.0))
}

/// Reading options from the command line.
fn read_options(input: &InputArgs) -> ReadOptions {
    let (g_axes, b_axes) = input.axis_maps();
    ReadOptions {
        delimiter: input.delimiter,
        group_by: input.group_by.clone(),
        g_axes,
        b_axes,
        ..ReadOptions::default()
    }
}

/// `--method msa` and `--method short-collar` fit the readings to the
/// reference field, whatever the data: without one, the combination is a
/// usage error (status 2) before anything is read. (`auto` and `paper` need
/// one only for some data, which they say; `magfix report` shows the
/// refusal instead.)
fn method_has_its_reference(m: &MethodArgs, has_reference: bool) -> Result<()> {
    match m.method {
        Some(method @ (Method::Msa | Method::ShortCollar)) if !has_reference => {
            Err(usage(format!(
                "--method {method} needs a reference field: give --field-nt F --dip-deg D, or --lat --lon --date"
            )))
        }
        _ => shared_applies(m, has_reference),
    }
}

/// `--shared-interference` is the default method's joint fit against a
/// reference: with another method, or without a reference, a usage error
/// (status 2) before anything is read. (Data that are not rotation tests
/// are refused once read, also with status 2: [`run_file`].)
fn shared_applies(m: &MethodArgs, has_reference: bool) -> Result<()> {
    opts::shared_applies(m.shared_interference, m.method, has_reference, Words::Cli)
        .map_err(|e| usage(e.0))
}

fn run_options(
    input: &InputArgs,
    correct: CorrectOptions,
    drop_noise: bool,
    write_rows: bool,
) -> RunOptions {
    let mut o = RunOptions {
        read: read_options(input),
        correct,
        drop_noise,
        write_rows,
        ..RunOptions::default()
    };
    if let Some(b) = input.batch_bytes {
        o.batch_bytes = b;
        o.first_batch_bytes = b;
    }
    o
}

/// Runs `f` on a pool of `threads` workers (rayon's default pool without).
fn with_pool<T: Send>(threads: Option<u16>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(usize::from(n))
                .build()
                .context("cannot start the worker threads")?;
            Ok(pool.install(f))
        }
    }
}

/// Runs over the input; errors get the input's name and, for non-contiguous
/// groups that cannot be re-read, the way out.
fn run_file(
    input: &InputSource,
    sink: &mut Sink,
    opts: &RunOptions,
    threads: Option<u16>,
) -> Result<RunOutput> {
    let name = input.name();
    match with_pool(threads, || run(input, sink, opts))? {
        Ok(out) => {
            if let Some((group, line)) = &out.restarted {
                say(format_args!(
                    "magfix: note: {name}: group '{group}' appears again at line {line}: groups are not contiguous, so the whole file was read at once"
                ));
            }
            if out.rows == 0 {
                say(format_args!(
                    "magfix: warning: {name} has a header but no data rows"
                ));
            }
            for s in &out.summaries {
                for w in &s.warnings {
                    say(format_args!(
                        "magfix: warning: {}",
                        Words::Cli.warning(&s.group, w)
                    ));
                }
            }
            Ok(out)
        }
        Err(RunError::Pipeline {
            error: e @ magfix::PipelineError::SharedNotApplicable { .. },
            ..
        }) => Err(usage(format!("{name}: {e} ({})", SHARED))),
        Err(e @ RunError::Input(InputError::GroupReappears { .. })) => Err(anyhow!(e).context(format!(
            "{name} (the groups are not contiguous and the file is larger than one batch: sort it by group, or read it from a file path and write with -o, so magfix can read it twice)"
        ))),
        Err(e) => Err(anyhow!(e).context(name)),
    }
}

/// Refuses summaries holding a number that is not finite (it would print as
/// `inf`/`NaN` in the QC table, `null` in JSON): an internal error naming
/// the input, the group and the field.
fn check_summaries(input: &InputSource, summaries: &[GroupSummary]) -> Result<()> {
    for s in summaries {
        match check_finite(s) {
            Ok(()) => {}
            Err(CheckError::NotFinite(e)) => bail!(
                "internal error: {}: group '{}': the summary's {} would be {}, not a finite number; nothing is written (please report this input)",
                input.name(),
                s.group,
                e.path.trim_start_matches('.'),
                e.value
            ),
            // Among others a warning that would print a non-finite number.
            Err(CheckError::Other(m)) => bail!(
                "internal error: {}: group '{}': the summary's {m}; nothing is written (please report this input)",
                input.name(),
                s.group
            ),
        }
    }
    Ok(())
}

/// `magfix correct`.
pub fn correct(a: &CorrectArgs) -> Result<()> {
    // Usage errors first (status 2), then the files.
    let reference = reference::resolve(&a.reference)?.map(|(r, _)| r);
    method_has_its_reference(&a.method, reference.is_some())?;
    let opts = correct_options(&a.method, &a.input, reference)?;
    // Before anything is read: no output may be an input or another output.
    let mut files = vec![
        Endpoint::input(&a.input.input),
        Endpoint::output("-o", a.output.as_deref()),
    ];
    if let Some(p) = &a.summary {
        files.push(Endpoint::output("--summary", Some(p)));
    }
    check_distinct(&files)?;
    let input = InputSource::from_arg(&a.input.input);
    let out_name = a.output.as_ref().map_or_else(
        || "standard output".to_string(),
        |p| p.display().to_string(),
    );
    let mut sink = Sink::create(a.output.as_deref())
        .with_context(|| format!("cannot create the output {out_name}"))?;
    let opts = run_options(&a.input, opts, a.drop_noise, true);
    let out = run_file(&input, &mut sink, &opts, a.input.threads)?;
    check_summaries(&input, &out.summaries)?;
    let summary = match &a.summary {
        Some(p) => {
            // A non-finite number would become `null` silently: refused.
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
    sink.finish()
        .with_context(|| format!("cannot write {out_name}"))?;
    if let Some((s, p)) = summary {
        s.finish()
            .with_context(|| format!("cannot write {}", p.display()))?;
    }
    Ok(())
}

fn fmt_counts(c: &QcCounts) -> [String; 7] {
    [
        format!("{}/{}", c.n_fail, c.n_checked),
        c.n_g_total.to_string(),
        c.n_b_total.to_string(),
        c.n_dip.to_string(),
        format!("{:.3}", c.worst_g_mg),
        format!("{:.1}", c.worst_b_nt),
        format!("{:.3}", c.worst_dip_deg),
    ]
}

/// The QC table of `magfix qc`.
fn qc_table(summaries: &[GroupSummary]) -> String {
    let head = [
        "group",
        "method",
        "rows",
        "noise",
        "g_unit",
        "b_unit",
        "stage",
        "fail/checked",
        "g_total",
        "b_total",
        "dip",
        "worst_g_mg",
        "worst_b_nt",
        "worst_dip_deg",
    ];
    let mut rows: Vec<Vec<String>> = Vec::new();
    for s in summaries {
        let label = if s.group.is_empty() {
            "(all)".to_string()
        } else {
            s.group.clone()
        };
        let base = vec![
            label,
            s.method.to_string(),
            s.n_samples.to_string(),
            s.n_noise.to_string(),
            s.g_unit.to_string(),
            s.b_unit.to_string(),
        ];
        match (&s.qc_before, &s.qc_after) {
            (Some(b), Some(a)) => {
                let mut r = base.clone();
                r.push("before".into());
                r.extend(fmt_counts(b));
                rows.push(r);
                let mut r = vec![String::new(); base.len()];
                r.push("after".into());
                r.extend(fmt_counts(a));
                rows.push(r);
            }
            _ => {
                let mut r = base;
                r.push("-".into());
                r.extend(std::iter::repeat_n("-".to_string(), 7));
                rows.push(r);
            }
        }
    }
    let mut width: Vec<usize> = head.iter().map(|h| h.len()).collect();
    for r in &rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let mut out = String::new();
    let line = |cells: &mut dyn Iterator<Item = String>, out: &mut String| {
        let cells: Vec<String> = cells.collect();
        let mut l = String::new();
        for (i, (c, w)) in cells.iter().zip(&width).enumerate() {
            // Text columns left-aligned, numbers right-aligned.
            if i == 0 || i == 1 || i == 4 || i == 5 || i == 6 {
                l.push_str(&format!("{c:<w$}  "));
            } else {
                l.push_str(&format!("{c:>w$}  "));
            }
        }
        out.push_str(l.trim_end());
        out.push('\n');
    };
    line(&mut head.iter().map(|h| h.to_string()), &mut out);
    for r in rows {
        line(&mut r.into_iter(), &mut out);
    }
    out
}

/// `magfix qc`: prints the table; `Ok(false)` when `--fail-on-qc` and rows
/// fail after correction.
pub fn qc(a: &QcArgs) -> Result<bool> {
    let resolved = reference::resolve(&a.reference)?;
    if a.fail_on_qc && resolved.is_none() {
        return Err(usage(
            "--fail-on-qc needs a reference field to check against: give --field-nt F --dip-deg D, or --lat --lon --date",
        ));
    }
    method_has_its_reference(&a.method, resolved.is_some())?;
    let desc = resolved.as_ref().map(|(_, d)| d.clone());
    let opts = correct_options(&a.method, &a.input, resolved.map(|(r, _)| r))?;
    let tol = opts.tolerances;
    let input = InputSource::from_arg(&a.input.input);
    let mut sink = Sink::Null;
    let ropts = run_options(&a.input, opts, false, false);
    let out = run_file(&input, &mut sink, &ropts, a.input.threads)?;
    check_summaries(&input, &out.summaries)?;
    let failing: usize = out
        .summaries
        .iter()
        .filter_map(|s| s.qc_after.map(|q| q.n_fail))
        .sum();
    let mut text = String::new();
    match a.format {
        QcFormat::Json => {
            text.push_str(&String::from_utf8_lossy(&to_json_checked(&out.summaries)?))
        }
        QcFormat::Text => {
            outln!(text, "file         {}", input.name());
            outln!(
                text,
                "rows         {} in {} group(s)",
                out.rows,
                out.summaries.len()
            );
            match &desc {
                Some(d) => outln!(text, "reference    {d}"),
                None => outln!(
                    text,
                    "reference    none (QC checks need --field-nt/--dip-deg or --lat/--lon/--date)"
                ),
            }
            outln!(
                text,
                "tolerances   G ±{} mg, B ±{} nT, dip ±{}°",
                tol.g_mg,
                tol.b_nt,
                tol.dip_deg
            );
            outln!(text);
            text.push_str(&qc_table(&out.summaries));
            if desc.is_some() {
                outln!(text);
                outln!(text, "{failing} row(s) fail QC after correction");
            }
        }
    }
    print_stdout(&text)?;
    Ok(!(a.fail_on_qc && failing > 0))
}

/// `magfix report`: the HTML report of the correction (see
/// [`magfix_cli::report`]).
pub fn report(a: &crate::args::ReportCmdArgs) -> Result<()> {
    let mut files = vec![Endpoint::input(&a.input.input)];
    if let Some(t) = &a.report.truth {
        files.push(Endpoint::input_as("--truth", t));
    }
    files.push(Endpoint::output("-o", a.report.output.as_deref()));
    check_distinct(&files)?;
    let resolved = reference::resolve(&a.reference)?;
    let note = resolved
        .as_ref()
        .map(|(_, d)| d.clone())
        .unwrap_or_default();
    shared_applies(&a.method, resolved.is_some())?;
    let opts = correct_options(&a.method, &a.input, resolved.map(|(r, _)| r))?;
    let input = InputSource::from_arg(&a.input.input);
    let read = read_options(&a.input);
    let name = input.name();
    let reference_given = opts.reference.is_some();
    with_pool(a.input.threads, || {
        magfix_cli::report::run_report(&input, read, &a.report, opts, &note)
    })?
    .map_err(|e| {
        use magfix_cli::report::ReportError;
        match e {
            // Errors about the survey's data name the file, as `correct`'s do
            // (input and truth errors name their file already), with the
            // same hint.
            ReportError::Pipeline(pe @ magfix::PipelineError::SharedNotApplicable { .. }) => {
                usage(format!("{name}: {pe} ({})", SHARED))
            }
            ReportError::Pipeline(pe) => match magfix_cli::run::hint(&pe, reference_given) {
                Some(h) => anyhow!("{pe}; {h}"),
                // Its text says its cause already: not chained (said twice).
                None => anyhow!("{pe}"),
            }
            .context(name),
            ReportError::RowCount { .. } | ReportError::Record(_) => anyhow!(e).context(name),
            e => anyhow!(e),
        }
    })
}
