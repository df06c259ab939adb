//! The exact reference inverter: interpolate a Ct(λ, β) table and solve
//! `Ct(λ, β)/λ² = ratio` for λ on the branch where the left side falls monotonically
//! with λ.
//!
//! Ct is interpolated linearly in λ and in β. On each pitch row the *branch* is the
//! run of grid points, starting at the row's largest `Ct/λ²`, over which `Ct/λ²`
//! strictly decreases; between rows the branch is the intersection of the two rows'.
//!
//! The solve ([`TableInverter::invert`]) blends the two pitch rows, bisects over the
//! branch's grid indices for the cell `[λ_a, λ_b]` where `f = Ct/λ² − ratio` changes sign,
//! and solves in that cell, where `Ct = c_a + B u` (`u = λ − λ_a`, `B` the cell slope),
//!
//! ```text
//! r u² + (2 r λ_a − B) u + (r λ_a² − c_a) = 0,     r = ratio,
//! ```
//!
//! which has exactly one root in `[0, λ_b − λ_a]` because its left side is `≤ 0` at `u = 0`
//! and `≥ 0` at the cell's end and is a parabola. That is the root the plain bisection in
//! λ ([`TableInverter::invert_bisection`]) converges to whenever `f` has one sign change on
//! the branch (always when `Ct/λ²` is monotonic inside the cells, as for smooth tables).

use super::error::{increasing, InverterError};
use serde::{Deserialize, Serialize};

#[cfg(feature = "offline")]
use crate::aero::RotorTable;

/// A thrust-coefficient table and its monotonic branches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableInverter {
    /// Tip-speed ratio grid, increasing, all > 0 [1].
    pub tsr: Vec<f64>,
    /// Pitch grid, increasing [rad].
    pub pitch_rad: Vec<f64>,
    /// Thrust coefficient, one row per pitch, one column per tip-speed ratio [1].
    pub ct: Vec<Vec<f64>>,
    /// Per pitch row: index range `[first, last]` of the monotonic branch in `tsr`.
    #[serde(skip)]
    branch: Vec<(usize, usize)>,
    /// `Ct/λ²` at every grid point, one row per pitch (derived; spares the solve's
    /// bisection a division per probe) [1].
    #[serde(skip)]
    ratio: Vec<Vec<f64>>,
}

impl TableInverter {
    /// Build from a grid; refuses bad shapes and non-finite values.
    pub fn new(
        tsr: Vec<f64>,
        pitch_rad: Vec<f64>,
        ct: Vec<Vec<f64>>,
    ) -> Result<Self, InverterError> {
        let mut t = TableInverter {
            tsr,
            pitch_rad,
            ct,
            branch: Vec::new(),
            ratio: Vec::new(),
        };
        t.prepare()?;
        Ok(t)
    }

    /// Validate the table and compute the branches (after deserialising).
    pub fn prepare(&mut self) -> Result<(), InverterError> {
        let (nl, np) = (self.tsr.len(), self.pitch_rad.len());
        if nl < 2 {
            return Err(InverterError::size(
                "table.tsr",
                nl,
                2,
                "at least 2 tip-speed ratios",
            ));
        }
        if np < 1 {
            return Err(InverterError::size(
                "table.pitch_rad",
                np,
                1,
                "at least 1 pitch",
            ));
        }
        if let Some(i) = self.tsr.iter().position(|&l| !(l.is_finite() && l > 0.0)) {
            let f = format!("table.tsr[{i}]");
            return Err(InverterError::value(
                f,
                self.tsr[i],
                "must be finite and > 0",
            ));
        }
        if let Some(i) = self.pitch_rad.iter().position(|v| !v.is_finite()) {
            let f = format!("table.pitch_rad[{i}]");
            return Err(InverterError::value(f, self.pitch_rad[i], "must be finite"));
        }
        increasing("table.tsr", &self.tsr)?;
        increasing("table.pitch_rad", &self.pitch_rad)?;
        if self.ct.len() != np {
            let why = "one row per entry of table.pitch_rad";
            return Err(InverterError::size("table.ct", self.ct.len(), np, why));
        }
        for (i, row) in self.ct.iter().enumerate() {
            if row.len() != nl {
                let why = "one value per entry of table.tsr";
                return Err(InverterError::size(
                    format!("table.ct[{i}]"),
                    row.len(),
                    nl,
                    why,
                ));
            }
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                let f = format!("table.ct[{i}][{j}]");
                return Err(InverterError::value(f, row[j], "must be finite"));
            }
        }
        self.ratio = self
            .ct
            .iter()
            .map(|row| {
                row.iter()
                    .zip(&self.tsr)
                    .map(|(c, l)| c / (l * l))
                    .collect()
            })
            .collect();
        self.branch = self
            .ratio
            .iter()
            .map(|x: &Vec<f64>| {
                let start = (0..nl).max_by(|&a, &b| x[a].total_cmp(&x[b])).unwrap_or(0);
                let mut end = start;
                while end + 1 < nl && x[end + 1] < x[end] {
                    end += 1;
                }
                (start, end)
            })
            .collect();
        if let Some(i) = self.branch.iter().position(|&(s, e)| e <= s) {
            return Err(InverterError::NoBranch {
                index: i,
                pitch_rad: self.pitch_rad[i],
            });
        }
        Ok(())
    }

    /// Build from a [`RotorTable`] (its Ct surface; Cp and Cq are not used).
    #[cfg(feature = "offline")]
    pub fn from_rotor_table(table: &RotorTable) -> Result<Self, InverterError> {
        let nl = table.tsr.len();
        if table.ct.len() != nl * table.pitch_rad.len() {
            let why = "rotor table: tsr x pitch_rad values";
            let expected = nl * table.pitch_rad.len();
            return Err(InverterError::size("ct", table.ct.len(), expected, why));
        }
        let ct = if nl == 0 {
            Vec::new()
        } else {
            table.ct.chunks(nl).map(<[f64]>::to_vec).collect()
        };
        Self::new(table.tsr.clone(), table.pitch_rad.clone(), ct)
    }

    /// Interpolated thrust coefficient Ct [1] at tip-speed ratio λ [1] and pitch [rad]
    /// (bilinear; pitch clamped to the grid, λ extrapolated linearly off the grid).
    pub fn ct(&self, tsr: f64, pitch_rad: f64) -> f64 {
        self.ct_at(tsr, self.rows(pitch_rad))
    }

    /// Row index pair and weight for a pitch (clamped to the grid).
    fn rows(&self, pitch_rad: f64) -> (usize, usize, f64) {
        let p = &self.pitch_rad;
        let n = p.len();
        if n == 1 || pitch_rad <= p[0] {
            return (0, 0, 0.0);
        }
        if pitch_rad >= p[n - 1] {
            return (n - 1, n - 1, 0.0);
        }
        let j = p.partition_point(|&v| v <= pitch_rad).clamp(1, n - 1);
        (j - 1, j, (pitch_rad - p[j - 1]) / (p[j] - p[j - 1]))
    }

    /// Interpolated Ct at (λ, pitch rows).
    fn ct_at(&self, lambda: f64, rows: (usize, usize, f64)) -> f64 {
        let l = &self.tsr;
        let nl = l.len();
        let k = l.partition_point(|&v| v <= lambda).clamp(1, nl - 1);
        let s = (lambda - l[k - 1]) / (l[k] - l[k - 1]);
        let row = |i: usize| self.ct[i][k - 1] + s * (self.ct[i][k] - self.ct[i][k - 1]);
        let (i0, i1, t) = rows;
        (1.0 - t) * row(i0) + t * row(i1)
    }

    /// Tip-speed-ratio interval of the branch at a pitch [1].
    pub fn branch_at(&self, pitch_rad: f64) -> (f64, f64) {
        let (i0, i1, _) = self.rows(pitch_rad);
        let (s0, e0) = self.branch[i0];
        let (s1, e1) = self.branch[i1];
        (self.tsr[s0.max(s1)], self.tsr[e0.min(e1)])
    }

    /// Normalised-thrust interval `[ratio(λ_high), ratio(λ_low)]` covered at a pitch [1].
    pub fn ratio_range_at(&self, pitch_rad: f64) -> (f64, f64) {
        let rows = self.rows(pitch_rad);
        let (lo, hi) = self.branch_at(pitch_rad);
        (
            self.ct_at(hi, rows) / (hi * hi),
            self.ct_at(lo, rows) / (lo * lo),
        )
    }

    /// Solve for λ [1]. Returns `(λ, ratio, inside)`: outside the table's branch the ratio is
    /// clamped to the branch's end and `inside` is false.
    ///
    /// Same root as [`TableInverter::invert_bisection`], found in three steps: the pitch
    /// rows are blended once, the grid cell holding the root is found by bisection over the
    /// branch's grid indices (where `Ct/λ² − ratio` falls monotonically), and inside that
    /// cell, where Ct is linear in λ (`Ct = c_a + B u`, `u = λ − λ_a`), the root solves the
    /// quadratic `r u² + (2 r λ_a − B) u + (r λ_a² − c_a) = 0`.
    pub fn invert(&self, ratio: f64, pitch_rad: f64) -> (f64, f64, bool) {
        let p_lo = self.pitch_rad[0];
        let p_hi = self.pitch_rad[self.pitch_rad.len() - 1];
        let pitch_ok = pitch_rad >= p_lo && pitch_rad <= p_hi;
        let (i0, i1, t) = self.rows(pitch_rad);
        let (s0, e0) = self.branch[i0];
        let (s1, e1) = self.branch[i1];
        let (mut a, mut b) = (s0.max(s1), e0.min(e1));
        if b <= a {
            // The two rows' branches do not overlap: no cell to solve in.
            return self.invert_bisection(ratio, pitch_rad);
        }
        let (r0, r1) = (&self.ct[i0], &self.ct[i1]);
        let l = &self.tsr;
        // Blended Ct at grid point k, as `ct_at` gives it there.
        let c = |k: usize| (1.0 - t) * r0[k] + t * r1[k];
        let (x0, x1) = (&self.ratio[i0], &self.ratio[i1]);
        let f = |k: usize| (1.0 - t) * x0[k] + t * x1[k] - ratio;
        // At the branch's ends, grid points: the blended Ct there, without a search.
        if !ratio.is_finite() || f(a) < 0.0 {
            return (l[a], ratio, false);
        }
        if f(b) > 0.0 {
            return (l[b], ratio, false);
        }
        while b - a > 1 {
            let m = (a + b) / 2;
            if f(m) > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        let (la, lb) = (l[a], l[b]);
        let (ca, cb) = (c(a), c(b));
        let w = lb - la;
        let slope = (cb - ca) / w;
        let r = ratio;
        // q(u) = r u² + qb u + qc, q(0) ≤ 0 ≤ q(w).
        let qb = 2.0 * r * la - slope;
        let qc = r * la * la - ca;
        let in_cell = |u: f64| u.is_finite() && u >= -1e-12 * w && u <= w * (1.0 + 1e-12);
        let u = if r == 0.0 {
            -qc / qb
        } else {
            let disc = (qb * qb - 4.0 * r * qc).max(0.0);
            let qq = -0.5 * (qb + disc.sqrt().copysign(qb));
            let (u1, u2) = (qq / r, if qq != 0.0 { qc / qq } else { f64::NAN });
            if in_cell(u2) && (!in_cell(u1) || (u2 - 0.5 * w).abs() <= (u1 - 0.5 * w).abs()) {
                u2
            } else {
                u1
            }
        };
        let u = if in_cell(u) {
            u.clamp(0.0, w)
        } else {
            // Degenerate cell (rounding): bisect the cell-local function.
            let q = |u: f64| (ca + slope * u) - r * (la + u) * (la + u);
            let (mut lo, mut hi) = (0.0, w);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if q(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        (la + u, ratio, pitch_ok)
    }

    /// The straightforward solve, kept as the cross-check of [`TableInverter::invert`]:
    /// bisection in λ over the whole branch, interpolating the table at every step.
    pub fn invert_bisection(&self, ratio: f64, pitch_rad: f64) -> (f64, f64, bool) {
        let p_lo = self.pitch_rad[0];
        let p_hi = self.pitch_rad[self.pitch_rad.len() - 1];
        let pitch_ok = pitch_rad >= p_lo && pitch_rad <= p_hi;
        let rows = self.rows(pitch_rad);
        let (mut lo, mut hi) = self.branch_at(pitch_rad);
        let f = |l: f64| self.ct_at(l, rows) / (l * l) - ratio;
        let (f_lo, f_hi) = (f(lo), f(hi));
        if !ratio.is_finite() || f_lo < 0.0 {
            return (lo, ratio, false);
        }
        if f_hi > 0.0 {
            return (hi, ratio, false);
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (0.5 * (lo + hi), ratio, pitch_ok)
    }
}

#[cfg(all(test, feature = "offline"))]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Ct = 0.9 - 0.004 λ² + 0 β: Ct/λ² = 0.9/λ² - 0.004, decreasing in λ.
    fn table() -> TableInverter {
        let tsr: Vec<f64> = (0..=240).map(|i| 2.0 + 0.05 * i as f64).collect();
        let pitch = vec![0.0, 0.2];
        let ct = pitch
            .iter()
            .map(|_| tsr.iter().map(|l| 0.9 - 0.004 * l * l).collect())
            .collect();
        TableInverter::new(tsr, pitch, ct).unwrap()
    }

    #[test]
    fn inverts_a_known_function() {
        let t = table();
        for lambda in [3.0, 6.5, 9.99, 13.0] {
            let ratio = 0.9 / (lambda * lambda) - 0.004;
            let (l, _, inside) = t.invert(ratio, 0.1);
            assert!(inside);
            // Linear interpolation of Ct on a 0.05 grid: error well under 1e-3.
            assert_relative_eq!(l, lambda, max_relative = 1e-3);
        }
    }

    /// A table whose Ct/λ² branch starts inside the grid and differs between pitch rows.
    fn bumpy_table() -> TableInverter {
        let tsr: Vec<f64> = (0..=600).map(|i| 0.5 + 0.025 * i as f64).collect();
        let pitch: Vec<f64> = (0..=50)
            .map(|i| (-2.0 + 0.6 * i as f64).to_radians())
            .collect();
        let ct = pitch
            .iter()
            .map(|&b| {
                let bd = b.to_degrees();
                tsr.iter()
                    .map(|&l| {
                        let x = l - 1.5 - 0.05 * bd;
                        (1.1 - 0.03 * bd) * (1.0 - (-0.8 * x.max(0.0)).exp())
                            + 0.02 * (1.7 * l).sin()
                            - 0.004 * l * l
                    })
                    .collect()
            })
            .collect();
        TableInverter::new(tsr, pitch, ct).unwrap()
    }

    /// The cell-wise closed-form solve agrees with the plain bisection at random points,
    /// inside and outside the branch and the pitch grid, on an analytic, a bumpy and
    /// ROSCO's published table.
    #[test]
    fn fast_solve_matches_bisection() {
        use rand::{Rng, SeedableRng};
        let mut tables = vec![table(), bumpy_table()];
        let rt = crate::aero::rosco_format::read_rosco(&crate::aero::shared_path(
            "reference/rosco/Cp_Ct_Cq.NREL5MW.txt",
        ))
        .expect("rosco table")
        .table;
        tables.push(TableInverter::from_rotor_table(&rt).expect("rosco inverter"));
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (n, t) in tables.iter().enumerate() {
            let (p0, p1) = (t.pitch_rad[0], t.pitch_rad[t.pitch_rad.len() - 1]);
            let mut inside = 0;
            for _ in 0..20_000 {
                let pitch = p0 - 0.05 + (p1 - p0 + 0.1) * rng.gen::<f64>();
                let (lo, hi) = t.ratio_range_at(pitch);
                let ratio = lo - 0.1 * (hi - lo) + 1.2 * (hi - lo) * rng.gen::<f64>();
                let fast = t.invert(ratio, pitch);
                let slow = t.invert_bisection(ratio, pitch);
                assert_eq!(fast.2, slow.2, "table {n}: ratio {ratio} pitch {pitch}");
                assert!(
                    (fast.0 - slow.0).abs() <= 1e-10 * slow.0,
                    "table {n}: ratio {ratio} pitch {pitch}: {} vs {}",
                    fast.0,
                    slow.0
                );
                inside += usize::from(slow.2);
            }
            assert!(inside > 10_000, "table {n}: only {inside} points inside");
        }
        assert!(t_nan_is_outside(&tables[0]));
    }

    fn t_nan_is_outside(t: &TableInverter) -> bool {
        let (a, b) = (t.invert(f64::NAN, 0.1), t.invert_bisection(f64::NAN, 0.1));
        !a.2 && !b.2 && a.0 == b.0
    }

    #[test]
    fn outside_is_flagged() {
        let t = table();
        let (l, _, inside) = t.invert(10.0, 0.1);
        assert!(!inside);
        assert_relative_eq!(l, 2.0);
        let (_, _, inside) = t.invert(0.01, 0.5);
        assert!(!inside, "pitch beyond the grid is outside");
    }
}
