//! Sound interval arithmetic over `f64` (work in progress: see issue 2).
