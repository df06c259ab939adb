//! The blade's first flapwise mode, as ElastoDyn reduces it (`FlapDOF1`).
//!
//! With the mode shape `φ(x) = Σ_{i=2..6} c_i x^i` of the blade file (`BldFl1Sh`),
//! `x = s / L` the span fraction from the root (`s` from the root, `L = TipRad − HubRad`),
//! ElastoDyn integrates over `BldNodes` elements of length `Δs = L / BldNodes` at their
//! mid-points `s_j`, the distributed properties interpolated linearly in `x`:
//!
//! ```text
//! m*   = Σ μ_j φ_j² Δs + m_tip                       generalised mass
//! m₁   = Σ μ_j φ_j Δs + m_tip                        first moment (couples to the tower top)
//! k*   = FlStTunr Σ EI_j (φ''_j)² Δs,   φ'' = d²φ/ds²   bending stiffness
//! k_Ω  = Ω² Σ S_j (φ'_j)² Δs,           S_j = Σ_{k≥j} μ_k (R_h + s_k) Δs + m_tip R   centrifugal stiffening
//! c*   = 2 ζ √(k* m*)                                 (ElastoDyn: ζ k* / (π f₀), f₀ non-rotating)
//! F_cf = −Ω² sin γ cos γ Σ μ_j (R_h + s_j) φ_j Δs   centrifugal load of the coned blade (γ < 0: upwind cone)
//! ```
//!
//! Both centrifugal terms come from the rotation's kinetic energy `½ Ω² J_b(η)`: the
//! blade's inertia about the shaft changes with its deflection as
//! `J_b(η) = J_b(0) + 2 F̂ η − k̂ η²` (`F̂ = F_cf/Ω²`: the coned blade's mass moves outward
//! as it deflects downwind; `k̂ = k_Ω/Ω²`: the bent blade shortens), and the flap
//! equation's centrifugal force is `∂(½ Ω² J_b)/∂η = Ω² (F̂ − k̂ η)`. The same energy acts
//! on the rotor: `d(J Ω)/dt = Q` gives it the Coriolis torque `−Ω Σ_b J_b'(η_b) η̇_b`
//! (ElastoDyn's coupling of `FlapDOF1` with `GeAz`), [`BladeFlapMode::inertia_change_kg_m2`]
//! and [`BladeFlapMode::inertia_slope_kg_m`].
//!
//! The mode's in-plane part, `sin(β + θ_s) φ η`, moves blade mass in the direction of
//! rotation: the kinetic energy holds `Ω Σ_b M(β) η̇_b` with
//! `M(β) = Σ μ_j r_j φ_j sin(β + θ_s,j) Δs`, which couples `η̈_b` and `Ω̇` through the mass
//! matrix (ElastoDyn's twisted shape functions), the rotor's angular momentum being
//! `J Ω + M Σ_b η̇_b`. (The pitch is taken as constant over a step: the `Ṁ` terms are left out.)
//!
//! (`S_j` is ElastoDyn's `FMomAbvNd`, the first mass moment outboard of node j about the
//! apex, here summed from node j's mid-point outward.) As in ElastoDyn the flap direction
//! turns with the local structural twist θ_s and the pitch β: a node at span s moves by
//! `φ(s/L) η` along the chord's normal, `cos(β + θ_s)` of it downwind and `sin(β + θ_s)`
//! of it in the direction of rotation (the plant uses it in the inflow and the generalised
//! force). The out-of-plane part couples to the tower top, which a unit deflection moves
//! by `a` along the shaft (the thrust factor of [`super::tower_forcing`]), through `a m₁`
//! (with the mean cos(β + θ_s) of the out-of-plane part taken as 1).

use crate::aero::tower_modes::{interp, shape};
use crate::aero::turbine::{BladeStructure, Turbine};

/// The reduced first flapwise mode of one blade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeFlapMode {
    /// Generalised mass `m*` [kg].
    pub generalised_mass_kg: f64,
    /// First mass moment of the mode shape `m₁ = ∫ μ φ ds` [kg].
    pub first_moment_kg: f64,
    /// Bending stiffness `k*` [N/m].
    pub stiffness_n_m: f64,
    /// Centrifugal stiffening per rotor speed squared, `k_Ω / Ω²` [kg].
    pub centrifugal_stiffness_kg: f64,
    /// Structural damping `c*` [N s/m].
    pub damping_n_s_m: f64,
    /// Centrifugal load per rotor speed squared, `F_cf / Ω²` [kg m].
    pub centrifugal_load_kg_m: f64,
    /// `Σ μ_j r_j φ_j cos θ_s,j Δs` (+ tip mass), `r = (R_h + s) cos γ` the distance from
    /// the shaft: with [`Self::inplane_sin_moment_kg_m`] the in-plane inertia coupling
    /// [`Self::inplane_moment_kg_m`] [kg m].
    pub inplane_cos_moment_kg_m: f64,
    /// `Σ μ_j r_j φ_j sin θ_s,j Δs` (+ tip mass) [kg m].
    pub inplane_sin_moment_kg_m: f64,
}

impl BladeFlapMode {
    /// The mode of `turbine`'s blades, if its turbine file holds their structure.
    pub fn of(turbine: &Turbine) -> Option<BladeFlapMode> {
        let b: &BladeStructure = turbine.rotor.blade_structure.as_ref()?;
        let r_hub = turbine.rotor.hub_radius_m;
        let r_tip = turbine.rotor.rotor_radius_m;
        let l = r_tip - r_hub;
        if l <= 0.0 || b.elastodyn_nodes == 0 {
            return None;
        }
        let n = b.elastodyn_nodes;
        let ds = l / n as f64;
        let c = &b.flap_mode1_coefficients;
        let (mut m_star, mut m1, mut k, mut cf_load) = (b.tip_mass_kg, b.tip_mass_kg, 0.0, 0.0);
        // Outboard first moments, from the tip inward.
        let mut mu = vec![0.0; n];
        let mut above = vec![0.0; n];
        let mut acc = b.tip_mass_kg * r_tip;
        for j in (0..n).rev() {
            let s = (j as f64 + 0.5) * ds;
            mu[j] = interp(&b.span_fraction, &b.mass_density_kg_m, s / l);
            acc += mu[j] * (r_hub + s) * ds;
            above[j] = acc;
        }
        let mut k_cf = 0.0;
        let cos_cone = turbine.rotor.precone_rad.cos();
        let twist_tip = interp(&b.span_fraction, &b.structural_twist_rad, 1.0);
        let (mut ip_cos, mut ip_sin) = (
            b.tip_mass_kg * r_tip * cos_cone * twist_tip.cos(),
            b.tip_mass_kg * r_tip * cos_cone * twist_tip.sin(),
        );
        for j in 0..n {
            let s = (j as f64 + 0.5) * ds;
            let x = s / l;
            let (p, d1, d2) = shape(c, x);
            let ei = interp(&b.span_fraction, &b.flap_stiffness_n_m2, x);
            m_star += mu[j] * p * p * ds;
            m1 += mu[j] * p * ds;
            k += ei * (d2 / (l * l)).powi(2) * ds;
            k_cf += above[j] * (d1 / l).powi(2) * ds;
            cf_load += mu[j] * (r_hub + s) * p * ds;
            let twist = interp(&b.span_fraction, &b.structural_twist_rad, x);
            let w = mu[j] * (r_hub + s) * cos_cone * p * ds;
            ip_cos += w * twist.cos();
            ip_sin += w * twist.sin();
        }
        k *= b.flap_stiffness_tuner;
        let gamma = turbine.rotor.precone_rad;
        Some(BladeFlapMode {
            generalised_mass_kg: m_star,
            first_moment_kg: m1,
            stiffness_n_m: k,
            centrifugal_stiffness_kg: k_cf,
            damping_n_s_m: 2.0 * b.flap_damping_ratio * (k * m_star).sqrt(),
            centrifugal_load_kg_m: -gamma.sin() * gamma.cos() * cf_load
                + b.tip_mass_kg * r_tip * (-gamma.sin() * gamma.cos()),
            inplane_cos_moment_kg_m: ip_cos,
            inplane_sin_moment_kg_m: ip_sin,
        })
    }

    /// Change of the blade's inertia about the shaft at flap deflection `eta_m` [m]:
    /// `J_b(η) − J_b(0) = 2 F̂ η − k̂ η²` (module docs) [kg m²].
    pub fn inertia_change_kg_m2(&self, eta_m: f64) -> f64 {
        (2.0 * self.centrifugal_load_kg_m - self.centrifugal_stiffness_kg * eta_m) * eta_m
    }

    /// Its derivative `J_b'(η) = 2 (F̂ − k̂ η)` at flap deflection `eta_m` [m], the
    /// Coriolis torque on the rotor per rotor speed and flap rate [kg m].
    pub fn inertia_slope_kg_m(&self, eta_m: f64) -> f64 {
        2.0 * (self.centrifugal_load_kg_m - self.centrifugal_stiffness_kg * eta_m)
    }

    /// The in-plane inertia coupling of the flap mode with the rotor's rotation at pitch
    /// `pitch_rad` [rad]: `M(β) = Σ μ r φ sin(β + θ_s) Δs` (module docs) [kg m].
    pub fn inplane_moment_kg_m(&self, pitch_rad: f64) -> f64 {
        let (s, c) = pitch_rad.sin_cos();
        s * self.inplane_cos_moment_kg_m + c * self.inplane_sin_moment_kg_m
    }

    /// Natural frequency at rotor speed `omega` [rad/s], without the aerodynamics [Hz].
    pub fn frequency_hz(&self, omega_rad_s: f64) -> f64 {
        ((self.stiffness_n_m + omega_rad_s * omega_rad_s * self.centrifugal_stiffness_kg)
            / self.generalised_mass_kg)
            .sqrt()
            / (2.0 * std::f64::consts::PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 5 MW blade's first flap mode: Jonkman et al. 2009 (NREL/TP-500-38060) give
    /// 0.67-0.70 Hz for the first flapwise modes of the full turbine at rest; centrifugal
    /// stiffening raises it by a few per cent at rated speed.
    #[test]
    fn nrel_5mw_first_flap_frequency() {
        let t = Turbine::builtin("nrel-5mw").unwrap();
        let m = BladeFlapMode::of(&t).expect("the 5 MW turbine file has a blade structure");
        let f0 = m.frequency_hz(0.0);
        let f12 = m.frequency_hz(12.1 * std::f64::consts::PI / 30.0);
        eprintln!("5 MW flap: {f0} Hz at rest, {f12} Hz at 12.1 rpm, {m:?}");
        assert!((0.62..0.75).contains(&f0), "{f0}");
        assert!(f12 > f0 && f12 < 1.15 * f0, "{f12}");
        // Upwind precone: the centrifugal load pushes the blade downwind.
        assert!(m.centrifugal_load_kg_m > 0.0);
        assert!(m.first_moment_kg > m.generalised_mass_kg);
    }
}

#[cfg(test)]
mod coupled_tests {
    use super::*;
    use crate::sim::tower_forcing::TowerForcing;

    /// The lower root of det(K − ω² M) for the tower mode and the blades' collective flap,
    /// at rest: `[[M_t, B μ], [μ, m*]]`, `μ = a m₁` [Hz].
    fn coupled_tower_hz(t: &Turbine) -> (f64, f64) {
        let tm = t.tower.fore_aft_mode(1, t.environment.gravity_m_s2);
        let f = BladeFlapMode::of(t).unwrap();
        let a = TowerForcing::new(t).thrust_factor;
        let b = t.rotor.number_of_blades as f64;
        let (m11, m12, m21, m22) = (
            tm.generalised_mass_kg,
            b * a * f.first_moment_kg,
            a * f.first_moment_kg,
            f.generalised_mass_kg,
        );
        let (k1, k2) = (tm.stiffness_n_m(), f.stiffness_n_m);
        // (k1 − λ m11)(k2 − λ m22) − λ² m12 m21 = 0
        let qa = m11 * m22 - m12 * m21;
        let qb = -(k1 * m22 + k2 * m11);
        let qc = k1 * k2;
        let lam = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let two_pi = 2.0 * std::f64::consts::PI;
        (lam.sqrt() / two_pi, tm.frequency_hz)
    }

    /// With the flap modes the tower's first fore-aft frequency at rest comes down, and
    /// sits within 1.5 % of OpenFAST's linearisations of the same decks
    /// (`../shared/reference` README §4: WindPACT 0.4046 Hz, parked, in vacuum; 5 MW about
    /// 0.328 Hz). Measured: WindPACT 0.4061 Hz rigid, 0.4051 Hz with flap; 5 MW 0.3271 and
    /// 0.3253 Hz.
    #[test]
    fn flap_coupling_lowers_the_tower_frequency() {
        for (name, elastodyn_hz) in [("windpact-1.5mw", 0.4046), ("nrel-5mw", 0.328)] {
            let t = Turbine::builtin(name).unwrap();
            let (coupled, rigid) = coupled_tower_hz(&t);
            eprintln!("{name}: tower FA1 {rigid:.4} Hz rigid blades, {coupled:.4} Hz with flap; ElastoDyn {elastodyn_hz}; flap {:.4} Hz", BladeFlapMode::of(&t).unwrap().frequency_hz(0.0));
            assert!(coupled < rigid, "{name}");
            assert!(
                (coupled / elastodyn_hz - 1.0).abs() < 0.015,
                "{name}: {coupled} Hz against ElastoDyn's {elastodyn_hz} Hz"
            );
        }
    }
}
