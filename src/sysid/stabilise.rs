//! Stabilising an identified state matrix by reflecting its unstable eigenvalues.
//!
//! With the real Schur form `A = Z T Z'` (T quasi upper triangular with 1×1 and 2×2
//! diagonal blocks), the eigenvalues of A are those of the diagonal blocks, whatever the
//! blocks above the diagonal hold. A block with eigenvalue modulus `r >= 1` is scaled by
//! `ρ / r`, `ρ = min(1/r, 1 - 1e-6)`: a real `z` becomes `z / |z|²`, a complex pair
//! `z, z̄` becomes `z / |z|², z̄ / |z|²` (same angle, hence the same frequency; the decay
//! rate changes sign). Eigenvalues on the unit circle are pulled just inside.

use super::error::SysIdError;
use nalgebra::DMatrix;

/// Largest modulus a reflected eigenvalue may keep [1].
const MAX_REFLECTED_RADIUS: f64 = 1.0 - 1e-6;

/// A with every eigenvalue of modulus >= 1 reflected into the unit circle, and whether
/// anything changed.
pub fn reflect_unstable(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, bool), SysIdError> {
    let n = a.nrows();
    if !a.iter().all(|v| v.is_finite()) {
        return Err(SysIdError::Numerical("stabilisation: A is not finite"));
    }
    let schur = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 10_000).ok_or(
        SysIdError::Numerical("stabilisation: real Schur form did not converge"),
    )?;
    let (mut z, mut t) = schur.unpack();
    let mut changed = false;
    let mut k = 0;
    while k < n {
        let is_block = k + 1 < n && t[(k + 1, k)].abs() > 0.0;
        if is_block {
            let (p, q, r, s) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
            let disc = (p - s) * (p - s) + 4.0 * q * r;
            if disc >= 0.0 {
                // Two real eigenvalues: rotate the block to upper triangular, then treat
                // the two 1×1 blocks on their own.
                let lambda = 0.5 * (p + s) + 0.5 * disc.sqrt() * (p - s).signum_or_one();
                // Eigenvector of [p q; r s] for lambda: (q, lambda - p) or (lambda - s, r).
                let (v0, v1) = if q.abs() + (lambda - p).abs() >= (lambda - s).abs() + r.abs() {
                    (q, lambda - p)
                } else {
                    (lambda - s, r)
                };
                let norm = v0.hypot(v1);
                let (c, sn) = (v0 / norm, v1 / norm);
                // G = [c -sn; sn c], first column the eigenvector: T <- G' T G, Z <- Z G.
                for col in 0..n {
                    let (x, y) = (t[(k, col)], t[(k + 1, col)]);
                    t[(k, col)] = c * x + sn * y;
                    t[(k + 1, col)] = -sn * x + c * y;
                }
                for row in 0..n {
                    let (x, y) = (t[(row, k)], t[(row, k + 1)]);
                    t[(row, k)] = c * x + sn * y;
                    t[(row, k + 1)] = -sn * x + c * y;
                    let (x, y) = (z[(row, k)], z[(row, k + 1)]);
                    z[(row, k)] = c * x + sn * y;
                    z[(row, k + 1)] = -sn * x + c * y;
                }
                t[(k + 1, k)] = 0.0;
                continue; // re-examine position k as a 1×1 block
            }
            let radius = (p * s - q * r).max(0.0).sqrt();
            if radius >= 1.0 {
                let factor = (1.0 / radius).min(MAX_REFLECTED_RADIUS) / radius;
                for row in k..k + 2 {
                    for col in k..k + 2 {
                        t[(row, col)] *= factor;
                    }
                }
                changed = true;
            }
            k += 2;
        } else {
            let radius = t[(k, k)].abs();
            if radius >= 1.0 {
                t[(k, k)] *= (1.0 / radius).min(MAX_REFLECTED_RADIUS) / radius;
                changed = true;
            }
            k += 1;
        }
    }
    if !changed {
        return Ok((a.clone(), false));
    }
    Ok((&z * t * z.transpose(), true))
}

trait SignumOrOne {
    fn signum_or_one(self) -> f64;
}

impl SignumOrOne for f64 {
    fn signum_or_one(self) -> f64 {
        if self < 0.0 {
            -1.0
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::eigenvalues;
    use approx::assert_relative_eq;

    #[test]
    fn reflects_real_and_complex_unstable_eigenvalues() {
        // Block diagonal: a complex pair of radius 1.02 at angle 0.3, a real pole 1.05 and
        // a stable real pole 0.5, mixed by an orthogonal-ish similarity.
        let (r, th) = (1.02_f64, 0.3_f64);
        let mut d = DMatrix::<f64>::zeros(4, 4);
        d[(0, 0)] = r * th.cos();
        d[(0, 1)] = -r * th.sin();
        d[(1, 0)] = r * th.sin();
        d[(1, 1)] = r * th.cos();
        d[(2, 2)] = 1.05;
        d[(3, 3)] = 0.5;
        let v = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.2, 0.0, 0.3, 0.1, 1.0, 0.4, 0.0, 0.0, 0.3, 1.0, 0.2, 0.5, 0.0, 0.1, 1.0,
            ],
        );
        let a = &v * d * v.clone().try_inverse().unwrap();
        let (a2, changed) = reflect_unstable(&a).unwrap();
        assert!(changed);
        let mut mags: Vec<f64> = eigenvalues(&a2).iter().map(|z| z.norm()).collect();
        mags.sort_by(f64::total_cmp);
        assert_relative_eq!(mags[0], 0.5, max_relative = 1e-9);
        assert_relative_eq!(mags[1], 1.0 / 1.05, max_relative = 1e-9);
        assert_relative_eq!(mags[2], 1.0 / 1.02, max_relative = 1e-9);
        assert_relative_eq!(mags[3], 1.0 / 1.02, max_relative = 1e-9);
        // The angle (frequency) of the pair is kept.
        let pair = eigenvalues(&a2).into_iter().find(|z| z.im > 1e-6).unwrap();
        assert_relative_eq!(pair.arg(), th, max_relative = 1e-9);
    }

    #[test]
    fn stable_matrix_is_left_alone() {
        let a = DMatrix::from_row_slice(2, 2, &[1.6, -0.9, 1.0, 0.0]);
        let (a2, changed) = reflect_unstable(&a).unwrap();
        assert!(!changed);
        assert_eq!(a2, a);
    }
}
