//! Small fixed-size linear algebra over any dual number. Written out instead
//! of using nalgebra so that the scalar only needs `DualNum` (a `Dyn` dual is
//! `Clone` but not `Copy`, and nalgebra's operators want more than that).

use boxfish_model_spec::Axis;
use nalgebra::Matrix3;
use num_dual::DualNum;

pub(crate) type V3<T> = [T; 3];
pub(crate) type M3<T> = [[T; 3]; 3];

/// Panics unless `x` has `len` entries: a caller's mistake, not bad input.
pub(crate) fn check_len(name: &str, x: &[f64], len: usize, what: &str) {
    assert_eq!(
        x.len(),
        len,
        "{name} has {} entries, the spec has {len} {what}",
        x.len()
    );
}

pub(crate) fn zero3<T: DualNum<f64>>() -> V3<T> {
    [T::zero(), T::zero(), T::zero()]
}

pub(crate) fn identity<T: DualNum<f64>>() -> M3<T> {
    let (o, z) = (T::one, T::zero);
    [[o(), z(), z()], [z(), o(), z()], [z(), z(), o()]]
}

pub(crate) fn add<T: DualNum<f64>>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    std::array::from_fn(|i| a[i].clone() + &b[i])
}

pub(crate) fn dot<T: DualNum<f64>>(a: &V3<T>, b: &V3<T>) -> T {
    a[0].clone() * &b[0] + a[1].clone() * &b[1] + a[2].clone() * &b[2]
}

pub(crate) fn cross<T: DualNum<f64>>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [
        a[1].clone() * &b[2] - a[2].clone() * &b[1],
        a[2].clone() * &b[0] - a[0].clone() * &b[2],
        a[0].clone() * &b[1] - a[1].clone() * &b[0],
    ]
}

/// `m * v`.
pub(crate) fn mat_vec<T: DualNum<f64>>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    std::array::from_fn(|i| dot(&m[i], v))
}

/// `m^T * v`.
pub(crate) fn mat_t_vec<T: DualNum<f64>>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    std::array::from_fn(|i| {
        m[0][i].clone() * &v[0] + m[1][i].clone() * &v[1] + m[2][i].clone() * &v[2]
    })
}

pub(crate) fn mat_mul<T: DualNum<f64>>(a: &M3<T>, b: &M3<T>) -> M3<T> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            a[i][0].clone() * &b[0][j] + a[i][1].clone() * &b[1][j] + a[i][2].clone() * &b[2][j]
        })
    })
}

/// The elementary rotations of the spec (frame coordinates to parent
/// coordinates), as docs/model.md and the spec's header define them.
pub(crate) fn elementary<T: DualNum<f64>>(axis: Axis, angle: &T) -> M3<T> {
    let (s, c) = angle.sin_cos();
    let (o, z) = (T::one, T::zero);
    match axis {
        Axis::X => [[o(), z(), z()], [z(), c.clone(), -s.clone()], [z(), s, c]],
        Axis::Y => [[c.clone(), z(), s.clone()], [z(), o(), z()], [-s, z(), c]],
        Axis::Z => [[c.clone(), -s.clone(), z()], [s, c, z()], [z(), z(), o()]],
    }
}

pub(crate) fn f64_slice<T: DualNum<f64>>(x: &[f64]) -> Vec<T> {
    x.iter().map(|&v| T::from(v)).collect()
}

/// Elementary rotations of plain numbers (the hand-written boxfish forces and
/// the tests that hold the frame tree against them).
pub(crate) fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

pub(crate) fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

pub(crate) fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
