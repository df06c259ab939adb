//! Training speed of the inverter models on a synthetic rotor table.
//!
//! `cargo bench --bench train`: Levenberg-Marquardt MLP (width 10) on about 20 000 samples
//! for a fixed 50 epochs (no early stopping), one LM epoch on 50 000 samples, and an RBF
//! fit on 20 000 samples.

use criterion::{criterion_group, criterion_main, Criterion};
use towerwse::aero::RotorTable;
use towerwse::train::{
    dataset_from_table, train_mlp, train_rbf, Dataset, DatasetOptions, RbfOptions, TrainOptions,
};

fn table() -> RotorTable {
    let tsr: Vec<f64> = (0..=60).map(|i| 2.0 + 0.2 * i as f64).collect();
    let pitch_rad: Vec<f64> = (0..=15).map(|i| 0.02 * i as f64).collect();
    let mut ct = Vec::new();
    for &b in &pitch_rad {
        for &l in &tsr {
            ct.push(0.9 * (1.0 - (-0.35 * l).exp()) * (-b / 0.25).exp());
        }
    }
    let n = ct.len();
    RotorTable {
        tsr,
        pitch_rad,
        cp: vec![0.0; n],
        ct,
        cq: vec![0.0; n],
    }
}

fn dataset(n_pitch: usize, n_tsr: usize) -> Dataset {
    let opts = DatasetOptions {
        tsr_min: 3.0,
        tsr_max: 12.0,
        n_pitch,
        n_tsr,
        ..Default::default()
    };
    dataset_from_table(&table(), &opts).expect("dataset").0
}

fn bench(c: &mut Criterion) {
    let ds20 = dataset(101, 270);
    let ds50 = dataset(201, 340);
    let mut g = c.benchmark_group("train");
    g.sample_size(10);
    let fixed = |max_epochs| TrainOptions {
        max_epochs,
        val_fraction: 0.0,
        test_fraction: 0.0,
        min_grad: 0.0,
        ..Default::default()
    };
    g.bench_function(format!("mlp_lm_50_epochs_{}_samples", ds20.len()), |b| {
        b.iter(|| train_mlp(&ds20, &fixed(50)).expect("train"))
    });
    g.bench_function(format!("mlp_lm_1_epoch_{}_samples", ds50.len()), |b| {
        b.iter(|| train_mlp(&ds50, &fixed(1)).expect("train"))
    });
    g.bench_function(format!("rbf_60_centres_{}_samples", ds20.len()), |b| {
        b.iter(|| train_rbf(&ds20, &RbfOptions::default()).expect("train"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
