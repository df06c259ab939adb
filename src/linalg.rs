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
    // Remove the cross-covariance: A0 = A - S R^-1 C, Q0 = Q - S R^-1 S'. The filtering
    // equation is the control one of the dual pair (A', C'), so the doubling starts
    // from A0'.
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
        if change <= 1e-11 * size {
            return Ok(hk);
        }
    }
    Err(RiccatiError::NoConvergence(MAX_DOUBLINGS))
}

/// Steady-state gains of the Kalman filter for `x[k+1] = A x + w`, `y = C x + v`
/// (`E[w w'] = Q`, `E[v v'] = R`, `E[w v'] = S`) from the predicted covariance `P` that
/// solves the Riccati equation ([`dare`]).
#[derive(Debug, Clone, PartialEq)]
pub struct KalmanGains {
    /// Predictor gain `Kp = (A P C' + S) Re⁻¹`: `x(k+1|k) = A x(k|k-1) + Kp z(k)`.
    pub predictor: DMatrix<f64>,
    /// Filter gain `L = P C' Re⁻¹`: `x(k|k) = x(k|k-1) + L z(k)`.
    pub filter: DMatrix<f64>,
    /// Innovation covariance `Re = C P C' + R` (symmetrised).
    pub innovation_covariance: DMatrix<f64>,
}

/// The Kalman gains for the Riccati solution `p` (see [`KalmanGains`]).
pub fn kalman_gains(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    p: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: &DMatrix<f64>,
) -> Result<KalmanGains, RiccatiError> {
    let re = c * p * c.transpose() + r;
    let re = (&re + re.transpose()) * 0.5;
    let re_inv = re.clone().try_inverse().ok_or(RiccatiError::Singular)?;
    let pct = p * c.transpose();
    Ok(KalmanGains {
        predictor: (a * &pct + s) * &re_inv,
        filter: pct * re_inv,
        innovation_covariance: re,
    })
}

/// Solve the Riccati equation ([`dare`]) and return its solution `P` with the gains.
pub fn steady_state_kalman(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, KalmanGains), RiccatiError> {
    let p = dare(a, c, q, r, s)?;
    let g = kalman_gains(a, c, &p, r, s)?;
    Ok((p, g))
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
        let (p, g) = steady_state_kalman(&a, &c, &q, &re, &s).unwrap();
        let apc = &a * &p * c.transpose() + &s;
        let sinv = (&c * &p * c.transpose() + &re).try_inverse().unwrap();
        let rhs = &a * &p * a.transpose() + &q - &apc * sinv * apc.transpose();
        assert!((&rhs - &p).norm() < 1e-12);
        // For an innovation model the predictor gain is K itself, and P is then 0.
        assert_relative_eq!(g.predictor, k, epsilon = 1e-9);
        assert_relative_eq!(g.innovation_covariance, re, epsilon = 1e-12);
    }

    #[test]
    fn dare_satisfies_the_equation_with_process_noise() {
        let a = DMatrix::from_row_slice(3, 3, &[1.6, -0.9, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 3, &[0.3, 0.1, 0.05]);
        let q = DMatrix::from_row_slice(3, 3, &[0.2, 0.05, 0.0, 0.05, 0.1, 0.0, 0.0, 0.0, 0.01]);
        let r = DMatrix::from_element(1, 1, 0.04);
        let s = DMatrix::from_row_slice(3, 1, &[0.01, 0.0, 0.0]);
        let (p, g) = steady_state_kalman(&a, &c, &q, &r, &s).unwrap();
        let apc = &a * &p * c.transpose() + &s;
        let sinv = (&c * &p * c.transpose() + &r).try_inverse().unwrap();
        let rhs = &a * &p * a.transpose() + &q - &apc * &sinv * apc.transpose();
        assert!(
            (&rhs - &p).norm() < 1e-9 * p.norm(),
            "residual {}",
            (&rhs - &p).norm()
        );
        // The closed loop A - K C is stable, and the gains are the formulas'.
        let k = &apc * &sinv;
        assert_relative_eq!(g.predictor, k, epsilon = 1e-12);
        assert_relative_eq!(g.filter, &p * c.transpose() * &sinv, epsilon = 1e-12);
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
