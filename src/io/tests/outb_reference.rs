//! `.outb` decoding against the reference CSVs decoded by three independent readers.

use std::io::Read;
use std::path::Path;

use super::support::{fmt_g, reference};
use crate::io::{parse_outb, OutbFormat, Record};

/// Compares a record with a CSV (`Name [unit]` header) cell by cell, formatting each
/// decoded value as the CSV printed it: `%.{digits}g`, except a time column printed
/// with six fixed decimals. Returns the number of cells compared.
fn assert_matches_csv(rec: &Record, csv: &str, digits: usize, what: &str) -> usize {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header.len(), rec.channels.len() + 1, "{what}: column count");
    assert_eq!(header[0], "Time [s]", "{what}: time header");
    for (h, c) in header[1..].iter().zip(&rec.channels) {
        assert_eq!(*h, format!("{} [{}]", c.name, c.unit), "{what}: header");
    }
    let rows: Vec<&str> = lines.filter(|l| !l.is_empty()).collect();
    assert_eq!(rows.len(), rec.len(), "{what}: row count");
    let first_time = rows[0].split(',').next().expect("time");
    let fixed6 = first_time
        .split_once('.')
        .is_some_and(|(_, d)| d.len() == 6);
    let mut n = 0;
    let mut bad = Vec::new();
    for (k, row) in rows.iter().enumerate() {
        for (j, cell) in row.split(',').enumerate() {
            let v = if j == 0 {
                rec.time_s[k]
            } else {
                rec.channels[j - 1].values[k]
            };
            let mine = if j == 0 && fixed6 {
                format!("{v:.6}")
            } else {
                fmt_g(v, digits)
            };
            if mine != cell && bad.len() < 10 {
                bad.push(format!("row {k} col {j}: csv {cell} mine {mine} ({v:e})"));
            }
            n += 1;
        }
    }
    assert!(bad.is_empty(), "{what}: mismatches:\n{}", bad.join("\n"));
    n
}

#[test]
fn rtest_outb_files_match_their_csv_exactly() {
    let refdir = reference();
    let mut cases = 0;
    for entry in std::fs::read_dir(refdir.join("r-test-outputs")).expect("r-test-outputs") {
        let dir = entry.expect("entry").path();
        let case = dir.file_name().unwrap().to_string_lossy().to_string();
        let csv = dir.join("output.csv");
        let outb = refdir
            .join("raw/r-test-5/glue-codes/openfast")
            .join(&case)
            .join(format!("{case}.outb"));
        if !csv.is_file() || !outb.is_file() {
            continue;
        }
        let bytes = std::fs::read(&outb).unwrap();
        let (rec, info) = parse_outb(&bytes, &outb).unwrap();
        assert_eq!(info.format, OutbFormat::ChanLenIn, "{case}");
        assert!(
            info.description.contains("OpenFAST"),
            "{case}: {}",
            info.description
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let n = assert_matches_csv(&rec, &text, 7, &case);
        assert!(n > 5_000, "{case}: only {n} values");
        // The time step agrees with the file's stored increment.
        assert!(rec.dt().is_ok(), "{case}");
        cases += 1;
    }
    assert_eq!(cases, 6, "expected the six converted r-test cases");
}

#[test]
fn openfast_run_fileid3_matches_csv_gz() {
    let dir = reference().join("openfast-runs/NREL5MW/U14_B_s1003");
    let outb = dir.join("U14_B_s1003.outb");
    let bytes = std::fs::read(&outb).unwrap();
    let (rec, info) = parse_outb(&bytes, &outb).unwrap();
    assert_eq!(info.format, OutbFormat::NoCompressWithoutTime);
    assert_eq!(rec.len(), 52801);
    assert_eq!(rec.channels.len(), 45, "Time plus 45 channels");
    let mut gz = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(dir.join("output.csv.gz")).unwrap())
        .read_to_string(&mut gz)
        .unwrap();
    assert_matches_csv(&rec, &gz, 6, "U14_B_s1003");
    assert!((rec.dt().unwrap() - 0.0125).abs() < 1e-15);
    assert!((rec.time_s[rec.len() - 1] - 660.0).abs() < 1e-9);
}

#[test]
fn writer_reproduces_openfast_quantisation() {
    // Decoding an OpenFAST FileID 4 file and re-encoding it with the writer gives the
    // same packed integers: the writer quantises as WrBinFAST does. Channels whose
    // stored packed values do not span the full i16 range had their scale set by
    // data not in the file (the solver diagnostic ConvError here) and are skipped.
    let refdir = reference();
    let case = "WP_VSP_WTurb_PitchFail";
    let outb = refdir
        .join("raw/r-test-5/glue-codes/openfast")
        .join(case)
        .join(format!("{case}.outb"));
    let original = std::fs::read(&outb).unwrap();
    let (rec, _) = parse_outb(&original, &outb).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("copy.outb");
    crate::io::write_outb(&rec, &out, OutbFormat::ChanLenIn).unwrap();
    let copy = std::fs::read(&out).unwrap();
    let (nc, nt) = (rec.channels.len(), rec.len());
    let packed = |b: &[u8]| -> Vec<i16> {
        b[b.len() - 2 * nc * nt..]
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect()
    };
    let (a, b) = (packed(&original), packed(&copy));
    let mut checked = 0;
    for ic in 0..nc {
        let col = |v: &[i16]| (0..nt).map(|k| v[k * nc + ic]).collect::<Vec<_>>();
        let (ca, cb) = (col(&a), col(&b));
        let full = ca.iter().min() == Some(&i16::MIN) && ca.iter().max() == Some(&i16::MAX);
        let constant = ca.iter().all(|&p| p == ca[0]);
        if full || constant {
            assert_eq!(ca, cb, "{}", rec.channels[ic].name);
            checked += 1;
        }
    }
    assert!(
        checked >= nc - 1,
        "only {checked} of {nc} channels comparable"
    );
    let (back, _) = parse_outb(&copy, Path::new("copy.outb")).unwrap();
    assert_eq!(back.time_s, rec.time_s);
}
