//! Speed of the BEM element solve and of a 30 × 30 rotor table.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use towerwse::aero::rotor::{blade_elements, rotor_geometry};
use towerwse::aero::{element, BemOptions, RotorModel, Turbine};

fn bench(c: &mut Criterion) {
    let t = Turbine::builtin("nrel-5mw").expect("builtin turbine");
    let els = blade_elements(&t);
    let geo = rotor_geometry(&t);
    let opts = BemOptions::default();
    let rho = t.environment.air_density_kg_m3;
    let omega = 7.5 * 10.0 / t.rotor.rotor_radius_m;
    let el = els[12];
    let polar = &t.airfoils[el.airfoil];
    c.bench_function("bem element (5MW, r = 44.6 m, tsr 7.5)", |b| {
        b.iter(|| {
            element(
                black_box(&geo),
                black_box(&el),
                polar,
                black_box(10.0),
                black_box(omega * el.radius_m),
                black_box(0.0),
                rho,
                &opts,
            )
        })
    });
    c.bench_function("bem blade, all 19 elements (5MW, tsr 7.5)", |b| {
        b.iter(|| {
            let mut thrust = 0.0;
            for e in &els {
                let l = element(
                    &geo,
                    e,
                    &t.airfoils[e.airfoil],
                    10.0,
                    omega * e.radius_m,
                    0.0,
                    rho,
                    &opts,
                );
                thrust += l.normal_force_per_length_n_m * e.span_m;
            }
            black_box(thrust)
        })
    });
    let tsr: Vec<f64> = (0..30).map(|i| 2.0 + 0.4 * i as f64).collect();
    let pitch: Vec<f64> = (0..30)
        .map(|i| (-2.0 + 1.0 * i as f64).to_radians())
        .collect();
    let m = RotorModel::new(&t, opts);
    let mut g = c.benchmark_group("rotor table");
    g.sample_size(20);
    g.bench_function("rotor_table 30 x 30 (5MW)", |b| {
        b.iter(|| m.table(black_box(&tsr), black_box(&pitch)).expect("table"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
