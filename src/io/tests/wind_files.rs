//! The wind readers against an independent decoding (`.wnd`), the TurbSim summary and
//! OpenFAST's own hub-wind output (`.bts`).

use super::support::{correlation, npz_array, reference};
use crate::io::{read_bts, read_wnd, ChannelMap, FullField, Record, Role};

#[test]
fn wnd_matches_independent_decoding() {
    let refdir = reference();
    let wnd = refdir.join("raw/r-test-5/glue-codes/openfast/WP_Baseline/Wind/84m_12mps.wnd");
    let ff = read_wnd(&wnd).unwrap();
    assert_eq!(FullField::read(&wnd).unwrap(), ff);
    assert!(FullField::read("wind.hh").is_err());
    let npz = refdir.join("WindPACT_1.5MW/wind_84m_12mps_grid.npz");
    let f = &ff.field;
    let (_, y) = npz_array(&npz, "y");
    let (_, z) = npz_array(&npz, "z");
    let (_, t) = npz_array(&npz, "t");
    assert_eq!(f.y_m, y);
    let dz = f
        .z_m
        .iter()
        .zip(&z)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(dz < 1e-5, "z differs by {dz}");
    assert_eq!(f.nt(), 940);
    assert!(!ff.periodic);
    assert!((ff.t0_s + 3.5).abs() < 1e-12, "t0 {}", ff.t0_s);
    let dt = (0..f.nt())
        .map(|k| (ff.time_at_tower_s(k) - t[k]).abs())
        .fold(0.0, f64::max);
    assert!(dt < 1e-9, "time base differs by {dt} s");
    let mut worst = [0.0f64; 3];
    for (k, (name, mine)) in [("u", &f.u), ("v", &f.v), ("w", &f.w)].iter().enumerate() {
        let (shape, theirs) = npz_array(&npz, name);
        assert_eq!(shape, vec![940, 7, 7], "{name} is (t, z, y)");
        for (a, b) in mine.iter().zip(&theirs) {
            worst[k] = worst[k].max((*a as f64 - b).abs());
        }
    }
    eprintln!("wnd vs npz max |diff| u, v, w = {worst:?} m/s");
    // Single-precision storage of values up to ~25 m/s: about 1e-6.
    assert!(worst.iter().all(|&d| d < 4e-6), "{worst:?}");
    let ti = ff.turbulence_intensity_pct.unwrap();
    assert!((ti[0] - 19.3152).abs() < 1e-3 && (ti[1] - 15.2169).abs() < 1e-3);
}

/// `Longitudinal (u)` row of the TurbSim summary: (mean, sigma) [m/s].
fn sum_hub_u_stats(sum: &str) -> (f64, f64) {
    let line = sum
        .lines()
        .find(|l| l.trim_start().starts_with("Longitudinal (u)"))
        .expect("hub statistics in .sum");
    let v: Vec<f64> = line
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    (v[1], v[3])
}

#[test]
fn bts_matches_summary_and_openfast_hub_wind() {
    let dir = reference().join("openfast-runs/NREL5MW/U14_B_s1003");
    let ff = read_bts(&dir.join("U14_B_s1003.bts")).unwrap();
    let f = &ff.field;
    assert_eq!((f.y_m.len(), f.z_m.len(), f.nt()), (15, 15, 13408));
    assert!((f.y_m[0] + 72.5).abs() < 1e-4 && (f.y_m[14] - 72.5).abs() < 1e-4);
    assert!(f.y_m.windows(2).all(|w| w[1] > w[0]));
    assert!((f.z_m[0] - 17.5).abs() < 1e-4 && (f.z_m[14] - 162.5).abs() < 1e-3);
    assert_eq!(f.hub_height_m, 90.0);
    assert_eq!(f.mean_hub_speed_m_s, 14.0);
    assert!((f.dt_s - 0.05).abs() < 1e-8);
    let (iy, iz) = ff.hub_indices().unwrap();
    assert_eq!((iy, iz), (7, 7));
    assert!((f.z_m[iz] - 90.0).abs() < 1e-4);

    let u = ff.u_series(iy, iz);
    let n = u.len() as f64;
    let mean = u.iter().sum::<f64>() / n;
    let std = (u.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let (sum_mean, sum_std) =
        sum_hub_u_stats(&std::fs::read_to_string(dir.join("U14_B_s1003.sum")).unwrap());
    eprintln!("bts hub u: mean {mean:.4} std {std:.4}; .sum: mean {sum_mean} std {sum_std}");
    // TurbSim's statistics cover its 13440 FFT steps (672 s), the file the 13408 it
    // wrote, so they agree to about 0.05 % rather than to the printed digits.
    assert!((mean - sum_mean).abs() < 0.01, "mean {mean} vs {sum_mean}");
    assert!((std - sum_std).abs() < 0.002, "std {std} vs {sum_std}");

    // Wind1VelX is InflowWind's value at (0, 0, 90 m): slice k reaches x = 0 at
    // t = k dt - YHWid/U, and InflowWind interpolates linearly in time between slices.
    let rec = Record::read(dir.join("U14_B_s1003.outb")).unwrap();
    let hub = rec.signal(Role::HubWind, &ChannelMap::default()).unwrap();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for (&t, &h) in rec.time_s.iter().zip(&hub) {
        let x = (t - ff.t0_s) / f.dt_s;
        if x < 0.0 || x >= (u.len() - 1) as f64 {
            continue;
        }
        let (i, fr) = (x.floor() as usize, x - x.floor());
        a.push(u[i] * (1.0 - fr) + u[i + 1] * fr);
        b.push(h);
    }
    let corr = correlation(&a, &b);
    let max_diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "bts hub u vs Wind1VelX over {} samples: correlation {corr:.8}, max |diff| {max_diff:.2e} m/s",
        a.len()
    );
    assert_eq!(a.len(), rec.len(), "the field covers the whole run");
    assert!(corr > 0.999_999, "correlation {corr}");
    // Single-precision field values.
    assert!(max_diff < 1e-5, "max diff {max_diff}");

    // The FullField as a WindSource in simulation time gives the same hub wind, and a point
    // 14 m upwind sees it 1 s earlier (Taylor at U = 14 m/s).
    use crate::wind::source::WindSource;
    let worst = rec
        .time_s
        .iter()
        .zip(&hub)
        .map(|(&t, &h)| (ff.hub_speed(t) - h).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-5,
        "FullField::hub_speed differs from Wind1VelX by {worst}"
    );
    for t in [10.0, 123.4, 500.0] {
        let up = ff.velocity_at(t, -14.0, 0.0, 90.0)[0];
        assert!(
            (up - ff.hub_speed(t + 1.0)).abs() < 1e-5,
            "Taylor shift at t = {t}"
        );
    }
}
