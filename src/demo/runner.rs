//! Run a packaged FMU through its C ABI (imported with the `fmi` crate) over a record
//! of measurements: what a co-simulation master does, for the CLI and the demo.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use std::path::Path;

use crate::fmi2::variables::vr;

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
    ];
    let mut vals = [0.0; 4];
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
        out.valid.push(valid[0] != 0);
    }
    inst.terminate()
        .map_err(call("fmi2Terminate", n as f64 * inputs.step_s))?;
    Ok(out)
}
