//! The fault catalogue (issue 23) on the shared OpenFAST runs of both default
//! calibrations, through the estimator itself (the FMU's core; `fmu-tests/test_faults.py`
//! drives the packaged FMUs through their C ABI).
//!
//! One fault at a time, injected at record time [`FAULT_AT_S`] into an otherwise clean
//! record that starts at [`START_S`] (the warm-up) and is cut [`AFTER_S`] after the fault
//! ends. For every fault:
//!
//! - **flagged** within 5 s of its start (the `status` bits the fault should raise, or
//!   `valid` false for the rotor's unit mistakes), and, for a fault that lasts, still
//!   flagged from 5 s after its start to its end (the flag does not drop out);
//! - **no confident nonsense**: while `valid` is true, from the fault's start to the end
//!   of the cut, the wind is within [`NONSENSE_M_S`] of `RtVAvgxh` and the thrust is ≥ 0;
//! - **recovered** within 30 s of its end (`valid` true and the fault's bits clear).
//!
//! `TOWERWSE_FAULT_TABLE=1 cargo test --release --test fault_catalogue -- --nocapture`
//! prints the table of docs/validation.md (issue 23).

mod support;

use towerwse::estimator::monitor::status;
use towerwse::estimator::{Measurements, Overrides, WindSpeedEstimator};
use towerwse::io::ChannelMap;
use towerwse::pipeline::Signals;

/// Record time the estimator starts at [s] (the start-up transient of the run is over).
const START_S: f64 = 40.0;
/// Record time each fault starts at [s].
const FAULT_AT_S: f64 = 100.0;
/// How long after the fault's end the record is cut [s].
const AFTER_S: f64 = 35.0;
/// A wind further than this from the truth while valid is confident nonsense [m/s].
const NONSENSE_M_S: f64 = 3.0;
/// Flagged within, recovered within [s].
const FLAG_WITHIN_S: f64 = 5.0;
const RECOVER_WITHIN_S: f64 = 30.0;
/// The bias drift's rate [m/s]: 0.1 m in 5 s, half a mean deflection of the shared runs.
const DRIFT_M_PER_S: f64 = 0.02;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Fault {
    TorqueInKnm,
    RotorSpeedInRpm,
    DeflectionInMm,
    PitchInDegrees,
    Stuck,
    NanDropout,
    Spikes,
    BiasDrift,
    OneSampleDropouts,
}

impl Fault {
    const ALL: [Fault; 9] = [
        Fault::TorqueInKnm,
        Fault::RotorSpeedInRpm,
        Fault::DeflectionInMm,
        Fault::PitchInDegrees,
        Fault::Stuck,
        Fault::NanDropout,
        Fault::Spikes,
        Fault::BiasDrift,
        Fault::OneSampleDropouts,
    ];

    fn name(self) -> &'static str {
        match self {
            Fault::TorqueInKnm => "generator torque in kN.m, 60 s",
            Fault::RotorSpeedInRpm => "rotor speed in rpm, 60 s",
            Fault::DeflectionInMm => "deflection in mm, 60 s",
            Fault::PitchInDegrees => "pitch in degrees, 60 s",
            Fault::Stuck => "deflection stuck, 60 s",
            Fault::NanDropout => "deflection NaN, 2 s",
            Fault::Spikes => "deflection spikes +-0.3 m, 1 per s, 20 s",
            Fault::BiasDrift => "deflection bias drift 0.02 m/s, 60 s",
            Fault::OneSampleDropouts => "deflection NaN 1 sample in 8, 20 s",
        }
    }

    /// Duration [s].
    fn duration_s(self) -> f64 {
        match self {
            Fault::NanDropout => 2.0,
            Fault::Spikes | Fault::OneSampleDropouts => 20.0,
            _ => 60.0,
        }
    }

    /// The status bits that flag it (besides `valid` false, which flags every fault).
    fn bits(self) -> i32 {
        match self {
            Fault::TorqueInKnm => status::INCONSISTENT_ROTOR,
            Fault::RotorSpeedInRpm | Fault::PitchInDegrees | Fault::DeflectionInMm => {
                status::OUT_OF_RANGE
            }
            Fault::Stuck => status::STUCK,
            Fault::NanDropout | Fault::Spikes | Fault::OneSampleDropouts => status::DROPOUT,
            Fault::BiasDrift => status::INCONSISTENT_TOWER,
        }
    }

    /// The fault lasts: its flag must hold from 5 s after its start to its end.
    fn lasting(self) -> bool {
        !matches!(
            self,
            Fault::NanDropout | Fault::Spikes | Fault::OneSampleDropouts
        )
    }

    /// The rotor's unit mistakes: `valid` must be false while they last.
    fn invalidates(self) -> bool {
        matches!(
            self,
            Fault::TorqueInKnm | Fault::RotorSpeedInRpm | Fault::PitchInDegrees
        )
    }

    /// Inject the fault at `dt` [s] after its start into `m`; `held` is the deflection at
    /// its start.
    fn apply(self, dt: f64, k: usize, m: &mut Measurements, held: f64) {
        let y = &mut m.tower_top_deflection_m;
        match self {
            Fault::TorqueInKnm => m.generator_torque_n_m *= 1e-3,
            Fault::RotorSpeedInRpm => m.rotor_speed_rad_s *= 30.0 / std::f64::consts::PI,
            Fault::DeflectionInMm => *y *= 1e3,
            Fault::PitchInDegrees => m.blade_pitch_rad = m.blade_pitch_rad.to_degrees(),
            Fault::Stuck => *y = held,
            Fault::NanDropout => *y = f64::NAN,
            Fault::Spikes => {
                if k.is_multiple_of(80) {
                    *y += if k.is_multiple_of(160) { 0.3 } else { -0.3 };
                }
            }
            Fault::BiasDrift => *y += DRIFT_M_PER_S * dt,
            Fault::OneSampleDropouts => {
                if k.is_multiple_of(8) {
                    *y = f64::NAN;
                }
            }
        }
    }
}

/// What one faulty run gave.
struct Outcome {
    flagged_after_s: f64,
    dropped_out_s: f64,
    nonsense: usize,
    recovered_after_s: f64,
    /// Range of the cross check's torque ratio and largest |thrust gap deviation|.
    ratio: (f64, f64),
    gap: f64,
    /// The fault changed an input materially at some step.
    material: bool,
}

#[allow(clippy::needless_range_loop)]
fn run(turbine: &str, s: &Signals, fault: Option<Fault>) -> Outcome {
    let cal = towerwse::defaults::calibration(turbine).unwrap();
    let mut est = WindSpeedEstimator::new(&cal, &Overrides::default()).unwrap();
    let k0 = ((START_S - s.t0_s) / s.dt_s).round() as usize;
    // The clean run is judged from 25 s after the start (the cross check's warm-up).
    let from_s = if fault.is_some() {
        FAULT_AT_S
    } else {
        START_S + 25.0
    };
    let kf = ((from_s - s.t0_s) / s.dt_s).round() as usize;
    let dur = fault.map_or(60.0, |f| f.duration_s());
    let ke = if fault.is_some() {
        kf + (dur / s.dt_s).round() as usize
    } else {
        s.len()
    };
    // The clean run: the whole record, for false alarms.
    let kend = if fault.is_some() {
        (ke + (AFTER_S / s.dt_s) as usize).min(s.len())
    } else {
        s.len()
    };
    let torque = s.generator_torque_n_m.as_ref().expect("GenTq");
    let (bits, lasting) = fault.map_or((!status::WARMING_UP, true), |f| (f.bits(), f.lasting()));
    let mut o = Outcome {
        flagged_after_s: f64::INFINITY,
        dropped_out_s: 0.0,
        nonsense: 0,
        recovered_after_s: f64::INFINITY,
        ratio: (f64::INFINITY, f64::NEG_INFINITY),
        gap: 0.0,
        material: false,
    };
    let held = s.deflection_m[kf];
    let trace = std::env::var("TOWERWSE_FAULT_TRACE").is_ok_and(|t| {
        fault.is_some_and(|f| format!("{f:?}") == t) || (t == "None" && fault.is_none())
    });
    for k in k0..kend {
        let mut m = Measurements {
            tower_top_deflection_m: s.deflection_m[k],
            generator_torque_n_m: torque[k],
            rotor_speed_rad_s: s.rotor_speed_rad_s[k],
            blade_pitch_rad: s.pitch_rad[k],
            ..Measurements::default()
        };
        let dt = (k as f64 - kf as f64) * s.dt_s;
        let active = k >= kf && k < ke;
        let clean_m = m;
        if let (true, Some(f)) = (active, fault) {
            f.apply(dt, k - kf, &mut m, held);
        }
        // The fault changes an input materially (a pitch of 0 in degrees is still 0).
        let material = (m.blade_pitch_rad - clean_m.blade_pitch_rad).abs() > 0.01
            || m.generator_torque_n_m != clean_m.generator_torque_n_m
            || m.rotor_speed_rad_s != clean_m.rotor_speed_rad_s
            || m.tower_top_deflection_m.to_bits() != clean_m.tower_top_deflection_m.to_bits();
        if active && material {
            o.material = true;
        }
        let e = est.step(&m);
        if trace && (k - k0).is_multiple_of(8) {
            let v = est.cross_check().copied().unwrap_or_default();
            println!(
                "TRACE {turbine} {:?} t {:.1} wind {:.2} truth {:.2} valid {} status {} ratio {:.3} gap {:.3} drift {} untrusted {} ts {:.1} tr {:.1}",
                fault, k as f64 * s.dt_s + s.t0_s, e.wind_speed_m_s, s.wind_m_s[k], e.valid, e.status,
                v.torque_ratio, v.gap_deviation, v.drift, v.torque_untrusted, v.tower_thrust_n, v.rotor_thrust_n
            );
        }
        if let Some(v) = est.cross_check() {
            if v.torque_ratio.is_finite() && k >= k0 + 1600 {
                o.ratio = (o.ratio.0.min(v.torque_ratio), o.ratio.1.max(v.torque_ratio));
            }
            if v.gap_deviation.is_finite() {
                o.gap = o.gap.max(v.gap_deviation.abs());
            }
        }
        let flag = e.status & bits != 0 || (fault.is_some_and(|f| f.invalidates()) && !e.valid);
        if k >= kf {
            if active && flag && o.flagged_after_s.is_infinite() {
                o.flagged_after_s = dt;
            }
            if active && material && lasting && dt >= FLAG_WITHIN_S && !flag {
                o.dropped_out_s += s.dt_s;
            }
            if e.valid
                && ((e.wind_speed_m_s - s.wind_m_s[k]).abs() > NONSENSE_M_S || e.thrust_n < 0.0)
            {
                o.nonsense += 1;
            }
            if k >= ke && o.recovered_after_s.is_infinite() && e.valid && !flag {
                o.recovered_after_s = (k - ke) as f64 * s.dt_s;
            }
        }
    }
    o
}

fn catalogue(turbine: &str, run_name: &str) -> Vec<String> {
    let Some(path) = support::shared(&format!("reference/openfast-runs/{run_name}.outb")) else {
        return vec![];
    };
    let s = Signals::read(&path, &ChannelMap::default(), 0.0).unwrap();
    let table = std::env::var_os("TOWERWSE_FAULT_TABLE").is_some();
    // The clean run: never flagged beyond the warm-up, no confident nonsense.
    let clean = run(turbine, &s, None);
    if table {
        println!(
            "| {turbine} | {} | none (torque ratio {:.2}..{:.2}, thrust gap deviation up to {:.3}) | {} | – | {} | – |",
            run_name.rsplit('/').next().unwrap(),
            clean.ratio.0,
            clean.ratio.1,
            clean.gap,
            if clean.flagged_after_s.is_finite() {
                format!("false alarm at {:.2}", clean.flagged_after_s)
            } else {
                "–".into()
            },
            clean.nonsense
        );
    }
    let mut failures = vec![];
    if clean.flagged_after_s.is_finite() || clean.nonsense > 0 {
        failures.push(format!(
            "clean: flagged at {} s, {} nonsense samples",
            clean.flagged_after_s, clean.nonsense
        ));
    }
    for f in Fault::ALL {
        let o = run(turbine, &s, Some(f));
        if table {
            println!(
                "| {turbine} | {} | {} | {:.3} | {:.1} | {} | {:.3} |",
                run_name.rsplit('/').next().unwrap(),
                f.name(),
                o.flagged_after_s,
                o.dropped_out_s,
                o.nonsense,
                o.recovered_after_s
            );
        }
        let ok = (o.flagged_after_s <= FLAG_WITHIN_S || !o.material)
            && o.dropped_out_s == 0.0
            && o.nonsense == 0
            && o.recovered_after_s <= RECOVER_WITHIN_S;
        if !ok {
            failures.push(format!(
                "{}: flagged after {} s, flag dropped out {} s, {} nonsense samples, recovered after {} s",
                f.name(),
                o.flagged_after_s,
                o.dropped_out_s,
                o.nonsense,
                o.recovered_after_s
            ));
        }
    }
    failures
        .into_iter()
        .map(|f| format!("{turbine} on {run_name}: {f}"))
        .collect()
}

#[test]
fn windpact_fault_catalogue() {
    let mut f = catalogue("windpact-1.5mw", "WP1.5MW/U08_B_s2001/U08_B_s2001");
    f.extend(catalogue(
        "windpact-1.5mw",
        "WP1.5MW/U14_B_s2003/U14_B_s2003",
    ));
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn nrel5mw_fault_catalogue() {
    let mut f = catalogue("nrel-5mw", "NREL5MW/U08_B_s1001/U08_B_s1001");
    f.extend(catalogue("nrel-5mw", "NREL5MW/U14_B_s1003/U14_B_s1003"));
    assert!(f.is_empty(), "{}", f.join("\n"));
}
