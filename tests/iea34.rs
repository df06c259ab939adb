//! The IEA-3.4-130-RWT (IEA Wind Task 37, OpenFAST v3.4 input format, ROSCO 2.7
//! `DISCON.IN`), a deck that is not one of the shipped turbines, through the importer:
//! `import-turbine`, the rotor table against the deck's published one, the steady
//! operating points against its CCBlade performance file. The 600 s ROSCO runs and
//! `make-defaults` are the `#[ignore]`d test at the end (docs/validation.md, "IEA-3.4").

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use towerwse::aero::bem::BemOptions;
use towerwse::aero::openfast::{import_deck, ImportOptions, Imported};
use towerwse::aero::rosco_format::read_rosco;
use towerwse::aero::rotor::RotorModel;
use towerwse::aero::rotor_table::TableAgreement;
use towerwse::sim::steady::operating_point;

const DECK: &str = "reference/iea-3.4-130-rwt/openfast/IEA-3.4-130-RWT.fst";

fn towerwse() -> Command {
    Command::new(env!("CARGO_BIN_EXE_towerwse"))
}

fn deck() -> Option<PathBuf> {
    support::shared(DECK)
}

fn import(fst: &Path) -> Imported {
    import_deck(fst, &ImportOptions::for_deck(fst, None)).expect("import")
}

/// `import-turbine` writes a turbine JSON that loads back, with the deck's figures and
/// the provenance of every file read and of the values not from the deck.
#[test]
fn import_turbine_writes_the_iea34() {
    let Some(fst) = deck() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("iea.json");
    let st = towerwse()
        .args(["import-turbine", "--name", "iea-3.4"])
        .arg("--fst")
        .arg(&fst)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let t = towerwse::aero::Turbine::load(out.to_str().unwrap()).expect("load back");
    assert_eq!(t.name, "iea-3.4");
    assert_eq!(t.rotor.number_of_blades, 3);
    // ElastoDyn TipRad 64.9 m (130 m rotor), hub height 110 m; ROSCO VS_RtPwr 3.37 MW.
    assert!(
        (t.rotor.rotor_radius_m - 64.91).abs() < 0.01,
        "{}",
        t.rotor.rotor_radius_m
    );
    assert!(
        (t.rotor.hub_height_m - 110.0).abs() < 0.05,
        "{}",
        t.rotor.hub_height_m
    );
    assert_eq!(t.operation.rated_power_w, 3.37e6);
    // ROSCO 2.7 has no VS_ConstPower: VS_ControlMode 2 is TSR tracking with constant torque.
    assert!(!t.torque_controller.constant_power_above_rated);
    let files = &t.provenance.files;
    for f in [
        "IEA-3.4-130-RWT.fst",
        "IEA-3.4-130-RWT_ElastoDyn_blade.dat",
        "IEA-3.4-130-RWT_DISCON.IN",
        "Airfoils/IEA-3.4-130-RWT_AeroDyn15_Polar_29.dat",
    ] {
        assert!(files.iter().any(|x| x == f), "{f} not in {files:?}");
    }
    let notes = t.provenance.notes.join("\n");
    assert!(
        notes.contains("cut-in 3 m/s") && notes.contains("assumed"),
        "{notes}"
    );
}

/// `rotor-table --settings rosco`'s BEM against the deck's published ROSCO-toolbox table:
/// the peak Cp within 1 %, and the relative RMS of Ct at most 3 % over λ 4-12 and pitch
/// 0-20° where the published Cp > 0.1.
#[test]
fn rotor_table_matches_the_published_iea34_table() {
    let Some(fst) = deck() else { return };
    let published = read_rosco(&fst.with_file_name("IEA-3.4-130-RWT_Cp_Ct_Cq.txt"))
        .expect("published")
        .table;
    let t = import(&fst).turbine;
    let m = RotorModel::try_new(&t, BemOptions::rosco_ccblade(&t)).expect("model");
    let ours = m
        .table(&published.tsr, &published.pitch_rad)
        .expect("table");
    let m = TableAgreement::of(&ours, &published).expect("same grid");
    let (pp, po, rms, n) = (m.peak_cp_published, m.peak_cp, m.ct_relative_rms, m.points);
    eprintln!(
        "IEA-3.4 peak Cp: published {pp:.4}, ours {po:.4} ({:+.2} %); Ct relative RMS {:.2} % over {n} points",
        100.0 * m.peak_cp_difference(),
        100.0 * rms
    );
    assert!(n > 40, "{n} points");
    assert!((po / pp - 1.0).abs() < 0.01, "peak {po} vs {pp}");
    assert!(rms <= 0.03, "Ct rms {rms}");
}

/// Linear interpolation in the CCBlade table (rows sorted by wind speed).
fn ccblade_at(rows: &[Vec<f64>], v: f64, col: usize) -> f64 {
    let j = rows.partition_point(|r| r[0] <= v).clamp(1, rows.len() - 1);
    let (a, b) = (&rows[j - 1], &rows[j]);
    a[col] + (v - a[0]) / (b[0] - a[0]) * (b[col] - a[col])
}

/// The simulator's steady operating points against `performance_ccblade.dat` at 5, 8, 11,
/// 15 and 20 m/s (power, rotor speed, pitch, thrust). The two differ by design below
/// rated: the CCBlade schedule holds 6.9 rpm minimum and 1° fine pitch (WISDEM's), the
/// deck's DISCON.IN tracks λ 8.02 at 0° (PC_FinePit 0); the bounds are the figures of
/// docs/validation.md ("IEA-3.4") with margin.
#[test]
fn steady_points_against_ccblade() {
    let Some(fst) = deck() else { return };
    let perf = fst
        .parent()
        .unwrap()
        .join("../performance/performance_ccblade.dat");
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&perf)
        .expect("performance")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let t = import(&fst).turbine;
    let eff = t.drivetrain.gearbox_efficiency * t.drivetrain.generator_efficiency;
    eprintln!("v [m/s] | P ours/CCBlade [kW] | rpm | pitch [deg] | thrust [kN]");
    for (v, dp, drpm, dpitch, dthr) in [
        (5.0, 0.08, 0.20, 2.5, 0.06),
        (8.0, 0.03, 0.05, 1.5, 0.05),
        (11.0, 0.03, 0.03, 1.5, 0.08),
        (15.0, 0.03, 0.01, 1.0, 0.05),
        (20.0, 0.03, 0.01, 1.0, 0.05),
    ] {
        let op = operating_point(&t, v).expect("steady point");
        let p = op.power_w * eff;
        let rpm = op.rotor_speed_rad_s * 30.0 / std::f64::consts::PI;
        let pitch = op.pitch_rad.to_degrees();
        let (cp, crpm, cpitch, cthr) = (
            ccblade_at(&rows, v, 3),
            ccblade_at(&rows, v, 1),
            ccblade_at(&rows, v, 2),
            ccblade_at(&rows, v, 5),
        );
        eprintln!(
            "{v:>4} | {:.0} / {:.0} ({:+.1} %) | {rpm:.2} / {crpm:.2} | {pitch:.2} / {cpitch:.2} | {:.0} / {:.0} ({:+.1} %)",
            p / 1e3,
            cp / 1e3,
            100.0 * (p / cp - 1.0),
            op.thrust_n / 1e3,
            cthr / 1e3,
            100.0 * (op.thrust_n / cthr - 1.0)
        );
        assert!((p / cp - 1.0).abs() < dp, "{v} m/s power {p} vs {cp}");
        assert!(
            (rpm / crpm - 1.0).abs() < drpm,
            "{v} m/s rpm {rpm} vs {crpm}"
        );
        assert!(
            (pitch - cpitch).abs() < dpitch,
            "{v} m/s pitch {pitch} vs {cpitch}"
        );
        assert!(
            (op.thrust_n / cthr - 1.0).abs() < dthr,
            "{v} m/s thrust {} vs {cthr}",
            op.thrust_n
        );
    }
}

/// ROSCO's library, as tests/discon.rs finds it (`TOWERWSE_DISCON_LIB`, else the `.venv`
/// of this checkout or of `../main`).
fn rosco_lib() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TOWERWSE_DISCON_LIB") {
        return Some(PathBuf::from(p));
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    [root.to_path_buf(), root.join("../main")]
        .iter()
        .find_map(|r| {
            std::fs::read_dir(r.join(".venv/lib"))
                .ok()?
                .flatten()
                .find_map(|e| {
                    let p = e.path().join("site-packages/rosco/lib/libdiscon.so");
                    p.is_file().then_some(p)
                })
        })
}

fn run_ok(cmd: &mut Command) -> (String, String) {
    let out = cmd.output().unwrap();
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(out.status.success(), "{cmd:?}\n{so}\n{se}");
    (so, se)
}

/// `discon-update` brings the deck's ROSCO 2.7 DISCON.IN to the installed ROSCO (2.10.6
/// requires F_VSRefSpdCornerFreq, derived from F_WECornerFreq), and a 30 s ROSCO run of
/// the deck (imported on the fly) then runs, with ROSCO's own warnings passed through.
#[test]
fn discon_update_then_a_short_rosco_run() {
    let (Some(fst), Some(lib)) = (deck(), rosco_lib()) else {
        eprintln!("skipped: deck or ROSCO library absent");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let updated = dir.path().join("DISCON_updated.IN");
    let (so, _) = run_ok(
        towerwse()
            .arg("discon-update")
            .arg(fst.with_file_name("IEA-3.4-130-RWT_DISCON.IN"))
            .arg("--out")
            .arg(&updated)
            .arg("--controller")
            .arg(&lib),
    );
    assert!(
        so.contains("F_VSRefSpdCornerFreq = 0.20944") && so.contains("derived: F_WECornerFreq"),
        "{so}"
    );
    assert!(so.contains("1 entries added"), "{so}");
    let text = std::fs::read_to_string(&updated).unwrap();
    let orig = std::fs::read_to_string(fst.with_file_name("IEA-3.4-130-RWT_DISCON.IN")).unwrap();
    // Only that line added (and the table path made absolute).
    assert_eq!(text.lines().count(), orig.lines().count() + 1);
    let out = dir.path().join("r.csv");
    let (so, se) = run_ok(
        towerwse()
            .args([
                "simulate",
                "--wind-speed",
                "14",
                "--duration",
                "30",
                "--turbine",
            ])
            .arg(&fst)
            .arg("--controller")
            .arg(&lib)
            .arg("--controller-input")
            .arg(&updated)
            .arg("--out")
            .arg(&out),
    );
    assert!(se.contains("importing the OpenFAST deck"), "{se}");
    assert!(
        so.contains("Running ROSCO-") && so.contains("ROSCO Warning"),
        "{so}"
    );
    let rec = towerwse::io::Record::read(&out).expect("record");
    let speed = &rec.channel("RotSpeed").expect("RotSpeed").values;
    assert!(speed.iter().all(|v| v.is_finite()) && speed.len() > 2000);
    // Without the update, ROSCO 2.10.6's own error reaches the user.
    let st = towerwse()
        .args([
            "simulate",
            "--wind-speed",
            "14",
            "--duration",
            "1",
            "--turbine",
        ])
        .arg(&fst)
        .arg("--controller")
        .arg(&lib)
        .arg("--controller-input")
        .arg(fst.with_file_name("IEA-3.4-130-RWT_DISCON.IN"))
        .arg("--out")
        .arg(dir.path().join("x.csv"))
        .output()
        .unwrap();
    let se = String::from_utf8_lossy(&st.stderr);
    assert!(
        !st.status.success() && se.contains("F_VSRefSpdCornerFreq"),
        "{se}"
    );
}

/// The importer reads the blade's prebend (AeroDyn `BlCrvAC`: 0 at the root, −2.5 m at the
/// tip, upwind); with it as CCBlade's `precurve` the blade cones further upwind towards the
/// tip and sweeps less area, so the peak Cp falls. The ROSCO toolbox's table is of the
/// straight blade (its `CCBlade` has no `precurve`), so `rosco_ccblade` keeps it off.
#[test]
fn the_prebend_is_read_and_lowers_the_peak() {
    let Some(fst) = deck() else { return };
    let t = import(&fst).turbine;
    let b = &t.rotor.blade;
    assert_eq!(b[0].prebend_m, 0.0);
    assert!(
        (b[b.len() - 1].prebend_m + 2.5).abs() < 1e-12,
        "{:?}",
        b.last()
    );
    assert!(b.iter().all(|s| s.prebend_m <= 0.01));
    let straight = BemOptions::rosco_ccblade(&t);
    assert!(!straight.precurve);
    let curved = BemOptions {
        precurve: true,
        ..straight
    };
    let peak = |o: BemOptions| {
        let m = RotorModel::try_new(&t, o).expect("model");
        let tsr: Vec<f64> = (0..=12).map(|i| 7.0 + 0.25 * f64::from(i)).collect();
        let pitch: Vec<f64> = (-2..=2).map(|i| f64::from(i).to_radians()).collect();
        let tab = m.table(&tsr, &pitch).expect("table");
        tab.cp.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    };
    let (ps, pc) = (peak(straight), peak(curved));
    eprintln!(
        "IEA-3.4 peak Cp: straight {ps:.4}, prebent {pc:.4} ({:+.2} %)",
        100.0 * (pc / ps - 1.0)
    );
    assert!(pc < ps * 0.995, "{pc} vs {ps}");
}
