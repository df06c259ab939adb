//! Controller-design study: the towerwse estimate inside the controller's loop.
//!
//! Turbulent cases across the operating range (IEC Kaimal fields, several seeds), each
//! simulated four ways ([`Variant`]):
//!
//! - (a) a DISCON library (ROSCO) with its own wind speed estimator (`WE_Mode = 2`, EKF);
//! - (b) the same library fed the towerwse estimate as its hub wind (`WE_Mode = 0`);
//! - (c) the built-in controller;
//! - (d) the built-in controller with the estimate as a pitch feed-forward
//!   ([`feed::Feed::PitchFeedForward`]).
//!
//! Metrics per run over the window after the start-up ([`RunMetrics`]): rotor speed
//! standard deviation and largest overspeed, pitch travel, power mean and standard
//! deviation, the tower-base fore-aft and blade-root out-of-plane damage-equivalent loads
//! ([`rainflow`], 1 Hz equivalent, Wöhler m = 4 for the steel tower, m = 10 for the
//! composite blade), and the estimate's RMS error against the rotor-averaged wind.

pub mod feed;
pub mod rainflow;

use std::path::{Path, PathBuf};

use crate::aero::turbine::Turbine;
use crate::calibration::Calibration;
use crate::estimator::{Overrides, WindSpeedEstimator};
use crate::sim::control::{Actuators, SimError};
use crate::sim::controller::Controller;
use crate::sim::discon::{Discon, DisconParameters};
use crate::sim::plant::Sample;
use crate::sim::run::initial_state;
use crate::sim::steady::operating_point;
use crate::sim::{simulate_with, SimOptions};
use crate::wind::turbulence::{GridSpec, TurbulenceConfig, TurbulenceLevel};
use crate::wind::IecTurbulenceClass;
use feed::{EstimateFeed, Feed, FeedForward};

/// Errors of the study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A simulation failed.
    #[error("case {case}, {variant}: {source}")]
    Sim {
        /// The case.
        case: String,
        /// The variant.
        variant: &'static str,
        /// The cause.
        source: Box<SimError>,
    },
    /// The controller library failed to load.
    #[error(transparent)]
    Discon(#[from] crate::sim::discon::DisconError),
    /// The estimator could not be built from the calibration.
    #[error("estimator from the calibration: {0}")]
    Estimator(#[from] crate::estimator::thrust::EstimatorError),
    /// The turbulent field could not be generated.
    #[error(transparent)]
    Wind(#[from] crate::wind::WindError),
    /// The steady pitch curve failed.
    #[error(transparent)]
    Aero(#[from] crate::aero::error::AeroError),
    /// Reading or writing the controller's input file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The controller's input file lacks a field the study sets.
    #[error("{path}: no `{field}` line")]
    MissingField {
        /// The file.
        path: PathBuf,
        /// The field.
        field: &'static str,
    },
    /// A setting is out of range.
    #[error("study setting `{name}` = {value}: {why}")]
    BadSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is expected.
        why: &'static str,
    },
}

/// The four ways each case runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Variant {
    /// (a) The library with its own estimator (ROSCO `WE_Mode = 2`).
    LibraryOwnEstimator,
    /// (b) The library fed the towerwse estimate (ROSCO `WE_Mode = 0`).
    LibraryTowerwseEstimate,
    /// (c) The built-in controller.
    Builtin,
    /// (d) The built-in controller with the estimate as a pitch feed-forward.
    BuiltinFeedForward,
}

impl Variant {
    /// All four, in the report's order.
    pub const ALL: [Variant; 4] = [
        Variant::LibraryOwnEstimator,
        Variant::LibraryTowerwseEstimate,
        Variant::Builtin,
        Variant::BuiltinFeedForward,
    ];

    /// A short label.
    pub fn label(self) -> &'static str {
        match self {
            Variant::LibraryOwnEstimator => "(a) ROSCO, own EKF",
            Variant::LibraryTowerwseEstimate => "(b) ROSCO, towerwse estimate",
            Variant::Builtin => "(c) built-in",
            Variant::BuiltinFeedForward => "(d) built-in + estimate feed-forward",
        }
    }
}

/// One turbulent case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// Mean hub-height wind [m/s].
    pub wind_m_s: f64,
    /// Turbulence seed.
    pub seed: u64,
}

impl Case {
    /// `U14_s2`.
    pub fn name(&self) -> String {
        format!("U{:02.0}_s{}", self.wind_m_s, self.seed)
    }
}

/// Study settings.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySettings {
    /// The cases.
    pub cases: Vec<Case>,
    /// Simulated time per run [s].
    pub duration_s: f64,
    /// Start-up left out of the metrics [s].
    pub skip_s: f64,
    /// Simulator time step [s].
    pub dt_s: f64,
    /// IEC turbulence class.
    pub class: IecTurbulenceClass,
    /// Grid points per side of the turbulent fields.
    pub grid: usize,
    /// Gain of the pitch feed-forward of variant (d) [1].
    pub feed_forward_gain: f64,
}

/// Metrics of one run over the window after the start-up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunMetrics {
    /// Standard deviation of the rotor speed [rpm].
    pub rotor_speed_std_rpm: f64,
    /// Largest rotor speed over rated, relative [%] (negative if never reached).
    pub max_overspeed_pct: f64,
    /// Pitch travel, `Σ |Δβ|`, per second of window [deg/s].
    pub pitch_travel_deg_s: f64,
    /// Mean electrical power [kW].
    pub power_mean_kw: f64,
    /// Standard deviation of the electrical power [kW].
    pub power_std_kw: f64,
    /// Tower-base fore-aft DEL, m = 4, 1 Hz [kN m].
    pub tower_del_knm: f64,
    /// Blade-1 root out-of-plane DEL, m = 10, 1 Hz [kN m].
    pub blade_del_knm: f64,
    /// RMS error of the estimate fed to the controller against the rotor-averaged wind
    /// (NaN when the run feeds none) [m/s].
    pub estimate_rmse_m_s: f64,
}

/// One run.
#[derive(Debug, Clone)]
pub struct Run {
    /// The case.
    pub case: Case,
    /// The variant.
    pub variant: Variant,
    /// Its metrics.
    pub metrics: RunMetrics,
    /// The samples.
    pub samples: Vec<Sample>,
    /// The estimate at every step, where one is fed [m/s].
    pub estimates_m_s: Vec<f64>,
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt()
}

/// The metrics of `samples` after `skip_s` [s]; `rated_rotor_speed_rad_s` for the
/// overspeed; `estimates` (one per sample, or empty) for the estimate's error.
pub fn metrics(
    samples: &[Sample],
    estimates: &[f64],
    skip_s: f64,
    rated_rotor_speed_rad_s: f64,
) -> RunMetrics {
    let first = samples.partition_point(|s| s.time_s < skip_s);
    let w = &samples[first..];
    if w.len() < 2 {
        return RunMetrics {
            estimate_rmse_m_s: f64::NAN,
            ..RunMetrics::default()
        };
    }
    let span = w[w.len() - 1].time_s - w[0].time_s;
    let rpm = 60.0 / (2.0 * std::f64::consts::PI);
    let col = |f: &dyn Fn(&Sample) -> f64| w.iter().map(f).collect::<Vec<f64>>();
    let speed = col(&|s| s.rotor_speed_rad_s);
    let power = col(&|s| s.generator_power_w / 1e3);
    let pitch_travel: f64 = w
        .windows(2)
        .map(|p| (p[1].pitch_rad - p[0].pitch_rad).abs())
        .sum::<f64>()
        .to_degrees();
    let max_speed = speed.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let estimate_rmse_m_s = if estimates.len() == samples.len() {
        let e = &estimates[first..];
        let se: f64 = e
            .iter()
            .zip(w)
            .map(|(v, s)| (v - s.rotor_avg_wind_m_s).powi(2))
            .sum();
        (se / e.len() as f64).sqrt()
    } else {
        f64::NAN
    };
    RunMetrics {
        rotor_speed_std_rpm: std_dev(&speed) * rpm,
        max_overspeed_pct: 100.0 * (max_speed / rated_rotor_speed_rad_s - 1.0),
        pitch_travel_deg_s: pitch_travel / span.max(1e-9),
        power_mean_kw: power.iter().sum::<f64>() / power.len() as f64,
        power_std_kw: std_dev(&power),
        tower_del_knm: rainflow::damage_equivalent_load(
            &col(&|s| s.tower_base_moment_n_m / 1e3),
            4.0,
            span,
        ),
        blade_del_knm: rainflow::damage_equivalent_load(
            &col(&|s| s.root_oop_moment_n_m / 1e3),
            10.0,
            span,
        ),
        estimate_rmse_m_s,
    }
}

/// Writes a copy of the DISCON input `input` into `dir` as `name`, with `WE_Mode` set to
/// `we_mode` and `PerfFileName` made absolute (ROSCO reads it relative to the input).
pub fn discon_input_with_we_mode(
    input: &Path,
    dir: &Path,
    name: &str,
    we_mode: u32,
) -> Result<PathBuf, StudyError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| StudyError::Io { path, source }
    };
    let text = std::fs::read_to_string(input).map_err(io(input))?;
    let base = input
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    let base = std::fs::canonicalize(&base).map_err(io(&base))?;
    let (mut saw_we, mut saw_perf) = (false, false);
    let mut out = String::with_capacity(text.len() + 256);
    for line in text.lines() {
        let mut tokens = line.split_whitespace();
        let value = tokens.next().unwrap_or("");
        let key = tokens.next().unwrap_or("");
        // "value ! Key - description": the key follows the bang.
        let key = if key == "!" {
            tokens.next().unwrap_or("")
        } else {
            key
        };
        if key == "WE_Mode" {
            saw_we = true;
            let rest = &line[line.find(value).unwrap_or(0) + value.len()..];
            out.push_str(&format!("{we_mode}{rest}\n"));
        } else if key == "PerfFileName" {
            saw_perf = true;
            let file = value.trim_matches('"');
            let abs = if Path::new(file).is_absolute() {
                PathBuf::from(file)
            } else {
                base.join(file)
            };
            let rest = &line[line.find(value).unwrap_or(0) + value.len()..];
            out.push_str(&format!("\"{}\"{rest}\n", abs.display()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    if !saw_we {
        return Err(StudyError::MissingField {
            path: input.into(),
            field: "WE_Mode",
        });
    }
    if !saw_perf {
        return Err(StudyError::MissingField {
            path: input.into(),
            field: "PerfFileName",
        });
    }
    let path = dir.join(name);
    std::fs::write(&path, out).map_err(io(&path))?;
    Ok(path)
}

/// The steady pitch curve of `turbine` from 3 to 25 m/s every 0.5 m/s.
pub fn steady_pitch_curve(turbine: &Turbine) -> Result<(Vec<f64>, Vec<f64>), StudyError> {
    let mut v = Vec::new();
    let mut p = Vec::new();
    for k in 0..=44 {
        let w = 3.0 + 0.5 * k as f64;
        let op = operating_point(turbine, w)?;
        v.push(w);
        p.push(op.pitch_rad);
    }
    Ok((v, p))
}

/// Everything the runs share.
pub struct Study<'a> {
    /// The turbine.
    pub turbine: &'a Turbine,
    /// The controller library.
    pub library: &'a Path,
    /// Its input with `WE_Mode = 2`.
    pub input_own: PathBuf,
    /// Its input with `WE_Mode = 0`.
    pub input_fed: PathBuf,
    /// The calibration of the estimator.
    pub calibration: &'a Calibration,
    /// Where the library writes its logs.
    pub log_dir: PathBuf,
    /// Settings.
    pub settings: StudySettings,
    /// The steady pitch curve for the feed-forward.
    pub pitch_curve: (Vec<f64>, Vec<f64>),
}

impl Study<'_> {
    /// The turbulent field of `case`.
    pub fn wind(&self, case: &Case) -> Result<crate::wind::WindField, StudyError> {
        let t = self.turbine;
        let mut cfg = TurbulenceConfig::new(
            t.rotor.hub_height_m,
            case.wind_m_s,
            TurbulenceLevel::Iec(self.settings.class),
            GridSpec::for_rotor(2.0 * t.rotor.rotor_radius_m, self.settings.grid),
        );
        cfg.seed = case.seed;
        cfg.dt_s = 0.05;
        cfg.nt = ((self.settings.duration_s + 10.0) / cfg.dt_s).ceil() as usize;
        cfg.nt += cfg.nt % 2;
        Ok(cfg.generate()?)
    }

    /// Runs `case` the way `variant` says, in `wind`.
    pub fn run(
        &self,
        case: &Case,
        variant: Variant,
        wind: &crate::wind::WindField,
    ) -> Result<Run, StudyError> {
        let t = self.turbine;
        let s = &self.settings;
        let opts = SimOptions {
            duration_s: s.duration_s,
            dt_s: s.dt_s,
            initial_wind_m_s: case.wind_m_s,
            progress: false,
        };
        let steps = (s.duration_s / s.dt_s).round() as usize + 1;
        let wrap = |e: SimError| StudyError::Sim {
            case: case.name(),
            variant: variant.label(),
            source: Box::new(e),
        };
        let estimator = || WindSpeedEstimator::new(self.calibration, &Overrides::default());
        let ts = self.calibration.tower_model.sample_time_s;
        let rho = t.environment.air_density_kg_m3;
        let params = DisconParameters::for_turbine(t, s.dt_s);
        let log = |tag: &str| self.log_dir.join(format!("{}_{tag}.SrvD", case.name()));
        let (samples, estimates) = match variant {
            Variant::LibraryOwnEstimator => {
                let mut d = Discon::load(self.library, &self.input_own, &log("a"), params)?;
                let x =
                    simulate_with(t, wind, &opts, &mut d, &Actuators::direct()).map_err(wrap)?;
                (x, Vec::new())
            }
            Variant::LibraryTowerwseEstimate => {
                let d = Discon::load(self.library, &self.input_fed, &log("b"), params)?;
                let mut f = EstimateFeed::new(d, estimator()?, Feed::HubWind, ts, rho, steps);
                let x =
                    simulate_with(t, wind, &opts, &mut f, &Actuators::direct()).map_err(wrap)?;
                (x, f.estimates_m_s)
            }
            Variant::Builtin | Variant::BuiltinFeedForward => {
                let s0 = initial_state(t, &opts)?;
                let n = t.drivetrain.gearbox_ratio;
                let c = Controller::new(t, s0.rotor_speed_rad_s * n, s0.pitch_rad);
                let act = Controller::actuators();
                if variant == Variant::Builtin {
                    let mut c = c;
                    (
                        simulate_with(t, wind, &opts, &mut c, &act).map_err(wrap)?,
                        Vec::new(),
                    )
                } else {
                    let ff = FeedForward {
                        wind_m_s: self.pitch_curve.0.clone(),
                        pitch_rad: self.pitch_curve.1.clone(),
                        fast_corner_rad_s: 1.0,
                        slow_corner_rad_s: 0.05,
                        gain: s.feed_forward_gain,
                    };
                    let mut act = act;
                    act.max_pitch_rate_rad_s = t
                        .pitch_controller
                        .max_pitch_rate_rad_s
                        .unwrap_or(f64::INFINITY);
                    act.min_pitch_rad = t.pitch_controller.min_pitch_rad;
                    act.max_pitch_rad = t.pitch_controller.max_pitch_rad;
                    let mut f = EstimateFeed::new(
                        c,
                        estimator()?,
                        Feed::PitchFeedForward(ff),
                        ts,
                        rho,
                        steps,
                    );
                    let x = simulate_with(t, wind, &opts, &mut f, &act).map_err(wrap)?;
                    (x, f.estimates_m_s)
                }
            }
        };
        let metrics = metrics(
            &samples,
            &estimates,
            s.skip_s,
            t.operation.rated_rotor_speed_rad_s,
        );
        Ok(Run {
            case: *case,
            variant,
            metrics,
            samples,
            estimates_m_s: estimates,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discon_copy_sets_we_mode_and_absolute_table() {
        let tmp = tempfile::tempdir().unwrap();
        let src = tmp.path().join("in");
        std::fs::create_dir_all(&src).unwrap();
        let input = src.join("DISCON.IN");
        std::fs::write(
            &input,
            "2                   ! WE_Mode         - Wind speed estimator mode\n\"Cp.txt\"      ! PerfFileName      - File\n1 ! Other\n",
        )
        .unwrap();
        let out = discon_input_with_we_mode(&input, tmp.path(), "WE0.IN", 0).unwrap();
        let text = std::fs::read_to_string(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines[0].starts_with("0                   ! WE_Mode"),
            "{text}"
        );
        let abs = std::fs::canonicalize(&src).unwrap().join("Cp.txt");
        assert!(
            lines[1].starts_with(&format!("\"{}\"", abs.display())),
            "{text}"
        );
        assert_eq!(lines[2], "1 ! Other");
        std::fs::write(&input, "1 ! Other\n").unwrap();
        let e = discon_input_with_we_mode(&input, tmp.path(), "x.IN", 0).unwrap_err();
        assert!(e.to_string().contains("WE_Mode"), "{e}");
    }

    #[test]
    fn metrics_of_a_known_run() {
        // 100 s at 10 Hz: rotor speed 1 ± 0.1 rad/s sine, pitch ramping 0 → 0.1 rad,
        // power constant, tower moment a 1 Hz sine of amplitude 1 MN m.
        let samples: Vec<Sample> = (0..=1000)
            .map(|k| {
                let t = k as f64 * 0.1;
                Sample {
                    time_s: t,
                    rotor_speed_rad_s: 1.0 + 0.1 * (0.5 * t).sin(),
                    pitch_rad: 0.001 * t,
                    generator_power_w: 2e6,
                    tower_base_moment_n_m: 1e6 * (2.0 * std::f64::consts::PI * 0.25 * t).sin(),
                    rotor_avg_wind_m_s: 10.0,
                    ..Sample::default()
                }
            })
            .collect();
        let est = vec![10.5; samples.len()];
        let m = metrics(&samples, &est, 0.0, 1.0);
        let rpm = 60.0 / (2.0 * std::f64::consts::PI);
        assert!(
            (m.rotor_speed_std_rpm / (0.1 / 2f64.sqrt() * rpm) - 1.0).abs() < 0.05,
            "{m:?}"
        );
        assert!((m.max_overspeed_pct - 10.0).abs() < 0.1, "{m:?}");
        assert!(
            (m.pitch_travel_deg_s - 0.001f64.to_degrees()).abs() < 1e-9,
            "{m:?}"
        );
        assert!((m.power_mean_kw - 2000.0).abs() < 1e-9 && m.power_std_kw < 1e-9);
        // 25 cycles of range 2000 kN m in 100 s: DEL = 2000 (25/100)^(1/4).
        let expect = 2000.0 * 0.25f64.powf(0.25);
        assert!(
            (m.tower_del_knm / expect - 1.0).abs() < 0.02,
            "{m:?} vs {expect}"
        );
        assert!((m.estimate_rmse_m_s - 0.5).abs() < 1e-12);
        assert!(metrics(&samples, &[], 0.0, 1.0).estimate_rmse_m_s.is_nan());
    }
}
