//! Airfoil polars: lift, drag (and pitching-moment) coefficients against angle of attack.
//!
//! Lookup is linear in α between table points (AeroDyn's `InterpOrd = 1`), found by binary
//! search, with no allocation. α is first wrapped into [−π, π); outside the table's range
//! the end values are held (the shipped polars span the full circle, so this does not occur
//! for them).

use serde::{Deserialize, Serialize};

/// One airfoil polar table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polar {
    /// Airfoil name (file stem of the AeroDyn airfoil file).
    pub name: String,
    /// Angles of attack, strictly increasing [rad].
    pub alpha_rad: Vec<f64>,
    /// Lift coefficient [1].
    pub cl: Vec<f64>,
    /// Drag coefficient [1].
    pub cd: Vec<f64>,
    /// Pitching-moment coefficient about the quarter chord, when the table has one [1].
    pub cm: Option<Vec<f64>>,
}

/// Coefficients at one angle of attack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Lift coefficient [1].
    pub cl: f64,
    /// Drag coefficient [1].
    pub cd: f64,
}

impl Polar {
    /// Lift and drag at `alpha_rad`, linear interpolation (allocation-free).
    #[inline]
    pub fn coefficients(&self, alpha_rad: f64) -> Coefficients {
        let (j, t) = self.bracket(alpha_rad);
        Coefficients {
            cl: self.cl[j] + t * (self.cl[j + 1] - self.cl[j]),
            cd: self.cd[j] + t * (self.cd[j + 1] - self.cd[j]),
        }
    }

    /// Pitching-moment coefficient at `alpha_rad` (0 when the table has none).
    pub fn cm_at(&self, alpha_rad: f64) -> f64 {
        match &self.cm {
            Some(cm) => {
                let (j, t) = self.bracket(alpha_rad);
                cm[j] + t * (cm[j + 1] - cm[j])
            }
            None => 0.0,
        }
    }

    /// Interval index `j` and fraction `t` in [0, 1] with α between `alpha[j]` and `alpha[j+1]`.
    #[inline]
    fn bracket(&self, alpha_rad: f64) -> (usize, f64) {
        let a = wrap_pi(alpha_rad);
        let x = &self.alpha_rad;
        let n = x.len();
        if a <= x[0] {
            return (0, 0.0);
        }
        if a >= x[n - 1] {
            return (n - 2, 1.0);
        }
        let j = x.partition_point(|&v| v <= a).clamp(1, n - 1) - 1;
        (j, (a - x[j]) / (x[j + 1] - x[j]))
    }

    /// Check lengths, ordering and finiteness; the error text names the column.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.alpha_rad.len();
        if n < 2 {
            return Err(format!("needs at least 2 rows, has {n}"));
        }
        if self.cl.len() != n || self.cd.len() != n {
            return Err(format!(
                "column lengths differ: alpha {n}, cl {}, cd {}",
                self.cl.len(),
                self.cd.len()
            ));
        }
        if let Some(cm) = &self.cm {
            if cm.len() != n {
                return Err(format!("column lengths differ: alpha {n}, cm {}", cm.len()));
            }
        }
        if let Some(i) = (1..n).find(|&i| self.alpha_rad[i] <= self.alpha_rad[i - 1]) {
            return Err(format!(
                "alpha_rad must increase: row {i} ({}) after {}",
                self.alpha_rad[i],
                self.alpha_rad[i - 1]
            ));
        }
        let all = self
            .alpha_rad
            .iter()
            .chain(&self.cl)
            .chain(&self.cd)
            .chain(self.cm.iter().flatten());
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err("contains a non-finite value".into());
        }
        Ok(())
    }
}

/// Wrap an angle into [−π, π) (tables usually end at +π inclusive; π maps to −π, which has
/// the same coefficients on a full-circle table).
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    use std::f64::consts::PI;
    if (-PI..=PI).contains(&a) {
        a
    } else {
        (a + PI).rem_euclid(2.0 * PI) - PI
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polar() -> Polar {
        Polar {
            name: "t".into(),
            alpha_rad: vec![-1.0, 0.0, 0.5, 1.0],
            cl: vec![-1.0, 0.0, 1.0, 0.5],
            cd: vec![0.5, 0.01, 0.05, 0.6],
            cm: None,
        }
    }

    #[test]
    fn linear_between_points_and_exact_at_points() {
        let p = polar();
        let c = p.coefficients(0.25);
        assert!((c.cl - 0.5).abs() < 1e-15);
        assert!((c.cd - 0.03).abs() < 1e-15);
        for (i, &a) in p.alpha_rad.iter().enumerate() {
            let c = p.coefficients(a);
            assert!((c.cl - p.cl[i]).abs() < 1e-15, "row {i}");
        }
        assert_eq!(p.coefficients(-3.0).cl, -1.0);
        assert_eq!(p.coefficients(2.0).cl, 0.5);
        assert_eq!(p.cm_at(0.3), 0.0);
    }

    #[test]
    fn wrap_into_circle() {
        use std::f64::consts::PI;
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-12);
        assert_eq!(wrap_pi(0.3), 0.3);
    }

    #[test]
    fn validation_names_the_problem() {
        let mut p = polar();
        p.alpha_rad[2] = -0.5;
        assert!(p.validate().unwrap_err().contains("row 2"));
        let mut p = polar();
        p.cd.pop();
        assert!(p.validate().unwrap_err().contains("cd 3"));
    }
}
