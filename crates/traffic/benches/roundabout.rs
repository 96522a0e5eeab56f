//! Criterion benchmarks of the roundabout (filled in below).
fn main() {}
