//! The numbers the stepper and the lanes' evaluation run on: `f64` (one
//! run) or [`Lanes`] (up to [`LANES`] runs side by side), with what the
//! generated equations' [`Scalar`] does not need: reading and writing one
//! lane, and choosing lanes from two values.

use boxfish_model::{LANES, Lanes, Scalar};

/// A [`Scalar`] whose lanes can be read and written one by one.
pub trait LaneNumber: Scalar {
    /// How many runs one value carries.
    const COUNT: usize;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// `self` with lane `i` set to `v`.
    fn with_lane(self, i: usize, v: f64) -> Self;
    /// The value whose lanes are `v` (`COUNT` of them).
    fn from_lanes(v: &[f64]) -> Self;
    /// Lane by lane, `a` where `take` is true, else `b`.
    fn select(take: &[bool], a: Self, b: Self) -> Self;
    /// Lane by lane, `f64::max` (where one of the two is NaN, the other).
    fn max(self, other: Self) -> Self;
}

impl LaneNumber for f64 {
    const COUNT: usize = 1;
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn with_lane(self, _: usize, v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn from_lanes(v: &[f64]) -> Self {
        v[0]
    }
    #[inline(always)]
    fn select(take: &[bool], a: Self, b: Self) -> Self {
        if take[0] { a } else { b }
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

impl LaneNumber for Lanes {
    const COUNT: usize = LANES;
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }
    #[inline(always)]
    fn with_lane(self, i: usize, v: f64) -> Self {
        let mut a = self.to_array();
        a[i] = v;
        Lanes::new(a)
    }
    #[inline(always)]
    fn from_lanes(v: &[f64]) -> Self {
        Lanes::new(std::array::from_fn(|i| v[i]))
    }
    #[inline(always)]
    fn select(take: &[bool], a: Self, b: Self) -> Self {
        // A vector blend: a lane of all one bits takes `a`, of zero bits `b`.
        let ones = f64::from_bits(u64::MAX);
        let mask = Lanes::new(std::array::from_fn(|i| if take[i] { ones } else { 0.0 }));
        Lanes(mask.0.select(a.0, b.0))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // `wide`'s max takes `self` where `other` is NaN, as f64::max does.
        Lanes(self.0.max(other.0))
    }
}
