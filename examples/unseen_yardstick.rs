//! The unseen yardstick (issue 26) of an existing calibration, for several seed bases:
//! how much the claimed figure moves with the seeds (the spread the yardstick's default
//! size must keep within 10 %), and what the calibration does on OpenFAST runs given.
//!
//! `cargo run --release --example unseen_yardstick -- TURBINE CAL.json N DURATION_S SEED... [-- RUN.outb...]`
//! (`CAL.json` = `default` for the shipped default of TURBINE.)
use towerwse::aero::Turbine;
use towerwse::calibration::Calibration;
use towerwse::io::ChannelMap;
use towerwse::pipeline::simulated;
use towerwse::pipeline::unseen::{self, MeanFigures};
use towerwse::pipeline::Signals;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let turbine = Turbine::load(&args[1]).unwrap();
    let cal = if args[2] == "default" {
        towerwse::defaults::calibration(&turbine.name).unwrap()
    } else {
        Calibration::load(std::path::Path::new(&args[2])).unwrap()
    };
    let n: usize = args[3].parse().unwrap();
    let duration: f64 = args[4].parse().unwrap();
    let split = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let seeds: Vec<u64> = args[5..split].iter().map(|s| s.parse().unwrap()).collect();
    let rho = turbine.environment.air_density_kg_m3;
    let dt = cal.tower_model.sample_time_s;
    let mut all = Vec::new();
    let mut first: Option<unseen::Yardstick> = None;
    for seed in seeds {
        let cases = simulated::cases(&turbine, n, seed, duration);
        let recs = simulated::simulate_all(&turbine, &cases, dt, &|_| {}).unwrap();
        let rows = unseen::score(&turbine, &cal, &recs, rho, 1, &|_| Ok(None)).unwrap();
        let m = MeanFigures::of(&rows).unwrap();
        println!(
            "seed {seed}: wind RMSE {:.3} m/s, corr {:.3}, lag {:.2} s, thrust corr {:.3}; per record {}",
            m.wind_rmse_m_s,
            m.wind_corr,
            m.wind_lag_s,
            m.thrust_corr,
            rows.iter()
                .map(|r| format!("{:.3}", r.estimator.wind.rmse))
                .collect::<Vec<_>>()
                .join(" ")
        );
        all.push(m);
        first.get_or_insert(unseen::Yardstick {
            in_sample: vec![],
            cross_kind: String::new(),
            cross_record: vec![],
            unseen: rows,
            unseen_cases: cases,
            fir_inputs: vec![],
            fir_penalty: 0.0,
        });
    }
    if all.len() > 1 {
        let k = all.len() as f64;
        let mean = all.iter().map(|m| m.wind_rmse_m_s).sum::<f64>() / k;
        let sd = (all
            .iter()
            .map(|m| (m.wind_rmse_m_s - mean).powi(2))
            .sum::<f64>()
            / (k - 1.0))
            .sqrt();
        let tc = all.iter().map(|m| m.thrust_corr).sum::<f64>() / k;
        println!(
            "over {} seed bases: wind RMSE mean {mean:.3} m/s, sd {sd:.3} ({:.1} %); thrust corr mean {tc:.3}",
            all.len(),
            100.0 * sd / mean
        );
    }
    for run in args.iter().skip(split + 1) {
        let s = Signals::read(std::path::Path::new(run), &ChannelMap::default(), 60.0).unwrap();
        let rows = unseen::score(&turbine, &cal, &[s], rho, 77, &|_| Ok(None)).unwrap();
        let r = &rows[0];
        let y = first.as_ref();
        println!(
            "{run}: {} mean wind {:.2} m/s (sd {:.2}), claimed RMSE {:.3} (by mean wind alone {:.3}), wind RMSE {:.3}, corr {:.3}, lag {:.2} s, thrust corr {:.3}",
            r.region.name(),
            r.mean_wind_m_s,
            r.wind_std_m_s,
            y.and_then(|y| y.claimed_rmse_for(r.mean_wind_m_s, r.wind_std_m_s)).unwrap_or(f64::NAN),
            y.and_then(|y| y.claimed_rmse_at(r.mean_wind_m_s)).unwrap_or(f64::NAN),
            r.estimator.wind.rmse,
            r.estimator.wind.correlation,
            r.estimator.wind.lag_s,
            r.estimator.thrust.correlation
        );
    }
}
