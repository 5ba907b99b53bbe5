//! The inertia of a drawing shape taken as a uniform solid, and how far a
//! body's own inertia may stray from it before the loader says so.

use crate::ShapeKind;

/// How many times larger or smaller than its shape's (as a uniform solid of
/// the body's mass) a body's principal inertia may be on any axis before the
/// loader warns. A drawing shape is a rough envelope of the body, and a real
/// robot is not of uniform density (motors, batteries, air), so only a gross
/// mismatch is worth a word: a factor of 4 in inertia is a factor of 2 in
/// radius of gyration, a shape twice too large or too small.
pub const SHAPE_INERTIA_FACTOR: f64 = 4.0;

/// Principal inertias (about the body frame's axes through the body's centre of mass) of a uniform solid of `kind` with full extents `size`, centre offset `offset` from the centre of mass, and mass `mass`.
///
/// About the solid's own centre, with `s` the extents: a box or plate has
/// `I_x = m (s_y^2 + s_z^2)/12`, an ellipsoid `m (s_y^2 + s_z^2)/20`, and an
/// elliptic cylinder along `x` of length `s_x` has `I_x = m (s_y^2 +
/// s_z^2)/16`, `I_y = m (s_x^2/12 + s_z^2/16)`, `I_z = m (s_x^2/12 +
/// s_y^2/16)` (likewise about the other axes, and for the other axes of the
/// cylinder). The parallel-axis term `m (|d|^2 - d_k^2)` moves each to the
/// centre of mass.
pub fn shape_inertia(kind: &ShapeKind, size: [f64; 3], offset: [f64; 3], mass: f64) -> [f64; 3] {
    let sq = size.map(|s| s * s);
    let central = |k: usize| {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        match kind {
            ShapeKind::Box | ShapeKind::Plate => mass * (sq[a] + sq[b]) / 12.0,
            ShapeKind::Ellipsoid => mass * (sq[a] + sq[b]) / 20.0,
            ShapeKind::Cylinder(axis) => {
                let along = axis.index();
                if k == along {
                    mass * (sq[a] + sq[b]) / 16.0
                } else {
                    // The other axis across the cylinder.
                    let across = 3 - k - along;
                    mass * (sq[along] / 12.0 + sq[across] / 16.0)
                }
            }
        }
    };
    let d2: f64 = offset.iter().map(|d| d * d).sum();
    [0, 1, 2].map(|k| central(k) + mass * (d2 - offset[k] * offset[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Axis;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter()
            .zip(&b)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs().max(1e-300))
    }

    #[test]
    fn a_cube_about_its_centre() {
        // A 2 kg cube of side 0.3 m: I = m s^2/6 = 2*0.09/6 = 0.03 kg m^2.
        let i = shape_inertia(&ShapeKind::Box, [0.3; 3], [0.0; 3], 2.0);
        assert!(close(i, [0.03; 3]), "{i:?}");
    }

    #[test]
    fn a_sphere_about_its_centre() {
        // Radius 0.1 m, 5 kg: I = 2/5 m r^2 = 0.4*5*0.01 = 0.02 kg m^2.
        let i = shape_inertia(&ShapeKind::Ellipsoid, [0.2; 3], [0.0; 3], 5.0);
        assert!(close(i, [0.02; 3]), "{i:?}");
    }

    #[test]
    fn a_round_cylinder_along_each_axis() {
        // Radius 0.05 m, length 0.4 m, 3 kg: about the axis m r^2/2 =
        // 3*0.0025/2 = 3.75e-3; across it m (3 r^2 + L^2)/12 =
        // 3*(0.0075 + 0.16)/12 = 0.041875 kg m^2.
        let (along, across) = (3.75e-3, 0.041875);
        for (axis, size, want) in [
            (Axis::X, [0.4, 0.1, 0.1], [along, across, across]),
            (Axis::Y, [0.1, 0.4, 0.1], [across, along, across]),
            (Axis::Z, [0.1, 0.1, 0.4], [across, across, along]),
        ] {
            let i = shape_inertia(&ShapeKind::Cylinder(axis), size, [0.0; 3], 3.0);
            assert!(close(i, want), "{axis:?}: {i:?}");
        }
    }

    #[test]
    fn an_elliptic_cylinder_has_its_two_widths_apart() {
        // Along z, 1 kg, full widths 0.2 (x) and 0.1 (y), length 0.6:
        // I_z = (0.04 + 0.01)/16 = 3.125e-3; I_x = 0.36/12 + 0.01/16 =
        // 0.030625; I_y = 0.36/12 + 0.04/16 = 0.0325 kg m^2.
        let i = shape_inertia(
            &ShapeKind::Cylinder(Axis::Z),
            [0.2, 0.1, 0.6],
            [0.0; 3],
            1.0,
        );
        assert!(close(i, [0.030625, 0.0325, 3.125e-3]), "{i:?}");
    }

    #[test]
    fn a_thin_rod_about_its_end() {
        // A 0.5 m rod of 1.2 kg along x, its centre 0.25 m ahead of the
        // point: m L^2/3 = 1.2*0.25/3 = 0.1 kg m^2 about y and z, 0 about x.
        let i = shape_inertia(&ShapeKind::Plate, [0.5, 0.0, 0.0], [0.25, 0.0, 0.0], 1.2);
        assert!(close(i, [0.0, 0.1, 0.1]) && i[0] == 0.0, "{i:?}");
    }

    #[test]
    fn an_offset_adds_the_distance_from_each_axis() {
        // A 1 kg box of 0.1 x 0.2 x 0.3 m: central I = (0.13, 0.10,
        // 0.05)/12. Moved by d = (0.1, 0.2, 0.2): |d|^2 = 0.09, so each axis
        // gains 0.09 - d_k^2 = (0.08, 0.05, 0.05).
        let i = shape_inertia(&ShapeKind::Box, [0.1, 0.2, 0.3], [0.1, 0.2, 0.2], 1.0);
        let want = [0.13 / 12.0 + 0.08, 0.10 / 12.0 + 0.05, 0.05 / 12.0 + 0.05];
        assert!(close(i, want), "{i:?}");
    }
}
