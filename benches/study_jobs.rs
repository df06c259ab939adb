//! `towerwse study --jobs`: the campaign's wall time on 1 and on 2 worker threads.
//!
//! `cargo bench --bench study_jobs` runs the same small campaign (NREL 5 MW, the built-in
//! controller alone and with the LiDAR-style feed-forward, 4 turbulent cases of 120 s,
//! 8 runs) through `study::campaign::run_cases` with `jobs` = 1 and 2, each `REPEATS`
//! times in turn (1, 2, 1, 2, …), and prints the best wall time of each, the speed-up,
//! and the load average before and after (the machine may be shared: a speed-up below
//! the core count with a load average above it measures the neighbours, not the study).
//! The runs' metrics must agree bit for bit between the two (the bench stops otherwise).
//! `STUDY_BENCH_REPEATS` (default 3) and `STUDY_BENCH_SECONDS` (default 120) change
//! the size. It is a bench, not a test: it asserts no timing.

use std::time::Instant;

use towerwse::aero::turbine::Turbine;
use towerwse::study::campaign::{metric_values, run_cases, Shard};
use towerwse::study::variant::Variant;
use towerwse::study::{Case, Run, Study, StudySettings};
use towerwse::wind::IecTurbulenceClass;

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument that names nothing here skips.
    if std::env::args()
        .skip(1)
        .any(|a| !a.starts_with('-') && !"study_jobs".contains(&a))
    {
        return;
    }
    let repeats: usize = env_or("STUDY_BENCH_REPEATS", 3);
    let seconds: f64 = env_or("STUDY_BENCH_SECONDS", 120.0);
    let turbine = Turbine::load("nrel-5mw").expect("built-in turbine");
    let calibration = towerwse::defaults::calibration("nrel-5mw").expect("default calibration");
    let cases: Vec<Case> = [(9.0, 1), (12.0, 2), (15.0, 3), (18.0, 4)]
        .iter()
        .map(|&(wind_m_s, seed)| Case { wind_m_s, seed })
        .collect();
    let tmp = std::env::temp_dir().join(format!("towerwse-study-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).expect("temp dir");
    let study = Study::builtin(
        &turbine,
        &calibration,
        tmp.clone(),
        StudySettings {
            cases: cases.clone(),
            duration_s: seconds,
            skip_s: 30.0,
            dt_s: 0.0125,
            class: IecTurbulenceClass::B,
            grid: 11,
            feed_forward_gain: 1.0,
            ff_corner_rad_s: 0.6,
        },
    )
    .expect("pitch curve");
    let variants = [Variant::Builtin, Variant::BuiltinFfLidar];
    let keep = |_: usize, r: Run| -> Result<Vec<u64>, towerwse::study::StudyError> {
        Ok(metric_values(&r.metrics)
            .iter()
            .map(|x| x.to_bits())
            .collect())
    };
    let before = load_average();
    let mut best = [f64::INFINITY; 2];
    let mut reference: Option<Vec<Vec<u64>>> = None;
    for round in 0..repeats {
        for (slot, jobs) in [1usize, 2].into_iter().enumerate() {
            let t0 = Instant::now();
            let out = run_cases(
                &study,
                &cases,
                &variants,
                Shard::ALL,
                jobs,
                &keep,
                &|_, _| {},
            )
            .expect("campaign");
            let wall = t0.elapsed().as_secs_f64();
            best[slot] = best[slot].min(wall);
            let bits: Vec<Vec<u64>> = out.into_iter().map(|(_, _, b)| b).collect();
            match &reference {
                None => reference = Some(bits),
                Some(r) => assert_eq!(r, &bits, "--jobs {jobs} changed a result"),
            }
            println!(
                "study_jobs round {} --jobs {jobs}: {wall:.2} s wall ({} runs of {seconds} s)",
                round + 1,
                cases.len() * variants.len()
            );
        }
    }
    let after = load_average();
    println!(
        "study_jobs: best --jobs 1 {:.2} s, --jobs 2 {:.2} s, speed-up {:.2}x; load average before {before}, after {after}; {} cores",
        best[0],
        best[1],
        best[0] / best[1],
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    let _ = std::fs::remove_dir_all(&tmp);
}
