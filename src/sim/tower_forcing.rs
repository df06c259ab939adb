//! The generalised force on the tower's first fore-aft mode from the rotor loads and the
//! weights of the rotor and nacelle.
//!
//! With the mode normalised to unit tower-top deflection q, the tower top also tilts by
//! `θ = s q`, `s = φ'(L) = Σ_{i=2..6} i c_i / L` (the slope of ElastoDyn's mode polynomial).
//! A point at `(x, z)` from the tower top (x downwind, z up) then moves by
//! `δX = (1 + z s) δq`, `δZ = −x s δq`, and the virtual work of the loads gives
//!
//! ```text
//! Q = T [cos τ (1 + z_h s) + sin τ x_h s]     shaft thrust T at the apex (x_h, z_h), up-tilt τ
//!   + s M_a                                   aerodynamic moment about the hub's lateral axis
//!   + g s Σ m_i x_i                           rotor and nacelle weights at their CMs
//! ```
//!
//! `M_a` is positive when it pushes the top of the rotor downwind (wind shear). The weight
//! term is constant: a rotor hanging upwind of the tower (`x < 0`) bends it upwind, by
//! `g s Σ m x / K` at rest. The second-order weight terms (`−g s² Σ m z`, P-Δ) are in the
//! mode's stiffness ([`crate::aero::tower_modes`]).

use crate::aero::turbine::Turbine;

/// Coefficients of the generalised tower force, derived once from the turbine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TowerForcing {
    /// Tower-top slope per unit tower-top deflection, `s = φ'(L)` [1/m].
    pub slope_per_m: f64,
    /// Generalised force per unit shaft thrust, `cos τ (1 + z_h s) + sin τ x_h s` [1].
    pub thrust_factor: f64,
    /// Generalised force of the rotor and nacelle weights, `g s Σ m x` [N].
    pub gravity_force_n: f64,
}

impl TowerForcing {
    /// The forcing of `turbine`'s first fore-aft mode.
    pub fn new(turbine: &Turbine) -> TowerForcing {
        let tw = &turbine.tower;
        let l = tw.flexible_length_m();
        let slope: f64 = tw
            .fa_mode1_coefficients
            .iter()
            .enumerate()
            .map(|(k, c)| (k + 2) as f64 * c)
            .sum();
        let s = if l > 0.0 { slope / l } else { 0.0 };
        let tau = -turbine.rotor.shaft_tilt_rad;
        let x_h = turbine.rotor.overhang_m * tau.cos();
        let z_h = turbine.rotor.hub_height_m - tw.tower_height_m;
        let g = turbine.environment.gravity_m_s2;
        let first_moment =
            tw.rotor_mass_kg * tw.rotor_cm_m[0] + tw.nacelle_mass_kg * tw.nacelle_cm_m[0];
        TowerForcing {
            slope_per_m: s,
            thrust_factor: tau.cos() * (1.0 + z_h * s) + tau.sin() * x_h * s,
            gravity_force_n: g * s * first_moment,
        }
    }

    /// Generalised force [N] for shaft thrust `thrust_n` [N] and aerodynamic moment
    /// `moment_n_m` [N m] about the hub's lateral axis.
    pub fn generalised_force_n(&self, thrust_n: f64, moment_n_m: f64) -> f64 {
        self.thrust_factor * thrust_n + self.slope_per_m * moment_n_m + self.gravity_force_n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cantilever's static slope-to-deflection ratio under a tip load is 1.5/L; the
    /// ElastoDyn polynomials are close to it, and the heavy upwind rotors bend the towers
    /// upwind at rest.
    #[test]
    fn slope_and_signs() {
        for name in ["windpact-1.5mw", "nrel-5mw"] {
            let t = Turbine::builtin(name).unwrap();
            let f = TowerForcing::new(&t);
            let l = t.tower.flexible_length_m();
            let ratio = f.slope_per_m * l / 1.5;
            assert!((0.9..1.4).contains(&ratio), "{name}: s L / 1.5 = {ratio}");
            // Thrust acts above the tower top: a few per cent more than the thrust itself.
            assert!((1.0..1.1).contains(&f.thrust_factor), "{name}: {f:?}");
            assert!(f.gravity_force_n < 0.0, "{name}: {f:?}");
            let q = f.generalised_force_n(1e5, 1e6);
            let expect = f.thrust_factor * 1e5 + f.slope_per_m * 1e6 + f.gravity_force_n;
            assert!((q - expect).abs() < 1e-6);
        }
    }
}
