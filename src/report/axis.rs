//! Axis ranges, tick positions and tick labels.
//!
//! Values are plotted in *plot coordinates*: the value itself on a linear axis,
//! `log10(value)` on a log axis. Ticks on a linear axis are at multiples of a step
//! `s = m · 10^k`, `m ∈ {1, 2, 2.5, 5}`, chosen as the smallest step giving at most the
//! requested number of ticks; all labels then carry the same number of decimals. A log
//! axis spanning two or more decades has major ticks at decades (`10ⁿ`, every `d`-th
//! decade if there are many) and unlabelled minor grid lines at `2…9 · 10ⁿ` (when the decades are long enough); a narrower log
//! axis is ticked at `{1, 2, 5} · 10ⁿ` (or `1…9 · 10ⁿ`), labelled with plain numbers, with
//! minor lines at the other `1…9 · 10ⁿ`. Large or small linear values are labelled
//! `m×10ᴱ` with one exponent for the whole axis.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// One axis: its range and ticks, in plot coordinates.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    /// Lower end of the drawn range (plot coordinates).
    pub lo: f64,
    /// Upper end of the drawn range (plot coordinates).
    pub hi: f64,
    /// Labelled ticks (plot coordinates).
    pub major: Vec<f64>,
    /// Unlabelled grid lines (plot coordinates).
    pub minor: Vec<f64>,
    /// How labels are written.
    style: LabelStyle,
}

#[derive(Debug, Clone, Copy)]
enum LabelStyle {
    /// Fixed decimals.
    Fixed(usize),
    /// `m×10ᴱ` with a common exponent `E` and the given mantissa decimals.
    Scientific(i32, usize),
    /// `10ⁿ` with superscript exponent.
    Decade,
    /// Plain number with up to 3 significant digits (log axis below two decades).
    Plain,
}

/// Maps a data value to plot coordinates; `None` if it cannot be drawn on this axis
/// (not finite, or not positive on a log axis).
pub(crate) fn to_plot(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        None
    } else if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

impl Axis {
    /// An axis covering the plot-coordinate interval `[min, max]` widened by `pad` of its
    /// span on each side, with at most about `max_ticks` labelled ticks.
    pub fn new(min: f64, max: f64, log: bool, pad: f64, max_ticks: usize) -> Axis {
        let (mut lo, mut hi) = if min <= max { (min, max) } else { (max, min) };
        let span = hi - lo;
        if span <= f64::EPSILON * lo.abs().max(hi.abs()).max(1.0) {
            let half = if log { 0.5 } else { (lo.abs() * 0.1).max(1.0) };
            lo -= half;
            hi += half;
        } else if (span * (1.0 + 2.0 * pad)).is_finite() {
            lo -= pad * span;
            hi += pad * span;
        }
        let max_ticks = max_ticks.max(2);
        if log {
            Self::log_axis(lo, hi, max_ticks)
        } else {
            Self::linear_axis(lo, hi, max_ticks)
        }
    }

    fn linear_axis(lo: f64, hi: f64, max_ticks: usize) -> Axis {
        let (step, mantissa) = nice_step((hi - lo) / max_ticks as f64, |s| {
            count_multiples(lo, hi, s) <= max_ticks
        });
        let major = multiples(lo, hi, step);
        let magnitude = lo.abs().max(hi.abs());
        let style = if !(1e-3..1e5).contains(&magnitude) {
            let exp = magnitude.log10().floor();
            LabelStyle::Scientific(exp as i32, decimals_for(step / 10f64.powf(exp), mantissa))
        } else {
            LabelStyle::Fixed(decimals_for(step, mantissa))
        };
        Axis {
            lo,
            hi,
            major,
            minor: Vec::new(),
            style,
        }
    }

    fn log_axis(lo: f64, hi: f64, max_ticks: usize) -> Axis {
        let first = lo.ceil() as i32;
        let last = hi.floor() as i32;
        let decades = last - first + 1;
        if decades >= 2 {
            let stride = ((decades as usize).div_ceil(max_ticks)).max(1) as i32;
            let major: Vec<f64> = (first..=last)
                .filter(|e| e.rem_euclid(stride) == 0)
                .map(f64::from)
                .collect();
            let mut minor = Vec::new();
            // Minor lines only where a decade is at least ~80 px long.
            if stride == 1 && hi - lo <= 0.7 * max_ticks as f64 {
                for e in (lo.floor() as i32)..=last {
                    for m in 2..=9 {
                        let p = f64::from(e) + f64::from(m).log10();
                        if p > lo && p < hi {
                            minor.push(p);
                        }
                    }
                }
            } else {
                minor = (first..=last)
                    .map(f64::from)
                    .filter(|p| !major.contains(p))
                    .collect();
            }
            return Axis {
                lo,
                hi,
                major,
                minor,
                style: LabelStyle::Decade,
            };
        }
        // Less than two decades: 1-2-5 or 1..9 ticks, labelled plainly.
        let candidates = |ms: &[u32]| -> Vec<f64> {
            let mut v = Vec::new();
            for e in (lo.floor() as i32)..=(hi.ceil() as i32) {
                for &m in ms {
                    let p = f64::from(e) + f64::from(m).log10();
                    if p >= lo - 1e-12 && p <= hi + 1e-12 {
                        v.push(p);
                    }
                }
            }
            v
        };
        let mut major = candidates(&[1, 2, 5]);
        if major.len() < 3 {
            major = candidates(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
        }
        while major.len() > max_ticks {
            major = major.into_iter().step_by(2).collect();
        }
        let minor = candidates(&[1, 2, 3, 4, 5, 6, 7, 8, 9])
            .into_iter()
            .filter(|p| major.iter().all(|m| (m - p).abs() > 1e-9))
            .collect();
        Axis {
            lo,
            hi,
            major,
            minor,
            style: LabelStyle::Plain,
        }
    }

    /// The label written at plot coordinate `p`.
    pub fn label(&self, p: f64) -> String {
        match self.style {
            LabelStyle::Fixed(d) => {
                let v = if p.abs() < 1e-12 * (self.hi - self.lo).abs() {
                    0.0
                } else {
                    p
                };
                let s = format!("{v:.d$}");
                // Avoid "-0.0".
                if s.trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    s.trim_start_matches('-').to_string()
                } else {
                    s.replace('-', "\u{2212}")
                }
            }
            LabelStyle::Scientific(e, d) => {
                let m = p / 10f64.powi(e);
                if m.abs() < 1e-9 {
                    "0".to_string()
                } else {
                    format!("{m:.d$}×10{}", superscript(e)).replace('-', "\u{2212}")
                }
            }
            LabelStyle::Decade => format!("10{}", superscript(p.round() as i32)),
            LabelStyle::Plain => plain(10f64.powf(p)),
        }
    }

    /// All major tick labels.
    pub fn labels(&self) -> Vec<String> {
        self.major.iter().map(|&p| self.label(p)).collect()
    }
}

/// Lets plotters draw the axis: linear in plot coordinates, bold grid lines and labels at
/// `major`, light grid lines at `minor`.
impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        RangedCoordf64::from(self.lo..self.hi).map(v, limit)
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// Smallest `m · 10^k ≥ raw` (`m ∈ {1, 2, 2.5, 5}`) accepted by `ok`; returns (step, m).
fn nice_step(raw: f64, ok: impl Fn(f64) -> bool) -> (f64, f64) {
    let raw = if raw.is_finite() && raw > 0.0 {
        raw
    } else {
        1.0
    };
    let mut k = raw.log10().floor() as i32 - 1;
    loop {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let s = m * 10f64.powi(k);
            if s >= raw * (1.0 - 1e-9) && ok(s) {
                return (s, m);
            }
        }
        k += 1;
        if k > 400 {
            return (raw, 1.0);
        }
    }
}

fn count_multiples(lo: f64, hi: f64, step: f64) -> usize {
    let a = (lo / step - 1e-9).ceil();
    let b = (hi / step + 1e-9).floor();
    if b < a {
        0
    } else {
        ((b - a) as usize).saturating_add(1)
    }
}

fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let a = (lo / step - 1e-9).ceil();
    let b = (hi / step + 1e-9).floor();
    if !(a.is_finite() && b.is_finite()) || b - a > 1000.0 {
        return Vec::new();
    }
    (a as i64..=b as i64).map(|i| i as f64 * step).collect()
}

/// Decimals needed to write multiples of `step` exactly.
fn decimals_for(step: f64, mantissa: f64) -> usize {
    let d = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    if mantissa == 2.5 {
        d + 1
    } else {
        d
    }
}

/// Integer written with superscript digits and minus.
pub(crate) fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// A positive number with at most 3 significant digits, no trailing zeros.
fn plain(v: f64) -> String {
    if !(1e-4..1e6).contains(&v) {
        return format!("{v:.2e}");
    }
    let decimals = (2 - v.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice_and_uniformly_formatted() {
        let a = Axis::new(0.0, 600.0, false, 0.0, 7);
        assert_eq!(a.major, vec![0.0, 100.0, 200.0, 300.0, 400.0, 500.0, 600.0]);
        assert_eq!(a.labels()[0], "0");
        let b = Axis::new(-0.3, 0.72, false, 0.0, 6);
        assert_eq!(b.labels(), vec!["\u{2212}0.2", "0.0", "0.2", "0.4", "0.6"]);
        let c = Axis::new(0.0, 1.0, false, 0.0, 5);
        assert_eq!(c.labels(), vec!["0.00", "0.25", "0.50", "0.75", "1.00"]);
        assert!(a.major.len() <= 7 && b.major.len() <= 6 && c.major.len() <= 5);
    }

    #[test]
    fn large_values_use_scientific_labels() {
        let a = Axis::new(0.0, 2.0e6, false, 0.0, 5);
        assert_eq!(
            a.labels(),
            vec!["0", "0.5×10⁶", "1.0×10⁶", "1.5×10⁶", "2.0×10⁶"]
        );
        let b = Axis::new(-3.0e-4, 3.0e-4, false, 0.0, 4);
        assert_eq!(b.labels(), vec!["\u{2212}2×10⁻⁴", "0", "2×10⁻⁴"]);
    }

    #[test]
    fn extreme_ranges_stay_bounded() {
        let a = Axis::new(-1e308, 1e308, false, 0.05, 6);
        assert!(a.lo.is_finite() && a.hi.is_finite());
        assert!(a.major.len() <= 6, "{:?}", a.major);
    }

    #[test]
    fn constant_data_gets_a_nonzero_range() {
        let a = Axis::new(3.0, 3.0, false, 0.05, 5);
        assert!(a.lo < 3.0 && a.hi > 3.0 && !a.major.is_empty());
    }

    #[test]
    fn log_axis_ticks_decades_with_minor_lines() {
        // 1e-3 .. 1e2 in plot coordinates.
        let a = Axis::new(-3.0, 2.0, true, 0.0, 8);
        assert_eq!(a.major, vec![-3.0, -2.0, -1.0, 0.0, 1.0, 2.0]);
        assert_eq!(a.label(-3.0), "10⁻³");
        assert_eq!(a.label(2.0), "10²");
        assert_eq!(a.minor.len(), 5 * 8);
        // Many decades: every other decade labelled.
        let b = Axis::new(-10.0, 6.0, true, 0.0, 8);
        assert!(b.major.len() <= 8, "{:?}", b.major);
        let stride = b.major[1] - b.major[0];
        assert!(stride > 1.0);
        assert!(b.major.iter().all(|e| (e / stride).fract() == 0.0));
    }

    #[test]
    fn narrow_log_axis_uses_plain_labels() {
        let a = Axis::new(2f64.log10(), 40f64.log10(), true, 0.0, 8);
        assert_eq!(a.labels(), vec!["2", "5", "10", "20"]);
    }

    #[test]
    fn to_plot_rejects_what_a_log_axis_cannot_show() {
        assert_eq!(to_plot(-1.0, true), None);
        assert_eq!(to_plot(0.0, true), None);
        assert_eq!(to_plot(f64::NAN, false), None);
        assert_eq!(to_plot(100.0, true), Some(2.0));
    }
}
