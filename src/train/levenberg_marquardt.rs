//! Levenberg-Marquardt training of the inverter [`Mlp`], after MATLAB's `trainlm`.
//!
//! Parameters `x` (P = 4H + 1 for H hidden neurons): per neuron `j` the hidden weights
//! `W1_j0, W1_j1`, bias `b1_j` and output weight `w2_j`, then the output bias `b2`. On scaled
//! inputs `s` and scaled targets `t`, with sample weights `w_i` (mean 1):
//!
//! ```text
//! y_i = b2 + Σ_j w2_j tanh(a_ij),   a_ij = b1_j + W1_j0 s_i0 + W1_j1 s_i1
//! e_i = √w_i (t_i - y_i),            J_ip = √w_i ∂y_i/∂x_p
//! ∂y/∂W1_jk = w2_j (1 - h_j²) s_k,   ∂y/∂b1_j = w2_j (1 - h_j²),   ∂y/∂w2_j = h_j,   ∂y/∂b2 = 1
//! (JᵀJ + μ I) δ = Jᵀe                 (Cholesky), trial x + δ
//! ```
//!
//! A trial that lowers the training sum of squares is accepted and μ ← μ·μ_dec; otherwise
//! μ ← μ·μ_inc and the system is solved again, until μ > μ_max. After every epoch the
//! validation MSE is checked: `max_fail` successive epochs without a new best stop the
//! training, and the weights of the best validation epoch are returned (early stopping).
//! The activation is [`tanh`], the runtime network's own, so the trained weights see
//! bit-identical activations in training and in the FMU.
//! Training also stops at `max_epochs`, when `‖∇MSE‖ = 2‖Jᵀe‖/Σw < min_grad`, or when the
//! training MSE reaches `goal`. Initial weights: Nguyen-Widrow (`β = 0.7 H^{1/2}` for the
//! hidden rows, biases spread over `[-β, β]`) or uniform, from a ChaCha8 generator seeded
//! with `seed`; everything is deterministic, so one seed gives bit-identical weights.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::report::{set_errors, SetErrors};
use super::{Dataset, Scaling, Split, TrainError};
use crate::inverter::mlp::tanh;
use crate::inverter::{Domain, Inverter, Mlp};

/// How the weights start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Init {
    /// Nguyen-Widrow for the hidden layer, uniform [-1, 1] for the output layer (MATLAB's `initnw`).
    NguyenWidrow,
    /// Uniform in [-0.5, 0.5] for every weight.
    Uniform,
}

/// Options of [`train_mlp`]; the defaults are MATLAB's `trainlm` defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainOptions {
    /// Hidden neurons.
    pub hidden: usize,
    /// Seed of the split and the initial weights.
    pub seed: u64,
    /// Weight initialisation.
    pub init: Init,
    /// Maximum number of epochs.
    pub max_epochs: usize,
    /// Fraction of samples held out for validation (early stopping); 0 disables it.
    pub val_fraction: f64,
    /// Fraction of samples held out for the test report; may be 0.
    pub test_fraction: f64,
    /// Initial damping μ.
    pub mu0: f64,
    /// Factor on μ after an accepted step (< 1).
    pub mu_dec: f64,
    /// Factor on μ after a rejected step (> 1).
    pub mu_inc: f64,
    /// Training stops when μ exceeds this.
    pub mu_max: f64,
    /// Successive epochs without validation improvement that stop the training.
    pub max_fail: usize,
    /// Training stops when the gradient norm of the scaled MSE falls below this.
    pub min_grad: f64,
    /// Training stops when the scaled training MSE falls to this.
    pub goal: f64,
    /// Tip speed ωR used for wind-speed errors of samples that do not carry their own [m/s].
    pub tip_speed_m_s: Option<f64>,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            hidden: 10,
            seed: 0,
            init: Init::NguyenWidrow,
            max_epochs: 1000,
            val_fraction: 0.15,
            test_fraction: 0.15,
            mu0: 1e-3,
            mu_dec: 0.1,
            mu_inc: 10.0,
            mu_max: 1e10,
            max_fail: 6,
            min_grad: 1e-7,
            goal: 0.0,
            tip_speed_m_s: None,
        }
    }
}

impl TrainOptions {
    fn validate(&self) -> Result<(), TrainError> {
        let bad = |name, value: f64, reason| {
            Err(TrainError::BadOption {
                name,
                value: value.to_string(),
                reason,
            })
        };
        if self.hidden == 0 {
            return bad("hidden", 0.0, "need at least one hidden neuron");
        }
        if !(self.mu0.is_finite() && self.mu0 > 0.0) {
            return bad("mu0", self.mu0, "must be finite and > 0");
        }
        if !(self.mu_dec > 0.0 && self.mu_dec < 1.0) {
            return bad("mu_dec", self.mu_dec, "must be in (0, 1)");
        }
        if !(self.mu_inc > 1.0 && self.mu_inc.is_finite()) {
            return bad("mu_inc", self.mu_inc, "must be finite and > 1");
        }
        if self.mu_max.is_nan() || self.mu_max < self.mu0 {
            return bad("mu_max", self.mu_max, "must be >= mu0");
        }
        if self.val_fraction > 0.0 && self.max_fail == 0 {
            return bad(
                "max_fail",
                0.0,
                "must be >= 1 when there is a validation set",
            );
        }
        if let Some(u) = self.tip_speed_m_s {
            if !(u.is_finite() && u > 0.0) {
                return bad("tip_speed_m_s", u, "must be finite and > 0");
            }
        }
        Ok(())
    }
}

/// Why training stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// `max_epochs` reached.
    MaxEpochs,
    /// `max_fail` successive epochs without validation improvement.
    ValidationStop,
    /// Gradient norm below `min_grad`.
    MinGradient,
    /// μ exceeded `mu_max`: no step lowers the error.
    MuMax,
    /// Training MSE at or below `goal`.
    Goal,
}

/// State after one epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpochRecord {
    /// Training MSE in tip-speed ratio (weighted) [1].
    pub train_mse_tsr: f64,
    /// Validation MSE in tip-speed ratio, if there is a validation set [1].
    pub val_mse_tsr: Option<f64>,
    /// Damping μ after the epoch.
    pub mu: f64,
    /// Gradient norm of the scaled MSE at the start of the epoch.
    pub gradient: f64,
}

/// What happened during training.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainReport {
    /// Epochs run (accepted or not).
    pub epochs: usize,
    /// Epoch whose weights were returned (0 = initial weights).
    pub best_epoch: usize,
    /// Why training stopped.
    pub stop: StopReason,
    /// One record per epoch; the training MSE never increases.
    pub history: Vec<EpochRecord>,
    /// Errors of the returned network on the training set.
    pub train: SetErrors,
    /// Errors on the validation set, if any.
    pub val: Option<SetErrors>,
    /// Errors on the test set, if any.
    pub test: Option<SetErrors>,
}

/// Scaled samples of one subset, structure-of-arrays.
struct Subset {
    s0: Vec<f64>,
    s1: Vec<f64>,
    t: Vec<f64>,
    sqrt_w: Vec<f64>,
    w_sum: f64,
}

impl Subset {
    fn new(ds: &Dataset, idx: &[usize], sc: &Scaling, w_mean: f64) -> Subset {
        let mut s = Subset {
            s0: Vec::with_capacity(idx.len()),
            s1: Vec::with_capacity(idx.len()),
            t: Vec::with_capacity(idx.len()),
            sqrt_w: Vec::with_capacity(idx.len()),
            w_sum: 0.0,
        };
        for &i in idx {
            let x = &ds.samples[i];
            let [a, b] = sc.inputs(x.ratio, x.pitch_rad);
            s.s0.push(a);
            s.s1.push(b);
            s.t.push(sc.output(x.tsr));
            let w = x.weight / w_mean;
            s.sqrt_w.push(w.sqrt());
            s.w_sum += w;
        }
        s
    }

    fn len(&self) -> usize {
        self.t.len()
    }

    /// Weighted sum of squared scaled errors.
    fn sse(&self, x: &[f64], h: usize) -> f64 {
        let mut sse = 0.0;
        for i in 0..self.len() {
            let e = self.sqrt_w[i] * (self.t[i] - forward(x, h, self.s0[i], self.s1[i]));
            sse += e * e;
        }
        sse
    }
}

/// Network output on scaled inputs for parameter vector `x`.
#[inline]
fn forward(x: &[f64], h: usize, s0: f64, s1: f64) -> f64 {
    let mut y = x[4 * h];
    for p in x[..4 * h].chunks_exact(4) {
        y += p[3] * tanh(p[2] + p[0] * s0 + p[1] * s1);
    }
    y
}

/// Fill `jt` (P × n, one column per sample) with the weighted Jacobian and `e` with the
/// weighted residuals; returns the sum of squares.
fn jacobian(x: &[f64], h: usize, d: &Subset, jt: &mut DMatrix<f64>, e: &mut DVector<f64>) -> f64 {
    let np = 4 * h + 1;
    let mut sse = 0.0;
    for (i, col) in jt.as_mut_slice().chunks_exact_mut(np).enumerate() {
        let (s0, s1, sw) = (d.s0[i], d.s1[i], d.sqrt_w[i]);
        let mut y = x[4 * h];
        for (p, c) in x[..4 * h].chunks_exact(4).zip(col.chunks_exact_mut(4)) {
            let a = tanh(p[2] + p[0] * s0 + p[1] * s1);
            y += p[3] * a;
            let g = sw * p[3] * (1.0 - a * a);
            c[0] = g * s0;
            c[1] = g * s1;
            c[2] = g;
            c[3] = sw * a;
        }
        col[4 * h] = sw;
        let r = sw * (d.t[i] - y);
        e[i] = r;
        sse += r * r;
    }
    sse
}

fn init_weights(h: usize, init: Init, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut x = vec![0.0; 4 * h + 1];
    match init {
        Init::Uniform => {
            for v in &mut x {
                *v = rng.gen_range(-0.5..=0.5);
            }
        }
        Init::NguyenWidrow => {
            let beta = 0.7 * (h as f64).sqrt();
            for j in 0..h {
                let (mut a, mut b) = (0.0_f64, 0.0_f64);
                while a.hypot(b) < 1e-6 {
                    a = rng.gen_range(-1.0..=1.0);
                    b = rng.gen_range(-1.0..=1.0);
                }
                let n = a.hypot(b);
                x[4 * j] = beta * a / n;
                x[4 * j + 1] = beta * b / n;
                let spread = if h > 1 {
                    -1.0 + 2.0 * j as f64 / (h - 1) as f64
                } else {
                    0.0
                };
                x[4 * j + 2] = beta * spread * a.signum();
                x[4 * j + 3] = rng.gen_range(-1.0..=1.0);
            }
            x[4 * h] = rng.gen_range(-1.0..=1.0);
        }
    }
    x
}

fn to_mlp(x: &[f64], h: usize, sc: &Scaling) -> Mlp {
    let p = |j: usize, k: usize| x[4 * j + k];
    Mlp {
        input_min: sc.input_min,
        input_max: sc.input_max,
        output_min: sc.output_min,
        output_max: sc.output_max,
        hidden_weights: (0..h).map(|j| [p(j, 0), p(j, 1)]).collect(),
        hidden_biases: (0..h).map(|j| p(j, 2)).collect(),
        output_weights: (0..h).map(|j| p(j, 3)).collect(),
        output_bias: x[4 * h],
    }
}

/// Train the paper's MLP `(r, β) -> λ` by Levenberg-Marquardt (see the module doc).
/// Inputs and output are scaled to [-1, 1] over the whole dataset; the scaling is stored
/// in the returned [`Mlp`].
pub fn train_mlp(ds: &Dataset, opts: &TrainOptions) -> Result<(Mlp, TrainReport), TrainError> {
    opts.validate()?;
    let sc = Scaling::of(ds)?;
    let split = Split::random(ds.len(), opts.val_fraction, opts.test_fraction, opts.seed)?;
    let w_mean = {
        let s: f64 = split.train.iter().map(|&i| ds.samples[i].weight).sum();
        s / split.train.len() as f64
    };
    let train = Subset::new(ds, &split.train, &sc, w_mean);
    let val = Subset::new(ds, &split.val, &sc, w_mean);
    let h = opts.hidden;
    let np = 4 * h + 1;
    let half = sc.output_half_range();
    let to_tsr_mse = |sse: f64, w: f64| sse / w * half * half;

    // The split uses `seed`; the weights use a generator derived from it.
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x9E37_79B9_7F4A_7C15);
    let mut x = init_weights(h, opts.init, &mut rng);

    let n = train.len();
    let mut jt = DMatrix::<f64>::zeros(np, n);
    let mut j = DMatrix::<f64>::zeros(n, np);
    let mut e = DVector::<f64>::zeros(n);
    let mut jtj = DMatrix::<f64>::zeros(np, np);
    let mut mu = opts.mu0;
    let has_val = val.len() > 0;
    let mut best_x = x.clone();
    let mut best_val = if has_val {
        val.sse(&x, h)
    } else {
        f64::INFINITY
    };
    let mut best_epoch = 0;
    let mut fails = 0;
    let mut history = Vec::new();
    let mut stop = StopReason::MaxEpochs;
    let mut sse = train.sse(&x, h);
    let mut epochs = 0;

    while epochs < opts.max_epochs {
        if sse / train.w_sum <= opts.goal {
            stop = StopReason::Goal;
            break;
        }
        sse = jacobian(&x, h, &train, &mut jt, &mut e);
        let jte = &jt * &e;
        let gradient = 2.0 * jte.norm() / train.w_sum;
        if !gradient.is_finite() {
            return Err(TrainError::Diverged(format!(
                "non-finite gradient at epoch {epochs}"
            )));
        }
        if gradient < opts.min_grad {
            stop = StopReason::MinGradient;
            break;
        }
        jt.transpose_to(&mut j);
        jtj.gemm(1.0, &jt, &j, 0.0);
        epochs += 1;

        let mut accepted = false;
        while mu <= opts.mu_max {
            let mut a = jtj.clone();
            for k in 0..np {
                a[(k, k)] += mu;
            }
            if let Some(ch) = a.cholesky() {
                let delta = ch.solve(&jte);
                let trial: Vec<f64> = x.iter().zip(delta.iter()).map(|(a, d)| a + d).collect();
                let sse_trial = train.sse(&trial, h);
                if sse_trial < sse {
                    x = trial;
                    sse = sse_trial;
                    mu *= opts.mu_dec;
                    accepted = true;
                    break;
                }
            }
            mu *= opts.mu_inc;
        }

        let val_sse = has_val.then(|| val.sse(&x, h));
        history.push(EpochRecord {
            train_mse_tsr: to_tsr_mse(sse, train.w_sum),
            val_mse_tsr: val_sse.map(|v| to_tsr_mse(v, val.w_sum)),
            mu,
            gradient,
        });
        if !accepted {
            stop = StopReason::MuMax;
            break;
        }
        match val_sse {
            Some(v) if v < best_val => {
                best_val = v;
                best_x.clone_from(&x);
                best_epoch = epochs;
                fails = 0;
            }
            Some(_) => {
                fails += 1;
                if fails >= opts.max_fail {
                    stop = StopReason::ValidationStop;
                    break;
                }
            }
            None => {
                best_x.clone_from(&x);
                best_epoch = epochs;
            }
        }
    }

    if x.iter().any(|v| !v.is_finite()) {
        return Err(TrainError::Diverged("non-finite weights".into()));
    }
    let net = to_mlp(&best_x, h, &sc);
    let tip = opts.tip_speed_m_s;
    let report = TrainReport {
        epochs,
        best_epoch,
        stop,
        history,
        train: set_errors(ds, &split.train, tip, |r, p| net.eval(r, p)),
        val: has_val.then(|| set_errors(ds, &split.val, tip, |r, p| net.eval(r, p))),
        test: (!split.test.is_empty())
            .then(|| set_errors(ds, &split.test, tip, |r, p| net.eval(r, p))),
    };
    Ok((net, report))
}

/// [`train_mlp`], then wrap the network and the domain it is valid on as the calibration
/// file's [`Inverter::Mlp`] (checked with [`Inverter::prepare`]).
pub fn train_mlp_inverter(
    ds: &Dataset,
    domain: Domain,
    opts: &TrainOptions,
) -> Result<(Inverter, TrainReport), TrainError> {
    let (network, report) = train_mlp(ds, opts)?;
    let mut inv = Inverter::Mlp { network, domain };
    inv.prepare()
        .map_err(|e| TrainError::Diverged(e.to_string()))?;
    Ok((inv, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::RotorTable;
    use crate::inverter::TableInverter;
    use crate::train::{dataset_from_table, DatasetOptions};

    /// `Ct = 0.9 (1 - e^{-0.35 λ}) e^{-β/0.25}`: `Ct/λ²` falls monotonically in λ.
    pub(crate) fn smooth_table() -> RotorTable {
        let tsr: Vec<f64> = (0..=60).map(|i| 2.0 + 0.2 * i as f64).collect();
        let pitch_rad: Vec<f64> = (0..=15).map(|i| 0.02 * i as f64).collect();
        let mut ct = Vec::new();
        for &b in &pitch_rad {
            for &l in &tsr {
                ct.push(0.9 * (1.0 - (-0.35 * l).exp()) * (-b / 0.25).exp());
            }
        }
        let n = ct.len();
        RotorTable {
            tsr,
            pitch_rad,
            cp: vec![0.0; n],
            ct,
            cq: vec![0.0; n],
        }
    }

    fn small_dataset() -> Dataset {
        let opts = DatasetOptions {
            tsr_min: 4.0,
            tsr_max: 10.0,
            n_pitch: 16,
            n_tsr: 60,
            ..Default::default()
        };
        dataset_from_table(&smooth_table(), &opts).unwrap().0
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let ds = small_dataset();
        let sc = Scaling::of(&ds).unwrap();
        let idx: Vec<usize> = (0..ds.len()).step_by(37).collect();
        let sub = Subset::new(&ds, &idx, &sc, 1.0);
        let h = 3;
        let x = init_weights(h, Init::NguyenWidrow, &mut ChaCha8Rng::seed_from_u64(3));
        let np = 4 * h + 1;
        let mut jt = DMatrix::zeros(np, sub.len());
        let mut e = DVector::zeros(sub.len());
        jacobian(&x, h, &sub, &mut jt, &mut e);
        for i in 0..sub.len() {
            let y = forward(&x, h, sub.s0[i], sub.s1[i]);
            assert!((e[i] - (sub.t[i] - y)).abs() < 1e-14);
            for p in 0..np {
                let step = 1e-6;
                let mut xp = x.clone();
                xp[p] += step;
                let mut xm = x.clone();
                xm[p] -= step;
                let fd = (forward(&xp, h, sub.s0[i], sub.s1[i])
                    - forward(&xm, h, sub.s0[i], sub.s1[i]))
                    / (2.0 * step);
                // The analytic Jacobian uses tanh' = 1 − tanh², exact for f64's tanh;
                // the network's activation is a rational fit within 2.2e-8 of it
                // (`inverter::mlp::tanh`), whose own slope differs by up to about 1e-7
                // (measured 5.3e-8 here).
                assert!(
                    (jt[(p, i)] - fd).abs() < 2e-7,
                    "p {p} i {i}: {} vs {fd}",
                    jt[(p, i)]
                );
            }
        }
    }

    #[test]
    fn training_error_falls_on_accepted_steps_and_is_reproducible() {
        let ds = small_dataset();
        let opts = TrainOptions {
            max_epochs: 60,
            seed: 11,
            ..Default::default()
        };
        let (net, rep) = train_mlp(&ds, &opts).unwrap();
        assert!(rep.history.len() >= 10, "{:?}", rep.stop);
        for w in rep.history.windows(2) {
            assert!(w[1].train_mse_tsr <= w[0].train_mse_tsr, "{w:?}");
        }
        let first = rep.history[0].train_mse_tsr;
        let last = rep.history.last().unwrap().train_mse_tsr;
        assert!(last < 1e-3 * first, "{first} -> {last}");
        let (net2, rep2) = train_mlp(&ds, &opts).unwrap();
        assert_eq!(net, net2, "same seed, same weights, bit for bit");
        assert_eq!(rep.history, rep2.history);
        let (net3, _) = train_mlp(&ds, &TrainOptions { seed: 12, ..opts }).unwrap();
        assert_ne!(net.hidden_weights, net3.hidden_weights);
    }

    /// Train on the smooth synthetic table and compare with exact inversion on a grid
    /// over the domain that is finer than the training grid.
    #[test]
    fn mlp_matches_table_inversion_on_synthetic_table() {
        let table = smooth_table();
        let dopts = DatasetOptions {
            tsr_min: 3.0,
            tsr_max: 12.0,
            n_pitch: 31,
            n_tsr: 120,
            ..Default::default()
        };
        let (ds, domain) = dataset_from_table(&table, &dopts).unwrap();
        let opts = TrainOptions {
            max_epochs: 300,
            seed: 1,
            tip_speed_m_s: Some(63.0),
            ..Default::default()
        };
        let (inv, rep) = train_mlp_inverter(&ds, domain.clone(), &opts).unwrap();
        let exact = TableInverter::from_rotor_table(&table).unwrap();
        let (mut max_d, mut se, mut n) = (0.0_f64, 0.0, 0);
        let (p0, p1) = (
            domain.pitch_rad[0],
            domain.pitch_rad[domain.pitch_rad.len() - 1],
        );
        for k in 0..41 {
            let b = p0 + (p1 - p0) * (k as f64 + 0.5) / 41.0;
            let (lo, hi) = domain.bounds_at(b);
            for i in 0..41 {
                let r = lo + (hi - lo) * (i as f64 + 0.5) / 41.0;
                let got = inv.invert(r, b);
                assert!(got.inside);
                let (l_ref, _, _) = exact.invert(r, b);
                let d = got.tip_speed_ratio - l_ref;
                max_d = max_d.max(d.abs());
                se += d * d;
                n += 1;
            }
        }
        let rms = (se / n as f64).sqrt();
        eprintln!(
            "synthetic: max |Δλ| = {max_d:.4}, rms = {rms:.5}, report {:?}",
            rep.test
        );
        assert!(max_d < 0.03 && rms < 0.005, "max {max_d} rms {rms}");
        let t = rep.test.unwrap();
        assert!(t.rmse_wind_m_s.unwrap() < 0.05, "{t:?}");
    }
}

#[cfg(test)]
mod rosco_tests {
    use super::*;
    use crate::inverter::{Inverter, TableInverter};
    use crate::train::fixtures::{operating_region, rosco_nrel5mw, RADIUS_M};
    use crate::train::{dataset_from_table, DatasetOptions};

    /// MLP trained on ROSCO's NREL 5 MW table around the operating curve, against exact
    /// table inversion at ω = 1 rad/s, R = 63 m, on a grid over the trained domain.
    #[test]
    fn mlp_wind_error_vs_table_on_nrel5mw_operating_region() {
        let table = rosco_nrel5mw();
        let dopts = DatasetOptions {
            pitch_min_rad: Some(-2f64.to_radians()),
            pitch_max_rad: Some(26f64.to_radians()),
            n_pitch: 57,
            n_tsr: 200,
            ct_min: None, // ROSCO's Ct is slightly negative on the curve above 22 m/s
            operating: Some(operating_region(&table)),
            ..Default::default()
        };
        let (ds, domain) = dataset_from_table(&table, &dopts).unwrap();
        let tip = RADIUS_M; // ω = 1 rad/s
        let opts = TrainOptions {
            max_epochs: 400,
            seed: 2,
            tip_speed_m_s: Some(tip),
            ..Default::default()
        };
        let (net, rep) = train_mlp(&ds, &opts).unwrap();
        let exact = TableInverter::from_rotor_table(&table).unwrap();
        let inv = Inverter::Mlp {
            network: net,
            domain: domain.clone(),
        };
        let (p0, p1) = (
            domain.pitch_rad[0],
            domain.pitch_rad[domain.pitch_rad.len() - 1],
        );
        let (mut se, mut max_dv, mut n) = (0.0, 0.0_f64, 0);
        for k in 0..60 {
            let b = p0 + (p1 - p0) * (k as f64 + 0.5) / 60.0;
            let (lo, hi) = domain.bounds_at(b);
            for i in 0..60 {
                let r = lo + (hi - lo) * (i as f64 + 0.5) / 60.0;
                let got = inv.invert(r, b);
                let (l_ref, _, _) = exact.invert(r, b);
                let dv = tip / got.tip_speed_ratio - tip / l_ref;
                se += dv * dv;
                max_dv = max_dv.max(dv.abs());
                n += 1;
            }
        }
        let rms = (se / n as f64).sqrt();
        eprintln!(
            "NREL 5MW: {} samples, {} epochs ({:?}), grid rms Δv = {rms:.4} m/s, max {max_dv:.4} m/s; test {:?}",
            ds.len(),
            rep.epochs,
            rep.stop,
            rep.test
        );
        assert!(rms < 0.05 && max_dv < 0.3, "rms {rms} max {max_dv}");
    }
}
