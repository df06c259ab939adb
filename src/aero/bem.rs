//! Blade-element momentum theory for one blade element, after Moriarty and Hansen (AeroDyn
//! theory manual, NREL/TP-500-36881, 2005), solved as Ning's (Wind Energy, 2014) residual in
//! the inflow angle φ with a bracketed root finder, so it always converges.
//!
//! With axial inflow `Vx`, tangential inflow `Vy` (ωr), local speed ratio `λr = Vy/Vx`,
//! local solidity `σ' = B c / (2π r)`, twist θ and pitch β:
//!
//! ```text
//! α   = φ − (θ + β)
//! cn  = Cl cos φ + Cd sin φ          ct = Cl sin φ − Cd cos φ   (Cd dropped in the induction
//!                                                                 terms unless the drag toggles)
//! F   = Ftip Fhub,  Ftip = 2/π acos exp(−B (R − r) / (2 r |sin φ|)),
//!                   Fhub = 2/π acos exp(−B (r − Rhub) / (2 Rhub |sin φ|))
//! k   = σ' cn / (4 F sin²φ)          k' = σ' ct / (4 F sin φ cos φ)
//! a   = k / (1 + k)                           k ≤ 2/3 (momentum, a ≤ 0.4)
//!     = (g1 − √g2) / g3                       k > 2/3 (Buhl's high-induction correction)
//!       g1 = 2Fk − (10/9 − F), g2 = 2Fk − F(4/3 − F), g3 = 2Fk − (25/9 − 2F)
//!     = k / (k − 1) (k > 1), else 0           φ < 0 (propeller brake)
//! a'  = k' / (1 − k')
//! R(φ) = sin φ / (1 − a) − cos φ (1 − k') / λr          φ > 0
//!      = sin φ (1 − k) − cos φ (1 − k') / λr            φ < 0
//! ```
//!
//! The root is bracketed in (0, π/2] first; if R has no sign change there, in [−π/4, 0),
//! then in (π/2, π), as Ning does, and found with Brent's method. Loads per unit blade
//! length with `W² = (Vx (1 − a))² + (Vy (1 + a'))²`:
//! `N' = ½ ρ W² c cn`, `T' = ½ ρ W² c ct` (full Cl, Cd).
//!
//! Where F vanishes (an element exactly at the hub or tip radius) the loads are zero, the
//! limit of the Prandtl model. Without rotation or without axial flow (`Vx ≤ 0` or `Vy ≤ 0`)
//! there is no momentum balance: the element takes the geometric inflow with no induction
//! and reports `converged = false`.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use super::polar::Polar;
use super::turbine::Turbine;

/// How the rotor model ([`super::rotor::RotorModel`]) reads the airfoil polars. The element
/// solve ([`element`]) uses whatever polar it is handed, linearly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PolarInterpolation {
    /// Linear in α between the table rows (AeroDyn's `InterpOrd = 1`; the simulator's way).
    Linear,
    /// Dierckx smoothing splines of Cl and Cd ([`Polar::smoothed`]), CCBlade's `CCAirfoil`.
    SmoothingSpline {
        /// Residual budget for Cl: sum of squared residuals over the table rows [1].
        cl_smoothing: f64,
        /// Residual budget for Cd [1].
        cd_smoothing: f64,
    },
}

/// CCBlade's Cl smoothing as ROSCO's published tables used it (WISDEM 3.x `CCAirfoil`:
/// `RectBivariateSpline(..., s=0.1)` over the one-Reynolds-number table duplicated into two
/// identical columns, which is the univariate budget 0.1 / 2) [1].
pub const CCBLADE_CL_SMOOTHING: f64 = 0.05;
/// CCBlade's Cd smoothing (`s=0.001` over the two duplicated columns) [1].
pub const CCBLADE_CD_SMOOTHING: f64 = 0.0005;

/// BEM switches (AeroDyn's `TipLoss`, `HubLoss`, `TanInd`, `AIDrag`, `TIDrag`) and solver
/// settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BemOptions {
    /// Prandtl tip loss.
    pub tip_loss: bool,
    /// Prandtl hub loss.
    pub hub_loss: bool,
    /// Tangential induction (wake rotation).
    pub tangential_induction: bool,
    /// Drag in the axial-induction calculation.
    pub drag_in_axial_induction: bool,
    /// Drag in the tangential-induction calculation.
    pub drag_in_tangential_induction: bool,
    /// Buhl's high-induction (Glauert) correction; off gives pure momentum theory.
    pub high_induction_correction: bool,
    /// Rotor level: account for precone (inflow `V cos(precone)`, in-plane radius
    /// `r cos(precone)`, thrust `N' cos(precone)`).
    pub include_precone: bool,
    /// Rotor level: account for shaft tilt (axial inflow `V cos(tilt)`, plus the azimuth-
    /// varying terms when `azimuth_sectors > 1`).
    pub include_tilt: bool,
    /// Rotor level: number of azimuth positions averaged (1: one azimuth-averaged inflow).
    pub azimuth_sectors: usize,
    /// Rotor level: power-law wind shear exponent about hub height (0: uniform).
    pub shear_exponent: f64,
    /// Rotor level: reference height of the shear law [m]; `None`: the turbine's hub height.
    pub shear_reference_height_m: Option<f64>,
    /// Rotor level: normalise Cp, Ct, Cq with the coned radius `R cos(precone)` (CCBlade's
    /// `rotorR`; `R cos(precone) + prebend_tip sin(precone)` with [`BemOptions::precurve`])
    /// instead of `R`; λ = ωR/V keeps the blade-tip radius either way.
    pub coned_reference_radius: bool,
    /// Rotor level: account for the blades' prebend ([`super::turbine::BladeStation::prebend_m`])
    /// as CCBlade's `precurve`: each station's position, its in-plane radius (the torque arm
    /// and rotational speed), its local cone angle (inflow and thrust) and arc-length weights
    /// follow the curved blade; the loss factors and solidity keep the radius along the pitch
    /// axis. Off: a straight blade whatever the stations say (AeroDyn's BEM as the simulator
    /// runs it).
    pub precurve: bool,
    /// Rotor level: how the polars are read.
    pub polar_interpolation: PolarInterpolation,
    /// Root-finder tolerance on φ [rad].
    pub tolerance_rad: f64,
    /// Root-finder iteration limit.
    pub max_iterations: usize,
}

impl Default for BemOptions {
    /// CCBlade's defaults: all losses and induction terms on, drag in both induction terms,
    /// precone and tilt accounted for; uniform inflow, one azimuth-averaged evaluation.
    fn default() -> Self {
        BemOptions {
            tip_loss: true,
            hub_loss: true,
            tangential_induction: true,
            drag_in_axial_induction: true,
            drag_in_tangential_induction: true,
            high_induction_correction: true,
            include_precone: true,
            include_tilt: true,
            azimuth_sectors: 1,
            shear_exponent: 0.0,
            shear_reference_height_m: None,
            coned_reference_radius: false,
            precurve: false,
            polar_interpolation: PolarInterpolation::Linear,
            tolerance_rad: 1e-10,
            max_iterations: 100,
        }
    }
}

impl BemOptions {
    /// The settings with which the ROSCO toolbox makes its published `Cp_Ct_Cq` tables
    /// (`turbine.py`, `load_blade_info` and `load_from_ccblade`, running WISDEM's CCBlade):
    /// all losses, wake rotation and drag on; precone and tilt from ElastoDyn; 8 azimuth
    /// sectors; shear exponent 0.2 (hard-coded there) about `TowerHt + Twr2Shft` (not the
    /// true hub height); coefficients normalised with `R cos(precone)`; polars smoothed as
    /// CCBlade's `CCAirfoil` does ([`CCBLADE_CL_SMOOTHING`], [`CCBLADE_CD_SMOOTHING`]).
    /// Straight blades ([`BemOptions::precurve`] off): the toolbox builds its `CCBlade` without
    /// `precurve` (`load_blade_info`, in the January 2022 release that wrote the IEA-15 table
    /// as in ROSCO 2.10), so its tables of prebent blades are of straight ones; turning the
    /// prebend on moves the IEA-15's and IEA-3.4's peak Cp 0.7 % further from the published
    /// tables (docs/validation.md). `BemOptions { precurve: true, ..rosco_ccblade(t) }` is
    /// CCBlade with the blade's curvature, as WISDEM runs it.
    ///
    /// Use it to compare with ROSCO's tables; the simulator and the default rotor table use
    /// [`BemOptions::default`] (uniform inflow, linear polars, as AeroDyn reads them).
    pub fn rosco_ccblade(turbine: &Turbine) -> Self {
        BemOptions {
            azimuth_sectors: 8,
            shear_exponent: 0.2,
            shear_reference_height_m: Some(
                turbine.tower.tower_height_m + turbine.tower.tower_top_to_shaft_m,
            ),
            coned_reference_radius: true,
            precurve: false,
            polar_interpolation: PolarInterpolation::SmoothingSpline {
                cl_smoothing: CCBLADE_CL_SMOOTHING,
                cd_smoothing: CCBLADE_CD_SMOOTHING,
            },
            ..BemOptions::default()
        }
    }
}

/// What an element needs to know of the rotor: blade count and the loss radii.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorGeometry {
    /// Number of blades [1].
    pub number_of_blades: f64,
    /// Tip radius along the blade [m].
    pub tip_radius_m: f64,
    /// Hub radius along the blade [m].
    pub hub_radius_m: f64,
}

/// One blade element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeElement {
    /// Distance from the rotor apex along the blade [m].
    pub radius_m: f64,
    /// Chord [m].
    pub chord_m: f64,
    /// Twist, positive towards feather [rad].
    pub twist_rad: f64,
    /// Airfoil index into the turbine's polars.
    pub airfoil: usize,
    /// Length of blade this element stands for (trapezoidal weight) [m].
    pub span_m: f64,
}

/// Result of one element solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ElementLoads {
    /// Force normal to the rotor plane (downwind positive) per blade length [N/m].
    pub normal_force_per_length_n_m: f64,
    /// Force in the rotor plane in the direction of rotation (driving) per blade length [N/m].
    pub tangential_force_per_length_n_m: f64,
    /// Inflow angle [rad].
    pub phi_rad: f64,
    /// Angle of attack [rad].
    pub alpha_rad: f64,
    /// Axial induction factor a [1].
    pub axial_induction: f64,
    /// Tangential induction factor a' [1].
    pub tangential_induction: f64,
    /// Lift coefficient [1].
    pub cl: f64,
    /// Drag coefficient [1].
    pub cd: f64,
    /// Relative speed W [m/s].
    pub relative_speed_m_s: f64,
    /// Combined Prandtl loss factor F [1].
    pub loss_factor: f64,
    /// Whether a momentum solution was found (false: geometric inflow, no induction).
    pub converged: bool,
}

/// Prandtl tip and hub loss at inflow angle φ.
#[inline]
fn loss(rotor: &RotorGeometry, r: f64, sphi: f64, opts: &BemOptions) -> f64 {
    let b = rotor.number_of_blades;
    let s = sphi.abs().max(1e-12);
    let mut f = 1.0;
    if opts.tip_loss {
        let x = 0.5 * b * (rotor.tip_radius_m - r) / (r * s);
        f *= 2.0 / PI * (-x.max(0.0)).exp().min(1.0).acos();
    }
    if opts.hub_loss && rotor.hub_radius_m > 0.0 {
        let x = 0.5 * b * (r - rotor.hub_radius_m) / (rotor.hub_radius_m * s);
        f *= 2.0 / PI * (-x.max(0.0)).exp().min(1.0).acos();
    }
    f
}

/// Induction factors and residual at φ.
struct Eval {
    residual: f64,
    a: f64,
    ap: f64,
    f: f64,
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn evaluate(
    rotor: &RotorGeometry,
    el: &BladeElement,
    polar: &Polar,
    theta: f64,
    lambda_r: f64,
    sigma_p: f64,
    phi: f64,
    opts: &BemOptions,
) -> Eval {
    let (sphi, cphi) = phi.sin_cos();
    let c = polar.coefficients(phi - theta);
    let cd_a = if opts.drag_in_axial_induction {
        c.cd
    } else {
        0.0
    };
    let cd_t = if opts.drag_in_tangential_induction {
        c.cd
    } else {
        0.0
    };
    let cn = c.cl * cphi + cd_a * sphi;
    let ct = c.cl * sphi - cd_t * cphi;
    let f = loss(rotor, el.radius_m, sphi, opts).max(1e-12);
    let k = sigma_p * cn / (4.0 * f * sphi * sphi);
    let mut kp = sigma_p * ct / (4.0 * f * sphi * cphi);
    if !opts.tangential_induction {
        kp = 0.0;
    }
    let a = if phi > 0.0 {
        if k <= 2.0 / 3.0 || !opts.high_induction_correction {
            k / (1.0 + k)
        } else {
            let g1 = 2.0 * f * k - (10.0 / 9.0 - f);
            let g2 = (2.0 * f * k - f * (4.0 / 3.0 - f)).max(0.0);
            let g3 = 2.0 * f * k - (25.0 / 9.0 - 2.0 * f);
            if g3.abs() < 1e-6 {
                1.0 - 1.0 / (2.0 * g2.sqrt())
            } else {
                (g1 - g2.sqrt()) / g3
            }
        }
    } else if k > 1.0 {
        k / (k - 1.0)
    } else {
        0.0
    };
    let ap = kp / (1.0 - kp);
    let residual = if phi > 0.0 {
        sphi / (1.0 - a) - cphi / lambda_r * (1.0 - kp)
    } else {
        sphi * (1.0 - k) - cphi / lambda_r * (1.0 - kp)
    };
    Eval { residual, a, ap, f }
}

/// Brent's method on `[lo, hi]` with `f(lo)`, `f(hi)` of opposite sign.
fn brent(
    mut f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    f_lo: f64,
    f_hi: f64,
    tol: f64,
    max_iter: usize,
) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (lo, hi, f_lo, f_hi);
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..max_iter {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
    }
    b
}

/// Solve one blade element (allocation-free).
///
/// `inflow_axial_m_s` is the wind component normal to the rotor plane seen by the element
/// (including any structural velocity), `inflow_tangential_m_s` the in-plane component along
/// the rotation (ω r for a still rotor plane), `pitch_rad` the blade pitch.
#[allow(clippy::too_many_arguments)]
pub fn element(
    rotor: &RotorGeometry,
    el: &BladeElement,
    polar: &Polar,
    inflow_axial_m_s: f64,
    inflow_tangential_m_s: f64,
    pitch_rad: f64,
    air_density_kg_m3: f64,
    opts: &BemOptions,
) -> ElementLoads {
    let (vx, vy) = (inflow_axial_m_s, inflow_tangential_m_s);
    let theta = el.twist_rad + pitch_rad;
    let q_c = 0.5 * air_density_kg_m3 * el.chord_m;
    let finite = vx.is_finite() && vy.is_finite();
    if !finite || (vx == 0.0 && vy == 0.0) {
        return ElementLoads::default();
    }
    // Geometric inflow, no induction.
    let geometric = |phi: f64| {
        let c = polar.coefficients(phi - theta);
        let w2 = vx * vx + vy * vy;
        let (s, co) = phi.sin_cos();
        ElementLoads {
            normal_force_per_length_n_m: q_c * w2 * (c.cl * co + c.cd * s),
            tangential_force_per_length_n_m: q_c * w2 * (c.cl * s - c.cd * co),
            phi_rad: phi,
            alpha_rad: phi - theta,
            cl: c.cl,
            cd: c.cd,
            relative_speed_m_s: w2.sqrt(),
            loss_factor: 1.0,
            ..ElementLoads::default()
        }
    };
    if vx <= 0.0 || vy <= 0.0 {
        return geometric(vx.atan2(vy));
    }
    let sigma_p = rotor.number_of_blades * el.chord_m / (2.0 * PI * el.radius_m);
    let lambda_r = vy / vx;
    let res = |phi: f64| evaluate(rotor, el, polar, theta, lambda_r, sigma_p, phi, opts).residual;

    let eps = 1e-6;
    let mut bracket = None;
    let (r1, r2) = (res(eps), res(FRAC_PI_2));
    if r1 * r2 <= 0.0 {
        bracket = Some((eps, FRAC_PI_2, r1, r2));
    } else {
        let (r3, r4) = (res(-FRAC_PI_4), res(-eps));
        if r3 * r4 <= 0.0 {
            bracket = Some((-FRAC_PI_4, -eps, r3, r4));
        } else {
            let r5 = res(PI - eps);
            if r2 * r5 <= 0.0 {
                bracket = Some((FRAC_PI_2, PI - eps, r2, r5));
            }
        }
    }
    let Some((lo, hi, flo, fhi)) = bracket else {
        return geometric(vx.atan2(vy));
    };
    let phi = brent(
        res,
        lo,
        hi,
        flo,
        fhi,
        opts.tolerance_rad,
        opts.max_iterations,
    );
    let ev = evaluate(rotor, el, polar, theta, lambda_r, sigma_p, phi, opts);
    if ev.f < 1e-9 {
        return ElementLoads {
            phi_rad: phi,
            alpha_rad: phi - theta,
            loss_factor: ev.f,
            converged: true,
            ..ElementLoads::default()
        };
    }
    loads_at(polar, q_c, theta, vx, vy, phi, ev.a, ev.ap, ev.f)
}

/// The loads at inflow angle φ with induction factors `a`, `a'` (`W` from them, the full
/// polar at `α = φ − θ`).
#[allow(clippy::too_many_arguments)]
#[inline]
fn loads_at(
    polar: &Polar,
    q_c: f64,
    theta: f64,
    vx: f64,
    vy: f64,
    phi: f64,
    a: f64,
    ap: f64,
    loss_factor: f64,
) -> ElementLoads {
    let c = polar.coefficients(phi - theta);
    let (s, co) = phi.sin_cos();
    let (wx, wy) = (vx * (1.0 - a), vy * (1.0 + ap));
    let w2 = wx * wx + wy * wy;
    ElementLoads {
        normal_force_per_length_n_m: q_c * w2 * (c.cl * co + c.cd * s),
        tangential_force_per_length_n_m: q_c * w2 * (c.cl * s - c.cd * co),
        phi_rad: phi,
        alpha_rad: phi - theta,
        axial_induction: a,
        tangential_induction: ap,
        cl: c.cl,
        cd: c.cd,
        relative_speed_m_s: w2.sqrt(),
        loss_factor,
        converged: true,
    }
}

/// The loads of a solved element ([`element`]'s result `solved`, at the same inflow) with
/// other induction factors `a`, `a'`: the inflow angle `φ = atan2(Vx (1 − a), Vy (1 + a'))`,
/// `W` and the polar at `α = φ − θ` from them, AeroDyn's way of applying the dynamic
/// inflow's induction ([`super::dynamic_inflow`]). An element without a momentum solution,
/// or without load (F = 0), is returned as it is.
#[allow(clippy::too_many_arguments)]
pub fn element_with_induction(
    solved: &ElementLoads,
    el: &BladeElement,
    polar: &Polar,
    inflow_axial_m_s: f64,
    inflow_tangential_m_s: f64,
    pitch_rad: f64,
    air_density_kg_m3: f64,
    a: f64,
    ap: f64,
) -> ElementLoads {
    if !solved.converged || solved.loss_factor < 1e-9 {
        return *solved;
    }
    let (vx, vy) = (inflow_axial_m_s, inflow_tangential_m_s);
    let phi = (vx * (1.0 - a)).atan2(vy * (1.0 + ap));
    let q_c = 0.5 * air_density_kg_m3 * el.chord_m;
    loads_at(
        polar,
        q_c,
        el.twist_rad + pitch_rad,
        vx,
        vy,
        phi,
        a,
        ap,
        solved.loss_factor,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thin-airfoil polar: Cl = 2π α, Cd = 0, on ±π.
    fn flat() -> Polar {
        let alpha: Vec<f64> = (-180..=180).map(|d| f64::from(d).to_radians()).collect();
        let cl = alpha.iter().map(|a| 2.0 * PI * a.sin() * a.cos()).collect();
        let cd = vec![0.0; alpha.len()];
        Polar {
            name: "flat".into(),
            alpha_rad: alpha,
            cl,
            cd,
            cm: None,
            unsteady: None,
        }
    }

    fn opts_plain() -> BemOptions {
        BemOptions {
            tip_loss: false,
            hub_loss: false,
            high_induction_correction: false,
            ..BemOptions::default()
        }
    }

    /// A three-bladed rotor of 50 m tip radius, 1 m hub radius.
    fn rotor_50m() -> RotorGeometry {
        RotorGeometry {
            number_of_blades: 3.0,
            tip_radius_m: 50.0,
            hub_radius_m: 1.0,
        }
    }

    /// An element at 35 m: chord 2 m, twist 0.02 rad, 1 m span.
    fn element_35m() -> BladeElement {
        BladeElement {
            radius_m: 35.0,
            chord_m: 2.0,
            twist_rad: 0.02,
            airfoil: 0,
            span_m: 1.0,
        }
    }

    #[test]
    fn solution_satisfies_momentum_and_blade_element() {
        let (rotor, el) = (rotor_50m(), element_35m());
        let p = flat();
        let (vx, vy) = (10.0, 70.0);
        let l = element(&rotor, &el, &p, vx, vy, 0.0, 1.225, &opts_plain());
        assert!(l.converged);
        // Kinematics: tan φ = Vx(1 − a) / (Vy(1 + a')).
        let tan = vx * (1.0 - l.axial_induction) / (vy * (1.0 + l.tangential_induction));
        assert!((l.phi_rad.tan() - tan).abs() < 1e-8, "{l:?}");
        // Momentum: thrust per annulus 4πrρ Vx² a(1 − a) dr = B N' dr (F = 1, no high induction).
        let dt_mom = 4.0
            * PI
            * el.radius_m
            * 1.225
            * vx
            * vx
            * l.axial_induction
            * (1.0 - l.axial_induction);
        let dt_be = 3.0 * l.normal_force_per_length_n_m;
        assert!((dt_mom - dt_be).abs() / dt_be < 1e-6, "{dt_mom} {dt_be}");
        // Torque: 4πr³ρ Vx Ω a'(1 − a) = B T' r.
        let omega = vy / el.radius_m;
        let dq_mom = 4.0
            * PI
            * el.radius_m.powi(3)
            * 1.225
            * vx
            * omega
            * l.tangential_induction
            * (1.0 - l.axial_induction);
        let dq_be = 3.0 * l.tangential_force_per_length_n_m * el.radius_m;
        assert!((dq_mom - dq_be).abs() / dq_be < 1e-6, "{dq_mom} {dq_be}");
        assert!(l.axial_induction > 0.0 && l.axial_induction < 0.5);
    }

    #[test]
    fn high_induction_region_is_continuous_and_converges() {
        let rotor = rotor_50m();
        let el = BladeElement {
            radius_m: 45.0,
            chord_m: 3.0,
            twist_rad: -0.05,
            airfoil: 0,
            span_m: 1.0,
        };
        let p = flat();
        // Sweep the local speed ratio through the turbulent-wake state: a goes from about 0.1
        // past Buhl's switch at 0.4 to about 0.9 (beyond a = 1 the solution moves to the
        // propeller-brake branch, φ < 0, a jump inherent to BEM).
        let mut prev: Option<f64> = None;
        let mut max_a: f64 = 0.0;
        for i in 0..100 {
            let vy = 20.0 + i as f64;
            let l = element(
                &rotor,
                &el,
                &p,
                10.0,
                vy,
                0.0,
                1.225,
                &BemOptions::default(),
            );
            assert!(l.converged && l.normal_force_per_length_n_m.is_finite());
            if let Some(pa) = prev {
                assert!((l.axial_induction - pa).abs() < 0.05, "jump at vy {vy}");
            }
            prev = Some(l.axial_induction);
            max_a = max_a.max(l.axial_induction);
        }
        assert!(
            max_a > 0.8,
            "sweep never reached the high-induction region: {max_a}"
        );
    }

    #[test]
    fn tip_element_has_no_load_and_parked_is_geometric() {
        let rotor = rotor_50m();
        let mut el = BladeElement {
            radius_m: 50.0,
            chord_m: 1.0,
            twist_rad: 0.0,
            airfoil: 0,
            span_m: 1.0,
        };
        let p = flat();
        let l = element(
            &rotor,
            &el,
            &p,
            10.0,
            80.0,
            0.0,
            1.225,
            &BemOptions::default(),
        );
        assert_eq!(l.normal_force_per_length_n_m, 0.0);
        el.radius_m = 25.0;
        let l = element(
            &rotor,
            &el,
            &p,
            10.0,
            0.0,
            0.0,
            1.225,
            &BemOptions::default(),
        );
        assert!(!l.converged);
        assert!((l.phi_rad - FRAC_PI_2).abs() < 1e-12);
        assert_eq!(l.axial_induction, 0.0);
    }

    /// At the element's own induction factors the loads are the solve's, to rounding; more
    /// axial induction lowers the inflow angle and the normal force.
    #[test]
    fn loads_at_the_solved_induction_are_the_solves() {
        let (rotor, el) = (rotor_50m(), element_35m());
        let (p, o) = (flat(), BemOptions::default());
        let l = element(&rotor, &el, &p, 10.0, 70.0, 0.05, 1.225, &o);
        let (a, ap) = (l.axial_induction, l.tangential_induction);
        let same = element_with_induction(&l, &el, &p, 10.0, 70.0, 0.05, 1.225, a, ap);
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(
            rel(
                same.normal_force_per_length_n_m,
                l.normal_force_per_length_n_m
            ) < 1e-9
        );
        assert!(
            rel(
                same.tangential_force_per_length_n_m,
                l.tangential_force_per_length_n_m
            ) < 1e-9
        );
        let more = element_with_induction(&l, &el, &p, 10.0, 70.0, 0.05, 1.225, a + 0.05, ap);
        assert!(more.phi_rad < l.phi_rad);
        assert!(more.normal_force_per_length_n_m < l.normal_force_per_length_n_m);
    }

    #[test]
    fn brent_finds_root() {
        let r = brent(|x| x * x - 2.0, 0.0, 2.0, -2.0, 2.0, 1e-14, 100);
        assert!((r - 2f64.sqrt()).abs() < 1e-12);
    }
}
