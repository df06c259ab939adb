//! OpenFAST text output (`.out`).
//!
//! Layout (OpenFAST `FAST_Subs.f90`, read by weio's `FASTOutputFile`): free header
//! lines, then a line whose first word is `Time` holding the channel names, a line of
//! units in parentheses, and one whitespace-separated row per sample. As weio does,
//! blank lines and lines starting with `This` after the header are skipped.
//!
//! The writer puts six header lines before the names (so fixed-position readers such
//! as openfast_io's `load_ascii_output` find names on line 7 and units on line 8),
//! separates columns by tabs, and writes each value in the shortest form that reads
//! back exactly.

use std::fmt::Write as _;
use std::path::Path;

use super::bytes;
use super::outb::{self, strip_parens};
use super::record::{Channel, Record};
use super::text::{format_number, parse_number};
use super::time_column::{self, Printed};
use super::IoError;

/// Reads an OpenFAST text output file. A file that is not text (some tools write
/// binary output as `.out`) is read as binary output.
pub fn read_out(path: &Path) -> Result<Record, IoError> {
    let raw = bytes::read_all(path)?;
    if raw.iter().take(64).any(|&b| b == 0) {
        return outb::parse_outb(&raw, path).map(|(r, _)| r);
    }
    let text = String::from_utf8_lossy(&raw);
    parse_out(&text, path)
}

/// Parses the text of an OpenFAST `.out` file.
pub fn parse_out(text: &str, path: &Path) -> Result<Record, IoError> {
    let mut lines = text.lines().enumerate();
    let mut names: Option<(usize, Vec<String>)> = None;
    let mut last = 0;
    for (i, line) in lines.by_ref() {
        last = i + 1;
        let mut words = line.split_whitespace();
        if words.next().is_some_and(|w| w.eq_ignore_ascii_case("time")) {
            names = Some((i + 1, line.split_whitespace().map(String::from).collect()));
            break;
        }
    }
    let (names_line, names) = names.ok_or_else(|| IoError::BadTextHeader {
        path: path.to_path_buf(),
        line: last,
        message: "no line of channel names starting with \"Time\"".into(),
    })?;
    let (units_line, units) = match lines.next() {
        Some((i, l)) => (
            i + 1,
            l.split_whitespace()
                .map(|u| strip_parens(u).to_string())
                .collect::<Vec<_>>(),
        ),
        None => {
            return Err(IoError::BadTextHeader {
                path: path.to_path_buf(),
                line: names_line + 1,
                message: "missing the line of units after the channel names".into(),
            })
        }
    };
    if units.len() != names.len() {
        return Err(IoError::BadTextHeader {
            path: path.to_path_buf(),
            line: units_line,
            message: format!(
                "{} units for {} channel names on line {names_line}",
                units.len(),
                names.len()
            ),
        });
    }
    let n = names.len();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut printed_time = Vec::new();
    for (i, line) in lines {
        let t = line.trim();
        if t.is_empty() || t.starts_with("This") {
            continue;
        }
        let mut count = 0;
        for (j, w) in t.split_whitespace().enumerate() {
            if j >= n {
                count = t.split_whitespace().count();
                break;
            }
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
            count = j + 1;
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
    let mut rec = build_record(path, names, units, cols, units_line)?;
    time_column::regularise(&mut rec, &printed_time);
    Ok(rec)
}

/// Assembles a record from columns whose first is time.
pub(crate) fn build_record(
    path: &Path,
    names: Vec<String>,
    units: Vec<String>,
    mut cols: Vec<Vec<f64>>,
    header_line: usize,
) -> Result<Record, IoError> {
    if cols.is_empty() || cols[0].is_empty() {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    if !names[0].eq_ignore_ascii_case("time") {
        return Err(IoError::BadTextHeader {
            path: path.to_path_buf(),
            line: header_line,
            message: format!("first column must be Time, found {:?}", names[0]),
        });
    }
    if !matches!(units[0].as_str(), "s" | "sec" | "") {
        return Err(IoError::BadTextHeader {
            path: path.to_path_buf(),
            line: header_line,
            message: format!("time unit must be s, found {:?}", units[0]),
        });
    }
    let time_s = cols.remove(0);
    let channels = names
        .into_iter()
        .zip(units)
        .skip(1)
        .zip(cols)
        .map(|((name, unit), values)| Channel { name, unit, values })
        .collect();
    Ok(Record {
        path: path.to_path_buf(),
        time_s,
        channels,
    })
}

/// Writes `record` as an OpenFAST text output file.
pub fn write_out(record: &Record, path: &Path) -> Result<(), IoError> {
    let text = format_out(record, path)?;
    std::fs::write(path, text).map_err(|e| IoError::os(path, e))
}

fn format_out(record: &Record, path: &Path) -> Result<String, IoError> {
    record.check_lengths()?;
    for c in &record.channels {
        let spaced = |s: &str| s.chars().any(char::is_whitespace);
        if c.name.is_empty() || spaced(&c.name) || spaced(&c.unit) {
            return Err(IoError::Unwritable {
                path: path.to_path_buf(),
                reason: format!(
                    "channel {:?} [{}]: names must be non-empty and names and units free of white space",
                    c.name, c.unit
                ),
            });
        }
    }
    let mut out = String::with_capacity(32 * (record.channels.len() + 1) * (record.len() + 8));
    out.push('\n');
    let _ = writeln!(
        out,
        "Predictions were generated by towerwse {}",
        env!("CARGO_PKG_VERSION")
    );
    out.push_str(" written in the OpenFAST text output layout\n\n");
    let _ = writeln!(out, "Description: record from {}", record.path.display());
    out.push('\n');
    out.push_str("Time");
    for c in &record.channels {
        let _ = write!(out, "\t{}", c.name);
    }
    out.push_str("\n(s)");
    for c in &record.channels {
        let _ = write!(out, "\t({})", c.unit);
    }
    out.push('\n');
    for k in 0..record.len() {
        let _ = write!(out, "{:>10}", format_number(record.time_s[k]));
        for c in &record.channels {
            let _ = write!(out, "\t{:>12}", format_number(c.values[k]));
        }
        out.push('\n');
    }
    Ok(out)
}
