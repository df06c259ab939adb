//! Run a packaged FMU through its C ABI (imported with the `fmi` crate) over a record
//! of measurements: what a co-simulation master does, for the CLI and the demo.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use std::path::Path;

use crate::fmu::variables::vr;

/// Measurements over time, at the FMU's sample time or a multiple of it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Inputs {
    /// Communication step [s].
    pub step_s: f64,
    /// Tower-top fore-aft deflection [m].
    pub deflection_m: Vec<f64>,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: Vec<f64>,
    /// Blade pitch [rad].
    pub pitch_rad: Vec<f64>,
    /// Air density [kg/m³].
    pub air_density_kg_m3: f64,
    /// Tower-top fore-aft acceleration [m/s²], if measured (left unset otherwise).
    pub acceleration_m_s2: Option<Vec<f64>>,
    /// Tower-base fore-aft bending moment [N·m], if measured.
    pub base_moment_n_m: Option<Vec<f64>>,
    /// Generator torque [N·m], if measured.
    pub generator_torque_n_m: Option<Vec<f64>>,
}

impl Inputs {
    /// Every measurement a record holds, at its sample time: what a master connected to
    /// all of the turbine's sensors would feed the FMU.
    #[cfg(feature = "offline")]
    pub fn from_signals(s: &crate::pipeline::Signals, air_density_kg_m3: f64) -> Inputs {
        Inputs {
            step_s: s.dt_s,
            deflection_m: s.deflection_m.clone(),
            rotor_speed_rad_s: s.rotor_speed_rad_s.clone(),
            pitch_rad: s.pitch_rad.clone(),
            air_density_kg_m3,
            acceleration_m_s2: s.acceleration_m_s2.clone(),
            base_moment_n_m: s.base_moment_n_m.clone(),
            generator_torque_n_m: s.generator_torque_n_m.clone(),
        }
    }

    /// The optional inputs that are present, with their value references.
    fn optional(&self) -> Vec<(u32, &[f64])> {
        [
            (vr::TOWER_TOP_ACCELERATION, &self.acceleration_m_s2),
            (vr::TOWER_BASE_MOMENT, &self.base_moment_n_m),
            (vr::GENERATOR_TORQUE, &self.generator_torque_n_m),
        ]
        .into_iter()
        .filter_map(|(r, v)| v.as_deref().map(|v| (r, v)))
        .collect()
    }
}

/// What the FMU estimated, one value per communication step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outputs {
    /// Estimated thrust [N].
    pub thrust_n: Vec<f64>,
    /// Thrust standard deviation [N].
    pub thrust_std_n: Vec<f64>,
    /// Estimated rotor-effective wind [m/s].
    pub wind_speed_m_s: Vec<f64>,
    /// Tip-speed ratio [1].
    pub tip_speed_ratio: Vec<f64>,
    /// Standard deviation of the wind estimate [m/s] (0 unless the estimator is fused).
    pub wind_speed_std_m_s: Vec<f64>,
    /// Validity flag.
    pub valid: Vec<bool>,
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The FMU could not be imported or instantiated.
    #[error("{}: {message}", path.display())]
    Import {
        /// The FMU file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
    /// An FMI call failed.
    #[error("{call} failed at t = {time} s: {message}")]
    Call {
        /// The FMI function.
        call: &'static str,
        /// Simulation time [s].
        time: f64,
        /// Status reported.
        message: String,
    },
    /// The input series have different lengths.
    #[error("inputs have different lengths: deflection {0}, rotor speed {1}, pitch {2}")]
    Lengths(usize, usize, usize),
    /// An optional input series has a different length from the deflection's.
    #[error("input {vr} has {found} samples, the deflection {expected}")]
    OptionalLength {
        /// Value reference of the input.
        vr: u32,
        /// Samples of the deflection.
        expected: usize,
        /// Samples of this input.
        found: usize,
    },
}

/// The communication step size of `fmu`'s default experiment [s] (its sample time, for
/// the towerwse FMUs), if its model description declares one.
pub fn step_size(fmu: &Path) -> Result<Option<f64>, RunError> {
    use fmi::traits::FmiImport;
    let import: Fmi2Import = fmi::import::from_path(fmu).map_err(|e| RunError::Import {
        path: fmu.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(import
        .model_description()
        .default_experiment
        .as_ref()
        .and_then(|d| d.step_size))
}

/// True if `step_s` is a whole multiple (at least 1) of `sample_s` [s].
pub fn is_multiple(step_s: f64, sample_s: f64) -> bool {
    let q = step_s / sample_s;
    q >= 1.0 - 1e-9 && (q - q.round()).abs() < 1e-6
}

/// Import `fmu`, instantiate it, and step it over `inputs`; `set_up` may set
/// parameters before initialisation (value reference, value).
pub fn run(fmu: &Path, inputs: &Inputs, parameters: &[(u32, f64)]) -> Result<Outputs, RunError> {
    let n = inputs.deflection_m.len();
    if inputs.rotor_speed_rad_s.len() != n || inputs.pitch_rad.len() != n {
        return Err(RunError::Lengths(
            n,
            inputs.rotor_speed_rad_s.len(),
            inputs.pitch_rad.len(),
        ));
    }
    let optional = inputs.optional();
    if let Some(&(vr, v)) = optional.iter().find(|(_, v)| v.len() != n) {
        return Err(RunError::OptionalLength {
            vr,
            expected: n,
            found: v.len(),
        });
    }
    let imp_err = |e: fmi::Error| RunError::Import {
        path: fmu.to_path_buf(),
        message: e.to_string(),
    };
    let import: Fmi2Import = fmi::import::from_path(fmu).map_err(imp_err)?;
    let mut inst = import
        .instantiate_cs("towerwse-runner", false, false)
        .map_err(imp_err)?;
    let call = |call: &'static str, time: f64| {
        move |e: fmi::fmi2::Fmi2Error| RunError::Call {
            call,
            time,
            message: format!("{e:?}"),
        }
    };
    inst.setup_experiment(None, 0.0, None)
        .map_err(call("fmi2SetupExperiment", 0.0))?;
    inst.enter_initialization_mode()
        .map_err(call("fmi2EnterInitializationMode", 0.0))?;
    for &(r, v) in parameters {
        inst.set_real(&[r], &[v])
            .map_err(call("fmi2SetReal", 0.0))?;
    }
    inst.set_real(&[vr::AIR_DENSITY], &[inputs.air_density_kg_m3])
        .map_err(call("fmi2SetReal", 0.0))?;
    inst.exit_initialization_mode()
        .map_err(call("fmi2ExitInitializationMode", 0.0))?;
    let mut out = Outputs::default();
    let outs = [
        vr::THRUST,
        vr::THRUST_STD,
        vr::WIND_SPEED,
        vr::TIP_SPEED_RATIO,
        vr::WIND_SPEED_STD,
    ];
    let mut vals = [0.0; 5];
    let optional_vrs: Vec<u32> = optional.iter().map(|&(r, _)| r).collect();
    let mut optional_vals = vec![0.0; optional.len()];
    let mut valid = [0i32];
    for k in 0..n {
        let t = k as f64 * inputs.step_s;
        inst.set_real(
            &[vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH],
            &[
                inputs.deflection_m[k],
                inputs.rotor_speed_rad_s[k],
                inputs.pitch_rad[k],
            ],
        )
        .map_err(call("fmi2SetReal", t))?;
        if !optional.is_empty() {
            for (slot, (_, v)) in optional_vals.iter_mut().zip(&optional) {
                *slot = v[k];
            }
            inst.set_real(&optional_vrs, &optional_vals)
                .map_err(call("fmi2SetReal", t))?;
        }
        inst.do_step(t, inputs.step_s, true)
            .map_err(call("fmi2DoStep", t))?;
        inst.get_real(&outs, &mut vals)
            .map_err(call("fmi2GetReal", t))?;
        inst.get_boolean(&[vr::VALID], &mut valid)
            .map_err(call("fmi2GetBoolean", t))?;
        out.thrust_n.push(vals[0]);
        out.thrust_std_n.push(vals[1]);
        out.wind_speed_m_s.push(vals[2]);
        out.tip_speed_ratio.push(vals[3]);
        out.wind_speed_std_m_s.push(vals[4]);
        out.valid.push(valid[0] != 0);
    }
    inst.terminate()
        .map_err(call("fmi2Terminate", n as f64 * inputs.step_s))?;
    Ok(out)
}
