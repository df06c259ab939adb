//! `towerwse demo`: build the default FMU and run it through its C ABI.

use crate::package;
use crate::runner::{self, Inputs};
use crate::synthetic;
use std::path::PathBuf;

/// Arguments of `demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder for everything the demo writes.
    #[arg(long, default_value = "demo-output")]
    out_dir: PathBuf,
}

fn stats(est: &[f64], truth: &[f64]) -> (f64, f64) {
    let n = est.len() as f64;
    let rmse = (est
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let (ma, mb) = (est.iter().sum::<f64>() / n, truth.iter().sum::<f64>() / n);
    let cov: f64 = est
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - ma) * (b - mb))
        .sum();
    let va: f64 = est.iter().map(|a| (a - ma).powi(2)).sum();
    let vb: f64 = truth.iter().map(|b| (b - mb).powi(2)).sum();
    (rmse, cov / (va * vb).sqrt())
}

/// Run the demo.
pub fn run(a: Args) -> Result<(), super::CliError> {
    std::fs::create_dir_all(&a.out_dir)?;
    let fmu = a.out_dir.join("TowerWSE.fmu");
    let cal = super::build_fmu::default_calibration();
    package::build_fmu(&cal, &package::find_library()?, &fmu)?;
    println!("built {}", fmu.display());
    let case = synthetic::case(120.0, 1);
    let inputs = Inputs {
        step_s: case.dt_s,
        deflection_m: case.deflection_m.clone(),
        rotor_speed_rad_s: case.rotor_speed_rad_s.clone(),
        pitch_rad: case.pitch_rad.clone(),
        air_density_kg_m3: 1.225,
    };
    let out = runner::run(&fmu, &inputs, &[])?;
    let skip = (20.0 / case.dt_s) as usize;
    let (t_rmse, t_corr) = stats(&out.thrust_n[skip..], &case.thrust_n[skip..]);
    let (w_rmse, w_corr) = stats(&out.wind_speed_m_s[skip..], &case.wind_m_s[skip..]);
    println!("synthetic single-mode tower (0.4 Hz, 2 % damping), 120 s at 80 Hz, after 20 s:");
    println!(
        "  thrust: RMSE {:.2} kN, correlation {t_corr:.3}",
        t_rmse / 1e3
    );
    println!("  wind:   RMSE {w_rmse:.3} m/s, correlation {w_corr:.3}");
    println!("  t [s]   thrust est/true [kN]   wind est/true [m/s]");
    for k in (skip..case.thrust_n.len()).step_by(800) {
        println!(
            "  {:5.1}   {:7.1} / {:7.1}      {:5.2} / {:5.2}",
            k as f64 * case.dt_s,
            out.thrust_n[k] / 1e3,
            case.thrust_n[k] / 1e3,
            out.wind_speed_m_s[k],
            case.wind_m_s[k]
        );
    }
    Ok(())
}
