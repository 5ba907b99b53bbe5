//! The helpers the generated code calls, written once for every model.
//!
//! The arithmetic ones (`rotate`, `rotate_back`, `dot`) are written over any
//! [`Scalar`]: their `+` and `*` are IEEE operations in each lane, so one
//! definition serves `f64` and [`crate::Lanes`]. The guarded ones (`sgn`,
//! `atan_folded`, ...) branch on their value and are written for `f64`;
//! [`lanewise`] applies each to every lane.

use crate::Scalar;

/// `r v`: a vector in a frame's axes to its parent's.
#[inline]
pub fn rotate<S: Scalar>(r: &[[S; 3]; 3], v: &[S; 3]) -> [S; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// `r^T v`: a vector in the parent's axes to the frame's.
#[inline]
pub fn rotate_back<S: Scalar>(r: &[[S; 3]; 3], v: &[S; 3]) -> [S; 3] {
    [
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    ]
}

/// The elementary rotation by `angle` about axis 0 (x), 1 (y) or 2 (z),
/// right-handed, rotated axes to fixed.
#[inline]
pub fn elementary(axis: usize, angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// The matrix product `a b`.
#[inline]
pub fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

/// The dot product.
#[inline]
pub fn dot<S: Scalar>(a: &[S; 3], b: &[S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// sgn of eq. 10: -1, 0 or 1 (0 also for NaN, so a guard never yields NaN).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The acute-angle atan of `num / den` (eq. 6), guarded: `sgn(num) * pi/2`
/// where `den = 0`, and 0 where both are 0 (docs/model.md 3b).
#[inline]
pub fn atan_folded(num: f64, den: f64) -> f64 {
    if den != 0.0 {
        (num / den).atan()
    } else {
        sgn(num) * std::f64::consts::FRAC_PI_2
    }
}

/// `sin(2 atan2(y, x))` without the angle: `2 x y / (x^2 + y^2)`, and 0
/// where `x = y = 0` (as `atan2(0, 0) = 0`).
#[inline]
pub fn sin_2atan2(y: f64, x: f64) -> f64 {
    let r2 = x * x + y * y;
    if r2 > 0.0 { 2.0 * x * y / r2 } else { 0.0 }
}

/// `cos(2 atan2(y, x))` without the angle: `(x^2 - y^2) / (x^2 + y^2)`, and 1
/// where `x = y = 0` (as `atan2(0, 0) = 0`).
#[inline]
pub fn cos_2atan2(y: f64, x: f64) -> f64 {
    let r2 = x * x + y * y;
    if r2 > 0.0 { (x * x - y * y) / r2 } else { 1.0 }
}

/// The guarded helpers over any [`Scalar`]: each the `f64` helper of the
/// same name applied lane by lane (for `f64`, that helper itself), so each
/// lane is bit for bit the `f64` result and the arithmetic is written once.
pub mod lanewise {
    use crate::Scalar;

    /// [`super::sgn`] in each lane.
    #[inline]
    pub fn sgn<S: Scalar>(x: S) -> S {
        x.map(super::sgn)
    }

    /// [`super::atan_folded`] in each lane.
    #[inline]
    pub fn atan_folded<S: Scalar>(num: S, den: S) -> S {
        num.zip(den, super::atan_folded)
    }

    /// [`super::sin_2atan2`] in each lane.
    #[inline]
    pub fn sin_2atan2<S: Scalar>(y: S, x: S) -> S {
        y.zip(x, super::sin_2atan2)
    }

    /// [`super::cos_2atan2`] in each lane.
    #[inline]
    pub fn cos_2atan2<S: Scalar>(y: S, x: S) -> S {
        y.zip(x, super::cos_2atan2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LANES, Lanes};

    /// Each lane of the helpers over `Lanes` is the `f64` helper's result.
    #[test]
    fn lanes_are_the_f64_helpers_lane_by_lane() {
        // Eight values each, of which the build's lanes take the first.
        let some = |v: [f64; 8]| -> [f64; LANES] { std::array::from_fn(|i| v[i]) };
        let a = some([0.3, -1.7, 0.0, f64::NAN, -0.0, 2.5, -4.0e3, 1.0e-9]);
        let b = some([-0.9, 0.0, 0.0, 2.0, -1.0, -0.0, 7.5, 3.0]);
        let (x, y) = (Lanes::new(a), Lanes::new(b));
        let bits = |v: Lanes| v.to_array().map(f64::to_bits);
        let each = |f: fn(f64, f64) -> f64| {
            std::array::from_fn::<u64, LANES, _>(|i| f(a[i], b[i]).to_bits())
        };
        assert_eq!(bits(lanewise::sgn(x)), each(|p, _| sgn(p)));
        assert_eq!(bits(lanewise::atan_folded(x, y)), each(atan_folded));
        assert_eq!(bits(lanewise::sin_2atan2(x, y)), each(sin_2atan2));
        assert_eq!(bits(lanewise::cos_2atan2(x, y)), each(cos_2atan2));
        let r = [[x, y, x], [y, x, y], [x, x, y]];
        let rf = |i: usize| [[a[i], b[i], a[i]], [b[i], a[i], b[i]], [a[i], a[i], b[i]]];
        let v = [y, x, y];
        for i in 0..LANES {
            let vf = [b[i], a[i], b[i]];
            let (f, g) = (rotate(&rf(i), &vf), rotate_back(&rf(i), &vf));
            let (lf, lg) = (rotate(&r, &v), rotate_back(&r, &v));
            for k in 0..3 {
                assert_eq!(lf[k].lane(i).to_bits(), f[k].to_bits());
                assert_eq!(lg[k].lane(i).to_bits(), g[k].to_bits());
            }
            assert_eq!(
                dot(&v, &r[0]).lane(i).to_bits(),
                dot(&vf, &rf(i)[0]).to_bits()
            );
        }
    }

    #[test]
    fn rotate_back_undoes_rotate() {
        let (s, c) = 0.3f64.sin_cos();
        let r = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        let v = [0.2, -1.5, 0.7];
        let w = rotate_back(&r, &rotate(&r, &v));
        for k in 0..3 {
            assert!((w[k] - v[k]).abs() < 1e-15);
        }
        assert_eq!(rotate(&r, &[1.0, 0.0, 0.0]), [c, s, 0.0]);
    }

    #[test]
    fn guards_never_give_nan() {
        assert_eq!(sgn(f64::NAN), 0.0);
        assert_eq!(sgn(-2.0), -1.0);
        assert_eq!(atan_folded(0.0, 0.0), 0.0);
        assert_eq!(atan_folded(-1.0, 0.0), -std::f64::consts::FRAC_PI_2);
        assert!((atan_folded(1.0, 1.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert_eq!(dot(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]), 32.0);
    }

    #[test]
    fn double_angle_of_atan2_without_the_angle() {
        let mut worst: f64 = 0.0;
        for i in 0..2000 {
            // Every quadrant, magnitudes from 1e-3 to 1e3.
            let a = (i as f64 * 0.7548776662466927).fract() * std::f64::consts::TAU
                - std::f64::consts::PI;
            let r = 10f64.powf((i as f64 * 0.5698402909980532).fract() * 6.0 - 3.0);
            let (y, x) = (r * a.sin(), r * a.cos());
            let alpha = y.atan2(x);
            worst = worst
                .max((sin_2atan2(y, x) - (2.0 * alpha).sin()).abs())
                .max((cos_2atan2(y, x) - (2.0 * alpha).cos()).abs());
        }
        assert!(worst < 1e-14, "largest difference {worst:e}");
        assert_eq!((sin_2atan2(0.0, 0.0), cos_2atan2(0.0, 0.0)), (0.0, 1.0));
        assert_eq!((sin_2atan2(0.0, 2.0), cos_2atan2(0.0, 2.0)), (0.0, 1.0));
        assert_eq!((sin_2atan2(3.0, 0.0), cos_2atan2(3.0, 0.0)), (0.0, -1.0));
    }
}
