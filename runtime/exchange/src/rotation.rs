//! Constant rotations as both formats and the spec write them: a matrix,
//! URDF's `rpy` (`R = Rz(yaw) Ry(pitch) Rx(roll)`, nalgebra's Euler angles)
//! and a joint axis turned onto a coordinate axis.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// A rotation matrix, rows of columns: `m[i][j]`.
pub type Matrix = [[f64; 3]; 3];

pub const IDENTITY: Matrix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn to_na(m: &Matrix) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}

fn from_na(m: &Matrix3<f64>) -> Matrix {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` of URDF's `rpy = [roll, pitch, yaw]`.
pub fn from_rpy(rpy: [f64; 3]) -> Matrix {
    from_na(Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix())
}

/// The `rpy` of a rotation matrix (the inverse of [`from_rpy`]).
pub fn rpy(m: &Matrix) -> [f64; 3] {
    let (r, p, y) = Rotation3::from_matrix_unchecked(to_na(m)).euler_angles();
    [r, p, y]
}

/// The elementary rotation about axis `k` (0, 1, 2) by `angle`.
pub fn elementary(k: usize, angle: f64) -> Matrix {
    let mut axis = [0.0; 3];
    axis[k] = 1.0;
    let axis = Unit::new_unchecked(Vector3::from(axis));
    from_na(Rotation3::from_axis_angle(&axis, angle).matrix())
}

pub fn mul(a: &Matrix, b: &Matrix) -> Matrix {
    from_na(&(to_na(a) * to_na(b)))
}

pub fn transpose(a: &Matrix) -> Matrix {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

pub fn apply(a: &Matrix, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|j| a[i][j] * v[j]).sum())
}

/// `A T A^T`: a tensor in the axes that `A` maps from, written in those `A` maps to.
pub fn similar(a: &Matrix, t: &Matrix) -> Matrix {
    mul(&mul(a, t), &transpose(a))
}

/// Whether `m` is the identity exactly.
pub fn is_identity(m: &Matrix) -> bool {
    *m == IDENTITY
}

/// A joint axis as a coordinate axis: `(A, k)` with `A e_k = axis / |axis|`,
/// so that turning about `axis` is `A Rz_k A^T`. `A` is the identity for
/// `+x`, `+y`, `+z`, a half turn for their negatives, and otherwise the
/// shortest rotation taking `e_z` onto the axis. `None` for a zero axis.
pub fn aligned(axis: [f64; 3]) -> Option<(Matrix, usize)> {
    let v = Vector3::from(axis);
    let n = v.norm();
    if n.is_nan() || n <= 0.0 || !n.is_finite() {
        return None;
    }
    let nonzero: Vec<usize> = (0..3).filter(|&k| axis[k] != 0.0).collect();
    if let [k] = nonzero[..] {
        if axis[k] > 0.0 {
            return Some((IDENTITY, k));
        }
        // A half turn about the next axis reverses this one.
        return Some((elementary((k + 1) % 3, std::f64::consts::PI), k));
    }
    let r = Rotation3::rotation_between(&Vector3::z(), &(v / n))?;
    Some((from_na(r.matrix()), 2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix, b: &Matrix) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < 1e-14))
    }

    #[test]
    fn rpy_is_z_then_y_then_x() {
        let (r, p, y) = (0.3, -0.4, 1.1);
        let by_hand = mul(
            &mul(&elementary(2, y), &elementary(1, p)),
            &elementary(0, r),
        );
        assert!(close(&from_rpy([r, p, y]), &by_hand));
        let back = rpy(&by_hand);
        assert!(
            (back[0] - r).abs() < 1e-14
                && (back[1] - p).abs() < 1e-14
                && (back[2] - y).abs() < 1e-14
        );
    }

    #[test]
    fn an_axis_turns_onto_a_coordinate_axis() {
        for axis in [
            [0.0, 0.0, -1.0],
            [0.0, -2.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.2, -0.3, 0.9],
        ] {
            let (a, k) = aligned(axis).unwrap();
            let mut e = [0.0; 3];
            e[k] = 1.0;
            let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            let got = apply(&a, e);
            assert!(
                (0..3).all(|i| (got[i] - axis[i] / n).abs() < 1e-14),
                "{axis:?}: {got:?}"
            );
            assert!(close(&mul(&a, &transpose(&a)), &IDENTITY));
        }
        assert_eq!(aligned([0.0, 1.0, 0.0]), Some((IDENTITY, 1)));
        assert_eq!(aligned([0.0; 3]), None);
    }
}
