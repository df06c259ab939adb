//! The unseen yardstick (issue 26) predicts runs it never saw: the figure a calibration
//! claims for simulator records nobody chose with stays within 10 % of what the same
//! calibration does on other runs, simulator runs of other seeds and the shared
//! OpenFAST runs.
//!
//! Cheap on purpose (short records, one tower signal): the whole file runs in a couple
//! of minutes of CPU time.

mod support;

use towerwse::aero::turbine::Turbine;
use towerwse::io::ChannelMap;
use towerwse::model::TowerSignal;
use towerwse::pipeline::simulated::{self, SimCase};
use towerwse::pipeline::unseen::{self, MeanFigures, Yardstick, YardstickRow};
use towerwse::pipeline::{self, CalibrateOptions, Signals};

/// Within `tol` (a fraction) of `claimed`.
fn within(actual: f64, claimed: f64, tol: f64) -> bool {
    (actual - claimed).abs() <= tol * claimed.abs()
}

/// The calibration `cal` of `t` on `cases` made afresh (no FIR).
fn score(
    t: &Turbine,
    cal: &towerwse::calibration::Calibration,
    cases: &[SimCase],
) -> Vec<YardstickRow> {
    let dt = cal.tower_model.sample_time_s;
    let recs = simulated::simulate_all(t, cases, dt, &|_| {}).unwrap();
    unseen::score(t, cal, &recs, t.environment.air_density_kg_m3, 3, &|_| {
        Ok(None)
    })
    .unwrap()
}

/// A quick calibration of the WindPACT on three short simulator records (8, 12 and
/// 16 m/s, seeds 300-302), deflection alone, with the default yardstick: the unseen
/// figure it claims holds on the same cases with seeds it never used, within 10 %
/// (wind RMSE and thrust correlation).
#[test]
fn the_unseen_figure_predicts_simulator_runs_of_other_seeds() {
    let t = Turbine::builtin("windpact-1.5mw").unwrap();
    let train: Vec<Signals> = [8.0, 12.0, 16.0]
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let c = SimCase {
                mean_m_s: v,
                class: towerwse::wind::IecTurbulenceClass::B,
                shear: 0.2,
                seed: 300 + i as u64,
                duration_s: 200.0,
            };
            simulated::simulate(&t, &c, 0.0125).unwrap()
        })
        .collect();
    let opts = CalibrateOptions {
        skip_start_s: 0.0,
        measurements: vec![TowerSignal::Deflection],
        deflection_noise_std_m: 0.001,
        ..CalibrateOptions::default()
    };
    let out = pipeline::calibrate(&t, &train, &opts, &|_| {}).unwrap();
    let y: &Yardstick = &out.yardstick;
    let [ins, cross, claimed] = y.means();
    let (ins, cross, claimed) = (ins.unwrap(), cross.unwrap(), claimed.unwrap());
    assert_eq!(claimed.records, opts.unseen_records);
    assert_eq!(ins.records, 3);
    assert_eq!(cross.records, 3);
    eprintln!("in-sample {ins:?}\ncross-record {cross:?}\nunseen {claimed:?}");
    // The yardstick's records are none of the calibration's.
    for c in &y.unseen_cases {
        assert!(!(300..303).contains(&c.seed), "{c:?}");
    }
    // Other seeds, the same cases otherwise.
    let other = unseen::cases(
        &t,
        &CalibrateOptions {
            unseen_seed: opts.unseen_seed + 1000,
            ..opts.clone()
        },
    );
    let rows = score(&t, &out.calibration, &other);
    let m = MeanFigures::of(&rows).unwrap();
    eprintln!("other seeds {m:?}");
    assert!(
        within(m.wind_rmse_m_s, claimed.wind_rmse_m_s, 0.10),
        "other seeds' wind RMSE {:.3} against the claimed {:.3} m/s",
        m.wind_rmse_m_s,
        claimed.wind_rmse_m_s
    );
    assert!(
        within(m.thrust_corr, claimed.thrust_corr, 0.10),
        "other seeds' thrust corr {:.3} against the claimed {:.3}",
        m.thrust_corr,
        claimed.thrust_corr
    );
    // The report carries the three side by side, and only the unseen as accuracy.
    let dir = std::env::temp_dir().join(format!("towerwse-unseen-{}", std::process::id()));
    pipeline::report::write(&out, &dir).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("unseen: accuracy"), "{md}");
    assert!(
        md.contains(&format!("{:.3}", claimed.wind_rmse_m_s)),
        "{md}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["accuracy"], "unseen");
    let j = json["means"]["unseen"]["wind_rmse_m_s"].as_f64().unwrap();
    assert!((j - claimed.wind_rmse_m_s).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

/// The yardstick of each shipped default calibration (made from the simulator only, so
/// the shared OpenFAST runs are unseen by it): the wind RMSE it claims for the runs
/// (its unseen rows' RMSE over their wind's standard deviation, interpolated in mean
/// wind, times the run's standard deviation) against what the default does
/// on the runs, scored after 60 s with its 1 mm sensor noise, within 10 % on the mean of
/// the two runs.
#[test]
fn the_unseen_figure_predicts_the_shared_openfast_runs() {
    for (turbine, dir, runs) in [
        ("nrel-5mw", "NREL5MW", ["U08_B_s1001", "U14_B_s1003"]),
        ("windpact-1.5mw", "WP1.5MW", ["U08_B_s2001", "U14_B_s2003"]),
    ] {
        let t = Turbine::builtin(turbine).unwrap();
        let cal = towerwse::defaults::calibration(turbine).unwrap();
        let opts = CalibrateOptions::default();
        let cases = unseen::cases(&t, &opts);
        let y = Yardstick {
            in_sample: vec![],
            cross_kind: String::new(),
            cross_record: vec![],
            unseen: score(&t, &cal, &cases),
            unseen_cases: cases,
            fir_inputs: vec![],
            fir_penalty: 0.0,
        };
        let mut actual = Vec::new();
        let mut claimed = Vec::new();
        for run in runs {
            let Some(p) =
                support::shared(&format!("reference/openfast-runs/{dir}/{run}/{run}.outb"))
            else {
                return;
            };
            let s = Signals::read(&p, &ChannelMap::default(), 60.0).unwrap();
            let rows = unseen::score(&t, &cal, &[s], t.environment.air_density_kg_m3, 77, &|_| {
                Ok(None)
            })
            .unwrap();
            let r = &rows[0];
            let c = y.claimed_rmse_for(r.mean_wind_m_s, r.wind_std_m_s).unwrap();
            eprintln!(
                "{turbine} {run}: mean wind {:.2} m/s (sd {:.2}), RMSE {:.3}, claimed {:.3} m/s (by mean wind alone {:.3})",
                r.mean_wind_m_s,
                r.wind_std_m_s,
                r.estimator.wind.rmse,
                c,
                y.claimed_rmse_at(r.mean_wind_m_s).unwrap()
            );
            actual.push(r.estimator.wind.rmse);
            claimed.push(c);
        }
        let (a, c) = (
            actual.iter().sum::<f64>() / 2.0,
            claimed.iter().sum::<f64>() / 2.0,
        );
        assert!(
            within(a, c, 0.10),
            "{turbine}: the shared runs' mean wind RMSE {a:.3} against the claimed {c:.3} m/s"
        );
    }
}
