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
//! The coefficients are normalised with the blade-tip radius `R` (not `R cos γ`), the same
//! `R` that defines λ, so `T = ½ρπR²Ct v²` holds with λ = ωR/v as the inverter uses it.
//! They do not depend on V (no Reynolds-number effects in the polars).

use super::bem::{element, BemOptions, BladeElement, RotorGeometry};
use super::error::AeroError;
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
    geometry: RotorGeometry,
    options: BemOptions,
}

impl<'a> RotorModel<'a> {
    /// Prepare `turbine` with `options`.
    pub fn new(turbine: &'a Turbine, options: BemOptions) -> Self {
        RotorModel {
            turbine,
            elements: blade_elements(turbine),
            geometry: rotor_geometry(turbine),
            options,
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
        let hub = t.rotor.hub_height_m;
        let (mut thrust, mut torque) = (0.0, 0.0);
        for k in 0..n {
            let (sa, ca) = if n == 1 {
                (0.0, 0.0)
            } else {
                (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos()
            };
            for el in &self.elements {
                let polar = &t.airfoils[el.airfoil];
                let r_plane = el.radius_m * cc;
                let z = r_plane * ca * ct + el.radius_m * sc * st;
                let vz = if o.shear_exponent == 0.0 {
                    v
                } else {
                    v * (1.0 + z / hub).max(0.0).powf(o.shear_exponent)
                };
                let vx = vz * (st * ca * sc + ct * cc);
                let vy = vz * st * sa + omega * r_plane;
                let l = element(&self.geometry, el, polar, vx, vy, pitch_rad, rho, o);
                thrust += l.normal_force_per_length_n_m * cc * el.span_m;
                torque += l.tangential_force_per_length_n_m * r_plane * el.span_m;
            }
        }
        let b = t.rotor.number_of_blades as f64 / n as f64;
        let (thrust, torque) = (b * thrust, b * torque);
        let q_area = 0.5 * rho * std::f64::consts::PI * r_tip * r_tip * v * v;
        let cp = omega * torque / (q_area * v);
        Ok(RotorCoefficients {
            cp,
            ct: thrust / q_area,
            cq: torque / (q_area * r_tip),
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

    /// BEM of the shipped NREL 5 MW against ROSCO's published CCBlade table, on its grid.
    ///
    /// Region compared: tsr 4..11, pitch 0..15 deg, where ROSCO's Cp > 0.2.
    #[test]
    fn nrel5mw_matches_rosco_table() {
        let rosco = read_rosco(&crate::aero::shared_path(
            "reference/rosco/Cp_Ct_Cq.NREL5MW.txt",
        ))
        .expect("rosco")
        .table;
        let t = Turbine::builtin("nrel-5mw").expect("builtin");
        let ours = rotor_table(&t, &rosco.tsr, &rosco.pitch_rad).expect("table");
        let (kr, ko) = (argmax(&rosco.cp), argmax(&ours.cp));
        let nt = rosco.tsr.len();
        eprintln!(
            "peak Cp: ROSCO {:.4} (Ct {:.4}) at tsr {} pitch {:.1} deg; BEM {:.4} (Ct {:.4}) at tsr {} pitch {:.1} deg",
            rosco.cp[kr],
            rosco.ct[kr],
            rosco.tsr[kr % nt],
            rosco.pitch_rad[kr / nt].to_degrees(),
            ours.cp[ko],
            ours.ct[ko],
            ours.tsr[ko % nt],
            ours.pitch_rad[ko / nt].to_degrees()
        );
        // Same grid point (tsr 7.5, pitch 0).
        assert_eq!(kr, ko, "peak at a different grid point");
        // Jonkman et al. 2009 (NREL/TP-500-38060, section 7.1): peak Cp 0.482 at tsr 7.55,
        // pitch 0, from AeroDyn BEM with the same polars interpolated linearly.
        assert!((ours.cp[ko] / 0.482 - 1.0).abs() < 0.01, "{}", ours.cp[ko]);
        // ROSCO's CCBlade table (smoothed cubic-spline polars) peaks 3 % lower.
        assert!((ours.cp[ko] / rosco.cp[kr] - 1.0).abs() < 0.04);
        assert!((ours.ct[ko] / rosco.ct[kr] - 1.0).abs() < 0.01);
        let (mut n, mut sum_p, mut sum_t) = (0, 0.0, 0.0);
        let (mut max_p, mut max_t) = ((0.0f64, 0usize), (0.0f64, 0usize));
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
                sum_p += dp;
                sum_t += dt;
                if dp > max_p.0 {
                    max_p = (dp, k);
                }
                if dt > max_t.0 {
                    max_t = (dt, k);
                }
            }
        }
        let at = |k: usize| {
            format!(
                "tsr {} pitch {:.0}",
                rosco.tsr[k % nt],
                rosco.pitch_rad[k / nt].to_degrees()
            )
        };
        eprintln!(
            "operating region ({n} points): Cp rel. diff max {:.2} % ({}) mean {:.2} %; Ct max {:.2} % ({}) mean {:.2} %",
            100.0 * max_p.0,
            at(max_p.1),
            100.0 * sum_p / n as f64,
            100.0 * max_t.0,
            at(max_t.1),
            100.0 * sum_t / n as f64
        );
        assert!(n > 50, "region too small: {n}");
        assert!(
            max_p.0 < 0.06 && max_t.0 < 0.06,
            "max Cp {max_p:?}, Ct {max_t:?}"
        );
        assert!(sum_p / (n as f64) < 0.025 && sum_t / (n as f64) < 0.015);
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
    }
}
