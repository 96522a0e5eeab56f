//! Properties of interval vectors: point-matrix × interval-vector, dot products, hull,
//! intersection, arithmetic and glam conversions. Dyadic data (small multiples of powers of
//! two) make every product and sum exact in `f64`, so the exact values serve as the oracle.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use glam::{DMat4, DVec2, DVec4};
use interval::{
    Interval, IntervalError, IntervalVec, IntervalVec2, IntervalVec4, PointMatrix, dot,
};
use proptest::prelude::*;

use crate::containment::CASES;
use crate::strategies::{contains_exact, contains_product, interval_and_point, two_sum};

/// A dyadic box component `[j/16, (j + w)/16]` and a dyadic point `lo + i·(hi − lo)/16` in it.
fn dyadic_component() -> impl Strategy<Value = (f64, f64, f64)> {
    (-256i32..256, 0i32..64, 0i32..=16).prop_map(|(j, w, i)| {
        let lo = f64::from(j) / 16.0;
        let hi = f64::from(j + w) / 16.0;
        (lo, hi, lo + f64::from(i) * (hi - lo) / 16.0)
    })
}

fn dyadic_box() -> impl Strategy<Value = (IntervalVec4, [f64; 4])> {
    proptest::array::uniform4(dyadic_component()).prop_map(|c| {
        let x = IntervalVec::new(c.map(|t| t.0), c.map(|t| t.1)).expect("valid box");
        (x, c.map(|t| t.2))
    })
}

fn dyadic_matrix() -> impl Strategy<Value = [[f64; 4]; 4]> {
    proptest::array::uniform4(proptest::array::uniform4(
        (-64i32..=64).prop_map(|k| f64::from(k) / 8.0),
    ))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CASES))]

    #[test]
    fn mat_vec_contains_and_is_tight_on_exact_data(a in dyadic_matrix(), (x, p) in dyadic_box()) {
        let m = PointMatrix::from_rows(a).expect("finite");
        let y = m.mul_vec(&x);
        for i in 0..4 {
            // All values are exact: the image of p and the exact row bounds.
            let image: f64 = (0..4).map(|j| a[i][j] * p[j]).sum();
            let lo: f64 = (0..4).map(|j| (a[i][j] * x.lo()[j]).min(a[i][j] * x.hi()[j])).sum();
            let hi: f64 = (0..4).map(|j| (a[i][j] * x.lo()[j]).max(a[i][j] * x.hi()[j])).sum();
            prop_assert!(y.lo()[i] <= image && image <= y.hi()[i]);
            prop_assert!(y.lo()[i] <= lo && hi <= y.hi()[i]);
            // Outward rounding costs at most a few ulps at these magnitudes.
            prop_assert!(lo - y.lo()[i] <= 1e-12 && y.hi()[i] - hi <= 1e-12);
        }
        prop_assert_eq!(y, &m * &x);
    }

    #[test]
    fn mat_vec_contains_on_general_data(
        a in proptest::array::uniform4(proptest::array::uniform4(-1e3..1e3f64)),
        comps in proptest::array::uniform4(interval_and_point()),
    ) {
        // Random finite data: the round-to-nearest image must lie inside (a necessary check).
        let x = IntervalVec::from_intervals(comps.map(|c| c.0));
        let p = comps.map(|c| c.1);
        let y = PointMatrix::from_rows(a).expect("finite").mul_vec(&x);
        for i in 0..4 {
            let image: f64 = (0..4).map(|j| a[i][j] * p[j]).sum();
            if image.is_finite() {
                prop_assert!(y.lo()[i] <= image && image <= y.hi()[i], "row {i}: {image} outside");
            }
        }
    }

    #[test]
    fn dot_contains_on_exact_data((x, p) in dyadic_box(), (y, q) in dyadic_box()) {
        let exact: f64 = (0..4).map(|i| p[i] * q[i]).sum();
        let d = x.dot(&y);
        prop_assert!(d.contains(exact), "{d} misses {exact}");
        prop_assert_eq!(d, dot(&x.to_intervals(), &y.to_intervals()));
    }

    #[test]
    fn dot_of_two_terms_contains((a, x) in interval_and_point(), (b, y) in interval_and_point()) {
        // A single term is exactly the tight product.
        prop_assert!(contains_product(dot(&[a], &[b]), x, y));
        prop_assert_eq!(dot(&[a], &[b]), a * b);
    }

    #[test]
    fn vector_add_sub_hull_intersect((x, p) in dyadic_box(), (y, q) in dyadic_box()) {
        let s = x + y;
        let d = x - y;
        let h = x.hull(&y);
        for i in 0..4 {
            let (t, e) = two_sum(p[i], q[i]);
            prop_assert!(contains_exact(s.get(i).expect("in range"), t, e));
            let (t, e) = two_sum(p[i], -q[i]);
            prop_assert!(contains_exact(d.get(i).expect("in range"), t, e));
        }
        prop_assert!(h.contains(&p) && h.contains(&q) && h.contains_box(&x) && h.contains_box(&y));
        match x.intersect(&y) {
            Some(i) => prop_assert!(x.contains_box(&i) && y.contains_box(&i) && (i.contains(&p) == y.contains(&p))),
            None => prop_assert!(!y.contains(&p) && !x.contains(&q)),
        }
        prop_assert!((-x).contains(&p.map(|v| -v)));
        prop_assert!((x * 0.5).contains(&p.map(|v| v * 0.5)));
        prop_assert!(x.inflate(0.25).expect("valid radius").contains_box(&x));
        prop_assert!(x.pos_part().contains(&p.map(interval::p)));
        prop_assert!(x.neg_part().contains(&p.map(interval::n)));
    }
}

#[test]
fn glam_conversions_round_trip() -> Result<(), IntervalError> {
    let b = IntervalVec2::from_corners(DVec2::new(-1.0, 2.0), DVec2::new(3.0, 2.5))?;
    assert_eq!(b.corners(), (DVec2::new(-1.0, 2.0), DVec2::new(3.0, 2.5)));
    assert_eq!((b.lo_corner(), b.hi_corner()), b.corners());
    assert_eq!(b.get(1), Some(Interval::new(2.0, 2.5)?));
    assert_eq!(b.get(2), None);
    assert_eq!(
        IntervalVec2::from_corners(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)),
        Err(IntervalError::InvalidComponent { index: 0, lo: 1.0, hi: 0.0 })
    );
    let p = IntervalVec4::try_from(DVec4::new(1.0, 2.0, 3.0, 4.0))?;
    assert_eq!(p.lo(), p.hi());
    assert!(matches!(
        IntervalVec4::try_from(DVec4::new(1.0, f64::NAN, 3.0, 4.0)),
        Err(IntervalError::InvalidComponent { index: 1, .. })
    ));
    // glam matrices are column-major; PointMatrix is row-major.
    let m = PointMatrix::try_from(DMat4::from_cols_array_2d(&[
        [1.0, 0.0, 0.0, 0.0],
        [2.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]))?;
    assert_eq!(m.rows()[0], [1.0, 2.0, 0.0, 0.0]);
    let y = m.mul_vec(&p);
    assert!(y.get(0).is_some_and(|c| c.contains(5.0)));
    let mut q = p;
    q.set(3, Interval::new(-1.0, 1.0)?)?;
    assert_eq!(q.get(3), Some(Interval::new(-1.0, 1.0)?));
    assert_eq!(q.set(4, Interval::ZERO), Err(IntervalError::IndexOutOfBounds { index: 4, len: 4 }));
    assert_eq!(
        PointMatrix::from_rows([[1.0, f64::INFINITY]]),
        Err(IntervalError::NonFiniteMatrixEntry { row: 0, col: 1, value: f64::INFINITY })
    );
    Ok(())
}
