//! A printed time column (CSV, OpenFAST `.out`) that is uniform within its printed precision.
//!
//! Text writers round the time: `%g` keeps 6 significant digits (`60`, `60.0125`, …,
//! `100.013`), Fortran's `F10.4` keeps 4 decimals. The printed steps then differ by up to
//! one unit in the last digit, and a strict uniformity check refuses the record. Here a
//! column is accepted when every printed time `t_k` agrees with `t₀ + k·Δt` to within
//! its printed resolution, and the record's time is replaced by that uniform grid.
//!
//! The resolution of a cell is half a unit in its last printed digit. A column whose
//! cells all print the same number of decimals is fixed-point (`F10.4`): that is the
//! resolution. Otherwise trailing zeros were dropped (`%g`: `60` stands for `60.0000`),
//! and every cell is taken at the column's largest number of significant digits `S`:
//! `½·10^(⌊log₁₀|t|⌋ − S + 1)`. `Δt` and `t₀` are the shortest decimals (fewest
//! significant digits) that keep every cell within its resolution.

use super::record::Record;

/// How one printed number was written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Printed {
    /// Digits after the decimal point of the mantissa.
    decimals: i32,
    /// Decimal exponent (`e-3` gives −3; 0 without one).
    exponent: i32,
    /// Significant digits printed.
    significant: i32,
}

impl Printed {
    /// How `cell` (a number as printed, already known to parse) was written.
    pub(crate) fn of(cell: &str) -> Printed {
        let s = cell.trim().trim_start_matches(['+', '-']);
        let (mantissa, exponent) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i32>().unwrap_or(0)),
            None => (s, 0),
        };
        let decimals = mantissa
            .find('.')
            .map(|i| (mantissa.len() - i - 1) as i32)
            .unwrap_or(0);
        let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
        let significant = digits.trim_start_matches('0').len().max(1) as i32;
        Printed {
            decimals,
            exponent,
            significant,
        }
    }

    /// Half a unit in the last printed digit [units of the number].
    fn own_resolution(&self) -> f64 {
        0.5 * 10f64.powi(self.exponent - self.decimals)
    }
}

/// A uniform time grid found within the printed precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct UniformTime {
    /// First time [s].
    pub t0_s: f64,
    /// Step [s].
    pub dt_s: f64,
}

/// Per-cell resolutions [s] of a printed column (see the module documentation).
pub(crate) fn resolutions(times: &[f64], printed: &[Printed]) -> Vec<f64> {
    let fixed = printed
        .iter()
        .all(|p| p.exponent == 0 && p.decimals == printed[0].decimals);
    if fixed {
        return printed.iter().map(Printed::own_resolution).collect();
    }
    let s = printed.iter().map(|p| p.significant).max().unwrap_or(1);
    let finest = printed
        .iter()
        .map(Printed::own_resolution)
        .fold(f64::INFINITY, f64::min);
    times
        .iter()
        .zip(printed)
        .map(|(&t, p)| {
            if t == 0.0 {
                finest
            } else {
                let e = t.abs().log10().floor() as i32;
                (0.5 * 10f64.powi(e - s + 1)).min(p.own_resolution())
            }
        })
        .collect()
}

/// `x` rounded to `digits` significant digits.
fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits - 1 - e);
    (x * scale).round() / scale
}

/// The uniform grid the printed `times` agree with, each within its resolution in
/// `res` [s], or `None`. Needs at least two times and a positive step.
pub(crate) fn uniform_within(times: &[f64], res: &[f64]) -> Option<UniformTime> {
    let n = times.len();
    if n < 2 || res.len() != n {
        return None;
    }
    // Least-squares line t = a + b k.
    let nf = n as f64;
    let km = (nf - 1.0) / 2.0;
    let tm = times.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, &t) in times.iter().enumerate() {
        let dk = k as f64 - km;
        sxy += dk * (t - tm);
        sxx += dk * dk;
    }
    let b = sxy / sxx;
    let a = tm - b * km;
    if !(b > 0.0 && b.is_finite() && a.is_finite()) {
        return None;
    }
    let fits = |t0: f64, dt: f64| {
        times
            .iter()
            .zip(res)
            .enumerate()
            .all(|(k, (&t, &r))| (t - (t0 + k as f64 * dt)).abs() <= r * (1.0 + 1e-9))
    };
    // The shortest decimal step and start that fit.
    for digits in 1..=17 {
        let dt = round_significant(b, digits);
        for t0 in [times[0], round_significant(a, digits), a] {
            if fits(t0, dt) {
                return Some(UniformTime { t0_s: t0, dt_s: dt });
            }
        }
    }
    None
}

/// Replaces a time column that is uniform only within its printed precision (see
/// the module documentation) by the uniform grid it stands for. A column that is uniform
/// already, or not uniform even within its precision, is left as read (the latter is
/// refused, naming the row, by [`Record::dt`]).
pub(crate) fn regularise(rec: &mut Record, printed: &[Printed]) {
    if rec.len() < 2 || rec.dt().is_ok() || printed.len() != rec.len() {
        return;
    }
    let res = resolutions(&rec.time_s, printed);
    if let Some(u) = uniform_within(&rec.time_s, &res) {
        for (k, t) in rec.time_s.iter_mut().enumerate() {
            *t = u.t0_s + k as f64 * u.dt_s;
        }
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    fn column(cells: &[String]) -> (Vec<f64>, Vec<Printed>) {
        (
            cells.iter().map(|c| c.parse().unwrap()).collect(),
            cells.iter().map(|c| Printed::of(c)).collect(),
        )
    }

    #[test]
    fn six_significant_digits_give_the_exact_step() {
        // 60 s to 101.25 s at 80 Hz, printed as %g does (6 significant digits).
        let cells: Vec<String> = (0..=3300)
            .map(|k| {
                let t = 60.0 + 0.0125 * k as f64;
                let e = t.log10().floor() as usize;
                let s = format!("{:.*}", 5 - e, t);
                // %g drops trailing zeros.
                let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
                s
            })
            .collect();
        assert_eq!(cells[0], "60");
        assert_eq!(cells[3200], "100");
        assert_eq!(cells[3201], "100.013");
        assert_eq!(cells[3199], "99.9875");
        assert_eq!(cells[3201 - 2 - 1], "99.975");
        let (t, p) = column(&cells);
        let r = resolutions(&t, &p);
        assert_eq!(r[0], 0.5e-4, "60 stands for 60.0000");
        let u = uniform_within(&t, &r).expect("uniform within the printed precision");
        assert_eq!(u.dt_s, 0.0125);
        assert_eq!(u.t0_s, 60.0);
        // Strictly, the printed steps are not uniform.
        let steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let spread = steps.iter().copied().fold(0.0, f64::max)
            - steps.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(spread > 1e-4, "{spread}");
    }

    #[test]
    fn fixed_decimals_at_160_hz() {
        // OpenFAST's F10.4 at dt = 0.00625 s.
        let cells: Vec<String> = (0..2000)
            .map(|k| format!("{:.4}", 0.00625 * k as f64))
            .collect();
        let (t, p) = column(&cells);
        let r = resolutions(&t, &p);
        assert!(r.iter().all(|&x| x == 0.5e-4));
        let u = uniform_within(&t, &r).unwrap();
        assert_eq!(u.dt_s, 0.00625);
    }

    #[test]
    fn a_real_glitch_is_refused() {
        // One sample late by two printed units.
        let mut cells: Vec<String> = (0..400)
            .map(|k| format!("{:.4}", 10.0 + 0.0125 * k as f64))
            .collect();
        cells[200] = format!("{:.4}", 10.0 + 0.0125 * 200.0 + 0.0002);
        let (t, p) = column(&cells);
        assert!(uniform_within(&t, &resolutions(&t, &p)).is_none());
        // A missing sample too.
        let mut cells: Vec<String> = (0..400)
            .map(|k| format!("{:.4}", 0.0125 * k as f64))
            .collect();
        cells.remove(100);
        let (t, p) = column(&cells);
        assert!(uniform_within(&t, &resolutions(&t, &p)).is_none());
    }

    #[test]
    fn printed_forms() {
        let p = Printed::of("1.25e-3");
        assert_eq!((p.decimals, p.exponent, p.significant), (2, -3, 3));
        assert_eq!(p.own_resolution(), 0.5e-5);
        let p = Printed::of("-0.0125");
        assert_eq!((p.decimals, p.significant), (4, 3));
        assert_eq!(Printed::of("100").own_resolution(), 0.5);
    }
}
