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
//! upwards from low wind) and keeps the wind at `λ ≥` [`MIN_TIP_SPEED_RATIO`] and at
//! `λ ≤` the surfaces' highest tip-speed ratio, where the loads still depend on it.
//!
//! Every buffer is allocated in [`FusedFilter::new`]; [`FusedFilter::step`] allocates
//! nothing (S is factorised by Cholesky in its own buffer).

use super::aero_surface::{AeroLoads, RotorAero, MIN_WIND_M_S};

/// Lowest tip-speed ratio the wind state may reach [1]. Below it (the stalled side of the
/// torque curve, far below any operating point up to cut-out) a second wind would
/// balance the same torque; the state is clamped so that the filter cannot wander there.
pub const MIN_TIP_SPEED_RATIO: f64 = 2.5;

/// Time constant of the running mean v̄ the wind's low-pass process reverts to [s]: an
/// exponential mean of the filtered wind, slow beside the turbulence the filter tracks.
pub const MEAN_WIND_TIME_CONSTANT_S: f64 = 60.0;
use crate::model::TowerModel;
use nalgebra::{Cholesky, DMatrix, DVector};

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
}

/// The fused extended Kalman filter. See the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct FusedFilter {
    model: TowerModel,
    aero: RotorAero,
    drive: Drivetrain,
    settings: FusedSettings,
    /// Static state gain (I − A)⁻¹ B (n).
    x_static: DVector<f64>,
    /// Process noise Qz (N×N).
    q: DMatrix<f64>,
    /// Measurement noise R (m×m).
    r: DMatrix<f64>,
    /// Process-measurement cross covariance Sxe (N×m).
    sxe: DMatrix<f64>,
    // State.
    z: DVector<f64>,
    p: DMatrix<f64>,
    started: bool,
    /// Running mean of the filtered wind v̄ [m/s].
    wind_mean: f64,
    /// φ = exp(−Ts/τ_v) [1].
    phi: f64,
    /// Weight of a new sample in v̄ [1].
    mean_weight: f64,
    // Scratch.
    f: DMatrix<f64>,
    h: DMatrix<f64>,
    ph: DMatrix<f64>,
    s: DMatrix<f64>,
    s_inv: DMatrix<f64>,
    l: DMatrix<f64>,
    kp: DMatrix<f64>,
    nn: DMatrix<f64>,
    nm: DMatrix<f64>,
    y: DVector<f64>,
    eps: DVector<f64>,
    zn: DVector<f64>,
    col: DVector<f64>,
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
        let nz = n + 3;
        let m = p + 1;
        let re = &model.innovation_covariance;
        let mut q = DMatrix::zeros(nz, nz);
        q.view_mut((0, 0), (n, n))
            .copy_from(&(&model.k * re * model.k.transpose()));
        q[(n, n)] = s.wind_process_noise_m2_per_s3 * dt;
        q[(n + 1, n + 1)] = s.rotor_speed_process_noise_rad2_per_s3 * dt;
        q[(n + 2, n + 2)] = s.thrust_bias_process_noise_n2_per_s * dt / model.input_scale_n.powi(2);
        let mut r = DMatrix::zeros(m, m);
        r.view_mut((0, 0), (p, p)).copy_from(re);
        if let Some(i) = model.deflection_output() {
            r[(i, i)] += (s.deflection_noise_std_m / model.output_scale[i]).powi(2);
        }
        r[(p, p)] = s.rotor_speed_noise_std_rad_s.powi(2);
        let mut sxe = DMatrix::zeros(nz, m);
        sxe.view_mut((0, 0), (n, p)).copy_from(&(&model.k * re));
        Ok(FusedFilter {
            model: model.clone(),
            aero,
            drive,
            settings,
            x_static,
            q,
            r,
            sxe,
            z: DVector::zeros(nz),
            p: DMatrix::zeros(nz, nz),
            started: false,
            wind_mean: 0.0,
            phi: (-dt / s.wind_time_constant_s).exp(),
            mean_weight: 1.0 - (-dt / MEAN_WIND_TIME_CONSTANT_S).exp(),
            f: DMatrix::zeros(nz, nz),
            h: DMatrix::zeros(m, nz),
            ph: DMatrix::zeros(nz, m),
            s: DMatrix::zeros(m, m),
            s_inv: DMatrix::zeros(m, m),
            l: DMatrix::zeros(nz, m),
            kp: DMatrix::zeros(nz, m),
            nn: DMatrix::zeros(nz, nz),
            nm: DMatrix::zeros(nz, m),
            y: DVector::zeros(m),
            eps: DVector::zeros(m),
            zn: DVector::zeros(nz),
            col: DVector::zeros(nz),
        })
    }

    /// Number of filter states, tower order + 3.
    pub fn state_dim(&self) -> usize {
        self.z.len()
    }

    /// The aerodynamic surfaces.
    pub fn aero(&self) -> &RotorAero {
        &self.aero
    }

    /// The settings.
    pub fn settings(&self) -> &FusedSettings {
        &self.settings
    }

    /// Highest wind kept at rotor speed ω: `ωR / MIN_TIP_SPEED_RATIO` [m/s].
    fn max_wind(&self, omega: f64) -> f64 {
        (omega * self.aero.radius_m() / MIN_TIP_SPEED_RATIO).max(2.0 * MIN_WIND_M_S)
    }

    /// Lowest wind kept at rotor speed ω: `ωR / λ_max`, λ_max the surfaces' highest
    /// tip-speed ratio, and at least [`MIN_WIND_M_S`] [m/s]. Below it (λ past the table)
    /// the surfaces are flat along λ, the loads no longer depend on the wind, and a wind
    /// state that fell there (a start-up transient, say) could never be pulled back.
    fn min_wind(&self, omega: f64) -> f64 {
        let lambda_max = self.aero.ct().x().last().copied().unwrap_or(f64::INFINITY);
        (omega * self.aero.radius_m() / lambda_max)
            .max(MIN_WIND_M_S)
            .min(self.max_wind(omega))
    }

    /// Forget everything: the next step starts the filter again.
    pub fn reset(&mut self) {
        self.started = false;
        self.z.fill(0.0);
        self.p.fill(0.0);
    }

    /// Loads at the state `z` for the inputs.
    fn loads(&self, z: &DVector<f64>, inp: &FusedInputs) -> AeroLoads {
        let n = self.model.order();
        self.aero
            .loads(z[n], z[n + 1], inp.blade_pitch_rad, inp.air_density_kg_m3)
    }

    /// State transition `f(z)` into `out` and its Jacobian `F` into `jac`.
    pub fn transition(
        &self,
        z: &DVector<f64>,
        inp: &FusedInputs,
        out: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) {
        let a = self.loads(z, inp);
        let wind = WindProcess {
            phi: self.phi,
            mean_m_s: self.wind_mean,
        };
        transition(&self.model, &self.drive, wind, z, inp, &a, out, jac);
    }

    /// Measurement prediction `h(z)` (scaled tower outputs, then ω) into `out` and its
    /// Jacobian `H` into `jac`.
    pub fn measurement(
        &self,
        z: &DVector<f64>,
        inp: &FusedInputs,
        out: &mut DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) {
        let a = self.loads(z, inp);
        measurement(&self.model, z, &a, out, jac);
    }

    /// Start from the measured rotor speed, the initial wind and the tower at rest under
    /// the thrust they make.
    fn start(&mut self, inp: &FusedInputs) {
        let n = self.model.order();
        self.z.fill(0.0);
        self.z[n + 1] = inp.rotor_speed_rad_s;
        // The wind at which the aerodynamic torque balances the measured generator torque,
        // searched upwards from low wind so that it lands on the operating branch (torque
        // rising with wind); the initial wind if there is none.
        let shaft =
            self.drive.gearbox_ratio * inp.generator_torque_n_m / self.drive.gearbox_efficiency;
        let v_max = self.max_wind(inp.rotor_speed_rad_s);
        let mut v0 = self.settings.initial_wind_m_s.min(v_max);
        if shaft.is_finite() && shaft > 0.0 {
            let mut v = 2.0;
            while v < v_max {
                let q = self
                    .aero
                    .loads(
                        v,
                        inp.rotor_speed_rad_s,
                        inp.blade_pitch_rad,
                        inp.air_density_kg_m3,
                    )
                    .torque_n_m;
                if q >= shaft {
                    v0 = v;
                    break;
                }
                v += 0.1;
            }
        }
        let v0 = v0.max(self.min_wind(inp.rotor_speed_rad_s));
        self.z[n] = v0;
        self.wind_mean = v0;
        let a = self.loads(&self.z, inp);
        let u = self.model.to_scaled_input(a.thrust_n);
        for i in 0..n {
            self.z[i] = self.x_static[i] * u;
        }
        self.p.fill(0.0);
        let s = &self.settings;
        self.p[(n, n)] = s.initial_wind_std_m_s.powi(2);
        self.p[(n + 1, n + 1)] = s.rotor_speed_noise_std_rad_s.powi(2);
        self.p[(n + 2, n + 2)] = (s.initial_thrust_bias_std_n / self.model.input_scale_n).powi(2);
        self.started = true;
    }

    /// Advance one sample with the tower signals `y` (physical units, one per model
    /// output) and the inputs. Allocates nothing.
    pub fn step(&mut self, y: &[f64], inp: &FusedInputs) -> FusedEstimate {
        let mut fresh = false;
        if !self.started {
            self.start(inp);
            fresh = true;
        }
        let (n, p) = (self.model.order(), self.model.outputs());
        let m = p + 1;
        for i in 0..p {
            self.y[i] = self
                .model
                .to_scaled_output(i, y.get(i).copied().unwrap_or(f64::NAN));
        }
        self.y[p] = inp.rotor_speed_rad_s;
        // Linearise at the prediction: ε = y − h(z), F, H.
        let a = self.loads(&self.z, inp);
        let (v_pred, w_pred) = (self.z[n].max(MIN_WIND_M_S), self.z[n + 1]);
        measurement(&self.model, &self.z, &a, &mut self.eps, &mut self.h);
        for i in 0..m {
            self.eps[i] = self.y[i] - self.eps[i];
        }
        let predicted0 = self.y[0] - self.eps[0];
        let wind = WindProcess {
            phi: self.phi,
            mean_m_s: self.wind_mean,
        };
        transition(
            &self.model,
            &self.drive,
            wind,
            &self.z,
            inp,
            &a,
            &mut self.zn,
            &mut self.f,
        );
        // ph = P H', S = H ph + R.
        mul(&mut self.ph, 1.0, &self.p, &self.h, true, 0.0);
        self.s.copy_from(&self.r);
        mul(&mut self.s, 1.0, &self.h, &self.ph, false, 1.0);
        // S⁻¹ by Cholesky, in S's own buffer.
        let s = std::mem::replace(&mut self.s, DMatrix::zeros(0, 0));
        let ok = match Cholesky::new(s) {
            Some(ch) => {
                self.s_inv.fill_with_identity();
                ch.solve_mut(&mut self.s_inv);
                self.s = ch.unpack();
                // Restore S itself (unpack gives its factor): S = H ph + R again.
                self.s.copy_from(&self.r);
                mul(&mut self.s, 1.0, &self.h, &self.ph, false, 1.0);
                true
            }
            None => {
                self.s = DMatrix::zeros(m, m);
                false
            }
        };
        if !ok {
            self.started = false;
            return FusedEstimate::default();
        }
        // L = ph S⁻¹ ; Kp = F L + Sxe S⁻¹.
        mul(&mut self.l, 1.0, &self.ph, &self.s_inv, false, 0.0);
        mul(&mut self.kp, 1.0, &self.f, &self.l, false, 0.0);
        mul(&mut self.kp, 1.0, &self.sxe, &self.s_inv, false, 1.0);
        // Filtered wind and its variance.
        let iv = n;
        let mut v_f = self.z[iv];
        let mut b_f = self.z[n + 2];
        let mut var_v = self.p[(iv, iv)];
        let mut var_b = self.p[(n + 2, n + 2)];
        for j in 0..m {
            v_f += self.l[(iv, j)] * self.eps[j];
            b_f += self.l[(n + 2, j)] * self.eps[j];
            var_v -= self.l[(iv, j)] * self.ph[(iv, j)];
            var_b -= self.l[(n + 2, j)] * self.ph[(n + 2, j)];
        }
        // Prediction: z ← f(z) + Kp ε.
        self.zn.gemv(1.0, &self.kp, &self.eps, 1.0);
        std::mem::swap(&mut self.z, &mut self.zn);
        // Keep the wind on the operating branch (λ ≥ MIN_TIP_SPEED_RATIO) and on the
        // surfaces (λ ≤ their highest λ).
        let w = inp.rotor_speed_rad_s;
        let (v_min, v_max) = (self.min_wind(w), self.max_wind(w));
        self.z[n] = self.z[n].clamp(v_min, v_max);
        let v_f = v_f.clamp(v_min, v_max);
        self.wind_mean += self.mean_weight * (v_f - self.wind_mean);
        // P ← F P F' + Q − Kp S Kp'.
        let (_, du_dv, du_dw) = scaled_input(&self.model, &self.z, &a);
        let t_omega = [self.f[(n + 1, n)], self.f[(n + 1, n + 1)]];
        propagate(
            &self.model,
            [du_dv, du_dw, 1.0],
            t_omega,
            self.phi,
            &self.p,
            &mut self.nn,
            &mut self.col,
        );
        self.p.copy_from(&self.q);
        self.p += &self.nn;
        mul(&mut self.nm, 1.0, &self.kp, &self.s, false, 0.0);
        mul(&mut self.p, -1.0, &self.nm, &self.kp, true, 1.0);
        // Keep P symmetric.
        for i in 0..self.p.nrows() {
            for j in 0..i {
                let v = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
                self.p[(i, j)] = v;
                self.p[(j, i)] = v;
            }
        }
        if !(self.z.iter().all(|v| v.is_finite()) && self.p.iter().all(|v| v.is_finite())) {
            self.started = false;
            return FusedEstimate::default();
        }
        // Loads at the filtered wind and the measured rotor speed, to first order about
        // the linearisation point (the filter's own model; one surface evaluation less).
        let dv = v_f - v_pred;
        let dw = inp.rotor_speed_rad_s - w_pred;
        let thrust = a.thrust_n + a.d_thrust_d_wind * dv + a.d_thrust_d_speed * dw;
        let torque = a.torque_n_m + a.d_torque_d_wind * dv + a.d_torque_d_speed * dw;
        let sc = self.model.input_scale_n;
        let thrust_var = (a.d_thrust_d_wind.powi(2) * var_v.max(0.0)) + var_b.max(0.0) * sc * sc;
        FusedEstimate {
            wind_speed_m_s: v_f,
            wind_speed_std_m_s: var_v.max(0.0).sqrt(),
            thrust_n: thrust + b_f * sc,
            thrust_std_n: thrust_var.sqrt(),
            aerodynamic_torque_n_m: torque,
            tip_speed_ratio: inp.rotor_speed_rad_s * self.aero.radius_m() / v_f,
            inside: a.inside && !fresh,
            innovation: self.eps[0] * self.model.output_scale[0],
            predicted_output: self.model.from_scaled_output(0, predicted0),
        }
    }

    /// The dynamic state: `[started, z, P (row-major), v̄]`.
    pub fn state(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(2 + self.z.len() * (1 + self.z.len()));
        v.push(if self.started { 1.0 } else { 0.0 });
        v.extend(self.z.iter());
        v.extend(self.p.transpose().iter());
        v.push(self.wind_mean);
        v
    }

    /// Restore [`FusedFilter::state`]; `false` if the length is wrong.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        let nz = self.z.len();
        if s.len() != 2 + nz + nz * nz {
            return false;
        }
        self.wind_mean = s[1 + nz + nz * nz];
        self.started = s[0] != 0.0;
        self.z.copy_from_slice(&s[1..1 + nz]);
        for i in 0..nz {
            for j in 0..nz {
                self.p[(i, j)] = s[1 + nz + i * nz + j];
            }
        }
        true
    }
}

/// `out ← F P F'` using F's structure `[A, B gᵀ; 0, T]` (T diagonal `[φ, 1, 1]` but for
/// the ω row `[tv, tw, 0]`): about 2 n² N products instead of 2 N³. `P` is symmetric, so with
/// `M = F P`, `F P F' = (F M')'= F M'`: M is formed column by column, transposed in place,
/// and each column replaced by F times it. `w` holds N scratch values.
fn propagate(
    mdl: &TowerModel,
    g: [f64; 3],
    t_omega: [f64; 2],
    phi: f64,
    p: &DMatrix<f64>,
    out: &mut DMatrix<f64>,
    w: &mut DVector<f64>,
) {
    let n = mdl.order();
    let nz = n + 3;
    let a = mdl.a.as_slice();
    let b = mdl.b.as_slice();
    // col ← F x for one column x.
    let apply = |x: &[f64], col: &mut [f64]| {
        let gp = g[0] * x[n] + g[1] * x[n + 1] + g[2] * x[n + 2];
        for (o, bi) in col[..n].iter_mut().zip(b) {
            *o = bi * gp;
        }
        for (k, &xk) in x[..n].iter().enumerate() {
            if xk == 0.0 {
                continue;
            }
            for (o, aik) in col[..n].iter_mut().zip(&a[k * n..(k + 1) * n]) {
                *o += aik * xk;
            }
        }
        col[n] = phi * x[n];
        col[n + 1] = t_omega[0] * x[n] + t_omega[1] * x[n + 1];
        col[n + 2] = x[n + 2];
    };
    {
        let ps = p.as_slice();
        let os = out.as_mut_slice();
        for j in 0..nz {
            apply(&ps[j * nz..(j + 1) * nz], &mut os[j * nz..(j + 1) * nz]);
        }
    }
    out.transpose_mut();
    let os = out.as_mut_slice();
    for j in 0..nz {
        let col = &mut os[j * nz..(j + 1) * nz];
        w.as_mut_slice().copy_from_slice(col);
        apply(w.as_slice(), col);
    }
}

/// `c ← α a op(b) + β c` for the filter's small column-major matrices (op: transpose
/// of b if `tb`), in axpy order so that the inner loop runs down contiguous columns and
/// no transpose is formed. Dimensions are the caller's to keep right.
fn mul(c: &mut DMatrix<f64>, alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, tb: bool, beta: f64) {
    let (rows, cols) = c.shape();
    let inner = a.ncols();
    let br = b.nrows();
    let (a, b) = (a.as_slice(), b.as_slice());
    let c = c.as_mut_slice();
    if beta == 0.0 {
        c.fill(0.0);
    } else if beta != 1.0 {
        c.iter_mut().for_each(|v| *v *= beta);
    }
    for j in 0..cols {
        let cj = &mut c[j * rows..(j + 1) * rows];
        for k in 0..inner {
            let bkj = alpha * if tb { b[j + k * br] } else { b[k + j * br] };
            if bkj == 0.0 {
                continue;
            }
            let ak = &a[k * rows..(k + 1) * rows];
            for (ci, ai) in cj.iter_mut().zip(ak) {
                *ci += ai * bkj;
            }
        }
    }
}

/// Scaled thrust on the tower, and its derivatives by v and ω [per m/s, per rad/s].
fn scaled_input(mdl: &TowerModel, z: &DVector<f64>, a: &AeroLoads) -> (f64, f64, f64) {
    let n = mdl.order();
    let sc = mdl.input_scale_n;
    (
        mdl.to_scaled_input(a.thrust_n) + z[n + 2],
        a.d_thrust_d_wind / sc,
        a.d_thrust_d_speed / sc,
    )
}

/// The wind's process: `v[k+1] = v̄ + φ (v − v̄)`.
#[derive(Debug, Clone, Copy)]
struct WindProcess {
    /// φ = exp(−Ts/τ_v) [1].
    phi: f64,
    /// v̄ [m/s].
    mean_m_s: f64,
}

/// `f(z)` and `F` for loads `a` evaluated at z.
// The model, its drivetrain and wind process, the point, and the two outputs.
#[allow(clippy::too_many_arguments)]
fn transition(
    mdl: &TowerModel,
    d: &Drivetrain,
    wind: WindProcess,
    z: &DVector<f64>,
    inp: &FusedInputs,
    a: &AeroLoads,
    out: &mut DVector<f64>,
    jac: &mut DMatrix<f64>,
) {
    let n = mdl.order();
    let dt = mdl.sample_time_s;
    let (u, du_dv, du_dw) = scaled_input(mdl, z, a);
    out.rows_mut(0, n).gemv(1.0, &mdl.a, &z.rows(0, n), 0.0);
    for i in 0..n {
        out[i] += mdl.b[(i, 0)] * u;
    }
    let k_j = dt / d.inertia_kg_m2;
    let shaft = d.gearbox_ratio * inp.generator_torque_n_m / d.gearbox_efficiency;
    out[n] = wind.mean_m_s + wind.phi * (z[n] - wind.mean_m_s);
    out[n + 1] = z[n + 1] + k_j * (a.torque_n_m - shaft);
    out[n + 2] = z[n + 2];
    jac.fill(0.0);
    jac.view_mut((0, 0), (n, n)).copy_from(&mdl.a);
    for i in 0..n {
        let bi = mdl.b[(i, 0)];
        jac[(i, n)] = bi * du_dv;
        jac[(i, n + 1)] = bi * du_dw;
        jac[(i, n + 2)] = bi;
    }
    jac[(n, n)] = wind.phi;
    jac[(n + 1, n)] = k_j * a.d_torque_d_wind;
    jac[(n + 1, n + 1)] = 1.0 + k_j * a.d_torque_d_speed;
    jac[(n + 2, n + 2)] = 1.0;
}

/// `h(z)` and `H` for loads `a` evaluated at z.
fn measurement(
    mdl: &TowerModel,
    z: &DVector<f64>,
    a: &AeroLoads,
    out: &mut DVector<f64>,
    jac: &mut DMatrix<f64>,
) {
    let (n, p) = (mdl.order(), mdl.outputs());
    let (u, du_dv, du_dw) = scaled_input(mdl, z, a);
    out.rows_mut(0, p).gemv(1.0, &mdl.c, &z.rows(0, n), 0.0);
    jac.fill(0.0);
    jac.view_mut((0, 0), (p, n)).copy_from(&mdl.c);
    for i in 0..p {
        let di = mdl.d[(i, 0)];
        out[i] += di * u;
        jac[(i, n)] = di * du_dv;
        jac[(i, n + 1)] = di * du_dw;
        jac[(i, n + 2)] = di;
    }
    out[p] = z[n + 1];
    jac[(p, n + 1)] = 1.0;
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
