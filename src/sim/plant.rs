//! The reduced aeroelastic plant: rigid rotor, torsionally flexible drivetrain, the
//! tower's first fore-aft mode, the blades' first flapwise modes, and
//! blade-element-momentum aerodynamics on the rotating blades.
//!
//! States: rotor azimuth ψ, rotor speed Ω_r, generator speed Ω_g and shaft twist θ
//! (rigid, Ω_g = Ω_r, when the turbine file has no shaft stiffness), tower-top
//! fore-aft displacement q and velocity q̇, each blade's flap tip deflection η_b and its
//! rate (when the turbine file holds the blade structure, [`super::blade_mode`]), blade
//! pitch β and generator torque Q_gen (through the [`Actuators`]); the controller keeps
//! its own.
//!
//! ```text
//! J_r Ω̇_r + M Σ_b η̈_b = Q_aero − K_d θ − C_d (Ω_r − Ω_g) − Ω_r Σ_b J_b'(η_b) η̇_b   rotor
//! J_g Ω̇_g    = K_d θ + C_d (Ω_r − Ω_g) − N Q_gen / η_gb  generator (J_g = N² J_gen, LSS side)
//! θ̇          = Ω_r − Ω_g                                 shaft twist (ElastoDyn's DrTr DOF)
//! M q̈ + a m₁ Σ_b η̈_b + C q̇ + K q = Q(T_aero, M_aero)            first FA mode (top mass included)
//! a m₁ q̈ + m* η̈_b + M Ω̇_r + c* η̇_b + (k* + Ω² k_Ω) η_b = F_b + Ω² F_cf    first flap mode of blade b
//! β, Q_gen    from the controller's demands through the actuators
//! ```
//!
//! with `a` the apex's displacement along the shaft per unit q (the thrust factor of
//! [`super::tower_forcing`]) and the flap constants of [`super::blade_mode`]. The rotor's
//! inertia follows the blades' deflection, `J_r = J_r(0) + Σ_b ΔJ_b(η_b)`, and the last
//! term of its equation is the Coriolis torque of the flap motion: the reaction to the
//! centrifugal terms of the flap equation, which keeps the angular momentum
//! `J_r Ω_r + M Σ_b η̇_b + J_g Ω_g` constant when no torque acts (a blade bending back pulls
//! mass inward and spins the rotor up); `M = M(β)` is the in-plane inertia coupling of the
//! twisted flap mode. The mass-coupled equations are solved in closed form each step:
//! with `η̈_b = (F_b' − a m₁ q̈ − M Ω̇_r)/m*` the tower and rotor equations are 2 × 2 in q̈
//! and Ω̇_r (primes: the right-hand sides less damping and stiffness; with a rigid
//! drivetrain J_r + J_g and the generator's torque in the rotor's).
//!
//! Aerodynamics: every blade element of every blade samples the wind where it is, at
//! azimuth `ψ_b = ψ + 2π b / B` (0 = blade up, turning clockwise looking downwind). With
//! ElastoDyn's precone γ (negative: coned upwind), the rotor's up-tilt `τ = −ShftTilt`
//! and the apex at `x_a = OverHang cos τ + q` downwind of the tower axis, a node at
//! distance r from the apex, with flap shape φ(r) and flap direction turned by
//! `ϑ = β + θ_s(r)` (pitch and structural twist), sits at
//!
//! ```text
//! r_x = r sin γ + φ η_b cos ϑ                          (along the shaft, downwind)
//! x = x_a + r_x cos τ + r cos γ cos ψ_b sin τ          (the disc's top leans downwind)
//! y = −r cos γ sin ψ_b
//! z = z_hub − r_x sin τ + r cos γ cos ψ_b cos τ
//! ```
//!
//! and samples the wind there at time t through [`WindSource::velocity_at`] (for a
//! full field: Taylor's frozen turbulence, the same slice InflowWind hands OpenFAST). It
//! is solved by [`crate::aero::bem::element`] with the relative inflow
//!
//! ```text
//! V_n = (u − q̇) cos τ − w sin τ − φ η̇_b cos ϑ     (along the shaft; q̇, η̇: aerodynamic damping)
//! Vx  = V_n cos γ
//! Vy  = Ω r cos γ + v cos ψ_b + w sin ψ_b + φ η̇_b sin ϑ
//! ```
//!
//! Thrust `T = Σ N' cos γ Δs`, torque `Q = Σ T' r cos γ Δs`, the moment about the hub's
//! lateral axis `M_aero = Σ N' cos γ Δs · r cos γ cos ψ_b` (positive: the top of the rotor
//! pushed downwind) and each blade's generalised flap force
//! `F_b = Σ (N' cos ϑ + T' sin ϑ) φ Δs` are computed; thrust and `M_aero` drive the tower
//! through the generalised force of [`super::tower_forcing`], which also carries the
//! weights of the rotor and nacelle and the thrust's lever above the tower top. (The
//! node velocity from the tower top's rotation, `s z_disc q̇`, is left out of `V_n`: with
//! it the 5 MW's TTDspFA correlation with OpenFAST under ROSCO came out 0.009 lower.) The
//! BEM's induction is quasi-steady unless the turbine file has `dynamic_inflow`: then, as
//! AeroDyn's dynamic BEM (`DBEMT_Mod` 1, 2), each element's quasi-steady induced velocity
//! is filtered by Øye's two-stage model ([`crate::aero::dynamic_inflow`], τ₁ from the last
//! evaluation's disk-averaged induction and inflow) and the element's inflow angle, relative
//! speed and loads follow from the filtered induction. With the turbine file's
//! `unsteady_aero` the loads come from AeroDyn's unsteady airfoil model
//! ([`crate::aero::unsteady`], `UA_Mod` 3) at that inflow angle and relative speed. Both
//! keep one state per element and blade. The
//! rotor-averaged wind (`RtVAvgxh`) is, as AeroDyn's (`V_DiskAvg` projected on the hub x
//! axis), the mean of `V_n` over all blade nodes: the undisturbed inflow relative to the
//! moving nodes. The flap states start at their static deflection in the wind at t = 0
//! ([`Plant::settle_blades`]).
//!
//! Blade-root moments, for the controller and the load metrics: out of plane
//! `M_oop = Σ N' Δs (r − r_hub)` and in plane `M_ip = Σ T' Δs (r − r_hub)` per blade
//! (aerodynamic only); the tower-base fore-aft moment is the modal one,
//! `M_base = EI(0) φ''(0) q` with `φ''(0) = 2 c₂ / L²` of ElastoDyn's mode polynomial.
//!
//! Time stepping: [`Plant::measure`] evaluates the loads and what the controller
//! measures at the start of a step, [`Plant::advance`] applies the controller's demands
//! and advances the states by semi-implicit Euler (velocities first), which is stable
//! for the tower and flap modes at the usual 80 Hz.

use crate::aero::bem::{element, element_with_induction, BemOptions, BladeElement, RotorGeometry};
use crate::aero::dynamic_inflow::{DynamicInflow, InflowState};
use crate::aero::polar::Polar;
use crate::aero::rotor::{blade_elements, rotor_geometry};
use crate::aero::tower_modes::TowerMode;
use crate::aero::turbine::Turbine;
use crate::aero::unsteady::{self, UaState};
use crate::wind::source::WindSource;
use std::f64::consts::PI;

use super::blade_mode::BladeFlapMode;
use super::control::{Actuators, Commands, Measurements};
use super::tower_forcing::TowerForcing;
use crate::aero::tower_modes::{interp, shape};

/// Plant parameters derived once from the turbine file.
#[derive(Debug, Clone)]
pub struct Plant {
    /// The turbine.
    pub turbine: Turbine,
    elements: Vec<BladeElement>,
    polars: Vec<Polar>,
    geometry: RotorGeometry,
    options: BemOptions,
    /// The tower's first fore-aft mode.
    pub tower: TowerMode,
    /// How rotor loads and tower-top weights force that mode.
    pub forcing: TowerForcing,
    /// Drivetrain inertia on the low-speed shaft, `J_rotor + N² J_gen` [kg m²].
    pub inertia_kg_m2: f64,
    /// Rotor inertia `J_rotor` [kg m²].
    pub rotor_inertia_kg_m2: f64,
    /// Generator inertia on the low-speed shaft, `N² J_gen` [kg m²].
    pub generator_lss_inertia_kg_m2: f64,
    /// Tower-base fore-aft moment per unit tower-top deflection, `EI(0) φ''(0)` [N m/m].
    pub base_moment_per_m: f64,
    blades: usize,
    cos_precone: f64,
    sin_precone: f64,
    /// cos and sin of the up-tilt `τ = −ShftTilt`.
    cos_tilt: f64,
    sin_tilt: f64,
    /// Rotor apex downwind of the tower axis, undeflected tower [m].
    apex_x_m: f64,
    /// The blades' first flapwise mode (none: rigid blades).
    pub flap: Option<BladeFlapMode>,
    /// The flap mode shape φ at each blade element [1].
    flap_shape: Vec<f64>,
    /// The structural twist at each blade element, positive towards feather [rad].
    flap_twist: Vec<f64>,
    /// Speed of sound when the unsteady airfoil model runs [m/s]; none: quasi-steady.
    speed_of_sound_m_s: Option<f64>,
    /// The dynamic BEM; none: quasi-steady induction.
    dynamic_inflow: Option<DynamicInflow>,
    /// Disk radius of the dynamic BEM's τ₁, the blade tip's distance from the shaft
    /// `R cos γ` (AeroDyn's `R_disk`) [m].
    disk_radius_m: f64,
}

/// Blades that carry a flap mode (the per-blade arrays hold three).
pub const MAX_FLEXIBLE_BLADES: usize = 3;

/// The plant's state.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantState {
    /// Time [s].
    pub time_s: f64,
    /// Azimuth of blade 1 [rad].
    pub azimuth_rad: f64,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Generator speed referred to the low-speed shaft, `ω_g / N` [rad/s].
    pub generator_lss_speed_rad_s: f64,
    /// Drivetrain twist, rotor side minus generator side (low-speed shaft) [rad].
    pub drivetrain_twist_rad: f64,
    /// Tower-top fore-aft displacement [m].
    pub tower_top_m: f64,
    /// Tower-top fore-aft velocity [m/s].
    pub tower_top_velocity_m_s: f64,
    /// Tower-top fore-aft acceleration of the last step [m/s²].
    pub tower_top_acceleration_m_s2: f64,
    /// Blade pitch [rad].
    pub pitch_rad: f64,
    /// Generator torque applied [N m].
    pub generator_torque_n_m: f64,
    /// Blade tip out-of-plane deflections (first flap mode amplitudes), downwind positive [m].
    pub blade_flap_m: [f64; 3],
    /// Their rates [m/s].
    pub blade_flap_velocity_m_s: [f64; 3],
    /// The unsteady airfoil model's states of every element of every blade (blade-major),
    /// from the last evaluation; empty when the model is off ([`Plant::settle_blades`]
    /// sizes it).
    pub unsteady: Vec<UaState>,
    /// Scratch for the states [`Plant::measure`] computes and [`Plant::advance`] takes.
    pub unsteady_pending: Vec<UaState>,
    /// The dynamic BEM's states of every element of every blade (blade-major), from the
    /// last evaluation; empty when it is off ([`Plant::settle_blades`] sizes it).
    pub inflow: Vec<InflowState>,
    /// Scratch for the dynamic BEM's states, as `unsteady_pending`.
    pub inflow_pending: Vec<InflowState>,
}

/// What one step produced, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time [s].
    pub time_s: f64,
    /// Hub-height wind, longitudinal [m/s].
    pub hub_wind_m_s: f64,
    /// Rotor-averaged axial inflow relative to the moving blade nodes (AeroDyn `RtVAvgxh`) [m/s].
    pub rotor_avg_wind_m_s: f64,
    /// Aerodynamic thrust [N].
    pub thrust_n: f64,
    /// Aerodynamic torque [N m].
    pub aero_torque_n_m: f64,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Generator speed [rad/s].
    pub generator_speed_rad_s: f64,
    /// Blade pitch [rad].
    pub pitch_rad: f64,
    /// Generator torque [N m].
    pub generator_torque_n_m: f64,
    /// Electrical power [W].
    pub generator_power_w: f64,
    /// Tower-top fore-aft displacement [m].
    pub tower_top_m: f64,
    /// Tower-top fore-aft velocity [m/s].
    pub tower_top_velocity_m_s: f64,
    /// Tower-top fore-aft acceleration [m/s²].
    pub tower_top_acceleration_m_s2: f64,
    /// Azimuth of blade 1 [rad].
    pub azimuth_rad: f64,
    /// Tower-base fore-aft bending moment [N m].
    pub tower_base_moment_n_m: f64,
    /// Blade-1 root out-of-plane bending moment [N m].
    pub root_oop_moment_n_m: f64,
    /// Blade-1 tip out-of-plane deflection (ElastoDyn `OoPDefl1`) [m].
    pub blade_tip_deflection_m: f64,
}

/// Loads from one aerodynamic evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Loads {
    /// Thrust [N].
    pub thrust_n: f64,
    /// Torque [N m].
    pub torque_n_m: f64,
    /// Moment about the hub's lateral axis, positive pushing the rotor's top downwind [N m].
    pub tilt_moment_n_m: f64,
    /// Node-averaged axial inflow relative to the nodes, AeroDyn's `RtVAvgxh` [m/s].
    pub rotor_avg_wind_m_s: f64,
    /// Blade-root out-of-plane bending moments (aerodynamic) [N m].
    pub root_oop_moment_n_m: [f64; 3],
    /// Blade-root in-plane bending moments (aerodynamic) [N m].
    pub root_ip_moment_n_m: [f64; 3],
    /// Generalised aerodynamic forces on the blades' flap modes, `Σ N' φ Δs` [N].
    pub flap_force_n: [f64; 3],
}

impl Plant {
    /// Derive the plant from a turbine definition.
    pub fn new(turbine: &Turbine) -> Self {
        let tower = turbine
            .tower
            .fore_aft_mode(1, turbine.environment.gravity_m_s2);
        let n = turbine.drivetrain.gearbox_ratio;
        let tw = &turbine.tower;
        let l = tw.flexible_length_m();
        let ei0 = tw.fa_stiffness_n_m2.first().copied().unwrap_or(0.0) * tw.fa_stiffness_tuner[0];
        let base_moment_per_m = if l > 0.0 {
            ei0 * 2.0 * tw.fa_mode1_coefficients[0] / (l * l)
        } else {
            0.0
        };
        let elements = blade_elements(turbine);
        let flap = BladeFlapMode::of(turbine)
            .filter(|_| turbine.rotor.number_of_blades <= MAX_FLEXIBLE_BLADES);
        let r_hub = turbine.rotor.hub_radius_m;
        let span = turbine.rotor.rotor_radius_m - r_hub;
        let flap_shape = match (&flap, &turbine.rotor.blade_structure) {
            (Some(_), Some(b)) => elements
                .iter()
                .map(|e| {
                    shape(
                        &b.flap_mode1_coefficients,
                        ((e.radius_m - r_hub) / span).clamp(0.0, 1.0),
                    )
                    .0
                })
                .collect(),
            _ => vec![0.0; elements.len()],
        };
        let flap_twist = match &turbine.rotor.blade_structure {
            Some(b) => elements
                .iter()
                .map(|e| {
                    let x = ((e.radius_m - r_hub) / span).clamp(0.0, 1.0);
                    interp(&b.span_fraction, &b.structural_twist_rad, x)
                })
                .collect(),
            None => vec![0.0; elements.len()],
        };
        Plant {
            elements,
            polars: turbine.airfoils.clone(),
            geometry: rotor_geometry(turbine),
            options: BemOptions::default(),
            tower,
            forcing: TowerForcing::new(turbine),
            inertia_kg_m2: turbine.drivetrain.rotor_inertia_kg_m2
                + n * n * turbine.drivetrain.generator_inertia_hss_kg_m2,
            rotor_inertia_kg_m2: turbine.drivetrain.rotor_inertia_kg_m2,
            generator_lss_inertia_kg_m2: n * n * turbine.drivetrain.generator_inertia_hss_kg_m2,
            base_moment_per_m,
            blades: turbine.rotor.number_of_blades,
            cos_precone: turbine.rotor.precone_rad.cos(),
            sin_precone: turbine.rotor.precone_rad.sin(),
            cos_tilt: turbine.rotor.shaft_tilt_rad.cos(),
            sin_tilt: -turbine.rotor.shaft_tilt_rad.sin(),
            apex_x_m: turbine.rotor.overhang_m * turbine.rotor.shaft_tilt_rad.cos(),
            flap,
            flap_shape,
            flap_twist,
            speed_of_sound_m_s: turbine.unsteady_aero.map(|u| u.speed_of_sound_m_s),
            dynamic_inflow: turbine.dynamic_inflow,
            disk_radius_m: turbine.rotor.rotor_radius_m * turbine.rotor.precone_rad.cos(),
            turbine: turbine.clone(),
        }
    }

    /// Unsteady airfoil states the plant carries: elements × blades, 0 when the model is
    /// off.
    pub fn unsteady_len(&self) -> usize {
        if self.speed_of_sound_m_s.is_some() {
            self.elements.len() * self.blades
        } else {
            0
        }
    }

    /// Dynamic BEM states the plant carries: elements × blades, 0 when it is off.
    pub fn inflow_len(&self) -> usize {
        if self.dynamic_inflow.is_some() {
            self.elements.len() * self.blades
        } else {
            0
        }
    }

    /// Whether the drivetrain is torsionally flexible: a positive shaft stiffness and
    /// generator inertia in the turbine file.
    pub fn flexible_drivetrain(&self) -> bool {
        self.turbine.drivetrain.torsional_stiffness_n_m_per_rad > 0.0
            && self.generator_lss_inertia_kg_m2 > 0.0
    }

    /// Aerodynamic loads at a state, sampling `wind` at time `t`, with the quasi-steady
    /// polars and induction (the unsteady airfoil and dynamic BEM states are not used).
    pub fn loads(&self, wind: &dyn WindSource, t: f64, s: &PlantState) -> Loads {
        self.evaluate(wind, t, s, None, None)
    }

    /// Aerodynamic loads at a state, with the unsteady airfoil model and the dynamic BEM
    /// (those the turbine has; without either, as [`Plant::loads`]) stepped `dt` [s] from
    /// the states `s.unsteady` and `s.inflow`; the new states go to `next` (of
    /// [`Plant::unsteady_len`]) and `next_inflow` (of [`Plant::inflow_len`]).
    pub fn loads_unsteady(
        &self,
        wind: &dyn WindSource,
        t: f64,
        dt: f64,
        s: &PlantState,
        next: &mut [UaState],
        next_inflow: &mut [InflowState],
    ) -> Loads {
        self.evaluate(wind, t, s, Some((dt, next)), Some((dt, next_inflow)))
    }

    fn evaluate(
        &self,
        wind: &dyn WindSource,
        t: f64,
        s: &PlantState,
        mut unsteady: Option<(f64, &mut [UaState])>,
        inflow: Option<(f64, &mut [InflowState])>,
    ) -> Loads {
        let n_ua = self.unsteady_len();
        let speed_of_sound = self.speed_of_sound_m_s.unwrap_or(0.0);
        if n_ua == 0
            || s.unsteady.len() != n_ua
            || unsteady.as_ref().is_some_and(|(_, x)| x.len() != n_ua)
        {
            unsteady = None;
        }
        // The dynamic BEM's step and τ₁, from the disk averages of the last evaluation.
        let n_in = self.inflow_len();
        let mut inflow = match (inflow, &self.dynamic_inflow) {
            (Some((dt, next)), Some(d))
                if n_in > 0 && s.inflow.len() == n_in && next.len() == n_in =>
            {
                let (a, u) = s.inflow.iter().fold((0.0, 0.0), |(a, u), x| {
                    (a + x.axial_induction, u + x.normal_inflow_m_s)
                });
                let n = n_in as f64;
                Some((dt, d.tau1_s(a / n, u / n, self.disk_radius_m), next))
            }
            _ => None,
        };
        let r_tip = self.geometry.tip_radius_m;
        let rho = self.turbine.environment.air_density_kg_m3;
        let z_hub = self.turbine.rotor.hub_height_m;
        let r_hub = self.turbine.rotor.hub_radius_m;
        let (ct, st) = (self.cos_tilt, self.sin_tilt);
        let x_apex = self.apex_x_m + s.tower_top_m;
        let mut out = Loads::default();
        let mut nodes = 0usize;
        for b in 0..self.blades {
            let psi = s.azimuth_rad + 2.0 * PI * b as f64 / self.blades as f64;
            let (sp, cp) = psi.sin_cos();
            let (mut m_oop, mut m_ip, mut f_flap) = (0.0, 0.0, 0.0);
            let (eta, eta_dot) = if b < MAX_FLEXIBLE_BLADES {
                (s.blade_flap_m[b], s.blade_flap_velocity_m_s[b])
            } else {
                (0.0, 0.0)
            };
            for (k, ((el, &phi), &twist)) in self
                .elements
                .iter()
                .zip(&self.flap_shape)
                .zip(&self.flap_twist)
                .enumerate()
            {
                let r_plane = el.radius_m * self.cos_precone;
                // The flap mode moves the node along the chord's normal: downwind and,
                // turned by pitch and structural twist, in the direction of rotation.
                let (s_f, c_f) = (s.pitch_rad + twist).sin_cos();
                let r_axial = el.radius_m * self.sin_precone + c_f * phi * eta;
                let z_disc = r_plane * cp;
                let x = x_apex + r_axial * ct + z_disc * st;
                let z = z_hub - r_axial * st + z_disc * ct;
                let [u, v, w] = wind.velocity_at(t, x, -r_plane * sp, z);
                let v_n = (u - s.tower_top_velocity_m_s) * ct - w * st - c_f * phi * eta_dot;
                out.rotor_avg_wind_m_s += v_n;
                nodes += 1;
                let vx = v_n * self.cos_precone;
                let vy = s.rotor_speed_rad_s * r_plane + v * cp + w * sp + s_f * phi * eta_dot;
                let polar = &self.polars[el.airfoil.min(self.polars.len() - 1)];
                let mut l = element(
                    &self.geometry,
                    el,
                    polar,
                    vx,
                    vy,
                    s.pitch_rad,
                    rho,
                    &self.options,
                );
                if let Some((dt, tau1, next)) = inflow.as_mut() {
                    // The quasi-steady induced velocity filtered (AeroDyn's DBEMT); the loads
                    // at the filtered induction.
                    let e = b * self.elements.len() + k;
                    let quasi_steady = [-l.axial_induction * vx, l.tangential_induction * vy];
                    let span_ratio = (el.radius_m / r_tip).min(1.0);
                    let x = s.inflow[e].step(
                        quasi_steady,
                        *dt,
                        *tau1,
                        span_ratio,
                        l.axial_induction,
                        v_n,
                    );
                    next[e] = x;
                    let a = if vx != 0.0 {
                        -x.induced_m_s[0] / vx
                    } else {
                        0.0
                    };
                    let ap = if vy != 0.0 {
                        x.induced_m_s[1] / vy
                    } else {
                        0.0
                    };
                    l = element_with_induction(&l, el, polar, vx, vy, s.pitch_rad, rho, a, ap);
                }
                let (mut normal, mut tangential) = (
                    l.normal_force_per_length_n_m * el.span_m,
                    l.tangential_force_per_length_n_m * el.span_m,
                );
                if let (Some((dt, next)), Some(c)) = (unsteady.as_mut(), &polar.unsteady) {
                    // The induction from the static polars, the loads from the unsteady
                    // coefficients at the same inflow (AeroDyn's BEMT with UA).
                    let e = b * self.elements.len() + k;
                    let (co, state) = unsteady::step(
                        c,
                        polar,
                        el.chord_m,
                        speed_of_sound,
                        *dt,
                        &s.unsteady[e],
                        l.alpha_rad,
                        l.relative_speed_m_s,
                    );
                    next[e] = state;
                    let q = 0.5 * rho * el.chord_m * l.relative_speed_m_s.powi(2) * el.span_m;
                    let (sp_, cp_) = l.phi_rad.sin_cos();
                    normal = q * (co.cl * cp_ + co.cd * sp_);
                    tangential = q * (co.cl * sp_ - co.cd * cp_);
                }
                let axial = normal * self.cos_precone;
                out.thrust_n += axial;
                out.tilt_moment_n_m += axial * z_disc;
                out.torque_n_m += tangential * r_plane;
                m_oop += normal * (el.radius_m - r_hub);
                m_ip += tangential * (el.radius_m - r_hub);
                f_flap += (normal * c_f + tangential * s_f) * phi;
            }
            if b < 3 {
                out.root_oop_moment_n_m[b] = m_oop;
                out.root_ip_moment_n_m[b] = m_ip;
                out.flap_force_n[b] = f_flap;
            }
        }
        out.rotor_avg_wind_m_s /= nodes.max(1) as f64;
        out
    }

    /// The rotor's inertia at the blades' flap deflections `J_r(0) + Σ_b ΔJ_b(η_b)` [kg m²]
    /// and the Coriolis torque of their flap rates, `Ω Σ_b J_b'(η_b) η̇_b` [N m]
    /// ([`super::blade_mode`]); rigid blades: `J_r(0)` and 0.
    pub fn flap_inertia(&self, s: &PlantState) -> (f64, f64) {
        let Some(f) = &self.flap else {
            return (self.rotor_inertia_kg_m2, 0.0);
        };
        let blades = self.blades.min(MAX_FLEXIBLE_BLADES);
        let (mut inertia, mut slope_rate) = (self.rotor_inertia_kg_m2, 0.0);
        let rates = &s.blade_flap_velocity_m_s;
        for (&eta, &rate) in s.blade_flap_m.iter().zip(rates).take(blades) {
            inertia += f.inertia_change_kg_m2(eta);
            slope_rate += f.inertia_slope_kg_m(eta) * rate;
        }
        (inertia, s.rotor_speed_rad_s * slope_rate)
    }

    /// The in-plane inertia coupling `M(β)` of the flap mode at the state's pitch [kg m]
    /// ([`BladeFlapMode::inplane_moment_kg_m`]); rigid blades: 0.
    pub fn inplane_moment(&self, s: &PlantState) -> f64 {
        self.flap
            .as_ref()
            .map_or(0.0, |f| f.inplane_moment_kg_m(s.pitch_rad))
    }

    /// Sets the blades' flap deflections to their static equilibrium under the loads at
    /// the state's time (a few fixed-point passes), at rest: a start without a flap
    /// transient (nothing to do for rigid blades); sizes the unsteady airfoil states, not
    /// started (their first evaluation gives the static polars).
    pub fn settle_blades(&self, wind: &dyn WindSource, s: &mut PlantState) {
        s.unsteady = vec![UaState::default(); self.unsteady_len()];
        s.unsteady_pending.clone_from(&s.unsteady);
        s.inflow = vec![InflowState::default(); self.inflow_len()];
        s.inflow_pending.clone_from(&s.inflow);
        let Some(f) = &self.flap else {
            return;
        };
        let w2 = s.rotor_speed_rad_s * s.rotor_speed_rad_s;
        let k = f.stiffness_n_m + w2 * f.centrifugal_stiffness_kg;
        s.blade_flap_velocity_m_s = [0.0; 3];
        for _ in 0..4 {
            let loads = self.loads(wind, s.time_s, s);
            for b in 0..self.blades.min(MAX_FLEXIBLE_BLADES) {
                s.blade_flap_m[b] = (loads.flap_force_n[b] + w2 * f.centrifugal_load_kg_m) / k;
            }
        }
    }

    /// The loads at the start of a step and what the controller measures then; the
    /// unsteady airfoil states the step leads to wait in `s.unsteady_pending` for
    /// [`Plant::advance`].
    pub fn measure(
        &self,
        wind: &dyn WindSource,
        dt: f64,
        s: &mut PlantState,
    ) -> (Loads, Measurements) {
        let t = s.time_s;
        let mut pending = std::mem::take(&mut s.unsteady_pending);
        let mut inflow = std::mem::take(&mut s.inflow_pending);
        let loads = self.loads_unsteady(wind, t, dt, s, &mut pending, &mut inflow);
        s.unsteady_pending = pending;
        s.inflow_pending = inflow;
        let n = self.turbine.drivetrain.gearbox_ratio;
        let w_gen = s.generator_lss_speed_rad_s * n;
        let m = Measurements {
            time_s: t,
            dt_s: dt,
            generator_speed_rad_s: w_gen,
            rotor_speed_rad_s: s.rotor_speed_rad_s,
            pitch_rad: [s.pitch_rad; 3],
            generator_torque_n_m: s.generator_torque_n_m,
            electrical_power_w: s.generator_torque_n_m
                * w_gen
                * self.turbine.drivetrain.generator_efficiency,
            aero_torque_n_m: loads.torque_n_m,
            hub_wind_m_s: wind.hub_speed(t),
            tower_top_m: s.tower_top_m,
            tower_top_acceleration_m_s2: s.tower_top_acceleration_m_s2,
            tower_base_moment_n_m: self.base_moment_per_m * s.tower_top_m,
            azimuth_rad: s.azimuth_rad.rem_euclid(2.0 * PI),
            thrust_n: loads.thrust_n,
            root_oop_moment_n_m: loads.root_oop_moment_n_m,
            root_ip_moment_n_m: loads.root_ip_moment_n_m,
        };
        (loads, m)
    }

    /// Applies the controller's demands through the actuators and advances the state by
    /// `dt` [s]; returns the sample at the start of the step (with the torque applied).
    pub fn advance(
        &self,
        dt: f64,
        s: &mut PlantState,
        loads: &Loads,
        m: &Measurements,
        cmd: &Commands,
        act: &Actuators,
    ) -> Sample {
        let t = s.time_s;
        let n = self.turbine.drivetrain.gearbox_ratio;
        let eta_gb = self.turbine.drivetrain.gearbox_efficiency;
        s.generator_torque_n_m =
            act.torque_step(dt, s.generator_torque_n_m, cmd.generator_torque_n_m);
        let q_gen = s.generator_torque_n_m;
        let w_gen = m.generator_speed_rad_s;
        let tm = &self.tower;
        let tower_force = self
            .forcing
            .generalised_force_n(loads.thrust_n, loads.tilt_moment_n_m)
            - tm.damping_n_s_m() * s.tower_top_velocity_m_s
            - tm.stiffness_n_m() * s.tower_top_m;
        // The rotor side: its inertia, the flap's Coriolis torque, the shaft.
        let dd = &self.turbine.drivetrain;
        let flexible = self.flexible_drivetrain();
        let q_hss_on_lss = n * q_gen / eta_gb;
        let q_shaft = dd.torsional_stiffness_n_m_per_rad * s.drivetrain_twist_rad
            + dd.torsional_damping_n_m_s_per_rad
                * (s.rotor_speed_rad_s - s.generator_lss_speed_rad_s);
        let (rotor_inertia, coriolis) = self.flap_inertia(s);
        let generator_side = if flexible {
            0.0
        } else {
            self.generator_lss_inertia_kg_m2
        };
        let inertia = rotor_inertia + generator_side;
        let external = loads.torque_n_m - if flexible { q_shaft } else { q_hss_on_lss };
        let mut flap_acc = [0.0; 3];
        let acc = match &self.flap {
            None => tower_force / tm.generalised_mass_kg,
            Some(f) => {
                // Tower, flap and rotor coupled through the mass matrix (module docs).
                let w2 = s.rotor_speed_rad_s * s.rotor_speed_rad_s;
                let k = f.stiffness_n_m + w2 * f.centrifugal_stiffness_kg;
                let mu = self.forcing.thrust_factor * f.first_moment_kg;
                let m = f.generalised_mass_kg;
                let ip = f.inplane_moment_kg_m(s.pitch_rad);
                let blades = self.blades.min(MAX_FLEXIBLE_BLADES) as f64;
                let mut blade_force = [0.0; 3];
                for (b, fb) in blade_force.iter_mut().enumerate().take(self.blades) {
                    *fb = loads.flap_force_n[b] + w2 * f.centrifugal_load_kg_m
                        - f.damping_n_s_m * s.blade_flap_velocity_m_s[b]
                        - k * s.blade_flap_m[b];
                }
                let sum: f64 = blade_force.iter().sum();
                let (a11, a12, a22) = (
                    tm.generalised_mass_kg - blades * mu * mu / m,
                    -blades * mu * ip / m,
                    inertia - blades * ip * ip / m,
                );
                let rotor_torque = external - coriolis;
                let (b1, b2) = (tower_force - mu / m * sum, rotor_torque - ip / m * sum);
                let det = a11 * a22 - a12 * a12;
                let acc = (b1 * a22 - a12 * b2) / det;
                let rotor_acc = (a11 * b2 - a12 * b1) / det;
                for (a, fb) in flap_acc.iter_mut().zip(&blade_force).take(self.blades) {
                    *a = (fb - mu * acc - ip * rotor_acc) / m;
                }
                acc
            }
        };
        // The rotor side's angular momentum at the start of the step (module docs).
        let momentum = inertia * s.rotor_speed_rad_s
            + self.inplane_moment(s) * s.blade_flap_velocity_m_s.iter().sum::<f64>();
        let sample = Sample {
            time_s: t,
            hub_wind_m_s: m.hub_wind_m_s,
            rotor_avg_wind_m_s: loads.rotor_avg_wind_m_s,
            thrust_n: loads.thrust_n,
            aero_torque_n_m: loads.torque_n_m,
            rotor_speed_rad_s: s.rotor_speed_rad_s,
            generator_speed_rad_s: w_gen,
            pitch_rad: s.pitch_rad,
            generator_torque_n_m: q_gen,
            generator_power_w: q_gen * w_gen * self.turbine.drivetrain.generator_efficiency,
            tower_top_m: s.tower_top_m,
            tower_top_velocity_m_s: s.tower_top_velocity_m_s,
            tower_top_acceleration_m_s2: acc,
            azimuth_rad: m.azimuth_rad,
            tower_base_moment_n_m: self.base_moment_per_m * s.tower_top_m,
            root_oop_moment_n_m: loads.root_oop_moment_n_m[0],
            blade_tip_deflection_m: s.blade_flap_m[0],
        };
        // Semi-implicit Euler.
        s.tower_top_acceleration_m_s2 = acc;
        s.tower_top_velocity_m_s += dt * acc;
        s.tower_top_m += dt * s.tower_top_velocity_m_s;
        for ((eta, eta_dot), a) in s
            .blade_flap_m
            .iter_mut()
            .zip(s.blade_flap_velocity_m_s.iter_mut())
            .zip(flap_acc)
        {
            *eta_dot += dt * a;
            *eta += dt * *eta_dot;
        }
        // The rotor's speed from its angular momentum, advanced by the external torques and
        // shared out at the new deflections: the flap's Coriolis and in-plane terms keep it
        // exactly (the mass matrix's Ω̇ above only drives the flap equations).
        let new_inertia = self.flap_inertia(s).0 + generator_side;
        let new_speed = (momentum + dt * external
            - self.inplane_moment(s) * s.blade_flap_velocity_m_s.iter().sum::<f64>())
            / new_inertia;
        s.rotor_speed_rad_s = new_speed.max(0.0);
        if flexible {
            // Two inertias joined by the shaft's spring and damper (ElastoDyn's DrTr DOF).
            let gen_dot = (q_shaft - q_hss_on_lss) / self.generator_lss_inertia_kg_m2;
            s.generator_lss_speed_rad_s = (s.generator_lss_speed_rad_s + dt * gen_dot).max(0.0);
            s.drivetrain_twist_rad += dt * (s.rotor_speed_rad_s - s.generator_lss_speed_rad_s);
        } else {
            s.generator_lss_speed_rad_s = s.rotor_speed_rad_s;
        }
        s.azimuth_rad = (s.azimuth_rad + dt * s.rotor_speed_rad_s).rem_euclid(2.0 * PI);
        s.pitch_rad = act.pitch_step(dt, s.pitch_rad, cmd.collective_pitch_rad());
        s.time_s = t + dt;
        if s.unsteady.len() == s.unsteady_pending.len() {
            std::mem::swap(&mut s.unsteady, &mut s.unsteady_pending);
        }
        if s.inflow.len() == s.inflow_pending.len() {
            std::mem::swap(&mut s.inflow, &mut s.inflow_pending);
        }
        sample
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With the unsteady airfoil model off, the loads are the quasi-steady BEM's, bit for
    /// bit; on, its first evaluation gives them too (it starts at the static polars; to
    /// rounding), and
    /// then, held at the same state in a steady wind, it settles where the 5 MW's DU
    /// airfoils lie above the attached line `C_nα (α − α₀)`: less torque and thrust.
    #[test]
    fn unsteady_airfoils_start_at_the_quasi_steady_loads_and_settle_below() {
        use crate::aero::unsteady::UnsteadyAero;
        use crate::wind::uniform::UniformWind;
        let mut t = Turbine::builtin("nrel-5mw").unwrap();
        t.unsteady_aero = None;
        t.dynamic_inflow = None;
        let wind = UniformWind::constant(13.0).unwrap();
        let mut s = crate::sim::steady::steady_start(&t, 13.0).unwrap();
        let off = Plant::new(&t);
        off.settle_blades(&wind, &mut s);
        assert!(s.unsteady.is_empty());
        let quasi = off.loads(&wind, 0.0, &s);
        let (mut none, mut no_inflow) = (Vec::new(), Vec::new());
        assert_eq!(
            off.loads_unsteady(&wind, 0.0, 0.0125, &s, &mut none, &mut no_inflow),
            quasi
        );
        t.unsteady_aero = Some(UnsteadyAero {
            ua_mod: 3,
            speed_of_sound_m_s: 335.0,
        });
        let on = Plant::new(&t);
        let mut u = s.clone();
        on.settle_blades(&wind, &mut u);
        assert_eq!(u.unsteady.len(), on.unsteady_len());
        let mut next = u.unsteady.clone();
        let first = on.loads_unsteady(&wind, 0.0, 0.0125, &u, &mut next, &mut no_inflow);
        // The same coefficients; the loads recomputed from them round differently.
        assert!((first.torque_n_m / quasi.torque_n_m - 1.0).abs() < 1e-12);
        assert!((first.thrust_n / quasi.thrust_n - 1.0).abs() < 1e-12);
        let mut settled = quasi;
        for _ in 0..400 {
            settled = on.loads_unsteady(&wind, 0.0, 0.0125, &u, &mut next, &mut no_inflow);
            std::mem::swap(&mut u.unsteady, &mut next);
        }
        let (dq, dt) = (
            settled.torque_n_m / quasi.torque_n_m - 1.0,
            settled.thrust_n / quasi.thrust_n - 1.0,
        );
        eprintln!(
            "steady UA_Mod 3 against the static polars at 13 m/s: torque {dq:+.4}, thrust {dt:+.4}"
        );
        assert!(dq < -0.01 && dt < -0.01, "torque {dq}, thrust {dt}");
    }

    /// The dynamic BEM starts at the quasi-steady loads and stays there in a held state;
    /// after a step in pitch the induction lags, so the loads first overshoot the new
    /// quasi-steady ones (the thrust drops further) and then settle on them.
    #[test]
    fn the_dynamic_bem_overshoots_a_pitch_step_and_settles_quasi_steady() {
        use crate::wind::uniform::UniformWind;
        let mut t = Turbine::builtin("nrel-5mw").unwrap();
        t.unsteady_aero = None;
        t.dynamic_inflow = Some(DynamicInflow {
            dbemt_mod: 2,
            tau1_const_s: 4.0,
        });
        let p = Plant::new(&t);
        let wind = UniformWind::constant(13.0).unwrap();
        let mut s = crate::sim::steady::steady_start(&t, 13.0).unwrap();
        p.settle_blades(&wind, &mut s);
        assert_eq!(s.inflow.len(), p.inflow_len());
        let dt = 0.0125;
        let eval = |s: &mut PlantState| {
            let mut next = std::mem::take(&mut s.inflow_pending);
            let l = p.loads_unsteady(&wind, 0.0, dt, s, &mut [], &mut next);
            std::mem::swap(&mut s.inflow, &mut next);
            s.inflow_pending = next;
            l
        };
        let quasi = p.loads(&wind, 0.0, &s);
        let first = eval(&mut s);
        assert!((first.thrust_n / quasi.thrust_n - 1.0).abs() < 1e-9);
        assert!((eval(&mut s).torque_n_m / quasi.torque_n_m - 1.0).abs() < 1e-9);
        s.pitch_rad += 1f64.to_radians();
        let new_quasi = p.loads(&wind, 0.0, &s);
        let after = eval(&mut s);
        let overshoot =
            (after.thrust_n - new_quasi.thrust_n) / (new_quasi.thrust_n - quasi.thrust_n);
        eprintln!(
            "thrust after a 1° pitch step: overshoot {overshoot:.3} of the quasi-steady change"
        );
        assert!(overshoot > 0.1, "{overshoot}");
        let mut settled = after;
        for _ in 0..4800 {
            settled = eval(&mut s);
        }
        assert!((settled.thrust_n / new_quasi.thrust_n - 1.0).abs() < 1e-4);
    }

    /// With no torque on the rotor, the blades' flap oscillation trades rotor speed
    /// against inertia and the angular momentum `J_r(η) Ω_r + J_g Ω_g` stays as it was
    /// (without the Coriolis torque it would follow the deflection instead).
    #[test]
    fn flap_motion_keeps_the_angular_momentum() {
        let t = Turbine::builtin("nrel-5mw").unwrap();
        let p = Plant::new(&t);
        let f = p.flap.expect("the 5 MW turbine file has a blade structure");
        let mut s = PlantState {
            time_s: 0.0,
            azimuth_rad: 0.0,
            rotor_speed_rad_s: 1.2,
            generator_lss_speed_rad_s: 1.2,
            drivetrain_twist_rad: 0.0,
            tower_top_m: 0.0,
            tower_top_velocity_m_s: 0.0,
            tower_top_acceleration_m_s2: 0.0,
            pitch_rad: 0.1,
            generator_torque_n_m: 0.0,
            blade_flap_m: [4.0, 3.0, 2.0],
            blade_flap_velocity_m_s: [0.0; 3],
            unsteady: Vec::new(),
            unsteady_pending: Vec::new(),
            inflow: Vec::new(),
            inflow_pending: Vec::new(),
        };
        let ip = f.inplane_moment_kg_m(s.pitch_rad);
        let momentum = |s: &PlantState| {
            p.flap_inertia(s).0 * s.rotor_speed_rad_s
                + ip * s.blade_flap_velocity_m_s.iter().sum::<f64>()
                + p.generator_lss_inertia_kg_m2 * s.generator_lss_speed_rad_s
        };
        let start = momentum(&s);
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        let mut drift = 0.0f64;
        let act = Actuators::direct();
        let cmd = Commands {
            pitch_rad: [0.1; 3],
            generator_torque_n_m: 0.0,
        };
        for _ in 0..1600 {
            let m = Measurements::default();
            p.advance(0.0125, &mut s, &Loads::default(), &m, &cmd, &act);
            lo = lo.min(s.rotor_speed_rad_s);
            hi = hi.max(s.rotor_speed_rad_s);
            drift = drift.max((momentum(&s) / start - 1.0).abs());
        }
        eprintln!(
            "flap: ΔJ(3 m) = {:.4e} kg m², J' (3 m) = {:.4e} kg m; rotor speed {lo:.6}..{hi:.6} rad/s; momentum drift {drift:.2e}",
            f.inertia_change_kg_m2(3.0),
            f.inertia_slope_kg_m(3.0)
        );
        assert!(
            hi - lo > 1e-4,
            "the rotor speed should follow the flap motion"
        );
        assert!(drift < 1e-9, "angular momentum drifted by {drift}");
    }
}
