//! Writers read back by the readers.

use std::f64::consts::PI;

use crate::io::{read_outb, write_csv, write_out, write_outb, Channel, OutbFormat, Record};

/// A record with awkward values: tiny, huge, negative, constant channel.
fn sample_record(n: usize, dt: f64, extreme: bool) -> Record {
    let t: Vec<f64> = (0..n).map(|k| 10.0 + k as f64 * dt).collect();
    let ch = |name: &str, unit: &str, f: &dyn Fn(f64) -> f64| Channel {
        name: name.into(),
        unit: unit.into(),
        values: t.iter().map(|&x| f(x)).collect(),
    };
    let mut channels = vec![
        ch("RtAeroFxh", "N", &|x| 4.5e5 + 1.1e5 * (0.3 * x).sin()),
        ch("TTDspFA", "m", &|x| {
            0.25 + 0.06 * (2.0 * PI * 0.33 * x).cos()
        }),
        ch("RotSpeed", "rpm", &|x| 12.1 + 1e-7 * x),
        ch("Const", "deg", &|_| -3.25),
    ];
    if extreme {
        channels.push(ch("Tiny", "-", &|x| 1e-300 * x));
        channels.push(ch("Huge", "kW", &|x| -1e200 * x));
    }
    Record::new(t.clone(), channels).unwrap()
}

#[test]
fn out_text_round_trip_is_exact() {
    let rec = sample_record(200, 0.0125, true);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("r.out");
    write_out(&rec, &p).unwrap();
    let back = Record::read(&p).unwrap();
    assert_eq!(back.time_s, rec.time_s);
    assert_eq!(back.channels, rec.channels);
    // Names on line 7 and units on line 8, as fixed-position readers expect.
    let text = std::fs::read_to_string(&p).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[6].starts_with("Time\tRtAeroFxh"), "{}", lines[6]);
    assert!(lines[7].starts_with("(s)\t(N)\t(m)"), "{}", lines[7]);
}

#[test]
fn csv_round_trip_is_exact_plain_and_gzip() {
    let rec = sample_record(150, 0.05, true);
    let dir = tempfile::tempdir().unwrap();
    for name in ["r.csv", "r.csv.gz"] {
        let p = dir.path().join(name);
        write_csv(&rec, &p).unwrap();
        let back = Record::read(&p).unwrap();
        assert_eq!(back.time_s, rec.time_s, "{name}");
        assert_eq!(back.channels, rec.channels, "{name}");
    }
    let head = std::fs::read_to_string(dir.path().join("r.csv")).unwrap();
    assert!(head.starts_with("Time [s],RtAeroFxh [N],TTDspFA [m],RotSpeed [rpm]"));
}

#[test]
fn outb_round_trip_all_file_ids() {
    let rec = sample_record(400, 0.0125, false);
    let dir = tempfile::tempdir().unwrap();
    let short = |r: &Record| {
        // FileID 1-3 hold names of at most 10 characters: all sample names fit.
        r.channels.iter().all(|c| c.name.len() <= 10)
    };
    assert!(short(&rec));
    for format in [
        OutbFormat::WithTime,
        OutbFormat::WithoutTime,
        OutbFormat::NoCompressWithoutTime,
        OutbFormat::ChanLenIn,
    ] {
        let p = dir.path().join(format!("r{}.outb", format.file_id()));
        write_outb(&rec, &p, format).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(i16::from_le_bytes([bytes[0], bytes[1]]), format.file_id());
        let back = read_outb(&p).unwrap();
        assert_eq!(back.len(), rec.len());
        for (a, b) in back.channels.iter().zip(&rec.channels) {
            assert_eq!((&a.name, &a.unit), (&b.name, &b.unit));
            let lo = b.values.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = b.values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            // Quantisation step (max-min)/65535; half of it plus single-precision slack.
            let tol = if format == OutbFormat::NoCompressWithoutTime {
                0.0
            } else {
                0.5 * (hi - lo) / 65535.0 * 1.01 + 1e-6 * hi.abs().max(lo.abs())
            };
            for (x, y) in a.values.iter().zip(&b.values) {
                assert!(
                    (x - y).abs() <= tol,
                    "FileID {} {}: {x} vs {y} (tol {tol})",
                    format.file_id(),
                    a.name
                );
            }
        }
        let t_tol = match format {
            // 32-bit packed time over ±65536: step (t_max - t_min)/131071.
            OutbFormat::WithTime => 0.5 * (rec.time_s[399] - rec.time_s[0]) / 131071.0 * 1.01,
            _ => 1e-12,
        };
        for (x, y) in back.time_s.iter().zip(&rec.time_s) {
            assert!(
                (x - y).abs() <= t_tol,
                "FileID {}: t {x} vs {y}",
                format.file_id()
            );
        }
    }
}

#[test]
fn outb_writer_refuses_what_it_cannot_store() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.outb");
    // Ranges beyond single precision cannot be packed, but FileID 3 stores them.
    let extreme = sample_record(10, 0.1, true);
    let e = write_outb(&extreme, &p, OutbFormat::ChanLenIn).unwrap_err();
    assert!(e.to_string().contains("Tiny"), "{e}");
    write_outb(&extreme, &p, OutbFormat::NoCompressWithoutTime).unwrap();
    assert_eq!(read_outb(&p).unwrap().channels, extreme.channels);
    let mut nan = sample_record(10, 0.1, false);
    nan.channels[1].values[3] = f64::NAN;
    let e = write_outb(&nan, &p, OutbFormat::WithoutTime).unwrap_err();
    assert!(
        e.to_string().contains("TTDspFA") && e.to_string().contains("row 3"),
        "{e}"
    );

    let mut rec = sample_record(10, 0.1, false);
    rec.channels[0].name = "AVeryLongChannelName".into();
    let e = write_outb(&rec, &p, OutbFormat::WithoutTime).unwrap_err();
    assert!(e.to_string().contains("AVeryLongChannelName"), "{e}");
    // FileID 4 stores the long name.
    write_outb(&rec, &p, OutbFormat::ChanLenIn).unwrap();
    assert_eq!(
        read_outb(&p).unwrap().channels[0].name,
        "AVeryLongChannelName"
    );
    // A non-uniform step cannot be stored without the time channel.
    rec.time_s[5] += 0.03;
    let e = write_outb(&rec, &p, OutbFormat::ChanLenIn).unwrap_err();
    assert!(e.to_string().contains("row 5"), "{e}");
    rec.channels[0].name = "RtAeroFxh".into();
    write_outb(&rec, &p, OutbFormat::WithTime).unwrap();
    let back = read_outb(&p).unwrap();
    assert!((back.time_s[5] - rec.time_s[5]).abs() < 1e-5);
}
