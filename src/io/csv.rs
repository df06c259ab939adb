//! CSV records: a header row `Name [unit]`, time in the first column, one row per
//! sample, comma-separated; `.csv.gz` is the same, gzip-compressed.

use std::fmt::Write as _;
use std::io::{Read, Write};
use std::path::Path;

use super::bytes;
use super::out_text::build_record;
use super::record::Record;
use super::text::{format_number, parse_number};
use super::time_column::{self, Printed};
use super::IoError;

fn is_gz(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"))
}

/// Reads a CSV (or gzip-compressed CSV) record.
pub fn read_csv(path: &Path) -> Result<Record, IoError> {
    let raw = bytes::read_all(path)?;
    let text = if is_gz(path) {
        let mut s = String::new();
        flate2::read::GzDecoder::new(&raw[..])
            .read_to_string(&mut s)
            .map_err(|e| IoError::os(path, e))?;
        s
    } else {
        String::from_utf8(raw).map_err(|e| {
            IoError::os(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidData, e),
            )
        })?
    };
    parse_csv(&text, path)
}

/// Splits a header cell `Name [unit]` into name and unit (unit empty if absent).
fn split_header(cell: &str) -> (String, String) {
    let cell = cell.trim().trim_matches('"').trim();
    if let Some(open) = cell.rfind('[') {
        if let Some(inner) = cell[open + 1..].strip_suffix(']') {
            let name = cell[..open].trim().trim_end_matches('_').trim();
            return (name.to_string(), inner.trim().to_string());
        }
    }
    (cell.to_string(), String::new())
}

/// Parses CSV text.
pub fn parse_csv(text: &str, path: &Path) -> Result<Record, IoError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (hline, header) = lines.next().ok_or_else(|| IoError::Empty {
        path: path.to_path_buf(),
    })?;
    let (names, units): (Vec<String>, Vec<String>) = header.split(',').map(split_header).unzip();
    let n = names.len();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut printed_time = Vec::new();
    for (i, line) in lines {
        let mut count = 0;
        for (j, cell) in line.split(',').enumerate() {
            count = j + 1;
            if j >= n {
                continue;
            }
            let w = cell.trim().trim_matches('"');
            let v = parse_number(w).ok_or_else(|| IoError::BadNumber {
                path: path.to_path_buf(),
                line: i + 1,
                column: j + 1,
                channel: names[j].clone(),
                text: w.to_string(),
            })?;
            if j == 0 {
                printed_time.push(Printed::of(w));
            }
            cols[j].push(v);
        }
        if count != n {
            return Err(IoError::RowLength {
                path: path.to_path_buf(),
                line: i + 1,
                expected: n,
                found: count,
            });
        }
    }
    let mut rec = build_record(path, names, units, cols, hline + 1)?;
    time_column::regularise(&mut rec, &printed_time);
    Ok(rec)
}

/// Writes `record` as CSV with a `Name [unit]` header (`Time [s]` first); gzip-compressed
/// when the path ends in `.gz`. Values are written in the shortest form that reads back exactly.
pub fn write_csv(record: &Record, path: &Path) -> Result<(), IoError> {
    record.check_lengths()?;
    for c in &record.channels {
        if c.name.is_empty() || c.name.contains([',', '[', ']', '"']) || c.unit.contains([',', ']'])
        {
            return Err(IoError::Unwritable {
                path: path.to_path_buf(),
                reason: format!(
                    "channel {:?} [{}] cannot be a CSV header cell",
                    c.name, c.unit
                ),
            });
        }
    }
    let mut out = String::with_capacity(20 * (record.channels.len() + 1) * (record.len() + 1));
    out.push_str("Time [s]");
    for c in &record.channels {
        let _ = write!(out, ",{} [{}]", c.name, c.unit);
    }
    out.push('\n');
    for k in 0..record.len() {
        out.push_str(&format_number(record.time_s[k]));
        for c in &record.channels {
            out.push(',');
            out.push_str(&format_number(c.values[k]));
        }
        out.push('\n');
    }
    let io = |e| IoError::os(path, e);
    if is_gz(path) {
        let f = std::fs::File::create(path).map_err(io)?;
        let mut gz = flate2::write::GzEncoder::new(f, flate2::Compression::default());
        gz.write_all(out.as_bytes()).map_err(io)?;
        gz.finish().map_err(io)?;
        Ok(())
    } else {
        std::fs::write(path, out).map_err(io)
    }
}
