//! A step allocates nothing: a counting global allocator, armed per thread, sees no
//! allocation in `WindSpeedEstimator::step`, in `Instance`'s per-step calls, or in the
//! exported C functions a master calls every communication step (`fmi2SetReal`,
//! `fmi2DoStep`, `fmi2GetReal`, `fmi2GetBoolean`, and their FMI 3.0 counterparts
//! `fmi3SetFloat64`, `fmi3DoStep`, `fmi3GetFloat64`, `fmi3GetBoolean`), for both thrust
//! estimators, and in the fused estimator's step and FMI 2.0 cycle.
//!
//! The C functions are the crate's `#[no_mangle]` exports, linked from the rlib.

mod support;
use support::synthetic;

use fmi_sys::fmi2::*;
use fmi_sys::fmi3::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use towerwse::calibration::{ThrustMethod, ThrustOutput};
use towerwse::estimator::{Measurements, Overrides, WindSpeedEstimator};
use towerwse::fmu::instance::{Instance, Logger, Status};
use towerwse::fmu::variables::{vr, GUID};

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the allocator may run while thread-locals are being torn down.
    let _ = ARMED.try_with(|a| {
        if a.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as ours.
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as ours.
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as ours.
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        note();
        // SAFETY: same contract as ours.
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations (and frees) made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> usize {
    COUNT.with(|c| c.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    COUNT.with(|c| c.get())
}

/// Sanity check of the harness itself: it does see allocations.
#[test]
fn the_counter_counts() {
    let n = allocations(|| {
        let v = std::hint::black_box(vec![1u8; 100]);
        drop(v);
    });
    assert_eq!(n, 2);
}

fn measurements(case: &synthetic::SyntheticCase, k: usize) -> Measurements {
    Measurements {
        tower_top_deflection_m: case.deflection_m[k],
        rotor_speed_rad_s: case.rotor_speed_rad_s[k],
        blade_pitch_rad: case.pitch_rad[k],
        air_density_kg_m3: 1.225,
        ..Measurements::default()
    }
}

#[test]
fn estimator_step_allocates_nothing() {
    let case = synthetic::case(10.0, 1);
    for method in [ThrustMethod::Akf, ThrustMethod::KfRls] {
        let mut est =
            WindSpeedEstimator::new(&synthetic::calibration(method), &Overrides::default())
                .unwrap();
        let mut sum = 0.0;
        let n = allocations(|| {
            for k in 0..case.thrust_n.len() {
                sum += est.step(&measurements(&case, k)).thrust_n;
            }
        });
        assert_eq!(
            n,
            0,
            "{}: {n} allocations in WindSpeedEstimator::step",
            method.name()
        );
        assert!(sum.is_finite() && sum > 0.0);
    }
}

struct Quiet;
impl Logger for Quiet {
    fn log(&self, status: Status, _category: &str, message: &str) {
        assert!(status < Status::Error, "unexpected error: {message}");
    }
}

fn resources(method: ThrustMethod) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    synthetic::calibration(method)
        .save(&dir.path().join("calibration.json"))
        .unwrap();
    dir
}

#[test]
fn instance_step_allocates_nothing() {
    let case = synthetic::case(10.0, 2);
    for method in [ThrustMethod::Akf, ThrustMethod::KfRls] {
        let dir = resources(method);
        let mut inst = Instance::new(Box::new(Quiet), false, Some(dir.path().to_path_buf()))
            .map_err(|(_, e)| e)
            .unwrap();
        assert_eq!(inst.setup_experiment(0.0), Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
        let ts = inst.calibration().tower_model.sample_time_s;
        let outs = [
            vr::THRUST,
            vr::THRUST_STD,
            vr::WIND_SPEED,
            vr::TIP_SPEED_RATIO,
        ];
        let mut vals = [0.0; 4];
        let mut valid = [0];
        let mut last = 0.0;
        let n = allocations(|| {
            for k in 0..case.thrust_n.len() {
                let m = measurements(&case, k);
                let s = [
                    inst.set::<f64>(
                        &[vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH],
                        &[
                            m.tower_top_deflection_m,
                            m.rotor_speed_rad_s,
                            m.blade_pitch_rad,
                        ],
                    ),
                    inst.do_step(k as f64 * ts, ts),
                    inst.get::<f64>(&outs, &mut vals),
                    inst.get::<bool>(&[vr::VALID], &mut valid),
                ];
                assert!(s.iter().all(|&s| s == Status::Ok));
                last = vals[0];
            }
        });
        assert_eq!(n, 0, "{}: {n} allocations in a step cycle", method.name());
        assert!(
            valid[0] != 0 && last > 1e5,
            "the run is real: thrust {last}"
        );
    }
}

// The crate's C exports, linked from the rlib.
extern "C" {
    fn fmi2Instantiate(
        instance_name: fmi2String,
        fmu_type: fmi2Type,
        fmu_guid: fmi2String,
        fmu_resource_location: fmi2String,
        functions: *const fmi2CallbackFunctions,
        visible: fmi2Boolean,
        logging_on: fmi2Boolean,
    ) -> fmi2Component;
    fn fmi2FreeInstance(c: fmi2Component);
    fn fmi2SetupExperiment(
        c: fmi2Component,
        tolerance_defined: fmi2Boolean,
        tolerance: fmi2Real,
        start_time: fmi2Real,
        stop_time_defined: fmi2Boolean,
        stop_time: fmi2Real,
    ) -> fmi2Status;
    fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status;
    fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status;
    fn fmi2SetInteger(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *const fmi2Integer,
    ) -> fmi2Status;
    fn fmi2SetReal(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *const fmi2Real,
    ) -> fmi2Status;
    fn fmi2GetReal(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *mut fmi2Real,
    ) -> fmi2Status;
    fn fmi2GetBoolean(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *mut fmi2Boolean,
    ) -> fmi2Status;
    fn fmi2DoStep(
        c: fmi2Component,
        current_communication_point: fmi2Real,
        communication_step_size: fmi2Real,
        no_set_fmu_state_prior_to_current_point: fmi2Boolean,
    ) -> fmi2Status;
}

fn file_uri(p: &Path) -> std::ffi::CString {
    std::ffi::CString::new(format!("file://{}", p.display())).unwrap()
}

#[test]
fn exported_step_functions_allocate_nothing() {
    const OK: fmi2Status = fmi2Status_fmi2OK;
    let case = synthetic::case(10.0, 3);
    // One FMU (akf by default), the method chosen by the enumeration parameter.
    let dir = resources(ThrustMethod::Akf);
    let uri = file_uri(dir.path());
    let guid = std::ffi::CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    for method in [2, 1] {
        // SAFETY: valid strings and callbacks that outlive the instance.
        let c = unsafe {
            fmi2Instantiate(
                c"no-alloc".as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        let ts = synthetic::SyntheticTower::default().sample_time_s;
        let ins = [vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH];
        let outs = [
            vr::THRUST,
            vr::THRUST_STD,
            vr::WIND_SPEED,
            vr::TIP_SPEED_RATIO,
        ];
        let mut vals = [0.0; 4];
        let mut valid = [0];
        // SAFETY: c is a live instance; every array has the length passed with it.
        unsafe {
            assert_eq!(fmi2SetInteger(c, &vr::THRUST_ESTIMATOR, 1, &method), OK);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
        }
        let n = allocations(|| {
            for k in 0..case.thrust_n.len() {
                let m = measurements(&case, k);
                let u = [
                    m.tower_top_deflection_m,
                    m.rotor_speed_rad_s,
                    m.blade_pitch_rad,
                ];
                // SAFETY: as above.
                unsafe {
                    assert_eq!(fmi2SetReal(c, ins.as_ptr(), 3, u.as_ptr()), OK);
                    assert_eq!(fmi2DoStep(c, k as f64 * ts, ts, 1), OK);
                    assert_eq!(fmi2GetReal(c, outs.as_ptr(), 4, vals.as_mut_ptr()), OK);
                    assert_eq!(fmi2GetBoolean(c, &vr::VALID, 1, valid.as_mut_ptr()), OK);
                }
            }
        });
        // SAFETY: c is live and freed once.
        unsafe { fmi2FreeInstance(c) };
        assert_eq!(
            n, 0,
            "method {method}: {n} allocations in the exported step cycle"
        );
        assert!(valid[0] == 1 && vals[0] > 1e5, "the run is real: {vals:?}");
    }
}

// The crate's FMI 3.0 C exports, linked from the rlib.
extern "C" {
    fn fmi3InstantiateCoSimulation(
        instance_name: fmi3String,
        instantiation_token: fmi3String,
        resource_path: fmi3String,
        visible: fmi3Boolean,
        logging_on: fmi3Boolean,
        event_mode_used: fmi3Boolean,
        early_return_allowed: fmi3Boolean,
        required_intermediate_variables: *const fmi3ValueReference,
        n_required_intermediate_variables: usize,
        instance_environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
        intermediate_update: fmi3IntermediateUpdateCallback,
    ) -> fmi3Instance;
    fn fmi3FreeInstance(instance: fmi3Instance);
    fn fmi3EnterInitializationMode(
        instance: fmi3Instance,
        tolerance_defined: fmi3Boolean,
        tolerance: fmi3Float64,
        start_time: fmi3Float64,
        stop_time_defined: fmi3Boolean,
        stop_time: fmi3Float64,
    ) -> fmi3Status;
    fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status;
    fn fmi3SetInt64(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        values: *const fmi3Int64,
        n_values: usize,
    ) -> fmi3Status;
    fn fmi3SetFloat64(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        values: *const fmi3Float64,
        n_values: usize,
    ) -> fmi3Status;
    fn fmi3GetFloat64(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        values: *mut fmi3Float64,
        n_values: usize,
    ) -> fmi3Status;
    fn fmi3GetBoolean(
        instance: fmi3Instance,
        vr: *const fmi3ValueReference,
        nvr: usize,
        values: *mut fmi3Boolean,
        n_values: usize,
    ) -> fmi3Status;
    fn fmi3DoStep(
        instance: fmi3Instance,
        current_communication_point: fmi3Float64,
        communication_step_size: fmi3Float64,
        no_set_fmu_state_prior_to_current_point: fmi3Boolean,
        event_handling_needed: *mut fmi3Boolean,
        terminate_simulation: *mut fmi3Boolean,
        early_return: *mut fmi3Boolean,
        last_successful_time: *mut fmi3Float64,
    ) -> fmi3Status;
}

#[test]
fn exported_fmi3_step_functions_allocate_nothing() {
    const OK: fmi3Status = fmi3Status_fmi3OK;
    let case = synthetic::case(10.0, 3);
    let dir = resources(ThrustMethod::Akf);
    // FMI 3.0 passes a native path with a trailing separator.
    let path = std::ffi::CString::new(format!("{}/", dir.path().display())).unwrap();
    let token = std::ffi::CString::new(GUID).unwrap();
    for method in [2i64, 1] {
        // SAFETY: valid strings; no callbacks.
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"no-alloc-3".as_ptr(),
                token.as_ptr(),
                path.as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                None,
            )
        };
        assert!(!c.is_null());
        let ts = synthetic::SyntheticTower::default().sample_time_s;
        let ins = [vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH];
        let outs = [
            vr::THRUST,
            vr::THRUST_STD,
            vr::WIND_SPEED,
            vr::TIP_SPEED_RATIO,
        ];
        let mut vals = [0.0; 4];
        let mut valid = [false];
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, -1.0);
        // SAFETY: c is a live instance; every array has the length passed with it.
        unsafe {
            assert_eq!(fmi3SetInt64(c, &vr::THRUST_ESTIMATOR, 1, &method, 1), OK);
            assert_eq!(
                fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(fmi3ExitInitializationMode(c), OK);
        }
        let n = allocations(|| {
            for k in 0..case.thrust_n.len() {
                let m = measurements(&case, k);
                let u = [
                    m.tower_top_deflection_m,
                    m.rotor_speed_rad_s,
                    m.blade_pitch_rad,
                ];
                // SAFETY: as above; the out pointers are live locals.
                unsafe {
                    assert_eq!(fmi3SetFloat64(c, ins.as_ptr(), 3, u.as_ptr(), 3), OK);
                    let s = fmi3DoStep(
                        c,
                        k as f64 * ts,
                        ts,
                        true,
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    );
                    assert_eq!(s, OK);
                    assert_eq!(
                        fmi3GetFloat64(c, outs.as_ptr(), 4, vals.as_mut_ptr(), 4),
                        OK
                    );
                    assert_eq!(fmi3GetBoolean(c, &vr::VALID, 1, valid.as_mut_ptr(), 1), OK);
                }
            }
        });
        // SAFETY: c is live and freed once.
        unsafe { fmi3FreeInstance(c) };
        assert_eq!(
            n, 0,
            "method {method}: {n} allocations in the exported FMI 3.0 step cycle"
        );
        assert!(!(event || terminate || early));
        assert!(
            (last - case.thrust_n.len() as f64 * ts).abs() < 1e-9,
            "lastSuccessfulTime {last}"
        );
        assert!(valid[0] && vals[0] > 1e5, "the run is real: {vals:?}");
    }
}

#[test]
fn fused_step_allocates_nothing() {
    let case = synthetic::case(20.0, 4);
    let cal = synthetic::fused_calibration();
    // About the synthetic rotor's torque at 11 m/s and 2 rad/s.
    let tg = 5.9e3;
    let notch = towerwse::calibration::WindNotch {
        blade_count: 3,
        harmonics: 3,
        damping: 0.1,
    };
    for (out, wind_notch) in [
        (ThrustOutput::Filter, None),
        (ThrustOutput::Akf, None),
        (ThrustOutput::Akf, Some(notch)),
    ] {
        let mut c = cal.clone();
        c.fused.as_mut().unwrap().thrust_output = out;
        c.fused.as_mut().unwrap().wind_notch = wind_notch;
        let mut est = WindSpeedEstimator::new(&c, &Overrides::default()).unwrap();
        let mut sum = 0.0;
        let n = allocations(|| {
            for k in 0..case.thrust_n.len() {
                let m = Measurements {
                    generator_torque_n_m: tg,
                    ..measurements(&case, k)
                };
                sum += est.step(&m).wind_speed_m_s;
            }
        });
        assert_eq!(
            n,
            0,
            "fused, thrust output {}, {:?}: {n} allocations in WindSpeedEstimator::step",
            out.name(),
            wind_notch
        );
        assert!(sum.is_finite() && sum > 0.0);
    }

    let dir = tempfile::tempdir().unwrap();
    cal.save(&dir.path().join("calibration.json")).unwrap();
    let mut inst = Instance::new(Box::new(Quiet), false, Some(dir.path().to_path_buf()))
        .map_err(|(_, e)| e)
        .unwrap();
    assert_eq!(inst.setup_experiment(0.0), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    assert_eq!(inst.set::<f64>(&[vr::GENERATOR_TORQUE], &[tg]), Status::Ok);
    let ts = inst.calibration().tower_model.sample_time_s;
    let outs = [
        vr::WIND_SPEED,
        vr::WIND_SPEED_STD,
        vr::AERODYNAMIC_TORQUE,
        vr::THRUST,
    ];
    let mut vals = [0.0; 4];
    let mut valid = [0];
    let n = allocations(|| {
        for k in 0..case.thrust_n.len() {
            let m = measurements(&case, k);
            let s = [
                inst.set::<f64>(
                    &[
                        vr::TOWER_TOP_DEFLECTION,
                        vr::ROTOR_SPEED,
                        vr::BLADE_PITCH,
                        vr::GENERATOR_TORQUE,
                    ],
                    &[
                        m.tower_top_deflection_m,
                        m.rotor_speed_rad_s,
                        m.blade_pitch_rad,
                        tg,
                    ],
                ),
                inst.do_step(k as f64 * ts, ts),
                inst.get::<f64>(&outs, &mut vals),
                inst.get::<bool>(&[vr::VALID], &mut valid),
            ];
            // DoStep may warn (a finding of the consistency monitor); nothing may fail.
            assert!(s.iter().all(|&s| s <= Status::Warning), "{s:?}");
        }
    });
    assert_eq!(n, 0, "fused: {n} allocations in a step cycle");
    assert!(
        valid[0] != 0 && vals[0] > 5.0 && vals[0] < 20.0 && vals[1] > 0.0,
        "the run is real: wind {} m/s, std {} m/s",
        vals[0],
        vals[1]
    );
}

/// The shipped defaults' fused filters (tower orders 2 and 6, each in a kernel of its
/// own size) allocate nothing in a step either.
#[test]
fn default_fused_steps_allocate_nothing() {
    for (turbine, w, tg) in [("windpact-1.5mw", 2.0, 5.9e3), ("nrel-5mw", 1.2, 3.5e4)] {
        let cal = towerwse::defaults::calibration(turbine).unwrap();
        assert_eq!(
            cal.thrust_estimator.method,
            ThrustMethod::Fused,
            "{turbine}"
        );
        let mut est = WindSpeedEstimator::new(&cal, &Overrides::default()).unwrap();
        let y0 = cal.tower_model.output_offset[0];
        let mut sum = 0.0;
        let n = allocations(|| {
            for k in 0..2000 {
                let m = Measurements {
                    tower_top_deflection_m: y0 * (1.0 + 0.1 * (0.37 * k as f64).sin()),
                    rotor_speed_rad_s: w,
                    generator_torque_n_m: tg,
                    air_density_kg_m3: 1.225,
                    ..Measurements::default()
                };
                sum += est.step(&m).wind_speed_m_s;
            }
        });
        assert_eq!(
            n, 0,
            "{turbine}: {n} allocations in WindSpeedEstimator::step"
        );
        assert!(sum.is_finite() && sum > 0.0, "{turbine}: wind sum {sum}");
    }
}
