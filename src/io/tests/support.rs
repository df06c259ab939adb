//! Test helpers: locating the shared reference data, C-style `%g` formatting, `.npy` parsing.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The shared reference folder (`../shared/reference` from the crate root, or from the
/// parent of a worktree folder).
pub fn reference() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for rel in ["../shared/reference", "../../shared/reference"] {
        let p = root.join(rel);
        if p.join("README.md").is_file() {
            return p;
        }
    }
    panic!(
        "shared reference data not found beside {} (../shared/reference)",
        root.display()
    );
}

/// `printf("%.{p}g", v)` as C and Python write it.
pub fn fmt_g(v: f64, p: usize) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let e = format!("{:.*e}", p - 1, v);
    let (mant, exp) = e.split_once('e').expect("exponent");
    let x: i32 = exp.parse().expect("exponent value");
    let strip = |s: &str| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if x < -4 || x >= p as i32 {
        let sign = if x < 0 { '-' } else { '+' };
        format!("{}e{}{:02}", strip(mant), sign, x.abs())
    } else {
        strip(&format!("{:.*}", (p as i32 - 1 - x) as usize, v))
    }
}

/// A `.npy` array of little-endian f64 in C order: (shape, data).
pub fn parse_npy(bytes: &[u8]) -> (Vec<usize>, Vec<f64>) {
    assert_eq!(&bytes[..6], b"\x93NUMPY", "not a .npy file");
    let major = bytes[6];
    let (hlen, start) = if major == 1 {
        (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10)
    } else {
        (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        )
    };
    let header = std::str::from_utf8(&bytes[start..start + hlen]).expect("ascii header");
    assert!(header.contains("'descr': '<f8'"), "dtype in {header}");
    assert!(
        header.contains("'fortran_order': False"),
        "order in {header}"
    );
    let shape_txt = header
        .split("'shape': (")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .expect("shape");
    let shape: Vec<usize> = shape_txt
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().expect("shape entry"))
        .collect();
    let data: Vec<f64> = bytes[start + hlen..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    assert_eq!(data.len(), shape.iter().product::<usize>(), "npy size");
    (shape, data)
}

/// Reads array `name` from a `.npz` (zip of `.npy`).
pub fn npz_array(path: &Path, name: &str) -> (Vec<usize>, Vec<f64>) {
    let f = std::fs::File::open(path).expect("open npz");
    let mut z = zip::ZipArchive::new(f).expect("zip");
    let mut e = z.by_name(&format!("{name}.npy")).expect("array in npz");
    let mut b = Vec::new();
    e.read_to_end(&mut b).expect("read npy");
    parse_npy(&b)
}

/// Pearson correlation of two equal-length series.
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

#[test]
fn fmt_g_matches_c() {
    assert_eq!(fmt_g(14.07902123, 7), "14.07902");
    assert_eq!(fmt_g(-1.5272671e-6, 7), "-1.527267e-06");
    assert_eq!(fmt_g(2.0, 7), "2");
    assert_eq!(fmt_g(0.0001, 6), "0.0001");
    assert_eq!(fmt_g(6.01347e-154, 6), "6.01347e-154");
    assert_eq!(fmt_g(4999.99, 6), "4999.99");
    assert_eq!(fmt_g(999999.7, 6), "1e+06");
    assert_eq!(fmt_g(-0.0, 6), "-0");
    assert_eq!(fmt_g(344203.0, 6), "344203");
}
