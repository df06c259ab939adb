//! Dierckx's automatic-knot smoothing spline (P. Dierckx, *Curve and Surface Fitting with
//! Splines*, Oxford 1993, ch. 5; the algorithm of FITPACK's `curfit`, which SciPy's
//! `UnivariateSpline` and, for one Reynolds number, `RectBivariateSpline` run).
//!
//! CCBlade smooths its airfoil polars with it, so a rotor table that is to agree with
//! CCBlade's (ROSCO's published tables) needs the same curves. Given data `(x_i, y_i)`,
//! degree `k` and a smoothing budget `S ≥ 0`, the spline `s(x)` of degree `k` with knots
//! `t` minimises the roughness
//!
//! ```text
//! η = Σ_j ( s^(k)(t_j+) − s^(k)(t_j−) )²        (jumps of the k-th derivative at the interior knots)
//! subject to  δ = Σ_i ( y_i − s(x_i) )² ≤ S
//! ```
//!
//! The knots are found first: start from the least-squares polynomial (no interior knots)
//! and, while the least-squares spline's δ exceeds `S`, add knots at data points in the
//! intervals with the largest residual sums (the number added per round grows with the
//! observed decrease of δ). With the knots fixed, the smoothing spline is the least-squares
//! solution of the observation rows together with the jump rows weighted `1/p`; `p` is
//! found by rational interpolation of `δ(p)` (convex, decreasing) until `|δ(p) − S| < 10⁻³ S`
//! (at most 20 iterations). Rows are triangularised by Givens rotations in band storage.
//! `S = 0` gives the interpolating spline.

/// A spline of degree `k` in B-spline form, from [`SmoothingSpline::fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingSpline {
    /// Knot vector, `k + 1` fold at each end [units of x].
    knots: Vec<f64>,
    /// B-spline coefficients (`knots.len() − k − 1` of them) [units of y].
    coefficients: Vec<f64>,
    /// Degree [1].
    degree: usize,
    /// Sum of squared residuals of the fit [units of y²].
    residual: f64,
}

/// Relative tolerance on `δ(p) = S`.
const TOL: f64 = 1e-3;
/// Iteration limit of the `p` search.
const MAX_ITER: usize = 20;

/// Givens rotation that zeroes `piv` against `ww`; returns (cos, sin) and updates `ww`.
#[inline]
fn givens(piv: f64, ww: &mut f64) -> (f64, f64) {
    let store = piv.abs();
    let dd = if store >= *ww {
        store * (1.0 + (*ww / piv).powi(2)).sqrt()
    } else {
        *ww * (1.0 + (piv / *ww).powi(2)).sqrt()
    };
    let (c, s) = (*ww / dd, piv / dd);
    *ww = dd;
    (c, s)
}

/// Apply a Givens rotation to the pair (a, b).
#[inline]
fn rotate(c: f64, s: f64, a: &mut f64, b: &mut f64) {
    let (s1, s2) = (*a, *b);
    *b = c * s2 + s * s1;
    *a = c * s1 - s * s2;
}

/// Back substitution for an upper-triangular band matrix (row `i` holds `a[i][0..bw]`,
/// diagonal first).
fn back_substitute(a: &[Vec<f64>], z: &[f64], bw: usize) -> Vec<f64> {
    let n = z.len();
    let mut c = vec![0.0; n];
    for i in (0..n).rev() {
        let mut v = z[i];
        for l in 1..bw.min(n - i) {
            v -= c[i + l] * a[i][l];
        }
        c[i] = v / a[i][0];
    }
    c
}

/// The `k + 1` non-zero B-splines of degree `k` at `x`, with `t[l] ≤ x < t[l+1]`
/// (de Boor–Cox recursion; coinciding knots give zero).
fn bsplines(t: &[f64], k: usize, x: f64, l: usize, h: &mut [f64]) {
    let mut hh = [0.0; 6];
    h[0] = 1.0;
    for j in 1..=k {
        hh[..j].copy_from_slice(&h[..j]);
        h[0] = 0.0;
        for i in 1..=j {
            let (ti, tj) = (t[l + i], t[l + i - j]);
            if ti == tj {
                h[i] = 0.0;
                continue;
            }
            let f = hh[i - 1] / (ti - tj);
            h[i - 1] += f * (ti - x);
            h[i] = f * (x - tj);
        }
    }
}

/// Jumps of the k-th derivative of the B-splines at the interior knots: one row of `k + 2`
/// values per interior knot (scaled by the mean interval length, as FITPACK does).
fn derivative_jumps(t: &[f64], k: usize) -> Vec<[f64; 7]> {
    let n = t.len();
    let (k1, k2) = (k + 1, k + 2);
    let nk1 = n - k1;
    let nrint = nk1 - k;
    let fac = nrint as f64 / (t[nk1] - t[k]);
    let t1 = |i: usize| t[i - 1]; // 1-based knot access
    let mut rows = Vec::with_capacity(nk1.saturating_sub(k1));
    for l in k2..=nk1 {
        let lmk = l - k1;
        let mut h = [0.0; 12];
        for j in 1..=k1 {
            h[j - 1] = t1(l) - t1(l + j - k2);
            h[j + k1 - 1] = t1(l) - t1(l + j);
        }
        let mut row = [0.0; 7];
        for (j, r) in row.iter_mut().enumerate().take(k2) {
            let mut prod = h[j];
            for i in 1..=k {
                prod *= h[j + i] * fac;
            }
            let lp = lmk + j;
            *r = (t1(lp + k1) - t1(lp)) / prod;
        }
        rows.push(row);
    }
    rows
}

/// Root of the rational function through three points of `f(p) − S` (FITPACK's `fprati`);
/// moves (p1, f1) or (p3, f3) to keep f1 > 0 > f3.
fn rational_root(p1: &mut f64, f1: &mut f64, p2: f64, f2: f64, p3: &mut f64, f3: &mut f64) -> f64 {
    let p = if *p3 <= 0.0 {
        (*p1 * (*f1 - *f3) * f2 - p2 * (f2 - *f3) * *f1) / ((*f1 - f2) * *f3)
    } else {
        let h1 = *f1 * (f2 - *f3);
        let h2 = f2 * (*f3 - *f1);
        let h3 = *f3 * (*f1 - f2);
        -(*p1 * p2 * h3 + p2 * *p3 * h1 + *p3 * *p1 * h2) / (*p1 * h1 + p2 * h2 + *p3 * h3)
    };
    if f2 < 0.0 {
        *p3 = p2;
        *f3 = f2;
    } else {
        *p1 = p2;
        *f1 = f2;
    }
    p
}

/// Least-squares fit for fixed knots: the triangularised band matrix `a` (bandwidth k+1),
/// rotated right-hand side `z`, per-point B-spline values and interval, and δ.
struct LeastSquares {
    a: Vec<Vec<f64>>,
    z: Vec<f64>,
    q: Vec<[f64; 6]>,
    interval: Vec<usize>,
    fp: f64,
}

fn least_squares(x: &[f64], y: &[f64], t: &[f64], k: usize) -> LeastSquares {
    let k1 = k + 1;
    let nk1 = t.len() - k1;
    let mut a = vec![vec![0.0; k1 + 1]; nk1];
    let mut z = vec![0.0; nk1];
    let mut q = Vec::with_capacity(x.len());
    let mut interval = Vec::with_capacity(x.len());
    let mut fp = 0.0;
    let mut l = k;
    for (&xi, &yv) in x.iter().zip(y) {
        while xi >= t[l + 1] && l != nk1 - 1 {
            l += 1;
        }
        let mut h = [0.0; 6];
        bsplines(t, k, xi, l, &mut h);
        q.push(h);
        interval.push(l);
        let mut yi = yv;
        let base = l - k;
        for i in 0..k1 {
            let piv = h[i];
            if piv == 0.0 {
                continue;
            }
            let j = base + i;
            let (c, s) = givens(piv, &mut a[j][0]);
            rotate(c, s, &mut yi, &mut z[j]);
            if i == k {
                break;
            }
            for i1 in i + 1..k1 {
                let (mut hv, mut av) = (h[i1], a[j][i1 - i]);
                rotate(c, s, &mut hv, &mut av);
                h[i1] = hv;
                a[j][i1 - i] = av;
            }
        }
        fp += yi * yi;
    }
    LeastSquares {
        a,
        z,
        q,
        interval,
        fp,
    }
}

/// Value of the spline with coefficients `c` at data point `it`.
#[inline]
fn value_at(ls: &LeastSquares, c: &[f64], k: usize, it: usize) -> f64 {
    let base = ls.interval[it] - k;
    (0..=k).map(|j| c[base + j] * ls.q[it][j]).sum()
}

/// Why a smoothing spline cannot be fitted to the data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// The degree is outside 1..=5.
    #[error("spline degree must be 1..=5, is {0}")]
    Degree(usize),
    /// `x` and `y` differ in length.
    #[error("x has {x} points but y has {y}")]
    Lengths {
        /// Points in `x`.
        x: usize,
        /// Points in `y`.
        y: usize,
    },
    /// Fewer points than the degree needs.
    #[error("degree {degree} needs at least {} points, has {points}", degree + 1)]
    TooFewPoints {
        /// Spline degree.
        degree: usize,
        /// Points given.
        points: usize,
    },
    /// The smoothing budget is negative or not finite.
    #[error("smoothing must be finite and >= 0, is {0}")]
    Smoothing(f64),
    /// `x` does not increase strictly.
    #[error("x must increase: point {point} ({value}) after {previous}")]
    NotIncreasing {
        /// Index of the offending point.
        point: usize,
        /// Its value.
        value: f64,
        /// The value before it.
        previous: f64,
    },
    /// A data value is NaN or infinite.
    #[error("data contain a non-finite value")]
    NonFinite,
}

impl SmoothingSpline {
    /// Fit a smoothing spline of degree `degree` (1..=5) to `(x, y)` with smoothing budget
    /// `smoothing` (sum of squared residuals, ≥ 0), unit weights, over `[x₀, x_{m−1}]`.
    ///
    /// `x` must be strictly increasing with at least `degree + 1` points.
    pub fn fit(x: &[f64], y: &[f64], degree: usize, smoothing: f64) -> Result<Self, SplineError> {
        let m = x.len();
        let k = degree;
        if !(1..=5).contains(&k) {
            return Err(SplineError::Degree(k));
        }
        if y.len() != m {
            return Err(SplineError::Lengths { x: m, y: y.len() });
        }
        if m <= k {
            return Err(SplineError::TooFewPoints {
                degree: k,
                points: m,
            });
        }
        if !(smoothing.is_finite() && smoothing >= 0.0) {
            return Err(SplineError::Smoothing(smoothing));
        }
        if let Some(i) = (1..m).find(|&i| x[i] <= x[i - 1]) {
            return Err(SplineError::NotIncreasing {
                point: i,
                value: x[i],
                previous: x[i - 1],
            });
        }
        if x.iter().chain(y).any(|v| !v.is_finite()) {
            return Err(SplineError::NonFinite);
        }
        let s = smoothing;
        let (k1, k2) = (k + 1, k + 2);
        let (xb, xe) = (x[0], x[m - 1]);
        let nmin = 2 * k1;
        let nmax = m + k1;
        let nest = nmax.max(2 * k + 3);
        let acc = TOL * s;
        let knots_of = |interior: &[f64]| {
            let mut t = vec![xb; k1];
            t.extend_from_slice(interior);
            t.extend(std::iter::repeat_n(xe, k1));
            t
        };
        let interpolation_knots = || -> Vec<f64> {
            // Interior knots at data points (odd k) or midpoints (even k).
            let mk1 = m - k1;
            let k3 = k / 2;
            (0..mk1)
                .map(|l| {
                    let j = k3 + 1 + l; // 0-based index of x(k3+2+l)
                    if k % 2 == 1 {
                        x[j]
                    } else {
                        0.5 * (x[j] + x[j - 1])
                    }
                })
                .collect()
        };
        let finish = |t: Vec<f64>, c: Vec<f64>, fp: f64| SmoothingSpline {
            knots: t,
            coefficients: c,
            degree: k,
            residual: fp,
        };
        if s == 0.0 {
            let t = knots_of(&interpolation_knots());
            let ls = least_squares(x, y, &t, k);
            let c = back_substitute(&ls.a, &ls.z, k1);
            return Ok(finish(t, c, ls.fp));
        }

        // Part 1: knots.
        let mut interior: Vec<f64> = Vec::new();
        let mut nrdata: Vec<usize> = vec![m - 2];
        let mut fpint: Vec<f64> = vec![0.0];
        let mut fp0 = 0.0;
        let mut fpold = 0.0;
        let mut nplus: i64 = 0;
        let mut first = true;
        let mut rounds = 0;
        let (ls, t, fpms) = loop {
            let n = interior.len() + nmin;
            let t = knots_of(&interior);
            let ls = least_squares(x, y, &t, k);
            let fp = ls.fp;
            if n == nmin {
                fp0 = fp;
            }
            let fpms = fp - s;
            let c = back_substitute(&ls.a, &ls.z, k1);
            if fpms.abs() < acc {
                return Ok(finish(t, c, fp));
            }
            if fpms < 0.0 {
                if n == nmin {
                    // The least-squares polynomial already meets the budget.
                    return Ok(finish(t, c, fp));
                }
                break (ls, t, fpms);
            }
            if n == nmax || n == nest {
                return Ok(finish(t, c, fp));
            }
            if first {
                nplus = 1;
                first = false;
            } else {
                let mut npl1 = nplus * 2;
                if fpold - fp > acc {
                    npl1 = (nplus as f64 * fpms / (fpold - fp)) as i64;
                }
                nplus = (nplus * 2).min(npl1.max(nplus / 2).max(1));
            }
            fpold = fp;
            // Residual sums per knot interval; a point on a knot counts half to each side.
            let nrint = interior.len() + 1;
            let nk1 = n - k1;
            fpint.clear();
            fpint.resize(nrint, 0.0);
            let mut fpart = 0.0;
            let mut iv = 0;
            let mut l = k1;
            for it in 0..m {
                let mut new = false;
                if !(x[it] < t[l] || l >= nk1) {
                    new = true;
                    l += 1;
                }
                let term = (value_at(&ls, &c, k, it) - y[it]).powi(2);
                fpart += term;
                if new {
                    let store = 0.5 * term;
                    fpint[iv] = fpart - store;
                    iv += 1;
                    fpart = store;
                }
            }
            fpint[nrint - 1] = fpart;
            let mut reached = false;
            for _ in 0..nplus {
                // New knot at the middle data point of the interval with the largest
                // residual sum among those holding data.
                let mut best: Option<(usize, usize)> = None; // (interval, first data index)
                let mut fpmax = 0.0;
                let mut jbegin = 0usize; // 0-based index of the knot point before interval j
                for j in 0..fpint.len() {
                    if !(fpmax >= fpint[j] || nrdata[j] == 0) {
                        fpmax = fpint[j];
                        best = Some((j, jbegin));
                    }
                    jbegin += nrdata[j] + 1;
                }
                let Some((number, maxbeg)) = best else {
                    break;
                };
                let maxpt = nrdata[number];
                let ihalf = maxpt / 2 + 1;
                let nrx = maxbeg + ihalf;
                interior.insert(number, x[nrx]);
                nrdata[number] = ihalf - 1;
                nrdata.insert(number + 1, maxpt - ihalf);
                let (am, f) = (maxpt as f64, fpmax);
                fpint[number] = f * (ihalf - 1) as f64 / am;
                fpint.insert(number + 1, f * (maxpt - ihalf) as f64 / am);
                let n = interior.len() + nmin;
                if n == nmax {
                    // As many knots as for interpolation.
                    interior = interpolation_knots();
                    reached = true;
                    break;
                }
                if n == nest {
                    break;
                }
            }
            if reached {
                // Recompute with the interpolation knots; δ < S then leads to part 2.
                continue;
            }
            rounds += 1;
            if rounds > m {
                return Ok(finish(t, c, fp));
            }
        };

        // Part 2: the smoothing parameter p for the fixed knots.
        let n = t.len();
        let nk1 = n - k1;
        let n8 = n - nmin;
        let b = derivative_jumps(&t, k);
        let (mut p1, mut f1) = (0.0, fp0 - s);
        let (mut p3, mut f3) = (-1.0, fpms);
        let diag: f64 = ls.a.iter().map(|r| r[0]).sum();
        let mut p = nk1 as f64 / diag;
        let (mut ich1, mut ich3) = (false, false);
        let mut c = back_substitute(&ls.a, &ls.z, k1);
        let mut fp = ls.fp;
        for iter in 1..=MAX_ITER {
            let pinv = 1.0 / p;
            let mut g: Vec<Vec<f64>> =
                ls.a.iter()
                    .map(|r| {
                        let mut v = r.clone();
                        v.resize(k2, 0.0);
                        v[k1] = 0.0;
                        v
                    })
                    .collect();
            let mut cz = ls.z.clone();
            for (it, brow) in b.iter().enumerate() {
                let mut h = [0.0; 7];
                for i in 0..k2 {
                    h[i] = brow[i] * pinv;
                }
                let mut yi = 0.0;
                for j in it..nk1 {
                    let piv = h[0];
                    let (cs, sn) = givens(piv, &mut g[j][0]);
                    rotate(cs, sn, &mut yi, &mut cz[j]);
                    if j == nk1 - 1 {
                        break;
                    }
                    let i2 = if j + 1 > n8 { nk1 - 1 - j } else { k1 };
                    for i in 1..=i2 {
                        let (mut hv, mut gv) = (h[i], g[j][i]);
                        rotate(cs, sn, &mut hv, &mut gv);
                        g[j][i] = gv;
                        h[i - 1] = hv;
                    }
                    h[i2] = 0.0;
                }
            }
            c = back_substitute(&g, &cz, k2);
            fp = (0..m)
                .map(|it| (value_at(&ls, &c, k, it) - y[it]).powi(2))
                .sum();
            let fpms = fp - s;
            if fpms.abs() < acc || iter == MAX_ITER {
                break;
            }
            let (p2, f2) = (p, fpms);
            if !ich3 {
                if f2 - f3 <= acc {
                    // Initial p too large.
                    p3 = p2;
                    f3 = f2;
                    p *= 0.04;
                    if p <= p1 {
                        p = p1 * 0.9 + p2 * 0.1;
                    }
                    continue;
                }
                if f2 < 0.0 {
                    ich3 = true;
                }
            }
            if !ich1 {
                if f1 - f2 <= acc {
                    // Initial p too small.
                    p1 = p2;
                    f1 = f2;
                    p /= 0.04;
                    if p3 < 0.0 {
                        continue;
                    }
                    if p >= p3 {
                        p = p2 * 0.1 + p3 * 0.9;
                    }
                    continue;
                }
                if f2 > 0.0 {
                    ich1 = true;
                }
            }
            if f2 >= f1 || f2 <= f3 {
                break;
            }
            p = rational_root(&mut p1, &mut f1, p2, f2, &mut p3, &mut f3);
        }
        Ok(finish(t, c, fp))
    }

    /// Value at `x`; outside the fitted range the end polynomial pieces are extended.
    pub fn eval(&self, x: f64) -> f64 {
        let k = self.degree;
        let t = &self.knots;
        let nk1 = t.len() - k - 1;
        // Interval l with t[l] <= x < t[l+1], k <= l <= nk1 - 1.
        let l = (t[..=nk1].partition_point(|&v| v <= x)).clamp(k + 1, nk1) - 1;
        let mut h = [0.0; 6];
        bsplines(t, k, x, l, &mut h);
        (0..=k).map(|j| self.coefficients[l - k + j] * h[j]).sum()
    }

    /// Interior knots (the knot vector without its `k + 1`-fold ends).
    pub fn interior_knots(&self) -> &[f64] {
        let k1 = self.degree + 1;
        &self.knots[k1..self.knots.len() - k1]
    }

    /// Sum of squared residuals at the data points.
    pub fn residual_sum(&self) -> f64 {
        self.residual
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> (Vec<f64>, Vec<f64>) {
        // A stall-like curve with a deterministic ripple.
        let x: Vec<f64> = (0..60).map(|i| -0.5 + 0.02 * i as f64).collect();
        let y = x
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                (6.0 * a).sin() / (1.0 + 8.0 * a * a) + 0.01 * ((i * 7 % 5) as f64 - 2.0)
            })
            .collect();
        (x, y)
    }

    #[test]
    fn interpolates_with_zero_budget_and_reproduces_cubics() {
        let (x, y) = data();
        let s = SmoothingSpline::fit(&x, &y, 3, 0.0).expect("fit");
        for (a, b) in x.iter().zip(&y) {
            assert!((s.eval(*a) - b).abs() < 1e-9);
        }
        // A cubic is reproduced exactly whatever the budget (the polynomial is the first fit).
        let yc: Vec<f64> = x
            .iter()
            .map(|a| 1.0 - a + 2.0 * a * a - 3.0 * a * a * a)
            .collect();
        let s = SmoothingSpline::fit(&x, &yc, 3, 0.1).expect("fit");
        assert!(s.interior_knots().is_empty());
        let a = 0.123;
        assert!((s.eval(a) - (1.0 - a + 2.0 * a * a - 3.0 * a * a * a)).abs() < 1e-10);
    }

    #[test]
    fn smoothing_meets_the_budget_and_is_smoother_with_more() {
        let (x, y) = data();
        let mut prev_knots = usize::MAX;
        for s in [0.001, 0.01, 0.05] {
            let sp = SmoothingSpline::fit(&x, &y, 3, s).expect("fit");
            let delta: f64 = x
                .iter()
                .zip(&y)
                .map(|(a, b)| (sp.eval(*a) - b).powi(2))
                .sum();
            assert!((delta - sp.residual_sum()).abs() < 1e-12);
            // Dierckx's stopping rule: |δ − S| < 10⁻³ S.
            assert!((delta - s).abs() <= 1e-3 * s, "s {s}: delta {delta}");
            let nk = sp.interior_knots().len();
            assert!(nk <= prev_knots && nk > 0, "s {s}: {nk} knots");
            prev_knots = nk;
        }
    }

    #[test]
    fn bad_input_is_refused() {
        assert!(SmoothingSpline::fit(&[0.0, 1.0], &[0.0], 3, 0.1).is_err());
        assert!(SmoothingSpline::fit(&[0.0, 1.0, 0.5, 2.0], &[0.0; 4], 3, 0.1).is_err());
        assert!(SmoothingSpline::fit(&[0.0, 1.0, 2.0, 3.0], &[0.0; 4], 3, -1.0).is_err());
        assert!(SmoothingSpline::fit(&[0.0, 1.0, 2.0], &[0.0; 3], 3, 0.1).is_err());
    }
}
