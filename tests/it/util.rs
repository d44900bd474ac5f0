//! Helpers shared by the integration tests.

use magfix::core::{Reference, SurveyRecord};
use magfix::simulate::{OutlierKind, Simulation, TruthRow};
use magfix::{CorrectOptions, GroupOutcome, Method, correct_group};

/// Signed smallest difference of two angles, degrees.
pub fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + 540.0).rem_euclid(360.0) - 180.0
}

/// The records and truth of one simulated group, rows numbered as in the file.
pub fn group(sim: &Simulation, g: usize) -> (Vec<SurveyRecord>, Vec<TruthRow>) {
    let mut recs = Vec::new();
    let mut truth = Vec::new();
    for (i, (r, t)) in sim.rows.iter().zip(&sim.truth).enumerate() {
        if r.group == g {
            recs.push(SurveyRecord {
                row: i,
                station: Some(r.station as u32),
                md: r.md,
                sample: r.reading,
            });
            truth.push(*t);
        }
    }
    (recs, truth)
}

/// Runs one method on one group.
pub fn run(recs: &[SurveyRecord], method: Method, reference: Option<Reference>) -> GroupOutcome {
    let opts = CorrectOptions {
        method,
        reference,
        ..CorrectOptions::default()
    };
    match correct_group("test", recs, &opts) {
        Ok(o) => o,
        Err(e) => panic!("{method}: {e}"),
    }
}

/// Accuracy and screening figures of one corrected group against its truth.
#[derive(Debug, Clone, Copy, Default)]
pub struct Score {
    /// Sum of squared azimuth errors over clean samples, deg².
    pub se: f64,
    /// Sum of squared noise-floor azimuth errors over the same samples.
    pub se_floor: f64,
    /// Clean samples counted.
    pub n_clean: usize,
    /// Clean samples flagged as noise.
    pub n_clean_flagged: usize,
    /// Outliers (spikes, bursts).
    pub n_outliers: usize,
    /// Outliers flagged.
    pub n_caught: usize,
}

impl Score {
    pub fn add(&mut self, out: &GroupOutcome, truth: &[TruthRow]) {
        for (row, t) in out.rows.iter().zip(truth) {
            if t.kind == OutlierKind::None {
                let (Some(a), Some(f)) = (row.azi_deg, t.azi_noise_only_deg) else {
                    continue;
                };
                self.se += angle_diff(a, t.attitude.azi_deg).powi(2);
                self.se_floor += angle_diff(f, t.attitude.azi_deg).powi(2);
                self.n_clean += 1;
                self.n_clean_flagged += usize::from(row.noise);
            } else if t.kind != OutlierKind::Disturbed {
                self.n_outliers += 1;
                self.n_caught += usize::from(row.noise);
            }
        }
    }
    /// Azimuth RMS over the clean samples divided by the noise floor's.
    pub fn ratio(&self) -> f64 {
        (self.se / self.se_floor).sqrt()
    }
    pub fn rms(&self) -> f64 {
        (self.se / self.n_clean as f64).sqrt()
    }
    pub fn floor(&self) -> f64 {
        (self.se_floor / self.n_clean as f64).sqrt()
    }
    pub fn caught(&self) -> f64 {
        self.n_caught as f64 / self.n_outliers.max(1) as f64
    }
    pub fn false_rate(&self) -> f64 {
        self.n_clean_flagged as f64 / self.n_clean.max(1) as f64
    }
}
