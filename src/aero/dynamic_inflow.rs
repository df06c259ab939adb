//! Dynamic inflow: AeroDyn's dynamic BEM (`DBEMT_Mod` 1 and 2), Øye's two-stage filter of
//! the induced velocity, as OpenFAST's `DBEMT` module steps it (finite-difference
//! formulation; Branlard, "DBEMT" theory notes, and `DBEMT.f90`).
//!
//! Every element of every blade filters its quasi-steady induced velocity
//! `v_s = (−a V_x, a' V_y)` (axial and tangential, from the BEM solve at the element's
//! inflow) into the induced velocity `v` the loads are computed with:
//!
//! ```text
//! v₁ + τ₁ v̇₁ = v_s + k τ₁ v̇_s          k = 0.6
//! v  + τ₂ v̇  = v₁                      τ₂ = (0.39 − 0.26 (r/R)²) τ₁
//! τ₁ = 1.1 R / ((1 − 1.3 min(ā, 0.5)) max(Ū_n, 0.1 m/s)),  at most 100 s   (DBEMT_Mod 2)
//! τ₁ = tau1_const                                                          (DBEMT_Mod 1)
//! ```
//!
//! with `ā` the quasi-steady axial induction averaged over all blade nodes and `Ū_n` the
//! nodes' mean axial inflow relative to the moving nodes (AeroDyn's `AxInd_disk` and
//! `Un_disk`, both at the start of the step), R the disk radius. Over a step Δt the input
//! is taken linear, `v_s(t) = v_s,0 + B t` with `B = (v_s,1 − v_s,0)/Δt`, and both stages are
//! advanced by their exact solutions:
//!
//! ```text
//! A   = v_s,0 + B k τ₁
//! C₀  = v₁ − A + B τ₁
//! v₁' = C₀ e^(−Δt/τ₁) + A + B (Δt − τ₁)
//! C₀₂ = v − C₀/(1 − k_τ) − A + B (τ₁ + τ₂)                 k_τ = τ₂/τ₁
//! v'  = C₀₂ e^(−Δt/τ₂) + A + B (Δt − τ₁ − τ₂) + C₀/(1 − k_τ) e^(−Δt/τ₁)
//! ```
//!
//! At its first evaluation an element starts at its quasi-steady value (`v = v₁ = v_s`),
//! as `DBEMT_InitStates` does. In steady flow the filter returns the quasi-steady induction;
//! at frequencies above about `1/(2π τ₁)` the wake cannot follow the blade loads, and a
//! change of pitch or wind reaches the loads before the induction adapts (the load
//! overshoot of dynamic inflow).

use serde::{Deserialize, Serialize};

/// Øye's constant `k` of the first stage (DBEMT's `k_0ye`) [1].
pub const OYE_K: f64 = 0.6;

/// Which dynamic BEM the rotor runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicInflow {
    /// AeroDyn's `DBEMT_Mod`: 1 (constant τ₁) or 2 (τ₁ from the rotor's induction and
    /// inflow, time-dependent) [1].
    pub dbemt_mod: u32,
    /// AeroDyn's `tau1_const`, used with `dbemt_mod` 1 [s].
    pub tau1_const_s: f64,
}

impl DynamicInflow {
    /// τ₁ [s] for the disk-averaged axial induction `axial_induction` [1], the disk-averaged
    /// axial inflow `normal_inflow_m_s` [m/s] and the disk radius `radius_m` [m].
    pub fn tau1_s(&self, axial_induction: f64, normal_inflow_m_s: f64, radius_m: f64) -> f64 {
        if self.dbemt_mod == 1 {
            return self.tau1_const_s;
        }
        let a = axial_induction.min(0.5);
        let u = normal_inflow_m_s.max(0.1);
        (1.1 * radius_m / ((1.0 - 1.3 * a) * u)).min(100.0)
    }
}

/// One element's filter states, with what the next step needs of its last evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InflowState {
    /// Whether the element has been evaluated once.
    pub started: bool,
    /// Quasi-steady induced velocity `v_s` at the last evaluation, axial and tangential
    /// [m/s].
    pub quasi_steady_m_s: [f64; 2],
    /// First-stage state `v₁` [m/s].
    pub stage1_m_s: [f64; 2],
    /// Induced velocity `v` the loads use [m/s].
    pub induced_m_s: [f64; 2],
    /// Quasi-steady axial induction factor at the last evaluation (for `ā`) [1].
    pub axial_induction: f64,
    /// Axial inflow relative to the node at the last evaluation (for `Ū_n`) [m/s].
    pub normal_inflow_m_s: f64,
}

impl InflowState {
    /// Numbers in [`InflowState::to_array`].
    pub const LEN: usize = 9;

    /// The state as numbers (for a saved FMU state), `started` as 0 or 1.
    pub fn to_array(&self) -> [f64; Self::LEN] {
        [
            f64::from(u8::from(self.started)),
            self.quasi_steady_m_s[0],
            self.quasi_steady_m_s[1],
            self.stage1_m_s[0],
            self.stage1_m_s[1],
            self.induced_m_s[0],
            self.induced_m_s[1],
            self.axial_induction,
            self.normal_inflow_m_s,
        ]
    }

    /// The state from [`InflowState::to_array`]'s numbers.
    pub fn from_array(x: &[f64; Self::LEN]) -> Self {
        InflowState {
            started: x[0] != 0.0,
            quasi_steady_m_s: [x[1], x[2]],
            stage1_m_s: [x[3], x[4]],
            induced_m_s: [x[5], x[6]],
            axial_induction: x[7],
            normal_inflow_m_s: x[8],
        }
    }

    /// The state after a step of `dt_s` [s] to the quasi-steady induced velocity
    /// `quasi_steady_m_s` [m/s], with time constant `tau1_s` [s] at span ratio
    /// `span_ratio` = r/R [1]; `axial_induction` and `normal_inflow_m_s` are recorded for
    /// the next step's τ₁. A state not started starts at the quasi-steady value.
    pub fn step(
        &self,
        quasi_steady_m_s: [f64; 2],
        dt_s: f64,
        tau1_s: f64,
        span_ratio: f64,
        axial_induction: f64,
        normal_inflow_m_s: f64,
    ) -> InflowState {
        let mut next = InflowState {
            started: true,
            quasi_steady_m_s,
            stage1_m_s: quasi_steady_m_s,
            induced_m_s: quasi_steady_m_s,
            axial_induction,
            normal_inflow_m_s,
        };
        if !self.started || dt_s <= 0.0 || tau1_s <= 0.0 {
            return next;
        }
        let k_tau = 0.39 - 0.26 * span_ratio * span_ratio;
        let tau2 = k_tau * tau1_s;
        let (e1, e2) = ((-dt_s / tau1_s).exp(), (-dt_s / tau2).exp());
        let stage = |from: f64, to: f64, v1: f64, v: f64| {
            let b = (to - from) / dt_s;
            let a = from + b * OYE_K * tau1_s;
            let c0 = v1 - a + b * tau1_s;
            let c1 = c0 / (1.0 - k_tau);
            let c2 = v - c1 - a + b * (tau1_s + tau2);
            (
                c0 * e1 + a + b * (dt_s - tau1_s),
                c2 * e2 + a + b * (dt_s - tau1_s - tau2) + c1 * e1,
            )
        };
        let (axial, tangential) = (
            stage(
                self.quasi_steady_m_s[0],
                quasi_steady_m_s[0],
                self.stage1_m_s[0],
                self.induced_m_s[0],
            ),
            stage(
                self.quasi_steady_m_s[1],
                quasi_steady_m_s[1],
                self.stage1_m_s[1],
                self.induced_m_s[1],
            ),
        );
        next.stage1_m_s = [axial.0, tangential.0];
        next.induced_m_s = [axial.1, tangential.1];
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two stages' equations integrated by RK4 with a fine step, input linear in time.
    fn reference(v0: [f64; 2], slope: f64, tau1: f64, tau2: f64, t_end: f64) -> [f64; 2] {
        let n = 20_000;
        let h = t_end / n as f64;
        let rhs = |t: f64, y: [f64; 2]| {
            let vs = slope * t;
            [
                (vs + OYE_K * tau1 * slope - y[0]) / tau1,
                (y[0] - y[1]) / tau2,
            ]
        };
        let mut y = v0;
        for k in 0..n {
            let t = k as f64 * h;
            let k1 = rhs(t, y);
            let k2 = rhs(
                t + h / 2.0,
                [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
            );
            let k3 = rhs(
                t + h / 2.0,
                [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
            );
            let k4 = rhs(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
            for i in 0..2 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y
    }

    /// Over a step with a linear input the update is the exact solution of the two
    /// stages: it matches a fine RK4 integration of `v₁ + τ₁ v̇₁ = v_s + k τ₁ v̇_s`,
    /// `v + τ₂ v̇ = v₁` from a state off equilibrium.
    #[test]
    fn a_step_solves_the_two_stage_filter_exactly() {
        let (tau1, r) = (4.0, 0.7);
        let tau2 = (0.39 - 0.26 * r * r) * tau1;
        let s = InflowState {
            started: true,
            quasi_steady_m_s: [0.0, 0.0],
            stage1_m_s: [0.3, -0.1],
            induced_m_s: [-0.2, 0.05],
            axial_induction: 0.2,
            normal_inflow_m_s: 12.0,
        };
        let (dt, slope) = (0.5, 1.5);
        let next = s.step([slope * dt; 2], dt, tau1, r, 0.2, 12.0);
        for i in 0..2 {
            let want = reference([s.stage1_m_s[i], s.induced_m_s[i]], slope, tau1, tau2, dt);
            assert!(
                (next.stage1_m_s[i] - want[0]).abs() < 1e-10,
                "{next:?} {want:?}"
            );
            assert!(
                (next.induced_m_s[i] - want[1]).abs() < 1e-10,
                "{next:?} {want:?}"
            );
        }
    }

    /// A state not started takes the quasi-steady value; a held input is a fixed point; a
    /// step in the input is followed slowly (k < 1: less than the full step at first) and
    /// reached after many τ₁.
    #[test]
    fn the_filter_starts_quasi_steady_and_follows_a_step() {
        let first = InflowState::default().step([-2.0, 0.3], 0.0125, 5.0, 0.5, 0.25, 11.0);
        assert!(first.started);
        assert_eq!(first.induced_m_s, [-2.0, 0.3]);
        let held = first.step([-2.0, 0.3], 0.0125, 5.0, 0.5, 0.25, 11.0);
        assert!((held.induced_m_s[0] + 2.0).abs() < 1e-14);
        let mut s = held.step([-3.0, 0.3], 0.0125, 5.0, 0.5, 0.25, 11.0);
        let after_one = s.induced_m_s[0];
        assert!(after_one > -2.01 && after_one < -2.0, "{after_one}");
        for _ in 0..8000 {
            s = s.step([-3.0, 0.3], 0.0125, 5.0, 0.5, 0.25, 11.0);
        }
        assert!((s.induced_m_s[0] + 3.0).abs() < 1e-6, "{s:?}");
        assert_eq!(InflowState::from_array(&s.to_array()), s);
    }

    /// τ₁ of `DBEMT_Mod` 2: `1.1 R / ((1 − 1.3 ā) Ū_n)`, with ā capped at 0.5, Ū_n at least
    /// 0.1 m/s and τ₁ at most 100 s; `DBEMT_Mod` 1 keeps `tau1_const`.
    #[test]
    fn tau1_follows_the_rotors_induction_and_inflow() {
        let d = DynamicInflow {
            dbemt_mod: 2,
            tau1_const_s: 4.0,
        };
        assert!((d.tau1_s(0.2, 14.0, 63.0) - 1.1 * 63.0 / (0.74 * 14.0)).abs() < 1e-12);
        assert_eq!(d.tau1_s(0.9, 14.0, 63.0), d.tau1_s(0.5, 14.0, 63.0));
        assert_eq!(d.tau1_s(0.2, 0.0, 63.0), 100.0);
        let c = DynamicInflow { dbemt_mod: 1, ..d };
        assert_eq!(c.tau1_s(0.2, 14.0, 63.0), 4.0);
    }
}
