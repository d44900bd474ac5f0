//! The correction of one group (see the crate docs): units and readings
//! checked, the method run, then the shared final stage (`finish_rows`) that
//! computes every row and the summary.

use crate::stage::Corrected;
use crate::{
    CorrectOptions, FRAME_DIP_LIMIT_DEG, GroupOutcome, GroupSummary, Method, NoiseKind,
    PipelineError, QcCounts, ReferenceSource, RowNotes, RowQc, RowResult, Warning,
};

use magfix_core::{
    BUnit, CoreError, GUnit, QcFlags, SurveyRecord, Vector3, azimuth_defined, azimuth_deg,
    field_components, tilt,
};

/// Median of |G| over records, used to detect the unit.
fn median_g_total(records: &[SurveyRecord]) -> f64 {
    median_of(records.iter().map(|r| r.sample.g.norm()).collect())
}

/// The upper median of a vector (`magfix_core::stats::upper_median`: a
/// value of the set; NaN when empty).
fn median_of(mut v: Vec<f64>) -> f64 {
    magfix_core::stats::upper_median(&mut v).unwrap_or(f64::NAN)
}

/// Resolves the G unit from the options or the data.
fn resolve_g_unit(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<GUnit, PipelineError> {
    if let Some(u) = opts.g_unit {
        return Ok(u);
    }
    if records.is_empty() {
        return Ok(GUnit::G);
    }
    let median = median_g_total(records);
    GUnit::detect(median).ok_or_else(|| {
        // A reading impossible in every unit is the reason, when there is
        // one (a huge value can be the median of a small group): name it.
        for r in records {
            let mut last = None;
            for u in GUnit::ALL {
                match r.sample.check_g(u) {
                    Ok(()) => {
                        last = None;
                        break;
                    }
                    Err(e) => last = Some(e),
                }
            }
            if let Some(source) = last {
                return PipelineError::BadRecord {
                    group: group.to_string(),
                    row: r.row,
                    source,
                };
            }
        }
        PipelineError::UnknownGUnit {
            group: group.to_string(),
            median,
        }
    })
}

/// Resolves the B unit from the options or the data.
fn resolve_b_unit(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
) -> Result<BUnit, PipelineError> {
    if let Some(u) = opts.b_unit {
        return Ok(u);
    }
    if records.is_empty() {
        return Ok(BUnit::Nt);
    }
    let median = median_of(records.iter().map(|r| r.sample.b.norm()).collect());
    BUnit::detect(median).ok_or_else(|| {
        // As for G: a reading impossible in every unit is the reason.
        for r in records {
            let mut last = None;
            for u in BUnit::ALL {
                let s = magfix_core::Sample::new(r.sample.g, r.sample.b * u.nt_per_unit());
                match s.check_b() {
                    Ok(()) => {
                        last = None;
                        break;
                    }
                    Err(e) => last = Some(e),
                }
            }
            if let Some(source) = last {
                // Named as read (in nT: the first unit).
                let source = magfix_core::Sample::new(r.sample.g, r.sample.b)
                    .check_b()
                    .err()
                    .unwrap_or(source);
                return PipelineError::BadRecord {
                    group: group.to_string(),
                    row: r.row,
                    source,
                };
            }
        }
        PipelineError::UnknownBUnit {
            group: group.to_string(),
            median,
        }
    })
}

/// Computes one row's output from the raw and corrected magnetometer vectors.
///
/// This is the final stage shared by every method.
// The per-row inputs of the final stage; a struct for them would only be
// built and taken apart again in the one caller.
#[allow(clippy::too_many_arguments)]
fn finish_row(
    group: &str,
    rec: &SurveyRecord,
    b_corr: &Vector3<f64>,
    opts: &CorrectOptions,
    unit: GUnit,
    noise_kind: Option<NoiseKind>,
    cluster: Option<i32>,
    mut notes: RowNotes,
    counts: &mut (QcCounts, QcCounts),
    dip_before: &mut Vec<f64>,
    want_azimuth: bool,
) -> Result<(RowResult, Option<f64>), PipelineError> {
    let bad = |source| PipelineError::BadRecord {
        group: group.to_string(),
        row: rec.row,
        source,
    };
    let g = &rec.sample.g;
    // Inclination and toolface depend on G only: once per row; the two
    // azimuths share them (same values as `attitude_with` twice).
    let (inc_deg, gtf_deg) = tilt(g).map_err(bad)?;
    if !rec.sample.b.iter().all(|v| v.is_finite()) {
        return Err(bad(CoreError::NonFinite { what: "B" }));
    }
    let defined = azimuth_defined(inc_deg, opts.min_inc_deg);
    let azi_raw_deg = if defined {
        azimuth_deg(g, &rec.sample.b)
    } else {
        None
    };
    // The corrected azimuth without the inclination threshold, when the row
    // shows it or the caller wants it (the per-sample azimuth noise).
    let azi_corr = if defined || want_azimuth {
        azimuth_deg(g, b_corr)
    } else {
        None
    };
    let azi_deg = if defined { azi_corr } else { None };
    let fc = field_components(g, b_corr).map_err(bad)?;
    notes.azimuth_undefined = azi_deg.is_none();
    let checks = match &opts.reference {
        Some(r) => {
            let before = field_components(g, &rec.sample.b).map_err(bad)?;
            let fb = QcFlags::check(&before, r, unit, &opts.tolerances);
            let fa = QcFlags::check(&fc, r, unit, &opts.tolerances);
            let dev = |f: &magfix_core::FieldComponents| {
                (
                    (f.g_total / unit.one_g() - 1.0) * 1000.0,
                    f.b_total - r.total_nt(),
                    f.dip_deg - r.dip_deg(),
                )
            };
            let (a, b, c) = dev(&before);
            counts.0.add(&fb, a, b, c);
            dip_before.push(c);
            let (a, b, c) = dev(&fc);
            counts.1.add(&fa, a, b, c);
            Some(fa)
        }
        None => None,
    };
    let (azi_true_deg, azi_grid_deg) = match (&opts.reference, azi_deg) {
        (Some(r), Some(a)) => (r.true_azimuth_deg(a), r.grid_azimuth_deg(a)),
        _ => (None, None),
    };
    let row = RowResult {
        inc_deg,
        azi_raw_deg,
        azi_deg,
        azi_true_deg,
        azi_grid_deg,
        gtf_deg,
        b_corr: *b_corr,
        g_total: fc.g_total,
        b_total: fc.b_total,
        dip_deg: fc.dip_deg,
        noise: noise_kind.is_some(),
        cluster,
        noise_kind,
        qc: RowQc { checks, notes },
    };
    Ok((row, azi_corr))
}

/// Warnings where the data betray a wrong tool-frame convention.
///
/// What can be seen (and only that, see `AxisMap`): |G|, |B| and G·B are
/// unchanged by any rotation or reflection applied to both sensors, so a
/// mirrored common convention is invisible (the azimuth is mirrored
/// silently). A reversed z axis (common or of G) turns every inclination
/// I into 180° − I: a well (records with md, increasing down the file) whose
/// every row points up hole says so. G and B in different frames change
/// G·B, hence the dip: a median dip far from the reference's says so.
fn frame_warnings(
    records: &[SurveyRecord],
    rows: &[RowResult],
    opts: &CorrectOptions,
    mut dip_before: Vec<f64>,
) -> Vec<Warning> {
    let mut w = Vec::new();
    let mds: Vec<f64> = records.iter().filter_map(|r| r.md).collect();
    let increasing =
        mds.len() >= 2 && mds.windows(2).all(|p| p[0] <= p[1]) && mds[0] < mds[mds.len() - 1];
    if increasing && rows.iter().all(|r| r.inc_deg > 90.0) {
        let min = rows.iter().map(|r| r.inc_deg).fold(f64::INFINITY, f64::min);
        w.push(Warning::EveryRowUpHole { min_inc_deg: min });
    }
    if let Some(r) = &opts.reference {
        if !dip_before.is_empty() {
            let dev = median_of(std::mem::take(&mut dip_before));
            if dev.abs() > FRAME_DIP_LIMIT_DEG {
                w.push(Warning::DipFarFromReference {
                    deviation_deg: dev,
                    reference_dip_deg: r.dip_deg(),
                });
            }
        }
    }
    w
}

/// The final stage shared by every method: attitude and QC of every row.
pub(crate) fn finish_rows(
    group: &str,
    records: &[SurveyRecord],
    opts: &CorrectOptions,
    unit: GUnit,
    b_unit: BUnit,
    mut c: Corrected,
) -> Result<GroupOutcome, PipelineError> {
    let mut counts = (QcCounts::default(), QcCounts::default());
    // Sized once: collecting a Result iterator gives the Vec no size hint,
    // and regrowing it touched fresh pages a dozen times per group.
    let mut rows = Vec::with_capacity(records.len());
    let mut noise_acc = c.azimuth_noise.take();
    let mut dip_before = Vec::new();
    if opts.reference.is_some() {
        dip_before.reserve_exact(records.len());
    }
    for (i, r) in records.iter().enumerate() {
        let station = noise_acc.as_ref().and_then(|p| p.scatter.wants(i, r));
        let (row, azi_corr) = finish_row(
            group,
            r,
            &c.b_corr[i],
            opts,
            unit,
            c.noise[i],
            c.cluster.as_ref().map(|l| l[i]),
            c.notes.as_ref().map(|n| n[i]).unwrap_or_default(),
            &mut counts,
            &mut dip_before,
            station.is_some(),
        )?;
        rows.push(row);
        if let (Some(p), Some(st), Some(a)) = (noise_acc.as_mut(), station, azi_corr) {
            p.scatter.push(st, a);
        }
    }
    let mut warnings = c.warnings;
    warnings.extend(frame_warnings(records, &rows, opts, dip_before));
    let azimuth_noise_deg = noise_acc.and_then(|p| {
        let sn = p.scatter.finish();
        if let (Some(sa), Some(sn)) = (p.fit_sigma_deg, sn) {
            if let Some(w) = crate::methods::poor_conditioning_warning(sa, sn, p.conditioning) {
                warnings.insert(p.warning_at.min(warnings.len()), w);
            }
        }
        sn
    });
    let n_noise = c.noise.iter().filter(|k| k.is_some()).count();
    let reference_source = match (opts.reference.is_some(), c.reference_source) {
        (true, _) => ReferenceSource::External,
        (false, s) => s,
    };
    let summary = GroupSummary {
        group: group.to_string(),
        method: c.method,
        method_detail: c.method_detail,
        n_samples: records.len(),
        n_noise,
        g_unit: unit,
        b_unit,
        reference: opts.reference,
        reference_source,
        n_residual_rejected: crate::methods::n_residual(&c.noise),
        azimuth_sigma_deg: c.azimuth_sigma_deg,
        azimuth_noise_deg,
        screening: c.screening,
        ellipse: c.ellipse,
        radial: c.radial,
        axial: c.axial,
        msa: c.msa,
        short_collar: c.short_collar,
        qc_before: opts.reference.map(|_| counts.0),
        qc_after: opts.reference.map(|_| counts.1),
        warnings,
    };
    Ok(GroupOutcome {
        rows,
        summary,
        runs: Vec::new(),
    })
}

/// Corrects one group of records with the chosen method.
///
/// Returns one [`RowResult`] per record, in order, and the group's summary.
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
    // Non-finite readings first, before any median of the group.
    for r in records {
        if let Some(i) = r
            .sample
            .g
            .iter()
            .chain(r.sample.b.iter())
            .position(|v| !v.is_finite())
        {
            let value = if i < 3 {
                r.sample.g[i]
            } else {
                r.sample.b[i - 3]
            };
            return Err(PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source: CoreError::NonFiniteReading {
                    column: magfix_core::Column::ALL[i],
                    value,
                },
            });
        }
    }
    let unit = resolve_g_unit(group, records, opts)?;
    let b_unit = resolve_b_unit(group, records, opts)?;
    // Readings not in nT are converted once, here: every stage after works
    // in nT (the nT path borrows the records as they are).
    let converted: Vec<SurveyRecord>;
    let records = if b_unit == BUnit::Nt {
        records
    } else {
        let k = b_unit.nt_per_unit();
        converted = records
            .iter()
            .map(|r| SurveyRecord {
                sample: magfix_core::Sample::new(r.sample.g, r.sample.b * k),
                ..*r
            })
            .collect();
        &converted
    };
    // Every reading (B now in nT) within the physical bounds of
    // `Sample::check`: no stage sees a zero, an overflowing or a vanishing
    // vector (a huge reading converted from gauss is caught here too).
    for r in records {
        r.sample
            .check(unit)
            .map_err(|source| PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source,
            })?;
    }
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
    finish_rows(group, records, opts, unit, b_unit, corrected)
}
