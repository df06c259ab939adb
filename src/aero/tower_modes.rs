//! Generalised mass, stiffness and frequency of a tower fore-aft mode, as ElastoDyn
//! computes them (`Coeff` in `ElastoDyn.f90`).
//!
//! The flexible tower of length `L = TowerHt − TowerBsHt` is cut into `N = TwrNodes`
//! equal elements of length `Δh = L/N`, centred at `h_j = (j − ½) Δh`; mass density `m` and
//! stiffness `EI` are interpolated linearly in the height fraction at the centres. With the
//! mode shape `φ(h) = Σ_{i=2..6} c_i (h/L)^i`:
//!
//! ```text
//! M  = m_top + Σ_j m(h_j) Δh φ(h_j)²                      (generalised mass, tip-normalised)
//! K  = tuner · Σ_j EI(h_j) Δh φ''(h_j)²                    (bending stiffness)
//! Kg = − g Σ_j W_j Δh φ'(h_j)²                             (gravity softening, P-Δ)
//! W_j = mass above the centre of element j: ½ m_j Δh + Σ_{k>j} m_k Δh + m_top
//! f  = √((K + Kg) / M) / 2π
//! ```
//!
//! With the tower-top mass as a point mass this is ElastoDyn's `FreqTFA(I,2)` ("with
//! gravitational destiffening and tower-top mass effects"),
//! [`Tower::fore_aft_mode_point_mass`]. ElastoDyn's full model also moves the
//! rotor-nacelle assembly as a rigid body on the tower top: for a unit tip deflection the top
//! tilts by `s = φ'(L)`, so a part of mass m with CM at (x downwind, z up) from the tower top
//! and inertia J about its CM adds kinetic energy ½[m((1 + z s)² + (x s)²) + J s²] q̇², and its
//! weight above the tilting top adds `−g m z s²`. [`Tower::fore_aft_mode`] includes these for
//! the rotor (its CM and nodding inertia) and the nacelle (point mass at its CM; ElastoDyn
//! gives it no pitch inertia), with the rest of the top mass (yaw bearing) at the tower top:
//!
//! ```text
//! M_full = M + Σ_parts m ((1 + z s)² + (x s)² − 1) + J_rotor s²
//! K_full = K + Kg − g s² Σ_parts m z
//! ```

use serde::{Deserialize, Serialize};

use super::turbine::Tower;

/// Modal properties of one tower fore-aft mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TowerMode {
    /// Generalised mass, including the tower-top point mass [kg].
    pub generalised_mass_kg: f64,
    /// Generalised bending stiffness (with the stiffness tuner) [N/m].
    pub bending_stiffness_n_m: f64,
    /// Gravity (geometric) stiffness, negative: softening [N/m].
    pub gravity_stiffness_n_m: f64,
    /// Natural frequency with gravity softening and tower-top mass [Hz].
    pub frequency_hz: f64,
    /// Structural damping ratio [1].
    pub damping_ratio: f64,
}

impl TowerMode {
    /// Total generalised stiffness `K + Kg` [N/m].
    pub fn stiffness_n_m(&self) -> f64 {
        self.bending_stiffness_n_m + self.gravity_stiffness_n_m
    }

    /// Generalised viscous damping `2 ζ √(K M)` [N s/m].
    pub fn damping_n_s_m(&self) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness_n_m() * self.generalised_mass_kg).sqrt()
    }
}

/// Polynomial mode shape `Σ_{i=2..6} c_i x^i` (ElastoDyn's tower and blade mode
/// shapes) and its first two derivatives in x, the span fraction (not in the length).
pub fn shape(c: &[f64; 5], x: f64) -> (f64, f64, f64) {
    let (mut p, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for (k, &ci) in c.iter().enumerate() {
        let i = (k + 2) as i32;
        let fi = f64::from(i);
        p += ci * x.powi(i);
        d1 += ci * fi * x.powi(i - 1);
        d2 += ci * fi * (fi - 1.0) * x.powi(i - 2);
    }
    (p, d1, d2)
}

/// Linear interpolation in a sorted table, holding the end values.
pub(crate) fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let j = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let t = (x - xs[j - 1]) / (xs[j] - xs[j - 1]);
    ys[j - 1] + t * (ys[j] - ys[j - 1])
}

impl Tower {
    /// Flexible tower length `TowerHt − TowerBsHt` [m].
    pub fn flexible_length_m(&self) -> f64 {
        self.tower_height_m - self.tower_base_height_m
    }

    /// Tower mass with ElastoDyn's discretisation [kg].
    pub fn mass_kg(&self) -> f64 {
        let n = self.elastodyn_nodes;
        let dh = self.flexible_length_m() / n as f64;
        (0..n)
            .map(|j| {
                let x = (j as f64 + 0.5) / n as f64;
                interp(&self.station_height_fraction, &self.mass_density_kg_m, x) * dh
            })
            .sum()
    }

    /// First fore-aft mode (`mode = 1`) or second (any other value), with gravity
    /// `gravity_m_s2`, including the rotor-nacelle rigid-body inertia at the tower top.
    pub fn fore_aft_mode(&self, mode: usize, gravity_m_s2: f64) -> TowerMode {
        let c = if mode == 1 {
            &self.fa_mode1_coefficients
        } else {
            &self.fa_mode2_coefficients
        };
        let l = self.flexible_length_m();
        let s = shape(c, 1.0).1 / l;
        let mut md = self.fore_aft_mode_point_mass(mode, gravity_m_s2);
        let rest = self.top_mass_kg - self.rotor_mass_kg - self.nacelle_mass_kg;
        let parts = [
            (self.rotor_mass_kg, self.rotor_cm_m[0], self.rotor_cm_m[1]),
            (
                self.nacelle_mass_kg,
                self.nacelle_cm_m[0],
                self.nacelle_cm_m[2],
            ),
            (rest, 0.0, 0.0),
        ];
        for (m, x, z) in parts {
            md.generalised_mass_kg += m * ((1.0 + z * s).powi(2) + (x * s).powi(2) - 1.0);
            md.gravity_stiffness_n_m -= gravity_m_s2 * m * z * s * s;
        }
        md.generalised_mass_kg += self.rotor_nodding_inertia_kg_m2 * s * s;
        let total = md.stiffness_n_m();
        md.frequency_hz = if total > 0.0 {
            (total / md.generalised_mass_kg).sqrt() / (2.0 * std::f64::consts::PI)
        } else {
            0.0
        };
        md
    }

    /// As [`Tower::fore_aft_mode`] with the tower-top mass as a point mass at the tower top
    /// (ElastoDyn's `FreqTFA(I,2)`).
    pub fn fore_aft_mode_point_mass(&self, mode: usize, gravity_m_s2: f64) -> TowerMode {
        let (c, k) = if mode == 1 {
            (&self.fa_mode1_coefficients, 0)
        } else {
            (&self.fa_mode2_coefficients, 1)
        };
        let n = self.elastodyn_nodes;
        let l = self.flexible_length_m();
        let dh = l / n as f64;
        let mut mass = self.top_mass_kg;
        let mut stiff = 0.0;
        let mut grav = 0.0;
        // Walk down from the top so the mass above each element centre accumulates.
        let mut above = self.top_mass_kg;
        let mut prev_half = 0.0;
        for j in (0..n).rev() {
            let x = (j as f64 + 0.5) / n as f64;
            let me = interp(&self.station_height_fraction, &self.mass_density_kg_m, x) * dh;
            let ei = interp(&self.station_height_fraction, &self.fa_stiffness_n_m2, x);
            let (p, d1, d2) = shape(c, x);
            let (d1h, d2h) = (d1 / l, d2 / (l * l));
            above += prev_half + 0.5 * me;
            prev_half = 0.5 * me;
            mass += me * p * p;
            stiff += ei * dh * d2h * d2h;
            grav += above * dh * d1h * d1h;
        }
        let stiff = stiff * self.fa_stiffness_tuner[k];
        let grav = -gravity_m_s2 * grav;
        let total = stiff + grav;
        let frequency_hz = if total > 0.0 {
            (total / mass).sqrt() / (2.0 * std::f64::consts::PI)
        } else {
            0.0
        };
        TowerMode {
            generalised_mass_kg: mass,
            bending_stiffness_n_m: stiff,
            gravity_stiffness_n_m: grav,
            frequency_hz,
            damping_ratio: self.fa_damping_ratio[k],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::Turbine;

    /// Uniform cantilever with a cubic-free shape x²: K = EI·4/L³ exactly (φ'' constant),
    /// M = m_top + mL/5, gravity term −g Σ W φ'² Δh → analytic for zero top mass.
    #[test]
    fn uniform_beam_quadratic_shape_is_exact() {
        let (l, m, ei, top) = (50.0, 1000.0, 1e10, 2e4);
        let t = Tower {
            tower_height_m: l,
            tower_base_height_m: 0.0,
            tower_top_to_shaft_m: 0.0,
            station_height_fraction: vec![0.0, 1.0],
            mass_density_kg_m: vec![m, m],
            fa_stiffness_n_m2: vec![ei, ei],
            fa_mode1_coefficients: [1.0, 0.0, 0.0, 0.0, 0.0],
            fa_mode2_coefficients: [1.0, 0.0, 0.0, 0.0, 0.0],
            fa_stiffness_tuner: [1.0, 1.0],
            fa_damping_ratio: [0.01, 0.01],
            elastodyn_nodes: 400,
            top_mass_kg: top,
            rotor_mass_kg: 0.0,
            rotor_cm_m: [0.0; 2],
            rotor_nodding_inertia_kg_m2: 0.0,
            nacelle_mass_kg: top,
            nacelle_cm_m: [0.0; 3],
        };
        let md = t.fore_aft_mode(1, 9.81);
        assert_eq!(md, t.fore_aft_mode_point_mass(1, 9.81));
        assert!(
            (md.bending_stiffness_n_m - 4.0 * ei / l.powi(3)).abs() / md.bending_stiffness_n_m
                < 1e-12
        );
        assert!(
            (md.generalised_mass_kg - (top + m * l / 5.0)).abs() / md.generalised_mass_kg < 1e-4
        );
        // Kg = −g ∫ (top + m(L−h)) (2h/L²)² dh = −g (4 top/(3L) + m/3)
        let kg = -9.81 * (4.0 * top / (3.0 * l) + m / 3.0);
        assert!(
            (md.gravity_stiffness_n_m - kg).abs() / kg.abs() < 1e-4,
            "{} {}",
            md.gravity_stiffness_n_m,
            kg
        );
        assert!((t.mass_kg() - m * l).abs() < 1e-6);
    }

    /// A rotor-nacelle offset above the top adds mass (1 + z s)² − 1 and softening −g m z s².
    #[test]
    fn rigid_top_body_terms() {
        let mut t = Turbine::builtin("windpact-1.5mw").expect("builtin").tower;
        t.rotor_mass_kg = 0.0;
        t.rotor_nodding_inertia_kg_m2 = 0.0;
        t.nacelle_mass_kg = t.top_mass_kg;
        t.nacelle_cm_m = [0.0, 0.0, 2.0];
        let (p, f) = (t.fore_aft_mode_point_mass(1, 9.8), t.fore_aft_mode(1, 9.8));
        let s = shape(&t.fa_mode1_coefficients, 1.0).1 / t.flexible_length_m();
        let dm = t.top_mass_kg * ((1.0 + 2.0 * s).powi(2) - 1.0);
        assert!((f.generalised_mass_kg - p.generalised_mass_kg - dm).abs() < 1e-6);
        let dk = -9.8 * t.top_mass_kg * 2.0 * s * s;
        assert!((f.gravity_stiffness_n_m - p.gravity_stiffness_n_m - dk).abs() < 1e-6);
    }

    #[test]
    fn windpact_fa1_near_linearisation() {
        let t = Turbine::builtin("windpact-1.5mw").expect("builtin");
        let md = t.tower.fore_aft_mode(1, t.environment.gravity_m_s2);
        let pm = t
            .tower
            .fore_aft_mode_point_mass(1, t.environment.gravity_m_s2);
        eprintln!("WindPACT FA1: full {md:?}; point mass {pm:?}");
        // OpenFAST linearisation of WP_Stationary_Linear: 0.4046 Hz.
        assert!((md.frequency_hz / 0.4046 - 1.0).abs() < 0.01, "{md:?}");
        // The point-mass form is stiffer-looking: the rotor-nacelle inertia matters (4 %).
        assert!(pm.frequency_hz > md.frequency_hz * 1.02);
        // ElastoDyn's summary: tower mass 123 003 kg.
        assert!(
            (t.tower.mass_kg() - 123_003.379).abs() < 1.0,
            "{}",
            t.tower.mass_kg()
        );
    }

    #[test]
    fn nrel5mw_fa1_in_range() {
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let md = t.tower.fore_aft_mode(1, t.environment.gravity_m_s2);
        let pm = t
            .tower
            .fore_aft_mode_point_mass(1, t.environment.gravity_m_s2);
        eprintln!("NREL 5 MW FA1: full {md:?}; point mass {pm:?}");
        // ElastoDyn linearisation (5MW_Land_Linear_Aero, one azimuth): 0.328 Hz;
        // Jonkman et al. 2009 Table 9-1: 0.3240 Hz (FAST), 0.3195 Hz (ADAMS).
        assert!(md.frequency_hz > 0.32 && md.frequency_hz < 0.33, "{md:?}");
        assert!(
            (t.tower.mass_kg() - 347_460.232).abs() < 1.0,
            "{}",
            t.tower.mass_kg()
        );
        assert!(md.gravity_stiffness_n_m < 0.0);
    }
}
