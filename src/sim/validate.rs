//! The simulator against OpenFAST on the same wind: channel statistics, time correlation,
//! the tower's fore-aft spectral peak, and binned operating points.
//!
//! Both records are compared on the window `[t_skip, t_end]` common to both, ours linearly
//! interpolated onto OpenFAST's time stamps (the two runs share the time origin when both
//! sample the same `.bts` as InflowWind does, see [`crate::io::FullField`]). Values are
//! converted to SI from each record's own units. Per channel x (ours) and y (OpenFAST):
//!
//! ```text
//! mean, std (population), min, max of each;   ρ = Pearson(x, y);   RMSE = sqrt(mean((x − y)²))
//! ```
//!
//! and the lag at which the cross-correlation of x with y peaks ([`signal::cross_correlation_peak`],
//! positive when ours is late).
//!
//! Tower peak: the Welch PSD of `TTDspFA` (Hann segments of `M` samples, 50 % overlap, `M`
//! the largest power of two ≤ min(n/4, 100 s/Δt)) of each record; the peak is the largest
//! value of the 3-bin moving average of the PSD in the search band (by default `[0.7, 1.4]·f₁`, f₁ the first fore-aft frequency of the turbine
//! file's tower, [`crate::aero::tower_modes`]), refined by the vertex of the parabola through
//! `ln P` at the peak bin and its neighbours: `f = f_k + Δf (ln P₋ − ln P₊) / (2 (ln P₋ − 2 ln P₀ + ln P₊))`.
//!
//! Binned operating points (the usual way to read a steady curve out of turbulent records):
//! the window is cut into blocks of `T_avg` (10 s), each block averaged; the blocks are
//! binned by their mean `RtVAvgxh` in bins of width `Δv` centred on multiples of `Δv`, and
//! each bin reports the mean over its blocks of wind, rotor speed, pitch, thrust and
//! tower-top deflection. [`steady_curve`] gives ours from [`operating_point`] at the bin
//! centres.

use std::path::PathBuf;

use super::control::{Actuators, SimError, TurbineControl};
use super::run::{simulate, simulate_with, to_record, SimOptions};
use super::steady::{operating_point, OperatingPoint};
use crate::aero::error::AeroError;
use crate::aero::turbine::Turbine;
use crate::io::{FullField, IoError, Quantity, Record};
use crate::signal::{self, SignalError};
use crate::wind::source::WindSource;

/// Errors of the comparison.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    /// A record lacks a channel the comparison needs.
    #[error("{record}: no channel `{channel}`")]
    MissingChannel {
        /// The record (file, or `simulator`).
        record: String,
        /// The channel name.
        channel: &'static str,
    },
    /// A channel's unit is unknown or measures another quantity.
    #[error("{record}: channel `{channel}` has unit `{unit}`, expected a unit of {expected}")]
    BadUnit {
        /// The record.
        record: String,
        /// The channel.
        channel: &'static str,
        /// Its unit.
        unit: String,
        /// The quantity expected.
        expected: Quantity,
    },
    /// The records do not overlap after the skipped start.
    #[error("the records overlap on [{start_s} s, {end_s} s] after skipping the start: need at least {need_s} s")]
    NoOverlap {
        /// Start of the common window [s].
        start_s: f64,
        /// End of the common window [s].
        end_s: f64,
        /// Least length accepted [s].
        need_s: f64,
    },
    /// An option is out of range.
    #[error("option `{name}` = {value} is invalid: expected {expected}")]
    BadOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What would be accepted.
        expected: &'static str,
    },
    /// A statistic failed (a constant or non-finite channel).
    #[error("channel `{channel}`: {source}")]
    Signal {
        /// The channel.
        channel: &'static str,
        /// The cause.
        source: SignalError,
    },
    /// Reading a record failed.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The wind field is malformed.
    #[error(transparent)]
    Wind(#[from] crate::wind::WindError),
    /// The simulation or an operating point failed.
    #[error(transparent)]
    Aero(#[from] AeroError),
    /// The closed-loop simulation (e.g. its controller library) failed.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// A compared channel: its OpenFAST name, quantity and the unit it is shown in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSpec {
    /// OpenFAST channel name.
    pub name: &'static str,
    /// Physical quantity (the SI unit of the statistics).
    pub quantity: Quantity,
    /// Unit for tables and plots.
    pub display_unit: &'static str,
    /// Display value per SI value [display unit / SI unit].
    pub display_factor: f64,
}

const RPM_PER_RAD_S: f64 = 30.0 / std::f64::consts::PI;

/// The channels compared, in table order.
pub const CHANNELS: [ChannelSpec; 6] = [
    ChannelSpec {
        name: "RtVAvgxh",
        quantity: Quantity::Velocity,
        display_unit: "m/s",
        display_factor: 1.0,
    },
    ChannelSpec {
        name: "RotSpeed",
        quantity: Quantity::AngularVelocity,
        display_unit: "rpm",
        display_factor: RPM_PER_RAD_S,
    },
    ChannelSpec {
        name: "BldPitch1",
        quantity: Quantity::Angle,
        display_unit: "deg",
        display_factor: 180.0 / std::f64::consts::PI,
    },
    ChannelSpec {
        name: "RtAeroFxh",
        quantity: Quantity::Force,
        display_unit: "kN",
        display_factor: 1e-3,
    },
    ChannelSpec {
        name: "GenPwr",
        quantity: Quantity::Power,
        display_unit: "kW",
        display_factor: 1e-3,
    },
    ChannelSpec {
        name: "TTDspFA",
        quantity: Quantity::Length,
        display_unit: "m",
        display_factor: 1.0,
    },
];

/// Summary statistics of one series, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl Stats {
    /// Statistics of `x`.
    pub fn of(x: &[f64]) -> Result<Stats, SignalError> {
        Ok(Stats {
            mean: signal::mean(x)?,
            std: signal::std(x)?,
            min: x.iter().copied().fold(f64::INFINITY, f64::min),
            max: x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// One channel, ours against OpenFAST's, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelComparison {
    /// Which channel.
    pub spec: ChannelSpec,
    /// Our simulator.
    pub ours: Stats,
    /// OpenFAST.
    pub openfast: Stats,
    /// Pearson correlation in time, ours against OpenFAST's [-] (NaN if either is constant
    /// to rounding, std ≤ 1e-9 max(|mean|, 1), as the pitch below rated).
    pub correlation: f64,
    /// RMS difference [SI unit of the channel].
    pub rmse: f64,
    /// Lag of ours behind OpenFAST's at the peak of their cross-correlation (searched up
    /// to ±10 s; NaN if either is constant) [s].
    pub lag_s: f64,
}

impl ChannelComparison {
    /// Relative difference of the means, `(ours − OpenFAST) / |OpenFAST|` [-].
    pub fn mean_error(&self) -> f64 {
        (self.ours.mean - self.openfast.mean) / self.openfast.mean.abs()
    }
}

/// The tower fore-aft spectral peak of both records.
#[derive(Debug, Clone, PartialEq)]
pub struct TowerPeak {
    /// Frequencies of the PSDs [Hz].
    pub frequency_hz: Vec<f64>,
    /// Our `TTDspFA` PSD [m²/Hz].
    pub ours_psd: Vec<f64>,
    /// OpenFAST's `TTDspFA` PSD [m²/Hz].
    pub openfast_psd: Vec<f64>,
    /// Band searched [Hz].
    pub band_hz: (f64, f64),
    /// Our peak frequency [Hz].
    pub ours_hz: f64,
    /// OpenFAST's peak frequency [Hz].
    pub openfast_hz: f64,
}

/// Settings of [`compare`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareOptions {
    /// Start of the compared window (skips both runs' start-up transients) [s].
    pub skip_start_s: f64,
    /// Frequency band searched for the tower peak [Hz].
    pub tower_band_hz: (f64, f64),
}

impl CompareOptions {
    /// Skip 60 s; search the tower peak in `[0.7, 1.4]` times the turbine's first
    /// fore-aft tower frequency.
    pub fn for_turbine(turbine: &Turbine) -> CompareOptions {
        let f1 = turbine
            .tower
            .fore_aft_mode(1, turbine.environment.gravity_m_s2)
            .frequency_hz;
        CompareOptions {
            skip_start_s: 60.0,
            tower_band_hz: (0.7 * f1, 1.4 * f1),
        }
    }
}

/// Column headers of [`Comparison::table_rows`].
pub const TABLE_HEADERS: [&str; 14] = [
    "channel",
    "unit",
    "mean ours",
    "mean OpenFAST",
    "Δmean",
    "std ours",
    "std OpenFAST",
    "min ours",
    "min OpenFAST",
    "max ours",
    "max OpenFAST",
    "corr",
    "RMSE",
    "lag [s]",
];

/// Everything [`compare`] measures.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Compared window [s].
    pub window_s: (f64, f64),
    /// Number of (OpenFAST) samples compared.
    pub samples: usize,
    /// One entry per [`CHANNELS`] entry, in that order.
    pub channels: Vec<ChannelComparison>,
    /// The tower peak.
    pub tower: TowerPeak,
}

impl Comparison {
    /// The comparison of channel `name`, if compared.
    pub fn channel(&self, name: &str) -> Option<&ChannelComparison> {
        self.channels.iter().find(|c| c.spec.name == name)
    }

    /// A Markdown table: one row per channel in display units, then the tower peak.
    pub fn markdown_table(&self) -> String {
        let mut s = format!("| {} |\n|---|---|", TABLE_HEADERS.join(" | "));
        s.push_str(&"---:|".repeat(TABLE_HEADERS.len() - 2));
        s.push('\n');
        for row in self.table_rows() {
            s.push_str(&format!("| {} |\n", row.join(" | ")));
        }
        let t = &self.tower;
        s.push_str(&format!(
            "\nTower FA peak of TTDspFA (searched {:.3}–{:.3} Hz): ours {:.4} Hz, OpenFAST {:.4} Hz ({:+.1} %).\n",
            t.band_hz.0,
            t.band_hz.1,
            t.ours_hz,
            t.openfast_hz,
            100.0 * (t.ours_hz / t.openfast_hz - 1.0)
        ));
        s
    }

    /// The same table as CSV in display units (mean difference relative, NaN where undefined):
    /// a header line, one line per channel, then a `tower_peak` line in Hz.
    pub fn csv_table(&self) -> String {
        let mut s = String::from(
            "channel,unit,mean_ours,mean_openfast,mean_rel_diff,std_ours,std_openfast,min_ours,min_openfast,max_ours,max_openfast,correlation,rmse,lag_s\n",
        );
        for c in &self.channels {
            let f = c.spec.display_factor;
            let vals = [
                c.ours.mean * f,
                c.openfast.mean * f,
                c.mean_error(),
                c.ours.std * f,
                c.openfast.std * f,
                c.ours.min * f,
                c.openfast.min * f,
                c.ours.max * f,
                c.openfast.max * f,
                c.correlation,
                c.rmse * f,
                c.lag_s,
            ];
            let cells: Vec<String> = vals.iter().map(|v| format!("{v:.6}")).collect();
            s.push_str(&format!(
                "{},{},{}\n",
                c.spec.name,
                c.spec.display_unit,
                cells.join(",")
            ));
        }
        let t = &self.tower;
        s.push_str(&format!(
            "tower_peak,Hz,{},{},{},,,,,,,,,\n",
            t.ours_hz,
            t.openfast_hz,
            t.ours_hz / t.openfast_hz - 1.0
        ));
        s
    }

    /// The table's cells in display units, one row per channel, columns [`TABLE_HEADERS`].
    pub fn table_rows(&self) -> Vec<Vec<String>> {
        self.channels
            .iter()
            .map(|c| {
                let f = c.spec.display_factor;
                let v = |x: f64| format!("{:.4}", x * f);
                vec![
                    c.spec.name.to_string(),
                    c.spec.display_unit.to_string(),
                    v(c.ours.mean),
                    v(c.openfast.mean),
                    if c.openfast.mean.abs() > 0.0 {
                        format!("{:+.1} %", 100.0 * c.mean_error())
                    } else {
                        "–".into()
                    },
                    v(c.ours.std),
                    v(c.openfast.std),
                    v(c.ours.min),
                    v(c.openfast.min),
                    v(c.ours.max),
                    v(c.openfast.max),
                    if c.correlation.is_finite() {
                        format!("{:.3}", c.correlation)
                    } else {
                        "–".into()
                    },
                    v(c.rmse),
                    if c.lag_s.is_finite() {
                        format!("{:+.2}", c.lag_s)
                    } else {
                        "–".into()
                    },
                ]
            })
            .collect()
    }
}

fn label(record: &Record, fallback: &str) -> String {
    if record.path.as_os_str().is_empty() {
        fallback.to_string()
    } else {
        record.path.display().to_string()
    }
}

/// Channel `spec` of `record` in SI units.
pub fn channel_si(
    record: &Record,
    spec: &ChannelSpec,
    what: &str,
) -> Result<Vec<f64>, ValidateError> {
    let ch = record
        .channel(spec.name)
        .ok_or_else(|| ValidateError::MissingChannel {
            record: label(record, what),
            channel: spec.name,
        })?;
    let f =
        crate::io::si_factor(&ch.unit, spec.quantity).ok_or_else(|| ValidateError::BadUnit {
            record: label(record, what),
            channel: spec.name,
            unit: ch.unit.clone(),
            expected: spec.quantity,
        })?;
    Ok(ch.values.iter().map(|v| v * f).collect())
}

/// Linear interpolation of `(t, y)` (t increasing) at `tq`, held at the ends.
fn interpolate(t: &[f64], y: &[f64], tq: &[f64]) -> Vec<f64> {
    let n = t.len().min(y.len());
    let mut out = Vec::with_capacity(tq.len());
    let mut k = 0usize;
    for &x in tq {
        if n == 0 {
            out.push(f64::NAN);
            continue;
        }
        while k + 2 < n && t[k + 1] <= x {
            k += 1;
        }
        if n == 1 || x <= t[0] {
            out.push(y[0]);
        } else if x >= t[n - 1] {
            out.push(y[n - 1]);
        } else {
            let (t0, t1) = (t[k], t[k + 1]);
            let w = if t1 > t0 { (x - t0) / (t1 - t0) } else { 0.0 };
            out.push(y[k] + w * (y[k + 1] - y[k]));
        }
    }
    out
}

/// Welch segment length: the largest power of two that is ≤ n/4 and ≤ 100 s / dt, and at
/// least 64 (resolution about 0.01 Hz on long records, and at least 7 segments).
fn segment_len(n: usize, dt_s: f64) -> usize {
    let cap = (n / 4).min((100.0 / dt_s) as usize).max(64);
    let mut m = 64usize;
    while m * 2 <= cap {
        m *= 2;
    }
    m
}

/// Frequency of the largest PSD value within `band` [Hz], after a 3-bin moving average
/// of the PSD (a Welch estimate from few segments is noisy bin to bin), refined by a
/// parabola in ln P.
pub fn spectral_peak_hz(freq_hz: &[f64], psd: &[f64], band: (f64, f64)) -> Option<f64> {
    let n = freq_hz.len().min(psd.len());
    let psd: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            psd[a..=b].iter().sum::<f64>() / (b - a + 1) as f64
        })
        .collect();
    let k = (0..n)
        .filter(|&i| freq_hz[i] >= band.0 && freq_hz[i] <= band.1 && psd[i] > 0.0)
        .max_by(|&a, &b| psd[a].total_cmp(&psd[b]))?;
    if k == 0 || k + 1 >= psd.len() || psd[k - 1] <= 0.0 || psd[k + 1] <= 0.0 {
        return Some(freq_hz[k]);
    }
    let (a, b, c) = (psd[k - 1].ln(), psd[k].ln(), psd[k + 1].ln());
    let den = a - 2.0 * b + c;
    let d = if den < 0.0 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Some(freq_hz[k] + d * (freq_hz[k + 1] - freq_hz[k]))
}

/// Compares `ours` with `openfast` on their common window after `opts.skip_start_s`.
pub fn compare(
    ours: &Record,
    openfast: &Record,
    opts: &CompareOptions,
) -> Result<Comparison, ValidateError> {
    let (b0, b1) = opts.tower_band_hz;
    if !(b0.is_finite() && b1.is_finite() && 0.0 <= b0 && b0 < b1) {
        return Err(ValidateError::BadOption {
            name: "tower_band_hz",
            value: b0,
            expected: "0 ≤ lower < upper, finite",
        });
    }
    if !opts.skip_start_s.is_finite() {
        return Err(ValidateError::BadOption {
            name: "skip_start_s",
            value: opts.skip_start_s,
            expected: "a finite time",
        });
    }
    let end = |r: &Record| r.time_s.last().copied().unwrap_or(f64::NEG_INFINITY);
    let start = |r: &Record| r.time_s.first().copied().unwrap_or(f64::INFINITY);
    let t0 = opts.skip_start_s.max(start(ours)).max(start(openfast));
    let t1 = end(ours).min(end(openfast));
    let need_s = 20.0;
    if t1 - t0 < need_s || t1.is_nan() || t0.is_nan() {
        return Err(ValidateError::NoOverlap {
            start_s: t0,
            end_s: t1,
            need_s,
        });
    }
    let idx: Vec<usize> = (0..openfast.time_s.len())
        .filter(|&i| (t0..=t1).contains(&openfast.time_s[i]))
        .collect();
    let tq: Vec<f64> = idx.iter().map(|&i| openfast.time_s[i]).collect();
    let dt = (tq[tq.len() - 1] - tq[0]) / (tq.len() - 1) as f64;
    let mut channels = Vec::with_capacity(CHANNELS.len());
    let mut tower = None;
    for spec in &CHANNELS {
        let theirs_all = channel_si(openfast, spec, "OpenFAST record")?;
        let theirs: Vec<f64> = idx.iter().map(|&i| theirs_all[i]).collect();
        let mine = interpolate(
            &ours.time_s,
            &channel_si(ours, spec, "simulator record")?,
            &tq,
        );
        let err = |source| ValidateError::Signal {
            channel: spec.name,
            source,
        };
        let ours_stats = Stats::of(&mine).map_err(err)?;
        let of_stats = Stats::of(&theirs).map_err(err)?;
        // A channel constant to rounding (the pitch below rated) has no correlation.
        let flat = |st: &Stats| st.std <= 1e-9 * st.mean.abs().max(1.0);
        let (correlation, lag_s) = match signal::correlation(&mine, &theirs) {
            _ if flat(&ours_stats) || flat(&of_stats) => (f64::NAN, f64::NAN),
            Ok(r) => {
                let peak = signal::cross_correlation_peak(&mine, &theirs, dt, 10.0).map_err(err)?;
                (r, peak.lag_s)
            }
            Err(SignalError::ZeroVariance { .. }) => (f64::NAN, f64::NAN),
            Err(e) => return Err(err(e)),
        };
        channels.push(ChannelComparison {
            spec: *spec,
            ours: ours_stats,
            openfast: of_stats,
            correlation,
            rmse: signal::rmse(&mine, &theirs).map_err(err)?,
            lag_s,
        });
        if spec.name == "TTDspFA" {
            let m = segment_len(tq.len(), dt);
            let (f, p_ours) = signal::welch_psd(&mine, dt, m).map_err(err)?;
            let (_, p_of) = signal::welch_psd(&theirs, dt, m).map_err(err)?;
            let peak = |p: &[f64]| spectral_peak_hz(&f, p, opts.tower_band_hz).unwrap_or(f64::NAN);
            tower = Some(TowerPeak {
                ours_hz: peak(&p_ours),
                openfast_hz: peak(&p_of),
                band_hz: opts.tower_band_hz,
                frequency_hz: f,
                ours_psd: p_ours,
                openfast_psd: p_of,
            });
        }
    }
    let tower = tower.ok_or(ValidateError::MissingChannel {
        record: "comparison".into(),
        channel: "TTDspFA",
    })?;
    Ok(Comparison {
        window_s: (tq[0], tq[tq.len() - 1]),
        samples: tq.len(),
        channels,
        tower,
    })
}

/// Settings of [`binned_averages`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinOptions {
    /// Start of the binned window [s].
    pub skip_start_s: f64,
    /// Length of the averaging blocks [s].
    pub averaging_s: f64,
    /// Width of the wind-speed bins, centred on multiples of it [m/s].
    pub bin_width_m_s: f64,
}

impl Default for BinOptions {
    fn default() -> Self {
        BinOptions {
            skip_start_s: 60.0,
            averaging_s: 10.0,
            bin_width_m_s: 1.0,
        }
    }
}

/// One wind-speed bin of block averages, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinnedPoint {
    /// Bin centre [m/s].
    pub bin_m_s: f64,
    /// Number of blocks in the bin.
    pub blocks: usize,
    /// Mean rotor-averaged wind of the blocks [m/s].
    pub wind_m_s: f64,
    /// Mean rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Mean blade pitch [rad].
    pub pitch_rad: f64,
    /// Mean aerodynamic thrust [N].
    pub thrust_n: f64,
    /// Mean tower-top fore-aft deflection [m].
    pub tower_top_m: f64,
}

/// Block averages of `record` binned by rotor-averaged wind (`RtVAvgxh`), ascending in wind.
pub fn binned_averages(
    record: &Record,
    opts: &BinOptions,
) -> Result<Vec<BinnedPoint>, ValidateError> {
    for (name, v) in [
        ("averaging_s", opts.averaging_s),
        ("bin_width_m_s", opts.bin_width_m_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ValidateError::BadOption {
                name,
                value: v,
                expected: "a positive finite value",
            });
        }
    }
    // RtVAvgxh, RotSpeed, BldPitch1, RtAeroFxh, TTDspFA.
    let cols: Vec<Vec<f64>> = [0usize, 1, 2, 3, 5]
        .iter()
        .map(|&i| channel_si(record, &CHANNELS[i], "record"))
        .collect::<Result<_, _>>()?;
    let t = &record.time_s;
    let dt = record.dt()?;
    // A block must hold 99 % of its samples (the last one is usually short).
    let min_samples = (0.99 * opts.averaging_s / dt).floor().max(1.0) as usize;
    let mut sums: std::collections::BTreeMap<i64, (usize, [f64; 5])> = Default::default();
    let mut i = t.partition_point(|&x| x < opts.skip_start_s);
    while i < t.len() {
        let block_end = t[i] + opts.averaging_s;
        let j = i + t[i..].partition_point(|&x| x < block_end - 1e-9);
        if j - i < min_samples {
            break; // an incomplete last block
        }
        let n = (j - i) as f64;
        let mut m = [0.0; 5];
        for (k, c) in cols.iter().enumerate() {
            m[k] = c[i..j].iter().sum::<f64>() / n;
        }
        if m.iter().all(|v| v.is_finite()) {
            let bin = (m[0] / opts.bin_width_m_s).round() as i64;
            let e = sums.entry(bin).or_insert((0, [0.0; 5]));
            e.0 += 1;
            for (acc, v) in e.1.iter_mut().zip(m) {
                *acc += v;
            }
        }
        i = j;
    }
    Ok(sums
        .into_iter()
        .map(|(bin, (n, s))| {
            let a = |k: usize| s[k] / n as f64;
            BinnedPoint {
                bin_m_s: bin as f64 * opts.bin_width_m_s,
                blocks: n,
                wind_m_s: a(0),
                rotor_speed_rad_s: a(1),
                pitch_rad: a(2),
                thrust_n: a(3),
                tower_top_m: a(4),
            }
        })
        .collect())
}

/// Our steady operating points at the wind speeds `winds_m_s` [m/s].
pub fn steady_curve(
    turbine: &Turbine,
    winds_m_s: &[f64],
) -> Result<Vec<OperatingPoint>, AeroError> {
    winds_m_s
        .iter()
        .map(|&v| operating_point(turbine, v))
        .collect()
}

/// One OpenFAST case run through our simulator and compared.
#[derive(Debug, Clone)]
pub struct CaseValidation {
    /// The OpenFAST record's file.
    pub openfast_path: PathBuf,
    /// Our record on the same wind.
    pub ours: Record,
    /// The comparison.
    pub comparison: Comparison,
    /// OpenFAST's binned operating points.
    pub openfast_bins: Vec<BinnedPoint>,
    /// Ours, binned the same way.
    pub ours_bins: Vec<BinnedPoint>,
}

/// Settings of [`validate_case`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidateOptions {
    /// Simulated time; `None`: as long as the OpenFAST record [s].
    pub duration_s: Option<f64>,
    /// Comparison settings.
    pub compare: CompareOptions,
    /// Binning settings.
    pub bins: BinOptions,
}

impl ValidateOptions {
    /// The whole record, 60 s skipped, defaults for `turbine`.
    pub fn for_turbine(turbine: &Turbine) -> ValidateOptions {
        ValidateOptions {
            duration_s: None,
            compare: CompareOptions::for_turbine(turbine),
            bins: BinOptions::default(),
        }
    }
}

/// The simulation settings that match an OpenFAST record: its time step, from t = 0,
/// steady start at the initial hub wind.
pub fn sim_options_for(
    openfast: &Record,
    wind: &FullField,
    opts: &ValidateOptions,
) -> Result<SimOptions, ValidateError> {
    wind.field.validate()?;
    let dt = openfast.dt()?;
    let end = openfast.time_s.last().copied().unwrap_or(0.0);
    let duration_s = opts.duration_s.unwrap_or(end).min(end);
    if duration_s.is_nan() || duration_s <= 0.0 {
        return Err(ValidateError::BadOption {
            name: "duration_s",
            value: duration_s,
            expected: "a positive duration within the OpenFAST record",
        });
    }
    Ok(SimOptions {
        duration_s,
        dt_s: dt,
        initial_wind_m_s: wind.hub_speed(0.0).max(1.0),
        progress: false,
    })
}

/// Compares our record `ours` of the case with `openfast`.
pub fn compare_case(
    ours: Record,
    openfast: &Record,
    opts: &ValidateOptions,
) -> Result<CaseValidation, ValidateError> {
    let comparison = compare(&ours, openfast, &opts.compare)?;
    Ok(CaseValidation {
        openfast_path: openfast.path.clone(),
        openfast_bins: binned_averages(openfast, &opts.bins)?,
        ours_bins: binned_averages(&ours, &opts.bins)?,
        ours,
        comparison,
    })
}

/// Simulates `turbine` in `wind` at the OpenFAST record's time step (from t = 0, steady
/// start at the initial hub wind) under the built-in controller and compares with
/// `openfast`.
pub fn validate_case(
    turbine: &Turbine,
    openfast: &Record,
    wind: &FullField,
    opts: &ValidateOptions,
) -> Result<CaseValidation, ValidateError> {
    let sim = sim_options_for(openfast, wind, opts)?;
    let ours = simulate(turbine, wind, &sim)?;
    compare_case(ours, openfast, opts)
}

/// As [`validate_case`], under `control` (e.g. the same controller library OpenFAST ran)
/// through `actuators`.
pub fn validate_case_with(
    turbine: &Turbine,
    openfast: &Record,
    wind: &FullField,
    opts: &ValidateOptions,
    control: &mut dyn TurbineControl,
    actuators: &Actuators,
) -> Result<CaseValidation, ValidateError> {
    let sim = sim_options_for(openfast, wind, opts)?;
    let ours = to_record(&simulate_with(turbine, wind, &sim, control, actuators)?);
    compare_case(ours, openfast, opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Channel;

    fn record(t: &[f64], f: impl Fn(f64) -> [f64; 6]) -> Record {
        let units = ["m/s", "rpm", "deg", "N", "kW", "m"];
        let channels = CHANNELS
            .iter()
            .enumerate()
            .map(|(k, s)| Channel {
                name: s.name.into(),
                unit: units[k].into(),
                values: t.iter().map(|&x| f(x)[k]).collect(),
            })
            .collect();
        Record::new(t.to_vec(), channels).unwrap()
    }

    fn signals(t: f64, f_tower: f64) -> [f64; 6] {
        let w = 10.0 + (0.05 * t).sin() + 0.3 * (0.37 * t).sin();
        [
            w,
            12.0 + 0.1 * w,
            (w - 9.0).max(0.0),
            1e5 * w,
            500.0 * w,
            0.2 + 0.02 * (2.0 * std::f64::consts::PI * f_tower * t).sin() + 0.01 * w,
        ]
    }

    #[test]
    fn identical_records_agree_and_a_shift_is_seen() {
        let t: Vec<f64> = (0..16000).map(|k| k as f64 * 0.0125).collect();
        let of = record(&t, |x| signals(x, 0.4));
        let opts = CompareOptions {
            skip_start_s: 20.0,
            tower_band_hz: (0.25, 0.6),
        };
        let c = compare(&of, &of, &opts).unwrap();
        for ch in &c.channels {
            assert!(ch.rmse < 1e-12 && ch.mean_error().abs() < 1e-12, "{:?}", ch);
            assert!((ch.correlation - 1.0).abs() < 1e-12);
        }
        assert!(
            (c.tower.openfast_hz - 0.4).abs() < 0.005,
            "{}",
            c.tower.openfast_hz
        );
        // Ours at a coarser step and a tower 10 % stiffer: interpolation keeps the
        // correlation of the slow channels, the peak moves to 0.44 Hz.
        let t2: Vec<f64> = (0..4000).map(|k| k as f64 * 0.05).collect();
        let ours = record(&t2, |x| signals(x, 0.44));
        let c = compare(&ours, &of, &opts).unwrap();
        assert!(c.channel("RtVAvgxh").unwrap().correlation > 0.999);
        assert!(
            (c.tower.ours_hz - 0.44).abs() < 0.005,
            "{}",
            c.tower.ours_hz
        );
        // Ours 0.8 s late: the lag is found.
        let late = record(&t, |x| signals(x - 0.8, 0.4));
        let c_late = compare(&late, &of, &opts).unwrap();
        let lag = c_late.channel("RtVAvgxh").unwrap().lag_s;
        assert!((lag - 0.8).abs() < 0.02, "lag {lag}");
        // RotSpeed in rpm becomes rad/s.
        let rs = c.channel("RotSpeed").unwrap();
        assert!((rs.openfast.mean * RPM_PER_RAD_S - 13.0).abs() < 0.2);
        // A record that ends before the skip is refused.
        let short = record(&t2[..300], |x| signals(x, 0.4));
        assert!(matches!(
            compare(&short, &of, &opts),
            Err(ValidateError::NoOverlap { .. })
        ));
    }

    #[test]
    fn bins_average_blocks() {
        // Wind steps between 8 and 12 m/s every 20 s: two bins, 10 s blocks each pure.
        let t: Vec<f64> = (0..8000).map(|k| k as f64 * 0.025).collect();
        let rec = record(&t, |x| {
            let w = if (x / 20.0) as i64 % 2 == 0 {
                8.0
            } else {
                12.0
            };
            [w, w, 1.0, 1e4 * w, 1.0, 0.01 * w]
        });
        let opts = BinOptions {
            skip_start_s: 0.0,
            ..BinOptions::default()
        };
        let b = binned_averages(&rec, &opts).unwrap();
        assert_eq!(b.len(), 2);
        assert_eq!((b[0].bin_m_s, b[1].bin_m_s), (8.0, 12.0));
        assert_eq!(b[0].blocks + b[1].blocks, 20);
        assert!((b[1].thrust_n - 1.2e5).abs() < 1e-6);
        assert!((b[1].rotor_speed_rad_s - 12.0 / RPM_PER_RAD_S).abs() < 1e-9);
        let mut bad = rec.clone();
        bad.channels[3].unit = "m".into();
        assert!(matches!(
            binned_averages(&bad, &opts),
            Err(ValidateError::BadUnit {
                channel: "RtAeroFxh",
                ..
            })
        ));
    }
}
