//! A group's records made ready for the stages: non-finite readings
//! refused, the G and B units resolved (given or detected), B converted to
//! nT and every reading checked against its physical bounds.

use crate::{CorrectOptions, PipelineError};
use magfix_core::{BUnit, CoreError, GUnit, SurveyRecord};

/// Median of |G| over records, used to detect the unit.
fn median_g_total(records: &[SurveyRecord]) -> f64 {
    median_of(records.iter().map(|r| r.sample.g.norm()).collect())
}

/// The upper median of a vector (`magfix_core::stats::upper_median`: a
/// value of the set; NaN when empty).
pub(crate) fn median_of(mut v: Vec<f64>) -> f64 {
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

/// A group's records ready for the stages: B in nT, every reading checked,
/// and the units that were used.
pub(crate) struct Prepared<'a> {
    /// Unit of G.
    pub g_unit: GUnit,
    /// Unit of the input's B (the records are in nT).
    pub b_unit: BUnit,
    borrowed: &'a [SurveyRecord],
    converted: Option<Vec<SurveyRecord>>,
}

impl Prepared<'_> {
    /// The records, B in nT.
    pub(crate) fn records(&self) -> &[SurveyRecord] {
        self.converted.as_deref().unwrap_or(self.borrowed)
    }
}

/// What [`correct_group`](crate::correct_group) does before any stage: non-finite readings
/// refused, the units resolved, B converted to nT and every reading checked.
pub(crate) fn prepare<'a>(
    group: &str,
    records: &'a [SurveyRecord],
    opts: &CorrectOptions,
) -> Result<Prepared<'a>, PipelineError> {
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
    let converted = (b_unit != BUnit::Nt).then(|| {
        let k = b_unit.nt_per_unit();
        records
            .iter()
            .map(|r| SurveyRecord {
                sample: magfix_core::Sample::new(r.sample.g, r.sample.b * k),
                ..*r
            })
            .collect::<Vec<_>>()
    });
    let checked = converted.as_deref().unwrap_or(records);
    // Every reading (B now in nT) within the physical bounds of
    // `Sample::check`: no stage sees a zero, an overflowing or a vanishing
    // vector (a huge reading converted from gauss is caught here too).
    for r in checked {
        r.sample
            .check(unit)
            .map_err(|source| PipelineError::BadRecord {
                group: group.to_string(),
                row: r.row,
                source,
            })?;
    }
    Ok(Prepared {
        g_unit: unit,
        b_unit,
        borrowed: records,
        converted,
    })
}
