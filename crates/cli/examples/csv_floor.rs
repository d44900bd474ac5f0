//! The csv-crate floor that `magfix correct` is measured against: read every
//! record of a CSV with a reused `ByteRecord` and write it back with 16 added
//! fields of the width magfix writes (no numerics, no number parsing).
//!
//! ```text
//! cargo run --release -p magfix-cli --example csv_floor -- IN.csv OUT.csv
//! ```

//! `benches/cli_1m.rs` of this crate runs [`floor`] in the same criterion
//! run as the `magfix correct` commands.

use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(input), Some(output)) = (args.get(1), args.get(2)) else {
        return Err("usage: csv_floor IN.csv OUT.csv".into());
    };
    let t = Instant::now();
    let n = floor(input.as_ref(), output.as_ref())?;
    eprintln!("{n} records in {:.3} s", t.elapsed().as_secs_f64());
    Ok(())
}

/// Reads every record of `input` and writes it to `output` with 16 added
/// fields (`azi_sigma_deg` empty, as for the default method on a rotation test); returns the number of records (the header included).
pub fn floor(input: &Path, output: &Path) -> Result<usize, Box<dyn std::error::Error>> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(input)?;
    let mut wtr = csv::WriterBuilder::new()
        .buffer_capacity(1 << 20)
        .from_path(output)?;
    let mut rec = csv::ByteRecord::new();
    let extra: [&[u8]; 16] = [
        b"30.000184",
        b"29.928941",
        b"29.928941",
        b"",
        b"",
        b"359.908353",
        b"10765.901",
        b"-6723.887",
        b"49039.441",
        b"0.999657",
        b"50655.523",
        b"64.814357",
        b"false",
        b"",
        b"b_total",
        b"",
    ];
    let mut n = 0usize;
    while rdr.read_byte_record(&mut rec)? {
        for e in extra {
            rec.push_field(e);
        }
        wtr.write_byte_record(&rec)?;
        n += 1;
    }
    wtr.flush()?;
    Ok(n)
}
