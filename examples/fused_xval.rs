//! Cross-record (2-fold) comparison on two records of one turbine: calibrate with
//! `--thrust-estimator fused` on one record, run kf-rls, akf and fused on the other, and
//! ROSCO's `WE_Vw` (a `rosco.csv` beside the record) where there is one.
//!
//! `cargo run --release --example fused_xval -- TURBINE A.outb B.outb`
use std::path::{Path, PathBuf};
use towerwse::aero::Turbine;
use towerwse::calibration::ThrustMethod;
use towerwse::estimator::Overrides;
use towerwse::io::{ChannelMap, Record};
use towerwse::pipeline::{self, CalibrateOptions, Metrics, Signals};

fn rosco(path: &Path, s: &Signals) -> Option<Metrics> {
    let csv = path.parent()?.join("rosco.csv");
    let rec = Record::read(&csv).ok()?;
    let we = rec.channel("WE_Vw")?;
    // Align on time: the signals start at s.t0_s.
    let k0 = rec.time_s.iter().position(|&t| t >= s.t0_s - 1e-9)?;
    let n = s.len().min(we.values.len() - k0);
    let k1 = (pipeline::SETTLE_S / s.dt_s) as usize;
    Metrics::of(&we.values[k0 + k1..k0 + n], &s.wind_m_s[k1..n], s.dt_s).ok()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let turbine = Turbine::load(&args[1]).unwrap();
    let paths: Vec<PathBuf> = args[2..4].iter().map(PathBuf::from).collect();
    let map = ChannelMap::default();
    let sig: Vec<Signals> = paths
        .iter()
        .map(|p| Signals::read(p, &map, 60.0).unwrap())
        .collect();
    let rho = turbine.environment.air_density_kg_m3;
    for fold in 0..2 {
        let (fit, test) = (fold, 1 - fold);
        let opts = CalibrateOptions {
            method: ThrustMethod::Fused,
            ..CalibrateOptions::default()
        };
        let out = pipeline::calibrate(&turbine, &sig[fit..fit + 1], &opts, &|m| eprintln!("  {m}"))
            .unwrap();
        let cal = &out.calibration;
        let f = cal.fused.as_ref().unwrap();
        println!(
            "fit {} -> test {} (order {}, q_v {:e}, q_b {:e}, σ_ω {})",
            paths[fit].file_name().unwrap().to_string_lossy(),
            paths[test].file_name().unwrap().to_string_lossy(),
            cal.tower_model.order(),
            f.wind_process_noise_m2_per_s3,
            f.thrust_bias_process_noise_n2_per_s,
            f.rotor_speed_noise_std_rad_s
        );
        for m in [ThrustMethod::KfRls, ThrustMethod::Akf, ThrustMethod::Fused] {
            let o = Overrides {
                method: Some(m),
                ..Overrides::default()
            };
            let e = pipeline::evaluate(cal, &o, &sig[test], rho).unwrap();
            println!("  {:6} {}", m.name(), e.wind);
        }
        if let Some(r) = rosco(&paths[test], &sig[test]) {
            println!("  rosco  {r}");
        }
    }
}
