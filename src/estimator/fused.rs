//! The fused estimator: one extended Kalman filter with the rotor-effective wind speed
//! as a state, that sees the tower and the rotor together.
//!
//! ROSCO's wind speed estimator gets the mean wind from the rotor's power balance but
//! lags, because the rotor's inertia filters the wind; the tower route answers within a
//! fraction of the first mode's period but its mean rests on a static Ct map. This
//! filter carries both: the wind drives the tower through the thrust and the rotor
//! through the torque, and a slow thrust-bias state absorbs the Ct map's error, so the
//! mean comes from the power balance and the fast part from the tower.
//!
//! # Model (sample time Ts of the identified tower model)
//!
//! State `z = [x; v; ω; b]`: the tower model's states x (scaled units, see
//! [`crate::model`]), the wind v [m/s], the rotor speed ω [rad/s] and a thrust bias b
//! (scaled thrust units). Inputs: pitch β, generator torque Tg (high-speed shaft), air
//! density ρ.
//!
//! ```text
//! u_s    = (T(v, ω, β) − T_offset) / T_scale + b               (scaled thrust on the tower)
//! x[k+1] = A x + B u_s + K e                                    (tower, innovation form)
//! v[k+1] = v̄ + φ (v − v̄) + w_v, E[w_v²] = q_v Ts               (wind, φ = exp(−Ts/τ_v))
//! ω[k+1] = ω + Ts/J (Q(v, ω, β) − G Tg / η) + w_ω,  E[w_ω²] = q_ω Ts
//! b[k+1] = b + w_b,             E[w_b²] = q_b Ts / T_scale²
//! y_s    = C x + D u_s + e,     E[e e'] = Re + σ_y²             (tower signals)
//! ω_m    = ω + e_ω,             E[e_ω²] = σ_ω²                  (rotor speed)
//! ```
//!
//! The wind is a first-order low-pass (Ornstein-Uhlenbeck) process about its running
//! mean v̄ (an exponential mean of the filtered wind over [`MEAN_WIND_TIME_CONSTANT_S`]),
//! with time constant τ_v; τ_v = ∞ (φ = 1) makes it a random walk.
//!
//! T and Q come from the smooth Ct/Cq surfaces of [`super::aero_surface`]; J is the
//! drivetrain's inertia on the low-speed shaft (rotor plus G² times the generator), G the
//! gearbox ratio and η its efficiency. The tower's process noise K e is correlated with
//! its measurement noise e (cross covariance K Re), as the identification found it.
//!
//! # Filter (predictor form, as the innovation model wants)
//!
//! With `F = ∂f/∂z` and `H = ∂h/∂z` at the prediction ẑ(k|k−1):
//!
//! ```text
//! ε  = y − h(ẑ)                       S  = H P H' + R
//! L  = P H' S⁻¹                       ẑ(k|k)   = ẑ + L ε           (reported)
//! Kp = F L + Sxe S⁻¹                  ẑ(k+1|k) = f(ẑ) + Kp ε
//! P(k+1|k) = F P F' + Qz − Kp S Kp'
//! ```
//!
//! The filter starts at the wind that balances the measured generator torque (searched
//! upwards from low wind) and keeps the wind at `λ ≥ max(`[`MIN_TIP_SPEED_RATIO`]`,
//! λ_Q(β))` and at `λ ≤` the surfaces' highest tip-speed ratio, where the loads still
//! depend on it. λ_Q(β) is where, below the power optimum, the torque at a fixed rotor
//! speed peaks over the wind (a local maximum of Cq/λ², so ∂Q/∂v = 0 there): below it, on
//! the stalled side, a second wind balances the same torque.
//!
//! # Implementation
//!
//! The step runs in stack arrays whose sizes are fixed at compile time: a kernel per
//! state count `N = n + 3` and measurement count `p + 1` (every order up to 10 with one
//! tower signal; orders up to 4 and up to 10 with two; and one for orders up to 20 with
//! up to four signals), the smallest that holds the model chosen in [`FusedFilter::new`]; a model
//! between two sizes runs padded with states and outputs that stay exactly zero. F and H
//! are applied with their structure (`F = [A, B g'; 0, T]`, `H = [C, D g'; e_ω']`, g the
//! scaled thrust's gradient), S is inverted by its Cholesky factor, and the covariance
//! update is formed on and below the diagonal and mirrored, so P stays exactly symmetric.
//! Every buffer is allocated in [`FusedFilter::new`]; [`FusedFilter::step`] allocates
//! nothing.

// The kernels' loops index several arrays by the same row and column, as the equations do.
#![allow(clippy::needless_range_loop)]

use super::aero_surface::{AeroLoads, RotorAero, MIN_WIND_M_S};

/// Lowest tip-speed ratio the wind state may reach [1]. Below it (the stalled side of the
/// torque curve, far below any operating point up to cut-out) a second wind would
/// balance the same torque; the state is clamped so that the filter cannot wander there.
pub const MIN_TIP_SPEED_RATIO: f64 = 2.5;

/// Time constant of the running mean v̄ the wind's low-pass process reverts to [s]: an
/// exponential mean of the filtered wind, slow beside the turbulence the filter tracks.
pub const MEAN_WIND_TIME_CONSTANT_S: f64 = 60.0;
use crate::model::TowerModel;
use nalgebra::{DMatrix, DVector};

/// Why the fused filter could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FusedError {
    /// A setting is out of range.
    #[error("fused estimator setting `{name}` = {value}: {why}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
    /// The tower model's dimensions disagree.
    #[error("fused estimator: the tower model's {0}")]
    Model(&'static str),
    /// The aerodynamic surfaces could not be built.
    #[error("fused estimator: {0}")]
    Surface(#[from] super::aero_surface::SurfaceError),
}

/// The drivetrain seen from the low-speed shaft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drivetrain {
    /// Rotor plus generator inertia on the low-speed shaft, `J_rotor + G² J_gen` [kg·m²].
    pub inertia_kg_m2: f64,
    /// Gearbox ratio G, generator speed / rotor speed [1].
    pub gearbox_ratio: f64,
    /// Gearbox efficiency η, 0 < η ≤ 1 [1].
    pub gearbox_efficiency: f64,
}

/// Noise intensities and starting values of the fused filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusedSettings {
    /// Wind random-walk intensity q_v [m²/s³].
    pub wind_process_noise_m2_per_s3: f64,
    /// Thrust-bias random-walk intensity q_b [N²/s].
    pub thrust_bias_process_noise_n2_per_s: f64,
    /// Rotor-speed process noise intensity q_ω (torque model error / J) [rad²/s³].
    pub rotor_speed_process_noise_rad2_per_s3: f64,
    /// Rotor-speed measurement noise σ_ω [rad/s].
    pub rotor_speed_noise_std_rad_s: f64,
    /// Deflection sensor noise σ_y, added to the deflection output if the model has one [m].
    pub deflection_noise_std_m: f64,
    /// Wind the filter starts from [m/s].
    pub initial_wind_m_s: f64,
    /// Its standard deviation [m/s].
    pub initial_wind_std_m_s: f64,
    /// Standard deviation of the starting thrust bias [N].
    pub initial_thrust_bias_std_n: f64,
    /// Time constant τ_v of the wind's low-pass process about its running mean [s];
    /// `f64::INFINITY`: a random walk.
    pub wind_time_constant_s: f64,
}

impl Default for FusedSettings {
    fn default() -> Self {
        FusedSettings {
            wind_process_noise_m2_per_s3: 1.0,
            thrust_bias_process_noise_n2_per_s: 1e6,
            rotor_speed_process_noise_rad2_per_s3: 1e-6,
            rotor_speed_noise_std_rad_s: 1e-3,
            deflection_noise_std_m: 0.0,
            initial_wind_m_s: 10.0,
            initial_wind_std_m_s: 3.0,
            initial_thrust_bias_std_n: 1e5,
            wind_time_constant_s: f64::INFINITY,
        }
    }
}

/// Bisection steps of [`FusedFilter::loads_where`]: the wind to 2⁻¹² of the branch's
/// width (some 5 mm/s).
pub const BISECTION_STEPS: usize = 12;

/// The inputs of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusedInputs {
    /// Measured rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Collective pitch [rad].
    pub blade_pitch_rad: f64,
    /// Measured generator torque on the high-speed shaft [N·m].
    pub generator_torque_n_m: f64,
    /// Air density [kg/m³].
    pub air_density_kg_m3: f64,
}

/// One step's estimates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FusedEstimate {
    /// Rotor-effective wind speed v(k|k) [m/s].
    pub wind_speed_m_s: f64,
    /// Its standard deviation [m/s].
    pub wind_speed_std_m_s: f64,
    /// Thrust on the tower, `T(v, ω, β) + b` [N].
    pub thrust_n: f64,
    /// Its standard deviation (from the bias and wind variances) [N].
    pub thrust_std_n: f64,
    /// Aerodynamic torque Q(v, ω, β) [N·m].
    pub aerodynamic_torque_n_m: f64,
    /// Tip-speed ratio ωR/v [1].
    pub tip_speed_ratio: f64,
    /// False if (λ, β) left the aerodynamic table or the filter was (re)started.
    pub inside: bool,
    /// First tower output's innovation, measured minus predicted [m for deflection].
    pub innovation: f64,
    /// First tower output's prediction [m for deflection].
    pub predicted_output: f64,
    /// Normalised innovation squared of each measurement, `ε_i² / S_ii` [1]: the first
    /// tower output's, then the rotor speed's (NaN for a sample that is not finite, or
    /// when the model has no tower output); whether the step used it or not.
    pub nis: [f64; 2],
    /// The measurements the step dropped because their NIS exceeded the gate (spikes).
    pub rejected: MeasurementMask,
    /// The thrust bias b, the tower's thrust less the rotor's `T(v, ω, β)` [N].
    pub thrust_bias_n: f64,
}

/// Which measurements a step uses ([`FusedFilter::step_masked`]): bit i for tower output
/// i, bit [`ROTOR_SPEED_BIT`] for the rotor speed.
pub type MeasurementMask = u32;

/// The rotor speed's bit in a [`MeasurementMask`].
pub const ROTOR_SPEED_BIT: MeasurementMask = 1 << 31;

/// Every measurement.
pub const ALL_MEASUREMENTS: MeasurementMask = MeasurementMask::MAX;

/// The fused extended Kalman filter. See the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct FusedFilter {
    plant: Plant,
    kernel: Kernel,
}

/// What every kernel size shares: the rotor, and the constants of the drivetrain, the
/// wind process and the model's scaling.
#[derive(Debug, Clone, PartialEq)]
struct Plant {
    aero: RotorAero,
    settings: FusedSettings,
    /// The model's order n and output count p.
    n: usize,
    p: usize,
    /// Ts / J [s/(kg·m²)].
    k_j: f64,
    /// G / η: generator torque to torque on the low-speed shaft [1].
    shaft_gain: f64,
    /// φ = exp(−Ts/τ_v) [1].
    phi: f64,
    /// Weight of a new sample in v̄ [1].
    mean_weight: f64,
    /// The model's thrust scale and offset [N].
    input_scale_n: f64,
    input_offset_n: f64,
    /// The surfaces' highest tip-speed ratio [1].
    lambda_max: f64,
    /// The surfaces' pitch knots [rad] and, at each, the lowest tip-speed ratio kept:
    /// the larger of [`MIN_TIP_SPEED_RATIO`] and λ_Q (see [`lowest_tip_speed_ratios`]) [1].
    pitch_knots_rad: Vec<f64>,
    lowest_tsr: Vec<f64>,
}

/// At each pitch knot of the surfaces, the larger of [`MIN_TIP_SPEED_RATIO`] and λ_Q:
/// the tip-speed ratio below the power optimum where Cq/λ² stops rising as λ falls (the
/// torque at a fixed rotor speed, as a function of the wind, peaks there). Searched on
/// 400 points between the surfaces' first and last λ: from the λ of the highest Cp,
/// where Cq/λ² falls with λ, downwards to its first local maximum (the surfaces' first λ
/// if there is none).
fn lowest_tip_speed_ratios(aero: &RotorAero) -> Vec<f64> {
    const POINTS: usize = 400;
    let (tsr, pitch) = (aero.surfaces().x(), aero.surfaces().y());
    let (lo, hi) = (tsr[0].max(1e-3), tsr[tsr.len() - 1]);
    let lambda = |i: usize| lo + (hi - lo) * i as f64 / POINTS as f64;
    pitch
        .iter()
        .map(|&b| {
            let cq = |i: usize| aero.surfaces().eval(lambda(i), b)[1].value;
            let g = |i: usize| cq(i) / (lambda(i) * lambda(i));
            let best_cp = (0..=POINTS)
                .max_by(|&i, &j| (cq(i) * lambda(i)).total_cmp(&(cq(j) * lambda(j))))
                .unwrap_or(0);
            let mut i = best_cp;
            while i > 0 && g(i - 1) > g(i) {
                i -= 1;
            }
            lambda(i).max(MIN_TIP_SPEED_RATIO)
        })
        .collect()
}

impl Plant {
    /// Loads at wind `v` and rotor speed `omega` for the inputs.
    #[inline]
    fn loads(&self, v: f64, omega: f64, inp: &FusedInputs) -> AeroLoads {
        self.aero
            .loads(v, omega, inp.blade_pitch_rad, inp.air_density_kg_m3)
    }

    /// The lowest tip-speed ratio kept at pitch `pitch_rad` [rad]: linear between the
    /// pitch knots, held beyond them [1].
    fn lowest_tsr(&self, pitch_rad: f64) -> f64 {
        let (k, l) = (&self.pitch_knots_rad, &self.lowest_tsr);
        let j = k.partition_point(|&b| b <= pitch_rad);
        if j == 0 {
            l[0]
        } else if j == k.len() {
            l[j - 1]
        } else {
            let t = (pitch_rad - k[j - 1]) / (k[j] - k[j - 1]);
            l[j - 1] + t * (l[j] - l[j - 1])
        }
    }

    /// Highest wind kept at rotor speed ω and pitch β: `ωR / λ_low(β)`, λ_low the
    /// larger of [`MIN_TIP_SPEED_RATIO`] and λ_Q(β) [m/s].
    fn max_wind(&self, omega: f64, pitch_rad: f64) -> f64 {
        (omega * self.aero.radius_m() / self.lowest_tsr(pitch_rad)).max(2.0 * MIN_WIND_M_S)
    }

    /// Lowest wind kept at rotor speed ω, given the highest, `v_max`: `ωR / λ_max`,
    /// λ_max the surfaces' highest tip-speed ratio, at least [`MIN_WIND_M_S`] and at most
    /// `v_max` [m/s]. Below it (λ past the table) the surfaces are flat along λ, the loads
    /// no longer depend on the wind, and a wind state that fell there (a start-up
    /// transient, say) could never be pulled back.
    fn min_wind(&self, omega: f64, v_max: f64) -> f64 {
        (omega * self.aero.radius_m() / self.lambda_max)
            .max(MIN_WIND_M_S)
            .min(v_max)
    }

    /// The wind the filter starts from: the one at which the aerodynamic torque balances
    /// the measured generator torque, searched upwards from low wind so that it lands on
    /// the operating branch (torque rising with wind); the initial wind if there is none.
    fn starting_wind(&self, inp: &FusedInputs) -> f64 {
        let shaft = self.shaft_gain * inp.generator_torque_n_m;
        let w = inp.rotor_speed_rad_s;
        let v_max = self.max_wind(w, inp.blade_pitch_rad);
        let mut v0 = self.settings.initial_wind_m_s.min(v_max);
        if shaft.is_finite() && shaft > 0.0 {
            let mut v = 2.0;
            while v < v_max {
                if self.loads(v, w, inp).torque_n_m >= shaft {
                    v0 = v;
                    break;
                }
                v += 0.1;
            }
        }
        v0.max(self.min_wind(w, v_max))
    }

    /// Scaled thrust on the tower `u_s` for loads `a` and bias `b`, and `g`, its
    /// derivatives by (v, ω, b).
    #[inline]
    fn scaled_input(&self, a: &AeroLoads, b: f64) -> (f64, [f64; 3]) {
        let sc = self.input_scale_n;
        (
            (a.thrust_n - self.input_offset_n) / sc + b,
            [a.d_thrust_d_wind / sc, a.d_thrust_d_speed / sc, 1.0],
        )
    }

    /// The real state index `r` (of `n + 3`) in a kernel of `nz` states.
    fn slot(&self, r: usize, nz: usize) -> usize {
        if r < self.n {
            r
        } else {
            r + nz - 3 - self.n
        }
    }
}

/// A kernel's parameters as dense matrices of its size (`nz` states, `m` measurements),
/// the model's padded with zeros (and a unit variance in R for each padded output).
struct Design {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DVector<f64>,
    x_static: DMatrix<f64>,
    q: DMatrix<f64>,
    r: DMatrix<f64>,
    sxe: DMatrix<f64>,
    out_offset: DVector<f64>,
    out_scale: DVector<f64>,
}

impl Design {
    fn new(
        model: &TowerModel,
        plant: &Plant,
        x_static: &DVector<f64>,
        nz: usize,
        m: usize,
    ) -> Self {
        let (n, p) = (plant.n, plant.p);
        let (iv, iw, ib, ow) = (nz - 3, nz - 2, nz - 1, m - 1);
        let re = &model.innovation_covariance;
        let kre = &model.k * re;
        let s = &plant.settings;
        let dt = model.sample_time_s;
        let mut d = Design {
            a: DMatrix::zeros(nz, nz),
            b: DMatrix::zeros(nz, 1),
            c: DMatrix::zeros(m, nz),
            d: DVector::zeros(m),
            x_static: DMatrix::zeros(nz, 1),
            q: DMatrix::zeros(nz, nz),
            r: DMatrix::identity(m, m),
            sxe: DMatrix::zeros(nz, m),
            out_offset: DVector::zeros(m),
            out_scale: DVector::from_element(m, 1.0),
        };
        d.a.view_mut((0, 0), (n, n)).copy_from(&model.a);
        d.b.view_mut((0, 0), (n, 1)).copy_from(&model.b);
        d.c.view_mut((0, 0), (p, n)).copy_from(&model.c);
        d.d.rows_mut(0, p).copy_from(&model.d.column(0));
        d.x_static.view_mut((0, 0), (n, 1)).copy_from(x_static);
        d.q.view_mut((0, 0), (n, n))
            .copy_from(&(&kre * model.k.transpose()));
        d.q[(iv, iv)] = s.wind_process_noise_m2_per_s3 * dt;
        d.q[(iw, iw)] = s.rotor_speed_process_noise_rad2_per_s3 * dt;
        d.q[(ib, ib)] = s.thrust_bias_process_noise_n2_per_s * dt / model.input_scale_n.powi(2);
        d.r.view_mut((0, 0), (p, p)).copy_from(re);
        if let Some(i) = model.deflection_output() {
            d.r[(i, i)] += (s.deflection_noise_std_m / model.output_scale[i]).powi(2);
        }
        d.r[(ow, ow)] = s.rotor_speed_noise_std_rad_s.powi(2);
        d.sxe.view_mut((0, 0), (n, p)).copy_from(&kre);
        for i in 0..p {
            d.out_offset[i] = model.output_offset[i];
            d.out_scale[i] = model.output_scale[i];
        }
        d
    }
}

/// One kernel per state and measurement dimension (`NZ` = n + 3 states, `M` = p + 1
/// measurements), smallest first; a model between two sizes runs in the next larger one,
/// padded with tower states and outputs that stay exactly zero (zero rows and columns in
/// A, B, C, D, K, Q and P; a unit variance in R), which leave every other number as it
/// would be without them.
macro_rules! kernels {
    ($(($name:ident, $nz:literal, $m:literal)),* $(,)?) => {
        /// The filter's numbers, in stack arrays of a size fixed at compile time.
        #[derive(Debug, Clone, PartialEq)]
        enum Kernel {
            $(
                #[doc = concat!($nz, " states, ", $m, " measurements.")]
                $name(Box<Ekf<$nz, $m>>),
            )*
        }

        impl Kernel {
            /// The smallest kernel that holds the model.
            fn new(model: &TowerModel, plant: &Plant, x_static: &DVector<f64>)
                -> Result<Kernel, FusedError> {
                let (nz, m) = (plant.n + 3, plant.p + 1);
                $(
                    if nz <= $nz && m <= $m {
                        let d = Design::new(model, plant, x_static, $nz, $m);
                        return Ok(Kernel::$name(Box::new(Ekf::new(&d))));
                    }
                )*
                Err(FusedError::Model(
                    "order is above 20 or it has more than 4 outputs (the fused filter's \
                     largest size)",
                ))
            }

            fn get(&self) -> &dyn Filter {
                match self {
                    $(Kernel::$name(k) => k.as_ref(),)*
                }
            }

            fn get_mut(&mut self) -> &mut dyn Filter {
                match self {
                    $(Kernel::$name(k) => k.as_mut(),)*
                }
            }
        }
    };
}

kernels!(
    (N4M2, 4, 2),
    (N5M2, 5, 2),
    (N6M2, 6, 2),
    (N7M2, 7, 2),
    (N8M2, 8, 2),
    (N9M2, 9, 2),
    (N10M2, 10, 2),
    (N11M2, 11, 2),
    (N12M2, 12, 2),
    (N13M2, 13, 2),
    (N7M3, 7, 3),
    (N13M3, 13, 3),
    (N23M5, 23, 5),
);

/// A kernel, whatever its size.
trait Filter: std::fmt::Debug {
    fn step(
        &mut self,
        plant: &Plant,
        y: &[f64],
        inp: &FusedInputs,
        mask: MeasurementMask,
        gate_nis: f64,
    ) -> FusedEstimate;
    fn reset(&mut self);
    fn reset_thrust_bias(&mut self, plant: &Plant);
    fn state(&self, plant: &Plant) -> Vec<f64>;
    fn set_state(&mut self, plant: &Plant, s: &[f64]) -> bool;
    #[cfg(test)]
    fn linearise_dense(
        &self,
        plant: &Plant,
        z: &DVector<f64>,
        inp: &FusedInputs,
    ) -> (DVector<f64>, DMatrix<f64>, DVector<f64>, DMatrix<f64>);
}

/// The filter in `NZ` states and `M` measurements, in stack arrays. Matrices are arrays
/// of columns, `a[col][row]`; tower states and outputs past the model's are padding.
#[derive(Debug, Clone, PartialEq)]
struct Ekf<const NZ: usize, const M: usize> {
    // Parameters, fixed at construction.
    /// A (the top-left `NZ − 3` square).
    a: [[f64; NZ]; NZ],
    /// B.
    b: [f64; NZ],
    /// The rows of C.
    c: [[f64; NZ]; M],
    /// D.
    d: [f64; M],
    /// Static state gain (I − A)⁻¹ B.
    x_static: [f64; NZ],
    /// Process noise Qz.
    q: [[f64; NZ]; NZ],
    /// Measurement noise R.
    r: [[f64; M]; M],
    /// Process-measurement cross covariance Sxe.
    sxe: [[f64; NZ]; M],
    /// The outputs' offsets and scales (0 and 1 in padding) [output unit].
    out_offset: [f64; M],
    out_scale: [f64; M],
    // State.
    z: [f64; NZ],
    p: [[f64; NZ]; NZ],
    started: bool,
    /// Running mean of the filtered wind v̄ [m/s].
    wind_mean: f64,
}

/// The model linearised at a state: the loads there, f(z), h(z), and what F and H need
/// beyond the fixed A, B, C, D.
struct Linearisation<const NZ: usize, const M: usize> {
    loads: AeroLoads,
    /// `g = ∂u_s/∂(v, ω, b)`: F's tower rows are `[A, B g']`, H's `[C, D g']`.
    g: [f64; 3],
    /// F's ω row beyond zeros: `[∂ω'/∂v, ∂ω'/∂ω]`.
    t_omega: [f64; 2],
    f: [f64; NZ],
    h: [f64; M],
}

impl<const NZ: usize, const M: usize> Ekf<NZ, M> {
    /// Tower states (the model's, then padding).
    const N: usize = NZ - 3;
    /// The wind's, the rotor speed's and the thrust bias's places in z.
    const IV: usize = NZ - 3;
    const IW: usize = NZ - 2;
    const IB: usize = NZ - 1;
    /// The rotor speed's place among the measurements.
    const OW: usize = M - 1;

    /// The kernel of the padded design `d` (of `NZ` states and `M` measurements).
    fn new(d: &Design) -> Self {
        let col = |m: &DMatrix<f64>, j: usize| -> [f64; NZ] { std::array::from_fn(|i| m[(i, j)]) };
        let row = |m: &DMatrix<f64>, i: usize| -> [f64; NZ] { std::array::from_fn(|j| m[(i, j)]) };
        Ekf {
            a: std::array::from_fn(|j| col(&d.a, j)),
            b: col(&d.b, 0),
            c: std::array::from_fn(|i| row(&d.c, i)),
            d: std::array::from_fn(|i| d.d[i]),
            x_static: col(&d.x_static, 0),
            q: std::array::from_fn(|j| col(&d.q, j)),
            r: std::array::from_fn(|j| std::array::from_fn(|i| d.r[(i, j)])),
            sxe: std::array::from_fn(|j| col(&d.sxe, j)),
            out_offset: std::array::from_fn(|i| d.out_offset[i]),
            out_scale: std::array::from_fn(|i| d.out_scale[i]),
            z: [0.0; NZ],
            p: [[0.0; NZ]; NZ],
            started: false,
            wind_mean: 0.0,
        }
    }

    /// f(z), h(z) and the variable parts of F and H.
    #[inline(always)]
    fn linearise(&self, plant: &Plant, z: &[f64; NZ], inp: &FusedInputs) -> Linearisation<NZ, M> {
        let n = Self::N;
        let a = plant.loads(z[Self::IV], z[Self::IW], inp);
        let (u, g) = plant.scaled_input(&a, z[Self::IB]);
        let mut f = [0.0; NZ];
        for i in 0..n {
            f[i] = self.b[i] * u;
        }
        for k in 0..n {
            for i in 0..n {
                f[i] += self.a[k][i] * z[k];
            }
        }
        let v = z[Self::IV];
        f[Self::IV] = self.wind_mean + plant.phi * (v - self.wind_mean);
        let shaft = plant.shaft_gain * inp.generator_torque_n_m;
        f[Self::IW] = z[Self::IW] + plant.k_j * (a.torque_n_m - shaft);
        f[Self::IB] = z[Self::IB];
        let mut h = [0.0; M];
        for i in 0..Self::OW {
            let mut s = self.d[i] * u;
            for k in 0..n {
                s += self.c[i][k] * z[k];
            }
            h[i] = s;
        }
        h[Self::OW] = z[Self::IW];
        Linearisation {
            t_omega: [
                plant.k_j * a.d_torque_d_wind,
                1.0 + plant.k_j * a.d_torque_d_speed,
            ],
            loads: a,
            g,
            f,
            h,
        }
    }

    /// `F x`, F with its structure `[A, B g'; 0, T]` (T diagonal `[φ, 1, 1]` but for the
    /// ω row `[tv, tw, 0]`).
    #[inline(always)]
    fn apply_f(&self, lin: &Linearisation<NZ, M>, phi: f64, x: &[f64; NZ]) -> [f64; NZ] {
        let n = Self::N;
        let (iv, iw, ib) = (Self::IV, Self::IW, Self::IB);
        let g = &lin.g;
        let gx = g[0] * x[iv] + g[1] * x[iw] + g[2] * x[ib];
        let mut o = [0.0; NZ];
        for i in 0..n {
            o[i] = self.b[i] * gx;
        }
        for k in 0..n {
            for i in 0..n {
                o[i] += self.a[k][i] * x[k];
            }
        }
        o[iv] = phi * x[iv];
        o[iw] = lin.t_omega[0] * x[iv] + lin.t_omega[1] * x[iw];
        o[ib] = x[ib];
        o
    }

    /// `H_i x`, row i of H: `[C_i, D_i g']`, and `e_ω'` for the rotor speed.
    #[inline(always)]
    fn h_row(&self, lin: &Linearisation<NZ, M>, i: usize, x: &[f64; NZ]) -> f64 {
        if i == Self::OW {
            return x[Self::IW];
        }
        let g = &lin.g;
        let mut s = self.d[i] * (g[0] * x[Self::IV] + g[1] * x[Self::IW] + g[2] * x[Self::IB]);
        for k in 0..Self::N {
            s += self.c[i][k] * x[k];
        }
        s
    }

    /// Start from the measured rotor speed, the wind that balances the generator torque
    /// and the tower at rest under the thrust they make.
    fn start(&mut self, plant: &Plant, inp: &FusedInputs) {
        let v0 = plant.starting_wind(inp);
        self.z = [0.0; NZ];
        self.z[Self::IV] = v0;
        self.z[Self::IW] = inp.rotor_speed_rad_s;
        self.wind_mean = v0;
        let a = plant.loads(v0, inp.rotor_speed_rad_s, inp);
        let (u, _) = plant.scaled_input(&a, 0.0);
        for i in 0..Self::N {
            self.z[i] = self.x_static[i] * u;
        }
        self.p = [[0.0; NZ]; NZ];
        let s = &plant.settings;
        self.p[Self::IV][Self::IV] = s.initial_wind_std_m_s.powi(2);
        self.p[Self::IW][Self::IW] = s.rotor_speed_noise_std_rad_s.powi(2);
        self.p[Self::IB][Self::IB] = (s.initial_thrust_bias_std_n / plant.input_scale_n).powi(2);
        self.started = true;
    }

    /// The innovations ε = y − h(z), `P H'` by columns, and `S = H P H' + R` (one
    /// triangle, mirrored).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn innovations(
        &self,
        plant: &Plant,
        lin: &Linearisation<NZ, M>,
        y: &[f64],
        inp: &FusedInputs,
    ) -> ([f64; M], [[f64; NZ]; M], [[f64; M]; M]) {
        let (iv, iw, ib) = (Self::IV, Self::IW, Self::IB);
        let mut eps = [0.0; M];
        for (i, e) in eps.iter_mut().enumerate().take(plant.p) {
            let yi = y.get(i).copied().unwrap_or(f64::NAN);
            *e = (yi - self.out_offset[i]) / self.out_scale[i] - lin.h[i];
        }
        eps[Self::OW] = inp.rotor_speed_rad_s - lin.h[Self::OW];
        let ph: [[f64; NZ]; M] = std::array::from_fn(|i| {
            if i == Self::OW {
                return self.p[iw];
            }
            let g = &lin.g;
            let mut col = [0.0; NZ];
            for (r, c) in col.iter_mut().enumerate() {
                *c = self.d[i]
                    * (g[0] * self.p[iv][r] + g[1] * self.p[iw][r] + g[2] * self.p[ib][r]);
            }
            for k in 0..Self::N {
                let cik = self.c[i][k];
                for (c, pk) in col.iter_mut().zip(&self.p[k]) {
                    *c += cik * pk;
                }
            }
            col
        });
        let mut s = self.r;
        for j in 0..M {
            for i in j..M {
                s[j][i] += self.h_row(lin, i, &ph[j]);
                s[i][j] = s[j][i];
            }
        }
        (eps, ph, s)
    }

    /// Which measurements the step uses: those in `mask`, less any whose NIS exceeds
    /// `gate_nis` (a spike). A measurement not used has its innovation zeroed and only R
    /// on its row and column of S, so that it contributes no gain. Returns the used
    /// ones, the NIS of the first tower output and of the rotor speed (before any is
    /// dropped; NaN for a missing sample), and the rejected ones.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn gate(
        &self,
        plant: &Plant,
        y: &[f64],
        inp: &FusedInputs,
        mask: MeasurementMask,
        gate_nis: f64,
        eps: &mut [f64; M],
        s: &mut [[f64; M]; M],
    ) -> ([bool; M], [f64; 2], MeasurementMask) {
        let mut used: [bool; M] = std::array::from_fn(|i| {
            if i == Self::OW {
                mask & ROTOR_SPEED_BIT != 0
            } else {
                i >= plant.p || (i < 31 && mask & (1 << i) != 0)
            }
        });
        let nis_of = |i: usize| {
            let yi = if i == Self::OW {
                inp.rotor_speed_rad_s
            } else {
                y.get(i).copied().unwrap_or(f64::NAN)
            };
            if yi.is_finite() {
                eps[i] * eps[i] / s[i][i]
            } else {
                f64::NAN
            }
        };
        let nis = [
            if plant.p > 0 { nis_of(0) } else { f64::NAN },
            nis_of(Self::OW),
        ];
        let mut rejected: MeasurementMask = 0;
        if used[0] && plant.p > 0 && nis[0] > gate_nis {
            used[0] = false;
            rejected |= 1;
        }
        if used[Self::OW] && nis[1] > gate_nis {
            used[Self::OW] = false;
            rejected |= ROTOR_SPEED_BIT;
        }
        for i in 0..M {
            if !used[i] {
                eps[i] = 0.0;
                for j in 0..M {
                    if j != i {
                        s[i][j] = 0.0;
                        s[j][i] = 0.0;
                    }
                }
                s[i][i] = self.r[i][i].max(f64::MIN_POSITIVE);
            }
        }
        (used, nis, rejected)
    }

    /// The filter gain `L = P H' S⁻¹` and the predictor gain `Kp = F L + Sxe S⁻¹`, zero
    /// for the measurements not used.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn gains(
        &self,
        plant: &Plant,
        lin: &Linearisation<NZ, M>,
        ph: &[[f64; NZ]; M],
        s_inv: &[[f64; M]; M],
        used: &[bool; M],
    ) -> ([[f64; NZ]; M], [[f64; NZ]; M]) {
        let mut l = [[0.0; NZ]; M];
        let mut kp = [[0.0; NZ]; M];
        for j in 0..M {
            for k in 0..M {
                let w = s_inv[j][k];
                for r in 0..NZ {
                    l[j][r] += ph[k][r] * w;
                    kp[j][r] += self.sxe[k][r] * w;
                }
            }
            let fl = self.apply_f(lin, plant.phi, &l[j]);
            for (k, f) in kp[j].iter_mut().zip(fl) {
                *k += f;
            }
            if !used[j] {
                l[j] = [0.0; NZ];
                kp[j] = [0.0; NZ];
            }
        }
        (l, kp)
    }

    /// `P ← F P F' + Q − Kp S Kp'`: F P by columns; F P F' = F (F P)' by columns (P is
    /// symmetric); the sum on and below the diagonal, mirrored. False if any element is
    /// not finite.
    #[inline(always)]
    fn propagate_covariance(
        &mut self,
        plant: &Plant,
        lin: &Linearisation<NZ, M>,
        s: &[[f64; M]; M],
        kp: &[[f64; NZ]; M],
    ) -> bool {
        let fp: [[f64; NZ]; NZ] = std::array::from_fn(|c| self.apply_f(lin, plant.phi, &self.p[c]));
        let mut ks = [[0.0; NZ]; M];
        for j in 0..M {
            for k in 0..M {
                let w = s[j][k];
                for (o, x) in ks[j].iter_mut().zip(&kp[k]) {
                    *o += x * w;
                }
            }
        }
        let mut finite = true;
        for j in 0..NZ {
            let row: [f64; NZ] = std::array::from_fn(|c| fp[c][j]);
            let fpf = self.apply_f(lin, plant.phi, &row);
            for i in j..NZ {
                let mut v = fpf[i] + self.q[j][i];
                for k in 0..M {
                    v -= ks[k][i] * kp[k][j];
                }
                finite &= v.is_finite();
                self.p[j][i] = v;
                self.p[i][j] = v;
            }
        }
        finite
    }
}

impl<const NZ: usize, const M: usize> Filter for Ekf<NZ, M> {
    fn step(
        &mut self,
        plant: &Plant,
        y: &[f64],
        inp: &FusedInputs,
        mask: MeasurementMask,
        gate_nis: f64,
    ) -> FusedEstimate {
        let fresh = !self.started;
        if fresh {
            self.start(plant, inp);
        }
        let (iv, iw, ib) = (Self::IV, Self::IW, Self::IB);
        // Linearise at the prediction: ε = y − h(z).
        let lin = self.linearise(plant, &self.z, inp);
        let a = lin.loads;
        let (v_pred, w_pred) = (self.z[iv].max(MIN_WIND_M_S), self.z[iw]);
        let (mut eps, ph, mut s) = self.innovations(plant, &lin, y, inp);
        let (used, nis, rejected) = self.gate(plant, y, inp, mask, gate_nis, &mut eps, &mut s);
        let Some(s_inv) = cholesky_inverse(&s) else {
            self.started = false;
            return FusedEstimate::default();
        };
        let (l, kp) = self.gains(plant, &lin, &ph, &s_inv, &used);
        // Filtered wind and bias, and their variances.
        let (mut v_f, mut b_f) = (self.z[iv], self.z[ib]);
        let (mut var_v, mut var_b) = (self.p[iv][iv], self.p[ib][ib]);
        for j in 0..M {
            v_f += l[j][iv] * eps[j];
            b_f += l[j][ib] * eps[j];
            var_v -= l[j][iv] * ph[j][iv];
            var_b -= l[j][ib] * ph[j][ib];
        }
        // Prediction: z ← f(z) + Kp ε.
        let mut z = lin.f;
        for j in 0..M {
            for (zr, k) in z.iter_mut().zip(&kp[j]) {
                *zr += k * eps[j];
            }
        }
        // Keep the wind on the operating branch (λ ≥ max(MIN_TIP_SPEED_RATIO, λ_Q(β)))
        // and on the surfaces (λ ≤ their highest λ).
        let (w, b) = (inp.rotor_speed_rad_s, inp.blade_pitch_rad);
        let v_max = plant.max_wind(w, b);
        let v_min = plant.min_wind(w, v_max);
        z[iv] = z[iv].clamp(v_min, v_max);
        let v_f = v_f.clamp(v_min, v_max);
        self.wind_mean += plant.mean_weight * (v_f - self.wind_mean);
        let finite =
            self.propagate_covariance(plant, &lin, &s, &kp) && z.iter().all(|v| v.is_finite());
        self.z = z;
        if !finite {
            self.started = false;
            return FusedEstimate::default();
        }
        // Loads at the filtered wind and the measured rotor speed, to first order about
        // the linearisation point (the filter's own model; one surface evaluation less).
        let dv = v_f - v_pred;
        let dw = w - w_pred;
        let thrust = a.thrust_n + a.d_thrust_d_wind * dv + a.d_thrust_d_speed * dw;
        let torque = a.torque_n_m + a.d_torque_d_wind * dv + a.d_torque_d_speed * dw;
        let sc = plant.input_scale_n;
        let thrust_var = (a.d_thrust_d_wind.powi(2) * var_v.max(0.0)) + var_b.max(0.0) * sc * sc;
        FusedEstimate {
            wind_speed_m_s: v_f,
            wind_speed_std_m_s: var_v.max(0.0).sqrt(),
            thrust_n: thrust + b_f * sc,
            thrust_std_n: thrust_var.sqrt(),
            aerodynamic_torque_n_m: torque,
            tip_speed_ratio: w * plant.aero.radius_m() / v_f,
            inside: a.inside && !fresh,
            innovation: eps[0] * self.out_scale[0],
            predicted_output: lin.h[0] * self.out_scale[0] + self.out_offset[0],
            nis,
            rejected,
            thrust_bias_n: b_f * sc,
        }
    }

    fn reset_thrust_bias(&mut self, plant: &Plant) {
        let ib = Self::IB;
        self.z[ib] = 0.0;
        for j in 0..NZ {
            self.p[j][ib] = 0.0;
            self.p[ib][j] = 0.0;
        }
        self.p[ib][ib] = (plant.settings.initial_thrust_bias_std_n / plant.input_scale_n).powi(2);
    }

    fn reset(&mut self) {
        self.started = false;
        self.z = [0.0; NZ];
        self.p = [[0.0; NZ]; NZ];
    }

    fn state(&self, plant: &Plant) -> Vec<f64> {
        let nz = plant.n + 3;
        let mut v = Vec::with_capacity(2 + nz * (1 + nz));
        v.push(if self.started { 1.0 } else { 0.0 });
        v.extend((0..nz).map(|r| self.z[plant.slot(r, NZ)]));
        for i in 0..nz {
            v.extend((0..nz).map(|j| self.p[plant.slot(j, NZ)][plant.slot(i, NZ)]));
        }
        v.push(self.wind_mean);
        v
    }

    fn set_state(&mut self, plant: &Plant, s: &[f64]) -> bool {
        let nz = plant.n + 3;
        if s.len() != 2 + nz + nz * nz {
            return false;
        }
        self.wind_mean = s[1 + nz + nz * nz];
        self.started = s[0] != 0.0;
        for r in 0..nz {
            self.z[plant.slot(r, NZ)] = s[1 + r];
            for j in 0..nz {
                self.p[plant.slot(j, NZ)][plant.slot(r, NZ)] = s[1 + nz + r * nz + j];
            }
        }
        true
    }

    #[cfg(test)]
    fn linearise_dense(
        &self,
        plant: &Plant,
        z: &DVector<f64>,
        inp: &FusedInputs,
    ) -> (DVector<f64>, DMatrix<f64>, DVector<f64>, DMatrix<f64>) {
        let (nz, m) = (plant.n + 3, plant.p + 1);
        let out = |i: usize| if i < plant.p { i } else { Self::OW };
        let mut zk = [0.0; NZ];
        for r in 0..nz {
            zk[plant.slot(r, NZ)] = z[r];
        }
        let lin = self.linearise(plant, &zk, inp);
        let (mut f, mut jf) = (DVector::zeros(nz), DMatrix::zeros(nz, nz));
        let (mut h, mut jh) = (DVector::zeros(m), DMatrix::zeros(m, nz));
        for c in 0..nz {
            let mut e = [0.0; NZ];
            e[plant.slot(c, NZ)] = 1.0;
            let col = self.apply_f(&lin, plant.phi, &e);
            for r in 0..nz {
                jf[(r, c)] = col[plant.slot(r, NZ)];
            }
            for i in 0..m {
                jh[(i, c)] = self.h_row(&lin, out(i), &e);
            }
            f[c] = lin.f[plant.slot(c, NZ)];
        }
        for i in 0..m {
            h[i] = lin.h[out(i)];
        }
        (f, jf, h, jh)
    }
}

/// `S⁻¹` of a symmetric positive-definite `S` by its Cholesky factor `S = G G'`,
/// `S⁻¹ = G⁻ᵀ G⁻¹`; `None` if S is not positive definite (or not finite).
#[inline(always)]
fn cholesky_inverse<const M: usize>(s: &[[f64; M]; M]) -> Option<[[f64; M]; M]> {
    // G (lower, g[row][col]), then its inverse in place, both lower triangular.
    let mut g = [[0.0; M]; M];
    for j in 0..M {
        let mut d = s[j][j];
        for k in 0..j {
            d -= g[j][k] * g[j][k];
        }
        // Not positive, or NaN.
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let gjj = d.sqrt();
        g[j][j] = gjj;
        for i in j + 1..M {
            let mut v = s[j][i];
            for k in 0..j {
                v -= g[i][k] * g[j][k];
            }
            g[i][j] = v / gjj;
        }
    }
    let mut gi = [[0.0; M]; M];
    for j in 0..M {
        gi[j][j] = 1.0 / g[j][j];
        for i in j + 1..M {
            let mut v = 0.0;
            for k in j..i {
                v -= g[i][k] * gi[k][j];
            }
            gi[i][j] = v / g[i][i];
        }
    }
    let mut out = [[0.0; M]; M];
    for i in 0..M {
        for j in 0..=i {
            let mut v = 0.0;
            for k in i..M {
                v += gi[k][i] * gi[k][j];
            }
            out[i][j] = v;
            out[j][i] = v;
        }
    }
    Some(out)
}

impl FusedFilter {
    /// Build the filter. All buffers are allocated here.
    pub fn new(
        model: &TowerModel,
        aero: RotorAero,
        drive: Drivetrain,
        settings: FusedSettings,
    ) -> Result<Self, FusedError> {
        let set = |name, value: f64, ok: bool, why| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(FusedError::Setting { name, value, why })
            }
        };
        let s = &settings;
        set(
            "wind_process_noise",
            s.wind_process_noise_m2_per_s3,
            s.wind_process_noise_m2_per_s3 > 0.0,
            "must be finite and > 0 [m²/s³]",
        )?;
        set(
            "thrust_bias_process_noise",
            s.thrust_bias_process_noise_n2_per_s,
            s.thrust_bias_process_noise_n2_per_s >= 0.0,
            "must be finite and >= 0 [N²/s]",
        )?;
        set(
            "rotor_speed_process_noise",
            s.rotor_speed_process_noise_rad2_per_s3,
            s.rotor_speed_process_noise_rad2_per_s3 >= 0.0,
            "must be finite and >= 0 [rad²/s³]",
        )?;
        set(
            "rotor_speed_noise_std",
            s.rotor_speed_noise_std_rad_s,
            s.rotor_speed_noise_std_rad_s > 0.0,
            "must be finite and > 0 [rad/s]",
        )?;
        set(
            "deflection_noise_std",
            s.deflection_noise_std_m,
            s.deflection_noise_std_m >= 0.0,
            "must be finite and >= 0 [m]",
        )?;
        set(
            "initial_wind",
            s.initial_wind_m_s,
            s.initial_wind_m_s > 0.0,
            "must be finite and > 0 [m/s]",
        )?;
        set(
            "initial_wind_std",
            s.initial_wind_std_m_s,
            s.initial_wind_std_m_s > 0.0,
            "must be finite and > 0 [m/s]",
        )?;
        set(
            "initial_thrust_bias_std",
            s.initial_thrust_bias_std_n,
            s.initial_thrust_bias_std_n >= 0.0,
            "must be finite and >= 0 [N]",
        )?;
        // Infinite is allowed here (a random walk).
        if s.wind_time_constant_s.is_nan() || s.wind_time_constant_s <= 0.0 {
            return Err(FusedError::Setting {
                name: "wind_time_constant",
                value: s.wind_time_constant_s,
                why: "must be > 0 [s] (infinite: a random walk)",
            });
        }
        set(
            "drivetrain inertia",
            drive.inertia_kg_m2,
            drive.inertia_kg_m2 > 0.0,
            "must be finite and > 0 [kg·m²]",
        )?;
        set(
            "gearbox ratio",
            drive.gearbox_ratio,
            drive.gearbox_ratio > 0.0,
            "must be finite and > 0 [1]",
        )?;
        set(
            "gearbox efficiency",
            drive.gearbox_efficiency,
            drive.gearbox_efficiency > 0.0 && drive.gearbox_efficiency <= 1.0,
            "must be in (0, 1] [1]",
        )?;
        let (n, p) = (model.order(), model.outputs());
        if n == 0 || p == 0 {
            return Err(FusedError::Model("order and output count must be >= 1"));
        }
        if model.b.shape() != (n, 1)
            || model.c.shape() != (p, n)
            || model.d.shape() != (p, 1)
            || model.k.shape() != (n, p)
            || model.innovation_covariance.shape() != (p, p)
            || model.output_scale.len() != p
            || model.output_offset.len() != p
        {
            return Err(FusedError::Model("matrix dimensions disagree"));
        }
        let dt = model.sample_time_s;
        let eye = DMatrix::<f64>::identity(n, n);
        let x_static = (eye - &model.a)
            .lu()
            .solve(&model.b)
            .ok_or(FusedError::Model("I − A is singular"))?
            .column(0)
            .into_owned();
        let plant = Plant {
            lambda_max: aero.surfaces().x().last().copied().unwrap_or(f64::INFINITY),
            pitch_knots_rad: aero.surfaces().y().to_vec(),
            lowest_tsr: lowest_tip_speed_ratios(&aero),
            aero,
            settings,
            n,
            p,
            k_j: dt / drive.inertia_kg_m2,
            shaft_gain: drive.gearbox_ratio / drive.gearbox_efficiency,
            phi: (-dt / s.wind_time_constant_s).exp(),
            mean_weight: 1.0 - (-dt / MEAN_WIND_TIME_CONSTANT_S).exp(),
            input_scale_n: model.input_scale_n,
            input_offset_n: model.input_offset_n,
        };
        Ok(FusedFilter {
            kernel: Kernel::new(model, &plant, &x_static)?,
            plant,
        })
    }

    /// Number of filter states, tower order + 3.
    pub fn state_dim(&self) -> usize {
        self.plant.n + 3
    }

    /// The aerodynamic surfaces.
    pub fn aero(&self) -> &RotorAero {
        &self.plant.aero
    }

    /// The settings.
    pub fn settings(&self) -> &FusedSettings {
        &self.plant.settings
    }

    /// Forget the thrust bias (back to 0 with its initial variance): when the tower
    /// signal it was learnt from is found faulty.
    pub fn reset_thrust_bias(&mut self) {
        self.kernel.get_mut().reset_thrust_bias(&self.plant);
    }

    /// Forget everything: the next step starts the filter again.
    pub fn reset(&mut self) {
        self.kernel.get_mut().reset();
    }

    /// State transition `f(z)` into `out` and its Jacobian `F` into `jac` (tests only).
    #[cfg(test)]
    pub fn transition(
        &self,
        z: &DVector<f64>,
        inp: &FusedInputs,
        out: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) {
        let (f, jf, _, _) = self.kernel.get().linearise_dense(&self.plant, z, inp);
        out.copy_from(&f);
        jac.copy_from(&jf);
    }

    /// Measurement prediction `h(z)` (scaled tower outputs, then ω) into `out` and its
    /// Jacobian `H` into `jac` (tests only).
    #[cfg(test)]
    pub fn measurement(
        &self,
        z: &DVector<f64>,
        inp: &FusedInputs,
        out: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) {
        let (_, _, h, jh) = self.kernel.get().linearise_dense(&self.plant, z, inp);
        out.copy_from(&h);
        jac.copy_from(&jh);
    }

    /// Advance one sample with the tower signals `y` (physical units, one per model
    /// output) and the inputs. Allocates nothing.
    pub fn step(&mut self, y: &[f64], inp: &FusedInputs) -> FusedEstimate {
        self.step_masked(y, inp, ALL_MEASUREMENTS, f64::INFINITY)
    }

    /// [`FusedFilter::step`] with only the measurements in `mask`: the others (a dropped
    /// or distrusted sensor) are not measured this step, the filter predicts across them
    /// (their values in `y`, or the rotor speed's, may be anything, NaN included; the
    /// rotor speed in `inp` must still be a finite value, the held one say). A
    /// measurement whose normalised innovation squared exceeds `gate_nis` is dropped too
    /// (a spike; `f64::INFINITY`: none is).
    pub fn step_masked(
        &mut self,
        y: &[f64],
        inp: &FusedInputs,
        mask: MeasurementMask,
        gate_nis: f64,
    ) -> FusedEstimate {
        self.kernel
            .get_mut()
            .step(&self.plant, y, inp, mask, gate_nis)
    }

    /// G / η: generator torque (high-speed shaft) to torque on the low-speed shaft [1].
    pub fn shaft_gain(&self) -> f64 {
        self.plant.shaft_gain
    }

    /// The loads at the wind of the operating branch (the one the filter keeps, between
    /// `ωR / λ_max` and `ωR / λ_low(β)`) at which `of(loads)` equals `target`, for the
    /// rotor speed, pitch and air density of `inp` (its generator torque is not used), by
    /// bisection in [`BISECTION_STEPS`] steps; `of` must rise with the wind on the branch
    /// (the thrust and the torque do). A target beyond the branch's ends gives the loads
    /// at the nearer end. Allocates nothing.
    pub fn loads_where(
        &self,
        of: impl Fn(&AeroLoads) -> f64,
        target: f64,
        inp: &FusedInputs,
    ) -> AeroLoads {
        let p = &self.plant;
        let w = inp.rotor_speed_rad_s;
        let v_max = p.max_wind(w, inp.blade_pitch_rad);
        let (mut lo, mut hi) = (p.min_wind(w, v_max), v_max);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if of(&p.loads(mid, w, inp)) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        p.loads(0.5 * (lo + hi), w, inp)
    }

    /// The dynamic state: `[started, z, P (row-major), v̄]`.
    pub fn state(&self) -> Vec<f64> {
        self.kernel.get().state(&self.plant)
    }

    /// Restore [`FusedFilter::state`]; `false` if the length is wrong.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        self.kernel.get_mut().set_state(&self.plant, s)
    }
}

#[cfg(all(test, feature = "offline"))]
mod tests {
    use super::*;
    use crate::synthetic::SyntheticTower;

    const R: f64 = 35.0;

    fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// An analytic rotor: Cp peaks at 0.48 near λ = 7.5, Ct rises with λ, both fall
    /// with pitch.
    fn cp(l: f64, b: f64) -> f64 {
        0.48 * (-((l - 7.5) / 4.0).powi(2)).exp() * (-b / 0.3).exp()
    }
    fn ct(l: f64, b: f64) -> f64 {
        0.9 * (1.0 - (-0.3 * l).exp()) * (-b / 0.25).exp()
    }

    fn aero() -> RotorAero {
        let tsr = grid(2.0, 16.0, 57);
        let pitch = grid(0.0, 0.5, 26);
        let (mut t, mut q) = (Vec::new(), Vec::new());
        for &b in &pitch {
            for &l in &tsr {
                t.push(ct(l, b));
                q.push(cp(l, b) / l);
            }
        }
        RotorAero::new(&tsr, &pitch, &t, &q, R).unwrap()
    }

    fn drive() -> Drivetrain {
        Drivetrain {
            inertia_kg_m2: 3.2e6,
            gearbox_ratio: 88.0,
            gearbox_efficiency: 1.0,
        }
    }

    fn model(noise_m: f64) -> TowerModel {
        SyntheticTower::default().tower_model(2.0e5, 1.0e5, 2.0e3, noise_m)
    }

    #[test]
    fn the_wind_is_kept_off_the_stalled_side_of_the_torque() {
        // At the first pitch Cq/λ² = 0.05 exp(−(λ − 4)²) peaks at λ_Q = 4, below the power
        // optimum (Cp = 0.05 λ³ exp(−(λ − 4)²) peaks at λ ≈ 4.35); at the second it falls
        // with λ everywhere, so the fixed floor holds.
        let tsr = grid(1.0, 12.0, 45);
        let pitch = [0.0, 0.2];
        let mut ct = Vec::new();
        let mut cq = Vec::new();
        for (k, _) in pitch.iter().enumerate() {
            for &l in &tsr {
                ct.push(0.8);
                cq.push(if k == 0 {
                    0.05 * l * l * (-(l - 4.0) * (l - 4.0)).exp()
                } else {
                    0.02 / l
                });
            }
        }
        let aero = RotorAero::new(&tsr, &pitch, &ct, &cq, 40.0).unwrap();
        let low = lowest_tip_speed_ratios(&aero);
        assert!((low[0] - 4.0).abs() < 0.03, "λ_Q {}", low[0]);
        assert_eq!(low[1], MIN_TIP_SPEED_RATIO);
        let f = FusedFilter::new(&model(0.003), aero, drive(), FusedSettings::default()).unwrap();
        // ω R = 80 m/s: at β = 0 the wind stops at 80/4 = 20 m/s; halfway, at 80/3.25.
        let p = &f.plant;
        assert!((p.max_wind(2.0, 0.0) - 20.0).abs() < 0.2);
        assert!((p.max_wind(2.0, 0.1) - 80.0 / (0.5 * (low[0] + 2.5))).abs() < 1e-9);
        assert!((p.max_wind(2.0, 0.5) - 32.0).abs() < 1e-9);
    }

    #[test]
    fn jacobians_match_finite_differences() {
        let mut mdl = model(0.003);
        // A feed-through, so the D columns are exercised too.
        mdl.d[(0, 0)] = 0.05;
        let f = FusedFilter::new(&mdl, aero(), drive(), FusedSettings::default()).unwrap();
        let nz = f.state_dim();
        let z = DVector::from_vec(vec![0.3, -0.2, 11.5, 2.0, 0.1]);
        let inp = FusedInputs {
            rotor_speed_rad_s: 2.0,
            blade_pitch_rad: 0.08,
            generator_torque_n_m: 7000.0,
            air_density_kg_m3: 1.225,
        };
        let mut fz = DVector::zeros(nz);
        let mut jf = DMatrix::zeros(nz, nz);
        let mut hz = DVector::zeros(2);
        let mut jh = DMatrix::zeros(2, nz);
        f.transition(&z, &inp, &mut fz, &mut jf);
        f.measurement(&z, &inp, &mut hz, &mut jh);
        let (mut fp, mut fm) = (DVector::zeros(nz), DVector::zeros(nz));
        let (mut hp, mut hm) = (DVector::zeros(2), DVector::zeros(2));
        let mut scratch = DMatrix::zeros(nz, nz);
        let mut scratch_h = DMatrix::zeros(2, nz);
        for j in 0..nz {
            let h = 1e-6 * z[j].abs().max(1.0);
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[j] += h;
            zm[j] -= h;
            f.transition(&zp, &inp, &mut fp, &mut scratch);
            f.transition(&zm, &inp, &mut fm, &mut scratch);
            f.measurement(&zp, &inp, &mut hp, &mut scratch_h);
            f.measurement(&zm, &inp, &mut hm, &mut scratch_h);
            for i in 0..nz {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (jf[(i, j)] - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "F[{i},{j}] = {} vs {fd}",
                    jf[(i, j)]
                );
            }
            for i in 0..2 {
                let fd = (hp[i] - hm[i]) / (2.0 * h);
                assert!(
                    (jh[(i, j)] - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "H[{i},{j}] = {} vs {fd}",
                    jh[(i, j)]
                );
            }
        }
        // The Jacobians are not trivially zero where the physics couples.
        assert!(jf[(0, 2)].abs() + jf[(1, 2)].abs() > 0.0);
        assert!(jf[(3, 2)] > 0.0);
        assert!(jh[(0, 2)] != 0.0);
    }

    /// Truth: the same rotor and tower, a turbulent-like wind, a k ω² torque law, and the
    /// true thrust 8 % above the map (a Ct error the bias state must absorb).
    fn simulate(seconds: f64, ct_error: f64, noise_m: f64) -> Vec<(f64, f64, f64, f64, f64)> {
        let aero = aero();
        let tower = SyntheticTower::default();
        let (a, b) = tower.discrete();
        let d = drive();
        let dt = tower.sample_time_s;
        let rho = 1.225;
        let k_opt = 0.5 * rho * std::f64::consts::PI * R.powi(5) * 0.48 / 7.5f64.powi(3);
        let n = (seconds / dt) as usize;
        let mut w = 7.5 * 11.0 / R;
        let mut q = [0.0, 0.0];
        let mut out = Vec::with_capacity(n);
        let mut rng_state = 12345u64;
        let mut noise = || {
            // xorshift, then Box-Muller-free approximation: sum of uniforms.
            let mut s = 0.0;
            for _ in 0..12 {
                rng_state ^= rng_state << 13;
                rng_state ^= rng_state >> 7;
                rng_state ^= rng_state << 17;
                s += (rng_state >> 11) as f64 / (1u64 << 53) as f64;
            }
            s - 6.0
        };
        for k in 0..n {
            let t = k as f64 * dt;
            let v = 11.0
                + 0.8 * (0.11 * t).sin()
                + 0.5 * (0.37 * t + 1.0).sin()
                + 0.3 * (1.1 * t + 2.0).sin();
            let beta = 0.0;
            let l = aero.loads(v, w, beta, rho);
            let thrust = l.thrust_n * (1.0 + ct_error);
            let tg = k_opt * w * w / d.gearbox_ratio;
            if k == 0 {
                q[0] = thrust * tower.compliance_m_per_n();
            }
            let y = q[0] + noise_m * noise();
            out.push((v, y, w, beta, tg));
            let qn = a[(0, 0)] * q[0] + a[(0, 1)] * q[1] + b[(0, 0)] * thrust;
            q[1] = a[(1, 0)] * q[0] + a[(1, 1)] * q[1] + b[(1, 0)] * thrust;
            q[0] = qn;
            w += dt / d.inertia_kg_m2 * (l.torque_n_m - d.gearbox_ratio * tg);
        }
        out
    }

    /// The inputs of one sample of [`simulate`]'s record, at sea-level air density.
    fn inputs(w: f64, beta: f64, tg: f64) -> FusedInputs {
        FusedInputs {
            rotor_speed_rad_s: w,
            blade_pitch_rad: beta,
            generator_torque_n_m: tg,
            air_density_kg_m3: 1.225,
        }
    }

    fn run(settings: FusedSettings, ct_error: f64) -> (f64, f64) {
        let noise = 0.003;
        let data = simulate(300.0, ct_error, noise);
        let mut f = FusedFilter::new(
            &model(noise),
            aero(),
            drive(),
            FusedSettings {
                deflection_noise_std_m: 0.0,
                ..settings
            },
        )
        .unwrap();
        let (mut se, mut bias, mut n) = (0.0, 0.0, 0);
        for (k, &(v, y, w, beta, tg)) in data.iter().enumerate() {
            let e = f.step(&[y], &inputs(w, beta, tg));
            assert!(e.wind_speed_m_s.is_finite());
            if k as f64 * 0.0125 > 100.0 {
                se += (e.wind_speed_m_s - v).powi(2);
                bias += e.wind_speed_m_s - v;
                n += 1;
                assert!(e.inside);
                assert!(e.wind_speed_std_m_s > 0.0);
            }
        }
        let r = ((se / n as f64).sqrt(), bias / n as f64);
        eprintln!(
            "ct error {ct_error}: wind RMSE {:.3} m/s, bias {:+.3} m/s",
            r.0, r.1
        );
        r
    }

    #[test]
    fn tracks_the_wind_and_absorbs_a_thrust_map_error() {
        let s = FusedSettings {
            wind_process_noise_m2_per_s3: 0.5,
            thrust_bias_process_noise_n2_per_s: 1e5,
            initial_wind_m_s: 9.0,
            ..FusedSettings::default()
        };
        let (rmse, bias) = run(s, 0.0);
        assert!(rmse < 0.06, "exact map: RMSE {rmse}");
        assert!(bias.abs() < 0.01, "exact map: bias {bias}");
        // 8 % more thrust than the map says: the bias state takes it, and the power balance
        // keeps the mean; without the state the wind reads several times further off.
        let (rmse, bias) = run(s, 0.08);
        assert!(rmse < 0.06, "biased map: RMSE {rmse}");
        assert!(bias.abs() < 0.01, "biased map: bias {bias}");
        let (_, bias_no_state) = run(
            FusedSettings {
                thrust_bias_process_noise_n2_per_s: 0.0,
                initial_thrust_bias_std_n: 0.0,
                ..s
            },
            0.08,
        );
        assert!(
            bias_no_state.abs() > 2.0 * bias.abs(),
            "bias {bias_no_state} without the state vs {bias} with it"
        );
    }

    /// A start-up the model does not know (the deflection read 20 times too high for the
    /// first half second) under aggressive noise settings throws the wind state down:
    /// it must stay on the surfaces (without the lower clamp it fell to 0.5 m/s) and
    /// find its way back.
    #[test]
    fn recovers_from_a_start_up_shock() {
        let noise = 0.003;
        let data = simulate(160.0, 0.0, noise);
        let mut f = FusedFilter::new(
            &model(noise),
            aero(),
            drive(),
            FusedSettings {
                wind_process_noise_m2_per_s3: 300.0,
                thrust_bias_process_noise_n2_per_s: 1e14,
                initial_wind_m_s: 9.0,
                deflection_noise_std_m: 0.0,
                ..FusedSettings::default()
            },
        )
        .unwrap();
        let (mut se, mut n, mut lowest, mut outside) = (0.0, 0, f64::INFINITY, 0);
        for (k, &(v, y, w, beta, tg)) in data.iter().enumerate() {
            let t = k as f64 * 0.0125;
            let y = if t < 0.5 { 20.0 * y } else { y };
            let e = f.step(&[y], &inputs(w, beta, tg));
            lowest = lowest.min(e.wind_speed_m_s);
            if t > 60.0 {
                se += (e.wind_speed_m_s - v).powi(2);
                n += 1;
                outside += usize::from(!e.inside);
            }
        }
        let rmse = (se / n as f64).sqrt();
        // The wind stays where the surfaces still depend on it (λ ≤ 16 at ω R = 82 m/s).
        assert!(lowest >= 82.0 / 16.0 - 0.1, "lowest wind {lowest} m/s");
        assert_eq!(outside, 0, "steps outside the surfaces after 60 s");
        assert!(rmse < 0.5, "wind RMSE after 60 s: {rmse} m/s");
    }

    /// One step against the textbook EKF of the module documentation, formed densely
    /// from F and H ([`FusedFilter::transition`], [`FusedFilter::measurement`]) and the
    /// kernel's Q, R and Sxe: the same filtered wind, z(k+1|k) and P(k+1|k).
    #[test]
    fn step_matches_the_textbook_form() {
        let noise = 0.003;
        let data = simulate(30.0, 0.05, noise);
        let mut mdl = model(noise);
        mdl.d[(0, 0)] = 0.05;
        let mut f = FusedFilter::new(&mdl, aero(), drive(), FusedSettings::default()).unwrap();
        let nz = f.state_dim();
        let x_static = (DMatrix::identity(2, 2) - &mdl.a)
            .lu()
            .solve(&mdl.b)
            .unwrap()
            .column(0)
            .into_owned();
        let d = Design::new(&mdl, &f.plant, &x_static, nz, 2);
        let mut worst: f64 = 0.0;
        for (k, &(_, y, w, beta, tg)) in data.iter().enumerate() {
            let inp = inputs(w, beta, tg);
            if k % 40 != 39 {
                f.step(&[y], &inp);
                continue;
            }
            let s0 = f.state();
            let z = DVector::from_column_slice(&s0[1..1 + nz]);
            let p = DMatrix::from_row_slice(nz, nz, &s0[1 + nz..1 + nz + nz * nz]);
            let (mut fz, mut jf) = (DVector::zeros(nz), DMatrix::zeros(nz, nz));
            let (mut hz, mut jh) = (DVector::zeros(2), DMatrix::zeros(2, nz));
            f.transition(&z, &inp, &mut fz, &mut jf);
            f.measurement(&z, &inp, &mut hz, &mut jh);
            let ys = DVector::from_column_slice(&[(y - d.out_offset[0]) / d.out_scale[0], w]);
            let eps = ys - hz;
            let s = &jh * &p * jh.transpose() + &d.r;
            let s_inv = s.clone().try_inverse().unwrap();
            let l = &p * jh.transpose() * &s_inv;
            let kp = &jf * &l + &d.sxe * &s_inv;
            let z_next = fz + &kp * &eps;
            let p_next = &jf * &p * jf.transpose() + &d.q - &kp * &s * kp.transpose();
            let v_f = z[nz - 3] + (l.row(nz - 3) * &eps)[0];
            let e = f.step(&[y], &inp);
            let s1 = f.state();
            let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
            worst = worst.max(rel(e.wind_speed_m_s, v_f, v_f.abs()));
            let z_scale = z_next.amax();
            for i in 0..nz {
                worst = worst.max(rel(s1[1 + i], z_next[i], z_scale));
            }
            let p_scale = p_next.amax();
            for i in 0..nz {
                for j in 0..nz {
                    worst = worst.max(rel(s1[1 + nz + i * nz + j], p_next[(i, j)], p_scale));
                }
            }
        }
        // Measured 1.8e-16: the kernel's sums in another order, no more.
        assert!(worst < 1e-12, "largest relative difference {worst:e}");
    }

    /// The same filter in the largest kernel, padded with tower states and outputs that
    /// stay zero, gives the same estimates and state as in its own: for one tower signal
    /// and for two (a second output whose innovation the filter also weighs).
    #[test]
    fn a_padded_kernel_gives_the_same_numbers() {
        let noise = 0.003;
        let data = simulate(40.0, 0.05, noise);
        for outputs in [1, 2] {
            let mut mdl = model(noise);
            if outputs == 2 {
                let n = mdl.order();
                mdl.c = mdl.c.clone().insert_row(1, 0.0);
                mdl.c[(1, 0)] = 0.3;
                mdl.c[(1, 1)] = -0.1;
                mdl.d = DMatrix::from_column_slice(2, 1, &[0.0, 0.02]);
                mdl.k = mdl.k.clone().insert_column(1, 0.0);
                mdl.k[(0, 1)] = 0.01;
                mdl.k[(n - 1, 1)] = -0.02;
                let re0 = mdl.innovation_covariance[(0, 0)];
                mdl.innovation_covariance =
                    DMatrix::from_row_slice(2, 2, &[re0, 0.1 * re0, 0.1 * re0, 0.5]);
                mdl.output_scale.push(0.2);
                mdl.output_offset.push(0.0);
                mdl.output_channels.push("YawBrTAxp".into());
            }
            let own = FusedFilter::new(&mdl, aero(), drive(), FusedSettings::default()).unwrap();
            let x_static = (DMatrix::identity(2, 2) - &mdl.a)
                .lu()
                .solve(&mdl.b)
                .unwrap()
                .column(0)
                .into_owned();
            let mut big = own.clone();
            big.kernel = Kernel::N23M5(Box::new(Ekf::new(&Design::new(
                &mdl, &big.plant, &x_static, 23, 5,
            ))));
            assert_ne!(own.kernel, big.kernel);
            let mut own = own;
            for (k, &(_, y, w, beta, tg)) in data.iter().enumerate() {
                let ys = [y, 0.01 * (0.1 * k as f64).sin()];
                let inp = inputs(w, beta, tg);
                let (a, b) = (own.step(&ys, &inp), big.step(&ys, &inp));
                assert_eq!(a, b, "{outputs} outputs, step {k}");
            }
            assert_eq!(own.state(), big.state(), "{outputs} outputs");
        }
    }

    #[test]
    fn state_round_trips_and_bad_settings_are_refused() {
        let mut f =
            FusedFilter::new(&model(0.003), aero(), drive(), FusedSettings::default()).unwrap();
        let inp = FusedInputs {
            rotor_speed_rad_s: 2.0,
            blade_pitch_rad: 0.0,
            generator_torque_n_m: 6000.0,
            air_density_kg_m3: 1.225,
        };
        for k in 0..50 {
            f.step(&[0.1 + 0.001 * k as f64], &inp);
        }
        let s = f.state();
        let a = f.step(&[0.2], &inp);
        assert!(f.set_state(&s));
        let b = f.step(&[0.2], &inp);
        assert_eq!(a, b);
        assert!(!f.set_state(&s[1..]));
        let bad = FusedSettings {
            wind_process_noise_m2_per_s3: -1.0,
            ..FusedSettings::default()
        };
        let e = FusedFilter::new(&model(0.003), aero(), drive(), bad).unwrap_err();
        assert!(e.to_string().contains("wind_process_noise"), "{e}");
        let e = FusedFilter::new(
            &model(0.003),
            aero(),
            Drivetrain {
                gearbox_efficiency: 1.5,
                ..drive()
            },
            FusedSettings::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("gearbox efficiency"), "{e}");
    }
}
