//! Parsing of the embedded coefficient files (NOAA `.COF` and IAGA `.shc`).
//!
//! Both parsers are strict: every (n, m) of the expected degree must appear
//! exactly once, numbers must be finite, and the header must describe the model
//! this crate was written for. Any deviation is a [`GeomagError::CoefficientData`]
//! naming the line, never a panic.

use crate::{GeomagError, Model};

/// Highest degree of any model here (IGRF-14).
pub(crate) const MAX_DEGREE: usize = 13;

/// Number of (n, m) slots for 0 ≤ m ≤ n ≤ [`MAX_DEGREE`], n = 0 included.
pub(crate) const N_SLOTS: usize = (MAX_DEGREE + 1) * (MAX_DEGREE + 2) / 2;

/// Triangular index of (n, m), 0 ≤ m ≤ n ≤ [`MAX_DEGREE`].
#[inline]
pub(crate) const fn idx(n: usize, m: usize) -> usize {
    n * (n + 1) / 2 + m
}

/// One set of Schmidt semi-normalised Gauss coefficients, nT.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Gauss {
    /// g(n, m) at [`idx`]`(n, m)`.
    pub g: [f64; N_SLOTS],
    /// h(n, m) at [`idx`]`(n, m)` (zero for m = 0).
    pub h: [f64; N_SLOTS],
}

impl Gauss {
    pub(crate) const fn zero() -> Self {
        Gauss {
            g: [0.0; N_SLOTS],
            h: [0.0; N_SLOTS],
        }
    }
}

/// WMM: main field at `epoch` and its secular variation (nT/year).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WmmCoefficients {
    pub epoch: f64,
    pub degree: usize,
    pub main: Gauss,
    pub secular: Gauss,
}

impl WmmCoefficients {
    /// Coefficients at decimal year `t` (no range check here).
    pub(crate) fn at(&self, t: f64) -> Gauss {
        let dt = t - self.epoch;
        let mut out = Gauss::zero();
        for k in 0..N_SLOTS {
            out.g[k] = self.main.g[k] + self.secular.g[k] * dt;
            out.h[k] = self.main.h[k] + self.secular.h[k] * dt;
        }
        out
    }
}

/// IGRF: one coefficient set per epoch, linear in time between epochs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ShcCoefficients {
    pub degree: usize,
    pub epochs: Vec<f64>,
    pub sets: Vec<Gauss>,
}

impl ShcCoefficients {
    /// Coefficients at decimal year `t`, linearly interpolated. `t` is clamped
    /// to the epoch span (the caller has already range-checked it).
    pub(crate) fn at(&self, t: f64) -> Gauss {
        let last = self.epochs.len() - 1; // parser guarantees ≥ 2 epochs
        // Interval i with epochs[i] ≤ t ≤ epochs[i + 1]; t == end uses the last one.
        let i = match self.epochs.iter().rposition(|&e| e <= t) {
            Some(i) if i < last => i,
            Some(_) => last - 1,
            None => 0,
        };
        let (t0, t1) = (self.epochs[i], self.epochs[i + 1]);
        let w = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let (a, b) = (&self.sets[i], &self.sets[i + 1]);
        let mut out = Gauss::zero();
        for k in 0..N_SLOTS {
            out.g[k] = a.g[k] + w * (b.g[k] - a.g[k]);
            out.h[k] = a.h[k] + w * (b.h[k] - a.h[k]);
        }
        out
    }
}

fn bad(model: Model, line: usize, reason: impl Into<String>) -> GeomagError {
    GeomagError::CoefficientData {
        model,
        line,
        reason: reason.into(),
    }
}

fn number(model: Model, line: usize, tok: &str) -> Result<f64, GeomagError> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(bad(model, line, format!("'{tok}' is not a finite number"))),
    }
}

fn integer(model: Model, line: usize, tok: &str) -> Result<i64, GeomagError> {
    tok.parse::<i64>()
        .map_err(|_| bad(model, line, format!("'{tok}' is not an integer")))
}

/// Parses a NOAA `.COF` file for a model of degree `degree` whose epoch must be
/// `expected_epoch`.
pub(crate) fn parse_cof(
    text: &str,
    model: Model,
    degree: usize,
    expected_epoch: f64,
) -> Result<WmmCoefficients, GeomagError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());

    let (hline, header) = lines
        .next()
        .ok_or_else(|| bad(model, 1, "empty file: no header line"))?;
    let epoch_tok = header
        .split_whitespace()
        .next()
        .ok_or_else(|| bad(model, hline, "missing epoch in header"))?;
    let epoch = number(model, hline, epoch_tok)?;
    if epoch != expected_epoch {
        return Err(bad(
            model,
            hline,
            format!("header epoch {epoch} differs from the expected {expected_epoch}"),
        ));
    }

    let mut main = Gauss::zero();
    let mut secular = Gauss::zero();
    let mut seen = [false; N_SLOTS];
    let mut terminated = false;
    for (ln, l) in lines {
        if l.starts_with("9999") {
            terminated = true;
            break;
        }
        let toks: Vec<&str> = l.split_whitespace().collect();
        if toks.len() != 6 {
            return Err(bad(
                model,
                ln,
                format!(
                    "expected 6 fields `n m g h g_dot h_dot`, found {}",
                    toks.len()
                ),
            ));
        }
        let n = integer(model, ln, toks[0])?;
        let m = integer(model, ln, toks[1])?;
        if n < 1 || n as usize > degree || m < 0 || m > n {
            return Err(bad(
                model,
                ln,
                format!("degree/order ({n}, {m}) out of range"),
            ));
        }
        let k = idx(n as usize, m as usize);
        if seen[k] {
            return Err(bad(model, ln, format!("duplicate coefficient ({n}, {m})")));
        }
        seen[k] = true;
        let vals = [
            number(model, ln, toks[2])?,
            number(model, ln, toks[3])?,
            number(model, ln, toks[4])?,
            number(model, ln, toks[5])?,
        ];
        if m == 0 && (vals[1] != 0.0 || vals[3] != 0.0) {
            return Err(bad(model, ln, format!("h({n}, 0) must be zero")));
        }
        main.g[k] = vals[0];
        main.h[k] = vals[1];
        secular.g[k] = vals[2];
        secular.h[k] = vals[3];
    }
    if !terminated {
        return Err(bad(
            model,
            text.lines().count(),
            "missing terminating line of 9s",
        ));
    }
    check_complete(&seen, degree, model)?;
    Ok(WmmCoefficients {
        epoch,
        degree,
        main,
        secular,
    })
}

/// Parses an SHC file (spline order 2, i.e. piecewise linear) of degree
/// `degree` spanning `[start, end]`.
pub(crate) fn parse_shc(
    text: &str,
    model: Model,
    degree: usize,
    start: f64,
    end: f64,
) -> Result<ShcCoefficients, GeomagError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));

    let (hline, header) = lines
        .next()
        .ok_or_else(|| bad(model, 1, "no header line"))?;
    let h: Vec<&str> = header.split_whitespace().collect();
    if h.len() < 7 {
        return Err(bad(model, hline, "header needs 7 fields"));
    }
    let n_min = integer(model, hline, h[0])?;
    let n_max = integer(model, hline, h[1])?;
    let n_epochs = integer(model, hline, h[2])?;
    let order = integer(model, hline, h[3])?;
    let t_start = number(model, hline, h[5])?;
    let t_end = number(model, hline, h[6])?;
    if n_min != 1 || n_max != degree as i64 {
        return Err(bad(
            model,
            hline,
            format!("degrees {n_min}..{n_max}, expected 1..{degree}"),
        ));
    }
    if order != 2 {
        return Err(bad(
            model,
            hline,
            format!("spline order {order}; only 2 (linear) is supported"),
        ));
    }
    if n_epochs < 2 {
        return Err(bad(model, hline, "need at least two epochs"));
    }
    if t_start != start || t_end != end {
        return Err(bad(
            model,
            hline,
            format!("span {t_start}–{t_end}, expected {start}–{end}"),
        ));
    }
    let n_epochs = n_epochs as usize;

    let (eline, etext) = lines
        .next()
        .ok_or_else(|| bad(model, hline + 1, "missing line of epochs"))?;
    let epochs = etext
        .split_whitespace()
        .map(|t| number(model, eline, t))
        .collect::<Result<Vec<f64>, _>>()?;
    if epochs.len() != n_epochs {
        return Err(bad(
            model,
            eline,
            format!("{} epochs listed, header says {n_epochs}", epochs.len()),
        ));
    }
    if epochs.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad(model, eline, "epochs are not strictly increasing"));
    }
    if epochs.first() != Some(&start) || epochs.last() != Some(&end) {
        return Err(bad(model, eline, "epochs do not span the header's range"));
    }

    let mut sets = vec![Gauss::zero(); n_epochs];
    let mut seen_g = [false; N_SLOTS];
    let mut seen_h = [false; N_SLOTS];
    for (ln, l) in lines {
        let toks: Vec<&str> = l.split_whitespace().collect();
        if toks.len() != 2 + n_epochs {
            return Err(bad(
                model,
                ln,
                format!("expected {} fields, found {}", 2 + n_epochs, toks.len()),
            ));
        }
        let n = integer(model, ln, toks[0])?;
        let m = integer(model, ln, toks[1])?;
        if n < 1 || n > n_max || m.abs() > n {
            return Err(bad(
                model,
                ln,
                format!("degree/order ({n}, {m}) out of range"),
            ));
        }
        let k = idx(n as usize, m.unsigned_abs() as usize);
        let seen = if m >= 0 { &mut seen_g } else { &mut seen_h };
        if seen[k] {
            return Err(bad(model, ln, format!("duplicate coefficient ({n}, {m})")));
        }
        seen[k] = true;
        for (e, tok) in toks[2..].iter().enumerate() {
            let v = number(model, ln, tok)?;
            if m >= 0 {
                sets[e].g[k] = v;
            } else {
                sets[e].h[k] = v;
            }
        }
    }
    check_complete(&seen_g, degree, model)?;
    // h(n, 0) does not exist: mark those slots before checking the h table.
    for n in 1..=degree {
        seen_h[idx(n, 0)] = true;
    }
    check_complete(&seen_h, degree, model)?;
    Ok(ShcCoefficients {
        degree,
        epochs,
        sets,
    })
}

fn check_complete(seen: &[bool; N_SLOTS], degree: usize, model: Model) -> Result<(), GeomagError> {
    for n in 1..=degree {
        for m in 0..=n {
            if !seen[idx(n, m)] {
                return Err(bad(
                    model,
                    0,
                    format!("coefficient ({n}, {m}) missing (whole file checked)"),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{IGRF14_SHC, WMM2025_COF};

    // These two tests prove that the embedded data parse (so the lazily parsed
    // statics can never hold an error in a shipped build) and pin a few
    // coefficients read by eye from the files.
    #[test]
    fn embedded_wmm_parses() {
        let c = parse_cof(WMM2025_COF, Model::Wmm2025, 12, 2025.0).unwrap();
        assert_eq!(c.main.g[idx(1, 0)], -29351.8);
        assert_eq!(c.main.h[idx(1, 1)], 4545.4);
        assert_eq!(c.secular.h[idx(2, 1)], -27.7);
        assert_eq!(c.main.h[idx(12, 12)], 0.2);
        // Degree 13 slots stay zero for a degree-12 model.
        assert_eq!(c.main.g[idx(13, 0)], 0.0);
    }

    #[test]
    fn embedded_igrf_parses() {
        let c = parse_shc(IGRF14_SHC, Model::Igrf14, 13, 1900.0, 2030.0).unwrap();
        assert_eq!(c.epochs.len(), 27);
        assert_eq!(c.epochs[0], 1900.0);
        assert_eq!(c.epochs[26], 2030.0);
        assert_eq!(c.sets[0].g[idx(1, 0)], -31543.0);
        assert_eq!(c.sets[0].h[idx(1, 1)], 5922.0);
        assert_eq!(c.sets[20].g[idx(1, 0)], -29619.4); // 2000.0
        assert_eq!(c.sets[0].g[idx(11, 0)], 0.0); // degree 10 before 2000
        assert_eq!(c.sets[20].g[idx(11, 0)], 2.7);
    }

    #[test]
    fn igrf_interpolation_is_linear_and_hits_epochs() {
        let c = parse_shc(IGRF14_SHC, Model::Igrf14, 13, 1900.0, 2030.0).unwrap();
        let k = idx(1, 0);
        assert_eq!(c.at(1900.0).g[k], -31543.0);
        assert_eq!(c.at(2030.0).g[k], c.sets[26].g[k]);
        // Midway between 1900 (-31543) and 1905 (-31464): exact in binary to ~1e-11.
        assert!((c.at(1902.5).g[k] - (-31503.5)).abs() < 1e-9);
    }

    #[test]
    fn malformed_data_is_a_typed_error() {
        let e = parse_cof("", Model::Wmm2025, 12, 2025.0).unwrap_err();
        assert!(matches!(e, GeomagError::CoefficientData { .. }));
        let trunc: String = WMM2025_COF.lines().take(10).collect::<Vec<_>>().join("\n");
        let e = parse_cof(&trunc, Model::Wmm2025, 12, 2025.0).unwrap_err();
        assert!(e.to_string().contains("9s"), "{e}");
        let no_last: String = WMM2025_COF
            .lines()
            .filter(|l| !l.trim_start().starts_with("12 12"))
            .collect::<Vec<_>>()
            .join("\n");
        let e = parse_cof(&no_last, Model::Wmm2025, 12, 2025.0).unwrap_err();
        assert!(e.to_string().contains("(12, 12) missing"), "{e}");
        let nan = WMM2025_COF.replacen("-29351.8", "NaN", 1);
        assert!(parse_cof(&nan, Model::Wmm2025, 12, 2025.0).is_err());
        let wrong_epoch = WMM2025_COF.replacen("2025.0", "2020.0", 1);
        assert!(parse_cof(&wrong_epoch, Model::Wmm2025, 12, 2025.0).is_err());

        let e = parse_shc("# only comments\n", Model::Igrf14, 13, 1900.0, 2030.0).unwrap_err();
        assert!(matches!(e, GeomagError::CoefficientData { .. }));
        let short: String = IGRF14_SHC.lines().take(50).collect::<Vec<_>>().join("\n");
        assert!(parse_shc(&short, Model::Igrf14, 13, 1900.0, 2030.0).is_err());
        let wrong_order = IGRF14_SHC.replacen("1  13 27 2 1", "1  13 27 3 1", 1);
        assert!(parse_shc(&wrong_order, Model::Igrf14, 13, 1900.0, 2030.0).is_err());
    }
}
