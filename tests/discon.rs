//! The simulator's Bladed-style controller interface (`towerwse::sim::discon`) with ROSCO's
//! `libdiscon.so` (the `rosco` Python package pinned in `fmu-tests/requirements-rosco.txt`,
//! installed into `.venv` by `scripts/setup.sh`) and with small failing controllers compiled
//! here with `cc`.
//!
//! The library is found through `TOWERWSE_DISCON_LIB`, else in `.venv/lib/python*/
//! site-packages/rosco/lib/` of this checkout or of `../main` (a worktree). Without it the
//! ROSCO tests print why and pass, except under CI (`CI` set), where its absence fails.
//!
//! ROSCO keeps its state in module variables of the library, so two instances in one
//! process must not run at once: the ROSCO tests take a lock.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use towerwse::aero::turbine::Turbine;
use towerwse::io::{FullField, Record};
use towerwse::sim::discon::{Discon, DisconError, DisconParameters};
use towerwse::sim::validate::{validate_case_with, ValidateOptions};
use towerwse::sim::{simulate_with, Actuators, SimError, SimOptions};
use towerwse::wind::turbulence::{GridSpec, TurbulenceConfig, TurbulenceLevel};
use towerwse::wind::IecTurbulenceClass;

static ROSCO: Mutex<()> = Mutex::new(());

fn find_in_venv(root: &Path) -> Option<PathBuf> {
    let lib = root.join(".venv/lib");
    for e in std::fs::read_dir(lib).ok()?.flatten() {
        let p = e.path().join("site-packages/rosco/lib/libdiscon.so");
        if p.is_file() {
            return Some(p);
        }
    }
    None
}

fn rosco_lib() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TOWERWSE_DISCON_LIB") {
        return Some(PathBuf::from(p));
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let found = find_in_venv(root).or_else(|| find_in_venv(&root.join("../../main")));
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "ROSCO's libdiscon.so is not installed in .venv (scripts/setup.sh installs it)"
        );
        eprintln!("skipped: ROSCO's libdiscon.so not found (set TOWERWSE_DISCON_LIB or run scripts/setup.sh)");
    }
    found
}

fn shared(rel: &str) -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    [
        root.join("../shared").join(rel),
        root.join("../../shared").join(rel),
    ]
    .into_iter()
    .find(|p| p.exists())
}

/// ROSCO's NREL 5 MW DISCON.IN and its Cp table copied into a fresh folder (ROSCO reads
/// the table relative to the DISCON.IN and writes its logs beside the root name).
fn rosco_inputs() -> Option<tempfile::TempDir> {
    let Some(dir) = shared("reference/rosco") else {
        eprintln!("skipped: ../shared/reference/rosco not found");
        return None;
    };
    let tmp = tempfile::tempdir().unwrap();
    for f in ["DISCON_NREL5MW.IN", "Cp_Ct_Cq.NREL5MW.txt"] {
        std::fs::copy(dir.join(f), tmp.path().join(f)).unwrap();
    }
    Some(tmp)
}

fn turbulent_wind(t: &Turbine, mean: f64, duration: f64) -> towerwse::wind::WindField {
    let mut cfg = TurbulenceConfig::new(
        t.rotor.hub_height_m,
        mean,
        TurbulenceLevel::Iec(IecTurbulenceClass::B),
        GridSpec::for_rotor(2.0 * t.rotor.rotor_radius_m, 9),
    );
    cfg.seed = 7;
    cfg.dt_s = 0.1;
    cfg.nt = ((duration + 10.0) / cfg.dt_s).ceil() as usize;
    cfg.nt += cfg.nt % 2;
    cfg.generate().unwrap()
}

/// 60 s of the NREL 5 MW in turbulent 14 m/s wind under ROSCO: finite outputs, pitch and
/// torque within the DISCON.IN's limits (pitch 0-1.57 rad at most 0.1745 rad/s, torque at
/// most VS_MaxTq = 47 403 N m), rotor speed near ROSCO's reference (PC_RefSpd = 122.91
/// rad/s on the generator), power near rated.
#[test]
fn rosco_runs_60_s_within_limits() {
    let _guard = ROSCO.lock().unwrap_or_else(|e| e.into_inner());
    let (Some(lib), Some(dir)) = (rosco_lib(), rosco_inputs()) else {
        return;
    };
    let t = Turbine::builtin("nrel-5mw").unwrap();
    let wind = turbulent_wind(&t, 14.0, 60.0);
    let dt = 0.0125;
    let mut discon = Discon::load(
        &lib,
        &dir.path().join("DISCON_NREL5MW.IN"),
        &dir.path().join("run.SrvD"),
        DisconParameters::for_turbine(&t, dt),
    )
    .unwrap();
    let opts = SimOptions {
        duration_s: 60.0,
        dt_s: dt,
        initial_wind_m_s: 14.0,
        progress: false,
    };
    let s = simulate_with(&t, &wind, &opts, &mut discon, &Actuators::direct()).unwrap();
    assert_eq!(s.len(), 4801);
    for x in &s {
        for v in [
            x.rotor_speed_rad_s,
            x.pitch_rad,
            x.generator_torque_n_m,
            x.generator_power_w,
            x.tower_top_m,
            x.thrust_n,
        ] {
            assert!(v.is_finite(), "t = {}: {x:?}", x.time_s);
        }
        assert!(
            (-1e-6..=1.5700001).contains(&x.pitch_rad),
            "pitch {} rad at t = {}",
            x.pitch_rad,
            x.time_s
        );
        assert!(
            (0.0..=47403.0).contains(&x.generator_torque_n_m),
            "torque {} N m at t = {}",
            x.generator_torque_n_m,
            x.time_s
        );
    }
    let max_rate = s
        .windows(2)
        .map(|w| (w[1].pitch_rad - w[0].pitch_rad).abs() / dt)
        .fold(0.0, f64::max);
    assert!(max_rate <= 0.1745 * 1.001, "pitch rate {max_rate} rad/s");
    let after: Vec<_> = s.iter().filter(|x| x.time_s >= 10.0).collect();
    let n = after.len() as f64;
    let mean_gen = after.iter().map(|x| x.generator_speed_rad_s).sum::<f64>() / n;
    let mean_pitch = after.iter().map(|x| x.pitch_rad).sum::<f64>() / n;
    let mean_power = after.iter().map(|x| x.generator_power_w).sum::<f64>() / n;
    assert!(
        (mean_gen / 122.91 - 1.0).abs() < 0.03,
        "mean generator speed {mean_gen} rad/s"
    );
    // At 14 m/s the 5 MW is above rated: pitched out, power held near 5 MW.
    assert!(
        mean_pitch > 4f64.to_radians(),
        "mean pitch {mean_pitch} rad"
    );
    assert!(
        (mean_power / 5.0e6 - 1.0).abs() < 0.06,
        "mean power {mean_power} W"
    );
    assert!(discon.warnings.is_empty(), "{:?}", discon.warnings);
    // ROSCO wrote its log beside the root name.
    assert!(dir.path().join("run.RO.dbg").is_file());
}

/// A DISCON.IN ROSCO cannot read: ROSCO sets aviFAIL < 0 and says why in avcMSG.
#[test]
fn rosco_reports_a_bad_input_file() {
    let _guard = ROSCO.lock().unwrap_or_else(|e| e.into_inner());
    let Some(lib) = rosco_lib() else {
        return;
    };
    let t = Turbine::builtin("nrel-5mw").unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("DISCON.IN");
    std::fs::write(&bad, "! not a ROSCO input file\n1 ! LoggingLevel\n").unwrap();
    let mut discon = Discon::load(
        &lib,
        &bad,
        &tmp.path().join("bad.SrvD"),
        DisconParameters::for_turbine(&t, 0.0125),
    )
    .unwrap();
    let wind = towerwse::wind::uniform::UniformWind::constant(12.0).unwrap();
    let opts = SimOptions {
        duration_s: 1.0,
        dt_s: 0.0125,
        initial_wind_m_s: 12.0,
        progress: false,
    };
    let err = simulate_with(&t, &wind, &opts, &mut discon, &Actuators::direct()).unwrap_err();
    let SimError::Controller(DisconError::Failed { code, message, .. }) = &err else {
        panic!("expected a controller failure, got {err}");
    };
    assert!(*code < 0);
    assert!(!message.is_empty(), "{err}");
    assert!(err.to_string().contains("libdiscon.so"), "{err}");
}

#[test]
fn missing_library_and_input_are_named() {
    let t = Turbine::builtin("nrel-5mw").unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("DISCON.IN");
    std::fs::write(&input, "x\n").unwrap();
    let p = DisconParameters::for_turbine(&t, 0.0125);
    let nolib = tmp.path().join("nope/libdiscon.so");
    let e = Discon::load(&nolib, &input, &tmp.path().join("r"), p).unwrap_err();
    assert!(matches!(e, DisconError::MissingLibrary(_)), "{e}");
    assert!(e.to_string().contains("nope/libdiscon.so"), "{e}");
    // A file that is no shared library.
    let e = Discon::load(&input, &input, &tmp.path().join("r"), p).unwrap_err();
    assert!(matches!(e, DisconError::Load { .. }), "{e}");
    let lib = compile(tmp.path(), "ok", OK_CONTROLLER);
    let Some(lib) = lib else { return };
    let noin = tmp.path().join("missing/DISCON.IN");
    let e = Discon::load(&lib, &noin, &tmp.path().join("r"), p).unwrap_err();
    assert!(matches!(e, DisconError::MissingInput(_)), "{e}");
    assert!(e.to_string().contains("missing/DISCON.IN"), "{e}");
}

#[test]
fn a_missing_performance_table_is_named_before_the_library_runs() {
    // ROSCO's Fortran runtime ends the process when PerfFileName does not open; the load
    // names the input file, its line, the entry and where it was looked for instead.
    let t = Turbine::builtin("nrel-5mw").unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("DISCON.IN");
    let text = "! Controller\n1   ! LoggingLevel - x\n\"Cp_Ct_Cq.txt\"   ! PerfFileName - table\n";
    std::fs::write(&input, text).unwrap();
    let p = DisconParameters::for_turbine(&t, 0.0125);
    let lib = tmp.path().join("libany.so");
    std::fs::write(&lib, "not loaded").unwrap();
    let e = Discon::load(&lib, &input, &tmp.path().join("r"), p).unwrap_err();
    let DisconError::MissingReferencedFile {
        line, key, value, ..
    } = &e
    else {
        panic!("{e}");
    };
    assert_eq!(
        (*line, *key, value.as_str()),
        (3, "PerfFileName", "Cp_Ct_Cq.txt")
    );
    let msg = e.to_string();
    assert!(
        msg.contains("DISCON.IN, line 3") && msg.contains("no such file"),
        "{msg}"
    );
    // With the table beside the input, the check passes and the (bad) library is next.
    std::fs::write(tmp.path().join("Cp_Ct_Cq.txt"), "table").unwrap();
    let e = Discon::load(&lib, &input, &tmp.path().join("r"), p).unwrap_err();
    assert!(matches!(e, DisconError::Load { .. }), "{e}");
}

const OK_CONTROLLER: &str = r#"
#include <string.h>
/* Holds pitch and torque constant; reports the input file's name length it was given. */
void DISCON(float *s, int *fail, const char *in, const char *out, char *msg) {
    (void)out;
    *fail = 0;
    if ((int)s[49] != (int)strlen(in) + 1) { *fail = -1; strcpy(msg, "record 50 wrong"); return; }
    s[44] = 0.05f;   /* record 45: collective pitch demand */
    s[46] = 30000.f; /* record 47: generator torque demand */
}
"#;

const FAILING_CONTROLLER: &str = r#"
#include <string.h>
/* Runs until t = 0.5 s, then fails with a message. */
void DISCON(float *s, int *fail, const char *in, const char *out, char *msg) {
    (void)in; (void)out;
    *fail = 0;
    s[44] = 0.0f;
    s[46] = 40000.f;
    if (s[1] > 0.5f) { *fail = -1; strcpy(msg, "overspeed trip in test controller"); }
}
"#;

const NO_SYMBOL: &str = "int not_discon(void) { return 0; }\n";

/// Compiles `src` into `dir/lib<name>.so`; None (and a note) if no C compiler is there.
fn compile(dir: &Path, name: &str, src: &str) -> Option<PathBuf> {
    let c = dir.join(format!("{name}.c"));
    let so = dir.join(format!("lib{name}.so"));
    std::fs::write(&c, src).unwrap();
    match std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&so)
        .arg(&c)
        .status()
    {
        Ok(s) if s.success() => Some(so),
        other => {
            assert!(std::env::var_os("CI").is_none(), "cc failed: {other:?}");
            eprintln!("skipped: no working C compiler ({other:?})");
            None
        }
    }
}

#[test]
fn controller_failure_and_missing_symbol_are_reported() {
    let t = Turbine::builtin("nrel-5mw").unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("ctrl.in");
    std::fs::write(&input, "x\n").unwrap();
    let p = DisconParameters::for_turbine(&t, 0.0125);
    let (Some(ok), Some(failing), Some(nosym)) = (
        compile(tmp.path(), "ok", OK_CONTROLLER),
        compile(tmp.path(), "failing", FAILING_CONTROLLER),
        compile(tmp.path(), "nosym", NO_SYMBOL),
    ) else {
        return;
    };
    let e = Discon::load(&nosym, &input, &tmp.path().join("r"), p).unwrap_err();
    assert!(matches!(e, DisconError::Symbol { .. }), "{e}");
    assert!(e.to_string().contains("DISCON"), "{e}");

    let wind = towerwse::wind::uniform::UniformWind::constant(12.0).unwrap();
    let opts = SimOptions {
        duration_s: 2.0,
        dt_s: 0.0125,
        initial_wind_m_s: 12.0,
        progress: false,
    };
    // The holding controller: its demands reach the plant through the actuators.
    let mut d = Discon::load(&ok, &input, &tmp.path().join("r"), p).unwrap();
    let s = simulate_with(&t, &wind, &opts, &mut d, &Actuators::direct()).unwrap();
    let last = s.last().unwrap();
    assert!((last.pitch_rad - 0.05).abs() < 1e-6, "{last:?}");
    assert!(
        (last.generator_torque_n_m - 30000.0).abs() < 1e-3,
        "{last:?}"
    );
    let mut lagged = Actuators::direct();
    lagged.max_pitch_rate_rad_s = 0.01;
    let mut d = Discon::load(&ok, &input, &tmp.path().join("r"), p).unwrap();
    let start = towerwse::sim::run::initial_state(&t, &opts)
        .unwrap()
        .pitch_rad;
    let s = simulate_with(&t, &wind, &opts, &mut d, &lagged).unwrap();
    let moved = (s.last().unwrap().pitch_rad - start).abs();
    assert!(
        moved <= 0.01 * 2.0 + 1e-9,
        "moved {moved} rad in 2 s at 0.01 rad/s"
    );

    // The failing one: the error names the library, the time and its message.
    let mut d = Discon::load(&failing, &input, &tmp.path().join("r"), p).unwrap();
    let err = simulate_with(&t, &wind, &opts, &mut d, &Actuators::direct()).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(
            err,
            SimError::Controller(DisconError::Failed { code: -1, .. })
        ),
        "{text}"
    );
    assert!(text.contains("overspeed trip in test controller"), "{text}");
    assert!(text.contains("libfailing.so"), "{text}");
    assert!(text.contains("t = 0.5"), "{text}");
}

/// ROSCO in the simulator's loop on the TurbSim field of the shared NREL 5 MW U14_B run,
/// against OpenFAST with ROSCO on the same field, 60-660 s. The correlations in time were
/// measured with the simulator of this commit (`towerwse validate-sim --controller`, see
/// README "Simulator fidelity"), which runs the deck's dynamic BEM (`DBEMT_Mod` 2) and
/// unsteady airfoil model (`UA_Mod` 3): RtVAvgxh 0.992, RotSpeed 0.954, BldPitch1 0.989,
/// GenPwr 0.988, TTDspFA 0.904, RtAeroFxh 0.932 (quasi-steady, before: 0.986 / 0.889 /
/// 0.975 / 0.981 / 0.794 / 0.844). The bounds sit 0.01-0.015 under them; the mean tower-top
/// deflection, 1.8 % under OpenFAST's (2.5 % before), is held within 4 %.
#[test]
fn rosco_in_the_loop_follows_openfast_on_u14_b() {
    let _guard = ROSCO.lock().unwrap_or_else(|e| e.into_inner());
    let Some(lib) = rosco_lib() else {
        return;
    };
    let Some(dir) = rosco_inputs() else {
        return;
    };
    let Some(case) = shared("reference/openfast-runs/NREL5MW/U14_B_s1003") else {
        eprintln!("skipped: the shared NREL 5 MW U14_B_s1003 run is absent");
        return;
    };
    let t = Turbine::builtin("nrel-5mw").unwrap();
    let of = Record::read(case.join("U14_B_s1003.outb")).unwrap();
    let wind = FullField::read(case.join("U14_B_s1003.bts")).unwrap();
    let mut discon = Discon::load(
        &lib,
        &dir.path().join("DISCON_NREL5MW.IN"),
        &dir.path().join("u14.SrvD"),
        DisconParameters::for_turbine(&t, of.dt().unwrap()),
    )
    .unwrap();
    let opts = ValidateOptions::for_turbine(&t);
    let v = validate_case_with(&t, &of, &wind, &opts, &mut discon, &Actuators::direct()).unwrap();
    let c = v.comparison;
    eprintln!("{}", c.markdown_table());
    assert!(c.window_s.0 <= 60.0 + 1e-9 && c.window_s.1 >= 660.0 - 0.1);
    for (name, least) in [
        ("RtVAvgxh", 0.98),
        ("RotSpeed", 0.94),
        ("BldPitch1", 0.975),
        ("GenPwr", 0.975),
        ("TTDspFA", 0.89),
        ("RtAeroFxh", 0.92),
    ] {
        let r = c.channel(name).unwrap().correlation;
        assert!(r > least, "{name}: correlation {r}, expected > {least}");
    }
    let d = c.channel("TTDspFA").unwrap().mean_error().abs();
    assert!(d < 0.04, "TTDspFA mean off by {d}");
}
