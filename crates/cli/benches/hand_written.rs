//! The hand-written fixed-point formatter (`magfix_cli::num::push_fixed`)
//! against std's `{:.N}` in one run, on the widths `magfix correct` writes
//! (angles to 6 decimals, nT to 3). Both write the same bytes (checked
//! before timing).
//!
//! ```text
//! cargo bench -p magfix-cli --bench hand_written -- --measurement-time 3
//! ```

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::io::Write as _;

/// Values like an output row's: angles in [0, 360), nT of either sign to ~60 000.
fn values() -> Vec<(f64, usize)> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..10_000)
        .map(|i| {
            if i % 2 == 0 {
                (360.0 * next(), 6)
            } else {
                (120_000.0 * next() - 60_000.0, 3)
            }
        })
        .collect()
}

fn format(c: &mut Criterion) {
    let vals = values();
    let mut hand = Vec::new();
    let mut std_ = Vec::new();
    for &(x, d) in &vals {
        magfix_cli::num::push_fixed(&mut hand, x, d).unwrap();
        hand.push(b',');
        write!(std_, "{x:.d$},").unwrap();
    }
    assert_eq!(hand, std_, "the two formatters differ");
    let mut g = c.benchmark_group("fixed_point");
    g.throughput(Throughput::Elements(vals.len() as u64));
    let mut out = Vec::with_capacity(hand.len());
    g.bench_function("magfix_push_fixed", |b| {
        b.iter(|| {
            out.clear();
            for &(x, d) in black_box(&vals) {
                let _ = magfix_cli::num::push_fixed(&mut out, x, d);
                out.push(b',');
            }
            black_box(out.len())
        })
    });
    g.bench_function("std_format", |b| {
        b.iter(|| {
            out.clear();
            for &(x, d) in black_box(&vals) {
                let _ = write!(out, "{x:.d$},");
            }
            black_box(out.len())
        })
    });
    g.finish();
}

criterion_group!(benches, format);
criterion_main!(benches);
