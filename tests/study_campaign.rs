//! The study's campaign gives the same results on one worker, on two, and as two shards
//! merged (built-in controller variants, two short cases: cheap).

use towerwse::aero::turbine::Turbine;
use towerwse::study::campaign::{
    merge, metric_values, parse_shard, run_cases, shard_text, RunResult, Shard,
};
use towerwse::study::variant::Variant;
use towerwse::study::{Case, Run, Study, StudySettings};
use towerwse::wind::IecTurbulenceClass;

fn bits(r: &[RunResult]) -> Vec<(usize, Variant, Vec<u64>)> {
    r.iter()
        .map(|r| {
            let v = metric_values(&r.metrics)
                .iter()
                .map(|x| x.to_bits())
                .collect();
            (r.case_index, r.variant, v)
        })
        .collect()
}

#[test]
fn one_worker_two_workers_and_two_shards_agree_bit_for_bit() {
    let turbine = Turbine::load("nrel-5mw").unwrap();
    let calibration = towerwse::defaults::calibration("nrel-5mw").unwrap();
    let cases = vec![
        Case {
            wind_m_s: 9.0,
            seed: 1,
        },
        Case {
            wind_m_s: 15.0,
            seed: 2,
        },
        Case {
            wind_m_s: 12.0,
            seed: 3,
        },
    ];
    let tmp = tempfile::tempdir().unwrap();
    let study = Study::builtin(
        &turbine,
        &calibration,
        tmp.path().into(),
        StudySettings {
            cases: cases.clone(),
            duration_s: 45.0,
            skip_s: 5.0,
            dt_s: 0.0125,
            class: IecTurbulenceClass::B,
            grid: 7,
            feed_forward_gain: 1.0,
            ff_corner_rad_s: 0.6,
        },
    )
    .unwrap();
    let variants = [Variant::Builtin, Variant::BuiltinFfLidar];
    let keep = |k: usize, r: Run| -> Result<RunResult, towerwse::study::StudyError> {
        Ok(RunResult {
            case_index: k,
            case: r.case,
            variant: r.variant,
            metrics: r.metrics,
        })
    };
    let run = |shard, jobs| -> Vec<RunResult> {
        run_cases(&study, &cases, &variants, shard, jobs, &keep, &|_, _| {})
            .unwrap()
            .into_iter()
            .map(|(_, _, r)| r)
            .collect()
    };
    let one = run(Shard::ALL, 1);
    assert_eq!(one.len(), cases.len() * variants.len());
    // The runs measured something: a turbulent rotor speed, a tower load.
    assert!(one
        .iter()
        .all(|r| r.metrics.rotor_speed_std_rpm > 0.01 && r.metrics.tower_del_knm > 100.0));
    let two = run(Shard::ALL, 2);
    assert_eq!(bits(&one), bits(&two));
    // Two shards, through their files, merged.
    let p = tmp.path().join("s.csv");
    let shards: Vec<Vec<RunResult>> = (1..=2)
        .map(|i| {
            let r = run(Shard { index: i, count: 2 }, 1);
            parse_shard(&shard_text(&r), &p).unwrap()
        })
        .collect();
    assert_eq!(shards[0].len(), 2 * variants.len());
    let merged = merge(shards, &cases, &variants, tmp.path()).unwrap();
    assert_eq!(bits(&one), bits(&merged));
}
