//! Sound interval arithmetic over `f64`: every operation returns an interval that contains the
//! exact real result, or an error value; never a bogus interval.
//!
//! # Idea
//!
//! An [`Interval`] `[lo, hi]` stands for every real number between its bounds. Applying a
//! function to intervals gives an interval enclosing all results, so a computation done once in
//! interval arithmetic bounds the same computation for every input in the boxes: this is how
//! the interval predictor bounds all trajectories of an uncertain system at once.
//!
//! ```
//! use interval::{Interval, IntervalError};
//!
//! let v = Interval::new(9.0, 11.0)?;        // speed, m/s
//! let psi = Interval::new(-0.1, 0.1)?;      // heading, rad
//! let dt = 0.1;
//! let dx = dt * (v * psi.cos());             // x-displacement over one step
//! let dy = dt * (v * psi.sin());
//! for (s, h) in [(9.0, -0.1), (11.0, 0.0), (10.0, 0.07)] {
//!     assert!(dx.contains(dt * (s * f64::cos(h))));
//!     assert!(dy.contains(dt * (s * f64::sin(h))));
//! }
//! // Invalid input is an error value, not a silent NaN.
//! assert_eq!(Interval::new(2.0, 1.0), Err(IntervalError::InvalidBounds { lo: 2.0, hi: 1.0 }));
//! assert!(matches!(Interval::new(1.0, f64::NAN), Err(IntervalError::InvalidBounds { .. })));
//! assert!(matches!(v / psi, Err(IntervalError::DivisionByZero { .. })));
//! # Ok::<(), IntervalError>(())
//! ```
//!
//! # Rounding policy
//!
//! Plain `f64` pairs on stable Rust, no rounding-mode switches: each primitive (`+ − × ÷ √`) is
//! computed in round-to-nearest and the bound is moved one floating-point number outwards with
//! [`f64::next_down`] / [`f64::next_up`]. These primitives are correctly rounded, so one step
//! encloses the exact value, including on overflow (`next_down(+inf) = f64::MAX`) and
//! underflow. Compound formulas are widened after **every** primitive. Results are therefore at
//! most one ulp per primitive looser than the tightest possible enclosure. Operations that only
//! select or negate bounds (negation, `abs`, `min`, `max`, hull, intersection, clamp, positive
//! and negative parts) are exact and are not widened; so are multiplication by the scalar 0 (or
//! of `[0, 0]` by a scalar) and addition of the scalar 0, and the lower bounds of `sqr`, `sqrt` and products of
//! non-negative terms are clamped at 0.
//!
//! Elementary functions use the platform libm, which is not correctly rounded: endpoint values
//! of `sin`, `cos`, `tan`, `atan`, `asin`, `acos` and `exp` are widened by
//! [`LIBM_ULPS`]` = 2` ulps in each direction (glibc documents ≤ 1 ulp), then clamped to the
//! function's range. `sin`/`cos` locate their extrema with a quadrant scan against a rigorous
//! enclosure of π (the two doubles around it), so they are sound for **any** input, unlike the
//! paper's rule (see [`Interval::cos`]).
//!
//! # sin and cos: quadrant scan with a rigorous π enclosure
//!
//! The extrema of `cos` are at `m·π/2` for even `m` (`+1` if `m ≡ 0 mod 4`, `−1` if
//! `m ≡ 2 mod 4`), those of `sin` at odd `m` (`+1` if `m ≡ 1`, `−1` if `m ≡ 3`). For every
//! candidate `m` near `[lo, hi]`, `m·π/2` is enclosed in the open interval between `m·π̲/2` and
//! `m·π̄/2` (`π̲`, `π̄` the doubles around π, products rounded exactly in the safe direction), and
//! the bound becomes `±1` whenever that enclosure meets `[lo, hi]`. Otherwise the function is
//! monotone on the interval and the widened endpoint values bound it. This is sound for every
//! input, unlike the paper's rule, which only looks at `0, ±π/2, π`:
//!
//! * unbounded intervals, and intervals of width ≥ 2π, give `[−1, 1]`;
//! * point intervals are evaluated directly at any magnitude (a double is never a non-zero
//!   multiple of π/2);
//! * other intervals with `max(|lo|, |hi|) > 2^48` ([`REDUCTION_LIMIT`]) give `[−1, 1]`: the
//!   candidate-`m` computation is only proved accurate below that.
//!
//! `tan` uses the same scan to reject intervals that contain a pole.
//!
//! # Soundness guarantees and domain
//!
//! * Bounds may be infinite (half-lines, the entire line), so overflow is represented soundly;
//!   NaN bounds and the empty set never appear as intervals. Empty intersections are `None`;
//!   division by an interval containing 0, `sqrt` of negative numbers, `asin` outside
//!   `[−1, 1]`, `tan` across a pole, … are [`IntervalError`]s.
//! * Products use the interval convention `0 · ∞ = 0`.
//! * Mixed `Interval ∘ f64` operators treat the scalar as a point; a NaN or infinite scalar is
//!   not a real number and gives [`Interval::ENTIRE`] (division returns an error instead).
//! * The libm assumption: the platform's `sin`, `cos`, `tan`, `atan`, `asin`, `acos`, `exp` are
//!   within 2 ulps of the exact value (glibc: ≤ 1 ulp).
//!
//! # The paper's helpers
//!
//! [`p`] and [`n`] are the positive and negative parts of the 2018 paper's appendix, and
//! [`Interval::paper_product`] / [`Interval::paper_product_raw`] its p/n product, kept beside
//! the tight product so that the predictor can reproduce the reference simulator. `n` is read as
//! `max(−x, 0)`; the paper's text ("projection onto ℝ⁻") would make the formula wrong (see
//! [`n`]).
//!
//! # Vectors
//!
//! [`IntervalVec<N>`] is a box in struct-of-arrays layout with glam conversions
//! ([`IntervalVec2::from_corners`] from a `DVec2` pair and back); [`PointMatrix`] times an
//! interval vector uses the exact per-row p/n form `A⁺x̲ − A⁻x̄ ≤ Ax ≤ A⁺x̄ − A⁻x̲`.
//!
//! # Centred forms
//!
//! Plain interval evaluation forgets that two occurrences of a variable are the same number (a
//! feedback law and the state it feeds back, say), so its width adds up where the real values
//! cancel. [`Dual<N>`] carries an enclosure of a formula's gradient with respect to `N` chosen
//! variables over a box (forward mode, Clarke's gradient at a clamp's kinks), and [`centred`]
//! evaluates the mean-value form `f(c) + ∇f(X)·(X − c)`, whose width keeps the cancellation
//! (see the [`Dual`] docs for an example).
//!
//! # Affine forms
//!
//! [`Affine<M>`] is affine arithmetic in `M` shared noise symbols `ε ∈ [−1, 1]^M`:
//! `c + Σ aᵢ·εᵢ ± e`. Forms that share a symbol stay correlated through it, so linear maps act
//! exactly on the coefficients (no wrapping effect where a box would grow), and non-linear
//! functions are linearised soundly over the form's range by the mean-value theorem. Every
//! rounding of a coefficient is bounded into the form's private error term `e`; overflow
//! saturates to [`Affine::ENTIRE`]. [`Affine::reduce`] (Girard's order reduction) and
//! [`Affine::promote`] manage the symbols of a family of forms.
//!
//! # Verification
//!
//! * proptest containment properties for every operation (10 000 cases per operator, inputs
//!   biased towards 0, multiples of π/2, huge and tiny magnitudes and straddling intervals),
//!   with exact oracles for `+ − × ÷ √` (error-free transforms) and dyadic data for vector
//!   operations.
//! * The ITF1788 conformance vectors (MPFI, FI_LIB, C-XSC and libieeep1788 suites, vendored in
//!   `tests/data/itf1788`) are a held-out containment oracle: every bare vector of the operations
//!   implemented here (arithmetic, `sqr`, `sqrt`, the elementary functions, `abs`, `min`, `max`,
//!   hull, intersection) whose operands are non-empty intervals (infinite bounds included) is run, and our
//!   result must contain the expected tightest interval (0 failures). "ulps" is the distance of
//!   our result from the tightest one, summed over both bounds (so 2 = one ulp per bound, the
//!   price of the rounding policy on an exact result). Vectors where our operation returns an
//!   error by design (division by an interval containing 0, `sqrt`/`asin`/`acos` outside the
//!   domain, `tan` across a pole) are skipped and counted; 1–11 per operation have an empty
//!   operand, which is not representable here.
//!
//!   The per-operation counts and ulp distances: docs/benchmarks.md, section "`interval`:
//!   ITF1788 conformance".
//!
//! # Performance
//!
//! Measured figures (add, products, `recip`, `sin`/`cos`, a 4×4 Euler step): docs/benchmarks.md,
//! section "`interval`: operations".

mod affine;
mod arith;
mod dual;
mod elementary;
mod error;
mod interval;
mod paper;
mod round;
mod taylor;
mod vector;

pub use affine::{Affine, Curvature};
pub use dual::{Dual, centred};
pub use elementary::{LIBM_ULPS, REDUCTION_LIMIT};
pub use error::IntervalError;
pub use interval::Interval;
pub use paper::{n, p};
pub use round::{product_down, sum_down};
pub use taylor::{MAX_DEGREE, TaylorModel};
pub use vector::{IntervalVec, IntervalVec2, IntervalVec3, IntervalVec4, PointMatrix, dot};
