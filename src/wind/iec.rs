//! IEC 61400-1 ed. 3 turbulence: normal turbulence model, Kaimal spectra and the
//! exponential coherence model (Annex C).
//!
//! Longitudinal turbulence scale parameter at hub height `z_hub`:
//!
//! ```text
//! Λ1 = 0.7 z_hub          for z_hub ≤ 60 m
//! Λ1 = 42 m               for z_hub > 60 m
//! ```
//!
//! Normal turbulence model (NTM) for turbulence class A, B, C (`I_ref` 0.16, 0.14, 0.12):
//! `σ1 = I_ref (0.75 V_hub + 5.6)`; then `σ2 = 0.8 σ1`, `σ3 = 0.5 σ1`.
//!
//! Kaimal one-sided spectra, `k = 1, 2, 3` for u, v, w, with integral scales
//! `L1 = 8.1 Λ1`, `L2 = 2.7 Λ1`, `L3 = 0.66 Λ1`:
//!
//! ```text
//! f S_k(f) / σ_k² = 4 f L_k / V_hub / (1 + 6 f L_k / V_hub)^(5/3)
//! ```
//!
//! whose integral has the closed form `∫_0^f S_k = σ_k² [1 − (1 + 6 f L_k / V_hub)^(−2/3)]`.
//!
//! Coherence of u between two points a distance `r` apart in the rotor plane,
//! with coherence scale `L_c = 8.1 Λ1`:
//!
//! ```text
//! Coh(r, f) = exp(−12 sqrt((f r / V_hub)² + (0.12 r / L_c)²)) = exp(−b(f) r),
//! b(f) = 12 sqrt((f / V_hub)² + (0.12 / L_c)²)
//! ```
//!
//! Coherence here is the IEC one: `|S_ij| / sqrt(S_ii S_jj)`, not squared.

use super::error::{positive, WindError};

/// IEC turbulence category (the letter of the turbine class).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum IecTurbulenceClass {
    /// Higher turbulence, `I_ref = 0.16`.
    A,
    /// Medium turbulence, `I_ref = 0.14`.
    B,
    /// Lower turbulence, `I_ref = 0.12`.
    C,
}

impl IecTurbulenceClass {
    /// Expected turbulence intensity at 15 m/s, `I_ref` [-].
    pub fn i_ref(self) -> f64 {
        match self {
            Self::A => 0.16,
            Self::B => 0.14,
            Self::C => 0.12,
        }
    }

    /// Normal turbulence model: longitudinal standard deviation
    /// `σ1 = I_ref (0.75 V_hub + 5.6)` [m/s], for mean hub speed `v_hub_m_s` [m/s].
    pub fn ntm_sigma1(self, v_hub_m_s: f64) -> f64 {
        self.i_ref() * (0.75 * v_hub_m_s + 5.6)
    }
}

/// Longitudinal turbulence scale parameter `Λ1 = 0.7 min(z_hub, 60 m)` [m].
pub fn scale_parameter_m(hub_height_m: f64) -> f64 {
    0.7 * hub_height_m.min(60.0)
}

/// Kaimal parameters of one velocity component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KaimalComponent {
    /// Standard deviation σ_k [m/s].
    pub sigma_m_s: f64,
    /// Integral scale L_k [m].
    pub length_scale_m: f64,
}

impl KaimalComponent {
    /// One-sided power spectral density at frequency `f_hz` [Hz] for mean hub speed
    /// `v_hub_m_s` [m/s]: `S(f) = σ² 4 L / V / (1 + 6 f L / V)^(5/3)` [(m/s)²/Hz].
    pub fn psd(&self, f_hz: f64, v_hub_m_s: f64) -> f64 {
        let l_v = self.length_scale_m / v_hub_m_s;
        self.sigma_m_s.powi(2) * 4.0 * l_v / (1.0 + 6.0 * f_hz * l_v).powf(5.0 / 3.0)
    }

    /// Variance between 0 and `f_hz` [Hz]: `σ² [1 − (1 + 6 f L / V)^(−2/3)]` [(m/s)²].
    pub fn cumulative_variance(&self, f_hz: f64, v_hub_m_s: f64) -> f64 {
        let l_v = self.length_scale_m / v_hub_m_s;
        self.sigma_m_s.powi(2) * (1.0 - (1.0 + 6.0 * f_hz * l_v).powf(-2.0 / 3.0))
    }
}

/// IEC Kaimal model for all three components at one mean hub speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KaimalModel {
    /// Mean wind speed at hub height [m/s].
    pub v_hub_m_s: f64,
    /// Components u, v, w.
    pub components: [KaimalComponent; 3],
    /// Coherence scale parameter `L_c = 8.1 Λ1` [m].
    pub coherence_scale_m: f64,
}

impl KaimalModel {
    /// The IEC model for hub height `hub_height_m` [m], mean hub speed `v_hub_m_s` [m/s] and
    /// longitudinal standard deviation `sigma1_m_s` [m/s].
    pub fn new(hub_height_m: f64, v_hub_m_s: f64, sigma1_m_s: f64) -> Result<Self, WindError> {
        let z = positive("hub_height_m", hub_height_m)?;
        let v = positive("mean_hub_speed_m_s", v_hub_m_s)?;
        if !(sigma1_m_s.is_finite() && sigma1_m_s >= 0.0) {
            return Err(WindError::InvalidParameter {
                name: "sigma1_m_s",
                value: sigma1_m_s,
                expected: "a finite value >= 0",
            });
        }
        let lambda1 = scale_parameter_m(z);
        let comp = |ratio: f64, scale: f64| KaimalComponent {
            sigma_m_s: ratio * sigma1_m_s,
            length_scale_m: scale * lambda1,
        };
        Ok(Self {
            v_hub_m_s: v,
            components: [comp(1.0, 8.1), comp(0.8, 2.7), comp(0.5, 0.66)],
            coherence_scale_m: 8.1 * lambda1,
        })
    }

    /// Coherence decay rate `b(f) = 12 sqrt((f / V_hub)² + (0.12 / L_c)²)` [1/m], so that
    /// `Coh(r, f) = exp(−b(f) r)`.
    pub fn coherence_decay_per_m(&self, f_hz: f64) -> f64 {
        12.0 * (f_hz / self.v_hub_m_s).hypot(0.12 / self.coherence_scale_m)
    }

    /// IEC coherence `Coh(r, f)` [-] of u between points `r_m` [m] apart at `f_hz` [Hz].
    pub fn coherence(&self, r_m: f64, f_hz: f64) -> f64 {
        (-self.coherence_decay_per_m(f_hz) * r_m).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ntm_sigma_matches_standard_values() {
        // IEC 61400-1 ed.3 Table 1 / eq. (11): class A at 15 m/s gives I = 0.16 (0.75 + 5.6/15) = 0.1797.
        let s = IecTurbulenceClass::A.ntm_sigma1(15.0);
        assert!((s / 15.0 - 0.16 * (0.75 + 5.6 / 15.0)).abs() < 1e-12);
        assert!((IecTurbulenceClass::B.ntm_sigma1(10.0) - 0.14 * 13.1).abs() < 1e-12);
        assert!((IecTurbulenceClass::C.ntm_sigma1(0.0) - 0.12 * 5.6).abs() < 1e-12);
    }

    #[test]
    fn scale_parameter_saturates_at_60_m() {
        assert!((scale_parameter_m(30.0) - 21.0).abs() < 1e-12);
        assert!((scale_parameter_m(84.288) - 42.0).abs() < 1e-12);
    }

    #[test]
    fn coherence_parameter_matches_turbsim_summary() {
        // TurbSim's 84m_12mps.sum lists the u coherence parameters (12.000, 0.353E-03) = (a, 0.12/L_c).
        let m = KaimalModel::new(84.288, 12.0, 2.0).unwrap();
        assert!((0.12 / m.coherence_scale_m - 0.353e-3).abs() < 5e-7);
        assert!((m.coherence(0.0, 1.0) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn kaimal_integrates_to_variance() {
        let m = KaimalModel::new(90.0, 11.0, 1.8).unwrap();
        for c in m.components {
            // Trapezoid on a log grid against the closed form.
            let (f0, f1) = (1e-6_f64, 1e3_f64);
            let n = 20000;
            let mut sum = 0.0;
            for i in 0..n {
                let a = f0 * (f1 / f0).powf(i as f64 / n as f64);
                let b = f0 * (f1 / f0).powf((i + 1) as f64 / n as f64);
                sum += 0.5 * (c.psd(a, 11.0) + c.psd(b, 11.0)) * (b - a);
            }
            let exact = c.cumulative_variance(f1, 11.0) - c.cumulative_variance(f0, 11.0);
            assert!((sum / exact - 1.0).abs() < 1e-4, "{sum} vs {exact}");
            assert!((c.cumulative_variance(1e12, 11.0) / c.sigma_m_s.powi(2) - 1.0).abs() < 1e-6);
        }
        assert!((m.components[1].sigma_m_s - 0.8 * 1.8).abs() < 1e-12);
        assert!((m.components[2].length_scale_m - 0.66 * 42.0).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = KaimalModel::new(90.0, -3.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("mean_hub_speed_m_s"), "{e}");
        let e = KaimalModel::new(90.0, 3.0, f64::NAN).unwrap_err();
        assert!(e.to_string().contains("sigma1_m_s"), "{e}");
    }
}
