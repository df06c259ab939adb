//! The built-in simulator: 660 s at 80 Hz (52 801 steps) of the WindPACT 1.5 MW in a
//! turbulent field.
//!
//! `cargo bench --bench sim`. The field is the TurbSim-like 15 × 15 grid over the rotor,
//! 14 m/s, IEC class B, 665 s at 0.05 s, generated once outside the timed loop
//! (`sim_660s_80hz/windpact_turbulent`); `sim_660s_80hz/windpact_with_wind_generation`
//! times the generation and the run together, as `towerwse simulate` does them.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use std::time::Duration;
use towerwse::aero::turbine::Turbine;
use towerwse::sim::{run::simulate_samples, SimOptions};
use towerwse::wind::{GridSpec, IecTurbulenceClass, TurbulenceConfig, TurbulenceLevel};

fn config(t: &Turbine) -> TurbulenceConfig {
    let mut c = TurbulenceConfig::new(
        t.rotor.hub_height_m,
        14.0,
        TurbulenceLevel::Iec(IecTurbulenceClass::B),
        GridSpec::for_rotor(2.0 * t.rotor.rotor_radius_m, 15),
    );
    c.dt_s = 0.05;
    c.nt = 13_300;
    c.seed = 7;
    c
}

fn sim(c: &mut Criterion) {
    let turbine = match Turbine::builtin("windpact-1.5mw") {
        Ok(t) => t,
        Err(e) => panic!("built-in turbine: {e}"),
    };
    let cfg = config(&turbine);
    let field = match cfg.generate() {
        Ok(f) => f,
        Err(e) => panic!("bench field: {e}"),
    };
    let opts = SimOptions {
        duration_s: 660.0,
        dt_s: 0.0125,
        initial_wind_m_s: 14.0,
        progress: false,
    };
    let mut g = c.benchmark_group("sim_660s_80hz");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(40));
    g.bench_function("windpact_turbulent", |b| {
        b.iter(|| black_box(simulate_samples(&turbine, &field, &opts).map(|s| s.len())))
    });
    g.bench_function("windpact_with_wind_generation", |b| {
        b.iter(|| {
            let f = cfg.generate().ok();
            black_box(f.map(|f| simulate_samples(&turbine, &f, &opts).map(|s| s.len())))
        })
    });
    g.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
