"""How fast a common quadratic Lyapunov function can contract the 2018 lane-keeping loop.

The linear vehicle's lateral loop in the 2018 profile, linearised at 15 Hz around a lane:
state (r, e) = (lateral offset, heading error), r' = r + v·dt·e,
e' = e + dt·(−θ_b0·e − θ_b1·r/v), with θ_b in the paper's box [2.5, 7.5] × [5, 15].
For a part of that box cut into `parts` × `parts` cells, the best common quadratic norm
‖·‖_P over a cell (grid search over P, the worst of the cell's four vertices: the induced norm
of an affine matrix function is convex, so its maximum over a box is at a vertex) gives the
rate at which an ellipsoidal tube shrinks per frame for every θ of the cell. A box of the same
loop grows by the spectral radius of |A| instead.

Run: python3 docs/scripts/lyapunov_tube.py (needs numpy). Figures: docs/benchmarks.md.
"""

import itertools

import numpy as np

DT = 1 / 15


def loop(tb0, tb1, v):
    return np.array([[1.0, v * DT], [-tb1 * DT / v, 1.0 - tb0 * DT]])


def p_norm(m, p):
    chol = np.linalg.cholesky(p)
    return np.linalg.norm(chol.T @ m @ np.linalg.inv(chol).T, 2)


def best_rate(vertices):
    best = 9.0
    for b in np.linspace(-3, 3, 61):
        for lc in np.linspace(-4, 4, 81):
            p = np.array([[1.0, b], [b, np.exp(lc) + b * b]])
            best = min(best, max(p_norm(m, p) for m in vertices))
    return best


def main():
    (lo0, hi0), (lo1, hi1) = (2.5, 7.5), (5.0, 15.0)
    for v in (8, 12, 16):
        for parts in (1, 2, 4, 8):
            rates = []
            for i, j in itertools.product(range(parts), repeat=2):
                c0 = (lo0 + (hi0 - lo0) * i / parts, lo0 + (hi0 - lo0) * (i + 1) / parts)
                c1 = (lo1 + (hi1 - lo1) * j / parts, lo1 + (hi1 - lo1) * (j + 1) / parts)
                rates.append(best_rate([loop(a, b, v) for a in c0 for b in c1]))
            print(f"v = {v:2d} m/s, {parts}x{parts} cells: worst cell {max(rates):.4f}, best {min(rates):.4f}")
        corner = max(abs(np.linalg.eigvals(loop(2.5, 15.0, v))))
        nominal = max(abs(np.linalg.eigvals(loop(5.0, 10.0, v))))
        box = max(abs(np.linalg.eigvals(abs(loop(5.0, 10.0, v)))))
        print(f"  one θ: spectral radius {corner:.4f} at (2.5, 15), {nominal:.4f} at (5, 10); box growth at (5, 10) {box:.4f}")


if __name__ == "__main__":
    main()
