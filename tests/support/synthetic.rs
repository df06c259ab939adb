//! Test support (not part of the product): synthetic test cases: a single-mode tower driven by a known thrust, and a
//! calibration for it with an exact (table) inverter.
//!
//! These are the project's own ground truth for testing the online estimator and the
//! FMU without any external data: the tower is a lightly damped second-order mode
//!
//! ```text
//! m q'' + 2 ζ ω_n m q' + m ω_n² q = T(t),      y = q + noise
//! ```
//!
//! discretised exactly (zero-order hold) at the sample time, and the thrust follows
//! from a known wind through an analytic thrust coefficient
//! `Ct(λ, β) = 0.9 (1 - e^{-0.35 λ}) e^{-β / 0.25}` whose `Ct/λ²` falls monotonically in λ.
#![allow(dead_code)]

use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::f64::consts::PI;
use towerwse::calibration::{
    AeroTable, Calibration, DrivetrainInfo, FusedCalibration, Limits, ThrustEstimatorSettings,
    ThrustMethod, TurbineInfo, SCHEMA_VERSION,
};
use towerwse::inverter::{Inverter, TableInverter};
use towerwse::model::TowerModel;

/// A single fore-aft tower mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticTower {
    /// Natural frequency [Hz].
    pub frequency_hz: f64,
    /// Damping ratio [1].
    pub damping_ratio: f64,
    /// Modal mass [kg].
    pub modal_mass_kg: f64,
    /// Sample time [s].
    pub sample_time_s: f64,
}

impl Default for SyntheticTower {
    /// 0.4 Hz, 2 % damping, 100 t modal mass, 80 Hz: close to the WindPACT 1.5 MW.
    fn default() -> Self {
        SyntheticTower {
            frequency_hz: 0.4,
            damping_ratio: 0.02,
            modal_mass_kg: 1.0e5,
            sample_time_s: 0.0125,
        }
    }
}

impl SyntheticTower {
    /// Exact zero-order-hold discretisation `(A, B)` in physical units (state `[q, q']`,
    /// input thrust [N]).
    pub fn discrete(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let wn = 2.0 * PI * self.frequency_hz;
        let mut aug = DMatrix::zeros(3, 3);
        aug[(0, 1)] = 1.0;
        aug[(1, 0)] = -wn * wn;
        aug[(1, 1)] = -2.0 * self.damping_ratio * wn;
        aug[(1, 2)] = 1.0 / self.modal_mass_kg;
        let e = (aug * self.sample_time_s).exp();
        (
            e.view((0, 0), (2, 2)).into_owned(),
            e.view((0, 2), (2, 1)).into_owned(),
        )
    }

    /// Static compliance `1 / (m ω_n²)` [m/N].
    pub fn compliance_m_per_n(&self) -> f64 {
        let wn = 2.0 * PI * self.frequency_hz;
        1.0 / (self.modal_mass_kg * wn * wn)
    }

    /// Deflection response [m] to a thrust series [N], starting at rest under the first
    /// thrust value, with white measurement noise of standard deviation `noise_m` [m].
    pub fn simulate(&self, thrust_n: &[f64], noise_m: f64, seed: u64) -> Vec<f64> {
        let (a, b) = self.discrete();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut q = thrust_n.first().copied().unwrap_or(0.0) * self.compliance_m_per_n();
        let mut v = 0.0;
        thrust_n
            .iter()
            .map(|&t| {
                let y = q + noise_m * rng.sample::<f64, _>(StandardNormal);
                let qn = a[(0, 0)] * q + a[(0, 1)] * v + b[(0, 0)] * t;
                v = a[(1, 0)] * q + a[(1, 1)] * v + b[(1, 0)] * t;
                q = qn;
                y
            })
            .collect()
    }

    /// The tower model in innovation form, as identification would give it, for
    /// thrust fluctuations of per-sample standard deviation `thrust_step_std_n` [N]
    /// driving the tower and deflection noise `noise_m` [m]. Scaled by the mean
    /// thrust `mean_thrust_n` [N] and `thrust_scale_n` [N].
    pub fn tower_model(
        &self,
        mean_thrust_n: f64,
        thrust_scale_n: f64,
        thrust_step_std_n: f64,
        noise_m: f64,
    ) -> TowerModel {
        let (a, b_phys) = self.discrete();
        let y_scale = 0.05;
        let y_offset = mean_thrust_n * self.compliance_m_per_n();
        // Scaled: u_s = (T - mean)/scale, y_s = (y - offset)/y_scale, states scaled by y_scale.
        let b = &b_phys * (thrust_scale_n / y_scale);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let d = DMatrix::zeros(1, 1);
        let q_u = (thrust_step_std_n / thrust_scale_n).powi(2);
        let q = &b * b.transpose() * q_u;
        let r = DMatrix::from_element(1, 1, (noise_m / y_scale).powi(2));
        let s = DMatrix::zeros(2, 1);
        let (_, g) = towerwse::linalg::steady_state_kalman(&a, &c, &q, &r, &s)
            .expect("a stable, observable mode has a Riccati solution");
        let (k, re) = (g.predictor, g.innovation_covariance);
        TowerModel {
            sample_time_s: self.sample_time_s,
            a,
            b,
            c,
            d,
            k,
            innovation_covariance: re,
            input_scale_n: thrust_scale_n,
            input_offset_n: mean_thrust_n,
            output_scale: vec![y_scale],
            output_offset: vec![y_offset],
            output_channels: vec!["TTDspFA".into()],
        }
    }
}

/// The analytic thrust coefficient of the synthetic rotor [1].
pub fn synthetic_ct(tsr: f64, pitch_rad: f64) -> f64 {
    0.9 * (1.0 - (-0.35 * tsr).exp()) * (-pitch_rad / 0.25).exp()
}

/// A fine table of [`synthetic_ct`] as an exact inverter (λ 1..16, β 0..0.5 rad).
pub fn synthetic_inverter() -> TableInverter {
    let tsr: Vec<f64> = (0..=600).map(|i| 1.0 + 0.025 * i as f64).collect();
    let pitch: Vec<f64> = (0..=50).map(|i| 0.01 * i as f64).collect();
    let ct = pitch
        .iter()
        .map(|&b| tsr.iter().map(|&l| synthetic_ct(l, b)).collect())
        .collect();
    TableInverter::new(tsr, pitch, ct).expect("the synthetic table is well formed")
}

/// Rotor radius of the synthetic turbine [m] (the WindPACT 1.5 MW's).
pub const SYNTHETIC_ROTOR_RADIUS_M: f64 = 35.0;

/// A complete calibration for [`SyntheticTower::default`] and the synthetic rotor.
pub fn calibration(method: ThrustMethod) -> Calibration {
    let tower = SyntheticTower::default();
    let mean_thrust = 2.0e5;
    let model = tower.tower_model(mean_thrust, 1.0e5, 2.0e3, 0.003);
    let mut cal = Calibration {
        schema_version: SCHEMA_VERSION,
        turbine: TurbineInfo {
            name: "synthetic".into(),
            rotor_radius_m: SYNTHETIC_ROTOR_RADIUS_M,
        },
        tower_model: model,
        thrust_estimator: ThrustEstimatorSettings {
            method,
            forgetting_factor: 0.97,
            thrust_process_noise_n2_per_s: 1.0e9,
            deflection_noise_std_m: 0.0,
            initial_thrust_n: mean_thrust,
            initial_thrust_std_n: 1.0e5,
        },
        inverter: Inverter::Table(synthetic_inverter()),
        limits: Limits {
            min_rotor_speed_rad_s: 0.5,
        },
        fused: None,
        provenance: serde_json::json!({
            "tool": concat!("towerwse ", env!("CARGO_PKG_VERSION")),
            "made_by": "tests/support/synthetic.rs",
            "tower": "single mode, 0.4 Hz, 2 % damping, 100 t modal mass, Ts 0.0125 s",
            "rotor": "Ct = 0.9 (1 - exp(-0.35 λ)) exp(-β/0.25), R = 35 m, exact table inverter",
        }),
    };
    cal.validate().expect("the synthetic calibration is valid");
    cal
}

/// The analytic power coefficient of the synthetic rotor: peak 0.48 at λ = 7.5 [1].
pub fn synthetic_cp(tsr: f64, pitch_rad: f64) -> f64 {
    0.48 * (-((tsr - 7.5) / 4.0).powi(2)).exp() * (-pitch_rad / 0.3).exp()
}

/// [`calibration`] with the fused estimator: a fused section from the analytic Ct and Cp
/// on λ 1..16, β 0..0.5 rad, and a 3.2e6 kg·m² drivetrain with gearbox ratio 88.
pub fn fused_calibration() -> Calibration {
    let mut cal = calibration(ThrustMethod::Akf);
    let tsr: Vec<f64> = (0..=60).map(|i| 1.0 + 0.25 * i as f64).collect();
    let pitch: Vec<f64> = (0..=25).map(|i| 0.02 * i as f64).collect();
    let (mut ct, mut cq) = (Vec::new(), Vec::new());
    for &b in &pitch {
        for &l in &tsr {
            ct.push(synthetic_ct(l, b));
            cq.push(synthetic_cp(l, b) / l);
        }
    }
    cal.fused = Some(FusedCalibration {
        rotor_table: AeroTable {
            tsr,
            pitch_rad: pitch,
            ct,
            cq,
        },
        drivetrain: DrivetrainInfo {
            inertia_kg_m2: 3.2e6,
            gearbox_ratio: 88.0,
            gearbox_efficiency: 1.0,
        },
        wind_process_noise_m2_per_s3: 0.5,
        thrust_bias_process_noise_n2_per_s: 1e5,
        rotor_speed_process_noise_rad2_per_s3: 1e-6,
        rotor_speed_noise_std_rad_s: 0.01,
        initial_wind_m_s: 11.0,
        initial_wind_std_m_s: 3.0,
        initial_thrust_bias_std_n: 1e5,
        wind_time_constant_s: None,
        thrust_output: towerwse::calibration::ThrustOutput::Filter,
        wind_notch: None,
    });
    cal.thrust_estimator.method = ThrustMethod::Fused;
    cal.validate()
        .expect("the synthetic fused calibration is valid");
    cal
}

/// A synthetic operating record: wind, rotor speed, pitch, thrust and deflection.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticCase {
    /// Sample time [s].
    pub dt_s: f64,
    /// Rotor-effective wind [m/s].
    pub wind_m_s: Vec<f64>,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: Vec<f64>,
    /// Pitch [rad].
    pub pitch_rad: Vec<f64>,
    /// Thrust: aerodynamic from the wind plus a 3P ripple [N].
    pub thrust_n: Vec<f64>,
    /// Measured tower-top deflection with noise [m].
    pub deflection_m: Vec<f64>,
}

/// A case on the synthetic tower: mean wind 11 m/s, slow turbulence (first-order
/// filtered noise, τ = 5 s, σ ≈ 0.8 m/s), a 1-cos gust of 3 m/s over 8 s at t = 40 s,
/// rotor speed 2 rad/s (λ ≈ 6.4), pitch 0.02 rad, a 3P thrust ripple of 2 % of the mean
/// thrust at 3 × 0.318 Hz, and deflection noise of 3 mm.
pub fn case(duration_s: f64, seed: u64) -> SyntheticCase {
    let tower = SyntheticTower::default();
    let dt = tower.sample_time_s;
    let n = (duration_s / dt).round() as usize;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tau = 5.0;
    let sigma = 0.8;
    let phi = (-dt / tau).exp();
    let mut turb = 0.0;
    let (rho, r) = (1.225, SYNTHETIC_ROTOR_RADIUS_M);
    let mut c = SyntheticCase {
        dt_s: dt,
        wind_m_s: Vec::with_capacity(n),
        rotor_speed_rad_s: Vec::with_capacity(n),
        pitch_rad: Vec::with_capacity(n),
        thrust_n: Vec::with_capacity(n),
        deflection_m: Vec::new(),
    };
    let omega = 2.0;
    let f3p = 3.0 * omega / (2.0 * PI);
    for k in 0..n {
        let t = k as f64 * dt;
        turb = phi * turb + sigma * (1.0 - phi * phi).sqrt() * rng.sample::<f64, _>(StandardNormal);
        let gust = if (40.0..48.0).contains(&t) {
            1.5 * (1.0 - (2.0 * PI * (t - 40.0) / 8.0).cos())
        } else {
            0.0
        };
        let v = 11.0 + turb + gust;
        let pitch = 0.02;
        let ct = synthetic_ct(omega * r / v, pitch);
        let thrust = 0.5 * rho * PI * r * r * ct * v * v;
        c.wind_m_s.push(v);
        c.rotor_speed_rad_s.push(omega);
        c.pitch_rad.push(pitch);
        c.thrust_n
            .push(thrust * (1.0 + 0.02 * (2.0 * PI * f3p * t).sin()));
    }
    c.deflection_m = tower.simulate(&c.thrust_n, 0.003, seed.wrapping_add(1));
    c
}
