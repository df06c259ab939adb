//! The tower against the rotor, from the measurements alone (the fused estimator's):
//! two balances that no filter state can absorb.
//!
//! Every [`EVERY_S`], on means over one period of the tower's first fore-aft mode (a
//! moving average of [`EVERY_S`] blocks, which cancels the tower's oscillation) of the
//! first tower signal (deflection or base moment), the rotor speed, the pitch, the air
//! density and the generator torque:
//!
//! - the tower's **static thrust** `T_s`: the windowed signal through the tower model's
//!   static gain;
//! - the **tower's torque** `Q_t`: the aerodynamic torque at the wind of the operating
//!   branch whose thrust is `T_s` (rotor table, measured ω, β, ρ);
//! - the **rotor's thrust** `T_r`: the thrust at the wind whose aerodynamic torque
//!   balances the generator torque on the low-speed shaft plus the rotor's inertia,
//!   `G Tg / η + J dω/dt`.
//!
//! **Generator torque check.** `Q_t` over `G Tg / η + J dω/dt` (the torque's sample: the
//! controller's torque is smooth, so that a unit mistake shows at once) must lie between
//! 1/[`TORQUE_LOW_TRIGGER`] and [`TORQUE_TRIGGER`]; beyond it the torque is untrusted (a ratio near 1000 is a
//! torque in kN·m) until the ratio has stayed within [`TORQUE_RELEASE`] of 1 for
//! [`super::monitor::RECOVERY_S`]: latched, so that the flag does not drop out while the
//! fault lasts, whatever the filter does meanwhile. While it is untrusted the tower's
//! torque stands in for it (`Q_t η / G`).
//!
//! **Thrust drift check.** The gap `g = (T_s − T_r) / T_range` (`T_range` the
//! calibration's thrust range, `|input_offset_n| + 2 input_scale_n`) is a few per cent
//! on a clean run (the rotor table's error, slowly varying with the operating point); its
//! baseline is a slow mean ([`GAP_BASELINE_S`]), frozen while the check is alarmed. A two-sided CUSUM of
//! `(g − baseline) / GAP_SIGMA` with allowance [`CUSUM_ALLOWANCE`] alarms at
//! [`CUSUM_THRESHOLD`]: a drifting or biased tower signal. It is released when |g −
//! baseline| has stayed under [`GAP_RELEASE`] for the recovery time (and the baseline
//! starts afresh from the gap). The generator torque check is not judged while the tower
//! drifts.
//!
//! Allocates nothing after construction.

use super::aero_surface::AeroLoads;
use super::fused::{FusedFilter, FusedInputs};
use super::monitor::{MIN_BALANCE_TORQUE_PER_R3, RECOVERY_S};

/// Interval between two evaluations of the balances [s]: the window's block.
pub const EVERY_S: f64 = 0.1;
/// Most blocks in the window (a tower period of up to 6.4 s) [1].
pub const MAX_BLOCKS: usize = 64;
/// The tower's torque over the generator's, beyond this factor of 1, flags the generator
/// torque [1] (a torque in kN·m gives about 1000; a clean run stays within 2).
pub const TORQUE_TRIGGER: f64 = 10.0;
/// The generator's torque over the tower's, beyond this factor, flags it too [1] (a clean
/// run's lowest ratio, near cut-in, is 0.15; the range check refuses most torques that
/// are too large).
pub const TORQUE_LOW_TRIGGER: f64 = 30.0;
/// ... and within this factor of 1, for the recovery time, releases it [1].
pub const TORQUE_RELEASE: f64 = 3.0;
/// Time constant of the thrust gap's baseline [s].
pub const GAP_BASELINE_S: f64 = 20.0;
/// Typical deviation of the thrust gap from its baseline on a clean run, in the
/// calibration's thrust range [1].
pub const GAP_SIGMA: f64 = 0.02;
/// CUSUM allowance, in [`GAP_SIGMA`] [1].
pub const CUSUM_ALLOWANCE: f64 = 3.0;
/// CUSUM alarm threshold, in [`GAP_SIGMA`]·s [1·s].
pub const CUSUM_THRESHOLD: f64 = 0.5;
/// The gap's deviation under which a drift alarm is released (the baseline then starts
/// afresh from the gap) [1].
pub const GAP_RELEASE: f64 = 0.1;
/// Time after a (re)start before the drift check judges: its baseline settles [s].
pub const GAP_WARMUP_S: f64 = 20.0;

/// The constants of a [`CrossCheck`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossCheckSettings {
    /// Sample time [s].
    pub sample_time_s: f64,
    /// Rotor radius [m].
    pub rotor_radius_m: f64,
    /// G / η [1].
    pub shaft_gain: f64,
    /// Drivetrain inertia on the low-speed shaft [kg·m²].
    pub inertia_kg_m2: f64,
    /// Static gain of the first tower output [output unit / N].
    pub static_gain: f64,
    /// The first output's offset [output unit] and the model's thrust offset [N].
    pub output_offset: f64,
    /// See `output_offset`.
    pub input_offset_n: f64,
    /// The tower's first fore-aft mode's period [s] (the window's length).
    pub tower_period_s: f64,
    /// The thrust the gap is measured in [N]: the calibration's thrust range.
    pub thrust_scale_n: f64,
}

/// What a [`CrossCheck`] says after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CrossVerdict {
    /// The generator torque is untrusted (latched).
    pub torque_untrusted: bool,
    /// The tower's torque over the generator's, at the last evaluation [1] (NaN before
    /// the first or when not judged).
    pub torque_ratio: f64,
    /// Generator torque (high-speed shaft) that stands in while it is untrusted [N·m].
    pub stand_in_torque_n_m: f64,
    /// The tower signal drifts (latched).
    pub drift: bool,
    /// The relative thrust gap less its baseline, at the last evaluation [1].
    pub gap_deviation: f64,
    /// The tower's static thrust `T_s` and the rotor's thrust `T_r` at the last
    /// evaluation [N].
    pub tower_thrust_n: f64,
    /// See `tower_thrust_n`.
    pub rotor_thrust_n: f64,
}

/// The cross check. See the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossCheck {
    s: CrossCheckSettings,
    every: u32,
    /// Blocks of `every` samples in the window (one tower period).
    blocks: usize,
    release_samples: u32,
    warmup_evaluations: u32,
    gap_weight: f64,
    // State.
    /// This block's sums of the tower signal, ω, β, ρ and the generator torque (NaN if a
    /// sample was not finite).
    sum: [f64; 5],
    /// The last blocks' means, a ring (NaN: not yet filled); `head` the next to write.
    ring: [[f64; 5]; MAX_BLOCKS],
    head: usize,
    /// ω̄ at the last evaluation [rad/s].
    last_omega: f64,
    count: u32,
    evaluations: u32,
    torque_below: u32,
    gap_baseline: f64,
    cusum: [f64; 2],
    drift_below: u32,
    verdict: CrossVerdict,
}

impl CrossCheck {
    /// Length of [`CrossCheck::state`].
    pub const STATE_LEN: usize = 5 + 5 * MAX_BLOCKS + 1 + 20;

    /// A check with these constants.
    pub fn new(s: CrossCheckSettings) -> CrossCheck {
        let ts = s.sample_time_s;
        let every = (EVERY_S / ts).round().max(1.0) as u32;
        let te = f64::from(every) * ts;
        let blocks = (s.tower_period_s / te)
            .round()
            .clamp(1.0, MAX_BLOCKS as f64) as usize;
        let release_samples = (RECOVERY_S / ts).ceil() as u32;
        CrossCheck {
            s,
            every,
            blocks,
            release_samples,
            warmup_evaluations: (GAP_WARMUP_S / te).ceil() as u32,
            gap_weight: te / GAP_BASELINE_S,
            sum: [0.0; 5],
            ring: [[f64::NAN; 5]; MAX_BLOCKS],
            head: 0,
            last_omega: f64::NAN,
            count: 0,
            evaluations: 0,
            torque_below: release_samples + blocks as u32 * every,
            gap_baseline: f64::NAN,
            cusum: [0.0; 2],
            drift_below: 0,
            verdict: CrossVerdict {
                torque_ratio: f64::NAN,
                ..CrossVerdict::default()
            },
        }
    }

    /// The verdict of the last step.
    pub fn verdict(&self) -> &CrossVerdict {
        &self.verdict
    }

    /// The filter restarted (the rotor stopped): forget the windows, keep the latches.
    pub fn restart(&mut self) {
        self.sum = [0.0; 5];
        self.ring = [[f64::NAN; 5]; MAX_BLOCKS];
        self.head = 0;
        self.last_omega = f64::NAN;
        self.count = 0;
        self.evaluations = 0;
        self.gap_baseline = f64::NAN;
        self.cusum = [0.0; 2];
    }

    /// Back to the state after construction.
    pub fn reset(&mut self) {
        *self = CrossCheck::new(self.s);
    }

    /// One step: the first tower signal `y` (`tower_usable`: finite, in range, not
    /// stuck), and the rotor's inputs (those found usable; `torque_n_m` the measured
    /// generator torque). `filter` gives the rotor table and the operating branch.
    pub fn step(
        &mut self,
        filter: &FusedFilter,
        y: Option<f64>,
        inp: &FusedInputs,
        torque_n_m: f64,
    ) -> CrossVerdict {
        let x = [
            y.unwrap_or(f64::NAN),
            inp.rotor_speed_rad_s,
            inp.blade_pitch_rad,
            inp.air_density_kg_m3,
            torque_n_m,
        ];
        for (m, &v) in self.sum.iter_mut().zip(&x) {
            *m += v;
        }
        self.count += 1;
        if self.count < self.every {
            return self.verdict;
        }
        self.count = 0;
        let n = f64::from(self.every);
        self.ring[self.head] = self.sum.map(|v| v / n);
        self.head = (self.head + 1) % MAX_BLOCKS;
        self.sum = [0.0; 5];
        // The window: the last `blocks` blocks (NaN if one of them had a sample missing).
        let mut mean = [0.0; 5];
        for j in 0..self.blocks {
            let b = &self.ring[(self.head + MAX_BLOCKS - 1 - j) % MAX_BLOCKS];
            for (m, v) in mean.iter_mut().zip(b) {
                *m += v;
            }
        }
        let [ym, w, beta, rho, tg] = mean.map(|v| v / self.blocks as f64);
        let te = f64::from(self.every) * self.s.sample_time_s;
        let w_dot = if self.last_omega.is_finite() {
            (w - self.last_omega) / te
        } else {
            0.0
        };
        self.last_omega = w;
        let ok = [ym, w, beta, rho].iter().all(|v| v.is_finite()) && w > 0.0;
        if !ok {
            // Nothing to judge this time: the latches hold.
            return self.verdict;
        }
        self.evaluations = self.evaluations.saturating_add(1);
        let at = FusedInputs {
            rotor_speed_rad_s: w,
            blade_pitch_rad: beta,
            generator_torque_n_m: tg,
            air_density_kg_m3: rho,
        };
        let thrust_s = self.s.input_offset_n + (ym - self.s.output_offset) / self.s.static_gain;
        let inertia = self.s.inertia_kg_m2 * w_dot;
        let r3 = self.s.rotor_radius_m.powi(3);
        let min_torque = MIN_BALANCE_TORQUE_PER_R3 * r3;
        // The generator torque: its sample against the tower's torque.
        let tower = filter.loads_where(|a: &AeroLoads| a.thrust_n, thrust_s, &at);
        // (Without the rotor's inertia: the recorded rotor speed follows the true torque,
        // so that J dω/dt balances nothing of a mistaken one.)
        let shaft = self.s.shaft_gain * torque_n_m;
        let v = &mut self.verdict;
        v.torque_ratio = f64::NAN;
        // (Not judged while the tower drifts: its torque is then wrong.)
        if !v.drift
            && shaft.is_finite()
            && thrust_s > 0.0
            && (tower.torque_n_m > min_torque || shaft > min_torque)
        {
            let ratio = tower.torque_n_m / shaft.max(f64::MIN_POSITIVE);
            v.torque_ratio = ratio;
            if !(1.0 / TORQUE_LOW_TRIGGER..=TORQUE_TRIGGER).contains(&ratio) {
                v.torque_untrusted = true;
                self.torque_below = 0;
            } else if (1.0 / TORQUE_RELEASE..=TORQUE_RELEASE).contains(&ratio) {
                // Samples the ratio has been back near 1 (counted on when trusted).
                self.torque_below = self.torque_below.saturating_add(self.every);
                if self.torque_below >= self.release_samples {
                    v.torque_untrusted = false;
                }
            } else if v.torque_untrusted {
                self.torque_below = 0;
            }
        }
        v.stand_in_torque_n_m = (tower.torque_n_m - inertia).max(0.0) / self.s.shaft_gain;
        // The thrust gap, on the windowed torque (the trusted one).
        let shaft_mean = if v.torque_untrusted {
            tower.torque_n_m
        } else {
            self.s.shaft_gain * tg + inertia
        };
        // (A torque sample missing in the window: `tg` is NaN, the gap not judged.)
        let rotor = filter.loads_where(|a: &AeroLoads| a.torque_n_m, shaft_mean, &at);
        v.gap_deviation = f64::NAN;
        v.tower_thrust_n = thrust_s;
        v.rotor_thrust_n = rotor.thrust_n;
        // Judged once the window holds no sample of an untrusted torque.
        let torque_settled =
            self.torque_below >= self.release_samples + self.blocks as u32 * self.every;
        if shaft_mean.is_finite()
            && shaft_mean > min_torque
            && !v.torque_untrusted
            && torque_settled
        {
            let gap = (thrust_s - rotor.thrust_n) / self.s.thrust_scale_n;
            if !self.gap_baseline.is_finite() {
                self.gap_baseline = gap;
            }
            let dev = gap - self.gap_baseline;
            v.gap_deviation = dev;
            if v.drift {
                if dev.abs() < GAP_RELEASE {
                    self.drift_below += self.every;
                    if self.drift_below >= self.release_samples {
                        v.drift = false;
                        self.gap_baseline = gap;
                    }
                } else {
                    self.drift_below = 0;
                }
            } else if self.evaluations > self.warmup_evaluations {
                let z = dev / GAP_SIGMA;
                self.cusum[0] = (self.cusum[0] + (z - CUSUM_ALLOWANCE) * te).max(0.0);
                self.cusum[1] = (self.cusum[1] + (-z - CUSUM_ALLOWANCE) * te).max(0.0);
                if self.cusum[0] > CUSUM_THRESHOLD || self.cusum[1] > CUSUM_THRESHOLD {
                    v.drift = true;
                    self.drift_below = 0;
                    self.cusum = [0.0; 2];
                }
            }
            if !v.drift {
                self.gap_baseline += self.gap_weight * (gap - self.gap_baseline);
            }
        }
        self.verdict
    }

    /// The dynamic state as a flat array.
    pub fn state(&self) -> [f64; Self::STATE_LEN] {
        let v = &self.verdict;
        let mut out = [0.0; Self::STATE_LEN];
        let r = 5 + 5 * MAX_BLOCKS;
        let s = &mut out;
        s[..5].copy_from_slice(&self.sum);
        for (j, b) in self.ring.iter().enumerate() {
            s[5 + 5 * j..10 + 5 * j].copy_from_slice(b);
        }
        s[r] = self.head as f64;
        let s = &mut s[r + 1..];
        s[5] = self.last_omega;
        s[6] = f64::from(self.count);
        s[7] = f64::from(self.evaluations);
        s[8] = f64::from(self.torque_below);
        s[9] = f64::from(self.drift_below);
        s[10] = self.gap_baseline;
        s[11..13].copy_from_slice(&self.cusum);
        s[13] = f64::from(u8::from(v.torque_untrusted));
        s[14] = v.torque_ratio;
        s[15] = v.stand_in_torque_n_m;
        s[16] = f64::from(u8::from(v.drift));
        s[17] = v.gap_deviation;
        s[18] = v.tower_thrust_n;
        s[19] = v.rotor_thrust_n;
        out
    }

    /// Restore [`CrossCheck::state`]; false if the length is wrong or a count is not a
    /// count.
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        if s.len() != Self::STATE_LEN {
            return false;
        }
        let r = 5 + 5 * MAX_BLOCKS;
        let head = s[r];
        if !(head.is_finite() && head >= 0.0 && head < MAX_BLOCKS as f64 && head.fract() == 0.0) {
            return false;
        }
        let (ring, s) = s.split_at(r + 1);
        let count =
            |x: f64| (x.is_finite() && x >= 0.0 && x <= f64::from(u32::MAX)).then_some(x as u32);
        let (Some(c), Some(e), Some(tb), Some(db)) =
            (count(s[6]), count(s[7]), count(s[8]), count(s[9]))
        else {
            return false;
        };
        self.sum.copy_from_slice(&ring[..5]);
        for (j, b) in self.ring.iter_mut().enumerate() {
            b.copy_from_slice(&ring[5 + 5 * j..10 + 5 * j]);
        }
        self.head = head as usize;
        self.last_omega = s[5];
        self.count = c;
        self.evaluations = e;
        self.torque_below = tb;
        self.drift_below = db;
        self.gap_baseline = s[10];
        self.cusum.copy_from_slice(&s[11..13]);
        self.verdict = CrossVerdict {
            torque_untrusted: s[13] != 0.0,
            torque_ratio: s[14],
            stand_in_torque_n_m: s[15],
            drift: s[16] != 0.0,
            gap_deviation: s[17],
            tower_thrust_n: s[18],
            rotor_thrust_n: s[19],
        };
        true
    }
}
