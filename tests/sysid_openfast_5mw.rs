//! Cross-check on a long OpenFAST run of the NREL 5 MW (reference data, see
//! `../shared/reference/README.md` section 9): thrust `RtAeroFxh` to tower-top fore-aft
//! deflection `TTDspFA`.

use std::io::{BufRead, BufReader};
use towerwse::sysid::{identify, IdData, N4sidOptions};

fn read_channels(names: &[&str], t_start: f64) -> Vec<Vec<f64>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/reference/openfast-runs/NREL5MW/U14_B_s1003/output.csv.gz"
    );
    let file = std::fs::File::open(path).expect("reference output.csv.gz");
    let mut lines = BufReader::new(flate2::read::GzDecoder::new(file)).lines();
    let header = lines.next().expect("header").expect("utf-8");
    let cols: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .split(',')
                .position(|h| h.split_whitespace().next() == Some(n))
                .unwrap_or_else(|| panic!("channel {n}"))
        })
        .collect();
    let mut out = vec![Vec::new(); names.len()];
    for line in lines {
        let line = line.expect("utf-8");
        let f: Vec<&str> = line.split(',').collect();
        let t: f64 = f[0].parse().expect("time");
        if t < t_start {
            continue;
        }
        for (o, &c) in out.iter_mut().zip(&cols) {
            o.push(f[c].trim().parse().expect("number"));
        }
    }
    out
}

/// The FIR reference on 8-sample averages: `y[k] = Σ_{l=0..100} h_l u[k-l] + c` (10 s of
/// lags at 10 Hz) by least squares; its static gain `Σ h_l` [m/N].
fn fir_static_gain(u: &[f64], y: &[f64]) -> f64 {
    let q = 8;
    let avg = |x: &[f64]| -> Vec<f64> {
        x.chunks_exact(q)
            .map(|c| c.iter().sum::<f64>() / q as f64)
            .collect()
    };
    let (ud, yd) = (avg(u), avg(y));
    let lags = 100;
    let rows = ud.len() - lags;
    let mut phi = nalgebra::DMatrix::<f64>::zeros(rows, lags + 2);
    let mut yv = nalgebra::DVector::<f64>::zeros(rows);
    for r in 0..rows {
        let k = r + lags;
        for l in 0..=lags {
            phi[(r, l)] = ud[k - l] / 1e5;
        }
        phi[(r, lags + 1)] = 1.0;
        yv[r] = yd[k];
    }
    let sol = (phi.transpose() * &phi)
        .lu()
        .solve(&(phi.transpose() * &yv))
        .expect("FIR normal equations");
    sol.rows(0, lags + 1).sum() / 1e5
}

#[test]
fn nrel_5mw_tower_mode_and_compliance_from_an_openfast_run() {
    let ch = read_channels(&["RtAeroFxh", "TTDspFA"], 60.0);
    let data = IdData::single(
        ch[0].clone(),
        vec![ch[1].clone()],
        0.0125,
        vec!["TTDspFA".into()],
    );
    let id = identify(&data, &N4sidOptions::default()).expect("identification");
    println!("{}", id.report);
    // First fore-aft tower mode of the NREL 5 MW: 0.324 Hz (Jonkman et al. 2009). The
    // automatic order may add modes for the blades and the drivetrain; the tower mode is
    // the one nearest 0.324 Hz.
    assert!(id.report.order >= 2, "{}", id.report);
    let m = *id
        .report
        .modes
        .iter()
        .min_by(|a, b| {
            (a.frequency_hz - 0.324)
                .abs()
                .total_cmp(&(b.frequency_hz - 0.324).abs())
        })
        .expect("at least one mode");
    assert!((m.frequency_hz - 0.324).abs() < 0.015, "{}", id.report);
    assert!(
        m.damping_ratio > 0.0 && m.damping_ratio < 0.05,
        "{}",
        id.report
    );
    // Compliance against an unstructured FIR estimate from the same data.
    let g_fir = fir_static_gain(&ch[0], &ch[1]);
    let g = id.report.static_gain[0];
    assert!(
        (g - g_fir).abs() < 0.15 * g_fir,
        "static gain {g:e} vs FIR {g_fir:e}"
    );
    assert!(id.report.vaf_free_run[0] > 85.0, "{}", id.report);
    assert!(id.report.vaf_one_step[0] > 99.0, "{}", id.report);
}
