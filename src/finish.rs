//! The final stage shared by every method (`finish_rows`): attitude, QC and
//! notes of every row from the corrected B, the frame-convention warnings,
//! the per-sample azimuth noise and its warnings, and the group's summary.

use crate::prepare::median_of;
use crate::stage::{Corrected, PendingAzimuthNoise};
use crate::{
    CorrectOptions, FRAME_DIP_LIMIT_DEG, GroupOutcome, GroupSummary, NoiseKind, PipelineError,
    QcCounts, ReferenceSource, RowNotes, RowQc, RowResult, Warning,
};
use magfix_core::{
    BUnit, CoreError, GUnit, QcFlags, SurveyRecord, Vector3, azimuth_defined, azimuth_deg,
    field_components, tilt,
};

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
        azi_sigma_deg: None,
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
        let (mut row, azi_corr) = finish_row(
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
        if row.azi_deg.is_some() {
            row.azi_sigma_deg = c.azi_sigma.as_ref().and_then(|v| v[i]);
        }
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
            if let Some(w) = poor_conditioning_warning(sa, sn, p.conditioning) {
                warnings.insert(p.warning_at.min(warnings.len()), w);
            }
        }
        // Without a per-sample noise to judge it against, it is given.
        let earth = match sn {
            Some(sn) => material_earth_warning(&p, sn),
            None => p.earth_warning.clone(),
        };
        if let Some(w) = earth {
            warnings.insert(p.warning_at.min(warnings.len()), w);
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
        interference_fit: c.interference_fit,
        shared_interference: None,
        warnings,
    };
    Ok(GroupOutcome {
        rows,
        summary,
        runs: Vec::new(),
    })
}

/// The summary warns when the correction's own azimuth uncertainty exceeds
/// this fraction of the per-sample azimuth noise: beyond it the systematic
/// error adds more than ~3 % to the RMS at 1σ, and up to ~40 % at 3σ.
const POOR_SIGMA_FRACTION: f64 = 0.25;

/// The earth-frame warning of `p` when its share is material against the
/// per-sample azimuth noise `sn`, degrees.
fn material_earth_warning(p: &PendingAzimuthNoise, sn: f64) -> Option<Warning> {
    match &p.earth_warning {
        Some(w @ Warning::EarthFrameDisturbancePossible { sigma_deg, .. })
            if *sigma_deg > POOR_SIGMA_FRACTION * sn =>
        {
            Some(w.clone())
        }
        _ => None,
    }
}

/// The warning when the correction's own azimuth uncertainty `sa` is large
/// against the per-sample azimuth noise `sn` (degrees).
fn poor_conditioning_warning(sa: f64, sn: f64, conditioning: f64) -> Option<Warning> {
    (sa > POOR_SIGMA_FRACTION * sn).then_some(Warning::PoorlyConditioned {
        sigma_deg: sa,
        noise_deg: sn,
        conditioning,
    })
}
