//! The online estimator: thrust from deflection ([`thrust`]), then wind from thrust
//! ([`crate::inverter`]); or both at once, the wind as the state of one extended Kalman
//! filter that sees the tower and the rotor ([`fused`], on the smooth aerodynamic surfaces
//! of [`aero_surface`]).
//!
//! Each sample: the thrust estimator ([`crate::estimator`]) turns the measured
//! deflection into a thrust estimate T; the normalised thrust
//! `r = T / (½ ρ π R⁴ ω²)` and the pitch β go through the inverter
//! ([`crate::inverter`]) to the tip-speed ratio λ; the wind is `v = ω R / λ`.
//!
//! Validity: below the minimum rotor speed the wind and λ are *held* at their last
//! values; outside the inverter's domain the inputs are *clamped* into it. Either way
//! the `valid` flag is false. Nothing is extrapolated silently.

pub mod aero_surface;
pub mod controller_signals;
pub mod cross_check;
pub mod fused;
pub mod monitor;
pub mod notch;
pub mod thrust;

use crate::calibration::{Calibration, ThrustMethod, ThrustOutput};
use crate::inverter::Inverter;
use crate::model::TowerSignal;
use std::f64::consts::PI;
use thrust::{EstimatorError, EstimatorSettings, ThrustEstimate, ThrustEstimator};

/// Highest wind speed an estimate may report while valid [m/s]: beyond every turbine's
/// cut-out (25-30 m/s) with a margin for gusts.
pub const MAX_WIND_M_S: f64 = 40.0;

/// Measurements for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurements {
    /// Tower-top fore-aft deflection [m].
    pub tower_top_deflection_m: f64,
    /// Tower-top fore-aft acceleration [m/s²] (used if the calibration's model has it).
    pub tower_top_acceleration_m_s2: f64,
    /// Tower-base fore-aft bending moment [N·m] (used if the calibration's model has it).
    pub tower_base_moment_n_m: f64,
    /// Generator torque on the high-speed shaft [N·m] (the fused estimator's input;
    /// OpenFAST's `GenTq` is in kN·m).
    pub generator_torque_n_m: f64,
    /// Rotor speed ω [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Collective blade pitch β [rad].
    pub blade_pitch_rad: f64,
    /// Air density ρ [kg/m³].
    pub air_density_kg_m3: f64,
}

impl Measurements {
    /// The measured value of a tower signal, in SI units.
    pub fn tower_signal(&self, s: TowerSignal) -> f64 {
        match s {
            TowerSignal::Deflection => self.tower_top_deflection_m,
            TowerSignal::Acceleration => self.tower_top_acceleration_m_s2,
            TowerSignal::Moment => self.tower_base_moment_n_m,
        }
    }
}

impl Default for Measurements {
    fn default() -> Self {
        Measurements {
            tower_top_deflection_m: 0.0,
            tower_top_acceleration_m_s2: 0.0,
            tower_base_moment_n_m: 0.0,
            generator_torque_n_m: 0.0,
            rotor_speed_rad_s: 0.0,
            blade_pitch_rad: 0.0,
            air_density_kg_m3: 1.225,
        }
    }
}

/// Estimates for one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimates {
    /// Estimated aerodynamic thrust [N].
    pub thrust_n: f64,
    /// Standard deviation of the thrust estimate [N].
    pub thrust_std_n: f64,
    /// Rotor-effective wind speed [m/s].
    pub wind_speed_m_s: f64,
    /// Tip-speed ratio λ [1].
    pub tip_speed_ratio: f64,
    /// Normalised thrust `T / (½ρπR⁴ω²)` = Ct/λ² [1] (0 below the minimum rotor speed).
    pub normalised_thrust: f64,
    /// True when the wind estimate is inside the inverter's domain and ω is high enough.
    pub valid: bool,
    /// Deflection innovation: measured minus predicted [m] (0 when the model's first
    /// output is not the deflection).
    pub deflection_innovation_m: f64,
    /// Predicted deflection before the measurement [m] (0 when the model's first output
    /// is not the deflection).
    pub deflection_prediction_m: f64,
    /// Standard deviation of the wind estimate [m/s] (fused; 0 for the two-stage
    /// estimators, which give none).
    pub wind_speed_std_m_s: f64,
    /// Aerodynamic rotor torque at the estimated wind [N·m] (fused; 0 otherwise).
    pub aerodynamic_torque_n_m: f64,
    /// The consistency monitor's bit set ([`monitor::status`]; 0: ok).
    pub status: i32,
}

impl Estimates {
    /// Replace every non-finite value by the last one (`held`), and clear `valid` if
    /// any was replaced. Returns true if any was.
    fn hold_nonfinite(&mut self, held: &Estimates) -> bool {
        // `x * 0` is 0 for finite x and NaN otherwise: the common case, all finite, in
        // one comparison.
        let probe = self.thrust_n * 0.0
            + self.thrust_std_n * 0.0
            + self.wind_speed_m_s * 0.0
            + self.tip_speed_ratio * 0.0
            + self.normalised_thrust * 0.0
            + self.deflection_innovation_m * 0.0
            + self.deflection_prediction_m * 0.0
            + self.wind_speed_std_m_s * 0.0
            + self.aerodynamic_torque_n_m * 0.0;
        if probe == 0.0 {
            return false;
        }
        let mut any = false;
        for (x, h) in [
            (&mut self.thrust_n, held.thrust_n),
            (&mut self.thrust_std_n, held.thrust_std_n),
            (&mut self.wind_speed_m_s, held.wind_speed_m_s),
            (&mut self.tip_speed_ratio, held.tip_speed_ratio),
            (&mut self.normalised_thrust, held.normalised_thrust),
            (
                &mut self.deflection_innovation_m,
                held.deflection_innovation_m,
            ),
            (
                &mut self.deflection_prediction_m,
                held.deflection_prediction_m,
            ),
            (&mut self.wind_speed_std_m_s, held.wind_speed_std_m_s),
            (
                &mut self.aerodynamic_torque_n_m,
                held.aerodynamic_torque_n_m,
            ),
        ] {
            if !x.is_finite() {
                *x = h;
                any = true;
            }
        }
        if any {
            self.valid = false;
        }
        any
    }
}

/// The complete online estimator.
#[derive(Debug, Clone, PartialEq)]
pub struct WindSpeedEstimator {
    stage: Stage,
    inverter: Inverter,
    rotor_radius_m: f64,
    min_rotor_speed_rad_s: f64,
    initial: Estimates,
    last: Estimates,
    /// Steps in which a non-finite estimate was replaced by the last finite one.
    held_nonfinite: u64,
    /// ½ π R⁴ [m⁴], the normalised thrust's denominator without ρ ω².
    half_pi_r4_m4: f64,
    /// The tower signals the model's outputs are, in order.
    signals: Vec<TowerSignal>,
    /// The model's first output is the deflection: the filters' first-output innovation
    /// and prediction are then the deflection outputs (else those are 0).
    deflection_first: bool,
    /// The measured outputs of the current step (preallocated, one per model output).
    y: Vec<f64>,
    /// An input the calibration needs has not been provided: every estimate is flagged
    /// invalid (see [`WindSpeedEstimator::set_inputs_missing`]).
    inputs_missing: bool,
    /// The notch on the fused wind output at the blade-passing harmonics, if the
    /// calibration has one (`fused.wind_notch`).
    notch: Option<notch::HarmonicNotch>,
    /// The consistency monitor.
    monitor: monitor::Monitor,
    /// The last usable rotor speed [rad/s], pitch [rad], generator torque [N·m] and air
    /// density [kg/m³]: they stand in for a missing or implausible sample.
    held_inputs: [f64; 4],
    /// The tower against the rotor (the fused estimator with a first tower output that
    /// has a static gain: a deflection or a base moment).
    cross: Option<cross_check::CrossCheck>,
}

/// The estimator proper: two stages, or the fused filter.
#[derive(Debug, Clone, PartialEq)]
enum Stage {
    /// Thrust from deflection, then the inverter.
    TwoStage(Box<ThrustEstimator>),
    /// The fused extended Kalman filter, and the thrust estimator stepped beside it when
    /// the calibration takes the thrust output from one ([`ThrustOutput::Akf`]).
    Fused(Box<fused::FusedFilter>, Option<Box<ThrustEstimator>>),
}

/// Settings that may override the calibration's (the FMU's tuning parameters).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overrides {
    /// Thrust estimator.
    pub method: Option<ThrustMethod>,
    /// RLS forgetting factor [1].
    pub forgetting_factor: Option<f64>,
    /// Thrust random-walk intensity [N²/s].
    pub thrust_process_noise_n2_per_s: Option<f64>,
    /// Deflection sensor noise standard deviation [m].
    pub deflection_noise_std_m: Option<f64>,
    /// Minimum rotor speed [rad/s].
    pub min_rotor_speed_rad_s: Option<f64>,
}

impl WindSpeedEstimator {
    /// Build from a validated calibration and optional overrides.
    pub fn new(cal: &Calibration, o: &Overrides) -> Result<Self, EstimatorError> {
        let t = &cal.thrust_estimator;
        let settings = EstimatorSettings {
            method: o.method.unwrap_or(t.method),
            forgetting_factor: o.forgetting_factor.unwrap_or(t.forgetting_factor),
            thrust_process_noise_n2_per_s: o
                .thrust_process_noise_n2_per_s
                .unwrap_or(t.thrust_process_noise_n2_per_s),
            deflection_noise_std_m: o.deflection_noise_std_m.unwrap_or(t.deflection_noise_std_m),
            initial_thrust_n: t.initial_thrust_n,
            initial_thrust_std_n: t.initial_thrust_std_n,
        };
        let min_w = o
            .min_rotor_speed_rad_s
            .unwrap_or(cal.limits.min_rotor_speed_rad_s);
        if !(min_w.is_finite() && min_w >= 0.0) {
            return Err(EstimatorError::Setting {
                name: "min_rotor_speed",
                value: min_w,
                why: "must be finite and >= 0 [rad/s]",
            });
        }
        let signals = cal
            .tower_model
            .output_signals()
            .map_err(|_| EstimatorError::UnknownOutput)?;
        // The filters report their first output's innovation: the deflection's only
        // when the model's first output is the deflection.
        let deflection_first = signals.first() == Some(&TowerSignal::Deflection);
        let mut initial = Estimates {
            thrust_n: t.initial_thrust_n,
            thrust_std_n: t.initial_thrust_std_n,
            deflection_prediction_m: if deflection_first {
                cal.tower_model.output_offset[0]
            } else {
                0.0
            },
            ..Estimates::default()
        };
        let (stage, wind_notch) = if settings.method == ThrustMethod::Fused {
            Self::fused_stage(cal, &settings, &mut initial)?
        } else {
            (
                Stage::TwoStage(Box::new(ThrustEstimator::new(&cal.tower_model, &settings)?)),
                None,
            )
        };
        let shaft_gain = cal.fused.as_ref().map_or(1.0, |f| {
            f.drivetrain.gearbox_ratio / f.drivetrain.gearbox_efficiency
        });
        let monitor = monitor::Monitor::new(monitor::MonitorSettings {
            sample_time_s: cal.tower_model.sample_time_s,
            rotor_radius_m: cal.turbine.rotor_radius_m,
            shaft_gain,
        });
        let cross = Self::new_cross_check(cal, &stage, signals.first(), shaft_gain);
        Ok(WindSpeedEstimator {
            cross,
            monitor,
            held_inputs: [f64::NAN, 0.0, 0.0, 1.225],
            y: vec![0.0; signals.len()],
            signals,
            deflection_first,
            inputs_missing: false,
            notch: wind_notch,
            stage,
            inverter: cal.inverter.clone(),
            rotor_radius_m: cal.turbine.rotor_radius_m,
            min_rotor_speed_rad_s: min_w,
            initial,
            last: initial,
            held_nonfinite: 0,
            half_pi_r4_m4: 0.5 * PI * cal.turbine.rotor_radius_m.powi(4),
        })
    }

    /// The fused stage of `cal` (its `fused` section), with the wind notch it asks for;
    /// sets the initial wind estimate in `initial`.
    fn fused_stage(
        cal: &Calibration,
        settings: &EstimatorSettings,
        initial: &mut Estimates,
    ) -> Result<(Stage, Option<notch::HarmonicNotch>), EstimatorError> {
        let settings = *settings;
        let f = cal.fused.as_ref().ok_or(EstimatorError::Setting {
            name: "thrust_estimator",
            value: 3.0,
            why: "fused needs the calibration's `fused` section, which is absent",
        })?;
        let tab = &f.rotor_table;
        let aero = aero_surface::RotorAero::new(
            &tab.tsr,
            &tab.pitch_rad,
            &tab.ct,
            &tab.cq,
            cal.turbine.rotor_radius_m,
        )
        .map_err(fused::FusedError::from)?;
        let fs = fused::FusedSettings {
            wind_process_noise_m2_per_s3: f.wind_process_noise_m2_per_s3,
            thrust_bias_process_noise_n2_per_s: f.thrust_bias_process_noise_n2_per_s,
            rotor_speed_process_noise_rad2_per_s3: f.rotor_speed_process_noise_rad2_per_s3,
            rotor_speed_noise_std_rad_s: f.rotor_speed_noise_std_rad_s,
            deflection_noise_std_m: settings.deflection_noise_std_m,
            initial_wind_m_s: f.initial_wind_m_s,
            initial_wind_std_m_s: f.initial_wind_std_m_s,
            initial_thrust_bias_std_n: f.initial_thrust_bias_std_n,
            wind_time_constant_s: f.wind_time_constant_s.unwrap_or(f64::INFINITY),
        };
        let d = &f.drivetrain;
        let drive = fused::Drivetrain {
            inertia_kg_m2: d.inertia_kg_m2,
            gearbox_ratio: d.gearbox_ratio,
            gearbox_efficiency: d.gearbox_efficiency,
        };
        initial.wind_speed_m_s = f.initial_wind_m_s;
        initial.wind_speed_std_m_s = f.initial_wind_std_m_s;
        let thrust = match f.thrust_output {
            ThrustOutput::Filter => None,
            ThrustOutput::Akf => Some(Box::new(ThrustEstimator::new(
                &cal.tower_model,
                &EstimatorSettings {
                    method: ThrustMethod::Akf,
                    ..settings
                },
            )?)),
        };
        let mut wind_notch = None;
        if let Some(n) = &f.wind_notch {
            wind_notch = Some(
                notch::HarmonicNotch::new(
                    n.blade_count,
                    n.harmonics,
                    n.damping,
                    cal.tower_model.sample_time_s,
                )
                .map_err(|e| match e {
                    notch::NotchError::Setting { name, value, why } => {
                        EstimatorError::Setting { name, value, why }
                    }
                })?,
            );
        }
        Ok((
            Stage::Fused(
                Box::new(fused::FusedFilter::new(&cal.tower_model, aero, drive, fs)?),
                thrust,
            ),
            wind_notch,
        ))
    }

    /// The tower-rotor cross check of a fused stage whose first tower output is the
    /// deflection or the base moment (none otherwise, or without a finite static gain).
    fn new_cross_check(
        cal: &Calibration,
        stage: &Stage,
        first: Option<&TowerSignal>,
        shaft_gain: f64,
    ) -> Option<cross_check::CrossCheck> {
        // The tower's first fore-aft mode (the lowest above 0.05 Hz; 2 s without one).
        let tower_period_s = cal
            .tower_model
            .modes()
            .iter()
            .map(|m| m.frequency_hz)
            .filter(|&f| f.is_finite() && f > 0.05)
            .fold(f64::NAN, f64::min)
            .recip();
        let tower_period_s = if tower_period_s.is_finite() {
            tower_period_s
        } else {
            2.0
        };
        match (stage, first, &cal.fused) {
            (Stage::Fused(..), Some(TowerSignal::Deflection | TowerSignal::Moment), Some(f)) => cal
                .tower_model
                .static_gain()
                .map(|g| g[0])
                .filter(|g| g.is_finite() && *g != 0.0)
                .map(|g| {
                    cross_check::CrossCheck::new(cross_check::CrossCheckSettings {
                        sample_time_s: cal.tower_model.sample_time_s,
                        rotor_radius_m: cal.turbine.rotor_radius_m,
                        shaft_gain,
                        inertia_kg_m2: f.drivetrain.inertia_kg_m2,
                        static_gain: g,
                        output_offset: cal.tower_model.output_offset[0],
                        input_offset_n: cal.tower_model.input_offset_n,
                        tower_period_s,
                        thrust_scale_n: cal.tower_model.input_offset_n.abs()
                            + 2.0 * cal.tower_model.input_scale_n.abs(),
                    })
                }),
            _ => None,
        }
    }

    /// Advance one sample. Allocates nothing. Every estimate is finite: a non-finite
    /// one (overflow on absurd inputs) is held at its last value and `valid` is false.
    pub fn step(&mut self, m: &Measurements) -> Estimates {
        let inp = self.check_inputs(m);
        let mut e = match self.stage {
            Stage::Fused(..) => self.step_fused(&inp),
            Stage::TwoStage(_) => self.step_two_stage(&inp),
        };
        // Outputs are never non-finite: hold the last finite value, flag invalid.
        if e.hold_nonfinite(&self.last) {
            self.held_nonfinite = self.held_nonfinite.saturating_add(1);
        }
        self.last = e;
        e
    }

    /// The monitor's range check of one step's measurements, and the values the
    /// estimator uses: the last usable one stands in for a missing or implausible sample
    /// (and the estimate is not valid while the rotor's inputs are not usable).
    fn check_inputs(&mut self, m: &Measurements) -> StepInputs {
        for (y, &s) in self.y.iter_mut().zip(&self.signals) {
            *y = m.tower_signal(s);
        }
        let verdict = self.monitor.check_inputs(
            &self.y,
            &self.signals,
            m.rotor_speed_rad_s,
            m.blade_pitch_rad,
            m.generator_torque_n_m,
            m.air_density_kg_m3,
        );
        let usable = [
            verdict.rotor_speed_usable,
            verdict.pitch_usable,
            verdict.torque_usable,
            verdict.density_usable,
        ];
        let given = [
            m.rotor_speed_rad_s,
            m.blade_pitch_rad,
            m.generator_torque_n_m,
            m.air_density_kg_m3,
        ];
        for ((h, &u), &g) in self.held_inputs.iter_mut().zip(&usable).zip(&given) {
            if u {
                *h = g;
            }
        }
        let [w, pitch, torque, rho] = self.held_inputs;
        let turning = w.is_finite() && w >= self.min_rotor_speed_rad_s && w > 0.0;
        let mut verdict = verdict;
        let mut rotor_ok = usable.iter().all(|&u| u);
        let mut drift_onset = false;
        if let (Some(cc), Stage::Fused(f, _), true) = (&mut self.cross, &self.stage, turning) {
            // The tower against the rotor: a generator torque it finds untrusted gives
            // way to the tower's torque (and the estimate is not valid); a drifting
            // tower signal is not used (rotor only).
            let drifting = cc.verdict().drift;
            let y0 = verdict.tower_usable[0].then_some(self.y[0]);
            let tg = if verdict.torque_usable {
                m.generator_torque_n_m
            } else {
                f64::NAN
            };
            let fi = fused::FusedInputs {
                rotor_speed_rad_s: w,
                blade_pitch_rad: pitch,
                generator_torque_n_m: torque,
                air_density_kg_m3: rho,
            };
            let v = cc.step(f, y0, &fi, tg);
            let tower_input = self.signals.first().map(|&s| monitor::Input::of_signal(s));
            self.monitor
                .flag_cross_check(v.torque_untrusted, v.torque_ratio, v.drift, tower_input);
            if v.torque_untrusted {
                self.held_inputs[2] = v.stand_in_torque_n_m;
                rotor_ok = false;
            }
            if v.drift {
                verdict.tower_usable[0] = false;
                drift_onset = !drifting;
            }
        }
        let tower_ok = verdict.tower_usable[..self.signals.len().min(4)]
            .iter()
            .all(|&u| u);
        StepInputs {
            verdict,
            rotor_speed_rad_s: w,
            pitch_rad: pitch,
            torque_n_m: self.held_inputs[2],
            density_kg_m3: rho,
            rotor_ok,
            tower_ok,
            turning,
            drift_onset,
        }
    }

    /// One step of the fused filter (and of the thrust estimator beside it, if any).
    fn step_fused(&mut self, inp: &StepInputs) -> Estimates {
        let Stage::Fused(f, beside) = &mut self.stage else {
            return self.last;
        };
        let mut e = self.last;
        let th = match beside.as_mut() {
            Some(t) if inp.tower_ok => Some(t.step(&self.y)),
            Some(_) => Some(ThrustEstimate {
                thrust_n: self.last.thrust_n,
                thrust_std_n: self.last.thrust_std_n,
                ..ThrustEstimate::default()
            }),
            None => None,
        };
        let (w, rho) = (inp.rotor_speed_rad_s, inp.density_kg_m3);
        if inp.turning {
            if inp.drift_onset {
                // What the bias learnt from the drifting tower signal is forgotten.
                f.reset_thrust_bias();
            }
            let mask = fused_mask(&inp.verdict, &self.monitor);
            let r = f.step_masked(
                &self.y,
                &fused::FusedInputs {
                    rotor_speed_rad_s: w,
                    blade_pitch_rad: inp.pitch_rad,
                    generator_torque_n_m: inp.torque_n_m,
                    air_density_kg_m3: rho,
                },
                mask,
                monitor::GATE_SIGMA * monitor::GATE_SIGMA,
            );
            let status = judge_fused(
                &mut self.monitor,
                f,
                &r,
                inp,
                mask,
                &self.signals,
                self.last.status,
            );
            let r4 = self.half_pi_r4_m4 * rho * w * w;
            e = Estimates {
                thrust_n: r.thrust_n,
                thrust_std_n: r.thrust_std_n,
                wind_speed_m_s: r.wind_speed_m_s,
                tip_speed_ratio: r.tip_speed_ratio,
                normalised_thrust: r.thrust_n / r4,
                valid: r.inside
                    && r.wind_speed_m_s.is_finite()
                    && !self.inputs_missing
                    && inp.rotor_ok
                    && status
                        & (monitor::status::INCONSISTENT_ROTOR | monitor::status::OUT_OF_RANGE)
                        == 0,
                status,
                deflection_innovation_m: if self.deflection_first {
                    r.innovation
                } else {
                    0.0
                },
                deflection_prediction_m: if self.deflection_first {
                    r.predicted_output
                } else {
                    0.0
                },
                wind_speed_std_m_s: r.wind_speed_std_m_s,
                aerodynamic_torque_n_m: r.aerodynamic_torque_n_m,
            };
            if let Some(th) = &th {
                e.thrust_n = th.thrust_n;
                e.thrust_std_n = th.thrust_std_n;
                e.normalised_thrust = th.thrust_n / r4;
            }
            if let Some(n) = &mut self.notch {
                e.wind_speed_m_s = n.step(e.wind_speed_m_s, w);
            }
            // Never a physically impossible estimate while valid.
            e.valid &=
                e.thrust_n >= 0.0 && e.wind_speed_m_s > 0.0 && e.wind_speed_m_s <= MAX_WIND_M_S;
        } else {
            // Held, as the two-stage estimator holds; the filter (and the notch) restart
            // when the rotor turns again.
            f.reset();
            if let Some(n) = &mut self.notch {
                n.reset();
            }
            if let Some(th) = &th {
                e.thrust_n = th.thrust_n;
                e.thrust_std_n = th.thrust_std_n;
            }
            e.normalised_thrust = 0.0;
            e.valid = false;
            self.monitor.restart();
            if let Some(cc) = &mut self.cross {
                cc.restart();
            }
            e.status = self.monitor.check_filter([f64::NAN; 2], None, None);
        }
        e
    }

    /// One step of the two-stage estimator: thrust from the tower, then the inverter.
    fn step_two_stage(&mut self, inp: &StepInputs) -> Estimates {
        let Stage::TwoStage(filter) = &mut self.stage else {
            return self.last;
        };
        let th: ThrustEstimate = if inp.tower_ok {
            filter.step(&self.y)
        } else {
            ThrustEstimate {
                thrust_n: self.last.thrust_n,
                thrust_std_n: self.last.thrust_std_n,
                ..ThrustEstimate::default()
            }
        };
        let status = self.monitor.check_filter([f64::NAN; 2], None, None);
        let r = self.rotor_radius_m;
        let deflection_first = self.deflection_first;
        let mut e = Estimates {
            thrust_n: th.thrust_n,
            thrust_std_n: th.thrust_std_n,
            deflection_innovation_m: if deflection_first { th.innovation } else { 0.0 },
            deflection_prediction_m: if deflection_first {
                th.predicted_output
            } else {
                0.0
            },
            ..self.last
        };
        e.status = status;
        let (w, pitch, rho) = (inp.rotor_speed_rad_s, inp.pitch_rad, inp.density_kg_m3);
        if inp.turning {
            let ratio = th.thrust_n / (self.half_pi_r4_m4 * rho * w * w);
            let inv = self.inverter.invert(ratio, pitch);
            e.normalised_thrust = ratio;
            e.tip_speed_ratio = inv.tip_speed_ratio;
            e.wind_speed_m_s = w * r / inv.tip_speed_ratio;
            e.valid = inv.inside
                && e.wind_speed_m_s.is_finite()
                && !self.inputs_missing
                && inp.rotor_ok
                && inp.tower_ok
                && e.thrust_n >= 0.0
                && e.wind_speed_m_s > 0.0
                && e.wind_speed_m_s <= MAX_WIND_M_S;
        } else {
            // Held: keep the last wind speed and tip-speed ratio.
            e.normalised_thrust = 0.0;
            e.valid = false;
        }
        e
    }
    /// Number of steps in which a non-finite estimate was held at its last finite
    /// value (and `valid` cleared) since construction or [`WindSpeedEstimator::reset`].
    pub fn held_nonfinite(&self) -> u64 {
        self.held_nonfinite
    }

    /// The estimates of the last step (the initial values before the first).
    pub fn last(&self) -> &Estimates {
        &self.last
    }

    /// Return to the initial state.
    pub fn reset(&mut self) {
        match &mut self.stage {
            Stage::TwoStage(t) => t.reset(),
            Stage::Fused(f, beside) => {
                f.reset();
                if let Some(t) = beside {
                    t.reset();
                }
            }
        }
        if let Some(n) = &mut self.notch {
            n.reset();
        }
        self.last = self.initial;
        self.held_nonfinite = 0;
        self.monitor.reset();
        if let Some(cc) = &mut self.cross {
            cc.reset();
        }
        self.held_inputs = [f64::NAN, 0.0, 0.0, 1.225];
    }

    /// The cause of the monitor's last change of status, once: a message for the log
    /// (see [`monitor::Cause::message`]); `None` until the status changes again.
    pub fn take_event(&mut self) -> Option<monitor::Cause> {
        self.monitor.take_event()
    }

    /// The whole dynamic state as a flat vector.
    pub fn state(&self) -> Vec<f64> {
        let l = &self.last;
        let mut v = match &self.stage {
            Stage::TwoStage(t) => t.state(),
            Stage::Fused(f, beside) => {
                let mut v = f.state();
                if let Some(t) = beside {
                    v.extend(t.state());
                }
                if let Some(n) = &self.notch {
                    v.extend(n.state());
                }
                v
            }
        };
        v.extend_from_slice(&[
            l.thrust_n,
            l.thrust_std_n,
            l.wind_speed_m_s,
            l.tip_speed_ratio,
            l.normalised_thrust,
            if l.valid { 1.0 } else { 0.0 },
            l.deflection_innovation_m,
            l.deflection_prediction_m,
            l.wind_speed_std_m_s,
            l.aerodynamic_torque_n_m,
            f64::from(l.status),
        ]);
        v.extend_from_slice(&self.held_inputs);
        v.extend_from_slice(&self.monitor.state());
        v.extend_from_slice(
            &self
                .cross
                .as_ref()
                .map_or([0.0; cross_check::CrossCheck::STATE_LEN], |c| c.state()),
        );
        v
    }

    /// Restore [`WindSpeedEstimator::state`]; `false` if the length is wrong.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        const TAIL: usize =
            11 + 4 + monitor::Monitor::STATE_LEN + cross_check::CrossCheck::STATE_LEN;
        if s.len() < TAIL {
            return false;
        }
        let (head, tail) = s.split_at(s.len() - TAIL);
        let (tail, rest) = tail.split_at(11);
        let (held, rest) = rest.split_at(4);
        let (mon, cross) = rest.split_at(monitor::Monitor::STATE_LEN);
        let mut restored_cross = self.cross.clone();
        if !restored_cross.as_mut().is_none_or(|c| c.set_state(cross)) {
            return false;
        }
        let status = tail[10];
        if !(status.is_finite() && status.fract() == 0.0 && status.abs() <= f64::from(i32::MAX)) {
            return false;
        }
        let mut restored = self.monitor.clone();
        if !restored.set_state(mon) {
            return false;
        }
        let ok = match &mut self.stage {
            Stage::TwoStage(t) => t.set_state(head),
            Stage::Fused(f, beside) => {
                // In order: the filter's part, the akf's beside it and the notch's, each
                // of its own fixed length (found once here, on the set-state path only).
                let nf = f.state().len();
                let nt = beside.as_ref().map_or(0, |t| t.state().len());
                let nn = if self.notch.is_some() {
                    notch::STATE_LEN
                } else {
                    0
                };
                if head.len() != nf + nt + nn {
                    return false;
                }
                let (fh, rest) = head.split_at(nf);
                let (th, nh) = rest.split_at(nt);
                let mut notch = self.notch;
                notch.as_mut().is_none_or(|n| n.set_state(nh))
                    && f.set_state(fh)
                    && beside.as_mut().is_none_or(|t| t.set_state(th))
                    && {
                        self.notch = notch;
                        true
                    }
            }
        };
        if !ok {
            return false;
        }
        self.last = Estimates {
            thrust_n: tail[0],
            thrust_std_n: tail[1],
            wind_speed_m_s: tail[2],
            tip_speed_ratio: tail[3],
            normalised_thrust: tail[4],
            valid: tail[5] != 0.0,
            deflection_innovation_m: tail[6],
            deflection_prediction_m: tail[7],
            wind_speed_std_m_s: tail[8],
            aerodynamic_torque_n_m: tail[9],
            status: status as i32,
        };
        self.held_inputs.copy_from_slice(held);
        self.monitor = restored;
        self.cross = restored_cross;
        true
    }

    /// Say whether an input the calibration needs is missing (for example an FMU input
    /// never set): while it is, every step reports `valid = false`.
    pub fn set_inputs_missing(&mut self, missing: bool) {
        self.inputs_missing = missing;
    }

    /// The tower signals the estimator reads (the model's outputs), in order.
    pub fn signals(&self) -> &[TowerSignal] {
        &self.signals
    }

    /// The cross check's verdict of the last step (`None` for an estimator without one:
    /// the two-stage ones, or a model whose first output has no static gain).
    pub fn cross_check(&self) -> Option<&cross_check::CrossVerdict> {
        self.cross.as_ref().map(|c| c.verdict())
    }

    /// Rotor radius R [m].
    pub fn rotor_radius_m(&self) -> f64 {
        self.rotor_radius_m
    }
}

/// One step's inputs after the monitor's range check ([`WindSpeedEstimator::step`]).
struct StepInputs {
    /// The monitor's verdict on each input.
    verdict: monitor::InputVerdict,
    /// The values used: the measured ones, or the last usable ones where these are not
    /// [rad/s, rad, N·m, kg/m³].
    rotor_speed_rad_s: f64,
    pitch_rad: f64,
    torque_n_m: f64,
    density_kg_m3: f64,
    /// Every rotor input is usable this step.
    rotor_ok: bool,
    /// Every tower signal is usable this step.
    tower_ok: bool,
    /// The rotor turns fast enough to estimate.
    turning: bool,
    /// The cross check found the tower signal drifting this step, not the step before.
    drift_onset: bool,
}

/// The measurements the fused filter uses this step: the usable tower signals (the
/// first one not while the monitor finds it inconsistent: it stays out until its NIS has
/// been back inside its bound for the recovery time) and the rotor speed if usable.
fn fused_mask(verdict: &monitor::InputVerdict, mon: &monitor::Monitor) -> fused::MeasurementMask {
    let mut mask: fused::MeasurementMask = 0;
    for (i, &u) in verdict.tower_usable.iter().enumerate() {
        if u && !(i == 0 && mon.nis[0].inconsistent) {
            mask |= 1 << i;
        }
    }
    if verdict.rotor_speed_usable {
        mask |= fused::ROTOR_SPEED_BIT;
    }
    mask
}

/// The monitor's verdict on a fused step `r` (run with `mask`): spikes, restarts, the
/// windowed NIS and the balances; the thrust bias forgotten when the tower signal has
/// just become distrusted. `last_status` is the step before's. Returns the status bits.
fn judge_fused(
    mon: &mut monitor::Monitor,
    f: &mut fused::FusedFilter,
    r: &fused::FusedEstimate,
    inp: &StepInputs,
    mask: fused::MeasurementMask,
    signals: &[TowerSignal],
    last_status: i32,
) -> i32 {
    let mut nis = r.nis;
    if !inp.verdict.rotor_speed_usable {
        nis[1] = f64::NAN;
    }
    if !inp.verdict.tower_usable[0] {
        nis[0] = f64::NAN;
    }
    let tower_input = signals.first().map(|&s| monitor::Input::of_signal(s));
    if r.rejected & 1 != 0 {
        if let Some(i) = tower_input {
            mon.flag_spike(i);
        }
    }
    if r.rejected & fused::ROTOR_SPEED_BIT != 0 {
        mon.flag_spike(monitor::Input::RotorSpeed);
    }
    if !r.inside && r.wind_speed_m_s == 0.0 {
        // The filter (re)started.
        mon.restart();
    }
    let tower_used = mask & 1 != 0 && r.rejected & 1 == 0;
    let was_distrusted = mon.nis[0].inconsistent || last_status & monitor::status::STUCK != 0;
    let status = mon.check_filter(
        nis,
        Some(&monitor::Balances {
            aerodynamic_torque_n_m: r.aerodynamic_torque_n_m,
            generator_torque_n_m: inp.torque_n_m,
            thrust_bias_n: r.thrust_bias_n,
            tower_thrust_n: r.thrust_n,
            tower_used,
        }),
        tower_input,
    );
    if !was_distrusted && (mon.nis[0].inconsistent || status & monitor::status::STUCK != 0) {
        // What the bias learnt from a faulty tower signal is forgotten.
        f.reset_thrust_bias();
    }
    if !tower_used && !signals.is_empty() {
        mon.flag_degraded();
    }
    // With the degraded bit, which is set after check_filter returned.
    mon.status()
}
