//! Rainflow counting (ASTM E1049-85, three-point method) and damage-equivalent loads.
//!
//! The signal is reduced to its turning points; a stack takes them one by one, and
//! whenever the latest range `X = |s₀ − s₋₁|` is at least the previous one
//! `Y = |s₋₁ − s₋₂|`, `Y` is counted: as a half cycle if it holds the first point, else as
//! a full cycle (its two points leave the stack). What is left at the end counts as half
//! cycles. The damage-equivalent load at `n_eq` equivalent cycles with Wöhler exponent m:
//!
//! ```text
//! DEL = (Σ nᵢ Sᵢᵐ / n_eq)^(1/m)          Sᵢ: cycle range, nᵢ ∈ {½, 1}
//! ```
//!
//! With `n_eq` = the window length in seconds it is the usual 1 Hz DEL.

/// A counted cycle: its range and count (0.5 or 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Range (peak to valley), in the signal's unit.
    pub range: f64,
    /// 0.5 (half cycle) or 1.0.
    pub count: f64,
}

/// The turning points of `x` (non-finite values are skipped; plateaus merged).
pub fn turning_points(x: &[f64]) -> Vec<f64> {
    let mut tp: Vec<f64> = Vec::new();
    for &v in x.iter().filter(|v| v.is_finite()) {
        match tp.len() {
            0 => tp.push(v),
            1 => {
                if v != tp[0] {
                    tp.push(v)
                }
            }
            n => {
                let (a, b) = (tp[n - 2], tp[n - 1]);
                if (b - a) * (v - b) > 0.0 || v == b {
                    // Same direction (or flat): the last point is no turning point.
                    if v != b {
                        tp[n - 1] = v;
                    }
                } else {
                    tp.push(v);
                }
            }
        }
    }
    tp
}

/// The rainflow cycles of `x`.
pub fn rainflow(x: &[f64]) -> Vec<Cycle> {
    let mut cycles = Vec::new();
    let mut stack: Vec<f64> = Vec::new();
    for p in turning_points(x) {
        stack.push(p);
        while stack.len() >= 3 {
            let n = stack.len();
            let x_range = (stack[n - 1] - stack[n - 2]).abs();
            let y_range = (stack[n - 2] - stack[n - 3]).abs();
            if x_range < y_range {
                break;
            }
            if n == 3 {
                cycles.push(Cycle {
                    range: y_range,
                    count: 0.5,
                });
                stack.remove(0);
            } else {
                cycles.push(Cycle {
                    range: y_range,
                    count: 1.0,
                });
                let last = stack[n - 1];
                stack.truncate(n - 3);
                stack.push(last);
            }
        }
    }
    for w in stack.windows(2) {
        cycles.push(Cycle {
            range: (w[1] - w[0]).abs(),
            count: 0.5,
        });
    }
    cycles
}

/// The damage-equivalent load of `x` for Wöhler exponent `m` at `n_eq` equivalent
/// cycles, in the signal's unit; 0 for a constant signal.
pub fn damage_equivalent_load(x: &[f64], m: f64, n_eq: f64) -> f64 {
    if n_eq <= 0.0 {
        return f64::NAN;
    }
    let damage: f64 = rainflow(x).iter().map(|c| c.count * c.range.powf(m)).sum();
    (damage / n_eq).powf(1.0 / m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The example of ASTM E1049-85, fig. 6: -2 1 -3 5 -1 3 -4 4 -2.
    #[test]
    fn astm_example() {
        let x = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
        let mut c: Vec<(f64, f64)> = rainflow(&x).iter().map(|c| (c.range, c.count)).collect();
        c.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut full: f64 = 0.0;
        let mut by_range = std::collections::BTreeMap::new();
        for (r, n) in &c {
            *by_range.entry((*r * 10.0) as i64).or_insert(0.0) += n;
            full += n;
        }
        // ASTM: range 3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5.
        let expect = [(30, 0.5), (40, 1.5), (60, 0.5), (80, 1.0), (90, 0.5)];
        for (r, n) in expect {
            assert_eq!(by_range.get(&r).copied(), Some(n), "range {r}: {c:?}");
        }
        assert!((full - 4.0).abs() < 1e-12);
    }

    /// A sine of amplitude A over N periods: N cycles of range 2A, so DEL = 2A at n_eq = N.
    #[test]
    fn sine_del_is_its_range() {
        let x: Vec<f64> = (0..10_001)
            .map(|k| 3.0 * (2.0 * std::f64::consts::PI * k as f64 / 100.0).sin())
            .collect();
        let del = damage_equivalent_load(&x, 4.0, 100.0);
        assert!((del - 6.0).abs() < 0.01, "{del}");
        assert_eq!(damage_equivalent_load(&[1.0; 50], 4.0, 10.0), 0.0);
        // Doubling the amplitude doubles the DEL; more equivalent cycles lower it.
        let x2: Vec<f64> = x.iter().map(|v| 2.0 * v).collect();
        assert!((damage_equivalent_load(&x2, 4.0, 100.0) / del - 2.0).abs() < 1e-9);
        assert!(damage_equivalent_load(&x, 4.0, 200.0) < del);
    }
}
