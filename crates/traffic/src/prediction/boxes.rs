//! The boxes the sound predictor works on: a vehicle's state box, its position box and its
//! parameter box, and the flush of tiny bounds before products. The base of the prediction
//! modules: it depends on nothing of theirs.

use interval::Interval;

/// A sound state box.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SoundBox {
    pub(crate) x: Interval,
    pub(crate) y: Interval,
    pub(crate) heading: Interval,
    pub(crate) speed: Interval,
}

impl SoundBox {
    pub(crate) fn position(&self) -> PosBox {
        PosBox { x: self.x, y: self.y }
    }

    /// The componentwise hull of two boxes.
    pub(crate) fn hull(&self, o: &Self) -> Self {
        Self {
            x: self.x.hull(o.x),
            y: self.y.hull(o.y),
            heading: self.heading.hull(o.heading),
            speed: self.speed.hull(o.speed),
        }
    }
}

/// A position box.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PosBox {
    pub(crate) x: Interval,
    pub(crate) y: Interval,
}

/// Interval parameters θ_a (3) and θ_b (2).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ThetaBox {
    pub(crate) a: [Interval; 3],
    pub(crate) b: [Interval; 2],
}

/// [`Interval::flush_tiny`]: outward rounding turns every exact 0 into ±5e-324, and products
/// with subnormal operands or results are slow (microcode assists).
#[inline]
pub(crate) fn ftz(x: Interval) -> Interval {
    x.flush_tiny()
}

/// The interval `[−m, m]` (the whole line for a NaN or infinite `m`): a clip range.
pub(crate) fn symmetric(m: f64) -> Interval {
    Interval::new(-m, m).unwrap_or(Interval::ENTIRE)
}

/// Part `part` of `[lo, hi]` cut into `parts` equal parts: adjacent parts share a bound bit for
/// bit, the ends are exact (the last part ends at `hi`, so the parts cover the interval), and
/// rounding is kept inside `[lo, hi]`.
pub(crate) fn cut(lo: f64, hi: f64, part: usize, parts: usize) -> (f64, f64) {
    let at = |k: usize| {
        if k == parts { hi } else { (lo + (hi - lo) * (k as f64 / parts as f64)).max(lo).min(hi) }
    };
    (at(part), at(part + 1))
}
