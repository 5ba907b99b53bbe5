//! The number type the generated equations of motion are written over:
//! `f64` for one run, [`Lanes`] for [`LANES`] runs side by side (a sweep's
//! or a swarm's gaits evaluated together with SIMD arithmetic).
//!
//! Lanes are independent: `+ - * /` and negation are IEEE operations in
//! each lane, and every other function is the `f64` function applied lane
//! by lane ([`Scalar::map`]), so each lane of a [`Lanes`] evaluation is
//! bit for bit the `f64` evaluation of that lane's inputs.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A number the generated code computes with.
pub trait Scalar:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// `f` applied to each lane.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// `f` applied to each pair of lanes of `self` and `other`.
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self;

    fn sin(self) -> Self {
        self.map(f64::sin)
    }
    fn cos(self) -> Self {
        self.map(f64::cos)
    }
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    fn atan(self) -> Self {
        self.map(f64::atan)
    }
    /// `atan2(self, x)`, as `f64::atan2`.
    fn atan2(self, x: Self) -> Self {
        self.zip(x, f64::atan2)
    }
    fn powi(self, n: i32) -> Self {
        self.map(|v| v.powi(n))
    }
    fn exp(self) -> Self {
        self.map(f64::exp)
    }
    /// The natural logarithm, as `f64::ln`.
    fn ln(self) -> Self {
        self.map(f64::ln)
    }
    /// `self` to the power `n`, as `f64::powf`.
    fn powf(self, n: Self) -> Self {
        self.zip(n, f64::powf)
    }
}

impl Scalar for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        f64::atan(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline(always)]
    fn powf(self, n: Self) -> Self {
        f64::powf(self, n)
    }
}

/// How many runs a [`Lanes`] value carries.
pub const LANES: usize = 4;

/// [`LANES`] numbers, one per run, computed together (`wide::f64x4`: two
/// SSE2 operations per arithmetic operation on a baseline x86-64, one AVX
/// operation where the build enables it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lanes(pub wide::f64x4);

impl Lanes {
    /// The lanes `v`.
    #[inline(always)]
    pub fn new(v: [f64; LANES]) -> Self {
        Lanes(wide::f64x4::new(v))
    }
    /// Every lane's value.
    #[inline(always)]
    pub fn to_array(self) -> [f64; LANES] {
        self.0.to_array()
    }
    /// Lane `i`.
    #[inline(always)]
    pub fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }
}

macro_rules! lanes_op {
    ($trait:ident, $f:ident, $assign:ident, $fa:ident) => {
        impl $trait for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, rhs: Lanes) -> Lanes {
                Lanes($trait::$f(self.0, rhs.0))
            }
        }
        impl $assign for Lanes {
            #[inline(always)]
            fn $fa(&mut self, rhs: Lanes) {
                self.0 = $trait::$f(self.0, rhs.0);
            }
        }
    };
}

lanes_op!(Add, add, AddAssign, add_assign);
lanes_op!(Sub, sub, SubAssign, sub_assign);
lanes_op!(Mul, mul, MulAssign, mul_assign);

impl Div for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn div(self, rhs: Lanes) -> Lanes {
        Lanes(self.0 / rhs.0)
    }
}

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        Lanes(-self.0)
    }
}

impl Scalar for Lanes {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes(wide::f64x4::splat(x))
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Lanes::new(self.to_array().map(f))
    }
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.to_array(), other.to_array());
        Lanes::new(std::array::from_fn(|i| f(a[i], b[i])))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // IEEE square root in each lane, as f64::sqrt.
        Lanes(self.0.sqrt())
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Lanes(self.0.abs())
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let v = self.to_array().map(f64::sin_cos);
        (Lanes::new(v.map(|(s, _)| s)), Lanes::new(v.map(|(_, c)| c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of every operation is the f64 operation, bit for bit.
    #[test]
    fn lanes_are_f64_lane_by_lane() {
        let a = [0.3, -1.7, 2.5e-3, 4.0e2];
        let b = [-0.9, 3.1, 7.0e-5, -2.0];
        let (x, y) = (Lanes::new(a), Lanes::new(b));
        let bits = |v: Lanes| v.to_array().map(f64::to_bits);
        let each = |f: &dyn Fn(f64, f64) -> f64| {
            std::array::from_fn::<u64, 4, _>(|i| f(a[i], b[i]).to_bits())
        };
        assert_eq!(bits(x + y), each(&|p, q| p + q));
        assert_eq!(bits(x - y), each(&|p, q| p - q));
        assert_eq!(bits(x * y), each(&|p, q| p * q));
        assert_eq!(bits(x / y), each(&|p, q| p / q));
        assert_eq!(bits(-x), each(&|p, _| -p));
        assert_eq!(bits(x.abs().sqrt()), each(&|p, _| p.abs().sqrt()));
        assert_eq!(bits(x.abs()), each(&|p, _| p.abs()));
        assert_eq!(bits(x.sin_cos().0), each(&|p, _| p.sin()));
        assert_eq!(bits(x.sin_cos().1), each(&|p, _| p.cos()));
        assert_eq!(bits(x.atan2(y)), each(&|p, q| p.atan2(q)));
        assert_eq!(bits(x.atan()), each(&|p, _| p.atan()));
        assert_eq!(bits(x.exp()), each(&|p, _| p.exp()));
        assert_eq!(bits(x.abs().ln()), each(&|p, _| p.abs().ln()));
        assert_eq!(bits(x.abs().powf(y)), each(&|p, q| p.abs().powf(q)));
        assert_eq!(bits(x.powi(3)), each(&|p, _| p.powi(3)));
        assert_eq!(bits(Lanes::splat(2.0) * x), each(&|p, _| 2.0 * p));
        let mut z = x;
        z += y;
        z *= y;
        z -= x;
        assert_eq!(bits(z), each(&|p, q| (p + q) * q - p));
        assert_eq!(x.lane(1), -1.7);
    }
}
