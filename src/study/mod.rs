//! Controller-design study: the towerwse estimate inside the controller's loop.
//!
//! Turbulent cases across the operating range (IEC Kaimal fields, several seeds), each
//! simulated in the ways of [`variant::Variant`]: ROSCO with its own EKF, ROSCO with the
//! towerwse estimate on one path or another, the built-in controller, and the built-in
//! controller with the estimate as a pitch feed-forward ([`feed`]).
//!
//! Metrics per run over the window after the start-up ([`metrics::RunMetrics`]): rotor
//! speed standard deviation and largest overspeed, pitch travel, power mean and standard
//! deviation, the tower-base fore-aft and blade-root out-of-plane damage-equivalent loads
//! ([`rainflow`], 1 Hz equivalent, Wöhler m = 4 for the steel tower, m = 10 for the
//! composite blade), and the estimate's RMS error against the rotor-averaged wind.
//! [`campaign`] runs the cases on several cores or as shards of a batch job; [`outputs`]
//! writes what a load study reads (OpenFAST `.out` series, `metrics.csv`); [`report`] the
//! report.

pub mod campaign;
pub mod feed;
pub mod metrics;
pub mod outputs;
pub mod rainflow;
pub mod report;
pub mod variant;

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
use std::collections::BTreeMap;

use crate::estimator::controller_signals::{SignalError, SignalSettings};
use feed::{EstimateFeed, Feed, FeedForward, FeedForwardForm, Signal};
use metrics::{metrics, RunMetrics};
use variant::{RoscoWind, Setup, Variant};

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
    /// A field of the controller's input file is not a number.
    #[error("{path}: `{field}` = {value:?} is not a number")]
    BadField {
        /// The file.
        path: PathBuf,
        /// The field.
        field: &'static str,
        /// Its text.
        value: String,
    },
    /// The estimate's controller signals could not be set up.
    #[error(transparent)]
    Signals(#[from] SignalError),
    /// Reading or writing a campaign file failed, or one is malformed.
    #[error("{path}: {why}")]
    Campaign {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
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

/// One turbulent case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// Mean hub-height wind [m/s].
    pub wind_m_s: f64,
    /// Turbulence seed.
    pub seed: u64,
}

impl Case {
    /// `U14_s2` (`U12.5_s2` for a fractional wind).
    pub fn name(&self) -> String {
        if self.wind_m_s.fract() == 0.0 {
            format!("U{:02.0}_s{}", self.wind_m_s, self.seed)
        } else {
            format!("U{}_s{}", self.wind_m_s, self.seed)
        }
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
    /// Gain of the pitch feed-forward [1].
    pub feed_forward_gain: f64,
    /// Fast corner of the LiDAR-style feed-forward, the estimate's coherence bandwidth
    /// [rad/s].
    pub ff_corner_rad_s: f64,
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
    /// The raw estimate at every step, where one is fed [m/s].
    pub estimates_m_s: Vec<f64>,
    /// The signal fed at every step (empty where none is) [m/s].
    pub fed_m_s: Vec<f64>,
}

/// Writes a copy of the DISCON input `input` into `dir` as `name`, with each `(field,
/// value)` of `set` written in place of the field's value and `PerfFileName` made
/// absolute (ROSCO reads it relative to the input). Every field of `set` must be there.
pub fn discon_input_with(
    input: &Path,
    dir: &Path,
    name: &str,
    set: &[(&'static str, String)],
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
    let mut saw = vec![false; set.len()];
    let mut saw_perf = false;
    let mut out = String::with_capacity(text.len() + 256);
    for line in text.lines() {
        let (value, key) = discon_line(line);
        let rest = &line[line.find(value).unwrap_or(0) + value.len()..];
        if let Some(k) = set.iter().position(|(f, _)| *f == key) {
            saw[k] = true;
            out.push_str(&format!("{}{rest}\n", set[k].1));
        } else if key == "PerfFileName" {
            saw_perf = true;
            let file = value.trim_matches('"');
            let abs = if Path::new(file).is_absolute() {
                PathBuf::from(file)
            } else {
                base.join(file)
            };
            out.push_str(&format!("\"{}\"{rest}\n", abs.display()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    if let Some(k) = saw.iter().position(|s| !s) {
        return Err(StudyError::MissingField {
            path: input.into(),
            field: set[k].0,
        });
    }
    if !saw_perf && !set.iter().any(|(f, _)| *f == "PerfFileName") {
        return Err(StudyError::MissingField {
            path: input.into(),
            field: "PerfFileName",
        });
    }
    let path = dir.join(name);
    std::fs::write(&path, out).map_err(io(&path))?;
    Ok(path)
}

/// "value ! Key - description" or "value Key": the value and the key.
fn discon_line(line: &str) -> (&str, &str) {
    let mut tokens = line.split_whitespace();
    let value = tokens.next().unwrap_or("");
    let key = tokens.next().unwrap_or("");
    let key = if key == "!" {
        tokens.next().unwrap_or("")
    } else {
        key
    };
    (value, key)
}

/// The numeric value of `field` in the DISCON input `input`.
pub fn discon_value(input: &Path, field: &'static str) -> Result<f64, StudyError> {
    let text = std::fs::read_to_string(input).map_err(|source| StudyError::Io {
        path: input.into(),
        source,
    })?;
    for line in text.lines() {
        let (value, key) = discon_line(line);
        if key == field {
            return value.parse::<f64>().map_err(|_| StudyError::BadField {
                path: input.into(),
                field,
                value: value.to_string(),
            });
        }
    }
    Err(StudyError::MissingField {
        path: input.into(),
        field,
    })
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

/// The DISCON input files of `variants` for `workers` workers, written into
/// `dir/worker<k>/` from `input`: per worker a copy of the performance table
/// (`PerfFileName`) and per variant run on the library `DISCON_<variant>.IN` with its
/// flags and `WE_Mode`, reading that copy. (A Fortran runtime refuses to open one file on
/// two units at once, so two workers in one process must not share a file.)
pub fn discon_inputs(
    input: &Path,
    dir: &Path,
    variants: &[Variant],
    workers: usize,
) -> Result<BTreeMap<(Variant, usize), PathBuf>, StudyError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| StudyError::Io { path, source }
    };
    let text = std::fs::read_to_string(input).map_err(io(input))?;
    let perf = text
        .lines()
        .map(discon_line)
        .find(|(_, k)| *k == "PerfFileName")
        .map(|(v, _)| v.trim_matches('"').to_string())
        .ok_or(StudyError::MissingField {
            path: input.into(),
            field: "PerfFileName",
        })?;
    let base = input.parent().unwrap_or(Path::new("."));
    let perf = if Path::new(&perf).is_absolute() {
        PathBuf::from(perf)
    } else {
        base.join(perf)
    };
    let mut out = BTreeMap::new();
    for w in 0..workers.max(1) {
        let wdir = dir.join(format!("worker{w}"));
        std::fs::create_dir_all(&wdir).map_err(io(&wdir))?;
        let perf_copy = wdir.join(
            perf.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "Cp_Ct_Cq.txt".into()),
        );
        std::fs::copy(&perf, &perf_copy).map_err(io(&perf))?;
        for &v in variants {
            if let Setup::Rosco { flags, wind } = v.setup() {
                let we = if wind == RoscoWind::OwnEkf { "2" } else { "0" };
                let mut set: Vec<(&'static str, String)> = vec![
                    ("WE_Mode", we.to_string()),
                    ("PerfFileName", format!("\"{}\"", perf_copy.display())),
                ];
                set.extend(flags.iter().map(|(f, x)| (*f, x.to_string())));
                let name = format!("DISCON_{}.IN", v.name());
                out.insert((v, w), discon_input_with(input, &wdir, &name, &set)?);
            }
        }
    }
    Ok(out)
}

/// Everything the runs share.
pub struct Study<'a> {
    /// The turbine.
    pub turbine: &'a Turbine,
    /// The controller library, one copy per worker (a DISCON library keeps its state in
    /// its module variables: two instances in one process need two files, as FAST.Farm
    /// does it).
    pub libraries: Vec<PathBuf>,
    /// The input file of each ROSCO variant for each worker.
    pub inputs: BTreeMap<(Variant, usize), PathBuf>,
    /// ROSCO's `WE_Mode = 0` hub-wind filter corner, `F_WECornerFreq / 10` [rad/s].
    pub hub_filter_corner_rad_s: f64,
    /// The calibration of the estimator.
    pub calibration: &'a Calibration,
    /// The signals a controller reads from the estimate.
    pub signals: SignalSettings,
    /// Where the library writes its logs.
    pub log_dir: PathBuf,
    /// Settings.
    pub settings: StudySettings,
    /// The steady pitch curve for the feed-forward.
    pub pitch_curve: (Vec<f64>, Vec<f64>),
}

impl<'a> Study<'a> {
    /// A study of the built-in controller's variants alone (no DISCON library): ROSCO's
    /// default hub-wind filter corner 0.020944 rad/s, the controller signals at ROSCO's
    /// `F_WECornerFreq` 0.20944 rad/s with a 0.32 Hz tower notch of damping 0.25, and the
    /// turbine's steady pitch curve for the feed-forward.
    pub fn builtin(
        turbine: &'a Turbine,
        calibration: &'a Calibration,
        log_dir: PathBuf,
        settings: StudySettings,
    ) -> Result<Study<'a>, StudyError> {
        Ok(Study {
            turbine,
            libraries: Vec::new(),
            inputs: BTreeMap::new(),
            hub_filter_corner_rad_s: 0.020944,
            calibration,
            signals: SignalSettings {
                corner_rad_s: 0.20944,
                tower_frequency_hz: 0.32,
                notch_damping: 0.25,
            },
            log_dir,
            settings,
            pitch_curve: steady_pitch_curve(turbine)?,
        })
    }
}

impl Study<'_> {
    /// `inner` fed the estimate as `how` says; `steps` of estimates reserved.
    fn feed<C: crate::sim::control::TurbineControl + feed::PitchIntegral>(
        &self,
        inner: C,
        how: Feed,
        steps: usize,
    ) -> Result<EstimateFeed<C>, StudyError> {
        let estimator = WindSpeedEstimator::new(self.calibration, &Overrides::default())?;
        Ok(EstimateFeed::new(
            inner,
            estimator,
            &self.signals,
            how,
            self.calibration.tower_model.sample_time_s,
            self.turbine.environment.air_density_kg_m3,
            steps,
        )?)
    }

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

    /// Runs `case` the way `variant` says, in `wind`, on worker `worker`'s copy of the
    /// library.
    pub fn run(
        &self,
        case: &Case,
        variant: Variant,
        wind: &crate::wind::WindField,
        worker: usize,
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
            variant: variant.name(),
            source: Box::new(e),
        };
        let feed = |inner, how| self.feed(inner, how, steps);
        let (samples, estimates, fed) = match variant.setup() {
            Setup::Rosco { wind: how, .. } => {
                let input = self
                    .inputs
                    .get(&(variant, worker))
                    .ok_or(StudyError::BadSetting {
                        name: "variant input file",
                        value: f64::NAN,
                        why: "no DISCON input was written for this variant",
                    })?;
                let library = &self.libraries[worker % self.libraries.len()];
                let log = self
                    .log_dir
                    .join(format!("{}_{}.SrvD", case.name(), variant.name()));
                let params = DisconParameters::for_turbine(t, s.dt_s);
                let d = Discon::load(library, input, &log, params)?;
                let act = Actuators::direct();
                let fed_as = match how {
                    RoscoWind::OwnEkf | RoscoWind::HubAnemometer => None,
                    RoscoWind::EstimateThroughWe0 => Some(Feed::HubWind(Signal::Raw)),
                    RoscoWind::Estimate(signal) => Some(Feed::RoscoEstimate {
                        signal,
                        hub_filter_corner_rad_s: self.hub_filter_corner_rad_s,
                    }),
                };
                match fed_as {
                    None => {
                        let mut d = d;
                        let x = simulate_with(t, wind, &opts, &mut d, &act).map_err(wrap)?;
                        (x, Vec::new(), Vec::new())
                    }
                    Some(how) => {
                        let mut f = feed(d, how)?;
                        let x = simulate_with(t, wind, &opts, &mut f, &act).map_err(wrap)?;
                        (x, f.estimates_m_s, f.fed_m_s)
                    }
                }
            }
            Setup::Builtin(ff) => {
                let s0 = initial_state(t, &opts)?;
                let n = t.drivetrain.gearbox_ratio;
                let c = Controller::new(t, s0.rotor_speed_rad_s * n, s0.pitch_rad);
                let mut act = Controller::actuators();
                match ff {
                    None => {
                        let mut c = c;
                        let x = simulate_with(t, wind, &opts, &mut c, &act).map_err(wrap)?;
                        (x, Vec::new(), Vec::new())
                    }
                    Some(design) => {
                        let ff = FeedForward {
                            wind_m_s: self.pitch_curve.0.clone(),
                            pitch_rad: self.pitch_curve.1.clone(),
                            signal: design.signal,
                            fast_corner_rad_s: design
                                .fast_corner_rad_s
                                .unwrap_or(s.ff_corner_rad_s),
                            slow_corner_rad_s: 0.05,
                            gain: s.feed_forward_gain,
                            form: design.form,
                        };
                        if design.form == FeedForwardForm::Position {
                            // The demand plus the feed-forward is limited by the actuator.
                            act.max_pitch_rate_rad_s = t
                                .pitch_controller
                                .max_pitch_rate_rad_s
                                .unwrap_or(f64::INFINITY);
                            act.min_pitch_rad = t.pitch_controller.min_pitch_rad;
                            act.max_pitch_rad = t.pitch_controller.max_pitch_rad;
                        }
                        let mut f = self.feed(c, Feed::PitchFeedForward(ff), steps)?;
                        let x = simulate_with(t, wind, &opts, &mut f, &act).map_err(wrap)?;
                        (x, f.estimates_m_s, f.fed_m_s)
                    }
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
            fed_m_s: fed,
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
        let out =
            discon_input_with(&input, tmp.path(), "WE0.IN", &[("WE_Mode", "0".into())]).unwrap();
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
        let e =
            discon_input_with(&input, tmp.path(), "x.IN", &[("WE_Mode", "0".into())]).unwrap_err();
        assert!(e.to_string().contains("WE_Mode"), "{e}");
        std::fs::write(&input, "0.2094 ! F_WECornerFreq - x\nabc ! PS_Mode\n").unwrap();
        assert_eq!(discon_value(&input, "F_WECornerFreq").unwrap(), 0.2094);
        let e = discon_value(&input, "PS_Mode").unwrap_err().to_string();
        assert!(e.contains("PS_Mode") && e.contains("abc"), "{e}");
        assert!(discon_value(&input, "WE_Mode").is_err());
    }
}
