//! Convert a record (OpenFAST `.out`, `.outb`, or CSV) to CSV with `Name [unit]` headers,
//! for looking at it with other tools:
//!
//! ```sh
//! cargo run --release --example to_csv -- run.outb run.csv
//! ```

use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        return Err("usage: to_csv INPUT(.out|.outb|.csv) OUTPUT.csv".into());
    };
    let record = towerwse::io::Record::read(Path::new(input))?;
    towerwse::io::write_csv(&record, Path::new(output))?;
    println!(
        "wrote {output}: {} channels, {} samples",
        record.channels.len(),
        record.time_s.len()
    );
    Ok(())
}
