//! Truncated, over-long and corrupt binary files give errors, not panics.

use std::path::Path;

use super::support::reference;
use crate::io::{parse_bts, parse_outb, parse_turbsim_summary, parse_wnd, IoError};

fn rtest_outb() -> Vec<u8> {
    let p = reference().join("raw/r-test-5/glue-codes/openfast/WP_VSP_ECD/WP_VSP_ECD.outb");
    std::fs::read(p).unwrap()
}

#[test]
fn truncated_outb_is_an_error_at_every_length() {
    let full = rtest_outb();
    let path = Path::new("cut.outb");
    // Every cut inside the header, and a spread of cuts in the data.
    let cuts = (0..600)
        .chain((600..full.len()).step_by(97))
        .chain([full.len() - 1]);
    for n in cuts {
        match parse_outb(&full[..n], path) {
            Err(IoError::Truncated { .. }) | Err(IoError::BadHeader { .. }) => {}
            Err(e) => panic!("cut at {n}: unexpected error {e}"),
            Ok(_) => panic!("cut at {n}: a truncated file was accepted"),
        }
    }
    let e = parse_outb(&full[..full.len() - 1], path).unwrap_err();
    assert!(e.to_string().contains("channel data"), "{e}");
    let mut long = full.clone();
    long.extend([0u8; 3]);
    assert!(matches!(
        parse_outb(&long, path),
        Err(IoError::TrailingBytes { extra: 3, .. })
    ));
    let mut bad_id = full;
    bad_id[0] = 9;
    assert!(matches!(
        parse_outb(&bad_id, path),
        Err(IoError::BadHeader {
            field: "FileID",
            ..
        })
    ));
}

#[test]
fn corrupt_outb_counts_do_not_allocate_or_panic() {
    let mut b = rtest_outb();
    // NT (bytes 8..12 for FileID 4) set to i32::MAX and to a negative value.
    for nt in [i32::MAX, -5] {
        b[8..12].copy_from_slice(&nt.to_le_bytes());
        assert!(parse_outb(&b, Path::new("x.outb")).is_err());
    }
}

#[test]
fn truncated_bts_is_an_error() {
    // The header and first time steps of a real .bts, cut at several points.
    let p = reference().join("openfast-runs/NREL5MW/U14_B_s1003/U14_B_s1003.bts");
    let full = std::fs::read(&p).unwrap();
    for n in [
        0,
        1,
        30,
        69,
        70,
        100,
        178,
        5000,
        full.len() / 2,
        full.len() - 1,
    ] {
        let e = parse_bts(&full[..n], Path::new("cut.bts")).unwrap_err();
        assert!(matches!(e, IoError::Truncated { .. }), "cut at {n}: {e}");
    }
    let mut long = full[..].to_vec();
    long.push(0);
    assert!(matches!(
        parse_bts(&long, Path::new("x.bts")),
        Err(IoError::TrailingBytes { extra: 1, .. })
    ));
}

#[test]
fn truncated_or_mismatched_wnd_is_an_error() {
    let dir = reference().join("raw/r-test-5/glue-codes/openfast/WP_Baseline/Wind");
    let wnd = std::fs::read(dir.join("84m_12mps.wnd")).unwrap();
    let sum_text = std::fs::read_to_string(dir.join("84m_12mps.sum")).unwrap();
    let sum = parse_turbsim_summary(&sum_text, Path::new("84m_12mps.sum")).unwrap();
    for n in [0, 3, 50, 103, 104, 1000, wnd.len() - 1] {
        assert!(
            parse_wnd(&wnd[..n], Path::new("cut.wnd"), &sum).is_err(),
            "cut at {n} accepted"
        );
    }
    let mut other = sum.clone();
    other.ubar_m_s = 11.0;
    let e = parse_wnd(&wnd, Path::new("x.wnd"), &other).unwrap_err();
    assert!(matches!(e, IoError::Inconsistent { .. }), "{e}");
    let no_ubar: String = sum_text
        .lines()
        .filter(|l| !l.contains("UBar"))
        .collect::<Vec<_>>()
        .join("\n");
    let e = parse_turbsim_summary(&no_ubar, Path::new("x.sum")).unwrap_err();
    assert!(e.to_string().contains("UBar"), "{e}");
}
