//! Known test systems for the subspace identification tests: lightly damped tower modes
//! driven by a low-pass thrust, with process and measurement noise, simulated exactly
//! (zero-order hold) from seeded random numbers.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use towerwse::sysid::{IdData, Identification};

/// Sample time of the tests [s] (80 Hz).
pub const TS: f64 = 0.0125;
/// Mean thrust [N].
pub const THRUST_MEAN: f64 = 200e3;
/// Standard deviation of the low-pass thrust [N].
pub const THRUST_STD: f64 = 50e3;

/// One modal degree of freedom `q'' + 2ζω q' + ω² q = ω² g (T + w)`, output `g`-scaled q.
#[derive(Clone, Copy)]
pub struct ModeSpec {
    /// Natural frequency [Hz].
    pub freq_hz: f64,
    /// Damping ratio [1].
    pub zeta: f64,
    /// Static compliance of the mode [m/N].
    pub gain: f64,
}

/// Noise levels of a test record.
#[derive(Clone, Copy)]
pub struct Noise {
    /// Process noise on the force, std relative to the thrust std [1].
    pub process: f64,
    /// Measurement noise std [m] (about 2 % of the output std for GOOD_SNR).
    pub measurement: f64,
}

/// Continuous modal model discretised with a zero-order hold: (Φ, Γ, C).
pub fn discretise(modes: &[ModeSpec]) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>) {
    let n = 2 * modes.len();
    let mut aug = DMatrix::<f64>::zeros(n + 1, n + 1);
    let mut c = DMatrix::<f64>::zeros(1, n);
    for (k, m) in modes.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * m.freq_hz;
        let i = 2 * k;
        aug[(i, i + 1)] = 1.0;
        aug[(i + 1, i)] = -w * w;
        aug[(i + 1, i + 1)] = -2.0 * m.zeta * w;
        aug[(i + 1, n)] = w * w * m.gain;
        c[(0, i)] = 1.0;
    }
    let e = (aug * TS).exp();
    let phi = e.view((0, 0), (n, n)).into_owned();
    let gam = e.view((0, n), (n, 1)).column(0).into_owned();
    (phi, gam, c)
}

/// Static gain of the modal model [m/N].
pub fn true_static_gain(modes: &[ModeSpec]) -> f64 {
    modes.iter().map(|m| m.gain).sum()
}

/// Simulate `n` samples: thrust T = mean + std (first-order low-pass white noise, cut-off
/// `cutoff_hz`, plus 20 % white), force noise, measurement noise. Returns (T, y).
pub fn simulate_record(
    modes: &[ModeSpec],
    noise: Noise,
    n: usize,
    cutoff_hz: f64,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let std_normal = Normal::new(0.0, 1.0).expect("unit normal");
    let (phi, gam, c) = discretise(modes);
    let alpha = (-2.0 * std::f64::consts::PI * cutoff_hz * TS).exp();
    // Low-pass state with unit stationary variance.
    let lp_gain = (1.0 - alpha * alpha).sqrt();
    let mut lp = 0.0;
    let warmup = 4000;
    let mut x = DVector::<f64>::zeros(phi.nrows());
    let mut u = Vec::with_capacity(n);
    let mut y_clean = Vec::with_capacity(n);
    for k in 0..n + warmup {
        lp = alpha * lp + lp_gain * std_normal.sample(&mut rng);
        let t = THRUST_MEAN + THRUST_STD * (lp + 0.2 * std_normal.sample(&mut rng));
        let w = noise.process * THRUST_STD * std_normal.sample(&mut rng);
        if k >= warmup {
            u.push(t);
            y_clean.push((&c * &x)[(0, 0)]);
        }
        x = &phi * x + &gam * (t + w);
    }
    let y = y_clean
        .iter()
        .map(|v| v + noise.measurement * std_normal.sample(&mut rng))
        .collect();
    (u, y)
}

/// The record as identification data with one output `TTDspFA`.
pub fn as_data(u: Vec<f64>, y: Vec<f64>) -> IdData {
    IdData::single(u, vec![y], TS, vec!["TTDspFA".to_string()])
}

/// Test system (a): one tower mode, 0.4 Hz, 2 % damping, 1.2e-6 m/N.
pub fn one_mode() -> Vec<ModeSpec> {
    vec![ModeSpec {
        freq_hz: 0.4,
        zeta: 0.02,
        gain: 1.2e-6,
    }]
}

/// Test system (b): first fore-aft mode 0.4 Hz / 2 % and a second mode 2.5 Hz / 1.5 %.
pub fn two_modes() -> Vec<ModeSpec> {
    vec![
        ModeSpec {
            freq_hz: 0.4,
            zeta: 0.02,
            gain: 1.2e-6,
        },
        ModeSpec {
            freq_hz: 2.5,
            zeta: 0.015,
            gain: 0.15e-6,
        },
    ]
}

/// Good signal-to-noise ratio: force noise 10 % of the thrust std, measurement noise
/// 2 mm (the deflection std is about 0.1 m).
pub const GOOD_SNR: Noise = Noise {
    process: 0.1,
    measurement: 2e-3,
};

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Check that `id` recovered system (a): one mode, frequency within 1 %, damping within
/// 25 % relative, static gain within 2 %, stable (`what` names the case in messages).
pub fn check_one_mode(id: &Identification, what: &str) {
    let truth = one_mode()[0];
    let modes = &id.report.modes;
    assert_eq!(modes.len(), 1, "{what}: modes {modes:?}");
    assert!(
        rel(modes[0].frequency_hz, truth.freq_hz) < 0.01,
        "{what}: {modes:?}"
    );
    assert!(
        rel(modes[0].damping_ratio, truth.zeta) < 0.25,
        "{what}: {modes:?}"
    );
    let g = id.report.static_gain[0];
    assert!(rel(g, truth.gain) < 0.02, "{what}: static gain {g}");
    assert!(id.report.spectral_radius < 1.0);
}
