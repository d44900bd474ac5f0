//! Sample masks: which samples a fit uses.

use crate::FitError;

#[inline]
pub(crate) fn is_used(mask: Option<&[bool]>, i: usize) -> bool {
    mask.is_none_or(|m| m.get(i).copied().unwrap_or(false))
}

pub(crate) fn check_mask(mask: Option<&[bool]>, n: usize) -> Result<(), FitError> {
    match mask {
        Some(m) if m.len() != n => Err(FitError::Dimension {
            what: "sample mask".into(),
            expected: n,
            got: m.len(),
        }),
        _ => Ok(()),
    }
}
