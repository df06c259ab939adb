//! Steady rotor coefficients from the element BEM ([`super::bem`]).
//!
//! Steady inflow V at hub height, rotor speed ω = λ V / R (R = `rotor_radius_m`). Each
//! blade station is one element ([`blade_elements`]), node-centred, so the sums below are
//! the trapezoidal rule over the stations. Precone γ and tilt δ are taken in CCBlade's sense
//! (γ = −`precone_rad`, δ = −`shaft_tilt_rad`, positive for the 5 MW). With one azimuth
//! sector (the default) the inflow is azimuth-averaged:
//!
//! ```text
//! Vx = V cos δ cos γ,   Vy = ω r cos γ
//! ```
//!
//! With `n > 1` sectors at azimuths ψ_k = 2πk/n (blade up at ψ = 0), CCBlade's wind
//! components with power-law shear exponent s and hub height H:
//!
//! ```text
//! z  = r cos γ cos ψ cos δ + r sin γ sin δ,   V(z) = V (1 + z/H)^s
//! Vx = V(z) (sin δ cos ψ sin γ + cos δ cos γ),   Vy = V(z) sin δ sin ψ + ω r cos γ
//! ```
//!
//! and the loads are averaged over the sectors. Then
//!
//! ```text
//! T  = B Σ N'_i cos γ Δs_i,     Q = B Σ T'_i r_i cos γ Δs_i,     P = ω Q
//! Ct = T / (½ρπR²V²),  Cp = P / (½ρπR²V³),  Cq = Q / (½ρπR³V²) = Cp / λ
//! ```
//!
//! By default the coefficients are normalised with the blade-tip radius `R` (not `R cos γ`),
//! the same `R` that defines λ, so `T = ½ρπR²Ct v²` holds with λ = ωR/v as the inverter uses
//! it. With `coned_reference_radius` the area and the torque arm are `R cos γ` instead
//! (CCBlade's convention, so `Cq λ cos γ = Cp`), λ still being ωR/v (ROSCO's tables).
//! The shear law's reference height H is `shear_reference_height_m` or the hub height. With
//! `PolarInterpolation::SmoothingSpline` the polars are smoothed once, when the model is made
//! ([`Polar::smoothed`]). The coefficients do not depend on V (no Reynolds-number effects in
//! the polars).
//!
//! With `precurve` the blade follows its prebend ([`super::turbine::BladeStation::prebend_m`])
//! as CCBlade's `precurve`: each station's cone γ_i is the local slope of the curved blade,
//! `r_i cos γ` becomes the in-plane distance `z_i = r_i cos γ + p_i sin γ`, the weights are
//! arc lengths, and the coned reference radius is `R cos γ + p_tip sin γ`.
//!
//! [`BemOptions::rosco_ccblade`] collects the settings with which ROSCO's toolbox makes its
//! published tables; with them this model reproduces ROSCO's NREL 5 MW table (see the tests).

use std::borrow::Cow;

use super::bem::{element, BemOptions, BladeElement, PolarInterpolation, RotorGeometry};
use super::error::AeroError;
use super::polar::Polar;
use super::rotor_table::RotorTable;
use super::turbine::Turbine;

/// Reference wind speed for the coefficient calculation (any positive value gives the same
/// coefficients) [m/s].
const V_REF_M_S: f64 = 10.0;

/// Elements at the blade stations with trapezoidal weights: `span_m` is half the distance
/// between the neighbouring stations (half the end interval at the ends).
pub fn blade_elements(turbine: &Turbine) -> Vec<BladeElement> {
    let st = &turbine.rotor.blade;
    let n = st.len();
    st.iter()
        .enumerate()
        .map(|(i, s)| {
            let lo = if i == 0 {
                s.radius_m
            } else {
                st[i - 1].radius_m
            };
            let hi = if i + 1 == n {
                s.radius_m
            } else {
                st[i + 1].radius_m
            };
            BladeElement {
                radius_m: s.radius_m,
                chord_m: s.chord_m,
                twist_rad: s.twist_rad,
                airfoil: s.airfoil,
                span_m: 0.5 * (hi - lo),
            }
        })
        .collect()
}

/// Where a blade element sits in CCBlade's azimuthal frame (x downwind along the shaft,
/// z along the blade's projection on the rotor plane) and how it leans.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Placement {
    /// Distance from the shaft axis, the torque arm and rotational-speed radius (`z_az`) [m].
    in_plane_m: f64,
    /// Position along the shaft from the apex, downwind positive (`x_az`) [m].
    out_of_plane_m: f64,
    /// Sine of the local cone angle (CCBlade's sense, positive upwind) [1].
    sin_cone: f64,
    /// Cosine of the local cone angle [1].
    cos_cone: f64,
    /// Integration weight: the length of blade the element stands for [m].
    weight_m: f64,
}

/// The elements' placements with precone `cone` (CCBlade's sense, rad) and the tip's prebend
/// [m] (0 for a straight blade).
///
/// Straight blade (`precurve` off, or no station has prebend): every element at the cone
/// angle, `z = r cos γ`, `x = −r sin γ`, the trapezoidal weights along r. Curved blade, as
/// CCBlade's `definecurvature` with the prebend `p` as its `precurve`:
///
/// ```text
/// x_i = −r_i sin γ + p_i cos γ,   z_i = r_i cos γ + p_i sin γ
/// θ_i = atan2(−(x_{i+1} − x_i), z_{i+1} − z_i)          (slope of segment i)
/// cone_i = (θ_{i−1} + θ_i) / 2, cone_0 = θ_0, cone_{n−1} = θ_{n−2}
/// Δs_i = √((p_{i+1} − p_i)² + (r_{i+1} − r_i)²),  weight_i = (Δs_{i−1} + Δs_i) / 2
/// ```
///
/// CCBlade integrates its thrust and torque over the stations with the hub and tip added as
/// unloaded end points, and takes the end stations' cones from those; this model, like its
/// straight blade, integrates over the stations alone. The two agree when the first and last
/// stations are the hub and tip (AeroDyn's blade files), whose loads the Prandtl losses
/// make zero.
fn placements(elements: &[BladeElement], prebend_m: &[f64], cone: f64) -> (Vec<Placement>, f64) {
    let (sc, cc) = cone.sin_cos();
    let curved = prebend_m.iter().any(|&p| p != 0.0);
    if !curved {
        let p = elements
            .iter()
            .map(|el| Placement {
                in_plane_m: el.radius_m * cc,
                out_of_plane_m: -(el.radius_m * sc),
                sin_cone: sc,
                cos_cone: cc,
                weight_m: el.span_m,
            })
            .collect();
        return (p, 0.0);
    }
    let n = elements.len();
    let (x, z): (Vec<f64>, Vec<f64>) = elements
        .iter()
        .zip(prebend_m)
        .map(|(el, &p)| (-el.radius_m * sc + p * cc, el.radius_m * cc + p * sc))
        .unzip();
    let slope: Vec<f64> = (0..n.saturating_sub(1))
        .map(|i| (-(x[i + 1] - x[i])).atan2(z[i + 1] - z[i]))
        .collect();
    let length: Vec<f64> = (0..n.saturating_sub(1))
        .map(|i| {
            let dp = prebend_m[i + 1] - prebend_m[i];
            let dr = elements[i + 1].radius_m - elements[i].radius_m;
            (dp * dp + dr * dr).sqrt()
        })
        .collect();
    let p = (0..n)
        .map(|i| {
            let (lo, hi) = (i.checked_sub(1), (i + 1 < n).then_some(i));
            let local = match (lo, hi) {
                (Some(a), Some(b)) => 0.5 * (slope[a] + slope[b]),
                (Some(a), None) | (None, Some(a)) => slope[a],
                (None, None) => cone,
            };
            let (s, c) = local.sin_cos();
            let half = |k: Option<usize>| k.map_or(0.0, |k| 0.5 * length[k]);
            Placement {
                in_plane_m: z[i],
                out_of_plane_m: x[i],
                sin_cone: s,
                cos_cone: c,
                weight_m: half(lo) + half(hi),
            }
        })
        .collect();
    (p, prebend_m.last().copied().unwrap_or(0.0))
}

/// The element-level view of a turbine's rotor.
pub fn rotor_geometry(turbine: &Turbine) -> RotorGeometry {
    RotorGeometry {
        number_of_blades: turbine.rotor.number_of_blades as f64,
        tip_radius_m: turbine.rotor.rotor_radius_m,
        hub_radius_m: turbine.rotor.hub_radius_m,
    }
}

/// Steady rotor power, thrust and torque coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorCoefficients {
    /// Power coefficient [1].
    pub cp: f64,
    /// Thrust coefficient [1].
    pub ct: f64,
    /// Torque coefficient [1].
    pub cq: f64,
}

/// A turbine prepared for repeated rotor calculations.
#[derive(Debug, Clone)]
pub struct RotorModel<'a> {
    turbine: &'a Turbine,
    elements: Vec<BladeElement>,
    /// The elements' positions and cones (precone, and prebend with `precurve`).
    placements: Vec<Placement>,
    /// Prebend at the tip, for the coned reference radius (0 without `precurve`) [m].
    tip_prebend_m: f64,
    geometry: RotorGeometry,
    options: BemOptions,
    polars: Cow<'a, [Polar]>,
    /// Why the polars or options cannot be used: (field, reason).
    problem: Option<(String, String)>,
}

/// The polars the model reads, or the field and reason they cannot be made.
fn prepare_polars<'a>(
    turbine: &'a Turbine,
    options: &BemOptions,
) -> Result<Cow<'a, [Polar]>, (String, String)> {
    match options.polar_interpolation {
        PolarInterpolation::Linear => Ok(Cow::Borrowed(&turbine.airfoils)),
        PolarInterpolation::SmoothingSpline {
            cl_smoothing,
            cd_smoothing,
        } => {
            for (f, v) in [
                ("cl_smoothing", cl_smoothing),
                ("cd_smoothing", cd_smoothing),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err((
                        format!("options.polar_interpolation.{f}"),
                        format!("must be finite and >= 0, is {v}"),
                    ));
                }
            }
            turbine
                .airfoils
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    p.smoothed(cl_smoothing, cd_smoothing)
                        .map_err(|e| (format!("airfoils[{i}] ({})", p.name), e.to_string()))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Cow::Owned)
        }
    }
}

impl<'a> RotorModel<'a> {
    /// Prepare `turbine` with `options`. Options that cannot be used (a negative smoothing
    /// budget, a non-positive shear reference height) make every
    /// [`RotorModel::coefficients`] call return the error; [`RotorModel::try_new`] reports
    /// it at once.
    pub fn new(turbine: &'a Turbine, options: BemOptions) -> Self {
        let mut problem = None;
        let polars = match prepare_polars(turbine, &options) {
            Ok(p) => p,
            Err(e) => {
                problem = Some(e);
                Cow::Borrowed(&turbine.airfoils[..])
            }
        };
        if let Some(h) = options.shear_reference_height_m {
            if !(h.is_finite() && h > 0.0) && problem.is_none() {
                problem = Some((
                    "options.shear_reference_height_m".into(),
                    format!("must be finite and > 0, is {h}"),
                ));
            }
        }
        let elements = blade_elements(turbine);
        let prebend: Vec<f64> = if options.precurve {
            turbine.rotor.blade.iter().map(|s| s.prebend_m).collect()
        } else {
            vec![0.0; elements.len()]
        };
        let cone = if options.include_precone {
            -turbine.rotor.precone_rad
        } else {
            0.0
        };
        let (placements, tip_prebend_m) = placements(&elements, &prebend, cone);
        RotorModel {
            turbine,
            elements,
            placements,
            tip_prebend_m,
            geometry: rotor_geometry(turbine),
            options,
            polars,
            problem,
        }
    }

    /// As [`RotorModel::new`], but options that cannot be used are an error here.
    pub fn try_new(turbine: &'a Turbine, options: BemOptions) -> Result<Self, AeroError> {
        let m = Self::new(turbine, options);
        m.check()?;
        Ok(m)
    }

    fn check(&self) -> Result<(), AeroError> {
        match &self.problem {
            Some((field, reason)) => Err(AeroError::InvalidTurbine {
                turbine: self.turbine.name.clone(),
                field: field.clone(),
                reason: reason.clone(),
            }),
            None => Ok(()),
        }
    }

    /// Coefficients at tip-speed ratio `tsr` and pitch `pitch_rad`.
    pub fn coefficients(&self, tsr: f64, pitch_rad: f64) -> Result<RotorCoefficients, AeroError> {
        if !(tsr.is_finite() && tsr > 0.0) {
            return Err(AeroError::BadOperatingPoint {
                field: "tsr".into(),
                value: tsr,
                reason: "tip-speed ratio must be finite and > 0".into(),
            });
        }
        if !pitch_rad.is_finite() {
            return Err(AeroError::BadOperatingPoint {
                field: "pitch_rad".into(),
                value: pitch_rad,
                reason: "pitch must be finite".into(),
            });
        }
        self.check()?;
        let t = self.turbine;
        let o = &self.options;
        let rho = t.environment.air_density_kg_m3;
        let r_tip = t.rotor.rotor_radius_m;
        let v = V_REF_M_S;
        let omega = tsr * v / r_tip;
        let cone = if o.include_precone {
            -t.rotor.precone_rad
        } else {
            0.0
        };
        let tilt = if o.include_tilt {
            -t.rotor.shaft_tilt_rad
        } else {
            0.0
        };
        let (sc, cc) = cone.sin_cos();
        let (st, ct) = tilt.sin_cos();
        let n = o.azimuth_sectors.max(1);
        let hub = o.shear_reference_height_m.unwrap_or(t.rotor.hub_height_m);
        let (mut thrust, mut torque) = (0.0, 0.0);
        for k in 0..n {
            let (sa, ca) = if n == 1 {
                (0.0, 0.0)
            } else {
                (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos()
            };
            for (el, p) in self.elements.iter().zip(&self.placements) {
                let polar = &self.polars[el.airfoil];
                let r_plane = p.in_plane_m;
                let z = r_plane * ca * ct - p.out_of_plane_m * st;
                let vz = if o.shear_exponent == 0.0 {
                    v
                } else {
                    v * (1.0 + z / hub).max(0.0).powf(o.shear_exponent)
                };
                let vx = vz * (st * ca * p.sin_cone + ct * p.cos_cone);
                let vy = vz * st * sa + omega * r_plane;
                let l = element(&self.geometry, el, polar, vx, vy, pitch_rad, rho, o);
                thrust += l.normal_force_per_length_n_m * p.cos_cone * p.weight_m;
                torque += l.tangential_force_per_length_n_m * r_plane * p.weight_m;
            }
        }
        let b = t.rotor.number_of_blades as f64 / n as f64;
        let (thrust, torque) = (b * thrust, b * torque);
        let r_ref = if o.coned_reference_radius {
            r_tip * cc + self.tip_prebend_m * sc
        } else {
            r_tip
        };
        let q_area = 0.5 * rho * std::f64::consts::PI * r_ref * r_ref * v * v;
        let cp = omega * torque / (q_area * v);
        Ok(RotorCoefficients {
            cp,
            ct: thrust / q_area,
            cq: torque / (q_area * r_ref),
        })
    }

    /// Table of coefficients over `tsr_grid` × `pitch_grid_rad` (both increasing).
    pub fn table(&self, tsr_grid: &[f64], pitch_grid_rad: &[f64]) -> Result<RotorTable, AeroError> {
        let increasing = |v: &[f64]| !v.is_empty() && v.windows(2).all(|w| w[1] > w[0]);
        if !increasing(tsr_grid) {
            return Err(AeroError::BadTable {
                file: "<memory>".into(),
                reason: "tsr grid must be non-empty and increasing".into(),
            });
        }
        if !increasing(pitch_grid_rad) {
            return Err(AeroError::BadTable {
                file: "<memory>".into(),
                reason: "pitch grid must be non-empty and increasing".into(),
            });
        }
        let n = tsr_grid.len() * pitch_grid_rad.len();
        let (mut cp, mut ct, mut cq) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for &b in pitch_grid_rad {
            for &l in tsr_grid {
                let c = self.coefficients(l, b)?;
                cp.push(c.cp);
                ct.push(c.ct);
                cq.push(c.cq);
            }
        }
        Ok(RotorTable {
            tsr: tsr_grid.to_vec(),
            pitch_rad: pitch_grid_rad.to_vec(),
            cp,
            ct,
            cq,
        })
    }
}

/// `(cp, ct, cq)` of `turbine` at tip-speed ratio `tsr` and pitch `pitch_rad`, default options.
pub fn rotor_coefficients(
    turbine: &Turbine,
    tsr: f64,
    pitch_rad: f64,
) -> Result<(f64, f64, f64), AeroError> {
    let c = RotorModel::new(turbine, BemOptions::default()).coefficients(tsr, pitch_rad)?;
    Ok((c.cp, c.ct, c.cq))
}

/// Rotor table over `tsr_grid` × `pitch_grid_rad`, default options.
pub fn rotor_table(
    turbine: &Turbine,
    tsr_grid: &[f64],
    pitch_grid_rad: &[f64],
) -> Result<RotorTable, AeroError> {
    RotorModel::new(turbine, BemOptions::default()).table(tsr_grid, pitch_grid_rad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::rosco_format::read_rosco;

    fn argmax(v: &[f64]) -> usize {
        v.iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, _)| k)
            .unwrap_or(0)
    }

    /// Relative differences over ROSCO's operating region (tsr 4..11, pitch 0..15 deg, where
    /// ROSCO's Cp > 0.2): (points, Cp mean, Cp max, Ct mean, Ct max).
    fn region_stats(rosco: &RotorTable, ours: &RotorTable) -> (usize, f64, f64, f64, f64) {
        let (mut n, mut sp, mut mp, mut st, mut mt) = (0, 0.0, 0.0f64, 0.0, 0.0f64);
        for (ip, p) in rosco.pitch_rad.iter().enumerate() {
            for (it, l) in rosco.tsr.iter().enumerate() {
                let k = rosco.index(ip, it);
                let pd = p.to_degrees();
                if !(4.0..=11.0).contains(l)
                    || !(-1e-9..=15.0 + 1e-9).contains(&pd)
                    || rosco.cp[k] <= 0.2
                {
                    continue;
                }
                let dp = (ours.cp[k] / rosco.cp[k] - 1.0).abs();
                let dt = (ours.ct[k] / rosco.ct[k] - 1.0).abs();
                n += 1;
                sp += dp;
                st += dt;
                mp = mp.max(dp);
                mt = mt.max(dt);
            }
        }
        (n, sp / n as f64, mp, st / n as f64, mt)
    }

    fn rosco_5mw() -> RotorTable {
        read_rosco(&crate::aero::shared_path(
            "reference/rosco/Cp_Ct_Cq.NREL5MW.txt",
        ))
        .expect("rosco")
        .table
    }

    /// With ROSCO's own CCBlade settings ([`BemOptions::rosco_ccblade`]) the shipped NREL
    /// 5 MW reproduces ROSCO's published table: the peak at the same (λ, β) within 1 %
    /// (measured: 0.001 %), and the operating region within 0.1 % (measured: 0.007 %).
    #[test]
    fn nrel5mw_reproduces_rosco_table() {
        let rosco = rosco_5mw();
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let m = RotorModel::try_new(&t, BemOptions::rosco_ccblade(&t)).expect("model");
        let ours = m.table(&rosco.tsr, &rosco.pitch_rad).expect("table");
        let (kr, ko) = (argmax(&rosco.cp), argmax(&ours.cp));
        let nt = rosco.tsr.len();
        eprintln!(
            "peak Cp: ROSCO {:.5} (Ct {:.5}); BEM (ROSCO settings) {:.5} (Ct {:.5}) at tsr {} pitch {:.1} deg",
            rosco.cp[kr],
            rosco.ct[kr],
            ours.cp[kr],
            ours.ct[kr],
            rosco.tsr[kr % nt],
            rosco.pitch_rad[kr / nt].to_degrees(),
        );
        assert_eq!(kr, ko, "peak at a different grid point");
        assert!(
            (ours.cp[kr] / rosco.cp[kr] - 1.0).abs() < 0.01,
            "{}",
            ours.cp[kr]
        );
        assert!(
            (ours.ct[kr] / rosco.ct[kr] - 1.0).abs() < 0.01,
            "{}",
            ours.ct[kr]
        );
        let (n, mp, xp, mt, xt) = region_stats(&rosco, &ours);
        eprintln!(
            "operating region ({n} points): Cp mean {:.3} % max {:.3} %; Ct mean {:.3} % max {:.3} %",
            100.0 * mp,
            100.0 * xp,
            100.0 * mt,
            100.0 * xt
        );
        assert!(n > 50, "region too small: {n}");
        assert!(xp < 0.001 && xt < 0.001, "max Cp {xp}, Ct {xt}");
        // CCBlade's convention: Cq normalised with the coned radius, Cq λ cos γ = Cp.
        let cone = t.rotor.precone_rad.cos();
        let k = rosco.index(5, 11);
        assert!((ours.cq[k] * rosco.tsr[11] * cone - ours.cp[k]).abs() < 1e-12);
        assert!((rosco.cq[k] * rosco.tsr[11] * cone / rosco.cp[k] - 1.0).abs() < 2e-3);
    }

    /// The default (AeroDyn-like: uniform inflow, linear polars, tip-radius normalisation)
    /// against the same table, and how each of ROSCO's settings moves the peak.
    #[test]
    fn nrel5mw_default_and_rosco_settings() {
        let rosco = rosco_5mw();
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let (l, b) = (7.5, 0.0);
        let k = rosco.index(5, 11);
        assert_eq!((rosco.tsr[11], rosco.pitch_rad[5]), (l, b));
        let full = BemOptions::rosco_ccblade(&t);
        let d = BemOptions::default();
        let cp = |o: BemOptions| RotorModel::new(&t, o).coefficients(l, b).expect("c").cp;
        let base = cp(d);
        // Jonkman et al. 2009 (NREL/TP-500-38060, section 7.1): peak Cp 0.482 at tsr 7.55,
        // pitch 0, from AeroDyn BEM with the same polars interpolated linearly.
        assert!((base / 0.482 - 1.0).abs() < 0.01, "{base}");
        let steps = [
            (
                "+ 8 sectors",
                BemOptions {
                    azimuth_sectors: 8,
                    ..d
                },
            ),
            (
                "+ shear 0.2 about TowerHt+Twr2Shft",
                BemOptions {
                    azimuth_sectors: 8,
                    shear_exponent: 0.2,
                    shear_reference_height_m: full.shear_reference_height_m,
                    ..d
                },
            ),
            (
                "+ R cos(precone) normalisation",
                BemOptions {
                    polar_interpolation: PolarInterpolation::Linear,
                    ..full
                },
            ),
            ("+ CCBlade polar smoothing", full),
        ];
        eprintln!(
            "tsr 7.5 pitch 0: ROSCO {:.5}; default {base:.5}",
            rosco.cp[k]
        );
        let mut prev = base;
        let mut deltas = Vec::new();
        for (name, o) in steps {
            let c = cp(o);
            eprintln!("  {name:38} {c:.5} ({:+.2} %)", 100.0 * (c / prev - 1.0));
            deltas.push(c / prev - 1.0);
            prev = c;
        }
        // Shear and smoothing each lower the peak by more than 1 %; the coned area raises
        // it by 1/cos²(2.5°) − 1 = 0.19 %; the end result is ROSCO's.
        assert!(deltas[1] < -0.01 && deltas[3] < -0.01, "{deltas:?}");
        assert!((deltas[2] - (1.0 / t.rotor.precone_rad.cos().powi(2) - 1.0)).abs() < 1e-9);
        assert!((prev / rosco.cp[k] - 1.0).abs() < 0.001);
    }

    /// A blade without prebend is straight with `precurve` on: the coefficients are the
    /// straight blade's to the last digit.
    #[test]
    fn zero_prebend_is_the_straight_blade() {
        let mut t = Turbine::builtin("nrel-5mw").expect("builtin");
        for s in &mut t.rotor.blade {
            s.prebend_m = 0.0;
        }
        let off = BemOptions::rosco_ccblade(&t);
        assert!(!off.precurve && !BemOptions::default().precurve);
        for base in [BemOptions::default(), off] {
            let on = BemOptions {
                precurve: true,
                ..base
            };
            let (a, b) = (RotorModel::new(&t, base), RotorModel::new(&t, on));
            for (l, p) in [(4.0, 0.0), (7.5, 0.0), (9.0, 0.1)] {
                assert_eq!(a.coefficients(l, p).unwrap(), b.coefficients(l, p).unwrap());
            }
        }
    }

    /// The curvature of three stations r = 1, 2, 3 m with prebend 0, 0, −1 m and no precone,
    /// by hand: segment slopes 0 and 45°, cones 0, 22.5°, 45°, arc-length weights ½, ½ + √2/2,
    /// √2/2; the in-plane distances are the radii, the tip 1 m upwind.
    #[test]
    fn placements_follow_the_curve() {
        let el = |r: f64| BladeElement {
            radius_m: r,
            chord_m: 1.0,
            twist_rad: 0.0,
            airfoil: 0,
            span_m: 0.5,
        };
        let (p, tip) = placements(&[el(1.0), el(2.0), el(3.0)], &[0.0, 0.0, -1.0], 0.0);
        assert_eq!(tip, -1.0);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let cones = [0.0, std::f64::consts::PI / 8.0, std::f64::consts::FRAC_PI_4];
        let weights = [0.5, 0.5 + h, h];
        for i in 0..3 {
            assert!((p[i].sin_cone.atan2(p[i].cos_cone) - cones[i]).abs() < 1e-15);
            assert!((p[i].weight_m - weights[i]).abs() < 1e-15);
            assert!((p[i].in_plane_m - (i as f64 + 1.0)).abs() < 1e-15);
        }
        assert_eq!(p[2].out_of_plane_m, -1.0);
        // Precone 5° turns the whole curve: the tip at z = 3 cos 5° − sin 5°.
        let g = 5f64.to_radians();
        let (q, _) = placements(&[el(1.0), el(2.0), el(3.0)], &[0.0, 0.0, -1.0], g);
        assert!((q[2].in_plane_m - (3.0 * g.cos() - g.sin())).abs() < 1e-14);
        assert!((q[1].sin_cone.atan2(q[1].cos_cone) - (g + cones[1])).abs() < 1e-14);
    }

    /// CCBlade's geometry, analytically: a blade prebent upwind along the straight line
    /// `p = −r tan δ` through the apex is a straight blade coned by γ + δ whose radii (and so
    /// hub and tip radii) are `r / cos δ`. With the chords stretched by `1 / cos δ` too that
    /// blade has the same solidity, loss factors, inflow and induction at every station, and
    /// `1 / cos δ` the loads per length over the same arc lengths; both have the reference
    /// radius `R cos(γ + δ) / cos δ`, so at the same ω every coefficient of the prebent blade
    /// is `cos δ` times the straight one's. Tilt, shear and 8 sectors (ROSCO's settings) on.
    #[test]
    fn linear_prebend_is_a_coned_straight_blade() {
        let mut a = Turbine::builtin("nrel-5mw").expect("builtin");
        for s in &mut a.rotor.blade {
            s.prebend_m = 0.0;
        }
        let d = 4f64.to_radians();
        let mut curved = a.clone();
        for s in &mut curved.rotor.blade {
            s.prebend_m = -s.radius_m * d.tan();
        }
        let mut straight = a.clone();
        straight.rotor.precone_rad -= d;
        straight.rotor.rotor_radius_m /= d.cos();
        straight.rotor.hub_radius_m /= d.cos();
        for s in &mut straight.rotor.blade {
            s.radius_m /= d.cos();
            s.chord_m /= d.cos();
        }
        let o = BemOptions {
            precurve: true,
            polar_interpolation: PolarInterpolation::Linear,
            ..BemOptions::rosco_ccblade(&a)
        };
        let (mc, ms) = (RotorModel::new(&curved, o), RotorModel::new(&straight, o));
        let plain = RotorModel::new(&a, o);
        for (l, p) in [(5.0, 0.0), (7.5, 0.0), (9.0, 0.05)] {
            let c = mc.coefficients(l, p).unwrap();
            let s = ms.coefficients(l / d.cos(), p).unwrap();
            for (x, y) in [(c.cp, s.cp), (c.ct, s.ct), (c.cq, s.cq)] {
                // Rounding and the root finder's tolerance; a wrong weight, cone or torque
                // arm would be of order δ² = 5e-3.
                assert!((x / (y * d.cos()) - 1.0).abs() < 1e-6, "{x} {y}");
            }
            // More cone, a smaller rotor: the prebend changes the coefficients.
            let u = plain.coefficients(l, p).unwrap();
            assert!((c.cp / u.cp - 1.0).abs() > 1e-3, "{} {}", c.cp, u.cp);
        }
    }

    #[test]
    fn windpact_peak_cp() {
        let t = Turbine::builtin("windpact-1.5mw").expect("builtin");
        let tsr: Vec<f64> = (0..=48).map(|i| 3.0 + 0.25 * i as f64).collect();
        let pitch: Vec<f64> = (-20..=40).map(|i| (0.25 * i as f64).to_radians()).collect();
        let tab = rotor_table(&t, &tsr, &pitch).expect("table");
        let k = argmax(&tab.cp);
        let nt = tsr.len();
        let (l, p) = (tsr[k % nt], pitch[k / nt].to_degrees());
        eprintln!(
            "WindPACT 1.5 MW peak Cp {:.4} at tsr {l} pitch {p:.2} deg (Ct {:.3})",
            tab.cp[k], tab.ct[k]
        );
        assert!(tab.cp[k] > 0.42 && tab.cp[k] < 0.53, "{}", tab.cp[k]);
        assert!((5.0..=10.0).contains(&l), "{l}");
        // Cq = Cp / λ everywhere.
        for (i, c) in tab.cq.iter().enumerate() {
            assert!((c * tsr[i % nt] - tab.cp[i]).abs() < 1e-12);
        }
    }

    /// Ct rises with λ at fine pitch; sectors without shear or tilt change nothing; bad
    /// operating points and grids are refused.
    #[test]
    fn physical_trends() {
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let m = RotorModel::new(&t, BemOptions::default());
        let flat = BemOptions {
            include_tilt: false,
            ..BemOptions::default()
        };
        let a = RotorModel::new(&t, flat)
            .coefficients(7.0, 0.02)
            .expect("c");
        let b = RotorModel::new(
            &t,
            BemOptions {
                azimuth_sectors: 8,
                ..flat
            },
        )
        .coefficients(7.0, 0.02)
        .expect("c");
        assert!((a.cp - b.cp).abs() < 1e-12 && (a.ct - b.ct).abs() < 1e-12);
        let mut prev = 0.0;
        for l in [3.0, 5.0, 7.0, 9.0, 11.0] {
            let c = m.coefficients(l, 0.0).expect("c");
            assert!(c.ct > prev);
            prev = c.ct;
        }
        assert!(m.coefficients(0.0, 0.0).is_err());
        assert!(m.table(&[5.0, 4.0], &[0.0]).is_err());
        let bad = BemOptions {
            polar_interpolation: PolarInterpolation::SmoothingSpline {
                cl_smoothing: -1.0,
                cd_smoothing: 0.0,
            },
            ..BemOptions::default()
        };
        let e = RotorModel::try_new(&t, bad).unwrap_err().to_string();
        assert!(e.contains("cl_smoothing"), "{e}");
        assert!(RotorModel::new(&t, bad).coefficients(7.0, 0.0).is_err());
        let bad = BemOptions {
            shear_reference_height_m: Some(0.0),
            ..BemOptions::default()
        };
        assert!(RotorModel::try_new(&t, bad).is_err());
    }
}
