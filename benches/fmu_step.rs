//! One `fmi2DoStep` through the C ABI of the FMU's shared library, loaded with
//! `libloading` as a master would, for tower models of order 2, 4 and 8 and the three
//! estimators (kf-rls, akf, fused: the synthetic rotor's BEM-sized Ct/Cq table); and one full communication step (`fmi2SetReal` of the three inputs,
//! `fmi2DoStep`, `fmi2GetReal` of four outputs) on the synthetic case, beside the same
//! cycle on a trivial FMU (`y = k u`, `benches/support/trivial_fmu.c`, compiled here with
//! `cc -O2`): the reference the estimator's cycle is compared with.
//!
//! Models of order 4 and 8 add stable, lightly damped modes (2.9, 4.5, 7.0 Hz) to the
//! synthetic 0.4 Hz mode: block-diagonal `A`, the deflection the sum of the modal
//! coordinates, the innovation gain from the Riccati equation as
//! `SyntheticTower::tower_model` makes it for one mode.
//!
//! Two inverters: the synthetic calibration's exact `table` (a bisection on a 601 × 51
//! Ct table, the reference) and an `mlp` of the paper's size (10 tanh neurons; weights
//! arbitrary, for timing only: evaluation cost does not depend on them).
//!
//! The same communication step through the FMI 3.0 ABI of the same library
//! (`fmi3SetFloat64`, `fmi3DoStep`, `fmi3GetFloat64`), group `SetFloat64+DoStep+GetFloat64`.
//!
//! Run with `cargo bench --bench fmu_step`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fmi_sys::fmi2::*;
use nalgebra::DMatrix;
use std::ffi::CString;
use std::path::Path;
use std::time::Duration;
use towerwse::calibration::ThrustMethod;
use towerwse::fmu::variables::{vr, GUID};
use towerwse::inverter::{Domain, Inverter, Mlp};
use towerwse::linalg::dare;
use towerwse::model::TowerModel;
#[path = "../tests/support/synthetic.rs"]
mod synthetic;
use synthetic::SyntheticTower;

/// A tower model with the synthetic mode and `order / 2 - 1` further modes.
fn tower_model(order: usize) -> TowerModel {
    let base = SyntheticTower::default();
    let extra = [(2.9, 0.01, 4.0e4), (4.5, 0.01, 6.0e4), (7.0, 0.015, 8.0e4)];
    let mut modes = vec![base];
    for &(f, z, m) in extra.iter().take(order / 2 - 1) {
        modes.push(SyntheticTower {
            frequency_hz: f,
            damping_ratio: z,
            modal_mass_kg: m,
            ..base
        });
    }
    let n = 2 * modes.len();
    let (mean_thrust, thrust_scale, thrust_step_std, noise, y_scale) =
        (2.0e5, 1.0e5, 2.0e3, 0.003, 0.05);
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 1);
    let mut c = DMatrix::zeros(1, n);
    let mut compliance = 0.0;
    for (i, m) in modes.iter().enumerate() {
        let (ai, bi) = m.discrete();
        a.view_mut((2 * i, 2 * i), (2, 2)).copy_from(&ai);
        b.view_mut((2 * i, 0), (2, 1))
            .copy_from(&(bi * (thrust_scale / y_scale)));
        c[(0, 2 * i)] = 1.0;
        compliance += m.compliance_m_per_n();
    }
    let q = &b * b.transpose() * (thrust_step_std / thrust_scale).powi(2);
    let r = DMatrix::from_element(1, 1, (noise / y_scale).powi(2));
    let s = DMatrix::zeros(n, 1);
    let p = dare(&a, &c, &q, &r, &s).expect("stable, observable modes have a Riccati solution");
    let re = &c * &p * c.transpose() + &r;
    let k = &a * &p * c.transpose() * re.clone().try_inverse().expect("Re > 0");
    TowerModel {
        sample_time_s: base.sample_time_s,
        a,
        b,
        c,
        d: DMatrix::zeros(1, 1),
        k,
        innovation_covariance: re,
        input_scale_n: thrust_scale,
        input_offset_n: mean_thrust,
        output_scale: vec![y_scale],
        output_offset: vec![mean_thrust * compliance],
        output_channels: vec!["TTDspFA".into()],
    }
}

/// A 10-neuron tanh network over the synthetic rotor's range (timing only).
fn mlp_inverter() -> Inverter {
    let w = 10;
    let f = |i: usize, k: f64| ((i as f64 + 1.0) * k).sin();
    Inverter::Mlp {
        network: Mlp {
            input_min: [0.0, 0.0],
            input_max: [0.1, 0.5],
            output_min: 1.0,
            output_max: 16.0,
            hidden_weights: (0..w).map(|i| [f(i, 0.7), f(i, 1.3)]).collect(),
            hidden_biases: (0..w).map(|i| f(i, 0.3)).collect(),
            output_weights: (0..w).map(|i| 0.1 * f(i, 2.1)).collect(),
            output_bias: 0.0,
        },
        domain: Domain {
            pitch_rad: vec![0.0, 0.5],
            ratio_min: vec![0.0, 0.0],
            ratio_max: vec![0.1, 0.1],
        },
    }
}

#[derive(Clone, Copy)]
enum Inv {
    Table,
    Mlp,
}

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Setup =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status;
type Mode = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type Free = unsafe extern "C" fn(fmi2Component);
type SetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status;
type GetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status;

/// The FMU's functions, resolved once from the loaded library.
struct Api {
    _lib: libloading::Library,
    instantiate: Instantiate,
    setup: Setup,
    enter: Mode,
    exit: Mode,
    free: Free,
    set_real: SetReal,
    get_real: GetReal,
    do_step: DoStep,
}

impl Api {
    fn load(path: &Path) -> Api {
        // SAFETY: the crate's own cdylib; its initialisers have no preconditions, and the
        // symbols have the FMI 2.0 signatures (checked in the crate against fmi-sys).
        unsafe {
            let lib = libloading::Library::new(path).expect("the FMU library loads");
            macro_rules! sym {
                ($name:literal) => {
                    *lib.get($name)
                        .expect(concat!("exported: ", stringify!($name)))
                };
            }
            Api {
                instantiate: sym!(b"fmi2Instantiate\0"),
                setup: sym!(b"fmi2SetupExperiment\0"),
                enter: sym!(b"fmi2EnterInitializationMode\0"),
                exit: sym!(b"fmi2ExitInitializationMode\0"),
                free: sym!(b"fmi2FreeInstance\0"),
                set_real: sym!(b"fmi2SetReal\0"),
                get_real: sym!(b"fmi2GetReal\0"),
                do_step: sym!(b"fmi2DoStep\0"),
                _lib: lib,
            }
        }
    }
}

/// An initialised instance on a calibration written to its own resources folder.
struct Fmu<'a> {
    api: &'a Api,
    c: fmi2Component,
    _resources: Option<tempfile::TempDir>,
    ts: f64,
    t: f64,
    inputs: [u32; 3],
    outputs: [u32; 4],
}

impl<'a> Fmu<'a> {
    fn new(api: &'a Api, order: usize, method: ThrustMethod, inv: Inv) -> Fmu<'a> {
        let mut cal = match method {
            ThrustMethod::Fused => synthetic::fused_calibration(),
            m => synthetic::calibration(m),
        };
        cal.tower_model = tower_model(order);
        if let Inv::Mlp = inv {
            cal.inverter = mlp_inverter();
        }
        Fmu::with_calibration(api, cal)
    }

    /// An initialised instance of the shipped default calibration `name`
    /// (`calibrations/NAME.json`), its thrust estimator replaced by `method`.
    fn shipped(api: &'a Api, name: &str, method: ThrustMethod) -> Fmu<'a> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("calibrations")
            .join(format!("{name}.json"));
        let mut cal = towerwse::calibration::Calibration::load(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        cal.thrust_estimator.method = method;
        Fmu::with_calibration(api, cal)
    }

    /// An initialised instance on `cal`, written to its own resources folder.
    fn with_calibration(api: &'a Api, cal: towerwse::calibration::Calibration) -> Fmu<'a> {
        let method = cal.thrust_estimator.method;
        if let Err(e) = towerwse::fmu::admission::admit(&cal) {
            panic!("the FMU would refuse the bench's calibration: {e}");
        }
        let dir = tempfile::tempdir().expect("a temporary folder");
        cal.save(&dir.path().join("calibration.json"))
            .expect("the calibration is valid");
        let uri = CString::new(format!("file://{}", dir.path().display())).expect("no NUL");
        let guid = CString::new(GUID).expect("no NUL");
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        // SAFETY: valid C strings and callbacks; the instance is freed in Drop.
        let c = unsafe {
            (api.instantiate)(
                c"bench".as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "instantiation failed");
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((api.setup)(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!((api.enter)(c), 0);
            assert_eq!((api.exit)(c), 0);
        }
        let mut f = Fmu {
            api,
            c,
            _resources: Some(dir),
            ts: cal.tower_model.sample_time_s,
            t: 0.0,
            inputs: [vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH],
            outputs: [
                vr::THRUST,
                vr::THRUST_STD,
                vr::WIND_SPEED,
                vr::TIP_SPEED_RATIO,
            ],
        };
        f.set_inputs(cal.tower_model.output_offset[0], 2.0, 0.02);
        if method == ThrustMethod::Fused {
            // About the torque of the synthetic rotor at 11 m/s and 2 rad/s.
            let tg = [5.9e3];
            // SAFETY: a live instance and an array of length 1.
            let s = unsafe { (api.set_real)(c, [vr::GENERATOR_TORQUE].as_ptr(), 1, tg.as_ptr()) };
            assert_eq!(s, 0);
        }
        f
    }

    /// An initialised instance of the trivial reference FMU.
    fn trivial(api: &'a Api) -> Fmu<'a> {
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        // SAFETY: valid C strings and callbacks; the instance is freed in Drop.
        let c = unsafe {
            (api.instantiate)(
                c"trivial".as_ptr(),
                fmi2Type_fmi2CoSimulation,
                c"".as_ptr(),
                c"".as_ptr(),
                &callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "instantiation failed");
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((api.setup)(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!((api.enter)(c), 0);
            assert_eq!((api.exit)(c), 0);
        }
        Fmu {
            api,
            c,
            _resources: None,
            ts: 0.0125,
            t: 0.0,
            inputs: [0, 1, 2],
            outputs: [0, 1, 2, 3],
        }
    }

    fn set_inputs(&mut self, deflection: f64, omega: f64, pitch: f64) {
        let vrs = self.inputs;
        let u = [deflection, omega, pitch];
        // SAFETY: a live instance and arrays of length 3.
        let s = unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), 3, u.as_ptr()) };
        assert_eq!(s, 0);
    }

    fn step(&mut self) {
        // SAFETY: a live, initialised instance.
        let s = unsafe { (self.api.do_step)(self.c, self.t, self.ts, 1) };
        debug_assert_eq!(s, 0);
        self.t += self.ts;
    }

    fn outputs(&mut self, out: &mut [f64; 4]) {
        let vrs = self.outputs;
        // SAFETY: a live instance and arrays of length 4.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), 4, out.as_mut_ptr()) };
        debug_assert_eq!(s, 0);
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.api.free)(self.c) };
    }
}

/// Compile the trivial reference FMU into `dir` with the system C compiler.
fn trivial_library(dir: &Path) -> std::path::PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/support/trivial_fmu.c");
    let out = dir.join("libtrivial_fmu.so");
    let status = std::process::Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .args(["-O2", "-shared", "-fPIC", "-o"])
        .arg(&out)
        .arg(&src)
        .status()
        .expect("a C compiler (`cc`, or $CC) builds the trivial reference FMU");
    assert!(status.success(), "cc failed on {}", src.display());
    out
}

fn bench(c: &mut Criterion) {
    let lib = towerwse::package::fmu::find_library().expect("cargo bench builds the cdylib");
    let api = Api::load(&lib);
    let methods = [ThrustMethod::Akf, ThrustMethod::KfRls, ThrustMethod::Fused];

    let mut g = c.benchmark_group("fmi2DoStep");
    let cases = [
        (Inv::Table, "table", 2),
        (Inv::Mlp, "mlp", 2),
        (Inv::Mlp, "mlp", 4),
        (Inv::Mlp, "mlp", 8),
    ];
    for (inv, inv_name, order) in cases {
        for method in methods {
            let mut fmu = Fmu::new(&api, order, method, inv);
            let id = BenchmarkId::new(format!("{}/{inv_name}", method.name()), order);
            g.bench_function(id, |b| b.iter(|| fmu.step()));
        }
    }
    g.finish();

    let case = synthetic::case(60.0, 5);
    let trivial_dir = tempfile::tempdir().expect("a temporary folder");
    let trivial_api = Api::load(&trivial_library(trivial_dir.path()));
    let mut g = c.benchmark_group("SetReal+DoStep+GetReal");
    let mut cycles = Vec::new();
    for method in [
        None,
        Some(ThrustMethod::Akf),
        Some(ThrustMethod::KfRls),
        Some(ThrustMethod::Fused),
    ] {
        let (fmu, id) = match method {
            None => (
                Fmu::trivial(&trivial_api),
                BenchmarkId::new("trivial-y=ku", 1),
            ),
            Some(m) => (
                Fmu::new(&api, 2, m, Inv::Table),
                BenchmarkId::new(format!("{}/table", m.name()), 2),
            ),
        };
        cycles.push((fmu, id));
    }
    // The shipped defaults (fused; tower orders 2 and 6), and the WindPACT's model and MLP
    // inverter with the two-stage thrust estimators.
    for (name, m, order) in [
        ("windpact-1.5mw", ThrustMethod::Fused, 2),
        ("nrel-5mw", ThrustMethod::Fused, 6),
        ("windpact-1.5mw", ThrustMethod::Akf, 2),
        ("windpact-1.5mw", ThrustMethod::KfRls, 2),
    ] {
        let fmu = Fmu::shipped(&api, name, m);
        let id = BenchmarkId::new(format!("{}/{name}-default", m.name()), order);
        cycles.push((fmu, id));
    }
    for (mut fmu, id) in cycles {
        let mut k = 0;
        let mut out = [0.0; 4];
        g.bench_function(id, |b| {
            b.iter(|| {
                let i = k % case.deflection_m.len();
                fmu.set_inputs(
                    case.deflection_m[i],
                    case.rotor_speed_rad_s[i],
                    case.pitch_rad[i],
                );
                fmu.step();
                fmu.outputs(&mut out);
                k += 1;
                out[0]
            })
        });
    }
    g.finish();
}

type Instantiate3 = unsafe extern "C" fn(
    fmi_sys::fmi3::fmi3String,
    fmi_sys::fmi3::fmi3String,
    fmi_sys::fmi3::fmi3String,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    fmi_sys::fmi3::fmi3InstanceEnvironment,
    fmi_sys::fmi3::fmi3LogMessageCallback,
    fmi_sys::fmi3::fmi3IntermediateUpdateCallback,
) -> fmi_sys::fmi3::fmi3Instance;
type Enter3 = unsafe extern "C" fn(fmi_sys::fmi3::fmi3Instance, bool, f64, f64, bool, f64) -> u32;
type Mode3 = unsafe extern "C" fn(fmi_sys::fmi3::fmi3Instance) -> u32;
type Free3 = unsafe extern "C" fn(fmi_sys::fmi3::fmi3Instance);
type SetFloat64 =
    unsafe extern "C" fn(fmi_sys::fmi3::fmi3Instance, *const u32, usize, *const f64, usize) -> u32;
type GetFloat64 =
    unsafe extern "C" fn(fmi_sys::fmi3::fmi3Instance, *const u32, usize, *mut f64, usize) -> u32;
type DoStep3 = unsafe extern "C" fn(
    fmi_sys::fmi3::fmi3Instance,
    f64,
    f64,
    bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> u32;

/// An initialised FMI 3.0 instance of the library, with its functions.
struct Fmu3 {
    _lib: libloading::Library,
    _resources: tempfile::TempDir,
    c: fmi_sys::fmi3::fmi3Instance,
    free: Free3,
    set: SetFloat64,
    get: GetFloat64,
    do_step: DoStep3,
    ts: f64,
    t: f64,
}

impl Fmu3 {
    fn new(path: &Path, method: ThrustMethod) -> Fmu3 {
        let cal = synthetic::calibration(method);
        let dir = tempfile::tempdir().expect("a temporary folder");
        cal.save(&dir.path().join("calibration.json"))
            .expect("the calibration is valid");
        let res = CString::new(format!("{}/", dir.path().display())).expect("no NUL");
        let token = CString::new(GUID).expect("no NUL");
        // SAFETY: the crate's own cdylib with the FMI 3.0 signatures (checked in the crate
        // against fmi-sys); valid C strings; the instance is freed in Drop.
        unsafe {
            let lib = libloading::Library::new(path).expect("the FMU library loads");
            let instantiate: Instantiate3 = *lib.get(b"fmi3InstantiateCoSimulation\0").unwrap();
            let enter: Enter3 = *lib.get(b"fmi3EnterInitializationMode\0").unwrap();
            let exit: Mode3 = *lib.get(b"fmi3ExitInitializationMode\0").unwrap();
            let c = instantiate(
                c"bench3".as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                None,
            );
            assert!(!c.is_null(), "instantiation failed");
            assert_eq!(enter(c, false, 0.0, 0.0, false, 0.0), 0);
            assert_eq!(exit(c), 0);
            Fmu3 {
                free: *lib.get(b"fmi3FreeInstance\0").unwrap(),
                set: *lib.get(b"fmi3SetFloat64\0").unwrap(),
                get: *lib.get(b"fmi3GetFloat64\0").unwrap(),
                do_step: *lib.get(b"fmi3DoStep\0").unwrap(),
                _lib: lib,
                _resources: dir,
                c,
                ts: cal.tower_model.sample_time_s,
                t: 0.0,
            }
        }
    }

    /// `fmi3SetFloat64` of the three inputs, `fmi3DoStep`, `fmi3GetFloat64` of four
    /// outputs.
    fn cycle(&mut self, u: [f64; 3], out: &mut [f64; 4]) {
        let ins = [vr::TOWER_TOP_DEFLECTION, vr::ROTOR_SPEED, vr::BLADE_PITCH];
        let outs = [
            vr::THRUST,
            vr::THRUST_STD,
            vr::WIND_SPEED,
            vr::TIP_SPEED_RATIO,
        ];
        let (mut e, mut term, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: a live instance; arrays of the lengths passed; live out pointers.
        unsafe {
            let s = (self.set)(self.c, ins.as_ptr(), 3, u.as_ptr(), 3);
            debug_assert_eq!(s, 0);
            let s = (self.do_step)(
                self.c, self.t, self.ts, true, &mut e, &mut term, &mut early, &mut last,
            );
            debug_assert_eq!(s, 0);
            let s = (self.get)(self.c, outs.as_ptr(), 4, out.as_mut_ptr(), 4);
            debug_assert_eq!(s, 0);
        }
        self.t += self.ts;
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.free)(self.c) };
    }
}

fn bench_fmi3(c: &mut Criterion) {
    let lib = towerwse::package::fmu::find_library().expect("cargo bench builds the cdylib");
    let case = synthetic::case(60.0, 5);
    let mut g = c.benchmark_group("SetFloat64+DoStep+GetFloat64");
    for m in [ThrustMethod::Akf, ThrustMethod::KfRls] {
        let mut fmu = Fmu3::new(&lib, m);
        let mut k = 0;
        let mut out = [0.0; 4];
        let id = BenchmarkId::new(format!("{}/table", m.name()), 2);
        g.bench_function(id, |b| {
            b.iter(|| {
                let i = k % case.deflection_m.len();
                fmu.cycle(
                    [
                        case.deflection_m[i],
                        case.rotor_speed_rad_s[i],
                        case.pitch_rad[i],
                    ],
                    &mut out,
                );
                k += 1;
                out[0]
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1))
        .sample_size(30);
    targets = bench, bench_fmi3
}
criterion_main!(benches);
