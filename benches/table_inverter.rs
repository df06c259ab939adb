//! Speed of the exact table inverter on a 601 × 51 Ct table (the synthetic calibration's
//! size): the cell-wise closed-form solve (`invert`) against the plain bisection it replaced
//! (`invert_bisection`), over a fixed cycle of operating points.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use towerwse::inverter::TableInverter;

fn table() -> TableInverter {
    let tsr: Vec<f64> = (0..=600).map(|i| 1.0 + 0.025 * i as f64).collect();
    let pitch: Vec<f64> = (0..=50)
        .map(|i| (-2.0 + 0.6 * i as f64).to_radians())
        .collect();
    let ct = pitch
        .iter()
        .map(|&b| {
            let bd = b.to_degrees();
            tsr.iter()
                .map(|&l| (1.1 - 0.03 * bd) * (1.0 - (-0.3 * l).exp()) - 0.003 * l * l)
                .collect()
        })
        .collect();
    TableInverter::new(tsr, pitch, ct).expect("table")
}

fn bench(c: &mut Criterion) {
    let t = table();
    let points: Vec<(f64, f64)> = (0..64)
        .map(|i| {
            let pitch = (-1.0 + 0.4 * (i % 37) as f64).to_radians();
            let (lo, hi) = t.ratio_range_at(pitch);
            (lo + (hi - lo) * ((i * 13 % 64) as f64 + 0.5) / 64.0, pitch)
        })
        .collect();
    let mut k = 0;
    c.bench_function("table inverter: invert (cell + closed form)", |b| {
        b.iter(|| {
            let (r, p) = points[k % points.len()];
            k += 1;
            t.invert(black_box(r), black_box(p))
        })
    });
    c.bench_function("table inverter: invert_bisection (reference)", |b| {
        b.iter(|| {
            let (r, p) = points[k % points.len()];
            k += 1;
            t.invert_bisection(black_box(r), black_box(p))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
