//! The CLI's number formatting and cell parsing against the alternatives,
//! in one run:
//!
//! - the fixed-point formatter (`magfix_cli::num::push_fixed`) against std's
//!   `{:.N}`, on the widths `magfix correct` writes (angles to 6 decimals, nT
//!   to 3); both write the same bytes (checked before timing);
//! - the cell parser as the reader runs it (`magfix_cli::input::parse_number`:
//!   trim, fast-float2 for finite numbers, std's parser for the rest)
//!   against `lexical-core`, `fast-float2` alone and std's `str::parse`, on
//!   cells as survey files have them (accelerations to 6–8 decimals, nT to
//!   1–3, depths to 2, and 2 % exponents and 17-digit cells); all four give
//!   the same f64 bits for every cell (checked before timing).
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

/// Cells like a survey file's, with the text of every one.
fn cells() -> Vec<String> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..10_000)
        .map(|i| match i % 50 {
            // The forms the fast path hands to std.
            0 => format!("{:e}", 60_000.0 * next()),
            25 => format!("{:.17}", next()),
            k if k % 7 == 0 => format!("{:.2}", 4_000.0 * next()),
            k if k % 2 == 0 => {
                let d = 6 + (k % 3);
                format!("{:.d$}", 2.0 * next() - 1.0)
            }
            k => {
                let d = 1 + (k % 3);
                format!("{:.d$}", 120_000.0 * next() - 60_000.0)
            }
        })
        .collect()
}

fn parse(c: &mut Criterion) {
    let cells = cells();
    let bytes: Vec<&[u8]> = cells.iter().map(|s| s.as_bytes()).collect();
    for (s, b) in cells.iter().zip(&bytes) {
        let std_ = s.parse::<f64>().unwrap().to_bits();
        let ours = magfix_cli::input::parse_number(b, 2, "x", 1)
            .unwrap()
            .to_bits();
        let lex = lexical_core::parse::<f64>(b).unwrap().to_bits();
        let ff = fast_float2::parse::<f64, _>(b).unwrap().to_bits();
        assert_eq!(
            (ours, lex, ff),
            (std_, std_, std_),
            "the parsers differ on {s:?}"
        );
    }
    let mut g = c.benchmark_group("parse_cell");
    g.throughput(Throughput::Elements(bytes.len() as u64));
    g.bench_function("magfix_parse_number", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &cell in black_box(&bytes) {
                sum += magfix_cli::input::parse_number(cell, 2, "x", 1).unwrap_or(0.0);
            }
            black_box(sum)
        })
    });
    g.bench_function("lexical_core", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &cell in black_box(&bytes) {
                sum += lexical_core::parse::<f64>(cell).unwrap_or(0.0);
            }
            black_box(sum)
        })
    });
    g.bench_function("fast_float2", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &cell in black_box(&bytes) {
                sum += fast_float2::parse::<f64, _>(cell).unwrap_or(0.0);
            }
            black_box(sum)
        })
    });
    g.bench_function("std_parse", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &cell in black_box(&bytes) {
                sum += std::str::from_utf8(cell)
                    .ok()
                    .and_then(|s| s.parse::<f64>().ok())
                    .unwrap_or(0.0);
            }
            black_box(sum)
        })
    });
    g.finish();
}

criterion_group!(benches, format, parse);
criterion_main!(benches);
