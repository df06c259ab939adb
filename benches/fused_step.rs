//! One step of the fused extended Kalman filter ([`towerwse::estimator::fused`]) for
//! tower models of order 2, 4 and 8 (the synthetic 0.4 Hz mode plus stiff, lightly damped
//! modes), on a BEM-sized aerodynamic table (λ 1..18 by 0.25, β 0..30° by 0.5°).
//!
//! Run with `cargo bench --bench fused_step`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DMatrix;
use std::hint::black_box;
use towerwse::estimator::aero_surface::RotorAero;
use towerwse::estimator::fused::{Drivetrain, FusedFilter, FusedInputs, FusedSettings};
use towerwse::model::TowerModel;
#[path = "../tests/support/synthetic.rs"]
mod synthetic;
use synthetic::SyntheticTower;

fn model(order: usize) -> TowerModel {
    let base = SyntheticTower::default().tower_model(2.0e5, 1.0e5, 2.0e3, 0.003);
    let n = order;
    let mut m = base.clone();
    m.a = DMatrix::zeros(n, n);
    m.b = DMatrix::zeros(n, 1);
    m.c = DMatrix::zeros(1, n);
    m.k = DMatrix::zeros(n, 1);
    m.a.view_mut((0, 0), (2, 2)).copy_from(&base.a);
    m.b.view_mut((0, 0), (2, 1)).copy_from(&base.b);
    m.k.view_mut((0, 0), (2, 1)).copy_from(&base.k);
    m.c[(0, 0)] = 1.0;
    for i in (2..n).step_by(2) {
        // A stable, lightly damped rotation for each further mode.
        let (s, c) = (0.2 + 0.1 * i as f64).sin_cos();
        let r = 0.995;
        m.a[(i, i)] = r * c;
        m.a[(i, i + 1)] = -r * s;
        m.a[(i + 1, i)] = r * s;
        m.a[(i + 1, i + 1)] = r * c;
        m.b[(i, 0)] = 0.01;
        m.c[(0, i)] = 0.1;
    }
    m
}

fn aero() -> RotorAero {
    let tsr: Vec<f64> = (0..=68).map(|i| 1.0 + 0.25 * i as f64).collect();
    let pitch: Vec<f64> = (0..=60).map(|i| (0.5 * i as f64).to_radians()).collect();
    let (mut ct, mut cq) = (Vec::new(), Vec::new());
    for &b in &pitch {
        for &l in &tsr {
            let cp = 0.48 * (-((l - 7.5) / 4.0f64).powi(2)).exp() * (-b / 0.3f64).exp();
            ct.push(0.9 * (1.0 - (-0.3 * l).exp()) * (-b / 0.25f64).exp());
            cq.push(cp / l);
        }
    }
    RotorAero::new(&tsr, &pitch, &ct, &cq, 35.0).unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("fused_step");
    for order in [2usize, 4, 8] {
        let drive = Drivetrain {
            inertia_kg_m2: 3.2e6,
            gearbox_ratio: 88.0,
            gearbox_efficiency: 1.0,
        };
        // The wind as a low-pass process (τ_v = 1.5 s, as the 5 MW's tuning chose): the
        // same work as a random walk, and the setting the FMU most often runs with.
        let settings = FusedSettings {
            wind_time_constant_s: 1.5,
            ..FusedSettings::default()
        };
        let mut f = FusedFilter::new(&model(order), aero(), drive, settings).expect("filter");
        // A steady operating point: the generator torque balances the rotor's at 11 m/s,
        // the deflection the tower's under its thrust, with a small ripple (the filter
        // stays started, as in operation).
        let loads = f.aero().loads(11.0, 2.1, 0.05, 1.225);
        let inp = FusedInputs {
            rotor_speed_rad_s: 2.1,
            blade_pitch_rad: 0.05,
            generator_torque_n_m: loads.torque_n_m / drive.gearbox_ratio,
            air_density_kg_m3: 1.225,
        };
        let m = model(order);
        let y0 = m.output_offset[0]
            + SyntheticTower::default().compliance_m_per_n() * (loads.thrust_n - m.input_offset_n);
        let mut k = 0u64;
        g.bench_with_input(BenchmarkId::from_parameter(order), &order, |b, _| {
            b.iter(|| {
                k += 1;
                let y = y0 * (1.0 + 0.01 * ((k % 100) as f64 / 100.0));
                black_box(f.step(black_box(&[y]), black_box(&inp)))
            })
        });
        f.step(&[y0], &inp);
        assert!(f.step(&[y0], &inp).inside, "the filter runs on the table");
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
