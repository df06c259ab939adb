//! Power-law vertical wind shear of the mean profile:
//!
//! ```text
//! U(z) = U_hub (z / z_hub)^α      for z > 0,     U(z) = 0 for z ≤ 0
//! ```
//!
//! with exponent α (IEC normal wind profile: α = 0.2).

use super::error::{positive, WindError};

/// IEC normal wind profile exponent α [-].
pub const IEC_SHEAR_EXPONENT: f64 = 0.2;

/// A power-law shear profile about a reference (hub) height.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PowerLawShear {
    /// Reference height (hub height) [m].
    pub hub_height_m: f64,
    /// Shear exponent α [-].
    pub exponent: f64,
}

impl PowerLawShear {
    /// A profile with exponent `exponent` about `hub_height_m` [m]; the exponent must lie in
    /// [-1, 1] (measured values are about 0 to 0.5).
    pub fn new(hub_height_m: f64, exponent: f64) -> Result<Self, WindError> {
        positive("hub_height_m", hub_height_m)?;
        if !(exponent.is_finite() && (-1.0..=1.0).contains(&exponent)) {
            return Err(WindError::InvalidParameter {
                name: "shear_exponent",
                value: exponent,
                expected: "a value in [-1, 1]",
            });
        }
        Ok(Self {
            hub_height_m,
            exponent,
        })
    }

    /// Ratio `U(z) / U_hub` at height `z_m` [m] above ground [-]; 0 at or below the ground.
    pub fn factor(&self, z_m: f64) -> f64 {
        if z_m <= 0.0 {
            0.0
        } else if self.exponent == 0.0 {
            1.0
        } else {
            (z_m / self.hub_height_m).powf(self.exponent)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_known_values() {
        let p = PowerLawShear::new(80.0, 0.2).unwrap();
        assert!((p.factor(80.0) - 1.0).abs() < 1e-15);
        assert!((p.factor(160.0) - 2f64.powf(0.2)).abs() < 1e-15);
        assert_eq!(p.factor(-1.0), 0.0);
        assert!(PowerLawShear::new(80.0, 2.0).is_err());
        assert!(PowerLawShear::new(0.0, 0.2).is_err());
    }
}
