"""Fit the inverter network's activation, `tanh(x) ~ x P(x^2) / Q(x^2)` on [0, c], Q(0) = 1,
minimising the largest absolute error (the coefficients of `src/inverter/mlp.rs`).

Linearised least squares on `x P(s) - tanh(x) Q(s)` (weighted by 1/Q of the previous
iterate, so the residual is the error), with Lawson's multiplicative weight update pushing
the solution towards minimax; the best iterate is kept. 40 significant digits (mpmath).

    pip install mpmath
    python3 scripts/fit_tanh.py 5 4 12 80     # P degree 5 and Q degree 4 in s, c = 12

prints the largest error on the grid, 1 - tanh(c) (the error beyond the clamp) and the
coefficients, lowest power first. `5 4 12 80` gave the shipped ones: 2.157e-8.
"""
import sys

from mpmath import cos, lu_solve, matrix, mp, mpf, nstr, pi, tanh

mp.dps = 40


def fit(n_p, n_q, c, iters, n=400):
    # A uniform grid and a Chebyshev one (dense at both ends).
    xs = [c * mpf(i) / (n - 1) for i in range(n)]
    xs += [c * (1 - cos(pi * (i + mpf(1) / 2) / n)) / 2 for i in range(n)]
    fs = [tanh(x) for x in xs]
    w = [mpf(1)] * len(xs)
    q_prev = [mpf(1)] * len(xs)
    best = None
    m = n_p + 1 + n_q
    for _ in range(iters):
        a = matrix(m, m)
        b = matrix(m, 1)
        for x, f, wi, qp in zip(xs, fs, w, q_prev):
            s = x * x
            row = [x * s**k for k in range(n_p + 1)] + [-f * s**k for k in range(1, n_q + 1)]
            g = wi / (qp * qp)
            for i in range(m):
                ri = row[i] * g
                b[i] += ri * f
                for j in range(i, m):
                    a[i, j] += ri * row[j]
        for i in range(m):
            for j in range(i):
                a[i, j] = a[j, i]
        sol = lu_solve(a, b)
        p = [sol[k] for k in range(n_p + 1)]
        q = [mpf(1)] + [sol[n_p + 1 + k] for k in range(n_q)]
        errs, q_prev = [], []
        for x, f in zip(xs, fs):
            s = x * x
            pv = sum(pk * s**k for k, pk in enumerate(p))
            qv = sum(qk * s**k for k, qk in enumerate(q))
            q_prev.append(qv)
            errs.append(abs(x * pv / qv - f))
        e = max(errs)
        if best is None or e < best[0]:
            best = (e, p, q)
        total = sum(wi * ei for wi, ei in zip(w, errs))
        w = [wi * ei / total for wi, ei in zip(w, errs)]
    return best


if __name__ == "__main__":
    n_p, n_q, c = int(sys.argv[1]), int(sys.argv[2]), mpf(sys.argv[3])
    iters = int(sys.argv[4]) if len(sys.argv) > 4 else 40
    e, p, q = fit(n_p, n_q, c, iters)
    print("P degree", n_p, "Q degree", n_q, "c", c)
    print("largest absolute error", nstr(e, 4), "; 1 - tanh(c)", nstr(1 - tanh(c), 4))
    print("P", [nstr(v, 20) for v in p])
    print("Q", [nstr(v, 20) for v in q])
