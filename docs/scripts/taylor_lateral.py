"""Which set representation keeps the 2018 lane-keeping loop tight: box, zonotope (affine
form in θ), or Taylor models in θ of order 2–6 with an interval remainder.

The loop is the one of lyapunov_tube.py: the linear vehicle's lateral state (r, e) (lateral
offset, heading error) linearised at 15 Hz around a straight lane,
    r' = r + v·dt·e,   e' = e + dt·(−θ_b0·e − θ_b1·r/v),
with θ_b in the paper's 2018 box [2.5, 7.5] × [5, 15] (or one cell of a split of it), from an
exact initial state. The true reachable set at frame k is the image of the θ box under the
polynomial map θ ↦ A(θ)^k x0 (degree k in θ); its hull is estimated on a 41 × 41 grid of θ
(the map is smooth: the grid hull is within a fraction of a percent of the true one).

* box: interval arithmetic, x ← A([θ]) x, written so that each state occurs once
  (e' = (1 − dt·θ_b0)·e − (dt/v)·θ_b1·r), i.e. without the dependency problem;
* Taylor model of order d: x = p(u) + R with p a polynomial of degree ≤ d in u ∈ [−1, 1]²
  (θ = c + h·u) and R a box; A(θ)·p is computed exactly and the terms of degree > d are bounded
  by |coefficient| and moved into R, which goes through A([θ]) as a box. Order 1 is the affine
  form (a zonotope whose only generators are θ's, plus the box remainder).

Run: python3 docs/scripts/taylor_lateral.py (needs numpy). Figures: docs/benchmarks.md.
"""

import itertools

import numpy as np

DT = 1 / 15
FRAMES = (15, 30, 45)  # 1, 2, 3 s


def iv_mul(a, b):
    """Interval product of [a0, a1]·[b0, b1]."""
    p = [a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]]
    return np.array([min(p), max(p)])


def box_run(lo, hi, v, x0, frames):
    """Interval arithmetic on the loop: widths of r at the given frames."""
    t0, t1 = np.array([lo[0], hi[0]]), np.array([lo[1], hi[1]])
    r, e = np.array([x0[0]] * 2), np.array([x0[1]] * 2)
    out = {}
    damp = np.array([1.0 - DT * hi[0], 1.0 - DT * lo[0]])  # 1 − dt·θ_b0: e occurs once
    for k in range(1, max(frames) + 1):
        r_new = r + v * DT * e
        q = iv_mul(t1, r) * (DT / v)
        e_new = iv_mul(damp, e) - q[::-1]
        r, e = r_new, e_new
        if k in frames:
            out[k] = r[1] - r[0]
        if r[1] - r[0] > 1e6:
            out.update({f: np.inf for f in frames if f >= k})
            break
    return out


class TM:
    """A Taylor model in u ∈ [−1, 1]²: coefficients {(i, j): c} of u0^i u1^j, degree ≤ d,
    plus a remainder interval [lo, hi]."""

    def __init__(self, coeffs, rem, d):
        self.c, self.rem, self.d = coeffs, rem, d

    @staticmethod
    def const(x, d):
        return TM({(0, 0): x}, np.zeros(2), d)

    def bound(self):
        m = self.c.get((0, 0), 0.0)
        s = sum(abs(c) for k, c in self.c.items() if k != (0, 0))
        return np.array([m - s, m + s]) + self.rem

    def add(self, o, a=1.0, b=1.0):
        c = dict()
        for k, x in self.c.items():
            c[k] = c.get(k, 0.0) + a * x
        for k, x in o.c.items():
            c[k] = c.get(k, 0.0) + b * x
        rem = sorted([a * self.rem[0], a * self.rem[1]]) if a >= 0 else sorted([a * self.rem[1], a * self.rem[0]])
        rem2 = sorted([b * o.rem[0], b * o.rem[1]])
        return TM(c, np.array(rem) + np.array(rem2), self.d)

    def mul_theta(self, cen, half, var, theta_iv):
        """(cen + half·u_var) · self, truncating degree > d into the remainder; the remainder
        is multiplied by the interval θ."""
        c = {}
        spill = 0.0
        for (i, j), x in self.c.items():
            c[(i, j)] = c.get((i, j), 0.0) + cen * x
            k = (i + 1, j) if var == 0 else (i, j + 1)
            if k[0] + k[1] <= self.d:
                c[k] = c.get(k, 0.0) + half * x
            else:
                spill += abs(half * x)
        rem = iv_mul(theta_iv, self.rem) + np.array([-spill, spill])
        return TM(c, rem, self.d)


def tm_run(lo, hi, v, x0, frames, d):
    cen = [(lo[i] + hi[i]) / 2 for i in range(2)]
    half = [(hi[i] - lo[i]) / 2 for i in range(2)]
    ivs = [np.array([lo[i], hi[i]]) for i in range(2)]
    r, e = TM.const(x0[0], d), TM.const(x0[1], d)
    out = {}
    for k in range(1, max(frames) + 1):
        r_new = r.add(e, 1.0, v * DT)
        # e' = (1 − dt·θ_b0)·e − (dt/v)·θ_b1·r, each state once (no dependency problem).
        damp = np.array([1.0 - DT * ivs[0][1], 1.0 - DT * ivs[0][0]])
        te = e.mul_theta(1.0 - DT * cen[0], -DT * half[0], 0, damp)
        tr = r.mul_theta(cen[1], half[1], 1, ivs[1])
        e_new = te.add(tr, 1.0, -DT / v)
        r, e = r_new, e_new
        if k in frames:
            b = r.bound()
            out[k] = b[1] - b[0]
    return out


def reduce(g, keep=12):
    """Girard's order reduction: the smallest generators (by 1-norm minus ∞-norm) are boxed."""
    if g.shape[1] <= keep + 2:
        return g
    order = np.argsort(np.abs(g).sum(axis=0) - np.abs(g).max(axis=0))
    small, big = g[:, order[: g.shape[1] - keep]], g[:, order[g.shape[1] - keep :]]
    return np.hstack([big, np.diag(np.abs(small).sum(axis=1))])


def tmz_run(lo, hi, v, x0, frames, d):
    """Taylor model of order d in u whose remainder is a zonotope (generators G) instead of a
    box: the loop's linear map acts on the generators exactly, only the θ-spread acting on
    them (second order) and the truncated terms become new generators."""
    cen = np.array([(lo[i] + hi[i]) / 2 for i in range(2)])
    half = np.array([(hi[i] - lo[i]) / 2 for i in range(2)])
    a0 = np.array([[1.0, v * DT], [-cen[1] * DT / v, 1.0 - cen[0] * DT]])
    a1 = np.array([[0.0, 0.0], [0.0, -DT * half[0]]])  # coefficient of u0
    a2 = np.array([[0.0, 0.0], [-DT * half[1] / v, 0.0]])  # coefficient of u1
    p = {(0, 0): np.array(x0, dtype=float)}
    g = np.zeros((2, 0))
    out = {}
    for k in range(1, max(frames) + 1):
        q, spill = {}, np.zeros(2)
        for (i, j), c in p.items():
            for key, m in (((i, j), a0), ((i + 1, j), a1), ((i, j + 1), a2)):
                t = m @ c
                if key[0] + key[1] <= d:
                    q[key] = q.get(key, 0.0) + t
                else:
                    spill += np.abs(t)
        cross = np.abs(a1 @ g).sum(axis=1) + np.abs(a2 @ g).sum(axis=1)
        g = np.hstack([a0 @ g, np.diag(spill + cross)])
        g = reduce(g[:, np.abs(g).sum(axis=0) > 0])
        p = q
        if k in frames:
            mono = sum(np.abs(c) for key, c in p.items() if key != (0, 0))
            out[k] = 2 * (mono[0] + np.abs(g[0]).sum())
    return out


def sampled(lo, hi, v, x0, frames, n=41):
    rs = {k: [] for k in frames}
    for t0, t1 in itertools.product(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)):
        a = np.array([[1.0, v * DT], [-t1 * DT / v, 1.0 - t0 * DT]])
        x = np.array(x0, dtype=float)
        for k in range(1, max(frames) + 1):
            x = a @ x
            if k in rs:
                rs[k].append(x[0])
    return {k: max(r) - min(r) for k, r in rs.items()}


def main():
    x0 = (0.5, 0.05)  # 0.5 m off the lane centre, heading error 0.05 rad
    full = ((2.5, 5.0), (7.5, 15.0))
    cells = {"full box": [full]}
    for parts in (2, 4):
        cs = []
        for i, j in itertools.product(range(parts), repeat=2):
            lo = (2.5 + 5.0 * i / parts, 5.0 + 10.0 * j / parts)
            hi = (2.5 + 5.0 * (i + 1) / parts, 5.0 + 10.0 * (j + 1) / parts)
            cs.append((lo, hi))
        cells[f"{parts}x{parts} cells (worst cell)"] = cs
    print("r width ratio to the sampled hull at 1 / 2 / 3 s (2018 lateral loop, x0 = (0.5 m, 0.05 rad))")
    for v in (8.0, 16.0):
        for name, cs in cells.items():
            rows = {}
            for lo, hi in cs:
                s = sampled(lo, hi, v, x0, FRAMES)
                methods = {"box": box_run(lo, hi, v, x0, FRAMES)}
                for d in (1, 2, 4, 6):
                    methods[f"TM{d}"] = tm_run(lo, hi, v, x0, FRAMES, d)
                for d in (1, 2, 4):
                    methods[f"TMZ{d}"] = tmz_run(lo, hi, v, x0, FRAMES, d)
                for m, w in methods.items():
                    ratios = [w[k] / max(s[k], 1e-12) for k in FRAMES]
                    rows[m] = [max(a, b) for a, b in zip(rows.get(m, [0, 0, 0]), ratios)]
            line = "  ".join(f"{m} {'/'.join(f'{x:.3g}' for x in r)}" for m, r in rows.items())
            print(f"v = {v:4.1f}, {name:26s} {line}")


if __name__ == "__main__":
    main()
