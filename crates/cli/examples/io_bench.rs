//! Times the stages of `magfix correct --method none` on one file, single
//! threaded: parse (CSV to typed records), correct, format, write.
//!
//! ```text
//! cargo run --release -p magfix-cli --example io_bench -- IN.csv [OUT.csv]
//! ```

use magfix::{CorrectOptions, Method};
use magfix_cli::input::{DEFAULT_BATCH_BYTES, Mode, ReadOptions, SurveyReader};
use magfix_cli::run::{correct_batch, format_batch};
use std::io::Write;
use std::time::{Duration, Instant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let input = args.get(1).ok_or("usage: io_bench IN.csv [OUT.csv]")?;
    let out_path = args.get(2).map_or("/dev/null", String::as_str);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let opts = CorrectOptions {
            method: Method::None,
            ..CorrectOptions::default()
        };
        let mode = Mode::Stream {
            batch_bytes: DEFAULT_BATCH_BYTES,
            first_batch_bytes: DEFAULT_BATCH_BYTES,
        };
        let mut out = std::fs::File::create(out_path)?;
        let (mut t_parse, mut t_correct, mut t_format, mut t_write) = (
            Duration::ZERO,
            Duration::ZERO,
            Duration::ZERO,
            Duration::ZERO,
        );
        let (mut rows, mut bytes_in, mut bytes_out) = (0usize, 0usize, 0usize);
        let t = Instant::now();
        let mut reader = SurveyReader::new(
            std::fs::File::open(input)?,
            ReadOptions {
                mode,
                ..ReadOptions::default()
            },
        )?;
        t_parse += t.elapsed();
        loop {
            let t = Instant::now();
            let Some(batch) = reader.next_batch()? else {
                break;
            };
            t_parse += t.elapsed();
            rows += batch.len();
            bytes_in += (0..batch.len())
                .map(|i| batch.raw_row(i).len() + 1)
                .sum::<usize>();
            let t = Instant::now();
            let outcomes = correct_batch(&batch, &opts)?;
            t_correct += t.elapsed();
            let t = Instant::now();
            let chunks = format_batch(&batch, &outcomes, b',', false).expect("finite rows");
            t_format += t.elapsed();
            let t = Instant::now();
            for c in &chunks {
                bytes_out += c.len();
                out.write_all(c)?;
            }
            t_write += t.elapsed();
        }
        let mb = |b: usize, d: Duration| b as f64 / 1e6 / d.as_secs_f64();
        println!(
            "rows {rows}, input {:.1} MB, output {:.1} MB",
            bytes_in as f64 / 1e6,
            bytes_out as f64 / 1e6
        );
        println!(
            "parse   {:>7.3} s  {:>6.1} MB/s  {:>6.0} ns/row",
            t_parse.as_secs_f64(),
            mb(bytes_in, t_parse),
            t_parse.as_nanos() as f64 / rows as f64
        );
        println!(
            "correct {:>7.3} s  {:>6.0} ns/row",
            t_correct.as_secs_f64(),
            t_correct.as_nanos() as f64 / rows as f64
        );
        println!(
            "format  {:>7.3} s  {:>6.1} MB/s  {:>6.0} ns/row",
            t_format.as_secs_f64(),
            mb(bytes_out, t_format),
            t_format.as_nanos() as f64 / rows as f64
        );
        println!(
            "write   {:>7.3} s  {:>6.1} MB/s",
            t_write.as_secs_f64(),
            mb(bytes_out, t_write)
        );
        Ok(())
    })
    .map_err(|e| e as Box<dyn std::error::Error>)?;
    Ok(())
}
