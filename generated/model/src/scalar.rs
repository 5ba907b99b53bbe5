//! The number type the generated equations of motion are written over:
//! `f64` for one run, [`Lanes`] for [`LANES`] runs side by side (a sweep's
//! or a swarm's gaits evaluated together with SIMD arithmetic).
//!
//! Lanes are independent: `+ - * /`, negation, `sqrt` and `abs` are IEEE
//! operations in each lane, sines and cosines are one vector polynomial
//! that `f64` computes too (`vector_sin_cos`), and every other function is
//! the `f64` function applied lane by lane ([`Scalar::map`]), so each lane
//! of a [`Lanes`] evaluation is bit for bit the `f64` evaluation of that
//! lane's inputs.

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

    /// The sine and cosine of each lane: [`vector_sin_cos`] for every
    /// number type, so that a lane's are its run's alone.
    fn sin_cos(self) -> (Self, Self);
    #[inline(always)]
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    #[inline(always)]
    fn cos(self) -> Self {
        self.sin_cos().1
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
    /// Lane 0 of [`vector_sin_cos`] of `self` in every lane: the same
    /// arithmetic as each lane of a [`Lanes`] sine.
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = vector_sin_cos(Vector::splat(self));
        (s.as_array()[0], c.as_array()[0])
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

/// The SIMD vector of a [`Lanes`] value: eight `f64` where the build has
/// AVX-512 (one 512-bit register, one instruction an operation), four
/// elsewhere (one AVX2 register in a build for x86-64-v3, two SSE2
/// halves on a baseline x86-64). Eight lanes on AVX2 would be two
/// registers an operation: no faster than four, and twice the waste in
/// what a run does lane by lane (docs/performance.md, "Eight lanes on
/// AVX-512").
#[cfg(target_feature = "avx512f")]
pub type Vector = wide::f64x8;
#[cfg(not(target_feature = "avx512f"))]
pub type Vector = wide::f64x4;

/// How many runs a [`Lanes`] value carries: [`Vector`]'s width.
pub const LANES: usize = std::mem::size_of::<Vector>() / std::mem::size_of::<f64>();

/// [`LANES`] numbers, one per run, computed together.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lanes(pub Vector);

impl Lanes {
    /// The lanes `v`.
    #[inline(always)]
    pub fn new(v: [f64; LANES]) -> Self {
        Lanes(Vector::new(v))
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
        Lanes(Vector::splat(x))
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
        let (s, c) = vector_sin_cos(self.0);
        (Lanes(s), Lanes(c))
    }
}

/// The sine and cosine of each lane of `x`, with `wide`'s vector
/// polynomial (after Agner Fog's vector class library: the angle reduced
/// by multiples of pi/2 in three parts, then degree-13 and degree-14
/// polynomials), for `f64` and [`Lanes`] alike. A lane's result does not
/// depend on the other lanes, so a run's sines are the same alone and on
/// lanes. On the angles a run meets it is within 2 ulp of glibc's sine
/// (correctly rounded nearly always) and differs from it in about a fifth
/// of them (test `vector_sines_are_within_two_ulp_of_libm`). It is inlined
/// and all lanes cost one evaluation, where glibc's `sincos` is a call per
/// value that spills every vector register of the generated equations.
/// With FMA (every x86-64-v3 CPU; the build is for the CPU it runs on,
/// `.cargo/config.toml`) its multiply-adds are fused; without, the last
/// bits differ. Its eight-wide and four-wide forms are the same
/// operations, so the sines are the same with AVX-512 and without.
#[inline(always)]
fn vector_sin_cos(x: Vector) -> (Vector, Vector) {
    x.sin_cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of every operation is the f64 operation, bit for bit.
    #[test]
    fn lanes_are_f64_lane_by_lane() {
        // Eight values each, of which the build's lanes take the first.
        let some = |v: [f64; 8]| -> [f64; LANES] { std::array::from_fn(|i| v[i]) };
        let a = some([0.3, -1.7, 2.5e-3, 4.0e2, -6.2e-7, 11.0, 1.5e5, -0.25]);
        let b = some([-0.9, 3.1, 7.0e-5, -2.0, 0.8, -4.4e3, 2.0e-9, 13.0]);
        let (x, y) = (Lanes::new(a), Lanes::new(b));
        let bits = |v: Lanes| v.to_array().map(f64::to_bits);
        let each = |f: &dyn Fn(f64, f64) -> f64| {
            std::array::from_fn::<u64, LANES, _>(|i| f(a[i], b[i]).to_bits())
        };
        assert_eq!(bits(x + y), each(&|p, q| p + q));
        assert_eq!(bits(x - y), each(&|p, q| p - q));
        assert_eq!(bits(x * y), each(&|p, q| p * q));
        assert_eq!(bits(x / y), each(&|p, q| p / q));
        assert_eq!(bits(-x), each(&|p, _| -p));
        assert_eq!(bits(x.abs().sqrt()), each(&|p, _| p.abs().sqrt()));
        assert_eq!(bits(x.abs()), each(&|p, _| p.abs()));
        assert_eq!(bits(x.sin_cos().0), each(&|p, _| Scalar::sin(p)));
        assert_eq!(bits(x.sin_cos().1), each(&|p, _| Scalar::cos(p)));
        assert_eq!(bits(x.sin()), each(&|p, _| Scalar::sin(p)));
        assert_eq!(bits(x.cos()), each(&|p, _| Scalar::cos(p)));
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

    /// How many representable numbers lie between `a` and `b` (same sign).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    /// The vector sine against glibc's (correctly rounded in all but rare
    /// cases) over the angles a run meets: joint and body angles, and CPG
    /// phases that grow by 2 pi f a second (a 1,000 s run at 3 Hz reaches
    /// 2e4 rad), with the points near multiples of pi/2, where the
    /// reduction loses most, sampled densely. Near a zero of the result
    /// the error is measured against 1, the size of what it multiplies in
    /// a rotation, as a relative error there says nothing about the run.
    #[test]
    fn vector_sines_are_within_two_ulp_of_libm() {
        let (mut worst, mut differ, mut count) = (0u64, 0u64, 0u64);
        let mut worst_near_zero: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = Scalar::sin_cos(x);
            let (ls, lc) = x.sin_cos();
            count += 1;
            for (v, l) in [(s, ls), (c, lc)] {
                if l.abs() < 1e-3 {
                    worst_near_zero = worst_near_zero.max((v - l).abs() / f64::EPSILON);
                } else {
                    let u = ulps(v, l);
                    worst = worst.max(u);
                    differ += u64::from(u > 0);
                }
            }
        };
        for k in 0..=2_000_000 {
            check(-2.0e4 + 2.0e-2 * k as f64);
        }
        for m in -4000..=4000 {
            let centre = m as f64 * std::f64::consts::FRAC_PI_2;
            for k in -50..=50 {
                check(centre + k as f64 * 1e-9);
            }
        }
        for x in [0.0, -0.0, 1e-300, 5e-324, 1e-8, -3.0e-5] {
            check(x);
        }
        println!(
            "{count} angles: {differ} values differ from libm, by {worst} ulp at most; \
             near zero {worst_near_zero:.3} eps"
        );
        assert!(worst <= 2, "{worst} ulp");
        assert!(worst_near_zero <= 1.0, "{worst_near_zero} eps");
    }

    /// Infinities and NaN give NaN, zero keeps its sign.
    #[test]
    fn vector_sines_of_the_edges_are_ieee() {
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let (s, c) = Scalar::sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        let (s, c) = Scalar::sin_cos(-0.0);
        assert_eq!((s.to_bits(), c), ((-0.0f64).to_bits(), 1.0));
    }
}
