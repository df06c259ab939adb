//! The demo's wind cases, their simulation, and the FMU runs on them.

use crate::aero::turbine::Turbine;
use crate::evaluate::runner::{self, Inputs};
use crate::io::ChannelMap;
use crate::io::Record;
use crate::pipeline::{self, Metrics, Signals};
use crate::sim::SimOptions;
use crate::wind::iec::IecTurbulenceClass;
use crate::wind::source::WindSource;
use crate::wind::turbulence::{GridSpec, TurbulenceConfig, TurbulenceLevel};
use crate::wind::uniform::UniformWind;
use crate::wind::WindField;
use std::path::Path;

/// Sample time of the simulator and the FMU [s].
pub const DT_S: f64 = 0.0125;
/// Start-up time left out of every error figure [s].
pub const SETTLE_S: f64 = 30.0;

/// A wind case.
#[derive(Debug, Clone, PartialEq)]
pub enum Case {
    /// Turbulent full field.
    Turbulent {
        /// Mean hub wind [m/s].
        mean_m_s: f64,
        /// Turbulence intensity [1]; `None`: IEC class B normal turbulence.
        ti: Option<f64>,
        /// Seed.
        seed: u64,
        /// Duration [s].
        duration_s: f64,
    },
    /// Uniform wind varying in time.
    Uniform {
        /// The wind.
        wind: UniformWind,
        /// Duration [s].
        duration_s: f64,
    },
}

impl Case {
    /// A turbulent case.
    pub fn turbulent(mean_m_s: f64, ti: Option<f64>, seed: u64, duration_s: f64) -> Case {
        Case::Turbulent {
            mean_m_s,
            ti,
            seed,
            duration_s,
        }
    }

    /// The paper's uniform staircase.
    pub fn uniform_steps(duration_s: f64) -> Case {
        Case::Uniform {
            wind: UniformWind::paper_steps(),
            duration_s,
        }
    }

    fn duration_s(&self) -> f64 {
        match self {
            Case::Turbulent { duration_s, .. } | Case::Uniform { duration_s, .. } => *duration_s,
        }
    }

    /// The full field of a turbulent case.
    pub fn field(&self, turbine: &Turbine) -> Result<Option<WindField>, super::DemoError> {
        let Case::Turbulent {
            mean_m_s,
            ti,
            seed,
            duration_s,
        } = self
        else {
            return Ok(None);
        };
        let level = match ti {
            Some(t) => TurbulenceLevel::Intensity(*t),
            None => TurbulenceLevel::Iec(IecTurbulenceClass::B),
        };
        let mut cfg = TurbulenceConfig::new(
            turbine.rotor.hub_height_m,
            *mean_m_s,
            level,
            GridSpec::for_rotor(2.0 * turbine.rotor.rotor_radius_m, 15),
        );
        cfg.dt_s = 0.05;
        cfg.nt = ((duration_s + 5.0) / cfg.dt_s).ceil() as usize;
        cfg.nt += cfg.nt % 2;
        cfg.seed = *seed;
        Ok(Some(cfg.generate()?))
    }
}

/// Simulate a case on the turbine.
pub fn simulate_case(
    turbine: &Turbine,
    case: &Case,
    progress: bool,
) -> Result<(Record, Option<WindField>), super::DemoError> {
    let field = case.field(turbine)?;
    let (wind, v0): (&dyn WindSource, f64) = match (case, &field) {
        (Case::Uniform { wind, .. }, _) => (wind, wind.hub_speed_at(0.0)),
        (Case::Turbulent { mean_m_s, .. }, Some(f)) => (f, *mean_m_s),
        _ => unreachable!("a turbulent case has a field"),
    };
    let opts = SimOptions {
        duration_s: case.duration_s(),
        dt_s: DT_S,
        initial_wind_m_s: v0,
        progress,
    };
    Ok((crate::sim::simulate(turbine, wind, &opts)?, field))
}

/// Simulate a case (record only).
pub fn simulate(
    turbine: &Turbine,
    case: &Case,
    progress: bool,
) -> Result<Record, super::DemoError> {
    Ok(simulate_case(turbine, case, progress)?.0)
}

/// A named test case.
#[derive(Debug, Clone, PartialEq)]
pub struct TestCase {
    /// Short name (file names).
    pub name: &'static str,
    /// Title (figures, tables).
    pub title: &'static str,
    /// The wind.
    pub case: Case,
    /// Seed of the deflection sensor noise added to the FMU's input.
    pub noise_seed: u64,
}

/// What one test case gave.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Short name.
    pub name: String,
    /// Title.
    pub title: String,
    /// Time [s], after the settling time.
    pub time_s: Vec<f64>,
    /// True aerodynamic thrust [N].
    pub thrust_n: Vec<f64>,
    /// FMU thrust estimate [N].
    pub thrust_est_n: Vec<f64>,
    /// Rotor-averaged wind [m/s].
    pub rotor_avg_m_s: Vec<f64>,
    /// Hub-height wind [m/s].
    pub hub_m_s: Vec<f64>,
    /// FMU wind estimate [m/s].
    pub wind_est_m_s: Vec<f64>,
    /// Fraction of samples flagged valid.
    pub valid_fraction: f64,
    /// Mean of the wind over the field points inside the rotor disc [m/s] (hub wind for
    /// a uniform case).
    pub mean_rotor_plane_m_s: f64,
    /// Thrust estimate against the truth [N].
    pub thrust: Metrics,
    /// Wind estimate against the rotor-averaged wind [m/s].
    pub wind_vs_rotor_avg: Metrics,
    /// Wind estimate against the hub-height wind [m/s].
    pub wind_vs_hub: Metrics,
    /// Second stage alone, fed true thrust, ω and β, against the hub wind (Table 4).
    pub inverters_vs_hub: Vec<pipeline::InverterRow>,
    /// The same against the rotor-averaged wind.
    pub inverters_vs_rotor_avg: Vec<pipeline::InverterRow>,
    /// The full field (turbulent cases) for the correlation map.
    pub field: Option<WindField>,
    /// Rotor radius [m] and hub height [m].
    pub rotor: (f64, f64),
}

/// Simulate a test case, run the FMU on it (the deflection with white sensor noise of
/// standard deviation `noise_std_m` [m] added), and compute the figures.
pub fn run_case(
    turbine: &Turbine,
    refs: &super::References,
    fmu: &Path,
    t: &TestCase,
    noise_std_m: f64,
    dir: &Path,
) -> Result<CaseResult, super::DemoError> {
    println!("   {}: simulating", t.title);
    let (rec, field) = simulate_case(turbine, &t.case, true)?;
    crate::io::write_csv(&rec, &super::record_path(dir, t.name))?;
    let s = Signals::from_record(&rec, &ChannelMap::default())?;
    let hub = rec.signal(crate::io::Role::HubWind, &ChannelMap::default())?;
    let rho = turbine.environment.air_density_kg_m3;
    let out = runner::run(
        fmu,
        &Inputs {
            step_s: s.dt_s,
            // What a sensor would measure: the simulated deflection plus its noise.
            deflection_m: s
                .with_deflection_noise(noise_std_m, t.noise_seed)?
                .deflection_m,
            rotor_speed_rad_s: s.rotor_speed_rad_s.clone(),
            pitch_rad: s.pitch_rad.clone(),
            // The fused default reads it; the two-stage estimators ignore it.
            generator_torque_n_m: s.generator_torque_n_m.clone(),
            air_density_kg_m3: rho,
            ..Inputs::default()
        },
        &[],
    )?;
    let k0 = (SETTLE_S / s.dt_s) as usize;
    let r = turbine.rotor.rotor_radius_m;
    let z_hub = turbine.rotor.hub_height_m;
    let mean_rotor_plane = match &field {
        Some(f) => disc_mean(f, r, z_hub, k0 as f64 * s.dt_s),
        None => hub[k0..].iter().sum::<f64>() / (hub.len() - k0) as f64,
    };
    let tail = |v: &[f64]| v[k0..].to_vec();
    let sig_tail = s.slice(k0..s.len());
    let mut hub_sig = sig_tail.clone();
    hub_sig.wind_m_s = tail(&hub);
    let radius = turbine.rotor.rotor_radius_m;
    let cal = &refs.calibration;
    let inv_hub = pipeline::compare_inverters(
        cal,
        &refs.exact,
        &refs.rbf,
        &pipeline::records_for(&[hub_sig], rho, radius),
    )?;
    let inv_avg = pipeline::compare_inverters(
        cal,
        &refs.exact,
        &refs.rbf,
        &pipeline::records_for(&[sig_tail], rho, radius),
    )?;
    let res = CaseResult {
        name: t.name.into(),
        title: t.title.into(),
        time_s: tail(&rec.time_s),
        thrust_n: tail(&s.thrust_n),
        thrust_est_n: tail(&out.thrust_n),
        rotor_avg_m_s: tail(&s.wind_m_s),
        hub_m_s: tail(&hub),
        wind_est_m_s: tail(&out.wind_speed_m_s),
        valid_fraction: out.valid[k0..].iter().filter(|&&v| v).count() as f64
            / (out.valid.len() - k0) as f64,
        mean_rotor_plane_m_s: mean_rotor_plane,
        thrust: Metrics::of(&out.thrust_n[k0..], &s.thrust_n[k0..], s.dt_s)?,
        wind_vs_rotor_avg: Metrics::of(&out.wind_speed_m_s[k0..], &s.wind_m_s[k0..], s.dt_s)?,
        wind_vs_hub: Metrics::of(&out.wind_speed_m_s[k0..], &hub[k0..], s.dt_s)?,
        inverters_vs_hub: inv_hub,
        inverters_vs_rotor_avg: inv_avg,
        field,
        rotor: (r, z_hub),
    };
    println!(
        "   {}: thrust {} kN | wind vs rotor-averaged {} m/s",
        t.title,
        res.thrust.scaled(1e-3),
        res.wind_vs_rotor_avg
    );
    Ok(res)
}

/// Mean of u over the field's grid points inside the rotor disc, after `t0` [s].
fn disc_mean(f: &WindField, r: f64, z_hub: f64, t0: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    let it0 = (t0 / f.dt_s) as usize;
    for iz in 0..f.z_m.len() {
        for iy in 0..f.y_m.len() {
            let d = (f.y_m[iy].powi(2) + (f.z_m[iz] - z_hub).powi(2)).sqrt();
            if d <= r {
                for it in it0..f.nt() {
                    sum += f64::from(f.u[f.index(it, iz, iy)]);
                    n += 1;
                }
            }
        }
    }
    sum / n.max(1) as f64
}

/// Print the paper's tables.
pub fn print_tables(results: &[CaseResult]) {
    println!("\nTable 2: mean absolute thrust error");
    for r in results {
        println!(
            "  {:<34} MAE {:7.2} kN  ({:.1} % of the mean thrust {:.1} kN)",
            r.title,
            r.thrust.mae / 1e3,
            100.0 * r.thrust.mae / r.thrust.mean_truth.abs().max(1.0),
            r.thrust.mean_truth / 1e3
        );
    }
    println!("\nTable 3: mean wind speeds [m/s]");
    println!(
        "  {:<34} {:>10} {:>10} {:>12}",
        "case", "estimated", "hub", "rotor plane"
    );
    for r in results {
        println!(
            "  {:<34} {:10.3} {:10.3} {:12.3}",
            r.title, r.wind_vs_hub.mean_estimate, r.wind_vs_hub.mean_truth, r.mean_rotor_plane_m_s
        );
    }
    println!("\nTable 4: second stage alone (true thrust, rotor speed and pitch), against the hub-height wind");
    for r in results {
        for i in &r.inverters_vs_hub {
            println!(
                "  {:<34} {:<20} MSE {:.4} m²/s²  MAE {:.3} m/s",
                r.title, i.name, i.mse_m2_s2, i.mae_m_s
            );
        }
    }
    println!("\nWind estimate against the rotor-averaged wind (RtVAvgxh)");
    for r in results {
        println!(
            "  {:<34} {}   valid {:.1} %",
            r.title,
            r.wind_vs_rotor_avg,
            100.0 * r.valid_fraction
        );
    }
}
