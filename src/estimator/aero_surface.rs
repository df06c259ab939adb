//! Smooth rotor aerodynamics for the fused filter: the thrust and torque coefficients
//! Ct(λ, β) and Cq(λ, β) of a BEM table as **bicubic spline** surfaces, with their
//! partial derivatives, and from them the rotor loads and their Jacobians.
//!
//! ```text
//! λ = ω R / v
//! T(v, ω, β) = ½ ρ π R² v² Ct(λ, β)      ∂T/∂v = ½ρπR² v (2 Ct − λ ∂Ct/∂λ)    ∂T/∂ω = ½ρπR³ v ∂Ct/∂λ
//! Q(v, ω, β) = ½ ρ π R³ v² Cq(λ, β)      ∂Q/∂v = ½ρπR³ v (2 Cq − λ ∂Cq/∂λ)    ∂Q/∂ω = ½ρπR⁴ v ∂Cq/∂λ
//! ```
//!
//! # Why a bicubic spline (and not a fitted network)
//!
//! The surface is the tensor-product *natural cubic spline* through the table's nodes,
//! stored as node values and the spline's node derivatives `f, ∂f/∂λ, ∂f/∂β, ∂²f/∂λ∂β`
//! and evaluated as a bicubic Hermite patch per cell. It is
//! - **exact at the BEM nodes**: no training error, no seed, nothing to tune; the table
//!   the calibration computed is the table the filter uses;
//! - **C² with continuous first derivatives**, so the EKF's Jacobians never jump
//!   between cells (a bilinear table's derivative does, and makes the filter's gain
//!   chatter as λ crosses a grid line);
//! - **local**: a corner of the table the turbine never visits (deep stall, feathered at
//!   low λ) cannot distort the operating region, as a globally fitted network can;
//! - **cheap and deterministic**: the cell from the point's place on the grid (checked
//!   against its knots, so exact on uneven grids too) and one 4×4 patch, about a hundred
//!   flops for Ct and Cq together (they share the grid, the cell and the Hermite basis),
//!   no allocation.
//!
//! A network would be smaller in memory (the table is a few thousand nodes, some tens of
//! kilobytes), but it would add a fitting error exactly where the mean wind comes from.
//!
//! Outside the table the coordinates are clamped onto its edge (the value is the edge's,
//! the derivative along the clamped axis is zero) and the result says `inside = false`.

use std::f64::consts::PI;

/// Why a surface could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// A grid or a value array is wrong.
    #[error("aerodynamic surface `{field}`: {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
}

/// Tensor-product natural cubic splines f_s(x, y), s < K, through values on one
/// rectangular grid, evaluated together: one cell search and one Hermite basis serve all
/// K surfaces (the rotor's Ct and Cq share their grid).
#[derive(Debug, Clone, PartialEq)]
pub struct BicubicSurfaces<const K: usize> {
    x: Axis,
    y: Axis,
    /// Per node (index `iy * nx + ix`): f, ∂f/∂x, ∂f/∂y and ∂²f/∂x∂y, each for the K
    /// surfaces side by side.
    nodes: Vec<[[f64; K]; 4]>,
}

/// One bicubic spline surface f(x, y).
pub type BicubicSurface = BicubicSurfaces<1>;

/// A grid axis: strictly increasing knots, and what finds a cell without a search.
#[derive(Debug, Clone, PartialEq)]
struct Axis {
    knots: Vec<f64>,
    /// Each cell's width and its inverse.
    cells: Vec<[f64; 2]>,
    /// (n − 1) / (last − first): the cell index per unit of the axis if it were uniform.
    cells_per_unit: f64,
}

impl Axis {
    fn new(knots: &[f64]) -> Axis {
        let n = knots.len();
        Axis {
            knots: knots.to_vec(),
            cells: knots
                .windows(2)
                .map(|w| [w[1] - w[0], 1.0 / (w[1] - w[0])])
                .collect(),
            cells_per_unit: (n - 1) as f64 / (knots[n - 1] - knots[0]),
        }
    }

    /// The cell `i` holding `x` (`knots[i] ≤ x < knots[i + 1]`), the local coordinate
    /// t ∈ [0, 1], the cell's width and its inverse; false if `x` was clamped onto an end. The cell
    /// is guessed from x's place on a uniform grid and stepped to (exact on uniform
    /// grids, a few steps on uneven ones): the same cell a bisection finds.
    #[inline]
    fn locate(&self, x: f64) -> (usize, f64, [f64; 2], bool) {
        let a = &self.knots;
        let n = a.len();
        if x.is_nan() || x <= a[0] {
            return (0, 0.0, self.cells[0], x == a[0]);
        }
        if x >= a[n - 1] {
            return (n - 2, 1.0, self.cells[n - 2], x == a[n - 1]);
        }
        // a[0] < x < a[n − 1]: both loops stop inside the axis.
        let mut i = (((x - a[0]) * self.cells_per_unit) as usize).min(n - 2);
        while a[i] > x {
            i -= 1;
        }
        while a[i + 1] <= x {
            i += 1;
        }
        let w = self.cells[i];
        (i, (x - a[i]) * w[1], w, true)
    }
}

/// A surface's value and gradient at a point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SurfacePoint {
    /// f(x, y).
    pub value: f64,
    /// ∂f/∂x.
    pub d_dx: f64,
    /// ∂f/∂y.
    pub d_dy: f64,
    /// False if (x, y) was clamped onto the grid's edge.
    pub inside: bool,
}

/// Node slopes of the natural cubic spline through `(x[i], f[i])`, written to `out`.
/// `x` is increasing with at least two knots. `work` holds 2 n scratch values.
fn spline_slopes(x: &[f64], f: &[f64], out: &mut [f64], work: &mut Vec<f64>) {
    let n = x.len();
    if n == 2 {
        let s = (f[1] - f[0]) / (x[1] - x[0]);
        out[0] = s;
        out[1] = s;
        return;
    }
    // Second derivatives m (m[0] = m[n-1] = 0) by the tridiagonal (Thomas) algorithm.
    work.clear();
    work.resize(2 * n, 0.0);
    let (m, c) = work.split_at_mut(n);
    let h = |i: usize| x[i + 1] - x[i];
    let d = |i: usize| (f[i + 1] - f[i]) / h(i);
    // Forward sweep over the interior rows i = 1..n-2:
    // h(i-1) m(i-1) + 2 (h(i-1) + h(i)) m(i) + h(i) m(i+1) = 6 (d(i) - d(i-1)).
    let mut prev_c = 0.0;
    let mut prev_r = 0.0;
    for i in 1..n - 1 {
        let a = if i == 1 { 0.0 } else { h(i - 1) };
        let b = 2.0 * (h(i - 1) + h(i));
        let cc = if i == n - 2 { 0.0 } else { h(i) };
        let r = 6.0 * (d(i) - d(i - 1));
        let den = b - a * prev_c;
        c[i] = cc / den;
        m[i] = (r - a * prev_r) / den;
        prev_c = c[i];
        prev_r = m[i];
    }
    for i in (1..n - 2).rev() {
        m[i] -= c[i] * m[i + 1];
    }
    m[0] = 0.0;
    m[n - 1] = 0.0;
    for i in 0..n - 1 {
        out[i] = d(i) - h(i) * (2.0 * m[i] + m[i + 1]) / 6.0;
    }
    out[n - 1] = d(n - 2) + h(n - 2) * (m[n - 2] + 2.0 * m[n - 1]) / 6.0;
}

/// Cubic Hermite basis at t: value weights `[h00, h10, h01, h11]` and their t-derivatives.
#[inline(always)]
fn hermite(t: f64) -> ([f64; 4], [f64; 4]) {
    let t2 = t * t;
    let t3 = t2 * t;
    (
        [
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + t,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        ],
        [
            6.0 * t2 - 6.0 * t,
            3.0 * t2 - 4.0 * t + 1.0,
            -6.0 * t2 + 6.0 * t,
            3.0 * t2 - 2.0 * t,
        ],
    )
}

/// The weights of a cell's two ends along one axis, for a node's value and its slope
/// along the axis: `(value weights, derivative weights)`, each `[end][value, slope]`.
/// With `h` the cell's width and t = (x − x_i)/h, the patch is
/// `Σ_end f h0(t) + (∂f/∂x) h h1(t)` and its x-derivative `Σ_end f h0'(t)/h + (∂f/∂x) h1'(t)`.
#[inline(always)]
fn end_weights(t: f64, [h, inv_h]: [f64; 2]) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let (b, db) = hermite(t);
    (
        [[b[0], h * b[1]], [b[2], h * b[3]]],
        [[db[0] * inv_h, db[1]], [db[2] * inv_h, db[3]]],
    )
}

impl<const K: usize> BicubicSurfaces<K> {
    /// The splines through `values[s][iy * x.len() + ix]` on the grid `x` × `y` (both
    /// strictly increasing, at least two points each, all values finite). `names[s]`
    /// names surface s in errors.
    pub fn new(
        x: &[f64],
        y: &[f64],
        values: [&[f64]; K],
        names: [&'static str; K],
    ) -> Result<Self, SurfaceError> {
        let axis_ok = |v: &[f64]| {
            v.len() >= 2 && v.iter().all(|a| a.is_finite()) && v.windows(2).all(|w| w[1] > w[0])
        };
        let name = names.first().copied().unwrap_or("surface");
        if !axis_ok(x) {
            return Err(SurfaceError::Invalid {
                field: name,
                reason: "the first axis needs at least two finite, strictly increasing values"
                    .into(),
            });
        }
        if !axis_ok(y) {
            return Err(SurfaceError::Invalid {
                field: name,
                reason: "the second axis needs at least two finite, strictly increasing values"
                    .into(),
            });
        }
        let (nx, ny) = (x.len(), y.len());
        let mut nodes = vec![[[0.0; K]; 4]; nx * ny];
        for (s, (values, name)) in values.into_iter().zip(names).enumerate() {
            if values.len() != nx * ny {
                return Err(SurfaceError::Invalid {
                    field: name,
                    reason: format!(
                        "has {} values, the grid {} × {} needs {}",
                        values.len(),
                        ny,
                        nx,
                        nx * ny
                    ),
                });
            }
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(SurfaceError::Invalid {
                    field: name,
                    reason: format!("value {i} is {}", values[i]),
                });
            }
            let mut fx = vec![0.0; nx * ny];
            let mut fy = vec![0.0; nx * ny];
            let mut fxy = vec![0.0; nx * ny];
            let mut work = Vec::new();
            let mut col = vec![0.0; ny];
            let mut col_out = vec![0.0; ny];
            for iy in 0..ny {
                let r = iy * nx..(iy + 1) * nx;
                spline_slopes(x, &values[r.clone()], &mut fx[r], &mut work);
            }
            for ix in 0..nx {
                for (src, dst) in [(values, &mut fy), (&fx[..], &mut fxy)] {
                    for iy in 0..ny {
                        col[iy] = src[iy * nx + ix];
                    }
                    spline_slopes(y, &col, &mut col_out, &mut work);
                    for iy in 0..ny {
                        dst[iy * nx + ix] = col_out[iy];
                    }
                }
            }
            for (k, node) in nodes.iter_mut().enumerate() {
                node[0][s] = values[k];
                node[1][s] = fx[k];
                node[2][s] = fy[k];
                node[3][s] = fxy[k];
            }
        }
        Ok(BicubicSurfaces {
            x: Axis::new(x),
            y: Axis::new(y),
            nodes,
        })
    }

    /// The K values and gradients at (x, y). Allocates nothing.
    ///
    /// Along x first, for each of the cell's two rows of nodes: the value of f and of
    /// ∂f/∂y along the row and their x-derivatives; then along y.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> [SurfacePoint; K] {
        let nx = self.x.knots.len();
        let (i, t, hx, in_x) = self.x.locate(x);
        let (j, u, hy, in_y) = self.y.locate(y);
        let (wx, dwx) = end_weights(t, hx);
        let (wy, dwy) = end_weights(u, hy);
        let (mut v, mut vx, mut vy) = ([0.0; K], [0.0; K], [0.0; K]);
        for b in 0..2 {
            let row = &self.nodes[(j + b) * nx + i..(j + b) * nx + i + 2];
            // f and ∂f/∂y along the row, and their x-derivatives.
            let (mut r0, mut r0x, mut r1, mut r1x) = ([0.0; K], [0.0; K], [0.0; K], [0.0; K]);
            for (node, (w, dw)) in row.iter().zip(wx.iter().zip(&dwx)) {
                let [f, fx, fy, fxy] = node;
                for s in 0..K {
                    r0[s] += f[s] * w[0] + fx[s] * w[1];
                    r0x[s] += f[s] * dw[0] + fx[s] * dw[1];
                    r1[s] += fy[s] * w[0] + fxy[s] * w[1];
                    r1x[s] += fy[s] * dw[0] + fxy[s] * dw[1];
                }
            }
            for s in 0..K {
                v[s] += r0[s] * wy[b][0] + r1[s] * wy[b][1];
                vx[s] += r0x[s] * wy[b][0] + r1x[s] * wy[b][1];
                vy[s] += r0[s] * dwy[b][0] + r1[s] * dwy[b][1];
            }
        }
        std::array::from_fn(|s| SurfacePoint {
            value: v[s],
            d_dx: if in_x { vx[s] } else { 0.0 },
            d_dy: if in_y { vy[s] } else { 0.0 },
            inside: in_x && in_y,
        })
    }

    /// The first axis.
    pub fn x(&self) -> &[f64] {
        &self.x.knots
    }

    /// The second axis.
    pub fn y(&self) -> &[f64] {
        &self.y.knots
    }
}

/// Rotor loads and their partial derivatives at one operating point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroLoads {
    /// Aerodynamic thrust T [N].
    pub thrust_n: f64,
    /// Aerodynamic torque Q [N·m].
    pub torque_n_m: f64,
    /// ∂T/∂v [N·s/m].
    pub d_thrust_d_wind: f64,
    /// ∂T/∂ω [N·s/rad].
    pub d_thrust_d_speed: f64,
    /// ∂Q/∂v [N·s].
    pub d_torque_d_wind: f64,
    /// ∂Q/∂ω [N·m·s/rad].
    pub d_torque_d_speed: f64,
    /// Tip-speed ratio λ = ωR/v [1].
    pub tip_speed_ratio: f64,
    /// False if (λ, β) lies outside the table (clamped onto its edge).
    pub inside: bool,
}

/// The rotor's Ct and Cq surfaces over (λ, β), normalised with the rotor radius R:
/// `T = ½ρπR²v²Ct`, `Q = ½ρπR³v²Cq`.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorAero {
    /// Ct and Cq, in that order.
    surfaces: BicubicSurfaces<2>,
    radius_m: f64,
}

/// Lowest wind speed the loads are evaluated at (keeps λ finite) [m/s].
pub const MIN_WIND_M_S: f64 = 0.5;

impl RotorAero {
    /// Surfaces through the tables `ct` and `cq` (`[i_pitch * tsr.len() + i_tsr]`, the
    /// layout of [`crate::aero::RotorTable`]) for a rotor of radius `radius_m` [m].
    pub fn new(
        tsr: &[f64],
        pitch_rad: &[f64],
        ct: &[f64],
        cq: &[f64],
        radius_m: f64,
    ) -> Result<Self, SurfaceError> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(SurfaceError::Invalid {
                field: "rotor_radius_m",
                reason: format!("is {radius_m}, must be finite and > 0 [m]"),
            });
        }
        Ok(RotorAero {
            surfaces: BicubicSurfaces::new(tsr, pitch_rad, [ct, cq], ["ct", "cq"])?,
            radius_m,
        })
    }

    /// Rotor radius R [m].
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// The Ct and Cq surfaces over (λ, β), in that order.
    pub fn surfaces(&self) -> &BicubicSurfaces<2> {
        &self.surfaces
    }

    /// Thrust, torque and their derivatives at wind `v` [m/s] (raised to
    /// [`MIN_WIND_M_S`]), rotor speed `omega` [rad/s], pitch `pitch_rad` [rad] and air
    /// density `rho` [kg/m³]. Allocates nothing.
    #[inline]
    pub fn loads(&self, v: f64, omega: f64, pitch_rad: f64, rho: f64) -> AeroLoads {
        let low = v < MIN_WIND_M_S;
        let v = v.max(MIN_WIND_M_S);
        let r = self.radius_m;
        let lambda = omega * r / v;
        let [ct, cq] = self.surfaces.eval(lambda, pitch_rad);
        let k_t = 0.5 * rho * PI * r * r;
        let k_q = k_t * r;
        // dλ/dv = −λ/v, dλ/dω = R/v; below MIN_WIND_M_S v is constant.
        let dv = if low { 0.0 } else { 1.0 };
        AeroLoads {
            thrust_n: k_t * v * v * ct.value,
            torque_n_m: k_q * v * v * cq.value,
            d_thrust_d_wind: dv * k_t * v * (2.0 * ct.value - lambda * ct.d_dx),
            d_thrust_d_speed: k_t * r * v * ct.d_dx,
            d_torque_d_wind: dv * k_q * v * (2.0 * cq.value - lambda * cq.d_dx),
            d_torque_d_speed: k_q * r * v * cq.d_dx,
            tip_speed_ratio: lambda,
            inside: ct.inside && !low,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    fn sample(x: &[f64], y: &[f64], f: impl Fn(f64, f64) -> f64) -> Vec<f64> {
        let mut v = Vec::new();
        for &yy in y {
            for &xx in x {
                v.push(f(xx, yy));
            }
        }
        v
    }

    #[test]
    fn reproduces_nodes_and_a_bilinear_function() {
        let x = [0.0, 0.5, 1.5, 3.0];
        let y = [-1.0, 0.0, 2.0];
        let f = |a: f64, b: f64| 1.0 + 2.0 * a - 0.5 * b + 0.3 * a * b;
        let s = BicubicSurface::new(&x, &y, [&sample(&x, &y, f)], ["t"]).unwrap();
        for &yy in &y {
            for &xx in &x {
                assert!((s.eval(xx, yy)[0].value - f(xx, yy)).abs() < 1e-12);
            }
        }
        // A bilinear function has zero second derivatives: the natural spline is exact.
        for (a, b) in [(0.2, -0.3), (2.2, 1.7), (1.0, 0.5)] {
            let p = s.eval(a, b)[0];
            assert!((p.value - f(a, b)).abs() < 1e-12, "{a} {b}");
            assert!((p.d_dx - (2.0 + 0.3 * b)).abs() < 1e-12);
            assert!((p.d_dy - (-0.5 + 0.3 * a)).abs() < 1e-12);
            assert!(p.inside);
        }
    }

    #[test]
    fn accurate_and_smooth_on_a_smooth_function() {
        let x = grid(0.0, 3.0, 31);
        let y = grid(0.0, 2.0, 21);
        let f = |a: f64, b: f64| (a).sin() * (0.7 * b).cos();
        let s = BicubicSurface::new(&x, &y, [&sample(&x, &y, f)], ["t"]).unwrap();
        // Interior accuracy (away from the natural end conditions).
        for (a, b) in [(1.03, 0.77), (1.71, 1.23), (2.05, 0.41)] {
            let p = s.eval(a, b)[0];
            assert!((p.value - f(a, b)).abs() < 1e-5, "value at {a} {b}");
            assert!((p.d_dx - a.cos() * (0.7 * b).cos()).abs() < 1e-3);
            assert!((p.d_dy + 0.7 * a.sin() * (0.7 * b).sin()).abs() < 1e-3);
        }
        // Derivatives against central differences, and continuity across a grid line.
        let h = 1e-6;
        for (a, b) in [(1.0, 0.55), (1.45, 1.0), (0.33, 1.37)] {
            let p = s.eval(a, b)[0];
            let fdx = (s.eval(a + h, b)[0].value - s.eval(a - h, b)[0].value) / (2.0 * h);
            let fdy = (s.eval(a, b + h)[0].value - s.eval(a, b - h)[0].value) / (2.0 * h);
            assert!((p.d_dx - fdx).abs() < 1e-6, "{} vs {fdx}", p.d_dx);
            assert!((p.d_dy - fdy).abs() < 1e-6, "{} vs {fdy}", p.d_dy);
            let l = s.eval(a - 1e-9, b)[0];
            let r = s.eval(a + 1e-9, b)[0];
            assert!((l.d_dx - r.d_dx).abs() < 1e-6);
        }
    }

    #[test]
    fn second_derivatives_are_continuous_across_cell_edges() {
        // C²: on rough data (no smooth function behind it) the curvature of the surface
        // along x, and the slope of ∂f/∂x along y, agree on both sides of each interior
        // grid line. A C¹ Hermite patch with other node slopes would jump there.
        let x = [0.0, 0.7, 1.5, 2.0, 3.1];
        let y = [0.0, 0.4, 1.3, 2.0];
        let rough = |a: f64, b: f64| ((7.3 * a + 3.1 * b).sin() * 2.0).round() + 0.3 * a * a;
        let s = BicubicSurface::new(&x, &y, [&sample(&x, &y, rough)], ["t"]).unwrap();
        let d = 1e-6;
        let gx = |a: f64, b: f64| s.eval(a, b)[0].d_dx;
        let gy = |a: f64, b: f64| s.eval(a, b)[0].d_dy;
        let mut largest_curvature: f64 = 0.0;
        for &xi in &x[1..x.len() - 1] {
            for b in [0.2, 0.9, 1.7] {
                let left = (gx(xi, b) - gx(xi - d, b)) / d;
                let right = (gx(xi + d, b) - gx(xi, b)) / d;
                assert!(
                    (left - right).abs() < 1e-3 * (1.0 + left.abs()),
                    "∂²f/∂x² at x = {xi}, y = {b}: {left} vs {right}"
                );
                largest_curvature = largest_curvature.max(left.abs());
            }
        }
        for &yj in &y[1..y.len() - 1] {
            for a in [0.3, 1.1, 2.5] {
                let below = (gy(a, yj) - gy(a, yj - d)) / d;
                let above = (gy(a, yj + d) - gy(a, yj)) / d;
                assert!(
                    (below - above).abs() < 1e-3 * (1.0 + below.abs()),
                    "∂²f/∂y² at x = {a}, y = {yj}: {below} vs {above}"
                );
                let mixed_below = (gx(a, yj) - gx(a, yj - d)) / d;
                let mixed_above = (gx(a, yj + d) - gx(a, yj)) / d;
                assert!((mixed_below - mixed_above).abs() < 1e-3 * (1.0 + mixed_below.abs()));
            }
        }
        // The data is rough enough that the curvature is far from zero.
        assert!(largest_curvature > 0.5, "{largest_curvature}");
    }

    #[test]
    fn clamps_outside_and_says_so() {
        let x = grid(0.0, 1.0, 5);
        let y = grid(0.0, 1.0, 4);
        let s = BicubicSurface::new(&x, &y, [&sample(&x, &y, |a, b| a + b)], ["t"]).unwrap();
        let p = s.eval(2.0, 0.5)[0];
        assert!(!p.inside);
        assert!((p.value - 1.5).abs() < 1e-12);
        assert_eq!(p.d_dx, 0.0);
        assert!(!s.eval(f64::NAN, 0.5)[0].inside);
    }

    #[test]
    fn refuses_bad_grids() {
        let e = BicubicSurface::new(&[0.0, 0.0], &[0.0, 1.0], [&[0.0; 4]], ["ct"]).unwrap_err();
        assert!(e.to_string().contains("ct"), "{e}");
        assert!(BicubicSurface::new(&[0.0, 1.0], &[0.0, 1.0], [&[0.0; 3]], ["ct"]).is_err());
        assert!(BicubicSurface::new(
            &[0.0, 1.0],
            &[0.0, 1.0],
            [&[0.0, 1.0, f64::NAN, 0.0]],
            ["ct"]
        )
        .is_err());
        assert!(RotorAero::new(&[0.0, 1.0], &[0.0, 1.0], &[0.0; 4], &[0.0; 4], -1.0).is_err());
    }

    /// Two surfaces evaluated together give the bits of each evaluated alone, and the
    /// cell found from the point's place on the grid is the bisection's, on an uneven
    /// grid too.
    #[test]
    fn surfaces_together_match_each_alone_and_cells_match_bisection() {
        let x = [0.0, 0.1, 0.5, 0.55, 1.7, 2.0, 3.5];
        let y = grid(-1.0, 1.0, 5);
        let f = sample(&x, &y, |a, b| (a * 1.3).sin() + a * b * b);
        let g = sample(&x, &y, |a, b| (b - a).cos());
        let both = BicubicSurfaces::new(&x, &y, [&f, &g], ["f", "g"]).unwrap();
        let sf = BicubicSurface::new(&x, &y, [&f], ["f"]).unwrap();
        let sg = BicubicSurface::new(&x, &y, [&g], ["g"]).unwrap();
        let axis = Axis::new(&x);
        for k in 0..=400 {
            let a = -0.2 + 4.0 * k as f64 / 400.0;
            let b = (a * 7.0).sin();
            let [pf, pg] = both.eval(a, b);
            assert_eq!(pf, sf.eval(a, b)[0], "f at {a} {b}");
            assert_eq!(pg, sg.eval(a, b)[0], "g at {a} {b}");
            if a > x[0] && a < x[6] {
                let cell = x.partition_point(|&k| k <= a) - 1;
                assert_eq!(axis.locate(a).0, cell, "cell of {a}");
            }
        }
        for &a in &x[1..6] {
            assert_eq!(axis.locate(a).0, x.partition_point(|&k| k <= a) - 1);
        }
    }

    #[test]
    fn load_jacobians_match_finite_differences() {
        let tsr = grid(2.0, 14.0, 49);
        let pitch = grid(0.0, 0.4, 21);
        // A Ct/Cq-like smooth surface.
        let ct = sample(&tsr, &pitch, |l, b| {
            0.9 * (1.0 - (-0.25 * l).exp()) * (1.0 - 1.5 * b) + 0.01 * l
        });
        let cq = sample(&tsr, &pitch, |l, b| {
            0.06 * (l / 7.0) * (-(l - 7.0) * (l - 7.0) / 30.0).exp() * (1.0 - 2.0 * b)
        });
        let aero = RotorAero::new(&tsr, &pitch, &ct, &cq, 40.0).unwrap();
        let (v, w, b, rho) = (11.3, 1.9, 0.07, 1.225);
        let l = aero.loads(v, w, b, rho);
        assert!(l.inside);
        let h_v = 1e-5 * v;
        let h_w = 1e-5 * w;
        let fd = |f: &dyn Fn(&AeroLoads) -> f64| {
            (
                (f(&aero.loads(v + h_v, w, b, rho)) - f(&aero.loads(v - h_v, w, b, rho)))
                    / (2.0 * h_v),
                (f(&aero.loads(v, w + h_w, b, rho)) - f(&aero.loads(v, w - h_w, b, rho)))
                    / (2.0 * h_w),
            )
        };
        let (tv, tw) = fd(&|a| a.thrust_n);
        let (qv, qw) = fd(&|a| a.torque_n_m);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        assert!(close(l.d_thrust_d_wind, tv), "{} {tv}", l.d_thrust_d_wind);
        assert!(close(l.d_thrust_d_speed, tw), "{} {tw}", l.d_thrust_d_speed);
        assert!(close(l.d_torque_d_wind, qv), "{} {qv}", l.d_torque_d_wind);
        assert!(close(l.d_torque_d_speed, qw), "{} {qw}", l.d_torque_d_speed);
    }
}
