//! Automatic choice of the model order from the singular values of the weighted
//! oblique projection.
//!
//! The rule is the *largest gap in the log singular values*: with σ_1 >= σ_2 >= ...,
//!
//! ```text
//! n = argmax_{1 <= n <= n_max} ( ln σ_n - ln σ_{n+1} ).
//! ```
//!
//! The system's singular values stand above a noise floor that decays slowly, so the
//! largest drop marks the order. It needs good signal-to-noise: a mode far weaker than the
//! others may fall below the floor, and then only the manual order override can keep it.
//! We chose this rule over information criteria because it needs no noise model and does
//! not depend on the (weighting-dependent) absolute size of the singular values.

/// Order n in `1..=max_order` with the largest drop `ln σ_n - ln σ_{n+1}`.
///
/// `max_order` is capped at `sv.len() - 1` (the drop needs σ_{n+1}). Zero singular values
/// are floored at `1e-300` so the logarithm is finite. Returns 1 when fewer than two
/// singular values are given.
pub fn order_by_largest_gap(sv: &[f64], max_order: usize) -> usize {
    let n_max = max_order.min(sv.len().saturating_sub(1));
    let ln = |v: f64| v.max(1e-300).ln();
    let mut best = (1, f64::NEG_INFINITY);
    for n in 1..=n_max {
        let gap = ln(sv[n - 1]) - ln(sv[n]);
        if gap > best.1 {
            best = (n, gap);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_largest_drop_within_the_limit() {
        let sv = [10.0, 8.0, 0.5, 0.4, 0.01, 0.009];
        assert_eq!(order_by_largest_gap(&sv, 10), 4); // 0.4 -> 0.01 is the largest drop
        assert_eq!(order_by_largest_gap(&sv, 3), 2); // 8 -> 0.5 within the first three
        assert_eq!(order_by_largest_gap(&[1.0, 0.0, 0.0], 5), 1);
        assert_eq!(order_by_largest_gap(&[3.0], 5), 1);
    }
}
