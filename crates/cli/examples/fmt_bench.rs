//! Times the number formatting of `magfix correct` alone: 1,000,000 output
//! rows (the 15 added columns after a short raw prefix) appended with
//! `output::push_row`, single threaded, best of several passes.
//!
//! ```text
//! cargo run --release -p magfix-cli --example fmt_bench [-- ROWS]
//! ```
//!
//! The rows come from `correct_group` (method `none`, with a reference so the
//! `qc` cell is filled) on synthetic samples spread over all attitudes and
//! with hard-iron offsets, so the values have realistic widths: angles over
//! [0, 360), nT of either sign up to ~60,000, `g_total` near 1.

use magfix::core::{Reference, Sample, SurveyRecord, TrueAttitude, Vector3, forward};
use magfix::{CorrectOptions, Method, correct_group};
use magfix_cli::output::push_row;
use std::time::{Duration, Instant};

/// Distinct rows formatted (the pass repeats them up to the requested count).
const DISTINCT: usize = 50_000;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let total: usize = match std::env::args().nth(1) {
        Some(s) => s.parse()?,
        None => 1_000_000,
    };
    let reference = Reference::new(50_000.0, 65.0)?;
    // A fixed LCG: the same values on every run.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let records: Vec<SurveyRecord> = (0..DISTINCT)
        .map(|row| {
            let att = TrueAttitude {
                inc_deg: 1.0 + 178.0 * next(),
                azi_deg: 360.0 * next(),
                gtf_deg: 360.0 * next(),
            };
            let s = forward(&att, &reference, 1.0 + 0.002 * (next() - 0.5));
            let bias = Vector3::new(
                400.0 * (next() - 0.5),
                400.0 * (next() - 0.5),
                800.0 * (next() - 0.5),
            );
            SurveyRecord {
                row,
                station: None,
                md: None,
                sample: Sample::new(s.g, s.b + bias),
            }
        })
        .collect();
    let opts = CorrectOptions {
        method: Method::None,
        reference: Some(reference),
        ..CorrectOptions::default()
    };
    let rows = correct_group("bench", &records, &opts)?.rows;
    let raw = b"azi001,0,0,0.0005423,-0.4996940,0.8654941,468.260,-4391.731,50480.052";
    let mut out = Vec::with_capacity(1 << 20);
    // One untimed pass: the byte count and an FNV-1a hash of all output, to
    // compare implementations.
    let (mut bytes, mut hash) = (0usize, 0xcbf2_9ce4_8422_2325u64);
    for r in &rows {
        out.clear();
        push_row(&mut out, raw, r, b',').expect("finite rows");
        bytes += out.len();
        for &b in &out {
            hash = (hash ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
    let mut best = Duration::MAX;
    for _ in 0..7 {
        let t = Instant::now();
        for (i, r) in rows.iter().cycle().take(total).enumerate() {
            push_row(&mut out, raw, r, b',').expect("finite rows");
            if i % 4096 == 4095 {
                out.clear();
            }
        }
        std::hint::black_box(&out);
        out.clear();
        best = best.min(t.elapsed());
    }
    println!(
        "{total} rows: best {:.1} ms ({:.1} ns/row); {DISTINCT} distinct rows, {bytes} bytes, hash {hash:016x}",
        best.as_secs_f64() * 1e3,
        best.as_secs_f64() * 1e9 / total as f64
    );
    Ok(())
}
