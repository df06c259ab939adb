//! The plant's aerodynamics along a recorded trajectory: where a closed-loop difference
//! against OpenFAST comes from (README "Simulator fidelity with ROSCO in the loop").
//!
//! ```text
//! cargo run --release --example replay_aero -- RECORD WIND OUT.csv [TURBINE]
//!     [--unsteady] [--quasi-steady-inflow] [--recorded-flap]
//! ```
//!
//! `TURBINE` is a turbine name, a turbine file, or a shipped turbine's OpenFAST deck
//! (`….fst`, imported with the shipped turbine's options, the first of them when the name
//! is not one). `--unsteady` runs the unsteady airfoil model (`UA_Mod` 3, from the
//! coefficients in the turbine's polars) whether or not the turbine file turns it on;
//! `--quasi-steady-inflow` turns the turbine's dynamic BEM off. The unsteady airfoil and
//! dynamic BEM states are stepped from sample to sample.
//!
//! For every sample of `RECORD` (an OpenFAST output or a `towerwse simulate` CSV) the
//! plant's rotor and tower are set from the record (`Azimuth`, `RotSpeed`, `BldPitch1`,
//! `TTDspFA`, `YawBrTVxp`) and [`Plant::loads_unsteady`] evaluates the BEM in the
//! TurbSim field `WIND` at that time. The blades' flap modes are simulated, each blade
//! its own, driven by these loads with the recorded rotor and tower motion and `GenTq`
//! (through [`Plant::advance`]); `--recorded-flap` instead gives every blade blade 1's
//! `OoPDefl1` and its rate, which puts blade 1's once-per-revolution deflection on all
//! three as if it were collective (on U14_B it lowers the replayed torque's correlation
//! with OpenFAST's from 0.935 to 0.697). `OUT` gets `Time [s], RtAeroMxh [N-m],
//! RtAeroFxh [N], OoPDefl1 [m], RtVAvgxh [m/s]`, to be compared with the record's own.

use std::io::Write;
use towerwse::aero::openfast::{import_openfast, shipped::shipped};
use towerwse::aero::turbine::Turbine;
use towerwse::aero::unsteady::UnsteadyAero;
use towerwse::io::{FullField, Record};
use towerwse::sim::control::{Actuators, Commands, Measurements};
use towerwse::sim::plant::{Plant, PlantState};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let all: Vec<String> = std::env::args().collect();
    let flag = |f: &str| all.iter().any(|a| a == f);
    let force_unsteady = flag("--unsteady");
    let quasi_steady_inflow = flag("--quasi-steady-inflow");
    let recorded_flap = flag("--recorded-flap");
    let args: Vec<&String> = all.iter().filter(|a| !a.starts_with("--")).collect();
    if args.len() < 4 {
        return Err(
            "usage: replay_aero RECORD WIND OUT.csv [TURBINE] [--unsteady] \
                    [--quasi-steady-inflow] [--recorded-flap]"
                .into(),
        );
    }
    let record = Record::read(args[1])?;
    let wind = FullField::read(args[2])?;
    let name = args.get(4).map_or("nrel-5mw", |s| s.as_str());
    let mut turbine = if name.ends_with(".fst") {
        let (_, opts) = shipped("nrel-5mw").ok_or("no shipped options")?;
        import_openfast(std::path::Path::new(name), &opts)?
    } else {
        Turbine::load(name)?
    };
    if force_unsteady && turbine.unsteady_aero.is_none() {
        turbine.unsteady_aero = Some(UnsteadyAero {
            ua_mod: 3,
            speed_of_sound_m_s: 335.0,
        });
        turbine.validate()?;
    }
    if quasi_steady_inflow {
        turbine.dynamic_inflow = None;
    }
    let plant = Plant::new(&turbine);
    eprintln!(
        "{}: unsteady airfoil model {}, dynamic BEM {}, flap {}",
        turbine.name,
        if plant.unsteady_len() == 0 {
            "off"
        } else {
            "on (UA_Mod 3)"
        },
        match turbine.dynamic_inflow {
            None => "off".to_string(),
            Some(d) => format!("on (DBEMT_Mod {})", d.dbemt_mod),
        },
        if recorded_flap {
            "blade 1's recorded"
        } else {
            "simulated"
        }
    );
    let channel = |name: &str| -> Result<&[f64], String> {
        record
            .channel(name)
            .map(|c| c.values.as_slice())
            .ok_or_else(|| format!("{}: no channel {name}", args[1]))
    };
    let azimuth = channel("Azimuth")?;
    let rotor_speed = channel("RotSpeed")?;
    let pitch = channel("BldPitch1")?;
    let tower_top = channel("TTDspFA")?;
    let tower_velocity = channel("YawBrTVxp")?;
    let flap = channel("OoPDefl1")?;
    let generator_torque = channel("GenTq")?;
    let time = &record.time_s;
    let n = time.len();
    if n < 3 {
        return Err(format!("{}: fewer than 3 samples", args[1]).into());
    }
    let dd = &turbine.drivetrain;
    let torque_scale = if record.channel("GenTq").is_some_and(|c| c.unit == "kN-m") {
        1000.0
    } else {
        1.0
    };
    let mut out = std::io::BufWriter::new(std::fs::File::create(args[3])?);
    writeln!(
        out,
        "Time [s],RtAeroMxh [N-m],RtAeroFxh [N],OoPDefl1 [m],RtVAvgxh [m/s]"
    )?;
    let omega0 = rotor_speed[1] * std::f64::consts::PI / 30.0;
    let mut s = PlantState {
        blade_flap_m: [flap[1]; 3],
        blade_flap_velocity_m_s: [0.0; 3],
        ..towerwse::sim::steady::steady_start(&turbine, 10.0)?
    };
    s.rotor_speed_rad_s = omega0;
    plant.settle_blades(&wind, &mut s);
    if !recorded_flap {
        s.blade_flap_m = [flap[1]; 3];
        s.blade_flap_velocity_m_s = [0.0; 3];
    }
    for k in 1..n - 1 {
        let dt = time[k] - time[k - 1];
        let omega = rotor_speed[k] * std::f64::consts::PI / 30.0;
        s.time_s = time[k];
        s.azimuth_rad = azimuth[k].to_radians();
        s.rotor_speed_rad_s = omega;
        s.generator_lss_speed_rad_s = omega;
        s.tower_top_m = tower_top[k];
        s.tower_top_velocity_m_s = tower_velocity[k];
        s.pitch_rad = pitch[k].to_radians();
        let q_gen = generator_torque[k] * torque_scale;
        s.generator_torque_n_m = q_gen;
        // The shaft carries the generator's torque: a flap's reaction sees the rotor's.
        s.drivetrain_twist_rad = if dd.torsional_stiffness_n_m_per_rad > 0.0 {
            dd.gearbox_ratio * q_gen / dd.gearbox_efficiency / dd.torsional_stiffness_n_m_per_rad
        } else {
            0.0
        };
        if recorded_flap {
            let rate = (flap[k + 1] - flap[k - 1]) / (time[k + 1] - time[k - 1]);
            s.blade_flap_m = [flap[k]; 3];
            s.blade_flap_velocity_m_s = [rate; 3];
        }
        let (loads, m) = plant.measure(&wind, dt, &mut s);
        writeln!(
            out,
            "{},{},{},{},{}",
            time[k], loads.torque_n_m, loads.thrust_n, s.blade_flap_m[0], loads.rotor_avg_wind_m_s
        )?;
        let cmd = Commands {
            pitch_rad: [s.pitch_rad; 3],
            generator_torque_n_m: q_gen,
        };
        let m = Measurements {
            generator_speed_rad_s: omega * dd.gearbox_ratio,
            ..m
        };
        plant.advance(
            time[k + 1] - time[k],
            &mut s,
            &loads,
            &m,
            &cmd,
            &Actuators::direct(),
        );
    }
    Ok(())
}
