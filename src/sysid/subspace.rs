//! The N4SID core: from the Gram matrix of the block-Hankel data to an innovation model.
//!
//! Rows of `L` (the Cholesky factor of `G = H H'/J`, see [`super::gram`]) stand for rows of
//! the data: a row block `Z` of `H / sqrt(J)` equals `L_Z Q`, with `L_Z` the matching rows
//! of L and `Q` having orthonormal rows, so `Z1 Z2' / J = L_Z1 L_Z2'` and every projection
//! is computed on blocks of L only (at most 2i(m+p) wide).
//! With `Π⊥` the projection onto the orthogonal complement of the row space of `Uf`:
//!
//! ```text
//! Oi   = (Yf Π⊥) (Wp Π⊥)^+ Wp,              Wp = [Up; Yp]
//! Oi-1 = (Yf- Π-⊥) (Wp+ Π-⊥)^+ Wp+,         Yf- = Y_{i+1|2i-1}, Wp+ = [U_{0|i}; Y_{0|i}],
//!                                            Π-⊥ for Uf- = U_{i+1|2i-1}
//! W1 Oi W2 = U S V'                          (weights: see [`Weighting`])
//! Γi = W1^-1 U1 S1^(1/2),  Γi-1 = Γi without its last p rows
//! Xi = Γi^+ Oi,  Xi+1 = Γi-1^+ Oi-1
//! [Xi+1; Y_{i|i}] = [A B; C D] [Xi; U_{i|i}] + [ρw; ρv]       (least squares)
//! [Q S; S' R] = [ρw; ρv] [ρw; ρv]'
//! ```
//!
//! With `force_zero_d`, `[A B]` and `C` are fitted separately (`Y_{i|i} = C Xi + ρv`).
//! K and Re follow from the Riccati equation (`crate::linalg::dare`, predicted covariance P):
//! `K = (A P C' + S)(C P C' + R)^-1`, `Re = C P C' + R`; or directly `K = S R^-1`, `Re = R`.
//! These are the states of Van Overschee & De Moor's Algorithm 1 (their `subid.m` order of
//! rows), asymptotically unbiased for white inputs or long horizons.

use super::error::SysIdError;
use super::gram::{hankel_gram, MimoRecord};
use super::options::{Algorithm, GainMethod, N4sidOptions, OrderSelection, Stability, Weighting};
#[cfg(test)]
use super::order::order_by_largest_gap;
use super::output_error::fit_b_d;
use super::stabilise::reflect_unstable;
use crate::linalg::spectral_radius;
use nalgebra::{DMatrix, SVD};

/// A discrete innovation-form model with m inputs and p outputs (scaled units):
/// `x+ = A x + B u + K e`, `y = C x + D u + e`, `E[e e'] = Re`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix (n×n).
    pub a: DMatrix<f64>,
    /// Input matrix (n×m).
    pub b: DMatrix<f64>,
    /// Output matrix (p×n).
    pub c: DMatrix<f64>,
    /// Feed-through (p×m).
    pub d: DMatrix<f64>,
    /// Kalman gain (n×p).
    pub k: DMatrix<f64>,
    /// Innovation covariance (p×p).
    pub re: DMatrix<f64>,
}

/// An order the automatic choice refused, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RejectedOrder {
    /// The refused model order [1].
    pub order: usize,
    /// Why (unstable, or a drift mode slower than the slowest accepted).
    pub reason: String,
}

/// An acceptable order's score in the automatic choice by free-run fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrderScore {
    /// Model order [1].
    pub order: usize,
    /// Free-run mean square output error on the identification data (scaled) [1].
    pub free_run_mse: f64,
}

/// Result of [`n4sid`]: the model and the diagnostics of its identification.
#[derive(Debug, Clone, PartialEq)]
pub struct SubspaceFit {
    /// The identified model.
    pub model: StateSpace,
    /// Singular values of the weighted oblique projection, largest first (i p of them).
    pub singular_values: Vec<f64>,
    /// True if the order was chosen automatically.
    pub order_automatic: bool,
    /// Orders the automatic choice tried and refused, in the order tried (empty for a
    /// manual order).
    pub rejected_orders: Vec<RejectedOrder>,
    /// Criterion of every acceptable order the automatic choice compared
    /// ([`OrderSelection::FreeRunFit`]; empty otherwise).
    pub order_scores: Vec<OrderScore>,
    /// Mean square free-run output error on the identification records, each from its
    /// fitted initial state, in scaled output units (1 − VAF for one unit-variance
    /// output) [1].
    pub free_run_mse: f64,
    /// Total number of Hankel columns J over all records.
    pub columns: usize,
    /// Diagonal regularisation added to G before its Cholesky factorisation, relative to
    /// `trace(G) / rows` (0 when none was needed) [1].
    pub regularisation: f64,
    /// True if unstable eigenvalues were reflected (see [`Stability::Reflect`]).
    pub stabilised: bool,
    /// Residual covariance `[Q S; S' R]` of the least-squares step ((n+p)×(n+p)).
    pub residual_covariance: DMatrix<f64>,
}

/// Largest number of SVD sweeps before giving up.
const SVD_MAX_ITERATIONS: usize = 100_000;
/// Reciprocal condition below which a least-squares regressor counts as singular.
const LS_RCOND_MIN: f64 = 1e-12;

fn svd(
    m: DMatrix<f64>,
    step: &'static str,
) -> Result<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>, SysIdError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(SysIdError::Numerical(step));
    }
    m.try_svd(true, true, f64::EPSILON, SVD_MAX_ITERATIONS)
        .ok_or(SysIdError::Numerical(step))
}

/// Default rank tolerance of a pseudo-inverse (as MATLAB's `pinv`).
fn rank_tolerance(m: &DMatrix<f64>, sigma_max: f64) -> f64 {
    m.nrows().max(m.ncols()) as f64 * f64::EPSILON * sigma_max
}

/// Orthonormal basis (as rows) of the row space of `m`.
fn row_space_basis(m: &DMatrix<f64>, step: &'static str) -> Result<DMatrix<f64>, SysIdError> {
    let s = svd(m.clone(), step)?;
    let vt = s.v_t.ok_or(SysIdError::Numerical(step))?;
    let smax = s.singular_values.iter().copied().fold(0.0, f64::max);
    let tol = rank_tolerance(m, smax);
    let rank = s.singular_values.iter().filter(|&&v| v > tol).count();
    Ok(vt.rows(0, rank).into_owned())
}

/// `x` with its components in the row space spanned by the orthonormal rows `basis` removed.
fn project_out(x: &DMatrix<f64>, basis: &DMatrix<f64>) -> DMatrix<f64> {
    x - (x * basis.transpose()) * basis
}

/// `x a^+` (a pseudo-inverse truncated at the default rank tolerance), and the reciprocal
/// condition `σ_min / σ_max` of `a`.
fn right_pinv(
    x: &DMatrix<f64>,
    a: &DMatrix<f64>,
    step: &'static str,
) -> Result<(DMatrix<f64>, f64), SysIdError> {
    let s = svd(a.clone(), step)?;
    let (u, vt) = match (s.u, s.v_t) {
        (Some(u), Some(vt)) => (u, vt),
        _ => return Err(SysIdError::Numerical(step)),
    };
    let sv = &s.singular_values;
    let smax = sv.iter().copied().fold(0.0, f64::max);
    let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let tol = rank_tolerance(a, smax);
    // a = U S V'  ->  a^+ = V S^+ U'  ->  x a^+ = ((x V) S^+) U'
    let mut xv = x * vt.transpose();
    for (c, &v) in sv.iter().enumerate() {
        let inv = if v > tol { 1.0 / v } else { 0.0 };
        xv.column_mut(c).scale_mut(inv);
    }
    let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
    Ok((xv * u.transpose(), rcond))
}

/// Least squares `lhs = Θ rhs` with a rank check on `rhs`.
fn least_squares(
    lhs: &DMatrix<f64>,
    rhs: &DMatrix<f64>,
    step: &'static str,
) -> Result<DMatrix<f64>, SysIdError> {
    let (theta, rcond) = right_pinv(lhs, rhs, step)?;
    if rcond.is_nan() || rcond < LS_RCOND_MIN {
        return Err(SysIdError::SingularLeastSquares { step, rcond });
    }
    Ok(theta)
}

/// Cholesky factor of G, with a tiny diagonal regularisation if G is not numerically
/// positive definite (data not persistently exciting). Returns L and the relative
/// regularisation used.
fn gram_factor(g: &DMatrix<f64>) -> Result<(DMatrix<f64>, f64), SysIdError> {
    let nr = g.nrows();
    let scale = (g.trace() / nr as f64).max(f64::MIN_POSITIVE);
    for rel in [0.0, 1e-14, 1e-12, 1e-10, 1e-8] {
        let mut gr = g.clone();
        for k in 0..nr {
            gr[(k, k)] += rel * scale;
        }
        if let Some(ch) = gr.cholesky() {
            return Ok((ch.l(), rel));
        }
    }
    Err(SysIdError::Numerical(
        "Cholesky of the Hankel Gram matrix failed even with regularisation 1e-8",
    ))
}

struct Oblique {
    ob: DMatrix<f64>,
    /// The future outputs with the future inputs projected out (the CVA weighting's).
    #[cfg(test)]
    rfp: DMatrix<f64>,
    /// A basis of the future inputs' row space (the MOESP and CVA weightings').
    #[cfg(test)]
    uf_basis: DMatrix<f64>,
}

/// Oblique projection of the rows `f` of L along the rows `u` onto the rows `p`.
fn oblique(l: &DMatrix<f64>, f: &[usize], p: &[usize], u: &[usize]) -> Result<Oblique, SysIdError> {
    let rf = l.select_rows(f);
    let rp = l.select_rows(p);
    let ru = l.select_rows(u);
    let uf_basis = row_space_basis(&ru, "row space of the future inputs")?;
    let rfp = project_out(&rf, &uf_basis);
    let rpp = project_out(&rp, &uf_basis);
    let (coef, _) = right_pinv(&rfp, &rpp, "oblique projection")?;
    Ok(Oblique {
        ob: coef * rp,
        #[cfg(test)]
        rfp,
        #[cfg(test)]
        uf_basis,
    })
}

/// Pseudo-inverse of a tall matrix `g` (full column rank expected).
fn left_pinv(g: &DMatrix<f64>, step: &'static str) -> Result<DMatrix<f64>, SysIdError> {
    let eye = DMatrix::<f64>::identity(g.ncols(), g.ncols());
    let (g_pinv, rcond) = right_pinv(&eye, g, step)?;
    if rcond.is_nan() || rcond < LS_RCOND_MIN {
        return Err(SysIdError::SingularLeastSquares { step, rcond });
    }
    Ok(g_pinv)
}

fn check_records(records: &[MimoRecord], horizon: usize) -> Result<(usize, usize), SysIdError> {
    let first = records.first().ok_or(SysIdError::NoData)?;
    let (m, p) = (first.u.len(), first.y.len());
    for (r, rec) in records.iter().enumerate() {
        if rec.u.len() != m || rec.y.len() != p {
            return Err(SysIdError::Inconsistent {
                record: r,
                what: format!(
                    "{} inputs and {} outputs, record 0 has {m} and {p}",
                    rec.u.len(),
                    rec.y.len()
                ),
            });
        }
        if m == 0 || p == 0 {
            return Err(SysIdError::Inconsistent {
                record: r,
                what: "needs at least one input and one output".into(),
            });
        }
        let n = rec.len();
        for (name, chans) in [("input", &rec.u), ("output", &rec.y)] {
            for (c, ch) in chans.iter().enumerate() {
                if ch.len() != n {
                    return Err(SysIdError::Inconsistent {
                        record: r,
                        what: format!("{name} {c} has {} samples, expected {n}", ch.len()),
                    });
                }
                if let Some((k, &v)) = ch.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(SysIdError::NonFinite {
                        record: r,
                        channel: format!("{name} {c}"),
                        sample: k,
                        value: v,
                    });
                }
            }
        }
        if n < 2 * horizon {
            return Err(SysIdError::RecordTooShort {
                record: r,
                needed: 2 * horizon,
                available: n,
                horizon,
                decimation: 1,
            });
        }
    }
    Ok((m, p))
}

/// Identify an innovation model of order n from scaled MIMO records (N4SID family,
/// combined deterministic-stochastic). Decimation and scaling are the caller's business
/// ([`super::identify`] does both); `opts.decimation` and `opts.validation_fraction` are
/// ignored here. `ts` is the sample time [s], used only to judge the modes of candidate
/// orders against `opts.slowest_mode_hz` in the automatic order choice.
pub fn n4sid(
    records: &[MimoRecord],
    ts: f64,
    opts: &N4sidOptions,
) -> Result<SubspaceFit, SysIdError> {
    opts.validate()?;
    let i = opts.horizon;
    let (m, p) = check_records(records, i)?;
    let nr = 2 * i * (m + p);
    let (g, columns) = hankel_gram(records, i);
    if columns < nr {
        return Err(SysIdError::TooFewColumns {
            needed: nr,
            available: columns,
        });
    }
    let max_order = p * (i - 1);
    if let Some(n) = opts.order {
        if n > max_order {
            return Err(SysIdError::OrderTooLarge {
                order: n,
                max: max_order,
                horizon: i,
                outputs: p,
            });
        }
    }
    let (l, regularisation) = gram_factor(&g)?;

    // Row indices in L (Van Overschee & De Moor order: U_{0|2i-1}, then Y_{0|2i-1}).
    let (mi, li) = (m * i, p * i);
    let range = |a: usize, b: usize| (a..b).collect::<Vec<usize>>();
    let yf = range(2 * mi + li, 2 * mi + 2 * li);
    let past = [range(0, mi), range(2 * mi, 2 * mi + li)].concat();
    let uf = range(mi, 2 * mi);

    let oi = oblique(&l, &yf, &past, &uf)?;

    // Weighting and SVD.
    let (wow, w1_inv) = match opts.weighting {
        Weighting::N4sid => (oi.ob.clone(), None),
        #[cfg(test)]
        Weighting::Moesp => (project_out(&oi.ob, &oi.uf_basis), None),
        #[cfg(test)]
        Weighting::Cva => {
            let ch = (&oi.rfp * oi.rfp.transpose())
                .cholesky()
                .ok_or(SysIdError::Numerical(
                    "CVA weighting: covariance of the future outputs is not positive definite",
                ))?;
            let lf = ch.l();
            let w = lf
                .solve_lower_triangular(&project_out(&oi.ob, &oi.uf_basis))
                .ok_or(SysIdError::Numerical("CVA weighting: triangular solve"))?;
            (w, Some(lf))
        }
    };
    let s = svd(wow, "SVD of the weighted oblique projection")?;
    let u_svd = s.u.ok_or(SysIdError::Numerical(
        "SVD of the weighted oblique projection",
    ))?;
    let singular_values: Vec<f64> = s.singular_values.iter().copied().collect();

    let max_gap_order = opts.max_order.min(max_order).min(singular_values.len());
    let fit_order = |n: usize| -> Result<SubspaceFit, SysIdError> {
        fit_of_order(
            records,
            opts,
            &l,
            &oi,
            &u_svd,
            &singular_values,
            w1_inv.as_ref(),
            n,
            columns,
            regularisation,
        )
    };
    let Some(n) = opts.order else {
        return choose_order(ts, opts, &singular_values, max_gap_order, &fit_order);
    };
    fit_order(n)
}

/// The automatic order: candidates by [`OrderSelection`]; a candidate is refused if its
/// model is unstable, has a drift mode (slower than `opts.slowest_mode_hz`), or cannot
/// be computed.
fn choose_order(
    ts: f64,
    opts: &N4sidOptions,
    // Read by the largest-gap choice (tests only).
    #[cfg_attr(not(test), allow(unused_variables))] singular_values: &[f64],
    max_order: usize,
    fit_order: &dyn Fn(usize) -> Result<SubspaceFit, SysIdError>,
) -> Result<SubspaceFit, SysIdError> {
    let mut rejected = Vec::new();
    // Ok(fit) if acceptable, Err(reason) if refused; other errors propagate.
    let try_order = |n: usize| -> Result<Result<SubspaceFit, String>, SysIdError> {
        match fit_order(n) {
            Ok(fit) => Ok(match slowest_mode(&fit.model.a, ts) {
                Some(f) if f < opts.slowest_mode_hz => Err(format!(
                    "a mode at {f:.2e} Hz, slower than the slowest accepted {} Hz (drift, not tower dynamics)",
                    opts.slowest_mode_hz
                )),
                _ => Ok(fit),
            }),
            Err(SysIdError::Unstable { spectral_radius }) => Ok(Err(format!(
                "unstable, spectral radius {spectral_radius:.6}"
            ))),
            Err(e @ (SysIdError::SingularLeastSquares { .. } | SysIdError::Riccati(_))) => {
                Ok(Err(e.to_string()))
            }
            Err(e) => Err(e),
        }
    };
    let chosen = match opts.order_selection {
        #[cfg(test)]
        OrderSelection::LargestGap => {
            let mut chosen = None;
            for n in orders_by_gap(singular_values, max_order) {
                match try_order(n)? {
                    Ok(fit) => {
                        chosen = Some((fit, Vec::new()));
                        break;
                    }
                    Err(reason) => rejected.push(RejectedOrder { order: n, reason }),
                }
            }
            chosen
        }
        OrderSelection::FreeRunFit => {
            let mut scores: Vec<(OrderScore, SubspaceFit)> = Vec::new();
            for n in 1..=max_order {
                match try_order(n)? {
                    Ok(fit) => scores.push((
                        OrderScore {
                            order: n,
                            free_run_mse: fit.free_run_mse,
                        },
                        fit,
                    )),
                    Err(reason) => rejected.push(RejectedOrder { order: n, reason }),
                }
            }
            let best = scores
                .iter()
                .map(|(s, _)| s.free_run_mse)
                .fold(f64::INFINITY, f64::min);
            let order_scores: Vec<OrderScore> = scores.iter().map(|(s, _)| *s).collect();
            scores
                .into_iter()
                .find(|(s, _)| s.free_run_mse <= best + opts.order_tolerance)
                .map(|(_, fit)| (fit, order_scores))
        }
    };
    match chosen {
        Some((fit, order_scores)) => Ok(SubspaceFit {
            order_automatic: true,
            rejected_orders: rejected,
            order_scores,
            ..fit
        }),
        None => Err(SysIdError::NoAcceptableOrder {
            max_order,
            rejected: rejected
                .iter()
                .map(|r| format!("n = {}: {}", r.order, r.reason))
                .collect::<Vec<_>>()
                .join("; "),
        }),
    }
}

/// Orders `1..=max_order` sorted by decreasing drop `ln σ_n - ln σ_{n+1}` (the first is
/// [`order_by_largest_gap`]'s choice).
#[cfg(test)]
fn orders_by_gap(sv: &[f64], max_order: usize) -> Vec<usize> {
    let n_max = max_order.min(sv.len().saturating_sub(1)).max(1);
    let ln = |v: f64| v.max(1e-300).ln();
    let gap = |n: usize| {
        if n < sv.len() {
            ln(sv[n - 1]) - ln(sv[n])
        } else {
            f64::NEG_INFINITY
        }
    };
    let mut orders: Vec<usize> = (1..=n_max).collect();
    orders.sort_by(|&a, &b| gap(b).total_cmp(&gap(a)).then(a.cmp(&b)));
    debug_assert_eq!(orders.first(), Some(&order_by_largest_gap(sv, n_max)));
    orders
}

/// Natural frequency of the slowest continuous-time mode of `a` sampled at `ts` [Hz].
fn slowest_mode(a: &DMatrix<f64>, ts: f64) -> Option<f64> {
    crate::linalg::modes(a, ts)
        .iter()
        .map(|m| m.frequency_hz)
        .min_by(f64::total_cmp)
}

/// The model of order n from the weighted projection's SVD (steps after the order choice).
#[allow(clippy::too_many_arguments)]
fn fit_of_order(
    records: &[MimoRecord],
    opts: &N4sidOptions,
    l: &DMatrix<f64>,
    oi: &Oblique,
    u_svd: &DMatrix<f64>,
    singular_values: &[f64],
    w1_inv: Option<&DMatrix<f64>>,
    n: usize,
    columns: usize,
    regularisation: f64,
) -> Result<SubspaceFit, SysIdError> {
    let i = opts.horizon;
    let (m, p) = (records[0].u.len(), records[0].y.len());
    let nr = 2 * i * (m + p);
    let (mi, li) = (m * i, p * i);
    let range = |a: usize, b: usize| (a..b).collect::<Vec<usize>>();
    let yf_minus = range(2 * mi + li + p, 2 * mi + 2 * li);
    let past_plus = [range(0, mi + m), range(2 * mi, 2 * mi + li + p)].concat();
    let uf_minus = range(mi + m, 2 * mi);
    let ui = range(mi, mi + m);
    let yi = range(2 * mi + li, 2 * mi + li + p);
    if n > singular_values.len() {
        return Err(SysIdError::OrderTooLarge {
            order: n,
            max: singular_values.len(),
            horizon: i,
            outputs: p,
        });
    }

    // Extended observability matrix and states.
    let mut gamma = u_svd.columns(0, n).into_owned();
    for (c, &sv) in singular_values.iter().take(n).enumerate() {
        gamma.column_mut(c).scale_mut(sv.sqrt());
    }
    if let Some(lf) = w1_inv {
        gamma = lf * gamma;
    }
    let gamma_minus = gamma.rows(0, p * (i - 1)).into_owned();
    let xi = left_pinv(&gamma, "pseudo-inverse of Γi")? * &oi.ob;
    let oi_minus = oblique(l, &yf_minus, &past_plus, &uf_minus)?;
    let xip = left_pinv(&gamma_minus, "pseudo-inverse of Γi-1")? * &oi_minus.ob;

    let u_i = l.select_rows(&ui);
    let y_i = l.select_rows(&yi);
    let stabilise = |a: DMatrix<f64>| -> Result<(DMatrix<f64>, bool), SysIdError> {
        let rho = spectral_radius(&a);
        if rho < 1.0 {
            return Ok((a, false));
        }
        match opts.stability {
            Stability::Error => Err(SysIdError::Unstable {
                spectral_radius: rho,
            }),
            Stability::Reflect => reflect_unstable(&a),
        }
    };
    let mut rhs = DMatrix::<f64>::zeros(n + m, nr);
    rhs.rows_mut(0, n).copy_from(&xi);
    rhs.rows_mut(n, m).copy_from(&u_i);
    let (a, b, c, d, stabilised, free_run_mse) = match opts.algorithm {
        #[cfg(test)]
        Algorithm::StateRegression => {
            // [Xi+1; Y_i|i] = [A B; C D] [Xi; U_i|i] by least squares.
            let ab = least_squares(&xip, &rhs, "least squares for [A B]")?;
            let (c, d) = if opts.force_zero_d {
                (
                    least_squares(&y_i, &xi, "least squares for C")?,
                    DMatrix::zeros(p, m),
                )
            } else {
                let cd = least_squares(&y_i, &rhs, "least squares for [C D]")?;
                (cd.columns(0, n).into_owned(), cd.columns(n, m).into_owned())
            };
            let (a, stabilised) = stabilise(ab.columns(0, n).into_owned())?;
            // The free-run fit of this (A, C) pair, for the order choice.
            let mse = fit_b_d(records, &a, &c, opts.force_zero_d)?.mse;
            (a, ab.columns(n, m).into_owned(), c, d, stabilised, mse)
        }
        Algorithm::ShiftOutputError => {
            // C = first block row of Γi, A from Γi's shift invariance, then B, D by
            // output-error least squares on the data.
            let c = gamma.rows(0, p).into_owned();
            let lower = gamma.rows(p, p * (i - 1)).into_owned();
            let a = least_squares(
                &lower.transpose(),
                &gamma_minus.transpose(),
                "shift invariance of Γi for A",
            )?
            .transpose();
            let (a, stabilised) = stabilise(a)?;
            let oe = fit_b_d(records, &a, &c, opts.force_zero_d)?;
            (a, oe.b, c, oe.d, stabilised, oe.mse)
        }
    };
    // Residuals of the state equations: [ρw; ρv] = [Xi+1; Y_i|i] - [A B; C D] [Xi; U_i|i].
    let mut res = DMatrix::<f64>::zeros(n + p, nr);
    res.rows_mut(0, n).copy_from(&(&xip - &a * &xi - &b * &u_i));
    res.rows_mut(n, p).copy_from(&(&y_i - &c * &xi - &d * &u_i));
    let cov = &res * res.transpose();
    let cov = (&cov + cov.transpose()) * 0.5;

    let (k, re) = kalman_gain(&a, &c, &cov, n, p, opts.gain)?;
    Ok(SubspaceFit {
        model: StateSpace { a, b, c, d, k, re },
        singular_values: singular_values.to_vec(),
        order_automatic: false,
        rejected_orders: Vec::new(),
        order_scores: Vec::new(),
        free_run_mse,
        columns,
        regularisation,
        stabilised,
        residual_covariance: cov,
    })
}

/// K and Re from the residual covariance `[Q S; S' R]`.
fn kalman_gain(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    cov: &DMatrix<f64>,
    n: usize,
    p: usize,
    method: GainMethod,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SysIdError> {
    let q = cov.view((0, 0), (n, n)).into_owned();
    let s = cov.view((0, n), (n, p)).into_owned();
    let r = cov.view((n, n), (p, p)).into_owned();
    match method {
        GainMethod::Riccati => {
            let (_, g) = crate::linalg::steady_state_kalman(a, c, &q, &r, &s)?;
            Ok((g.predictor, g.innovation_covariance))
        }
        #[cfg(test)]
        GainMethod::Residuals => {
            let r_inv = r
                .clone()
                .try_inverse()
                .ok_or(crate::linalg::RiccatiError::Singular)?;
            Ok((&s * r_inv, r))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// A 3rd-order system with 2 inputs and 2 outputs (real pole 0.7, pair 0.9 e^{±0.4j}),
    /// white inputs, small output noise: eigenvalues and Markov parameters
    /// (similarity invariant) are recovered.
    #[test]
    fn mimo_system_is_recovered() {
        let (r, th) = (0.9_f64, 0.4_f64);
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[
                r * th.cos(),
                -r * th.sin(),
                0.0,
                r * th.sin(),
                r * th.cos(),
                0.0,
                0.0,
                0.0,
                0.7,
            ],
        );
        let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 1.0, 0.0, 1.0]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, -0.5]);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let nrm = Normal::new(0.0, 1.0).unwrap();
        let n = 6000;
        let mut x = DMatrix::<f64>::zeros(3, 1);
        let mut rec = MimoRecord {
            u: vec![Vec::new(), Vec::new()],
            y: vec![Vec::new(), Vec::new()],
        };
        for _ in 0..n {
            let u = DMatrix::from_fn(2, 1, |_, _| nrm.sample(&mut rng));
            let y = &c * &x;
            for k in 0..2 {
                rec.u[k].push(u[(k, 0)]);
                rec.y[k].push(y[(k, 0)] + 0.01 * nrm.sample(&mut rng));
            }
            x = &a * &x + &b * &u;
        }
        let opts = N4sidOptions {
            horizon: 8,
            ..N4sidOptions::default()
        };
        let fit = n4sid(&[rec], 1.0, &opts).unwrap();
        assert!(fit.order_automatic);
        let m = &fit.model;
        assert_eq!(m.a.nrows(), 3, "singular values {:?}", fit.singular_values);
        let mut mags: Vec<f64> = crate::linalg::eigenvalues(&m.a)
            .iter()
            .map(|z| z.norm())
            .collect();
        mags.sort_by(f64::total_cmp);
        assert!(
            (mags[0] - 0.7).abs() < 0.01 && (mags[2] - 0.9).abs() < 0.01,
            "{mags:?}"
        );
        for k in 0..4 {
            let ak = a.pow(k as u32);
            let ak_hat = m.a.pow(k as u32);
            let markov = &c * ak * &b;
            let markov_hat = &m.c * ak_hat * &m.b;
            assert!(
                (&markov - &markov_hat).amax() < 0.02,
                "k = {k}: {markov} vs {markov_hat}"
            );
        }
        assert_eq!(m.d, DMatrix::zeros(2, 2));
    }
}
