//! Training samples `(r, β, λ)` for a thrust inverter.
//!
//! **From a rotor table.** Ct(λ, β) is interpolated bilinearly, exactly as
//! [`TableInverter`] does, so a network trained here is judged against the same surface.
//! At each of `n_pitch` pitch angles the tip-speed-ratio interval kept is
//!
//! ```text
//! [λ_lo, λ_hi] = branch(β) ∩ [tsr_min, tsr_max] ∩ hull{ λ : Ct(λ, β) ≥ ct_min, (λ, β) near the operating curve }
//! ```
//!
//! where `branch(β)` is the [`TableInverter::branch_at`] interval on which `Ct/λ²` falls
//! monotonically with λ (it starts at the row's maximum of `Ct/λ²`, so the non-monotonic
//! low-λ part of a real rotor is left out). "Near the operating curve" means within the
//! ellipse `(Δλ/m_λ)² + (Δβ/m_β)² ≤ 1` of the polyline through the operating points.
//! The interval is sampled uniformly with the spacing of `n_tsr` points over the branch,
//! `r = Ct/λ²` is computed, and the run is cut where `r` would stop decreasing (it cannot
//! at grid nodes; it could inside a cell where Ct < 0). The [`Domain`] records
//! `[r(λ_hi), r(λ_lo)]` at each kept pitch.
//!
//! **From simulation records** `(T, ω, β, v)` with air density ρ and rotor radius R:
//!
//! ```text
//! r = T / (½ ρ π R⁴ ω²),   λ = ω R / v
//! ```
//!
//! rows with ω below a minimum, `v ≤ v_min`, a non-finite value, λ outside a range or
//! `(r, β)` outside an optional domain are dropped and counted.
//!
//! **Combined.** [`Dataset::combine`] joins datasets giving each a share of the total
//! weight; training minimises the weighted mean square error.

use std::f64::consts::PI;

use super::TrainError;
use crate::aero::RotorTable;
use crate::inverter::{Domain, TableInverter};

/// One training sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Normalised thrust `T / (½ρπR⁴ω²) = Ct/λ²` [1].
    pub ratio: f64,
    /// Blade pitch [rad].
    pub pitch_rad: f64,
    /// Tip-speed ratio λ, the target [1].
    pub tsr: f64,
    /// Weight in the training loss (> 0) [1].
    pub weight: f64,
    /// Blade-tip speed ωR of the sample when known (records) [m/s].
    pub tip_speed_m_s: Option<f64>,
}

/// A set of samples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Dataset {
    /// The samples.
    pub samples: Vec<Sample>,
}

impl Dataset {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there is no sample.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Check every value is finite and every weight positive; `Err` names the field and row.
    pub fn validate(&self) -> Result<(), TrainError> {
        if self.samples.is_empty() {
            return Err(TrainError::EmptyDataset("the dataset has no sample".into()));
        }
        for (row, s) in self.samples.iter().enumerate() {
            for (field, value) in [
                ("ratio", s.ratio),
                ("pitch_rad", s.pitch_rad),
                ("tsr", s.tsr),
                ("weight", s.weight),
                ("tip_speed_m_s", s.tip_speed_m_s.unwrap_or(0.0)),
            ] {
                if !value.is_finite() {
                    return Err(TrainError::NonFinite { field, row, value });
                }
            }
            if s.weight <= 0.0 {
                return Err(TrainError::BadOption {
                    name: "sample weight",
                    value: format!("{} (row {row})", s.weight),
                    reason: "weights must be > 0",
                });
            }
        }
        Ok(())
    }

    /// Join datasets; part `k` gets the share `shares[k] / Σ shares` of the total weight
    /// (spread over its samples in proportion to their own weights). The result's mean
    /// weight is 1.
    pub fn combine(parts: &[(&Dataset, f64)]) -> Result<Dataset, TrainError> {
        let total_share: f64 = parts.iter().map(|p| p.1).sum();
        let n_total: usize = parts.iter().map(|p| p.0.len()).sum();
        for &(d, share) in parts {
            if !(share.is_finite() && share > 0.0) {
                return Err(TrainError::BadOption {
                    name: "combine share",
                    value: share.to_string(),
                    reason: "each share must be finite and > 0",
                });
            }
            d.validate()?;
        }
        if n_total == 0 {
            return Err(TrainError::EmptyDataset("combine: no part given".into()));
        }
        let mut samples = Vec::with_capacity(n_total);
        for &(d, share) in parts {
            let w_sum: f64 = d.samples.iter().map(|s| s.weight).sum();
            let scale = share / total_share * n_total as f64 / w_sum;
            samples.extend(d.samples.iter().map(|s| Sample {
                weight: s.weight * scale,
                ..*s
            }));
        }
        Ok(Dataset { samples })
    }

    /// The samples whose `(ratio, pitch)` lies inside `domain`.
    pub fn restricted_to(&self, domain: &Domain) -> Dataset {
        Dataset {
            samples: self
                .samples
                .iter()
                .filter(|s| domain.clamp(s.ratio, s.pitch_rad).inside)
                .copied()
                .collect(),
        }
    }
}

/// A band around a turbine's steady operating curve.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingRegion {
    /// Operating points `(λ [1], β [rad])` in order along the curve.
    pub points: Vec<(f64, f64)>,
    /// Half-width of the band in tip-speed ratio [1].
    pub tsr_margin: f64,
    /// Half-width of the band in pitch [rad].
    pub pitch_margin_rad: f64,
}

impl OperatingRegion {
    /// True when `(λ, β)` lies within the margins of the polyline through the points.
    pub fn contains(&self, tsr: f64, pitch_rad: f64) -> bool {
        let (ml, mp) = (self.tsr_margin, self.pitch_margin_rad);
        let q = (tsr / ml, pitch_rad / mp);
        let scaled = |p: (f64, f64)| (p.0 / ml, p.1 / mp);
        let dist2 = |a: (f64, f64), b: (f64, f64)| {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((q.0 - a.0) * dx + (q.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (ex, ey) = (a.0 + t * dx - q.0, a.1 + t * dy - q.1);
            ex * ex + ey * ey
        };
        match self.points.len() {
            0 => false,
            1 => dist2(scaled(self.points[0]), scaled(self.points[0])) <= 1.0,
            _ => self
                .points
                .windows(2)
                .any(|w| dist2(scaled(w[0]), scaled(w[1])) <= 1.0),
        }
    }

    fn validate(&self) -> Result<(), TrainError> {
        if self.points.is_empty() {
            return Err(TrainError::BadOption {
                name: "operating.points",
                value: "[]".into(),
                reason: "need at least one operating point",
            });
        }
        for (row, &(l, p)) in self.points.iter().enumerate() {
            for (field, value) in [("operating.points.tsr", l), ("operating.points.pitch", p)] {
                if !value.is_finite() {
                    return Err(TrainError::NonFinite { field, row, value });
                }
            }
        }
        for (name, v) in [
            ("operating.tsr_margin", self.tsr_margin),
            ("operating.pitch_margin_rad", self.pitch_margin_rad),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(TrainError::BadOption {
                    name,
                    value: v.to_string(),
                    reason: "margins must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// How to sample a rotor table.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetOptions {
    /// Smallest tip-speed ratio kept [1].
    pub tsr_min: f64,
    /// Largest tip-speed ratio kept [1].
    pub tsr_max: f64,
    /// Smallest pitch sampled; `None`: the table's first pitch [rad].
    pub pitch_min_rad: Option<f64>,
    /// Largest pitch sampled; `None`: the table's last pitch [rad].
    pub pitch_max_rad: Option<f64>,
    /// Number of pitch angles sampled (uniformly, ends included), ≥ 2.
    pub n_pitch: usize,
    /// Number of λ points over each pitch's whole branch (sets the λ spacing), ≥ 2.
    pub n_tsr: usize,
    /// Keep only points with `Ct ≥ ct_min` when set [1]. Useful without an operating band
    /// to drop the negative-thrust corner (high pitch, high λ); with a band, note that a
    /// real rotor may operate at slightly negative table Ct in high winds (ROSCO's NREL
    /// 5 MW table does above about 22 m/s).
    pub ct_min: Option<f64>,
    /// Keep only a band around the operating curve when set.
    pub operating: Option<OperatingRegion>,
}

impl Default for DatasetOptions {
    /// λ in [2, 14], the table's pitch range, 121 × 200 points, no Ct filter, no operating band.
    fn default() -> Self {
        DatasetOptions {
            tsr_min: 2.0,
            tsr_max: 14.0,
            pitch_min_rad: None,
            pitch_max_rad: None,
            n_pitch: 121,
            n_tsr: 200,
            ct_min: None,
            operating: None,
        }
    }
}

fn bad(name: &'static str, value: impl ToString, reason: &'static str) -> TrainError {
    TrainError::BadOption {
        name,
        value: value.to_string(),
        reason,
    }
}

/// Sample a rotor table on its monotonic branch and operating range (see the module doc).
/// Returns the samples (weight 1) and the [`Domain`] they cover.
pub fn dataset_from_table(
    table: &RotorTable,
    opts: &DatasetOptions,
) -> Result<(Dataset, Domain), TrainError> {
    let inv = TableInverter::from_rotor_table(table)?;
    let (tab_lo, tab_hi) = (
        table.pitch_rad[0],
        table.pitch_rad[table.pitch_rad.len() - 1],
    );
    let p_lo = opts.pitch_min_rad.unwrap_or(tab_lo);
    let p_hi = opts.pitch_max_rad.unwrap_or(tab_hi);
    if !(p_lo.is_finite() && p_hi.is_finite() && p_lo <= p_hi) {
        return Err(bad(
            "pitch_min_rad..pitch_max_rad",
            format!("{p_lo}..{p_hi}"),
            "need finite min <= max",
        ));
    }
    if p_lo < tab_lo || p_hi > tab_hi {
        return Err(bad(
            "pitch_min_rad..pitch_max_rad",
            format!("{p_lo}..{p_hi}"),
            "must lie inside the table's pitch grid",
        ));
    }
    if !(opts.tsr_min.is_finite() && opts.tsr_max.is_finite() && opts.tsr_min < opts.tsr_max) {
        return Err(bad(
            "tsr_min..tsr_max",
            format!("{}..{}", opts.tsr_min, opts.tsr_max),
            "need finite min < max",
        ));
    }
    if opts.n_pitch < 2 && !(p_lo == p_hi && opts.n_pitch == 1) {
        return Err(bad(
            "n_pitch",
            opts.n_pitch,
            "need at least 2 pitch samples (1 if pitch_min_rad == pitch_max_rad)",
        ));
    }
    if opts.n_tsr < 2 {
        return Err(bad("n_tsr", opts.n_tsr, "need at least 2 points per pitch"));
    }
    if let Some(c) = opts.ct_min {
        if !c.is_finite() {
            return Err(bad("ct_min", c, "must be finite"));
        }
    }
    if let Some(op) = &opts.operating {
        op.validate()?;
    }

    let n_pitch = if p_lo == p_hi { 1 } else { opts.n_pitch };
    let mut samples = Vec::new();
    let mut domain = Domain {
        pitch_rad: Vec::new(),
        ratio_min: Vec::new(),
        ratio_max: Vec::new(),
    };
    for k in 0..n_pitch {
        let beta = if n_pitch == 1 {
            p_lo
        } else {
            p_lo + (p_hi - p_lo) * k as f64 / (n_pitch - 1) as f64
        };
        let (b_lo, b_hi) = inv.branch_at(beta);
        let step = (b_hi - b_lo) / (opts.n_tsr - 1) as f64;
        let lo = b_lo.max(opts.tsr_min);
        let hi = b_hi.min(opts.tsr_max);
        if hi <= lo || step <= 0.0 || step.is_nan() {
            continue;
        }
        let n = ((hi - lo) / step).floor() as usize + 1;
        let lam: Vec<f64> = (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1).max(1) as f64)
            .collect();
        let keep = |l: f64| {
            opts.ct_min.is_none_or(|c| inv.ct(l, beta) >= c)
                && opts
                    .operating
                    .as_ref()
                    .is_none_or(|op| op.contains(l, beta))
        };
        let (Some(first), Some(last)) = (
            lam.iter().position(|&l| keep(l)),
            lam.iter().rposition(|&l| keep(l)),
        ) else {
            continue;
        };
        let mut run: Vec<(f64, f64)> = Vec::with_capacity(last - first + 1);
        for &l in &lam[first..=last] {
            let r = inv.ct(l, beta) / (l * l);
            if run.last().is_some_and(|&(_, r_prev)| r >= r_prev) {
                break;
            }
            run.push((l, r));
        }
        if run.len() < 2 {
            continue;
        }
        domain.pitch_rad.push(beta);
        domain.ratio_max.push(run[0].1);
        domain.ratio_min.push(run[run.len() - 1].1);
        samples.extend(run.iter().map(|&(l, r)| Sample {
            ratio: r,
            pitch_rad: beta,
            tsr: l,
            weight: 1.0,
            tip_speed_m_s: None,
        }));
    }
    if samples.is_empty() {
        return Err(TrainError::EmptyDataset(format!(
            "no point of the table's monotonic branch lies in λ {}..{}, pitch {p_lo}..{p_hi} rad \
             with the Ct and operating-region filters",
            opts.tsr_min, opts.tsr_max
        )));
    }
    domain.validate()?;
    Ok((Dataset { samples }, domain))
}

/// Simulation records, one entry per time step in each channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Records {
    /// Rotor thrust [N].
    pub thrust_n: Vec<f64>,
    /// Rotor speed ω [rad/s].
    pub rotor_speed_rad_s: Vec<f64>,
    /// Blade pitch β [rad].
    pub pitch_rad: Vec<f64>,
    /// Rotor-effective (rotor-averaged) wind speed, the truth [m/s].
    pub wind_m_s: Vec<f64>,
    /// Air density ρ [kg/m^3].
    pub air_density_kg_m3: f64,
    /// Rotor radius R [m].
    pub rotor_radius_m: f64,
}

impl Records {
    /// Number of rows (length of the thrust channel).
    pub fn len(&self) -> usize {
        self.thrust_n.len()
    }

    /// True when there is no row.
    pub fn is_empty(&self) -> bool {
        self.thrust_n.is_empty()
    }

    /// Check the channel lengths agree and ρ, R are finite and positive.
    pub fn validate(&self) -> Result<(), TrainError> {
        let n = self.thrust_n.len();
        for (channel, len) in [
            ("rotor_speed_rad_s", self.rotor_speed_rad_s.len()),
            ("pitch_rad", self.pitch_rad.len()),
            ("wind_m_s", self.wind_m_s.len()),
        ] {
            if len != n {
                return Err(TrainError::LengthMismatch {
                    channel,
                    len,
                    expected: n,
                });
            }
        }
        for (name, v) in [
            ("air_density_kg_m3", self.air_density_kg_m3),
            ("rotor_radius_m", self.rotor_radius_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, v, "must be finite and > 0"));
            }
        }
        Ok(())
    }

    /// Normalised thrust `T / (½ρπR⁴ω²)` of row `i` [1].
    pub fn ratio(&self, i: usize) -> f64 {
        let (rho, r) = (self.air_density_kg_m3, self.rotor_radius_m);
        let w = self.rotor_speed_rad_s[i];
        self.thrust_n[i] / (0.5 * rho * PI * r.powi(4) * w * w)
    }
}

/// Which record rows to keep.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordFilter {
    /// Rows with ω below this are dropped [rad/s].
    pub min_rotor_speed_rad_s: f64,
    /// Rows with wind `v ≤ min_wind_m_s` are dropped [m/s].
    pub min_wind_m_s: f64,
    /// Rows with λ outside `[tsr_min, tsr_max]` are dropped [1].
    pub tsr_min: f64,
    /// See `tsr_min` [1].
    pub tsr_max: f64,
    /// When set, rows whose `(r, β)` is outside this domain are dropped.
    pub domain: Option<Domain>,
}

impl Default for RecordFilter {
    /// ω ≥ 0.1 rad/s, v > 0, any λ, no domain.
    fn default() -> Self {
        RecordFilter {
            min_rotor_speed_rad_s: 0.1,
            min_wind_m_s: 0.0,
            tsr_min: 0.0,
            tsr_max: f64::INFINITY,
            domain: None,
        }
    }
}

/// How many record rows were kept and why the others were dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordStats {
    /// Rows kept.
    pub kept: usize,
    /// Rows with a non-finite value.
    pub non_finite: usize,
    /// Rows with ω below the minimum.
    pub slow_rotor: usize,
    /// Rows with wind at or below the minimum.
    pub low_wind: usize,
    /// Rows with λ outside the range.
    pub tsr_out_of_range: usize,
    /// Rows outside the domain.
    pub outside_domain: usize,
}

/// Why a record row is not usable, or its `(r, β, λ, ωR)`.
pub(crate) enum RowCheck {
    NonFinite,
    SlowRotor,
    LowWind,
    Usable {
        ratio: f64,
        tsr: f64,
        tip_speed: f64,
    },
}

pub(crate) fn check_row(rec: &Records, i: usize, min_omega: f64, min_wind: f64) -> RowCheck {
    let (t, w, p, v) = (
        rec.thrust_n[i],
        rec.rotor_speed_rad_s[i],
        rec.pitch_rad[i],
        rec.wind_m_s[i],
    );
    if !(t.is_finite() && w.is_finite() && p.is_finite() && v.is_finite()) {
        return RowCheck::NonFinite;
    }
    if w < min_omega || w <= 0.0 {
        return RowCheck::SlowRotor;
    }
    if v <= min_wind || v <= 0.0 {
        return RowCheck::LowWind;
    }
    let tip_speed = w * rec.rotor_radius_m;
    RowCheck::Usable {
        ratio: rec.ratio(i),
        tsr: tip_speed / v,
        tip_speed,
    }
}

/// Samples `(r = T/(½ρπR⁴ω²), β, λ = ωR/v)` from simulation records, dropping invalid rows
/// (see [`RecordFilter`]); each sample has weight 1 and knows its tip speed ωR.
pub fn dataset_from_records(
    rec: &Records,
    filter: &RecordFilter,
) -> Result<(Dataset, RecordStats), TrainError> {
    rec.validate()?;
    if !filter.min_rotor_speed_rad_s.is_finite() {
        return Err(bad(
            "min_rotor_speed_rad_s",
            filter.min_rotor_speed_rad_s,
            "must be finite",
        ));
    }
    if filter.min_wind_m_s.is_nan()
        || filter.tsr_min.is_nan()
        || filter.tsr_max.is_nan()
        || filter.tsr_min > filter.tsr_max
    {
        return Err(bad(
            "min_wind_m_s / tsr_min..tsr_max",
            format!(
                "{} / {}..{}",
                filter.min_wind_m_s, filter.tsr_min, filter.tsr_max
            ),
            "need a number and min <= max",
        ));
    }
    let mut stats = RecordStats::default();
    let mut samples = Vec::new();
    for i in 0..rec.len() {
        match check_row(rec, i, filter.min_rotor_speed_rad_s, filter.min_wind_m_s) {
            RowCheck::NonFinite => stats.non_finite += 1,
            RowCheck::SlowRotor => stats.slow_rotor += 1,
            RowCheck::LowWind => stats.low_wind += 1,
            RowCheck::Usable {
                ratio,
                tsr,
                tip_speed,
            } => {
                if !(tsr >= filter.tsr_min && tsr <= filter.tsr_max) {
                    stats.tsr_out_of_range += 1;
                    continue;
                }
                let pitch = rec.pitch_rad[i];
                if let Some(d) = &filter.domain {
                    if !d.clamp(ratio, pitch).inside {
                        stats.outside_domain += 1;
                        continue;
                    }
                }
                samples.push(Sample {
                    ratio,
                    pitch_rad: pitch,
                    tsr,
                    weight: 1.0,
                    tip_speed_m_s: Some(tip_speed),
                });
            }
        }
    }
    stats.kept = samples.len();
    if samples.is_empty() {
        return Err(TrainError::EmptyDataset(format!(
            "every one of {} record rows was dropped: {stats:?}",
            rec.len()
        )));
    }
    Ok((Dataset { samples }, stats))
}

/// The domain covered by a dataset: samples binned in pitch with bins of width
/// `pitch_step_rad`, each bin giving `[min r, max r]` at its samples' mean pitch. Bins
/// with fewer than 2 samples are skipped. Useful for record-only datasets.
pub fn domain_of_samples(ds: &Dataset, pitch_step_rad: f64) -> Result<Domain, TrainError> {
    ds.validate()?;
    if !(pitch_step_rad.is_finite() && pitch_step_rad > 0.0) {
        return Err(bad(
            "pitch_step_rad",
            pitch_step_rad,
            "must be finite and > 0",
        ));
    }
    let p0 = ds
        .samples
        .iter()
        .map(|s| s.pitch_rad)
        .fold(f64::INFINITY, f64::min);
    let mut bins: std::collections::BTreeMap<i64, (f64, usize, f64, f64)> = Default::default();
    for s in &ds.samples {
        let k = ((s.pitch_rad - p0) / pitch_step_rad).floor() as i64;
        let e = bins
            .entry(k)
            .or_insert((0.0, 0, f64::INFINITY, f64::NEG_INFINITY));
        e.0 += s.pitch_rad;
        e.1 += 1;
        e.2 = e.2.min(s.ratio);
        e.3 = e.3.max(s.ratio);
    }
    let mut d = Domain {
        pitch_rad: Vec::new(),
        ratio_min: Vec::new(),
        ratio_max: Vec::new(),
    };
    for (_, (sum_p, n, lo, hi)) in bins {
        if n < 2 {
            continue;
        }
        let p = sum_p / n as f64;
        if d.pitch_rad.last().is_some_and(|&q| p <= q) {
            continue;
        }
        d.pitch_rad.push(p);
        d.ratio_min.push(lo);
        d.ratio_max.push(hi);
    }
    if d.pitch_rad.is_empty() {
        return Err(TrainError::EmptyDataset(
            "no pitch bin holds 2 or more samples".into(),
        ));
    }
    Ok(d)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Synthetic table whose `Ct/λ²` rises up to λ ≈ 2.38 then falls:
    /// `Ct = 0.9 s³/(1 + s³) e^{-β/0.3}`, `s = λ/3`, so `Ct/λ² ∝ s/(1 + s³)`, maximal at
    /// `s³ = 1/2`.
    pub(crate) fn humped_table() -> RotorTable {
        let tsr: Vec<f64> = (0..=65).map(|i| 1.0 + 0.2 * i as f64).collect();
        let pitch_rad: Vec<f64> = (0..=10).map(|i| 0.04 * i as f64).collect();
        let mut ct = Vec::new();
        for &b in &pitch_rad {
            for &l in &tsr {
                let s3 = (l / 3.0_f64).powi(3);
                ct.push(0.9 * s3 / (1.0 + s3) * (-b / 0.3).exp());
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

    #[test]
    fn branch_excludes_the_rising_low_tsr_part() {
        let table = humped_table();
        let opts = DatasetOptions {
            tsr_min: 0.5,
            n_pitch: 11,
            ..Default::default()
        };
        let (ds, dom) = dataset_from_table(&table, &opts).unwrap();
        // Peak of s/(1+s³) at λ = 3 / 2^{1/3} = 2.381; the grid node nearest is 2.4.
        let lam_peak = 3.0 / 2f64.cbrt();
        let lmin = ds
            .samples
            .iter()
            .map(|s| s.tsr)
            .fold(f64::INFINITY, f64::min);
        assert!(lmin >= lam_peak - 0.2 && lmin <= lam_peak + 0.2, "{lmin}");
        // The table itself has the rising part: Ct/λ² at 1.0 < at 2.4.
        let inv = TableInverter::from_rotor_table(&table).unwrap();
        assert!(inv.ct(1.0, 0.0) < inv.ct(2.4, 0.0) / 2.4_f64.powi(2));
        // Along each pitch, r strictly decreases with λ.
        for w in ds.samples.windows(2) {
            if w[0].pitch_rad == w[1].pitch_rad {
                assert!(w[1].tsr > w[0].tsr && w[1].ratio < w[0].ratio);
            }
        }
        // Domain bounds are the samples' extremes at each pitch.
        assert_eq!(dom.pitch_rad.len(), 11);
        for (k, &b) in dom.pitch_rad.iter().enumerate() {
            let rs: Vec<f64> = ds
                .samples
                .iter()
                .filter(|s| s.pitch_rad == b)
                .map(|s| s.ratio)
                .collect();
            let mx = rs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mn = rs.iter().copied().fold(f64::INFINITY, f64::min);
            assert_eq!((dom.ratio_min[k], dom.ratio_max[k]), (mn, mx));
        }
        // A ratio above the branch maximum (only reachable on the rising part) is flagged.
        let c = dom.clamp(dom.ratio_max[0] * 1.01, 0.0);
        assert!(!c.inside);
        assert!(
            dom.clamp(
                0.5 * (dom.ratio_min[5] + dom.ratio_max[5]),
                dom.pitch_rad[5]
            )
            .inside
        );
        assert!(
            !dom.clamp(dom.ratio_min[5], 0.5).inside,
            "pitch beyond range"
        );
    }

    #[test]
    fn ranges_ct_and_operating_band_restrict() {
        let table = humped_table();
        let op = OperatingRegion {
            points: vec![(8.0, 0.0), (5.0, 0.2)],
            tsr_margin: 1.0,
            pitch_margin_rad: 0.05,
        };
        let opts = DatasetOptions {
            tsr_min: 3.0,
            tsr_max: 12.0,
            pitch_min_rad: Some(0.0),
            pitch_max_rad: Some(0.3),
            n_pitch: 31,
            operating: Some(op.clone()),
            ..Default::default()
        };
        let (ds, dom) = dataset_from_table(&table, &opts).unwrap();
        for s in &ds.samples {
            assert!(s.tsr >= 3.0 && s.tsr <= 12.0);
            assert!(s.pitch_rad >= 0.0 && s.pitch_rad <= 0.3);
            assert!(op.contains(s.tsr, s.pitch_rad), "{s:?}");
        }
        // The band ends at β = 0.25: no pitch beyond it.
        assert!(*dom.pitch_rad.last().unwrap() <= 0.25 + 1e-12);
        // At β = 0 the band reaches λ = 9 (the end cap around (8, 0)) and, below 8, the
        // edge of the slanted band: in margin units the segment runs along (-3, 4)/5, so
        // the distance of (8 - Δ, 0) from it is 0.8 Δ = 1 at Δ = 1.25.
        let at0: Vec<f64> = ds
            .samples
            .iter()
            .filter(|s| s.pitch_rad == 0.0)
            .map(|s| s.tsr)
            .collect();
        let (mn, mx) = at0
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &l| {
                (a.0.min(l), a.1.max(l))
            });
        let spacing = (14.0 - 2.4) / 199.0 + 1e-9; // branch 2.4..14 over n_tsr = 200
        assert!(mn >= 6.75 && mn <= 6.75 + spacing, "{mn}");
        assert!(mx <= 9.0 && mx >= 9.0 - spacing, "{mx}");
    }

    #[test]
    fn ct_filter_keeps_only_high_thrust() {
        let table = humped_table();
        let inv = TableInverter::from_rotor_table(&table).unwrap();
        let opts = DatasetOptions {
            n_pitch: 11,
            ct_min: Some(0.3),
            ..Default::default()
        };
        let (ds, dom) = dataset_from_table(&table, &opts).unwrap();
        assert!(ds.samples.iter().all(|s| inv.ct(s.tsr, s.pitch_rad) >= 0.3));
        // Ct ≤ 0.9 e^{-β/0.3} < 0.3 for β > 0.3 ln 3 = 0.33: those pitches are dropped.
        let last = *dom.pitch_rad.last().unwrap();
        assert!(last < 0.33 && last > 0.28, "{last}");
        let too_high = DatasetOptions {
            ct_min: Some(1.0),
            ..opts
        };
        assert!(matches!(
            dataset_from_table(&table, &too_high),
            Err(TrainError::EmptyDataset(_))
        ));
    }

    #[test]
    fn records_give_ratio_and_tsr_and_drop_bad_rows() {
        let rec = Records {
            thrust_n: vec![4.0e5, 4.0e5, 1.0, f64::NAN, 3.0e5],
            rotor_speed_rad_s: vec![1.0, 0.01, 1.0, 1.0, 1.2],
            pitch_rad: vec![0.0, 0.0, 0.0, 0.0, 0.1],
            wind_m_s: vec![9.0, 9.0, 0.0, 9.0, 12.0],
            air_density_kg_m3: 1.225,
            rotor_radius_m: 63.0,
        };
        let (ds, st) = dataset_from_records(&rec, &RecordFilter::default()).unwrap();
        assert_eq!(
            st,
            RecordStats {
                kept: 2,
                non_finite: 1,
                slow_rotor: 1,
                low_wind: 1,
                ..Default::default()
            }
        );
        let s = ds.samples[0];
        let q = 0.5 * 1.225 * PI * 63.0_f64.powi(4);
        assert!((s.ratio - 4.0e5 / q).abs() < 1e-15);
        assert!((s.tsr - 63.0 / 9.0).abs() < 1e-12);
        assert_eq!(s.tip_speed_m_s, Some(63.0));
        assert!((ds.samples[1].tsr - 1.2 * 63.0 / 12.0).abs() < 1e-12);

        let mut short = rec.clone();
        short.wind_m_s.pop();
        assert!(matches!(
            dataset_from_records(&short, &RecordFilter::default()),
            Err(TrainError::LengthMismatch {
                channel: "wind_m_s",
                len: 4,
                expected: 5
            })
        ));
    }

    #[test]
    fn combine_shares_the_weight() {
        let mk = |n: usize, l: f64| Dataset {
            samples: vec![
                Sample {
                    ratio: 0.01,
                    pitch_rad: 0.0,
                    tsr: l,
                    weight: 1.0,
                    tip_speed_m_s: None
                };
                n
            ],
        };
        let (a, b) = (mk(300, 7.0), mk(100, 8.0));
        let c = Dataset::combine(&[(&a, 1.0), (&b, 3.0)]).unwrap();
        assert_eq!(c.len(), 400);
        let wa: f64 = c
            .samples
            .iter()
            .filter(|s| s.tsr == 7.0)
            .map(|s| s.weight)
            .sum();
        let wb: f64 = c
            .samples
            .iter()
            .filter(|s| s.tsr == 8.0)
            .map(|s| s.weight)
            .sum();
        assert!(
            (wa - 100.0).abs() < 1e-9 && (wb - 300.0).abs() < 1e-9,
            "{wa} {wb}"
        );
        assert!(Dataset::combine(&[(&a, 0.0)]).is_err());
    }
}
