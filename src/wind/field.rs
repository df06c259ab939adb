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
