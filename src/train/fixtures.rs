//! Test fixtures: ROSCO's NREL 5 MW rotor table and a steady operating curve from it.

use std::f64::consts::PI;

use crate::aero::RotorTable;
use crate::train::OperatingRegion;

/// NREL 5 MW rotor radius [m].
pub const RADIUS_M: f64 = 63.0;
/// Rated rotor speed (122.91 rad/s generator / gearbox 97, DISCON.IN) [rad/s].
pub const RATED_SPEED_RAD_S: f64 = 122.90967 / 97.0;
/// Air density of the ROSCO files [kg/m^3].
pub const RHO: f64 = 1.225;

/// Parse `Cp_Ct_Cq.NREL5MW.txt` (comment lines with '#', then the pitch [deg], TSR and
/// wind-speed vectors, then Cp, Ct, Cq blocks of rows = TSR, columns = pitch).
pub fn rosco_nrel5mw() -> RotorTable {
    // `../shared` beside the crate root (main checkout, CI), or `../../shared` (a worktree).
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let rel = "shared/reference/rosco/Cp_Ct_Cq.NREL5MW.txt";
    let path = [root.join("..").join(rel), root.join("../..").join(rel)]
        .into_iter()
        .find(|p| p.exists())
        .expect("ROSCO table in ../shared/reference/rosco");
    let text = std::fs::read_to_string(path).expect("readable ROSCO table");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| {
            l.split_whitespace()
                .map(|v| v.parse().expect("number"))
                .collect()
        })
        .collect();
    let pitch_rad: Vec<f64> = rows[0].iter().map(|d: &f64| d.to_radians()).collect();
    let tsr = rows[1].clone();
    let (np, nl) = (pitch_rad.len(), tsr.len());
    let block = |b: usize| {
        let m = &rows[3 + b * nl..3 + (b + 1) * nl];
        let mut out = vec![0.0; np * nl];
        for (i_l, row) in m.iter().enumerate() {
            assert_eq!(row.len(), np);
            for (i_p, v) in row.iter().enumerate() {
                out[i_p * nl + i_l] = *v;
            }
        }
        out
    };
    RotorTable {
        cp: block(0),
        ct: block(1),
        cq: block(2),
        tsr,
        pitch_rad,
    }
}

/// Bilinear Cp of a rotor table (pitch and λ clamped to the grid).
fn cp_at(t: &RotorTable, tsr: f64, pitch: f64) -> f64 {
    let cell = |x: &[f64], v: f64| {
        let k = x.partition_point(|&g| g <= v).clamp(1, x.len() - 1);
        (k - 1, ((v - x[k - 1]) / (x[k] - x[k - 1])).clamp(0.0, 1.0))
    };
    let (il, sl) = cell(&t.tsr, tsr);
    let (ip, sp) = cell(&t.pitch_rad, pitch);
    let v = |a, b| t.cp[t.index(a, b)];
    (1.0 - sp) * ((1.0 - sl) * v(ip, il) + sl * v(ip, il + 1))
        + sp * ((1.0 - sl) * v(ip + 1, il) + sl * v(ip + 1, il + 1))
}

/// Steady operating points `(v [m/s], λ, β [rad])` of the NREL 5 MW: below rated
/// λ = 7.5 at fine pitch; above rated (v ≥ 11.4 m/s) rated speed and the pitch at which
/// Cp gives 5 MW / 0.944 of aerodynamic power (bisection in β).
pub fn operating_curve(table: &RotorTable) -> Vec<(f64, f64, f64)> {
    let p_aero = 5.0e6 / 0.944;
    let mut pts = Vec::new();
    let mut v = 5.0;
    while v <= 25.0 + 1e-9 {
        let tip_rated = RATED_SPEED_RAD_S * RADIUS_M;
        let lam = (tip_rated / v).min(7.5);
        let cp_need = p_aero / (0.5 * RHO * PI * RADIUS_M * RADIUS_M * v * v * v);
        let beta = if cp_at(table, lam, 0.0) <= cp_need {
            0.0
        } else {
            let (mut lo, mut hi) = (0.0, 30f64.to_radians());
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if cp_at(table, lam, mid) > cp_need {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        pts.push((v, lam, beta));
        v += 0.5;
    }
    pts
}

/// A band of ±1.5 in λ and ±2° in pitch around the operating curve.
pub fn operating_region(table: &RotorTable) -> OperatingRegion {
    OperatingRegion {
        points: operating_curve(table)
            .iter()
            .map(|&(_, l, b)| (l, b))
            .collect(),
        tsr_margin: 1.5,
        pitch_margin_rad: 2f64.to_radians(),
    }
}

#[test]
fn parses_the_published_peak() {
    let t = rosco_nrel5mw();
    assert_eq!((t.tsr.len(), t.pitch_rad.len()), (26, 36));
    // README: Cp peaks at 0.4659 at TSR 7.5, pitch 0, where Ct is 0.778.
    let (i_l, i_p) = (11, 5);
    assert_eq!(t.tsr[i_l], 7.5);
    assert!(t.pitch_rad[i_p].abs() < 1e-12);
    let k = t.index(i_p, i_l);
    assert!((t.cp[k] - 0.4659).abs() < 1e-3 && (t.ct[k] - 0.778).abs() < 1e-3);
    // Operating pitch rises with wind above rated and ends near 23° at 25 m/s
    // (Jonkman 2009 lists 23.47° for the FAST model; ROSCO's CCBlade table differs a bit).
    let c = operating_curve(&t);
    let last = c.last().unwrap();
    assert!((last.2.to_degrees() - 23.0).abs() < 2.5, "{last:?}");
    assert!(c.windows(2).all(|w| w[1].2 >= w[0].2));
}
