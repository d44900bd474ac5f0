//! The correction of one group (see the crate docs): the records prepared
//! (`prepare`), the method run (`methods`), then the shared final stage
//! (`finish`) that computes every row and the summary; with
//! [`CorrectOptions::shared_interference`] the group goes to the shared fit
//! (`shared`) instead, and with [`CorrectOptions::split_runs`] it is split
//! into runs where MSA finds a change of the axial interference.

use crate::finish::finish_rows;
use crate::prepare::prepare;
use crate::stage::Corrected;
use crate::{CorrectOptions, GroupOutcome, GroupSummary, Method, PipelineError, Warning};
use magfix_core::SurveyRecord;

/// Corrects one group of records with the chosen method.
///
/// Returns one [`RowResult`](crate::RowResult) per record, in order, and the group's summary.
/// Errors name the group and the data row.
///
/// ```
/// use magfix::{correct_group, CorrectOptions, Method};
/// let out = correct_group("empty", &[], &CorrectOptions { method: Method::None, ..Default::default() })?;
/// assert!(out.rows.is_empty());
/// # Ok::<(), magfix::PipelineError>(())
/// ```
pub fn correct_group(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<GroupOutcome, PipelineError> {
    let one = correct_one(group, records, opts)?;
    if !opts.split_runs || split_point(&one, records).is_none() {
        return Ok(one);
    }
    let mut parts = Vec::new();
    segment(group, records, opts, one.clone(), None, &mut parts)?;
    let of = parts.len();
    let mut rows = Vec::with_capacity(records.len());
    let mut runs = Vec::with_capacity(of);
    for (i, (o, change)) in parts.into_iter().enumerate() {
        rows.extend(o.rows);
        let mut summary = o.summary;
        summary.group = format!("{group}#{}", i + 1);
        summary.warnings.insert(
            0,
            Warning::SplitRun {
                parent: group.to_string(),
                run: i + 1,
                of,
                change: change.map(Box::new),
            },
        );
        runs.push(summary);
    }
    Ok(GroupOutcome {
        rows,
        summary: one.summary,
        runs,
    })
}

/// Corrects several groups of one run: each on its own
/// ([`correct_group`]), or, with [`CorrectOptions::shared_interference`],
/// with one interference shared by all of them. Outcomes in the order of
/// `groups`. Without shared interference, a group whose x–y scale its
/// attitude leaves unobservable gets [`Warning::SharedInterferenceSuggested`]
/// when the other groups agree ([`add_cross_group_warnings`](crate::add_cross_group_warnings)).
///
/// Errors: those of [`correct_group`], and with shared interference
/// [`PipelineError::SharedNotApplicable`] for a method other than
/// [`Method::Auto`] or a group that is not a rotation test,
/// [`PipelineError::NeedsReference`] without a reference, and the shared
/// fit's [`PipelineError::Fit`] (group `"(shared)"`).
///
/// ```
/// use magfix::{correct_groups, CorrectOptions, Method, PipelineError};
/// use magfix::core::{forward, Reference, SurveyRecord, TrueAttitude};
/// let r = Reference::new(50_000.0, 65.0)?;
/// let rec = |row| SurveyRecord { row, station: None, md: None,
///     sample: forward(&TrueAttitude { inc_deg: 30.0, azi_deg: 79.0, gtf_deg: 45.0 }, &r, 1.0) };
/// let (a, b) = ([rec(0)], [rec(1)]);
/// let groups = [("a", &a[..]), ("b", &b[..])];
/// let opts = CorrectOptions { method: Method::None, ..CorrectOptions::default() };
/// assert_eq!(correct_groups(&groups, &opts)?.len(), 2);
/// // The paper's method corrects each group alone: no shared fit.
/// let opts = CorrectOptions { method: Method::Paper, reference: Some(r), shared_interference: true, ..CorrectOptions::default() };
/// assert!(matches!(correct_groups(&groups, &opts), Err(PipelineError::SharedNotApplicable { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn correct_groups(
    groups: &[(&str, &[SurveyRecord])],
    opts: &CorrectOptions,
) -> Result<Vec<GroupOutcome>, PipelineError> {
    opts.validate()?;
    if opts.shared_interference {
        return crate::shared::correct_shared(groups, opts);
    }
    let mut out = groups
        .iter()
        .map(|(g, r)| correct_group(g, r, opts))
        .collect::<Result<Vec<_>, _>>()?;
    let mut summaries: Vec<&mut GroupSummary> = out.iter_mut().map(|o| &mut o.summary).collect();
    crate::shared::add_cross_group_warnings(&mut summaries);
    Ok(out)
}

/// Where a group's correction found a change of the axial interference:
/// the index in `records` of the first record after it, and the warning.
fn split_point(o: &GroupOutcome, records: &[SurveyRecord]) -> Option<(usize, Warning)> {
    o.summary.warnings.iter().find_map(|w| match w {
        Warning::AxialChange { first_data_row, .. } => {
            let j = records.iter().position(|r| r.row >= *first_data_row)?;
            (j > 0).then(|| (j, w.clone()))
        }
        _ => None,
    })
}

/// Binary segmentation: `o` (the correction of `records`) is split at its
/// change, each part corrected and split again where it has a change of its
/// own; the parts, in order, go to `out` with the change that starts each.
fn segment(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
    o: GroupOutcome,
    change: Option<Warning>,
    out: &mut Vec<(GroupOutcome, Option<Warning>)>,
) -> Result<(), PipelineError> {
    match split_point(&o, records) {
        None => out.push((o, change)),
        Some((j, w)) => {
            let (a, b) = records.split_at(j);
            let left = correct_one(group, a, opts)?;
            segment(group, a, opts, left, change, out)?;
            let right = correct_one(group, b, opts)?;
            segment(group, b, opts, right, Some(w), out)?;
        }
    }
    Ok(())
}

/// [`correct_group`] without the split into runs.
fn correct_one(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<GroupOutcome, PipelineError> {
    opts.validate()?;
    if opts.shared_interference {
        let groups = [(group, records)];
        let mut out = crate::shared::correct_shared(&groups, opts)?;
        return out.pop().ok_or_else(|| PipelineError::Refused {
            group: group.to_string(),
            why: "internal error: the shared correction returned no group".to_string(),
        });
    }
    let p = prepare(group, records, opts)?;
    let records = p.records();
    let corrected = match opts.method {
        Method::None => Corrected::identity(records),
        _ if records.is_empty() => Corrected {
            method: opts.method,
            ..Corrected::identity(records)
        },
        Method::Paper => crate::methods::run_paper(group, records, opts)?,
        Method::Msa => crate::methods::run_msa(group, records, opts)?,
        Method::ShortCollar => crate::methods::run_short_collar(group, records, opts)?,
        Method::Auto => crate::methods::run_auto(group, records, opts)?,
    };
    finish_rows(group, records, opts, p.g_unit, p.b_unit, corrected)
}
