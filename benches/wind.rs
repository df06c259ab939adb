//! Turbulent wind generation and sampling.
//!
//! `cargo bench --bench wind`. The main case is the issue's: a 15 × 15 grid (84 m square, the
//! WindPACT 1.5 MW TurbSim grid), 12 m/s, IEC class B, 660 s at 0.05 s (13 200 samples).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use towerwse::wind::{GridSpec, IecTurbulenceClass, TurbulenceConfig, TurbulenceLevel, WindSource};

fn config(nt: usize, tolerance: f64) -> TurbulenceConfig {
    let mut c = TurbulenceConfig::new(
        84.0,
        12.0,
        TurbulenceLevel::Iec(IecTurbulenceClass::B),
        GridSpec::square(15, 84.0),
    );
    c.nt = nt;
    c.coherence_tolerance = tolerance;
    c
}

fn generation(c: &mut Criterion) {
    let mut g = c.benchmark_group("wind_generate");
    g.sample_size(10);
    let binned = config(13_200, 0.005);
    g.bench_function("15x15x13200_binned_eps0.005", |b| {
        b.iter(|| black_box(binned.generate()))
    });
    let fine = config(13_200, 0.001);
    g.bench_function("15x15x13200_binned_eps0.001", |b| {
        b.iter(|| black_box(fine.generate()))
    });
    // Exact (a Cholesky at every frequency) on a tenth of the record: scale the time by 10.
    let exact = config(1_320, 0.0);
    g.bench_function("15x15x1320_exact", |b| {
        b.iter(|| black_box(exact.generate()))
    });
    g.finish();
}

fn sampling(c: &mut Criterion) {
    let field = match config(2_000, 0.005).generate() {
        Ok(f) => f,
        Err(e) => panic!("bench field: {e}"),
    };
    c.bench_function("wind_field_velocity_1000_points", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for i in 0..1000 {
                let t = 0.037 * i as f64;
                let [u, _, _] = field.velocity(t, -30.0 + 0.06 * i as f64, 50.0 + 0.05 * i as f64);
                s += u;
            }
            black_box(s)
        })
    });
}

criterion_group!(benches, generation, sampling);
criterion_main!(benches);
