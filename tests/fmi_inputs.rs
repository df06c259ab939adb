//! The FMU reads the tower signals its calibration's model uses, ignores the others, and
//! flags `valid = false` (with one warning naming it) while a needed input was never set.

use std::cell::RefCell;
use std::rc::Rc;
use towerwse::calibration::ThrustMethod;
use towerwse::fmu::instance::{Instance, Logger, Status};
use towerwse::fmu::variables::vr;
mod support;
use support::synthetic;

#[derive(Clone, Default)]
struct Recorder(Rc<RefCell<Vec<(Status, String)>>>);
impl Logger for Recorder {
    fn log(&self, status: Status, _category: &str, message: &str) {
        self.0.borrow_mut().push((status, message.to_string()));
    }
}

/// The synthetic calibration with its one output renamed to `channel`: the same model,
/// read from another input.
fn instance(channel: &str, log: &Recorder) -> (Instance, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let mut cal = synthetic::calibration(ThrustMethod::Akf);
    cal.tower_model.output_channels = vec![channel.to_string()];
    cal.save(&dir.path().join("calibration.json")).unwrap();
    let mut inst = Instance::new(Box::new(log.clone()), true, Some(dir.path().to_path_buf()))
        .map_err(|(_, e)| e)
        .unwrap();
    assert_eq!(inst.setup_experiment(0.0), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    (inst, dir)
}

/// Run the synthetic case, feeding its deflection to `input` (or to nothing) and a
/// constant 7 to every other tower input; returns (thrust, valid) per step.
fn run(inst: &mut Instance, input: Option<u32>, start: usize, steps: usize) -> Vec<(f64, bool)> {
    let case = synthetic::case(30.0, 3);
    let ts = inst.calibration().tower_model.sample_time_s;
    let tower = [
        vr::TOWER_TOP_DEFLECTION,
        vr::TOWER_TOP_ACCELERATION,
        vr::TOWER_BASE_MOMENT,
    ];
    let mut out = Vec::new();
    for k in start..start + steps {
        for &r in &tower {
            if Some(r) == input {
                assert_eq!(inst.set::<f64>(&[r], &[case.deflection_m[k]]), Status::Ok);
            } else if input.is_some() {
                assert_eq!(inst.set::<f64>(&[r], &[7.0]), Status::Ok);
            }
        }
        let s = inst.set::<f64>(
            &[vr::ROTOR_SPEED, vr::BLADE_PITCH],
            &[case.rotor_speed_rad_s[k], case.pitch_rad[k]],
        );
        assert_eq!(s, Status::Ok);
        // Warning on a step where the consistency monitor logs a new finding (here: an
        // input the model reads not set, or out of range).
        let st = inst.do_step(k as f64 * ts, ts);
        assert!(matches!(st, Status::Ok | Status::Warning), "{st:?}");
        let mut t = [0.0];
        let mut v = [0];
        assert_eq!(inst.get::<f64>(&[vr::THRUST], &mut t), Status::Ok);
        assert_eq!(inst.get::<bool>(&[vr::VALID], &mut v), Status::Ok);
        out.push((t[0], v[0] != 0));
    }
    out
}

#[test]
fn the_fmu_reads_the_input_its_model_uses_and_ignores_the_others() {
    let steps = 1600;
    let log = Recorder::default();
    let (mut by_deflection, _d1) = instance("TTDspFA", &log);
    let reference = run(&mut by_deflection, Some(vr::TOWER_TOP_DEFLECTION), 0, steps);
    for (channel, input) in [
        ("YawBrTAxp", vr::TOWER_TOP_ACCELERATION),
        ("TwrBsMyt", vr::TOWER_BASE_MOMENT),
    ] {
        let (mut inst, _d) = instance(channel, &log);
        let out = run(&mut inst, Some(input), 0, steps);
        // The same model fed the same numbers through another input gives the same
        // estimates bit for bit; the constant on the other inputs changes nothing.
        for (k, (a, b)) in reference.iter().zip(&out).enumerate() {
            assert_eq!(a.0.to_bits(), b.0.to_bits(), "{channel}, step {k}");
            assert_eq!(a.1, b.1, "{channel}, step {k}");
        }
    }
    assert!(reference[steps - 1].1, "the reference run ends valid");
    assert!(log.0.borrow().iter().all(|(s, _)| *s < Status::Warning));
}

#[test]
fn a_needed_input_never_set_makes_valid_false_and_warns_once() {
    let log = Recorder::default();
    let (mut inst, _d) = instance("YawBrTAxp", &log);
    let out = run(&mut inst, None, 0, 400);
    assert!(
        out.iter().all(|&(_, v)| !v),
        "valid while the input was never set"
    );
    let warnings: Vec<String> = log
        .0
        .borrow()
        .iter()
        // The monitor's findings (`status`) are warnings too: the one about the
        // input never set is counted.
        .filter(|(s, m)| *s == Status::Warning && m.contains("never set"))
        .map(|(_, m)| m.clone())
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("tower_top_acceleration"),
        "{}",
        warnings[0]
    );
    // Once set, the estimates become valid again, with no further warning.
    let set = run(&mut inst, Some(vr::TOWER_TOP_ACCELERATION), 400, 1600);
    assert!(set[1599].1, "valid once the input is set");
    let n = log
        .0
        .borrow()
        .iter()
        // The monitor's findings (`status`) are warnings too: the one about the
        // input never set is counted.
        .filter(|(s, m)| *s == Status::Warning && m.contains("never set"))
        .count();
    assert_eq!(n, 1);
}

/// The fused estimator needs `generator_torque`: never set, `valid` stays false and one
/// warning names it; set, the estimates become valid.
#[test]
fn fused_without_generator_torque_is_invalid_and_warns_once() {
    let log = Recorder::default();
    let dir = tempfile::tempdir().unwrap();
    synthetic::fused_calibration()
        .save(&dir.path().join("calibration.json"))
        .unwrap();
    let mut inst = Instance::new(Box::new(log.clone()), true, Some(dir.path().to_path_buf()))
        .map_err(|(_, e)| e)
        .unwrap();
    assert_eq!(inst.setup_experiment(0.0), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let out = run(&mut inst, Some(vr::TOWER_TOP_DEFLECTION), 0, 400);
    assert!(
        out.iter().all(|&(_, v)| !v),
        "valid without generator torque"
    );
    let warnings = |log: &Recorder| -> Vec<String> {
        log.0
            .borrow()
            .iter()
            // The monitor's findings (`status`) are warnings too: the one about the
            // input never set is counted.
            .filter(|(s, m)| *s == Status::Warning && m.contains("never set"))
            .map(|(_, m)| m.clone())
            .collect()
    };
    let w = warnings(&log);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("generator_torque"), "{}", w[0]);
    assert!(!w[0].contains("tower_top_deflection"), "{}", w[0]);
    // The synthetic case's rotor turns at 2 rad/s: the torque of Cp 0.48 at 11 m/s.
    let tg =
        0.5 * 1.225 * std::f64::consts::PI * 35.0f64.powi(2) * 11.0f64.powi(3) * 0.45 / 2.0 / 88.0;
    assert_eq!(inst.set::<f64>(&[vr::GENERATOR_TORQUE], &[tg]), Status::Ok);
    let set = run(&mut inst, Some(vr::TOWER_TOP_DEFLECTION), 400, 800);
    assert!(set[799].1, "valid once the generator torque is set");
    let mut out = [0.0; 2];
    assert_eq!(
        inst.get::<f64>(&[vr::WIND_SPEED_STD, vr::AERODYNAMIC_TORQUE], &mut out),
        Status::Ok
    );
    assert!(out[0] > 0.0 && out[0] < 3.0, "wind std {}", out[0]);
    assert!(out[1] > 0.0, "aerodynamic torque {}", out[1]);
    assert_eq!(warnings(&log).len(), 1);
}

/// The synthetic model with a second output: the tower-base moment, here the same
/// modal coordinate seen by a second sensor (so `C` gets a second row and the innovation
/// model a second, independent channel).
fn two_output_instance(log: &Recorder) -> (Instance, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let mut cal = synthetic::calibration(ThrustMethod::Akf);
    let m = &mut cal.tower_model;
    let n = m.order();
    let c0 = m.c.row(0).into_owned();
    m.c = nalgebra::DMatrix::from_fn(2, n, |_, j| c0[j]);
    m.d = nalgebra::DMatrix::zeros(2, 1);
    let k0 = m.k.column(0).into_owned();
    m.k = nalgebra::DMatrix::from_fn(n, 2, |i, _| 0.5 * k0[i]);
    let re = m.innovation_covariance[(0, 0)];
    m.innovation_covariance = nalgebra::DMatrix::from_diagonal_element(2, 2, re);
    m.output_scale = vec![m.output_scale[0]; 2];
    m.output_offset = vec![m.output_offset[0]; 2];
    m.output_channels = vec!["TTDspFA".into(), "TwrBsMyt".into()];
    cal.save(&dir.path().join("calibration.json")).unwrap();
    let mut inst = Instance::new(Box::new(log.clone()), true, Some(dir.path().to_path_buf()))
        .map_err(|(_, e)| e)
        .unwrap();
    assert_eq!(inst.setup_experiment(0.0), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    (inst, dir)
}

#[test]
fn a_model_with_two_tower_signals_runs_in_the_fmu_and_needs_both() {
    let log = Recorder::default();
    let (mut inst, _d) = two_output_instance(&log);
    let case = synthetic::case(30.0, 3);
    let ts = inst.calibration().tower_model.sample_time_s;
    let steps = 2000;
    let mut estimate = Vec::new();
    for k in 0..steps {
        // The moment input is set only from step 400 on.
        let mut vrs = vec![vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH];
        let mut vals = vec![
            case.deflection_m[k],
            case.rotor_speed_rad_s[k],
            case.pitch_rad[k],
        ];
        if k >= 400 {
            vrs.push(vr::TOWER_BASE_MOMENT);
            vals.push(case.deflection_m[k]);
        }
        assert_eq!(inst.set::<f64>(&vrs, &vals), Status::Ok);
        // Warning on a step where the consistency monitor logs a new finding (here: an
        // input the model reads not set, or out of range).
        let st = inst.do_step(k as f64 * ts, ts);
        assert!(matches!(st, Status::Ok | Status::Warning), "{st:?}");
        let mut t = [0.0];
        let mut v = [0];
        assert_eq!(inst.get::<f64>(&[vr::THRUST], &mut t), Status::Ok);
        assert_eq!(inst.get::<bool>(&[vr::VALID], &mut v), Status::Ok);
        assert!(
            k >= 400 || v[0] == 0,
            "valid at step {k} without the moment"
        );
        estimate.push((t[0], v[0] != 0));
    }
    let warnings: Vec<String> = log
        .0
        .borrow()
        .iter()
        // The monitor's findings (`status`) are warnings too: the one about the
        // input never set is counted.
        .filter(|(s, m)| *s == Status::Warning && m.contains("never set"))
        .map(|(_, m)| m.clone())
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("tower_base_moment"), "{}", warnings[0]);
    assert!(estimate[steps - 1].1, "valid once both inputs are set");
    // Both signals carry the same deflection: the estimate follows the true thrust as
    // well as the one-output model's does.
    let (mut one, _d1) = instance("TTDspFA", &Recorder::default());
    let reference = run(&mut one, Some(vr::TOWER_TOP_DEFLECTION), 0, steps);
    let truth = &case.thrust_n[800..steps];
    let two: Vec<f64> = estimate[800..].iter().map(|e| e.0).collect();
    let one: Vec<f64> = reference[800..].iter().map(|e| e.0).collect();
    let corr_two = towerwse::signal::correlation(&two, truth).unwrap();
    let corr_one = towerwse::signal::correlation(&one, truth).unwrap();
    assert!(
        corr_one > 0.8 && corr_two > corr_one - 0.02,
        "thrust correlation: two outputs {corr_two}, one output {corr_one}"
    );
}
