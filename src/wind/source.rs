//! The common interface the simulator samples wind through, and its implementation for a
//! full field.
//!
//! [`WindField`] is sampled bilinearly in (y, z) and linearly in t. Outside the grid or the
//! record the nearest edge value is held (check [`WindField::contains`] once at set-up).
//! With Taylor's frozen turbulence the field is convected downwind at the mean hub speed, so a
//! point at `x` (downwind positive) sees at time `t` what the rotor plane (x = 0) sees at
//! `t − x / V_hub`: an apex 3.29 m upwind of the tower at 12 m/s sees every gust 0.27 s before
//! the rotor plane does (it samples the plane's record at `t + 0.27 s`).

use super::WindField;

/// A wind input that can be sampled anywhere at any time.
pub trait WindSource {
    /// Velocity `[u, v, w]` [m/s] at time `t_s` [s], at lateral `y_m` [m] (0 at the hub, to the
    /// left looking downwind) and height `z_m` [m] above ground, in the rotor plane.
    fn velocity(&self, t_s: f64, y_m: f64, z_m: f64) -> [f64; 3];

    /// Velocity at a point `x_m` [m] downwind of the rotor plane. The default ignores x; a
    /// full field applies Taylor's frozen turbulence.
    fn velocity_at(&self, t_s: f64, x_m: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        let _ = x_m;
        self.velocity(t_s, y_m, z_m)
    }

    /// Hub-height longitudinal speed [m/s] at time `t_s` [s] (at y = 0).
    fn hub_speed(&self, t_s: f64) -> f64;
}

/// Index of the cell containing `x` in an increasing axis, and the weight of its upper node.
fn locate(axis: &[f64], x: f64) -> (usize, f64) {
    let n = axis.len();
    if n < 2 || !x.is_finite() || x <= axis[0] {
        return (0, 0.0);
    }
    if x >= axis[n - 1] {
        return (n - 2, 1.0);
    }
    let hi = axis.partition_point(|&a| a <= x).clamp(1, n - 1);
    let lo = hi - 1;
    let span = axis[hi] - axis[lo];
    let w = if span > 0.0 {
        (x - axis[lo]) / span
    } else {
        0.0
    };
    (lo, w)
}

impl WindField {
    /// Whether (y, z) [m] lies inside the grid (edges included).
    pub fn contains(&self, y_m: f64, z_m: f64) -> bool {
        let inside = |a: &[f64], x: f64| match (a.first(), a.last()) {
            (Some(&lo), Some(&hi)) => (lo..=hi).contains(&x),
            _ => false,
        };
        inside(&self.y_m, y_m) && inside(&self.z_m, z_m)
    }

    /// Trilinear stencil at (t, y, z): the 8 flat indices and their weights.
    fn stencil(&self, t_s: f64, y_m: f64, z_m: f64) -> Option<([usize; 8], [f64; 8])> {
        let (ny, nz, nt) = (self.y_m.len(), self.z_m.len(), self.nt());
        if nt == 0 || self.v.len() < self.u.len() || self.w.len() < self.u.len() {
            return None;
        }
        let (iy, wy) = locate(&self.y_m, y_m);
        let (iz, wz) = locate(&self.z_m, z_m);
        let tau = if self.dt_s > 0.0 {
            t_s / self.dt_s
        } else {
            0.0
        };
        let (it, wt) = if nt < 2 || !tau.is_finite() || tau <= 0.0 {
            (0, 0.0)
        } else if tau >= (nt - 1) as f64 {
            (nt - 2, 1.0)
        } else {
            (tau.floor() as usize, tau - tau.floor())
        };
        let (iy1, iz1, it1) = (
            (iy + 1).min(ny - 1),
            (iz + 1).min(nz - 1),
            (it + 1).min(nt - 1),
        );
        let mut idx = [0; 8];
        let mut w = [0.0; 8];
        let mut n = 0;
        for (t, a) in [(it, 1.0 - wt), (it1, wt)] {
            for (z, b) in [(iz, 1.0 - wz), (iz1, wz)] {
                for (y, c) in [(iy, 1.0 - wy), (iy1, wy)] {
                    idx[n] = self.index(t, z, y);
                    w[n] = a * b * c;
                    n += 1;
                }
            }
        }
        Some((idx, w))
    }
}

impl WindSource for WindField {
    fn velocity(&self, t_s: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        let Some((idx, w)) = self.stencil(t_s, y_m, z_m) else {
            return [0.0; 3];
        };
        let mut out = [0.0; 3];
        for (&i, &wi) in idx.iter().zip(&w) {
            out[0] += wi * f64::from(self.u[i]);
            out[1] += wi * f64::from(self.v[i]);
            out[2] += wi * f64::from(self.w[i]);
        }
        out
    }

    fn velocity_at(&self, t_s: f64, x_m: f64, y_m: f64, z_m: f64) -> [f64; 3] {
        let shift = if self.mean_hub_speed_m_s > 0.0 {
            x_m / self.mean_hub_speed_m_s
        } else {
            0.0
        };
        self.velocity(t_s - shift, y_m, z_m)
    }

    fn hub_speed(&self, t_s: f64) -> f64 {
        self.velocity(t_s, 0.0, self.hub_height_m)[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// u = 1 + 2 y + 3 z + 4 t, v = −u, w = 0 on a non-uniform grid: bilinear/linear is exact.
    fn linear_field() -> WindField {
        let y_m = vec![-10.0, -2.0, 5.0];
        let z_m = vec![50.0, 60.0, 80.0, 81.0];
        let dt_s = 0.5;
        let nt = 6;
        let mut u = Vec::new();
        for it in 0..nt {
            for &z in &z_m {
                for &y in &y_m {
                    u.push((1.0 + 2.0 * y + 3.0 * (z - 60.0) + 4.0 * it as f64 * dt_s) as f32);
                }
            }
        }
        let v = u.iter().map(|x| -x).collect();
        let w = vec![0.0; u.len()];
        WindField {
            dt_s,
            y_m,
            z_m,
            hub_height_m: 60.0,
            mean_hub_speed_m_s: 10.0,
            u,
            v,
            w,
        }
    }

    #[test]
    fn interpolation_is_exact_for_linear_fields() {
        let f = linear_field();
        for &(t, y, z) in &[(0.3, -3.3, 55.5), (2.2, 4.9, 80.5), (1.0, -10.0, 50.0)] {
            let expect = 1.0 + 2.0 * y + 3.0 * (z - 60.0) + 4.0 * t;
            let [u, v, w] = f.velocity(t, y, z);
            assert!((u - expect).abs() < 1e-3, "{u} vs {expect}");
            assert!((v + expect).abs() < 1e-3);
            assert_eq!(w, 0.0);
        }
        assert!((f.hub_speed(1.5) - (1.0 + 6.0)).abs() < 1e-4);
        assert!(f.validate().is_ok());
    }

    #[test]
    fn malformed_fields_are_refused() {
        let mut f = linear_field();
        f.w.pop();
        assert!(f.validate().unwrap_err().to_string().contains("`w`"));
        let mut f = linear_field();
        f.z_m[2] = 55.0;
        assert!(f.validate().unwrap_err().to_string().contains("index 2"));
        let mut f = linear_field();
        f.v[3] = f32::NAN;
        assert!(f.validate().is_err());
    }

    #[test]
    fn outside_values_are_held_and_taylor_shifts_time() {
        let f = linear_field();
        // Beyond the last sample (t = 2.5 s) and outside the grid: edge values.
        let edge = 1.0 + 2.0 * 5.0 + 3.0 * 21.0 + 4.0 * 2.5;
        assert!((f.velocity(99.0, 40.0, 300.0)[0] - edge).abs() < 1e-3);
        assert!(!f.contains(40.0, 60.0) && f.contains(0.0, 60.0));
        // 5 m upwind at 10 m/s: the gusts arrive 0.5 s before they reach the plane.
        let a = f.velocity_at(1.0, -5.0, 0.0, 60.0)[0];
        let b = f.velocity(1.5, 0.0, 60.0)[0];
        assert!((a - b).abs() < 1e-6);
    }
}
