//! Command-line options of `rotor-table` and `identify` end to end, through the binary.

mod support;

use std::process::Command;
use towerwse::aero::rosco_format::read_rosco;

fn towerwse() -> Command {
    Command::new(env!("CARGO_BIN_EXE_towerwse"))
}

fn peak(cp: &[f64]) -> f64 {
    cp.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// `rotor-table --settings rosco` gives ROSCO's published 5 MW table's peak Cp (0.4659
/// at λ = 7.5, β = 0), the default `aerodyn` settings miss it by about 3 %.
#[test]
fn rotor_table_rosco_settings_match_roscos_peak_cp() {
    let Some(rosco) = support::shared("reference/rosco/Cp_Ct_Cq.NREL5MW.txt") else {
        return;
    };
    let rosco = read_rosco(&rosco).unwrap().table;
    let dir = tempfile::tempdir().unwrap();
    let mut peaks = Vec::new();
    for settings in ["rosco", "aerodyn"] {
        let out = dir.path().join(format!("{settings}.txt"));
        let st = towerwse()
            .args([
                "rotor-table",
                "--turbine",
                "nrel-5mw",
                "--settings",
                settings,
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        peaks.push(peak(&read_rosco(&out).unwrap().table.cp));
    }
    let theirs = peak(&rosco.cp);
    eprintln!(
        "peak Cp: ROSCO {theirs:.5}, rosco settings {:.5}, aerodyn {:.5}",
        peaks[0], peaks[1]
    );
    // Our grid is finer (λ by 0.25, β by 0.5°), so its peak may sit a little above.
    assert!(
        (peaks[0] / theirs - 1.0).abs() < 0.003,
        "{peaks:?} vs {theirs}"
    );
    assert!(
        (peaks[1] / theirs - 1.0).abs() > 0.01,
        "{peaks:?} vs {theirs}"
    );
}

/// `identify --order 4` on the 5 MW run gives an unstable model; the error names the
/// flag that reflects it, and with that flag the identification succeeds.
#[test]
fn identify_stability_flag_exists_and_works() {
    let Some(run) = support::shared("reference/openfast-runs/NREL5MW/U14_B_s1003/U14_B_s1003.outb")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tower.json");
    let identify = |extra: &[&str]| {
        towerwse()
            .args(["identify", "--order", "4"])
            .args(extra)
            .arg("--data")
            .arg(&run)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let refused = identify(&[]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success(), "{err}");
    assert!(err.contains("--stability reflect"), "{err}");
    let reflected = identify(&["--stability", "reflect"]);
    assert!(
        reflected.status.success(),
        "{}",
        String::from_utf8_lossy(&reflected.stderr)
    );
    assert!(String::from_utf8_lossy(&reflected.stdout).contains("reflect"));
    assert!(out.exists());
}
