//! The consistency monitor: is what the estimator is fed plausible, and does the filter
//! still agree with it?
//!
//! Three checks, each step, all in SI units:
//!
//! - **Physical ranges** of every input ([`range_check`]): a rotor tip speed above
//!   [`MAX_TIP_SPEED_M_S`], a pitch outside [`PITCH_RANGE_RAD`], a tower-top deflection
//!   beyond [`MAX_DEFLECTION_PER_RADIUS`] × R, a generator torque beyond
//!   [`MAX_SHAFT_TORQUE_PER_R3`] × R³ on the low-speed shaft, an air density outside
//!   [`AIR_DENSITY_RANGE_KG_M3`]. When the value divided by a usual unit factor falls
//!   back inside the range, the [`Cause`] names the likely unit mistake (rpm for rad/s,
//!   degrees for rad, mm for m).
//! - **Stuck tower signals**: a tower signal that repeats exactly for [`STUCK_S`].
//! - **Innovations** of the fused filter: an exponentially windowed mean of each
//!   measurement's normalised innovation squared (NIS, `ε²/S`, χ²(1)-distributed when the
//!   filter is consistent) over [`NIS_WINDOW_S`], against an upper χ² bound
//!   ([`nis_upper_bound`]); a measurement whose windowed NIS exceeds it is inconsistent,
//!   one whose single innovation exceeds [`GATE_SIGMA`] standard deviations is a spike
//!   and not used that step. For the rotor speed the power balance decides the cause: a
//!   generator torque that, on the low-speed shaft, is a thousandth of the aerodynamic
//!   torque is in kN·m.
//!
//! The outcome is a [`status`] bit set and, when it changes, one [`Cause`] with a message
//! that names the input. The monitor allocates nothing after construction.

use crate::model::TowerSignal;

/// The bits of the `status` output. 0 is ok; several may be set at once.
pub mod status {
    /// All inputs plausible and consistent; the estimate uses every measurement.
    pub const OK: i32 = 0;
    /// The filter is starting (its first [`super::NIS_WINDOW_S`] of a run, or after the
    /// rotor stopped).
    pub const WARMING_UP: i32 = 1;
    /// An input the calibration needs was never set, or is not finite this step.
    pub const INPUT_MISSING: i32 = 2;
    /// An input is outside its physical range (a unit mistake, most often).
    pub const OUT_OF_RANGE: i32 = 4;
    /// The tower signal disagrees with the filter (windowed NIS above its χ² bound).
    pub const INCONSISTENT_TOWER: i32 = 8;
    /// The rotor speed disagrees with the filter, i.e. the rotor's power balance (rotor
    /// speed, generator torque, pitch) does not close.
    pub const INCONSISTENT_ROTOR: i32 = 16;
    /// A tower signal repeats exactly (a stuck sensor).
    pub const STUCK: i32 = 32;
    /// A sample was missing (NaN) or a spike was rejected this step: the filter predicted
    /// across it.
    pub const DROPOUT: i32 = 64;
    /// The estimate runs on part of the measurements (rotor only: the tower signal is
    /// not trusted).
    pub const DEGRADED: i32 = 128;
}

/// Highest plausible rotor tip speed ωR [m/s]: today's turbines run below 100 m/s.
pub const MAX_TIP_SPEED_M_S: f64 = 150.0;
/// Plausible collective pitch [rad]: −20° to 100° (feathered is about 90°).
pub const PITCH_RANGE_RAD: (f64, f64) = (-0.35, 1.75);
/// Highest plausible tower-top deflection, as a fraction of the rotor radius [1] (a
/// 5 MW tower deflects about 0.5 m, 0.008 R, at rated thrust).
pub const MAX_DEFLECTION_PER_RADIUS: f64 = 0.1;
/// Highest plausible tower-top acceleration [m/s²] (2 g).
pub const MAX_ACCELERATION_M_S2: f64 = 20.0;
/// Highest plausible tower-base moment, per R³ [N·m/m³] (a 5 MW tower's base moment at
/// rated thrust is about 6e7 N·m, 240 R³).
pub const MAX_BASE_MOMENT_PER_R3: f64 = 1e4;
/// Highest plausible generator torque on the low-speed shaft (G·Tg/η), per R³ [N·m/m³]:
/// a rotor's rated torque is about 16 R³ (5 MW: 4.2e6 N·m, R = 63 m).
pub const MAX_SHAFT_TORQUE_PER_R3: f64 = 100.0;
/// Plausible air density [kg/m³].
pub const AIR_DENSITY_RANGE_KG_M3: (f64, f64) = (0.5, 1.6);
/// A tower signal that repeats exactly for this long is stuck [s].
pub const STUCK_S: f64 = 1.0;
/// Time constant of the windowed NIS [s].
pub const NIS_WINDOW_S: f64 = 2.0;
/// An innovation beyond this many standard deviations is a spike: the sample is not used
/// [1].
pub const GATE_SIGMA: f64 = 8.0;
/// False-alarm probability of the windowed NIS's χ² bound, per window [1].
pub const NIS_FALSE_ALARM: f64 = 1e-6;
/// Time constant of the power balance's and the thrust balance's windowed means [s].
pub const BALANCE_WINDOW_S: f64 = 2.0;
/// The rotor's power balance: the windowed aerodynamic torque the filter estimates over
/// the windowed generator torque on the low-speed shaft must lie within this factor of 1
/// [1] (the rotor's inertia makes the two differ by J dω/dt, some 10 % in gusts).
pub const POWER_BALANCE_FACTOR: f64 = 3.0;
/// Beyond this ratio the generator torque is likely in kN·m [1].
pub const KNM_RATIO: f64 = 20.0;
/// The thrust balance: the windowed thrust bias (the tower's thrust less the rotor's)
/// may be at most this fraction of the windowed tower thrust [1] (a few % on the shared
/// runs, the Ct map's error).
pub const MAX_THRUST_BIAS_FRACTION: f64 = 0.3;
/// The power balance is only judged while the shaft torque exceeds this, per R³
/// [N·m/m³] (a rotor idling or starting has no torque to compare).
pub const MIN_BALANCE_TORQUE_PER_R3: f64 = 0.5;

/// The windowed NIS must stay below its bound this long before an inconsistent
/// measurement is trusted again [s].
pub const RECOVERY_S: f64 = 3.0;

/// One of the estimator's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// `tower_top_deflection` [m].
    TowerTopDeflection,
    /// `tower_top_acceleration` [m/s²].
    TowerTopAcceleration,
    /// `tower_base_moment` [N·m].
    TowerBaseMoment,
    /// `generator_torque` [N·m].
    GeneratorTorque,
    /// `rotor_speed` [rad/s].
    RotorSpeed,
    /// `blade_pitch` [rad].
    BladePitch,
    /// `air_density` [kg/m³].
    AirDensity,
}

impl Input {
    /// The input's FMU variable name.
    pub fn name(self) -> &'static str {
        match self {
            Input::TowerTopDeflection => "tower_top_deflection",
            Input::TowerTopAcceleration => "tower_top_acceleration",
            Input::TowerBaseMoment => "tower_base_moment",
            Input::GeneratorTorque => "generator_torque",
            Input::RotorSpeed => "rotor_speed",
            Input::BladePitch => "blade_pitch",
            Input::AirDensity => "air_density",
        }
    }

    /// The input of a tower signal.
    pub fn of_signal(s: TowerSignal) -> Input {
        match s {
            TowerSignal::Deflection => Input::TowerTopDeflection,
            TowerSignal::Acceleration => Input::TowerTopAcceleration,
            TowerSignal::Moment => Input::TowerBaseMoment,
        }
    }
}

/// Why the status changed: the input and its likely cause.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cause {
    /// The input is not finite (NaN, a dropped sample).
    Missing(Input),
    /// The input is outside its physical range, no unit factor explains it.
    OutOfRange(Input),
    /// The rotor speed is about 9.55 times too large.
    RotorSpeedInRpm,
    /// The pitch is about 57.3 times too large.
    PitchInDegrees,
    /// The tower-top deflection is about 1000 times too large.
    DeflectionInMm,
    /// The generator torque is about 1000 times too small.
    GeneratorTorqueInKnm,
    /// The tower signal repeats exactly.
    Stuck(Input),
    /// The tower signal disagrees with the rotor (windowed NIS above its bound).
    TowerInconsistent(Input),
    /// The rotor's power balance does not close (rotor speed innovations too large).
    RotorInconsistent,
    /// A single sample far outside the filter's prediction, not used.
    Spike(Input),
    /// The tower signal's static thrust drifts away from the rotor's (the cross check).
    TowerDrift(Input),
}

impl Cause {
    /// A message naming the input and the likely cause.
    pub fn message(self) -> &'static str {
        use Input::*;
        match self {
            Cause::Missing(TowerTopDeflection) => {
                "tower_top_deflection is not finite (sensor dropout): predicting across it"
            }
            Cause::Missing(TowerTopAcceleration) => {
                "tower_top_acceleration is not finite (sensor dropout): predicting across it"
            }
            Cause::Missing(TowerBaseMoment) => {
                "tower_base_moment is not finite (sensor dropout): predicting across it"
            }
            Cause::Missing(GeneratorTorque) => {
                "generator_torque is not finite (sensor dropout): holding its last value"
            }
            Cause::Missing(RotorSpeed) => {
                "rotor_speed is not finite (sensor dropout): holding its last value"
            }
            Cause::Missing(BladePitch) => {
                "blade_pitch is not finite (sensor dropout): holding its last value"
            }
            Cause::Missing(AirDensity) => {
                "air_density is not finite: holding its last value"
            }
            Cause::OutOfRange(TowerTopDeflection) => {
                "tower_top_deflection is beyond 0.1 rotor radius: not used"
            }
            Cause::OutOfRange(TowerTopAcceleration) => {
                "tower_top_acceleration is beyond 20 m/s2: not used"
            }
            Cause::OutOfRange(TowerBaseMoment) => {
                "tower_base_moment is beyond 1e4 R^3 N.m: not used"
            }
            Cause::OutOfRange(GeneratorTorque) => {
                "generator_torque is beyond 100 R^3 N.m on the low-speed shaft: check its unit and the gearbox ratio"
            }
            Cause::OutOfRange(RotorSpeed) => {
                "rotor_speed is negative or its tip speed is beyond 150 m/s"
            }
            Cause::OutOfRange(BladePitch) => "blade_pitch is outside -20..100 deg",
            Cause::OutOfRange(AirDensity) => "air_density is outside 0.5..1.6 kg/m3",
            Cause::RotorSpeedInRpm => "rotor_speed looks like rpm, not rad/s (x9.55)",
            Cause::PitchInDegrees => "blade_pitch looks like degrees, not rad (x57.3)",
            Cause::DeflectionInMm => "tower_top_deflection looks like mm, not m (x1000)",
            Cause::GeneratorTorqueInKnm => {
                "generator_torque looks like kN.m, not N.m (x0.001): the rotor's power balance does not close"
            }
            Cause::Stuck(TowerTopDeflection) => {
                "tower_top_deflection is stuck (repeats exactly): rotor only"
            }
            Cause::Stuck(TowerTopAcceleration) => {
                "tower_top_acceleration is stuck (repeats exactly): rotor only"
            }
            Cause::Stuck(TowerBaseMoment) => {
                "tower_base_moment is stuck (repeats exactly): rotor only"
            }
            Cause::Stuck(_) => "an input is stuck",
            Cause::TowerInconsistent(TowerTopDeflection) => {
                "tower_top_deflection disagrees with the rotor (innovations beyond their chi-square bound; drift or wrong unit?): rotor only"
            }
            Cause::TowerInconsistent(TowerTopAcceleration) => {
                "tower_top_acceleration disagrees with the rotor (innovations beyond their chi-square bound): rotor only"
            }
            Cause::TowerInconsistent(TowerBaseMoment) => {
                "tower_base_moment disagrees with the rotor (innovations beyond their chi-square bound): rotor only"
            }
            Cause::TowerInconsistent(_) => "a tower signal disagrees with the rotor",
            Cause::RotorInconsistent => {
                "rotor_speed, generator_torque and blade_pitch do not balance the rotor's power (innovations beyond their chi-square bound): check their units"
            }
            Cause::Spike(TowerTopDeflection) => {
                "tower_top_deflection spike (beyond 8 sigma of the prediction): sample not used"
            }
            Cause::Spike(RotorSpeed) => {
                "rotor_speed spike (beyond 8 sigma of the prediction): sample not used"
            }
            Cause::Spike(_) => "a spike: sample not used",
            Cause::TowerDrift(TowerTopDeflection) => {
                "tower_top_deflection drifts: its static thrust departs from the rotor's (bias drift?): rotor only"
            }
            Cause::TowerDrift(TowerBaseMoment) => {
                "tower_base_moment drifts: its static thrust departs from the rotor's (bias drift?): rotor only"
            }
            Cause::TowerDrift(_) => "a tower signal drifts: rotor only",
        }
    }
}

/// The upper bound of a χ²(k)/k variable at false-alarm probability `alpha` (Wilson and
/// Hilferty's approximation, within 1 % for k ≥ 2 down to α = 1e-9) [1].
pub fn nis_upper_bound(k: f64, alpha: f64) -> f64 {
    let z = normal_quantile(1.0 - alpha);
    let a = 2.0 / (9.0 * k);
    (1.0 - a + z * a.sqrt()).powi(3)
}

/// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The filter's balances of one step, for [`Monitor::check_filter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balances {
    /// Aerodynamic torque at the estimated wind [N·m].
    pub aerodynamic_torque_n_m: f64,
    /// Measured generator torque (high-speed shaft) [N·m].
    pub generator_torque_n_m: f64,
    /// Thrust bias: the tower's thrust less the rotor's [N].
    pub thrust_bias_n: f64,
    /// The tower's thrust, rotor's plus bias [N].
    pub tower_thrust_n: f64,
    /// The tower signal was used this step (the bias learnt from it).
    pub tower_used: bool,
}

/// What the range check says of one input value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Finite and plausible.
    Ok,
    /// Not finite.
    Missing,
    /// Implausible; the cause (a unit mistake if one explains it).
    Out(Cause),
}

/// The physical range check of input `input` with value `v`, for a rotor of radius
/// `radius_m` [m] and a drivetrain of shaft gain `shaft_gain` = G/η [1].
pub fn range_check(input: Input, v: f64, radius_m: f64, shaft_gain: f64) -> Range {
    if !v.is_finite() {
        return Range::Missing;
    }
    let r3 = radius_m.powi(3);
    let (ok, rescaled_ok, unit) = match input {
        Input::RotorSpeed => {
            let ok = |w: f64| (-0.05..=MAX_TIP_SPEED_M_S / radius_m).contains(&w);
            (
                ok(v),
                ok(v / (30.0 / std::f64::consts::PI)),
                Cause::RotorSpeedInRpm,
            )
        }
        Input::BladePitch => {
            let ok = |b: f64| (PITCH_RANGE_RAD.0..=PITCH_RANGE_RAD.1).contains(&b);
            (ok(v), ok(v.to_radians()), Cause::PitchInDegrees)
        }
        Input::TowerTopDeflection => {
            let ok = |y: f64| y.abs() <= MAX_DEFLECTION_PER_RADIUS * radius_m;
            (ok(v), ok(v * 1e-3), Cause::DeflectionInMm)
        }
        Input::TowerTopAcceleration => (
            v.abs() <= MAX_ACCELERATION_M_S2,
            false,
            Cause::OutOfRange(input),
        ),
        Input::TowerBaseMoment => (
            v.abs() <= MAX_BASE_MOMENT_PER_R3 * r3,
            false,
            Cause::OutOfRange(input),
        ),
        Input::GeneratorTorque => (
            (v * shaft_gain).abs() <= MAX_SHAFT_TORQUE_PER_R3 * r3,
            false,
            Cause::OutOfRange(input),
        ),
        Input::AirDensity => (
            (AIR_DENSITY_RANGE_KG_M3.0..=AIR_DENSITY_RANGE_KG_M3.1).contains(&v),
            false,
            Cause::OutOfRange(input),
        ),
    };
    if ok {
        Range::Ok
    } else if rescaled_ok {
        Range::Out(unit)
    } else {
        Range::Out(Cause::OutOfRange(input))
    }
}

/// A windowed NIS and its verdict, for one measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NisWindow {
    /// Exponentially windowed mean NIS [1].
    pub mean: f64,
    /// Inconsistent (latched until the mean stayed below the bound for [`RECOVERY_S`]).
    pub inconsistent: bool,
    /// Samples the mean has stayed below the bound since it was last above.
    below: u32,
}

impl Default for NisWindow {
    fn default() -> Self {
        NisWindow {
            mean: 1.0,
            inconsistent: false,
            below: 0,
        }
    }
}

/// Settings of a [`Monitor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorSettings {
    /// Sample time [s].
    pub sample_time_s: f64,
    /// Rotor radius [m].
    pub rotor_radius_m: f64,
    /// G/η: generator torque to the torque on the low-speed shaft [1].
    pub shaft_gain: f64,
}

/// The monitor's verdict on one step's inputs, before the filter runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputVerdict {
    /// Each tower signal (in the model's order, up to 4) may be used this step.
    pub tower_usable: [bool; 4],
    /// The rotor speed is usable (finite and in range).
    pub rotor_speed_usable: bool,
    /// Pitch, generator torque and air density are usable (if not, the last good values
    /// stand in for them).
    pub pitch_usable: bool,
    /// See `pitch_usable`.
    pub torque_usable: bool,
    /// See `pitch_usable`.
    pub density_usable: bool,
}

/// The consistency monitor. See the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct Monitor {
    settings: MonitorSettings,
    /// Weight of a new sample in the windowed NIS [1].
    weight: f64,
    /// The windowed NIS's upper bound [1].
    bound: f64,
    /// Samples of the stuck, recovery and warm-up times.
    stuck_samples: u32,
    recovery_samples: u32,
    warmup_samples: u32,
    /// The NIS windows: the first tower output's, the rotor speed's.
    pub nis: [NisWindow; 2],
    /// Windowed means: aerodynamic torque, shaft torque [N·m], thrust bias, tower thrust
    /// [N].
    balance: [f64; 4],
    /// Weight of a new sample in them [1].
    balance_weight: f64,
    /// Last value of each tower signal and how many steps it has repeated.
    last_tower: [f64; 4],
    repeats: [u32; 4],
    /// Steps since the filter (re)started.
    since_start: u32,
    /// The bits of this step and the step before, and the cause of the last change.
    status: i32,
    previous: i32,
    cause: Option<Cause>,
    /// The cause has changed since [`Monitor::take_event`].
    event: bool,
}

impl Monitor {
    /// A monitor for these settings.
    pub fn new(settings: MonitorSettings) -> Monitor {
        let ts = settings.sample_time_s;
        let n = NIS_WINDOW_S / ts;
        let samples = |t: f64| (t / ts).ceil().max(1.0) as u32;
        Monitor {
            settings,
            weight: 1.0 / n,
            // An exponential window of time constant n samples has the variance of a
            // mean of 2n − 1 independent ones.
            bound: nis_upper_bound(2.0 * n - 1.0, NIS_FALSE_ALARM),
            stuck_samples: samples(STUCK_S),
            recovery_samples: samples(RECOVERY_S),
            warmup_samples: samples(NIS_WINDOW_S),
            nis: [NisWindow::default(); 2],
            balance: [f64::NAN; 4],
            balance_weight: ts / BALANCE_WINDOW_S,
            last_tower: [f64::NAN; 4],
            repeats: [0; 4],
            since_start: 0,
            status: status::WARMING_UP,
            previous: status::WARMING_UP,
            cause: None,
            event: false,
        }
    }

    /// The windowed NIS's upper bound [1].
    pub fn nis_bound(&self) -> f64 {
        self.bound
    }

    /// This step's status bits.
    pub fn status(&self) -> i32 {
        self.status
    }

    /// The cause of the last change of status, once (`None` until it changes again).
    pub fn take_event(&mut self) -> Option<Cause> {
        if self.event {
            self.event = false;
            self.cause
        } else {
            None
        }
    }

    /// Set `bit`; a bit that was clear the step before makes `cause` the new cause.
    fn raise(&mut self, bit: i32, cause: Cause) {
        // A unit mistake is a more specific cause than the inconsistency it makes.
        let specific = matches!(
            cause,
            Cause::GeneratorTorqueInKnm
                | Cause::RotorSpeedInRpm
                | Cause::PitchInDegrees
                | Cause::DeflectionInMm
        );
        if (self.previous & bit != bit || specific) && self.cause != Some(cause) {
            self.cause = Some(cause);
            self.event = true;
        }
        self.status |= bit;
    }

    /// Start a step: check the inputs' ranges and the tower signals for stuck values.
    /// `tower` holds the tower signals of the model's outputs, in order, `signals` which
    /// they are.
    pub fn check_inputs(
        &mut self,
        tower: &[f64],
        signals: &[TowerSignal],
        rotor_speed_rad_s: f64,
        blade_pitch_rad: f64,
        generator_torque_n_m: f64,
        air_density_kg_m3: f64,
    ) -> InputVerdict {
        self.previous = self.status;
        self.status = 0;
        let (r, g) = (self.settings.rotor_radius_m, self.settings.shaft_gain);
        let mut v = InputVerdict {
            tower_usable: [false; 4],
            rotor_speed_usable: true,
            pitch_usable: true,
            torque_usable: true,
            density_usable: true,
        };
        let usable = |me: &mut Monitor, input: Input, x: f64| -> bool {
            match range_check(input, x, r, g) {
                Range::Ok => true,
                Range::Missing => {
                    me.raise(
                        status::INPUT_MISSING | status::DROPOUT,
                        Cause::Missing(input),
                    );
                    false
                }
                Range::Out(c) => {
                    me.raise(status::OUT_OF_RANGE, c);
                    false
                }
            }
        };
        v.rotor_speed_usable = usable(self, Input::RotorSpeed, rotor_speed_rad_s);
        v.pitch_usable = usable(self, Input::BladePitch, blade_pitch_rad);
        v.torque_usable = usable(self, Input::GeneratorTorque, generator_torque_n_m);
        v.density_usable = usable(self, Input::AirDensity, air_density_kg_m3);
        for (i, (&y, &s)) in tower.iter().zip(signals).enumerate().take(4) {
            let input = Input::of_signal(s);
            let mut ok = usable(self, input, y);
            if y == self.last_tower[i] {
                self.repeats[i] = self.repeats[i].saturating_add(1);
            } else {
                self.repeats[i] = 0;
            }
            self.last_tower[i] = y;
            if self.repeats[i] >= self.stuck_samples {
                self.raise(status::STUCK, Cause::Stuck(input));
                ok = false;
            }
            if i == 0 && self.nis[0].inconsistent {
                self.status |= status::INCONSISTENT_TOWER;
            }
            v.tower_usable[i] = ok;
        }
        if self.nis[1].inconsistent {
            self.status |= status::INCONSISTENT_ROTOR;
        }
        if self.since_start < self.warmup_samples {
            self.status |= status::WARMING_UP;
        }
        v
    }

    /// The gate of a single innovation: true if `nis` (ε²/S) is a spike.
    pub fn is_spike(nis: f64) -> bool {
        nis > GATE_SIGMA * GATE_SIGMA
    }

    /// Finish a step with the filter's normalised innovations squared (`nis`: the first
    /// tower output's, the rotor speed's; NaN or a negative value for one not measured
    /// this step) and its balances (`None` for a filter without them). Returns the final
    /// status bits.
    pub fn check_filter(
        &mut self,
        nis: [f64; 2],
        balances: Option<&Balances>,
        tower_input: Option<Input>,
    ) -> i32 {
        self.since_start = self.since_start.saturating_add(1);
        let mut power_ratio = f64::NAN;
        if let Some(b) = balances {
            let x = [
                b.aerodynamic_torque_n_m,
                b.generator_torque_n_m * self.settings.shaft_gain,
                b.thrust_bias_n,
                b.tower_thrust_n,
            ];
            for (m, &v) in self.balance.iter_mut().zip(&x) {
                if !m.is_finite() {
                    *m = v;
                } else if v.is_finite() {
                    *m += self.balance_weight * (v - *m);
                }
            }
            // The generator torque is smooth (the controller's): its sample, not its
            // mean, so that a unit mistake shows at once.
            let [q, _, bias, thrust] = self.balance;
            let shaft = x[1];
            let r3 = self.settings.rotor_radius_m.powi(3);
            if shaft > MIN_BALANCE_TORQUE_PER_R3 * r3 || q > MIN_BALANCE_TORQUE_PER_R3 * r3 {
                power_ratio = q / shaft.max(f64::MIN_POSITIVE);
            }
            if b.tower_used
                && self.since_start >= self.warmup_samples
                && bias.abs() > MAX_THRUST_BIAS_FRACTION * thrust.abs()
            {
                self.nis[0].inconsistent = true;
                self.nis[0].below = 0;
            }
        }
        for (k, &x) in nis.iter().enumerate() {
            if !(x.is_finite() && x >= 0.0) {
                continue;
            }
            let w = &mut self.nis[k];
            // A spike enters the mean at the gate, so that one sample alone cannot make
            // the window inconsistent.
            w.mean += self.weight * (x.min(GATE_SIGMA * GATE_SIGMA) - w.mean);
            if w.mean > self.bound {
                w.inconsistent = true;
                w.below = 0;
            } else if w.inconsistent {
                w.below += 1;
                if w.below >= self.recovery_samples {
                    w.inconsistent = false;
                }
            }
        }
        if self.since_start < self.warmup_samples {
            // The first window: NIS of the start-up transient, not of the inputs.
            self.nis = [NisWindow::default(); 2];
            return self.status;
        }
        if let (true, Some(input)) = (self.nis[0].inconsistent, tower_input) {
            self.raise(status::INCONSISTENT_TOWER, Cause::TowerInconsistent(input));
        }
        let unbalanced = power_ratio.is_finite()
            && !(1.0 / POWER_BALANCE_FACTOR..=POWER_BALANCE_FACTOR).contains(&power_ratio);
        if self.nis[1].inconsistent || unbalanced {
            let cause = if power_ratio > KNM_RATIO {
                Cause::GeneratorTorqueInKnm
            } else {
                Cause::RotorInconsistent
            };
            self.raise(status::INCONSISTENT_ROTOR, cause);
        }
        if self.status & !status::WARMING_UP == 0 && self.cause.is_some() {
            // Every fault is over: say so once.
            self.cause = None;
            self.event = true;
        }
        self.status
    }

    /// Mark this step as a spike or dropout of `input` (the filter predicted across it).
    pub fn flag_spike(&mut self, input: Input) {
        self.raise(status::DROPOUT, Cause::Spike(input));
    }

    /// The cross check's findings ([`super::cross_check`]) of this step, before
    /// [`Monitor::check_filter`]: the generator torque untrusted (`torque_ratio`, the
    /// tower's torque over the generator's, names the likely cause), the tower signal
    /// `tower_input` drifting.
    pub fn flag_cross_check(
        &mut self,
        torque_untrusted: bool,
        torque_ratio: f64,
        drift: bool,
        tower_input: Option<Input>,
    ) {
        if torque_untrusted {
            let cause = if torque_ratio > KNM_RATIO {
                Cause::GeneratorTorqueInKnm
            } else {
                Cause::RotorInconsistent
            };
            self.raise(status::INCONSISTENT_ROTOR, cause);
        }
        if let (true, Some(input)) = (drift, tower_input) {
            self.raise(status::INCONSISTENT_TOWER, Cause::TowerDrift(input));
        }
    }

    /// Mark this step as degraded (rotor only).
    pub fn flag_degraded(&mut self) {
        self.status |= status::DEGRADED;
    }

    /// The filter (re)started: warm up again.
    pub fn restart(&mut self) {
        self.since_start = 0;
        self.nis = [NisWindow::default(); 2];
        self.balance = [f64::NAN; 4];
    }

    /// Back to the state after construction.
    pub fn reset(&mut self) {
        *self = Monitor::new(self.settings);
    }

    /// Length of [`Monitor::state`].
    pub const STATE_LEN: usize = 2 * 3 + 2 * 4 + 3 + 4;

    /// The dynamic state as a flat vector (the cause is not saved: a restored monitor
    /// reports its next change afresh).
    pub fn state(&self) -> [f64; Self::STATE_LEN] {
        let mut s = [0.0; Self::STATE_LEN];
        for (k, w) in self.nis.iter().enumerate() {
            s[3 * k] = w.mean;
            s[3 * k + 1] = f64::from(u8::from(w.inconsistent));
            s[3 * k + 2] = f64::from(w.below);
        }
        for i in 0..4 {
            s[6 + i] = self.last_tower[i];
            s[10 + i] = f64::from(self.repeats[i]);
        }
        s[14] = f64::from(self.since_start);
        s[15] = f64::from(self.status);
        s[16] = 0.0;
        s[17..21].copy_from_slice(&self.balance);
        s
    }

    /// Restore [`Monitor::state`]; false if the length is wrong or a count is not a
    /// count.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        if s.len() != Self::STATE_LEN {
            return false;
        }
        let count =
            |x: f64| (x.is_finite() && x >= 0.0 && x <= f64::from(u32::MAX)).then_some(x as u32);
        let mut m = self.clone();
        for k in 0..2 {
            m.nis[k].mean = s[3 * k];
            m.nis[k].inconsistent = s[3 * k + 1] != 0.0;
            let Some(b) = count(s[3 * k + 2]) else {
                return false;
            };
            m.nis[k].below = b;
        }
        for i in 0..4 {
            m.last_tower[i] = s[6 + i];
            let Some(r) = count(s[10 + i]) else {
                return false;
            };
            m.repeats[i] = r;
        }
        let (Some(t), Some(st)) = (count(s[14]), count(s[15])) else {
            return false;
        };
        m.balance.copy_from_slice(&s[17..21]);
        m.since_start = t;
        m.status = st as i32;
        m.previous = st as i32;
        m.cause = None;
        m.event = false;
        *self = m;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 63.0;
    const G: f64 = 97.0;

    fn monitor() -> Monitor {
        Monitor::new(MonitorSettings {
            sample_time_s: 0.0125,
            rotor_radius_m: R,
            shaft_gain: G,
        })
    }

    #[test]
    fn chi_square_bound_matches_tables() {
        // χ²(10) at 0.999 is 29.588; χ²(100) at 0.999 is 149.449 (tables).
        assert!((nis_upper_bound(10.0, 1e-3) * 10.0 - 29.588).abs() < 0.3);
        assert!((nis_upper_bound(100.0, 1e-3) * 100.0 - 149.449).abs() < 0.5);
        assert!((normal_quantile(0.975) - 1.959964).abs() < 1e-5);
        assert!((normal_quantile(1e-6) + 4.753424).abs() < 1e-4);
    }

    #[test]
    fn unit_mistakes_are_named() {
        let rpm = 12.1 / (30.0 / std::f64::consts::PI);
        assert_eq!(range_check(Input::RotorSpeed, rpm, R, G), Range::Ok);
        assert_eq!(
            range_check(Input::RotorSpeed, 12.1, R, G),
            Range::Out(Cause::RotorSpeedInRpm)
        );
        assert_eq!(
            range_check(Input::RotorSpeed, 1e4, R, G),
            Range::Out(Cause::OutOfRange(Input::RotorSpeed))
        );
        assert_eq!(
            range_check(Input::BladePitch, 10.0, R, G),
            Range::Out(Cause::PitchInDegrees)
        );
        assert_eq!(range_check(Input::BladePitch, 0.17, R, G), Range::Ok);
        assert_eq!(
            range_check(Input::TowerTopDeflection, 450.0, R, G),
            Range::Out(Cause::DeflectionInMm)
        );
        assert_eq!(
            range_check(Input::TowerTopDeflection, 0.45, R, G),
            Range::Ok
        );
        assert_eq!(range_check(Input::GeneratorTorque, 43e3, R, G), Range::Ok);
        assert_eq!(
            range_check(Input::GeneratorTorque, 43e3 * G, R, G),
            Range::Out(Cause::OutOfRange(Input::GeneratorTorque))
        );
        assert_eq!(
            range_check(Input::AirDensity, f64::NAN, R, G),
            Range::Missing
        );
        assert!(Cause::RotorSpeedInRpm
            .message()
            .contains("rotor_speed looks like rpm"));
        assert!(Cause::GeneratorTorqueInKnm
            .message()
            .contains("generator_torque looks like kN.m"));
    }

    fn check(m: &mut Monitor, y: f64) -> InputVerdict {
        m.check_inputs(&[y], &[TowerSignal::Deflection], 1.2, 0.1, 4e4, 1.225)
    }

    #[test]
    fn stuck_signal_is_found_after_its_time_and_released_when_it_moves() {
        let mut m = monitor();
        let n = (STUCK_S / 0.0125).ceil() as usize;
        for k in 0..n {
            let v = check(&mut m, 0.3);
            assert!(v.tower_usable[0], "stuck too early, at {k}");
            m.check_filter([1.0, 1.0], None, Some(Input::TowerTopDeflection));
        }
        let v = check(&mut m, 0.3);
        assert!(!v.tower_usable[0]);
        assert_ne!(m.status() & status::STUCK, 0);
        assert_eq!(
            m.take_event(),
            Some(Cause::Stuck(Input::TowerTopDeflection))
        );
        assert_eq!(m.take_event(), None, "an event is reported once");
        let v = check(&mut m, 0.31);
        assert!(v.tower_usable[0]);
        assert_eq!(m.status() & status::STUCK, 0);
    }

    #[test]
    fn windowed_nis_flags_inconsistency_and_recovers() {
        let mut m = monitor();
        let warm = (NIS_WINDOW_S / 0.0125) as usize + 1;
        let mut y = 0.0;
        let mut step = |m: &mut Monitor, nis: f64| {
            y += 1e-3;
            check(m, y);
            m.check_filter([nis, 1.0], None, Some(Input::TowerTopDeflection))
        };
        for _ in 0..warm {
            step(&mut m, 1.0);
        }
        // Consistent innovations (χ²(1) has mean 1): never flagged.
        for k in 0..2000 {
            let nis = if k % 2 == 0 { 0.2 } else { 1.8 };
            assert_eq!(step(&mut m, nis), status::OK);
        }
        // One spike alone does not make the window inconsistent.
        assert_eq!(step(&mut m, 1e6), status::OK);
        // Innovations 4 sigma wide for 1 s: inconsistent within it.
        let mut flagged = None;
        for k in 0..80 {
            if step(&mut m, 16.0) & status::INCONSISTENT_TOWER != 0 {
                flagged = Some(k);
                break;
            }
        }
        assert!(
            flagged.is_some(),
            "NIS 16 never flagged (bound {})",
            m.nis_bound()
        );
        assert!(m.nis[0].inconsistent);
        // Back to normal: trusted again after the recovery time, not before.
        let recovery = (RECOVERY_S / 0.0125) as usize;
        let mut back = None;
        for k in 0..4 * recovery {
            if step(&mut m, 1.0) & status::INCONSISTENT_TOWER == 0 {
                back = Some(k);
                break;
            }
        }
        let back = back.expect("never recovered");
        assert!(back >= recovery, "recovered after {back} samples");
    }

    #[test]
    fn power_balance_names_a_torque_in_knm() {
        let mut m = monitor();
        let warm = (NIS_WINDOW_S / 0.0125) as usize + 1;
        let b = |tg: f64| Balances {
            aerodynamic_torque_n_m: 4.2e6,
            generator_torque_n_m: tg,
            thrust_bias_n: 0.0,
            tower_thrust_n: 7e5,
            tower_used: true,
        };
        let mut y = 0.0;
        for _ in 0..warm + 400 {
            y += 1e-3;
            check(&mut m, y);
            assert_eq!(
                m.check_filter([1.0, 1.0], Some(&b(4.2e6 / G)), None) & !status::WARMING_UP,
                0
            );
        }
        let _ = m.take_event();
        let mut flagged = None;
        let mut events = vec![];
        for k in 0..400 {
            y += 1e-3;
            check(&mut m, y);
            let st = m.check_filter([1.0, 1.0], Some(&b(4.2e3 / G)), None);
            if st & status::INCONSISTENT_ROTOR != 0 && flagged.is_none() {
                flagged = Some(k);
            }
            events.extend(m.take_event());
        }
        assert!(flagged.is_some(), "a torque in kN.m was not flagged in 5 s");
        assert_eq!(
            events.last(),
            Some(&Cause::GeneratorTorqueInKnm),
            "{events:?}"
        );
    }

    #[test]
    fn state_round_trips() {
        let mut m = monitor();
        for k in 0..500 {
            check(&mut m, 0.3 + f64::from(k) * 1e-4);
            m.check_filter([f64::from(k % 7), 2.0], None, None);
        }
        let s = m.state();
        let mut r = monitor();
        assert!(r.set_state(&s));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&r.state()), bits(&s));
        assert!(!r.set_state(&s[1..]));
        let mut bad = s;
        bad[14] = -1.0;
        assert!(!r.set_state(&bad));
    }
}
