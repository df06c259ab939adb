//! A Gaussian radial basis function network `(r, β) -> λ` (for the paper's Table 4).
//!
//! On inputs scaled to [-1, 1] (as for the MLP), with K centres `c_k` and one width σ:
//!
//! ```text
//! ỹ(s) = b + Σ_k w_k exp(-‖s - c_k‖² / (2σ²)),    λ = unscale(ỹ)
//! ```
//!
//! Centres: k-means (k-means++ seeding from a ChaCha8 generator, then Lloyd iterations) on
//! the training inputs. Width: `σ = f · d_max / √(2K)` (Haykin's heuristic, `d_max` the
//! largest distance between centres, `f` = `width_factor`, by default the factor with the
//! lowest validation error among 1 … 8). Output layer: weighted ridge regression
//! `min ‖√W (Φ [w; b] - t)‖² + α ‖w‖²` with `α = ridge · trace(ΦᵀWΦ)/(K+1)` (the bias is
//! not penalised), solved by SVD of the augmented design matrix.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::report::{set_errors, FitReport};
use super::{Dataset, Scaling, Split, TrainError};

/// Options of [`train_rbf`].
#[derive(Debug, Clone, PartialEq)]
pub struct RbfOptions {
    /// Number of Gaussian centres K.
    pub centres: usize,
    /// Seed of the split and the k-means seeding.
    pub seed: u64,
    /// Lloyd iterations of k-means (at most).
    pub kmeans_iterations: usize,
    /// Factor on the width heuristic; `None`: the best of 1 … 8 on a 15 % validation split.
    pub width_factor: Option<f64>,
    /// Relative ridge regularisation of the output layer.
    pub ridge: f64,
    /// Fraction of samples held out for the test report; may be 0.
    pub test_fraction: f64,
    /// Tip speed ωR for wind-speed errors of samples that do not carry their own [m/s].
    pub tip_speed_m_s: Option<f64>,
}

impl Default for RbfOptions {
    fn default() -> Self {
        RbfOptions {
            centres: 60,
            seed: 0,
            kmeans_iterations: 50,
            width_factor: None,
            ridge: 1e-12,
            test_fraction: 0.15,
            tip_speed_m_s: None,
        }
    }
}

/// A trained RBF network with its scaling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RbfNetwork {
    /// Input and output scaling.
    pub scaling: Scaling,
    /// Centres in scaled input space.
    pub centres: Vec<[f64; 2]>,
    /// Gaussian width σ in scaled input space.
    pub width: f64,
    /// Output weight of each centre.
    pub weights: Vec<f64>,
    /// Output bias.
    pub bias: f64,
}

impl RbfNetwork {
    /// Tip-speed ratio λ [1] for normalised thrust `ratio` [1] and pitch [rad].
    pub fn eval(&self, ratio: f64, pitch_rad: f64) -> f64 {
        let s = self.scaling.inputs(ratio, pitch_rad);
        let g = -0.5 / (self.width * self.width);
        let mut y = self.bias;
        for (c, w) in self.centres.iter().zip(&self.weights) {
            let (d0, d1) = (s[0] - c[0], s[1] - c[1]);
            y += w * (g * (d0 * d0 + d1 * d1)).exp();
        }
        self.scaling.unscale_output(y)
    }
}

fn d2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// k-means++ seeding then Lloyd iterations; deterministic for a seed.
pub(crate) fn kmeans(
    pts: &[[f64; 2]],
    k: usize,
    iters: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<[f64; 2]> {
    let mut c = vec![pts[rng.gen_range(0..pts.len())]];
    let mut dist: Vec<f64> = pts.iter().map(|&p| d2(p, c[0])).collect();
    while c.len() < k {
        let total: f64 = dist.iter().sum();
        if total <= 0.0 {
            break; // fewer distinct points than k
        }
        let mut u = rng.gen_range(0.0..total);
        let mut pick = pts.len() - 1;
        for (i, &d) in dist.iter().enumerate() {
            if u < d {
                pick = i;
                break;
            }
            u -= d;
        }
        let new = pts[pick];
        c.push(new);
        for (d, &p) in dist.iter_mut().zip(pts) {
            *d = d.min(d2(p, new));
        }
    }
    let mut assign = vec![usize::MAX; pts.len()];
    for _ in 0..iters {
        let mut changed = false;
        for (a, &p) in assign.iter_mut().zip(pts) {
            let best = (0..c.len())
                .min_by(|&i, &j| d2(p, c[i]).total_cmp(&d2(p, c[j])))
                .unwrap_or(0);
            if *a != best {
                *a = best;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        let mut sum = vec![[0.0, 0.0, 0.0]; c.len()];
        for (&a, &p) in assign.iter().zip(pts) {
            sum[a][0] += p[0];
            sum[a][1] += p[1];
            sum[a][2] += 1.0;
        }
        for (ci, s) in c.iter_mut().zip(&sum) {
            if s[2] > 0.0 {
                *ci = [s[0] / s[2], s[1] / s[2]];
            }
        }
    }
    c
}

/// Width factors tried when [`RbfOptions::width_factor`] is `None`.
const WIDTH_FACTORS: [f64; 7] = [1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0];

/// Output weights and bias by weighted ridge least squares, solved by SVD of the
/// row-augmented design matrix `[√W Φ; √α I 0]` (no normal equations).
fn output_layer(
    ds: &Dataset,
    idx: &[usize],
    pts: &[[f64; 2]],
    centres: &[[f64; 2]],
    width: f64,
    sc: &Scaling,
    ridge: f64,
) -> Result<(Vec<f64>, f64), TrainError> {
    let (n, k) = (pts.len(), centres.len());
    let g = -0.5 / (width * width);
    let mut phi = DMatrix::<f64>::zeros(n + k, k + 1);
    let mut t = DVector::<f64>::zeros(n + k);
    for (i, &p) in pts.iter().enumerate() {
        let s = &ds.samples[idx[i]];
        let sw = s.weight.sqrt();
        for (c, centre) in centres.iter().enumerate() {
            phi[(i, c)] = sw * (g * d2(p, *centre)).exp();
        }
        phi[(i, k)] = sw;
        t[i] = sw * sc.output(s.tsr);
    }
    let mean_sq: f64 = phi.rows(0, n).iter().map(|v| v * v).sum::<f64>() / (k + 1) as f64;
    let a = (ridge * mean_sq).sqrt();
    for c in 0..k {
        phi[(n + c, c)] = a;
    }
    let svd = phi.svd(true, true);
    let s_max = svd.singular_values.max();
    let sol = svd
        .solve(&t, 1e-12 * s_max)
        .map_err(|_| TrainError::Singular("RBF output layer (SVD)"))?;
    if sol.iter().any(|v| !v.is_finite()) {
        return Err(TrainError::Diverged(
            "RBF output weights are not finite".into(),
        ));
    }
    Ok((sol.as_slice()[..k].to_vec(), sol[k]))
}

/// Train an RBF network (see the module doc). Returns the network and its errors on the
/// training and test samples.
pub fn train_rbf(ds: &Dataset, opts: &RbfOptions) -> Result<(RbfNetwork, FitReport), TrainError> {
    if opts.centres == 0 {
        return Err(TrainError::BadOption {
            name: "centres",
            value: "0".into(),
            reason: "need at least one centre",
        });
    }
    if let Some(f) = opts.width_factor.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(TrainError::BadOption {
            name: "width_factor",
            value: f.to_string(),
            reason: "must be finite and > 0",
        });
    }
    if !(opts.ridge.is_finite() && opts.ridge >= 0.0) {
        return Err(TrainError::BadOption {
            name: "ridge",
            value: opts.ridge.to_string(),
            reason: "must be finite and >= 0",
        });
    }
    let sc = Scaling::of(ds)?;
    let val_fraction = if opts.width_factor.is_none() {
        0.15
    } else {
        0.0
    };
    let split = Split::random(ds.len(), val_fraction, opts.test_fraction, opts.seed)?;
    let scaled = |idx: &[usize]| -> Vec<[f64; 2]> {
        idx.iter()
            .map(|&i| sc.inputs(ds.samples[i].ratio, ds.samples[i].pitch_rad))
            .collect()
    };
    let pts = scaled(&split.train);
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0xD1B5_4A32_D192_ED03);
    let centres = kmeans(
        &pts,
        opts.centres.min(pts.len()),
        opts.kmeans_iterations,
        &mut rng,
    );
    let k = centres.len();
    let mut d_max = 0.0_f64;
    for a in &centres {
        for b in &centres {
            d_max = d_max.max(d2(*a, *b).sqrt());
        }
    }
    let base = if d_max > 0.0 {
        d_max / (2.0 * k as f64).sqrt()
    } else {
        1.0
    };
    let fit = |width: f64| -> Result<RbfNetwork, TrainError> {
        let (weights, bias) =
            output_layer(ds, &split.train, &pts, &centres, width, &sc, opts.ridge)?;
        Ok(RbfNetwork {
            scaling: sc,
            centres: centres.clone(),
            width,
            weights,
            bias,
        })
    };
    let net = match opts.width_factor {
        Some(f) => fit(f * base)?,
        None => {
            let mut best: Option<(f64, RbfNetwork)> = None;
            for f in WIDTH_FACTORS {
                let net = fit(f * base)?;
                let e = set_errors(ds, &split.val, None, |r, p| net.eval(r, p)).mse_tsr;
                if best.as_ref().is_none_or(|b| e < b.0) {
                    best = Some((e, net));
                }
            }
            best.map(|b| b.1)
                .ok_or(TrainError::Singular("RBF width selection"))?
        }
    };
    let tip = opts.tip_speed_m_s;
    let report = FitReport {
        train: set_errors(ds, &split.train, tip, |r, p| net.eval(r, p)),
        test: (!split.test.is_empty())
            .then(|| set_errors(ds, &split.test, tip, |r, p| net.eval(r, p))),
    };
    Ok((net, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::{Dataset, Sample};

    #[test]
    fn kmeans_finds_separated_clusters() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut pts = Vec::new();
        for c in [[-0.6, -0.6], [0.6, -0.5], [0.0, 0.7]] {
            for _ in 0..100 {
                pts.push([
                    c[0] + rng.gen_range(-0.05..0.05),
                    c[1] + rng.gen_range(-0.05..0.05),
                ]);
            }
        }
        let mut cs = kmeans(&pts, 3, 50, &mut ChaCha8Rng::seed_from_u64(1));
        cs.sort_by(|a, b| a[1].total_cmp(&b[1]));
        assert!(d2(cs[0], [-0.6, -0.6]) < 1e-3 || d2(cs[0], [0.6, -0.5]) < 1e-3);
        assert!(d2(cs[2], [0.0, 0.7]) < 1e-3, "{cs:?}");
    }

    #[test]
    fn fits_a_smooth_function() {
        // λ = 4 + 60 r + 3 β on a grid: smooth, the RBF should fit it closely.
        let mut samples = Vec::new();
        for i in 0..40 {
            for j in 0..20 {
                let (r, b) = (0.01 + 0.1 * i as f64 / 39.0, 0.3 * j as f64 / 19.0);
                samples.push(Sample {
                    ratio: r,
                    pitch_rad: b,
                    tsr: 4.0 + 60.0 * r + 3.0 * b,
                    weight: 1.0,
                    tip_speed_m_s: None,
                });
            }
        }
        let ds = Dataset { samples };
        let (net, rep) = train_rbf(&ds, &RbfOptions::default()).unwrap();
        let t = rep.test.unwrap();
        assert!(t.max_abs_tsr < 0.01, "{t:?}");
        assert!((net.eval(0.05, 0.1) - (4.0 + 3.0 + 0.3)).abs() < 0.01);
    }
}
