//! A full-field wind: velocity on a rectangular grid in the rotor plane, over time.

/// Turbulent (or uniform) wind on a y–z grid in the rotor plane, sampled in time.
///
/// Coordinates follow TurbSim and OpenFAST: x downwind, y to the left looking
/// downwind, z up from the ground. Velocities are stored `[it][iz][iy]`, flattened.
#[derive(Debug, Clone, PartialEq)]
pub struct WindField {
    /// Time step between samples [s].
    pub dt_s: f64,
    /// Lateral grid coordinates, increasing [m] (0 at the hub).
    pub y_m: Vec<f64>,
    /// Vertical grid coordinates above ground, increasing [m].
    pub z_m: Vec<f64>,
    /// Hub height above ground [m].
    pub hub_height_m: f64,
    /// Mean wind speed at hub height [m/s].
    pub mean_hub_speed_m_s: f64,
    /// Longitudinal velocity u, `[it * nz * ny + iz * ny + iy]` [m/s].
    pub u: Vec<f32>,
    /// Lateral velocity v, same layout [m/s].
    pub v: Vec<f32>,
    /// Vertical velocity w, same layout [m/s].
    pub w: Vec<f32>,
}

impl WindField {
    /// Number of time samples.
    pub fn nt(&self) -> usize {
        let per = self.y_m.len() * self.z_m.len();
        self.u.len().checked_div(per).unwrap_or(0)
    }

    /// Flat index of grid point (iy, iz) at time sample it.
    pub fn index(&self, it: usize, iz: usize, iy: usize) -> usize {
        (it * self.z_m.len() + iz) * self.y_m.len() + iy
    }

    /// Duration covered by the samples [s].
    pub fn duration_s(&self) -> f64 {
        self.nt().saturating_sub(1) as f64 * self.dt_s
    }
}

impl WindField {
    /// Checks the field is well formed: positive time step, non-empty increasing axes, u, v, w
    /// of the same length, a whole number of samples, finite values. Call it once on a field
    /// from a file before sampling it through [`super::WindSource`].
    pub fn validate(&self) -> Result<(), super::WindError> {
        use super::WindError;
        super::error::positive("dt_s", self.dt_s)?;
        super::error::positive("hub_height_m", self.hub_height_m)?;
        for (name, axis) in [("y_m", &self.y_m), ("z_m", &self.z_m)] {
            if axis.is_empty() {
                return Err(WindError::InvalidCount {
                    name,
                    value: 0,
                    expected: "at least 1 grid coordinate",
                });
            }
            if let Some(i) = (1..axis.len())
                .find(|&i| axis[i].partial_cmp(&axis[i - 1]) != Some(std::cmp::Ordering::Greater))
            {
                return Err(WindError::InvalidSeries {
                    name,
                    index: i,
                    message: "grid coordinates must increase".into(),
                });
            }
        }
        let per = self.y_m.len() * self.z_m.len();
        if self.u.is_empty() || !self.u.len().is_multiple_of(per) {
            return Err(WindError::InvalidCount {
                name: "u",
                value: self.u.len(),
                expected: "a positive multiple of ny * nz values",
            });
        }
        for (name, c) in [("u", &self.u), ("v", &self.v), ("w", &self.w)] {
            if c.len() != self.u.len() {
                return Err(WindError::InvalidCount {
                    name,
                    value: c.len(),
                    expected: "as many values as u",
                });
            }
            if let Some(i) = c.iter().position(|x| !x.is_finite()) {
                return Err(WindError::InvalidSeries {
                    name,
                    index: i,
                    message: "non-finite velocity".into(),
                });
            }
        }
        Ok(())
    }
}
