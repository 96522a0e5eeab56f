//! highway-env's LPV interval predictor ("predictor" mode: highway-env
//! `vehicle/uncertainty/prediction.py`, `IntervalVehicle.predictor_init` / `predictor_step`,
//! and `vehicle/uncertainty/interval.py`, `LPV`), for the
//! compatibility mode: a longitudinal LPV on `[s, s_front, v, v_front]` and a lateral LPV on
//! `[r, Δψ]`, created at the first step from the current interval and stepped with explicit
//! Euler in plain arithmetic.
//!
//! Only the `Σ p(ΔA_j)` and `Σ n(ΔA_j)` of the polytope enter either stepping rule, so only
//! those are kept. Frames: a Metzler `A0` is stepped in centred coordinates (`x − c`) with the
//! interval predictor; a non-Metzler `A0` without a transform and without centring, with the
//! naive predictor (highway-env also does this when the eigenvalues are complex, which is
//! always the case for the lateral LPV with the reference boxes). highway-env's eigenvector
//! transform for a non-Metzler `A0` with real eigenvalues, and the re-expression of the boxes
//! after a target-lane change, are **not** implemented (the LPV is rebuilt instead); no
//! recording exercises either.

use interval::{n, p};

use super::StateBounds;
use super::compat::absolute_to_local;
use crate::lane::Lane;
use crate::profile::ParamBox;
use crate::vehicle::Vehicle;

type Mat<const N: usize> = [[f64; N]; N];

/// One LPV system `ẋ = (A0 + ΔA)(x − c) + u + d·ω` with its interval state.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lpv<const N: usize> {
    lo: [f64; N],
    hi: [f64; N],
    a0: Mat<N>,
    dap: Mat<N>,
    dan: Mat<N>,
    u: [f64; N],
    d: [f64; N],
    omega: [f64; 2],
    center: [f64; N],
    metzler: bool,
}

/// `A + Σ θ_k φ_k` over the parameter box: `A(mean θ)`, `Σ p(A(vertex) − A0)` and
/// `Σ n(A(vertex) − A0)` over the distinct vertex deviations (binary-counter order, parameter 0
/// slowest, duplicates removed as highway-env does).
fn polytope<const N: usize, const P: usize>(
    a: &Mat<N>,
    phi: &[Mat<N>; P],
    lo: [f64; P],
    hi: [f64; P],
) -> (Mat<N>, Mat<N>, Mat<N>) {
    let f = |theta: [f64; P]| {
        let mut m = *a;
        for (k, ph) in phi.iter().enumerate() {
            for r in 0..N {
                for c in 0..N {
                    m[r][c] += ph[r][c] * theta[k];
                }
            }
        }
        m
    };
    let mut mean = [0.0; P];
    for k in 0..P {
        mean[k] = (lo[k] + hi[k]) / 2.0;
    }
    let a0 = f(mean);
    let mut seen: Vec<Mat<N>> = Vec::with_capacity(1 << P);
    let (mut dap, mut dan) = ([[0.0; N]; N], [[0.0; N]; N]);
    for id in 0..(1usize << P) {
        let mut theta = [0.0; P];
        for k in 0..P {
            theta[k] = if id >> (P - 1 - k) & 1 == 1 { hi[k] } else { lo[k] };
        }
        let fv = f(theta);
        let mut da = [[0.0; N]; N];
        for r in 0..N {
            for c in 0..N {
                da[r][c] = fv[r][c] - a0[r][c];
            }
        }
        let bits = |m: &Mat<N>| m.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        if seen.iter().any(|s| bits(s) == bits(&da)) {
            continue;
        }
        seen.push(da);
        for r in 0..N {
            for c in 0..N {
                dap[r][c] += p(da[r][c]);
                dan[r][c] += n(da[r][c]);
            }
        }
    }
    (a0, dap, dan)
}

fn is_metzler<const N: usize>(m: &Mat<N>) -> bool {
    (0..N).all(|r| (0..N).all(|c| r == c || m[r][c] >= -1e-9))
}

fn mat_vec<const N: usize>(m: &Mat<N>, x: &[f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, row) in out.iter_mut().zip(m) {
        *o = row.iter().zip(x).fold(0.0, |acc, (a, b)| acc + a * b);
    }
    out
}

impl<const N: usize> Lpv<N> {
    #[allow(clippy::too_many_arguments)]
    fn new(
        x0: [f64; N],
        (a0, dap, dan): (Mat<N>, Mat<N>, Mat<N>),
        u: [f64; N],
        d: [f64; N],
        omega: [f64; 2],
        center: [f64; N],
    ) -> Self {
        let metzler = is_metzler(&a0);
        let mut x = x0;
        if metzler {
            for k in 0..N {
                x[k] -= center[k];
            }
        }
        Self { lo: x, hi: x, a0, dap, dan, u, d, omega, center, metzler }
    }

    fn step(&mut self, dt: f64) {
        let (xm, xx) = (self.lo, self.hi);
        let (om, oo) = (self.omega[0], self.omega[1]);
        let (mut dlo, mut dhi) = ([0.0; N], [0.0; N]);
        if self.metzler {
            let map = |f: fn(f64) -> f64, x: &[f64; N]| x.map(f);
            let (a_lo, a_hi) = (mat_vec(&self.a0, &xm), mat_vec(&self.a0, &xx));
            let (pn_lo, pn_hi) =
                (mat_vec(&self.dap, &map(n, &xm)), mat_vec(&self.dap, &map(p, &xx)));
            let (nn_lo, nn_hi) =
                (mat_vec(&self.dan, &map(p, &xx)), mat_vec(&self.dan, &map(n, &xm)));
            for k in 0..N {
                let (pd, nd) = (p(self.d[k]), n(self.d[k]));
                dlo[k] = a_lo[k] - pn_lo[k] - nn_lo[k] + pd * om - nd * oo + self.u[k];
                dhi[k] = a_hi[k] + pn_hi[k] + nn_hi[k] + pd * oo - nd * om + self.u[k];
            }
        } else {
            for k in 0..N {
                let (mut lo, mut hi) = (0.0, 0.0);
                let (mut t1, mut t2, mut t3, mut t4) = (0.0, 0.0, 0.0, 0.0);
                let (mut h1, mut h2, mut h3, mut h4) = (0.0, 0.0, 0.0, 0.0);
                for c in 0..N {
                    let al = self.a0[k][c] - self.dan[k][c];
                    let ah = self.a0[k][c] + self.dap[k][c];
                    t1 += p(al) * p(xm[c]);
                    t2 += p(ah) * n(xm[c]);
                    t3 += n(al) * p(xx[c]);
                    t4 += n(ah) * n(xx[c]);
                    h1 += p(ah) * p(xx[c]);
                    h2 += p(al) * n(xx[c]);
                    h3 += n(ah) * p(xm[c]);
                    h4 += n(al) * n(xm[c]);
                }
                lo += t1 - t2 - t3 + t4;
                hi += h1 - h2 - h3 + h4;
                let (pd, nd) = (p(self.d[k]), n(self.d[k]));
                let w_lo = pd * p(om) - pd * n(om) - nd * p(oo) + nd * n(oo);
                let w_hi = pd * p(oo) - pd * n(oo) - nd * p(om) + nd * n(om);
                dlo[k] = lo + w_lo + self.u[k];
                dhi[k] = hi + w_hi + self.u[k];
            }
        }
        for k in 0..N {
            self.lo[k] = xm[k] + dlo[k] * dt;
            self.hi[k] = xx[k] + dhi[k] * dt;
        }
    }

    /// The interval state in the original coordinates.
    fn bounds(&self) -> ([f64; N], [f64; N]) {
        if self.metzler {
            let mut lo = self.lo;
            let mut hi = self.hi;
            for k in 0..N {
                lo[k] += self.center[k];
                hi[k] += self.center[k];
            }
            (lo, hi)
        } else {
            (self.lo, self.hi)
        }
    }
}

/// The two LPVs of one interval vehicle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LpvPair {
    longitudinal: Lpv<4>,
    lateral: Lpv<2>,
    target: crate::network::LaneIndex,
}

/// What `predictor_init` reads.
pub(crate) struct LpvInputs<'a> {
    pub(crate) nominal: &'a Vehicle,
    pub(crate) lane: &'a Lane,
    pub(crate) target: &'a Lane,
    /// The front vehicle's bounds and nominal speed, if any.
    pub(crate) front: Option<(StateBounds, f64)>,
    pub(crate) theta: &'a ParamBox,
}

impl LpvPair {
    /// `predictor_init`: both LPVs from the current bounds.
    pub(crate) fn new(b: &StateBounds, input: &LpvInputs<'_>) -> Self {
        let v = input.nominal;
        let p = &v.params;
        let (s, r) = absolute_to_local(b, input.target);
        let psi_lo = b.heading[0] - input.lane.heading_at((s[0] + s[1]) / 2.0);
        let (f_pos, f_vel) = match &input.front {
            Some((f, _)) => (absolute_to_local(f, input.target).0[0], f.speed[0]),
            None => (0.0, 0.0),
        };
        let vt = v.target_speed;
        let a = [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0; 4], [0.0; 4]];
        let mut phi0 = [[0.0; 4]; 4];
        phi0[2][2] = -1.0;
        phi0[3][3] = -1.0;
        let mut phi1 = [[0.0; 4]; 4];
        if input.front.is_some_and(|(_, speed)| v.speed >= speed) {
            phi1[2][2] = -1.0;
            phi1[2][3] = 1.0;
        }
        // φ2 is only active when the gap exactly equals d0 + T·v: treated as never.
        let phi2 = [[0.0; 4]; 4];
        let th = input.theta;
        let longitudinal = Lpv::new(
            [s[0], f_pos, b.speed[0], f_vel],
            polytope(&a, &[phi0, phi1, phi2], th.lo.theta_a, th.hi.theta_a),
            [vt, vt, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [-1.0, 1.0],
            [-p.distance_wanted - vt * p.time_wanted, 0.0, vt, vt],
        );
        let a = [[0.0, 1.0], [0.0, 0.0]];
        let lateral = Lpv::new(
            [r[0], psi_lo],
            polytope(
                &a,
                &[[[0.0, 0.0], [0.0, -1.0]], [[0.0, 0.0], [-1.0, 0.0]]],
                th.lo.theta_b,
                th.hi.theta_b,
            ),
            [0.0, 0.0],
            [1.0, 0.0],
            [-0.5, 0.5],
            [0.0, 0.0],
        );
        Self { longitudinal, lateral, target: v.target_lane }
    }

    /// The target lane the LPVs were built on.
    pub(crate) fn target(&self) -> crate::network::LaneIndex {
        self.target
    }

    /// `predictor_step` after the initialisation: step both LPVs and read the bounds back.
    pub(crate) fn step(&mut self, dt: f64, target: &Lane) -> StateBounds {
        self.longitudinal.step(dt);
        self.lateral.step(dt);
        let (llo, lhi) = self.longitudinal.bounds();
        let (tlo, thi) = self.lateral.bounds();
        let mut x = [f64::INFINITY, f64::NEG_INFINITY];
        let mut y = x;
        for (s, r) in [(llo[0], tlo[0]), (llo[0], thi[0]), (lhi[0], tlo[0]), (lhi[0], thi[0])] {
            let q = target.position(s, r);
            x = [x[0].min(q.x), x[1].max(q.x)];
            y = [y[0].min(q.y), y[1].max(q.y)];
        }
        StateBounds { x, y, heading: [tlo[1], thi[1]], speed: [llo[2], lhi[2]] }
    }
}
