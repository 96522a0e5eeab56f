//! Containment properties: for random intervals and random points inside them, the exact value
//! of the point function lies in the interval result (10 000 cases per operator).

use std::f64::consts::FRAC_PI_2;

use interval::{Interval, IntervalError, LIBM_ULPS};
use proptest::prelude::*;

use crate::strategies::{
    bounded_interval, contains_exact, contains_neighbourhood, contains_product, contains_quotient,
    contains_sqrt, finite_bound, interval, interval_and_point, two_sum, unit_interval_and_point,
};

/// Cases per operator property.
pub(crate) const CASES: u32 = 10_000;

const HALF_PI_HI: f64 = 1.570_796_326_794_896_8;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CASES))]

    #[test]
    fn add_contains((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        let (s, e) = two_sum(x, y);
        prop_assert!(contains_exact(a + b, s, e), "{a} + {b} misses {x} + {y}");
    }

    #[test]
    fn sub_contains((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        let (s, e) = two_sum(x, -y);
        prop_assert!(contains_exact(a - b, s, e), "{a} - {b} misses {x} - {y}");
    }

    #[test]
    fn mul_contains((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        let r = a * b;
        prop_assert!(contains_product(r, x, y), "{a} * {b} = {r} misses {x} * {y}");
        prop_assert_eq!(r, b * a);
    }

    #[test]
    fn div_contains((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        match a / b {
            Ok(r) => prop_assert!(contains_quotient(r, x, y), "{a} / {b} = {r} misses {x} / {y}"),
            Err(e) => {
                prop_assert!(b.contains(0.0));
                prop_assert_eq!(e, IntervalError::DivisionByZero { divisor: b });
            }
        }
    }

    #[test]
    fn recip_contains((a, x) in interval_and_point()) {
        match a.recip() {
            Ok(r) => prop_assert!(contains_quotient(r, 1.0, x), "1 / {a} = {r} misses 1 / {x}"),
            Err(e) => {
                prop_assert!(a.contains(0.0));
                prop_assert_eq!(e, IntervalError::DivisionByZero { divisor: a });
            }
        }
    }

    #[test]
    fn neg_and_abs_contain((a, x) in interval_and_point()) {
        prop_assert!((-a).contains(-x));
        prop_assert!(a.abs().contains(x.abs()));
        prop_assert_eq!(-(-a), a);
    }

    #[test]
    fn scalar_ops_contain((a, x) in interval_and_point(), s in finite_bound()) {
        prop_assert!(contains_product(a * s, x, s), "{a} * {s} misses {x} * {s}");
        prop_assert!(contains_product(s * a, x, s));
        let (t, e) = two_sum(x, s);
        prop_assert!(contains_exact(a + s, t, e), "{a} + {s} misses {x} + {s}");
        let (t, e) = two_sum(s, -x);
        prop_assert!(contains_exact(s - a, t, e), "{s} - {a} misses {s} - {x}");
        let point = Interval::point(s).expect("finite");
        if s != 0.0 {
            let r = (a / s).expect("non-zero finite divisor");
            prop_assert!(contains_quotient(r, x, s), "{a} / {s} misses {x} / {s}");
            // The scalar fast path is the general quotient by [s, s], bound for bound.
            prop_assert_eq!(Some(r), (a / point).ok());
        }
        if !a.contains(0.0) {
            let r = (s / a).expect("divisor without 0");
            prop_assert!(contains_quotient(r, s, x), "{s} / {a} misses {s} / {x}");
            prop_assert_eq!(Some(r), (point / a).ok());
        } else {
            prop_assert_eq!(s / a, Err(interval::IntervalError::DivisionByZero { divisor: a }));
        }
    }

    #[test]
    fn sqr_contains((a, x) in interval_and_point()) {
        let r = a.sqr();
        // sqr clamps its lower bound at 0, so near underflow the neighbourhood is clamped too.
        let ok = if x * x < 1e-280 {
            contains_neighbourhood(r, x * x, 0.0, f64::INFINITY)
        } else {
            contains_product(r, x, x)
        };
        prop_assert!(ok, "sqr {a} = {r} misses {x}^2");
        prop_assert!(r.lo() >= 0.0);
        prop_assert!(r.is_subset(a * a));
    }

    #[test]
    fn sqrt_contains((a, x) in interval_and_point()) {
        let (a, x) = (a.abs(), x.abs());
        let r = a.sqrt().expect("non-negative argument");
        prop_assert!(contains_sqrt(r, x), "sqrt {a} = {r} misses sqrt {x}");
    }

    #[test]
    fn min_max_parts_clamp_contain(
        (a, x) in interval_and_point(),
        (b, y) in interval_and_point(),
        c in bounded_interval(),
    ) {
        prop_assert!(a.min(b).contains(x.min(y)));
        prop_assert!(a.max(b).contains(x.max(y)));
        prop_assert!(a.pos_part().contains(interval::p(x)));
        prop_assert!(a.neg_part().contains(interval::n(x)));
        prop_assert!(a.neg_part().lo() >= 0.0);
        prop_assert!(a.clamp(c).contains(x.clamp(c.lo(), c.hi())));
    }

    #[test]
    fn sin_contains((a, x) in interval_and_point()) {
        let r = a.sin();
        prop_assert!(contains_neighbourhood(r, x.sin(), -1.0, 1.0), "sin {a} = {r} misses sin {x}");
        prop_assert!(r.is_subset(Interval::UNIT));
    }

    #[test]
    fn cos_contains((a, x) in interval_and_point()) {
        let r = a.cos();
        prop_assert!(contains_neighbourhood(r, x.cos(), -1.0, 1.0), "cos {a} = {r} misses cos {x}");
        prop_assert!(r.is_subset(Interval::UNIT));
    }

    #[test]
    fn sin_cos_is_sin_and_cos((a, x) in interval_and_point()) {
        let (s, c) = a.sin_cos();
        prop_assert_eq!((s, c), (a.sin(), a.cos()), "{}", a);
        prop_assert!(contains_neighbourhood(s, x.sin(), -1.0, 1.0), "sin_cos {a}: {s} misses sin {x}");
        prop_assert!(contains_neighbourhood(c, x.cos(), -1.0, 1.0), "sin_cos {a}: {c} misses cos {x}");
    }

    #[test]
    fn tan_contains_or_rejects_a_pole(
        k in -1000i32..1000,
        u in -FRAC_PI_2..FRAC_PI_2,
        w in 0.0..1.0f64,
        e in -40i32..1,
        t in 0.0..=1.0f64,
    ) {
        // An interval of width up to 1 near a branch centre kπ: most stay inside the branch.
        let lo = f64::from(k) * std::f64::consts::PI + u;
        let a = Interval::new(lo, lo + w * 2f64.powi(e)).expect("valid");
        let x = crate::strategies::point_in(a, t, 4);
        match a.tan() {
            Ok(r) => prop_assert!(
                contains_neighbourhood(r, x.tan(), f64::NEG_INFINITY, f64::INFINITY),
                "tan {a} = {r} misses tan {x}"
            ),
            Err(err) => {
                // Only when an odd multiple of π/2 is (nearly) inside.
                let m = (a.mid() / FRAC_PI_2).round();
                let m = if m.rem_euclid(2.0) == 1.0 { m } else { m + 1.0 };
                let near = |m: f64| {
                    let pole = m * FRAC_PI_2;
                    pole >= a.lo() - 1e-9 * pole.abs() && pole <= a.hi() + 1e-9 * pole.abs()
                };
                prop_assert!(near(m) || near(m - 2.0), "tan {a} rejected: {err}");
                let is_tan_domain_error = matches!(err, IntervalError::OutOfDomain { op: "tan", .. });
                prop_assert!(is_tan_domain_error);
            }
        }
    }

    #[test]
    fn atan_exp_contain((a, x) in interval_and_point()) {
        let r = a.atan();
        prop_assert!(contains_neighbourhood(r, x.atan(), -HALF_PI_HI, HALF_PI_HI), "atan {a} = {r}, x = {x}");
        let r = a.exp();
        prop_assert!(contains_neighbourhood(r, x.exp(), 0.0, f64::INFINITY), "exp {a} = {r}, x = {x}");
    }

    #[test]
    fn asin_acos_contain((a, x) in unit_interval_and_point()) {
        let r = a.asin().expect("inside [-1, 1]");
        prop_assert!(contains_neighbourhood(r, x.asin(), -HALF_PI_HI, HALF_PI_HI), "asin {a} = {r}, x = {x}");
        let r = a.acos().expect("inside [-1, 1]");
        prop_assert!(contains_neighbourhood(r, x.acos(), 0.0, Interval::PI.hi()), "acos {a} = {r}, x = {x}");
    }

    #[test]
    fn monotone_helpers_contain((a, x) in interval_and_point()) {
        let r = a.map_increasing("tanh", Interval::ENTIRE, LIBM_ULPS, f64::tanh).expect("entire domain");
        prop_assert!(contains_neighbourhood(r, x.tanh(), -1.0, 1.0));
        let r = a
            .map_decreasing("exp(-x)", Interval::ENTIRE, LIBM_ULPS, |v| (-v).exp())
            .expect("entire domain");
        prop_assert!(contains_neighbourhood(r, (-x).exp(), 0.0, f64::INFINITY));
    }

    #[test]
    fn paper_product_contains((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        let r = a.paper_product(b);
        prop_assert!(contains_product(r, x, y), "paper {a} x {b} = {r} misses {x} * {y}");
        // Never tighter than the exact hull of the product (the tight product up to rounding).
        let t = a * b;
        prop_assert!(r.lo() <= t.lo().next_up() && r.hi() >= t.hi().next_down());
        if let Ok(raw) = a.paper_product_raw(b) {
            // The raw form agrees with the rounded one up to rounding.
            prop_assert!(r.contains_interval(raw), "raw {raw} outside rounded {r}");
        }
    }

    #[test]
    fn hull_and_intersect_are_exact((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        let h = a.hull(b);
        prop_assert!(h.contains(x) && h.contains(y) && h.contains_interval(a) && h.contains_interval(b));
        prop_assert_eq!((h.lo(), h.hi()), (a.lo().min(b.lo()), a.hi().max(b.hi())));
        match a.intersect(b) {
            Some(i) => {
                prop_assert!(i.is_subset(a) && i.is_subset(b));
                prop_assert_eq!(i.contains(x), b.contains(x));
                prop_assert_eq!(i.contains(y), a.contains(y));
            }
            None => prop_assert!(!b.contains(x) && !a.contains(y) && !a.overlaps(b)),
        }
    }

    #[test]
    fn inflate_contains((a, x) in interval_and_point(), eps in 0.0..1e3f64, s in -1.0..=1.0f64) {
        let r = a.inflate(eps).expect("non-negative radius");
        prop_assert!(r.contains_interval(a));
        let (t, e) = two_sum(x, s * eps);
        prop_assert!(contains_exact(r, t, e), "{a} inflated by {eps} misses {x} + {s}·{eps}");
    }

    #[test]
    fn width_mid_rad_enclose(a in interval()) {
        let (lo, hi) = a.bounds();
        let m = a.mid();
        prop_assert!(a.contains(m));
        let w = a.width();
        if w.is_finite() {
            let (s, e) = two_sum(hi, -lo);
            prop_assert!(w >= s && (w > s || e <= 0.0), "width {w} of {a} below hi - lo");
            let rad = a.rad();
            let (s, e) = two_sum(m, -rad);
            prop_assert!(s < lo || (s == lo && e <= 0.0), "mid - rad above lo for {a}");
            let (s, e) = two_sum(m, rad);
            prop_assert!(s > hi || (s == hi && e >= 0.0), "mid + rad below hi for {a}");
        } else {
            // Infinite only if unbounded or if the exact width exceeds f64::MAX.
            let (s, e) = two_sum(hi, -lo);
            prop_assert!(!a.is_bounded() || s.is_infinite() || (s == f64::MAX && e > 0.0));
        }
        prop_assert!(a.mag() >= a.mig() && a.mig() >= 0.0);
    }
}
