//! Reading a 660 s, 80 Hz OpenFAST binary output (FileID 3, 45 channels, 52 801 rows)
//! and a TurbSim `.bts` (15 × 15 grid, 13 408 steps) from the shared reference data.

use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion};
use towerwse::io::{read_bts, Record};

fn reference() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    ["../shared/reference", "../../shared/reference"]
        .iter()
        .map(|r| root.join(r))
        .find(|p| p.join("README.md").is_file())
}

fn bench_read(c: &mut Criterion) {
    let Some(dir) = reference().map(|r| r.join("openfast-runs/NREL5MW/U14_B_s1003")) else {
        eprintln!("shared reference data not found: nothing to benchmark");
        return;
    };
    let outb = dir.join("U14_B_s1003.outb");
    let bts = dir.join("U14_B_s1003.bts");
    let mut g = c.benchmark_group("io_read");
    g.sample_size(20);
    g.bench_function("outb_660s_80Hz_fileid3", |b| {
        b.iter(|| Record::read(&outb).expect("read outb"))
    });
    g.bench_function("bts_15x15_13408_steps", |b| {
        b.iter(|| read_bts(&bts).expect("read bts"))
    });
    g.finish();
}

criterion_group!(benches, bench_read);
criterion_main!(benches);
