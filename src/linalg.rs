//! Small dense linear-algebra helpers the estimator and identification share:
//! eigen-analysis of discrete models, positive semi-definiteness, and the discrete
//! algebraic Riccati equation.

use crate::model::Mode;
use nalgebra::{Complex, DMatrix};

/// Eigenvalues of a square real matrix (complex in general).
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    if a.nrows() == 0 {
        return Vec::new();
    }
    a.clone().complex_eigenvalues().iter().copied().collect()
}

/// Spectral radius: the largest eigenvalue magnitude [1]. `0` for an empty matrix.
pub fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    eigenvalues(a).iter().map(|z| z.norm()).fold(0.0, f64::max)
}

/// Continuous-time modes of the discrete state matrix `a` sampled at `ts` [s]:
/// each eigenvalue z maps to `s = ln(z) / ts`; complex pairs are reported once.
/// Frequency `|s| / 2π` [Hz], damping ratio `-Re(s) / |s|`.
pub fn modes(a: &DMatrix<f64>, ts: f64) -> Vec<Mode> {
    let mut out: Vec<Mode> = eigenvalues(a)
        .into_iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let s = z.ln() / ts;
            let wn = s.norm();
            Mode {
                frequency_hz: wn / (2.0 * std::f64::consts::PI),
                damping_ratio: if wn > 0.0 { -s.re / wn } else { 1.0 },
            }
        })
        .collect();
    out.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    out
}

/// True if the symmetric part of `m` is positive semi-definite within a relative
/// tolerance `tol` of its largest eigenvalue magnitude.
pub fn is_positive_semidefinite(m: &DMatrix<f64>, tol: f64) -> bool {
    if m.nrows() != m.ncols() {
        return false;
    }
    if m.nrows() == 0 {
        return true;
    }
    let sym = (m + m.transpose()) * 0.5;
    let eig = sym.symmetric_eigenvalues();
    let scale = eig
        .iter()
        .map(|v| v.abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    eig.iter().all(|&v| v >= -tol * scale)
}

/// Why a Riccati solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiccatiError {
    /// The innovation covariance `C P C' + R` became singular.
    #[error("the innovation covariance C P C' + R is singular")]
    Singular,
    /// The iteration did not converge (unobservable or unstable, undetectable pair).
    #[error("the Riccati iteration did not converge in {0} doublings")]
    NoConvergence(usize),
    /// A non-finite number appeared.
    #[error("the Riccati iteration produced a non-finite value")]
    NonFinite,
}

/// Solution of the filtering discrete algebraic Riccati equation
///
/// ```text
/// P = A P A' + Q - (A P C' + S) (C P C' + R)^-1 (A P C' + S)'
/// ```
///
/// for the system `x[k+1] = A x + w`, `y = C x + v`, `E[w w'] = Q`, `E[v v'] = R`,
/// `E[w v'] = S`. Returns the a-priori (predicted) covariance `P`. Solved by the
/// structure-preserving doubling algorithm (quadratic convergence), after removing the
/// cross term S.
pub fn dare(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let r_inv = r.clone().try_inverse().ok_or(RiccatiError::Singular)?;
    // Remove the cross-covariance: A0 = A - S R^-1 C, Q0 = Q - S R^-1 S'. The doubling
    // below is written for the control-form equation X = F' X F - ..., whose dual is the
    // filtering equation with F = A0', so the iteration starts from the transpose.
    let mut ak = (a - s * &r_inv * c).transpose();
    let mut gk = c.transpose() * &r_inv * c;
    let q0 = q - s * &r_inv * s.transpose();
    let mut hk = (&q0 + q0.transpose()) * 0.5;
    let eye = DMatrix::<f64>::identity(n, n);
    const MAX_DOUBLINGS: usize = 100;
    for _ in 0..MAX_DOUBLINGS {
        let w = (&eye + &gk * &hk)
            .try_inverse()
            .ok_or(RiccatiError::Singular)?;
        let v1 = &w * &ak;
        let v2 = &gk * w.transpose();
        let a_next = &ak * &v1;
        let g_next = &gk + &ak * &v2 * ak.transpose();
        let h_next = &hk + v1.transpose() * &hk * &ak;
        let h_next = (&h_next + h_next.transpose()) * 0.5;
        if !h_next.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::NonFinite);
        }
        let change = (&h_next - &hk).norm();
        let size = h_next.norm().max(f64::MIN_POSITIVE);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if change <= 1e-13 * size {
            return Ok(hk);
        }
    }
    Err(RiccatiError::NoConvergence(MAX_DOUBLINGS))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn dare_matches_scalar_closed_form() {
        // Scalar: P = a² P + q - a² P² / (P + r)  ->  P² + P (r - a² r - q) - q r = 0.
        let (a, q, r) = (0.9_f64, 0.5_f64, 2.0_f64);
        let b = r - a * a * r - q;
        let p_exact = (-b + (b * b + 4.0 * q * r).sqrt()) / 2.0;
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let p = dare(&m(a), &m(1.0), &m(q), &m(r), &m(0.0)).unwrap();
        assert_relative_eq!(p[(0, 0)], p_exact, max_relative = 1e-12);
    }

    #[test]
    fn dare_satisfies_the_equation_with_cross_term() {
        let a = DMatrix::from_row_slice(2, 2, &[1.6, -0.9, 1.0, 0.0]);
        let c = DMatrix::from_row_slice(1, 2, &[0.3, 0.1]);
        let k = DMatrix::from_row_slice(2, 1, &[0.5, 0.2]);
        let re = DMatrix::from_element(1, 1, 0.04);
        let q = &k * &re * k.transpose();
        let s = &k * &re;
        let p = dare(&a, &c, &q, &re, &s).unwrap();
        let apc = &a * &p * c.transpose() + &s;
        let sinv = (&c * &p * c.transpose() + &re).try_inverse().unwrap();
        let rhs = &a * &p * a.transpose() + &q - &apc * sinv * apc.transpose();
        assert!((&rhs - &p).norm() < 1e-12);
        // For an innovation model the predictor gain is K itself, and P is then 0.
        let gain = apc * (&c * &p * c.transpose() + &re).try_inverse().unwrap();
        assert_relative_eq!(gain, k, epsilon = 1e-9);
    }

    #[test]
    fn dare_solves_the_filtering_equation_for_a_nonsymmetric_a() {
        // Lightly damped oscillator (non-symmetric A), rank-one process noise, no cross term:
        // P must satisfy the filtering equation and give a stable predictor A - K C.
        let a = DMatrix::from_row_slice(2, 2, &[0.999, 0.0125, -0.079, 0.998]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let g = DMatrix::from_row_slice(2, 1, &[3e-3, 0.47]);
        let q = &g * g.transpose();
        let r = DMatrix::from_element(1, 1, 3.8);
        let s = DMatrix::zeros(2, 1);
        let p = dare(&a, &c, &q, &r, &s).unwrap();
        let apc = &a * &p * c.transpose();
        let sinv = (&c * &p * c.transpose() + &r).try_inverse().unwrap();
        let rhs = &a * &p * a.transpose() + &q - &apc * &sinv * apc.transpose();
        assert!(
            (&rhs - &p).norm() < 1e-9 * p.norm(),
            "residual {}",
            (&rhs - &p).norm()
        );
        let k = apc * sinv;
        assert!(spectral_radius(&(&a - &k * &c)) < 1.0);
    }

    #[test]
    fn modes_recover_a_sampled_oscillator() {
        let (f, zeta, ts) = (0.4_f64, 0.02_f64, 0.0125_f64);
        let wn = 2.0 * std::f64::consts::PI * f;
        let s = Complex::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
        let z = (s * ts).exp();
        // Real companion form with eigenvalues z, conj(z).
        let a = DMatrix::from_row_slice(2, 2, &[2.0 * z.re, -z.norm_sqr(), 1.0, 0.0]);
        let m = modes(&a, ts);
        assert_eq!(m.len(), 1);
        assert_relative_eq!(m[0].frequency_hz, f, max_relative = 1e-10);
        assert_relative_eq!(m[0].damping_ratio, zeta, max_relative = 1e-8);
        assert!(spectral_radius(&a) < 1.0);
    }

    #[test]
    fn psd_check_rejects_indefinite() {
        let good = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(is_positive_semidefinite(&good, 1e-12));
        assert!(!is_positive_semidefinite(&bad, 1e-12));
    }
}
