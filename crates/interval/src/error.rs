//! The error type: everything a caller can get wrong when building or combining intervals.

use crate::Interval;

/// What a caller of this crate can get wrong.
///
/// Every fallible constructor and operation returns one of these instead of a bogus interval.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IntervalError {
    /// The bounds do not describe a non-empty set of reals: a bound is NaN, `lo > hi`, or the
    /// interval would be `[+inf, +inf]` or `[-inf, -inf]` (which contain no real number).
    #[error(
        "invalid interval bounds [{lo}, {hi}]: expected lo <= hi, no NaN, lo < +inf and hi > -inf"
    )]
    InvalidBounds {
        /// The offending lower bound.
        lo: f64,
        /// The offending upper bound.
        hi: f64,
    },
    /// One component of an interval vector has invalid bounds (see
    /// [`IntervalError::InvalidBounds`]).
    #[error(
        "component {index} of an interval vector has invalid bounds [{lo}, {hi}]: expected lo <= hi, no NaN, lo < +inf and hi > -inf"
    )]
    InvalidComponent {
        /// Index of the offending component.
        index: usize,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// A centred form's centre is not a point of its box (or is NaN).
    #[error(
        "centre {centre} of variable {index} is outside its interval {interval}: expected a point of the interval"
    )]
    CentreOutside {
        /// Index of the offending variable.
        index: usize,
        /// The offending centre.
        centre: f64,
        /// The variable's interval.
        interval: Interval,
    },
    /// A Taylor model of a degree above [`crate::MAX_DEGREE`] was requested.
    #[error("Taylor model degree {degree}: expected at most {max}")]
    DegreeTooHigh {
        /// The requested degree.
        degree: u8,
        /// The highest degree supported.
        max: u8,
    },
    /// A hull of no values was requested.
    #[error("the hull of an empty list of values is empty: expected at least one value")]
    EmptyHull,
    /// A division (or reciprocal) by an interval that contains 0.
    #[error("division by {divisor}, which contains 0: expected a divisor excluding 0")]
    DivisionByZero {
        /// The offending divisor.
        divisor: Interval,
    },
    /// A function was applied to an interval that is not inside its domain.
    #[error("{op} is undefined on part of {input}: expected an interval inside {domain}")]
    OutOfDomain {
        /// The operation, e.g. `"sqrt"`.
        op: &'static str,
        /// The offending argument.
        input: Interval,
        /// The domain the argument must lie in, in words.
        domain: &'static str,
    },
    /// A function given to [`Interval::map_increasing`] / [`Interval::map_decreasing`] was
    /// applied to an interval that is not inside the domain declared with it.
    #[error("{op} is only declared on {domain}, but the argument is {input}")]
    NotInDomain {
        /// The operation's name.
        op: &'static str,
        /// The offending argument.
        input: Interval,
        /// The declared domain.
        domain: Interval,
    },
    /// A component index past the end of an interval vector.
    #[error("component index {index} is out of range for a vector of length {len}")]
    IndexOutOfBounds {
        /// The offending index.
        index: usize,
        /// The vector's length.
        len: usize,
    },
    /// A point matrix entry that is NaN or infinite.
    #[error("matrix entry ({row}, {col}) is {value}: expected a finite number")]
    NonFiniteMatrixEntry {
        /// Row of the offending entry.
        row: usize,
        /// Column of the offending entry.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// An inflation radius that is negative or NaN.
    #[error("inflation radius {eps} is invalid: expected a number >= 0")]
    InvalidRadius {
        /// The offending radius.
        eps: f64,
    },
    /// A function declared monotone gave endpoint values in the wrong order.
    #[error(
        "{op} was declared {declared} but gives {at_lo} at {input}'s lower end and {at_hi} at its upper end"
    )]
    NotMonotone {
        /// The operation's name.
        op: &'static str,
        /// `"non-decreasing"` or `"non-increasing"`.
        declared: &'static str,
        /// The argument.
        input: Interval,
        /// The value at the lower end.
        at_lo: f64,
        /// The value at the upper end.
        at_hi: f64,
    },
    /// An affine form's symbol index at or past the form's symbol capacity.
    #[error(
        "symbol index {index} is out of range: expected an index below the capacity {capacity}"
    )]
    SymbolOutOfRange {
        /// The offending index.
        index: usize,
        /// The number of symbols a form holds.
        capacity: usize,
    },
    /// A symbol that already has a non-zero coefficient in the form it is to be introduced in.
    #[error(
        "symbol {index} already has coefficient {coeff} in this form: expected an unused symbol (coefficient 0)"
    )]
    SymbolInUse {
        /// The offending index.
        index: usize,
        /// Its coefficient in the form.
        coeff: f64,
    },
    /// A user-supplied function returned NaN at a point inside its declared domain.
    #[error("{op} returned NaN at {x}, which lies inside its declared domain {domain}")]
    NanResult {
        /// The operation's name.
        op: &'static str,
        /// The argument at which NaN came out.
        x: f64,
        /// The declared domain.
        domain: Interval,
    },
}
