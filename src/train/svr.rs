//! ε-support vector regression `(r, β) -> λ` with a Gaussian kernel (for the paper's
//! Table 4), solved by sequential minimal optimisation as in LIBSVM.
//!
//! On scaled inputs `s_i` and targets `z_i` (as for the MLP), with kernel
//! `K(a, b) = exp(-γ ‖a - b‖²)`, the dual over `α = [α⁺; α⁻] ∈ R^{2l}` is
//!
//! ```text
//! min ½ αᵀQα + pᵀα   s.t.  Σ y_t α_t = 0,  0 ≤ α_t ≤ C w_t
//! y = [+1…; -1…],  p = [ε - z; ε + z],  Q_ts = y_t y_s K(s_t mod l, s_s mod l)
//! f(s) = Σ_i (α⁺_i - α⁻_i) K(s_i, s) - ρ
//! ```
//!
//! Working pairs are chosen by second-order information (Fan, Chen and Lin 2005, WSS 2),
//! the pair is solved analytically and clipped to the box, and iterations stop when the
//! maximal KKT violation `m(α) - M(α)` falls below `tolerance`. ρ is the mean of `y_t G_t`
//! over free variables (the midpoint of the bounds if none is free). The kernel matrix is
//! precomputed, so at most `max_samples` training samples (a seeded random subset) are used.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::report::{set_errors, FitReport};
use super::{Dataset, Scaling, Split, TrainError};

/// Options of [`train_svr`].
#[derive(Debug, Clone, PartialEq)]
pub struct SvrOptions {
    /// Box constraint C (on scaled outputs).
    pub c: f64,
    /// Half-width ε of the insensitive tube (on scaled outputs).
    pub epsilon: f64,
    /// Kernel parameter γ (on scaled inputs).
    pub gamma: f64,
    /// Largest number of training samples used (the kernel matrix is `max_samples²`).
    pub max_samples: usize,
    /// Stopping tolerance on the KKT violation.
    pub tolerance: f64,
    /// Iteration limit of SMO.
    pub max_iterations: usize,
    /// Seed of the split and the subset.
    pub seed: u64,
    /// Fraction of samples held out for the test report; may be 0.
    pub test_fraction: f64,
    /// Tip speed ωR for wind-speed errors of samples that do not carry their own [m/s].
    pub tip_speed_m_s: Option<f64>,
}

impl Default for SvrOptions {
    fn default() -> Self {
        SvrOptions {
            c: 10.0,
            epsilon: 0.002,
            gamma: 1.0,
            max_samples: 2000,
            tolerance: 1e-3,
            max_iterations: 2_000_000,
            seed: 0,
            test_fraction: 0.15,
            tip_speed_m_s: None,
        }
    }
}

/// A trained support vector regressor with its scaling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Svr {
    /// Input and output scaling.
    pub scaling: Scaling,
    /// Support vectors in scaled input space.
    pub support: Vec<[f64; 2]>,
    /// Coefficient `α⁺ - α⁻` of each support vector.
    pub coef: Vec<f64>,
    /// Kernel parameter γ.
    pub gamma: f64,
    /// Offset ρ (subtracted).
    pub rho: f64,
    /// SMO iterations used.
    pub iterations: usize,
}

impl Svr {
    /// Tip-speed ratio λ [1] for normalised thrust `ratio` [1] and pitch [rad].
    pub fn eval(&self, ratio: f64, pitch_rad: f64) -> f64 {
        let s = self.scaling.inputs(ratio, pitch_rad);
        let mut y = -self.rho;
        for (x, c) in self.support.iter().zip(&self.coef) {
            let d = (s[0] - x[0]).powi(2) + (s[1] - x[1]).powi(2);
            y += c * (-self.gamma * d).exp();
        }
        self.scaling.unscale_output(y)
    }
}

const TAU: f64 = 1e-12;

/// SMO on the ε-SVR dual; returns `(α (2l), ρ, iterations)`.
fn smo(
    k: &[f64],
    z: &[f64],
    cw: &[f64],
    opts: &SvrOptions,
) -> Result<(Vec<f64>, f64, usize), TrainError> {
    let l = z.len();
    let n = 2 * l;
    let y = |t: usize| if t < l { 1.0 } else { -1.0 };
    let bound = |t: usize| cw[t % l];
    let kk = |a: usize, b: usize| k[(a % l) * l + b % l];
    let mut alpha = vec![0.0; n];
    let mut g: Vec<f64> = (0..n)
        .map(|t| {
            if t < l {
                opts.epsilon - z[t]
            } else {
                opts.epsilon + z[t - l]
            }
        })
        .collect();
    let mut iter = 0;
    while iter < opts.max_iterations {
        // i: maximal violating index in I_up = {α⁺ < C} ∪ {α⁻ > 0}; -y_t G_t is -G_t for
        // the first half and G_t for the second.
        let (mut gmax, mut i) = (f64::NEG_INFINITY, usize::MAX);
        for t in 0..l {
            if alpha[t] < cw[t] && -g[t] >= gmax {
                gmax = -g[t];
                i = t;
            }
            if alpha[t + l] > 0.0 && g[t + l] >= gmax {
                gmax = g[t + l];
                i = t + l;
            }
        }
        if i == usize::MAX {
            break;
        }
        let yi = y(i);
        let ki = &k[(i % l) * l..(i % l + 1) * l];
        // j: second-order choice in I_low = {α⁺ > 0} ∪ {α⁻ < C}; y_t G_t is G_t, -G_t.
        // Q_ii + Q_tt - 2 y_i y_t Q_it = 2 - 2 K_it for the Gaussian kernel.
        let (mut gmax2, mut j, mut obj_min) = (f64::NEG_INFINITY, usize::MAX, f64::INFINITY);
        for t in 0..l {
            for (tt, low, v) in [
                (t, alpha[t] > 0.0, g[t]),
                (t + l, alpha[t + l] < cw[t], -g[t + l]),
            ] {
                if !low {
                    continue;
                }
                if v >= gmax2 {
                    gmax2 = v;
                }
                let diff = gmax + v;
                if diff > 0.0 {
                    let quad = (2.0 - 2.0 * ki[t]).max(TAU);
                    let obj = -diff * diff / quad;
                    if obj <= obj_min {
                        obj_min = obj;
                        j = tt;
                    }
                }
            }
        }
        if gmax + gmax2 < opts.tolerance || j == usize::MAX {
            break;
        }
        iter += 1;
        let yj = y(j);
        let (ci, cj) = (bound(i), bound(j));
        let qij = yi * yj * kk(i, j);
        let (ai_old, aj_old) = (alpha[i], alpha[j]);
        let (mut ai, mut aj) = (ai_old, aj_old);
        if yi != yj {
            let quad = (2.0 + 2.0 * qij).max(TAU);
            let delta = (-g[i] - g[j]) / quad;
            let diff = ai - aj;
            ai += delta;
            aj += delta;
            if diff > 0.0 {
                if aj < 0.0 {
                    aj = 0.0;
                    ai = diff;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = -diff;
            }
            if diff > ci - cj {
                if ai > ci {
                    ai = ci;
                    aj = ci - diff;
                }
            } else if aj > cj {
                aj = cj;
                ai = cj + diff;
            }
        } else {
            let quad = (2.0 - 2.0 * qij).max(TAU);
            let delta = (g[i] - g[j]) / quad;
            let sum = ai + aj;
            ai -= delta;
            aj += delta;
            if sum > ci {
                if ai > ci {
                    ai = ci;
                    aj = sum - ci;
                }
            } else if aj < 0.0 {
                aj = 0.0;
                ai = sum;
            }
            if sum > cj {
                if aj > cj {
                    aj = cj;
                    ai = sum - cj;
                }
            } else if ai < 0.0 {
                ai = 0.0;
                aj = sum;
            }
        }
        alpha[i] = ai;
        alpha[j] = aj;
        // G_t += Q_ti Δα_i + Q_tj Δα_j with Q_ts = y_t y_s K; the second half has y_t = -1.
        let kj = &k[(j % l) * l..(j % l + 1) * l];
        let (ci_, cj_) = (yi * (ai - ai_old), yj * (aj - aj_old));
        let (g_pos, g_neg) = g.split_at_mut(l);
        for t in 0..l {
            let d = ki[t] * ci_ + kj[t] * cj_;
            g_pos[t] += d;
            g_neg[t] -= d;
        }
    }
    // ρ from the KKT conditions.
    let (mut ub, mut lb, mut sum, mut nf) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
    for t in 0..n {
        let yg = y(t) * g[t];
        if alpha[t] >= bound(t) {
            if y(t) < 0.0 {
                ub = ub.min(yg);
            } else {
                lb = lb.max(yg);
            }
        } else if alpha[t] <= 0.0 {
            if y(t) > 0.0 {
                ub = ub.min(yg);
            } else {
                lb = lb.max(yg);
            }
        } else {
            nf += 1;
            sum += yg;
        }
    }
    let rho = if nf > 0 {
        sum / nf as f64
    } else {
        0.5 * (ub + lb)
    };
    if !rho.is_finite() || alpha.iter().any(|a| !a.is_finite()) {
        return Err(TrainError::Diverged(
            "SVR dual solution is not finite".into(),
        ));
    }
    Ok((alpha, rho, iter))
}

/// Train an ε-SVR (see the module doc). Returns the model and its errors on the training
/// subset used and the test samples.
pub fn train_svr(ds: &Dataset, opts: &SvrOptions) -> Result<(Svr, FitReport), TrainError> {
    for (name, v, ok) in [
        ("c", opts.c, opts.c > 0.0),
        ("epsilon", opts.epsilon, opts.epsilon >= 0.0),
        ("gamma", opts.gamma, opts.gamma > 0.0),
        ("tolerance", opts.tolerance, opts.tolerance > 0.0),
    ] {
        if !(v.is_finite() && ok) {
            return Err(TrainError::BadOption {
                name,
                value: v.to_string(),
                reason: "must be finite and positive (epsilon may be 0)",
            });
        }
    }
    if opts.max_samples == 0 {
        return Err(TrainError::BadOption {
            name: "max_samples",
            value: "0".into(),
            reason: "need at least one sample",
        });
    }
    let sc = Scaling::of(ds)?;
    let split = Split::random(ds.len(), 0.0, opts.test_fraction, opts.seed)?;
    let mut train = split.train.clone();
    if train.len() > opts.max_samples {
        train.shuffle(&mut ChaCha8Rng::seed_from_u64(
            opts.seed ^ 0x2545_F491_4F6C_DD1D,
        ));
        train.truncate(opts.max_samples);
        train.sort_unstable();
    }
    let l = train.len();
    let pts: Vec<[f64; 2]> = train
        .iter()
        .map(|&i| sc.inputs(ds.samples[i].ratio, ds.samples[i].pitch_rad))
        .collect();
    let z: Vec<f64> = train
        .iter()
        .map(|&i| sc.output(ds.samples[i].tsr))
        .collect();
    let w_mean = train.iter().map(|&i| ds.samples[i].weight).sum::<f64>() / l as f64;
    let cw: Vec<f64> = train
        .iter()
        .map(|&i| opts.c * ds.samples[i].weight / w_mean)
        .collect();
    let mut k = vec![0.0; l * l];
    for a in 0..l {
        for b in 0..l {
            let d = (pts[a][0] - pts[b][0]).powi(2) + (pts[a][1] - pts[b][1]).powi(2);
            k[a * l + b] = (-opts.gamma * d).exp();
        }
    }
    let (alpha, rho, iterations) = smo(&k, &z, &cw, opts)?;
    let (mut support, mut coef) = (Vec::new(), Vec::new());
    for i in 0..l {
        let c = alpha[i] - alpha[i + l];
        if c != 0.0 {
            support.push(pts[i]);
            coef.push(c);
        }
    }
    let model = Svr {
        scaling: sc,
        support,
        coef,
        gamma: opts.gamma,
        rho,
        iterations,
    };
    let tip = opts.tip_speed_m_s;
    let report = FitReport {
        train: set_errors(ds, &train, tip, |r, p| model.eval(r, p)),
        test: (!split.test.is_empty())
            .then(|| set_errors(ds, &split.test, tip, |r, p| model.eval(r, p))),
    };
    Ok((model, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::Sample;

    fn grid(f: impl Fn(f64, f64) -> f64) -> Dataset {
        let mut samples = Vec::new();
        for i in 0..25 {
            for j in 0..12 {
                let (r, b) = (0.01 + 0.1 * i as f64 / 24.0, 0.3 * j as f64 / 11.0);
                samples.push(Sample {
                    ratio: r,
                    pitch_rad: b,
                    tsr: f(r, b),
                    weight: 1.0,
                    tip_speed_m_s: None,
                });
            }
        }
        Dataset { samples }
    }

    #[test]
    fn fits_within_the_tube() {
        // Smooth target: the SVR should fit within about ε (scaled) everywhere.
        let ds = grid(|r, b| 4.0 + 50.0 * r + (r * 20.0).sin() + 3.0 * b * b);
        let opts = SvrOptions {
            epsilon: 0.005,
            ..Default::default()
        };
        let (m, rep) = train_svr(&ds, &opts).unwrap();
        let half = m.scaling.output_half_range();
        assert!(
            rep.train.max_abs_tsr < 2.0 * opts.epsilon * half + 1e-3,
            "{rep:?}"
        );
        assert!(rep.test.unwrap().max_abs_tsr < 0.07, "{rep:?}");
        // Not every sample is a support vector: ε-insensitivity gives sparsity.
        assert!(m.support.len() < ds.len(), "{}", m.support.len());
    }

    #[test]
    fn constant_target_gives_no_support_vectors() {
        let ds = grid(|_, _| 7.0);
        // A constant target has zero range: the scaled target is 0 everywhere, inside the
        // tube, so α = 0 and the prediction is the unscaled ρ-offset = 7.
        let (m, _) = train_svr(&ds, &SvrOptions::default()).unwrap();
        assert!(m.support.is_empty());
        assert!(
            (m.eval(0.05, 0.1) - 7.0).abs() < 1e-9,
            "{}",
            m.eval(0.05, 0.1)
        );
    }
}
