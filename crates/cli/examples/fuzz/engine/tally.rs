//! Counts of outcomes over a campaign, and its report.

use super::case::*;
use super::run::*;
use std::collections::BTreeMap;
use std::time::Duration;

/// Counts of a campaign: outcome labels, and per failure class the number
/// of cases and the first few reproducers.
#[derive(Default)]
pub struct Tally {
    pub cases: usize,
    pub outcomes: BTreeMap<String, usize>,
    pub failures: BTreeMap<Class, (usize, Vec<(u64, String)>)>,
    pub slowest: Duration,
}

impl Tally {
    pub fn add(&mut self, case: &Case, o: &Outcome) {
        self.cases += 1;
        *self.outcomes.entry(o.label()).or_default() += 1;
        self.slowest = self.slowest.max(o.elapsed);
        let mut seen = Vec::new();
        for (c, why) in &o.failures {
            if seen.contains(c) {
                continue;
            }
            seen.push(*c);
            let e = self.failures.entry(*c).or_default();
            e.0 += 1;
            if e.1.len() < 5 {
                e.1.push((
                    case.index,
                    format!(
                        "{why} | {} | {} | {}",
                        case.fixture,
                        case.mutations.join("; "),
                        case.shell()
                    ),
                ));
            }
        }
    }

    pub fn report(&self, seed: u64) -> String {
        let mut s = format!("{} cases, seed {seed}\noutcomes:\n", self.cases);
        for (k, v) in &self.outcomes {
            s.push_str(&format!("  {k:<8} {v}\n"));
        }
        s.push_str(&format!("slowest case: {:.2?}\n", self.slowest));
        if self.failures.is_empty() {
            s.push_str("no invariant violated\n");
        }
        for (c, (n, ex)) in &self.failures {
            s.push_str(&format!("{c:?}: {n} case(s)\n"));
            for (i, why) in ex {
                s.push_str(&format!("  --case {i}: {why}\n"));
            }
        }
        s
    }
}
