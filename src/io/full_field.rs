//! A full-field wind file as read: the [`WindField`] plus what InflowWind needs to
//! place it in time.
//!
//! Taylor's frozen-turbulence hypothesis, as InflowWind applies it: the grid is
//! advected downwind at the mean hub speed `U`; a point at downwind position `x`
//! sees, at time `t`, grid slice `k = (t + (X₀ − x)/U) / Δt`. For a non-periodic file
//! the grid starts half its width ahead of the turbine, `X₀ = YHWid = (n_y − 1)·Δy/2`;
//! for a periodic one `X₀ = 0`. So slice `k` reaches `x = 0` (the tower axis) at
//! `t_k = k·Δt − X₀/U`, which is [`FullField::time_at_tower_s`].
//!
//! [`FullField`] is itself a [`WindSource`] in simulation time: a point at `x` sees at time
//! `t` the field's slice time `t − t₀ − x/U` (`t₀ = −X₀/U`), exactly the slice InflowWind
//! gives it (`TimeShifted = t + (InitXPosition − x)/U`). A periodic field wraps that time
//! modulo its length `n_t Δt`; the last interval (from slice `n_t − 1` back to slice 0)
//! holds slice `n_t − 1` instead of interpolating towards slice 0.

use std::path::Path;

use super::{bladed, turbsim, IoError};
use crate::wind::source::WindSource;
use crate::wind::WindField;

/// A full-field wind file: grid velocities and their placement in time.
#[derive(Debug, Clone, PartialEq)]
pub struct FullField {
    /// The velocity grid.
    pub field: WindField,
    /// Time at which slice 0 reaches `x = 0`: `−X₀/U` [s].
    pub t0_s: f64,
    /// True for a periodic file (TurbSim `.bts` FileID 8, or `PERIODIC` in a `.sum`).
    pub periodic: bool,
    /// Turbulence intensities of u, v, w used to scale the file, if it has them [%].
    pub turbulence_intensity_pct: Option<[f64; 3]>,
    /// Description string or source of the file.
    pub description: String,
}

impl FullField {
    /// Reads a full-field wind file by extension: TurbSim `.bts`, or Bladed-style `.wnd`
    /// with the TurbSim `.sum` of the same root name.
    pub fn read(path: impl AsRef<Path>) -> Result<FullField, IoError> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("bts") => turbsim::read_bts(path),
            Some("wnd") => bladed::read_wnd(path),
            _ => Err(IoError::UnknownFormat {
                path: path.to_path_buf(),
                expected: ".bts or .wnd (with its .sum)",
            }),
        }
    }

    /// Time at which slice `it` reaches the tower axis `x = 0` [s].
    pub fn time_at_tower_s(&self, it: usize) -> f64 {
        self.t0_s + it as f64 * self.field.dt_s
    }

    /// Indices `(iy, iz)` of the grid point nearest the hub (`y = 0`, `z` = hub height),
    /// or `None` for an empty grid.
    pub fn hub_indices(&self) -> Option<(usize, usize)> {
        let nearest = |v: &[f64], x: f64| {
            (0..v.len()).min_by(|&a, &b| (v[a] - x).abs().total_cmp(&(v[b] - x).abs()))
        };
        Some((
            nearest(&self.field.y_m, 0.0)?,
            nearest(&self.field.z_m, self.field.hub_height_m)?,
        ))
    }

    /// The u series at grid point `(iy, iz)`, one value per slice [m/s].
    pub fn u_series(&self, iy: usize, iz: usize) -> Vec<f64> {
        let f = &self.field;
        (0..f.nt())
            .map(|it| f.u[f.index(it, iz, iy)] as f64)
            .collect()
    }
}

impl FullField {
    /// Slice time [s] of the field (the `t` of [`WindField`]'s sampling) seen at simulation time
    /// `t_s` [s] by a point `x_m` [m] downwind of the tower axis.
    pub fn field_time_s(&self, t_s: f64, x_m: f64) -> f64 {
        let u = self.field.mean_hub_speed_m_s;
        let shift = if u > 0.0 { x_m / u } else { 0.0 };
        let tau = t_s - self.t0_s - shift;
        let period = self.field.nt() as f64 * self.field.dt_s;
        if self.periodic && period > 0.0 {
            tau.rem_euclid(period)
        } else {
            tau
        }
    }
}

impl WindSource for FullField {
    /// Velocity at simulation time `t_s` on the tower axis (`x = 0`).
    fn velocity(&self, t_s: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        self.field.velocity(self.field_time_s(t_s, 0.0), y_m, z_m)
    }

    /// Velocity at simulation time `t_s` at `x_m` downwind of the tower axis, as InflowWind
    /// samples it.
    fn velocity_at(&self, t_s: f64, x_m: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        self.field.velocity(self.field_time_s(t_s, x_m), y_m, z_m)
    }

    fn hub_speed(&self, t_s: f64) -> f64 {
        self.velocity(t_s, 0.0, self.field.hub_height_m)[0]
    }
}
