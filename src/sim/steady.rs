//! Steady operating points: rotor speed, pitch, thrust and tower-top deflection
//! against a uniform wind speed, from the BEM rotor coefficients and the controller's
//! static torque law.
//!
//! Below rated, Ω balances `Q_aero(Ω) = N Q_gen(N Ω) / η_gb` at fine pitch; once that
//! Ω exceeds rated, Ω is rated and the pitch balances the rated torque. The thrust is
//! `½ρπR²Ct v²` and the deflection `Q / K` of the tower mode, with the generalised force
//! `Q` of [`super::tower_forcing`] (thrust above the tower top and the rotor and nacelle
//! weights; no aerodynamic tilt moment in uniform wind).

use crate::aero::bem::BemOptions;
use crate::aero::error::AeroError;
use crate::aero::rotor::RotorModel;
use crate::aero::turbine::Turbine;
use std::f64::consts::PI;

use super::controller::Controller;
use super::plant::PlantState;

/// One steady operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Wind speed [m/s].
    pub wind_m_s: f64,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Blade pitch [rad].
    pub pitch_rad: f64,
    /// Aerodynamic thrust [N].
    pub thrust_n: f64,
    /// Aerodynamic power [W].
    pub power_w: f64,
    /// Tower-top deflection [m].
    pub tower_top_m: f64,
}

fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let flo = f(lo);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The steady operating point at uniform wind `v` [m/s].
pub fn operating_point(turbine: &Turbine, v: f64) -> Result<OperatingPoint, AeroError> {
    let model = RotorModel::new(turbine, BemOptions::default());
    let rho = turbine.environment.air_density_kg_m3;
    let r = turbine.rotor.rotor_radius_m;
    let n = turbine.drivetrain.gearbox_ratio;
    let eta = turbine.drivetrain.gearbox_efficiency;
    let op = &turbine.operation;
    let ctrl = Controller::new(turbine, op.rated_rotor_speed_rad_s * n, op.fine_pitch_rad);
    let aero_q = |w: f64, pitch: f64| -> f64 {
        let tsr = w * r / v;
        model
            .coefficients(tsr, pitch)
            .map(|c| 0.5 * rho * PI * r.powi(3) * c.cq * v * v)
            .unwrap_or(f64::NAN)
    };
    let fine = op.fine_pitch_rad;
    let w_max = op.rated_rotor_speed_rad_s;
    let w_min = op.min_rotor_speed_rad_s.max(0.05 * w_max);
    let residual = |w: f64| aero_q(w, fine) - n * ctrl.torque_law(w * n, fine) / eta;
    let (w, pitch) = if residual(w_max) > 0.0 {
        // Above rated: rated speed, pitch to shed the excess torque.
        let q_rated = n * ctrl.torque_law(w_max * n, fine + 0.1) / eta;
        let p = bisect(fine, turbine.pitch_controller.max_pitch_rad, |p| {
            aero_q(w_max, p) - q_rated
        });
        (w_max, p)
    } else if residual(w_min) < 0.0 {
        (w_min, fine)
    } else {
        (bisect(w_min, w_max, residual), fine)
    };
    let c = model.coefficients(w * r / v, pitch)?;
    let thrust = 0.5 * rho * PI * r * r * c.ct * v * v;
    let k = turbine
        .tower
        .fore_aft_mode(1, turbine.environment.gravity_m_s2)
        .stiffness_n_m();
    let q = super::tower_forcing::TowerForcing::new(turbine).generalised_force_n(thrust, 0.0);
    Ok(OperatingPoint {
        wind_m_s: v,
        rotor_speed_rad_s: w,
        pitch_rad: pitch,
        thrust_n: thrust,
        power_w: 0.5 * rho * PI * r * r * c.cp * v.powi(3),
        tower_top_m: q / k,
    })
}

/// The steady start at wind speed `v` [m/s]: rotor speed, pitch and tower deflection of
/// the operating point, and the generator torque that balances its aerodynamic torque.
pub fn steady_start(turbine: &Turbine, v: f64) -> Result<PlantState, AeroError> {
    let op = operating_point(turbine, v)?;
    let n = turbine.drivetrain.gearbox_ratio;
    let eta = turbine.drivetrain.gearbox_efficiency;
    let aero_torque = op.power_w / op.rotor_speed_rad_s.max(1e-6);
    let k = turbine.drivetrain.torsional_stiffness_n_m_per_rad;
    Ok(PlantState {
        time_s: 0.0,
        azimuth_rad: 0.0,
        rotor_speed_rad_s: op.rotor_speed_rad_s,
        generator_lss_speed_rad_s: op.rotor_speed_rad_s,
        // The steady shaft carries the aerodynamic torque.
        drivetrain_twist_rad: if k > 0.0 { aero_torque / k } else { 0.0 },
        tower_top_m: op.tower_top_m,
        tower_top_velocity_m_s: 0.0,
        tower_top_acceleration_m_s2: 0.0,
        pitch_rad: op.pitch_rad,
        generator_torque_n_m: aero_torque * eta / n,
        // Settled in the wind by `Plant::settle_blades`.
        blade_flap_m: [0.0; 3],
        blade_flap_velocity_m_s: [0.0; 3],
        unsteady: Vec::new(),
        unsteady_pending: Vec::new(),
        inflow: Vec::new(),
        inflow_pending: Vec::new(),
    })
}
