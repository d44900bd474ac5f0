//! Times the survey reader alone: `SurveyReader::next_batch` over a file,
//! several times, and prints the best time and a digest of everything read
//! (values bit for bit, stations, groups, lines, raw rows) so that two builds
//! of the reader can be compared.
//!
//! ```text
//! cargo run --release -p magfix-cli --example read_bench -- IN.csv [RUNS] [whole]
//! ```

use magfix_cli::input::{
    DEFAULT_BATCH_BYTES, InputError, Mode, REREADABLE_FIRST_BATCH_BYTES, ReadOptions, SurveyReader,
};
use std::time::Instant;

/// FNV-1a, 64 bit: deterministic and dependency free.
struct Digest(u64);

impl Digest {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
}

fn read(path: &str, mode: Mode, digest: bool) -> Result<(usize, u64), InputError> {
    let mut reader = SurveyReader::new(
        std::fs::File::open(path)?,
        ReadOptions {
            mode,
            ..ReadOptions::default()
        },
    )?;
    let mut d = Digest(0xcbf2_9ce4_8422_2325);
    let mut rows = 0;
    while let Some(batch) = reader.next_batch()? {
        rows += batch.len();
        if digest {
            d.u64(batch.first_row as u64);
            for i in 0..batch.len() {
                d.bytes(batch.raw_row(i));
                d.u64(batch.line(i));
                let (g, k) = batch.row_group(i);
                d.u64(g as u64);
                d.u64(k as u64);
            }
            for g in &batch.groups {
                d.bytes(g.label.as_bytes());
                for s in &g.stations {
                    d.bytes(s.as_bytes());
                }
                for r in &g.records {
                    d.u64(r.row as u64);
                    d.u64(r.station.map_or(u64::MAX, u64::from));
                    d.u64(r.md.map_or(u64::MAX, f64::to_bits));
                    for v in [
                        r.sample.g.x,
                        r.sample.g.y,
                        r.sample.g.z,
                        r.sample.b.x,
                        r.sample.b.y,
                        r.sample.b.z,
                    ] {
                        d.u64(v.to_bits());
                    }
                }
            }
        }
        reader.recycle(batch);
    }
    Ok((rows, d.0))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: read_bench IN.csv [RUNS] [whole]")?;
    let runs: usize = args.get(2).map_or(Ok(5), |s| s.parse())?;
    let mode = if args.get(3).is_some_and(|s| s == "whole") {
        Mode::Whole
    } else {
        Mode::Stream {
            batch_bytes: DEFAULT_BATCH_BYTES,
            first_batch_bytes: REREADABLE_FIRST_BATCH_BYTES,
        }
    };
    let (rows, digest) = read(path, mode, true)?;
    let mut best = f64::INFINITY;
    for _ in 0..runs {
        let t = Instant::now();
        read(path, mode, false)?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("{rows} rows, best of {runs}: {best:.4} s, digest {digest:016x}");
    Ok(())
}
