//! Criterion benchmarks of the hot interval operations: `+`, tight `×`, `sin`, `cos`, `recip`,
//! the paper's p/n product, and a 4-component LPV-like Euler step `x ← x + dt·(A x)`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use interval::{Interval, IntervalVec4, PointMatrix};

fn iv(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi).expect("valid benchmark interval")
}

fn scalar_ops(c: &mut Criterion) {
    let a = iv(-1.25, 2.5);
    let b = iv(0.75, 3.0);
    let angle = iv(0.3, 0.9);
    let mut g = c.benchmark_group("interval");
    g.bench_function("add", |bch| bch.iter(|| black_box(a) + black_box(b)));
    g.bench_function("mul_tight", |bch| bch.iter(|| black_box(a) * black_box(b)));
    g.bench_function("mul_paper", |bch| bch.iter(|| black_box(a).paper_product(black_box(b))));
    g.bench_function("recip", |bch| bch.iter(|| black_box(b).recip()));
    g.bench_function("sin", |bch| bch.iter(|| black_box(angle).sin()));
    g.bench_function("cos", |bch| bch.iter(|| black_box(angle).cos()));
    g.bench_function("cos_straddling_0", |bch| bch.iter(|| black_box(iv(-0.2, 0.3)).cos()));
    // Both at once, one quadrant test.
    g.bench_function("sin_cos", |bch| bch.iter(|| black_box(angle).sin_cos()));
    g.finish();
}

fn lpv_step(c: &mut Criterion) {
    let a = PointMatrix::from_rows([
        [-1.0, 0.5, 0.0, 0.1],
        [0.2, -2.0, 0.3, 0.0],
        [0.0, -0.4, -1.5, 0.6],
        [0.1, 0.0, -0.7, -0.9],
    ])
    .expect("finite matrix");
    let x0 = IntervalVec4::new([-1.0, 0.5, -0.2, 2.0], [1.0, 1.5, 0.3, 2.5]).expect("valid box");
    let dt = 0.1;
    c.bench_function("interval/lpv_step_4", |bch| {
        bch.iter(|| {
            let x = black_box(x0);
            x + a.mul_vec(&x) * black_box(dt)
        });
    });
}

criterion_group!(benches, scalar_ops, lpv_step);
criterion_main!(benches);
