//! The text readers on small hand-made files.

use std::path::Path;

use crate::io::{parse_csv, parse_out, IoError, Record};

const SMALL_OUT: &str = "
Predictions were generated on 14-Dec-2026 at 16:57:10 using OpenFAST, compiled as a 64-bit application
 linked with  NWTC Subroutine Library; ElastoDyn; InflowWind; AeroDyn; ServoDyn

Description from the FAST input file: hand-made test

Time\tWind1VelX\tRotSpeed\tRotThrust\tTTDspFA
(s)\t(m/s)\t(rpm)\t(kN)\t(m)
  0.0000\t  1.200E+01\t  1.210E+01\t  7.113E+01\t  0.000E+00
  0.0125\t  1.207E+01\t  1.211E+01\t  6.969E+01\t -5.186E-06
  0.0250\t  1.215E+01\t  1.212E+01\t  6.800E+01\t  1.5-100

This output file was closed at the end.
";

#[test]
fn reads_a_hand_made_out_file() {
    let r = parse_out(SMALL_OUT, Path::new("small.out")).unwrap();
    assert_eq!(r.time_s, vec![0.0, 0.0125, 0.025]);
    let names: Vec<&str> = r.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Wind1VelX", "RotSpeed", "RotThrust", "TTDspFA"]);
    let units: Vec<&str> = r.channels.iter().map(|c| c.unit.as_str()).collect();
    assert_eq!(units, ["m/s", "rpm", "kN", "m"]);
    assert_eq!(
        r.channel("rotthrust").unwrap().values,
        vec![71.13, 69.69, 68.0]
    );
    // Fortran's exponent without E.
    assert_eq!(r.channels[3].values[2], 1.5e-100);
    assert_eq!(r.channels[3].values[1], -5.186e-6);
}

#[test]
fn out_errors_name_line_and_channel() {
    let bad = SMALL_OUT.replace("6.969E+01", "******");
    let e = parse_out(&bad, Path::new("bad.out")).unwrap_err();
    match &e {
        IoError::BadNumber {
            line,
            column,
            channel,
            ..
        } => assert_eq!((*line, *column, channel.as_str()), (10, 4, "RotThrust")),
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("bad.out"), "{e}");
    let short = SMALL_OUT.replace("\t  1.215E+01", "");
    let e = parse_out(&short, Path::new("short.out")).unwrap_err();
    assert!(
        matches!(
            e,
            IoError::RowLength {
                line: 11,
                expected: 5,
                found: 4,
                ..
            }
        ),
        "{e}"
    );
    let no_header = "just\nsome\ntext\n";
    assert!(matches!(
        parse_out(no_header, Path::new("x.out")),
        Err(IoError::BadTextHeader { .. })
    ));
    let units_mismatch = SMALL_OUT.replace("\t(m)\n", "\n");
    assert!(matches!(
        parse_out(&units_mismatch, Path::new("x.out")),
        Err(IoError::BadTextHeader { line: 8, .. })
    ));
}

#[test]
fn reads_csv_and_refuses_bad_ones() {
    let text = "Time [s],RotSpeed [rpm],BldPitch1 [deg]\n0,12.1,0\n0.05,12.2,1.5\n";
    let r = parse_csv(text, Path::new("a.csv")).unwrap();
    assert_eq!(r.time_s, vec![0.0, 0.05]);
    assert_eq!(r.channels[1].name, "BldPitch1");
    assert_eq!(r.channels[1].unit, "deg");
    assert_eq!(r.channels[1].values, vec![0.0, 1.5]);

    let e = parse_csv("Time [s],A [m]\n0,1\n0.1,x\n", Path::new("b.csv")).unwrap_err();
    assert!(
        matches!(&e, IoError::BadNumber { line: 3, column: 2, channel, .. } if channel == "A"),
        "{e}"
    );
    let e = parse_csv("Time [s],A [m]\n0,1,2\n", Path::new("c.csv")).unwrap_err();
    assert!(matches!(e, IoError::RowLength { line: 2, .. }), "{e}");
    let e = parse_csv("A [m],Time [s]\n0,1\n", Path::new("d.csv")).unwrap_err();
    assert!(e.to_string().contains("first column must be Time"), "{e}");
    let e = parse_csv("Time [ms],A [m]\n0,1\n", Path::new("e.csv")).unwrap_err();
    assert!(e.to_string().contains("time unit"), "{e}");
    let e = parse_csv("Time [s],A [m]\n", Path::new("f.csv")).unwrap_err();
    assert!(matches!(e, IoError::Empty { .. }), "{e}");
}

#[test]
fn extension_dispatch() {
    let e = Record::read("data.xlsx").unwrap_err();
    assert!(matches!(e, IoError::UnknownFormat { .. }), "{e}");
    let e = Record::read("/nonexistent/file.outb").unwrap_err();
    assert!(matches!(e, IoError::Os { .. }), "{e}");
}

/// `%g`-style text of `t` with 6 significant digits (trailing zeros dropped).
fn g6(t: f64) -> String {
    let e = t.abs().log10().floor() as usize;
    let s = format!("{:.*}", 5usize.saturating_sub(e), t);
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[test]
fn csv_time_rounded_to_six_digits_reads_as_uniform() {
    // 60 s to 110 s at 80 Hz, time printed with 6 significant digits: 60, 60.0125, ...,
    // 100.013, ... The printed steps differ by up to 1e-3 s, yet agree with 0.0125 s.
    let mut text = String::from("Time [s],TTDspFA [m]\n");
    for k in 0..=4000 {
        let t = 60.0 + 0.0125 * k as f64;
        text.push_str(&format!("{},{}\n", g6(t), 0.1 + 1e-3 * k as f64));
    }
    assert!(text.contains("\n100.013,"));
    let r = parse_csv(&text, Path::new("g6.csv")).unwrap();
    assert_eq!(r.dt().unwrap(), 0.0125, "the step used");
    assert_eq!(r.time_s[0], 60.0);
    assert!((r.time_s[4000] - 110.0).abs() < 1e-12);
    // A step that is off by more than the printed precision is still refused, naming
    // the row.
    let mut bad = String::from("Time [s],TTDspFA [m]\n");
    for k in 0..=4000 {
        let t = 60.0 + 0.0125 * k as f64 + if k == 3600 { 0.003 } else { 0.0 };
        bad.push_str(&format!("{},0\n", g6(t)));
    }
    let e = parse_csv(&bad, Path::new("bad.csv"))
        .unwrap()
        .dt()
        .unwrap_err();
    assert!(matches!(e, IoError::NonUniformTime { .. }), "{e}");
    assert!(e.to_string().contains("bad.csv"), "{e}");
}
