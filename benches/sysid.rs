//! Speed of subspace identification: 48,000 samples (10 min at 80 Hz), horizon 40 block
//! rows, one input (thrust), one output (deflection), automatic order.
//!
//! `cargo bench --bench sysid`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use towerwse::sysid::{gram::hankel_gram, identify, N4sidOptions};

#[path = "../tests/sysid_support/mod.rs"]
mod sysid_support;
use sysid_support::{as_data, one_mode, simulate_record, GOOD_SNR};

fn bench(c: &mut Criterion) {
    let (u, y) = simulate_record(&one_mode(), GOOD_SNR, 48_000, 3.0, 1);
    let data = as_data(u, y);
    let opts = N4sidOptions {
        horizon: 40,
        validation_fraction: 0.0,
        ..N4sidOptions::default()
    };
    let mut group = c.benchmark_group("sysid_48000x40");
    group.sample_size(10);
    group.bench_function("identify", |b| {
        b.iter(|| identify(black_box(&data), black_box(&opts)).expect("identification"))
    });
    let scaling = towerwse::sysid::Scaling::from_data(&data).expect("scaling");
    let records = scaling.apply(&data);
    group.bench_function("hankel_gram", |b| {
        b.iter(|| hankel_gram(black_box(&records), 40))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
