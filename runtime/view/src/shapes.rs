//! How each body is drawn: the spec's `shape` evaluated at the run's
//! parameter values, or, where a body has none, the box of uniform density
//! that has the body's mass and principal inertias (docs/model.md, "Shapes").

use boxfish_model_spec::{Body, ShapeExpr, ShapeKind};
use boxfish_reference::reference::Reference;

/// Where a drawn shape came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// The spec's `shape`.
    Spec,
    /// The box of the body's mass and inertias (the spec gives no shape).
    EquivalentInertia,
}

/// One body's shape in its frame, at the run's parameter values.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// `box`, `ellipsoid`, `cylinder` or `plate`.
    pub kind: &'static str,
    /// A cylinder's axis (0 = x, 1 = y, 2 = z).
    pub axis: Option<usize>,
    /// Full extents along the frame's x, y, z, m.
    pub size: [f64; 3],
    /// Centre in the frame, m.
    pub center: [f64; 3],
    pub origin: Origin,
    /// What the viewer should know about it (empty when nothing).
    pub note: String,
}

/// The smallest extent an equivalent box is drawn with, as a share of its
/// largest: a body whose inertias break the triangle inequality has no
/// such box, and is drawn this thin.
const THINNEST: f64 = 0.02;

/// The shape `body` is drawn with, at the reference's parameter values.
pub fn drawn(body: &Body, reference: &Reference) -> Result<Drawn, String> {
    let value = |name: &str| {
        reference
            .parameter(name)
            .ok_or_else(|| format!("body `{}`: `{name}` is not a parameter", body.name))
    };
    match &body.shape {
        Some(shape) => {
            let at = |exprs: &[ShapeExpr; 3]| {
                exprs
                    .each_ref()
                    .map(|e| e.value(&|name| reference.parameter(name).unwrap_or(f64::NAN)))
            };
            let size = at(&shape.size);
            if let Some(k) = size.iter().position(|s| !(s.is_finite() && *s >= 0.0)) {
                return Err(format!(
                    "{}: body `{}`: the shape's size along {} is {} at this run's parameters",
                    shape.size[k].field,
                    body.name,
                    ["x", "y", "z"][k],
                    size[k]
                ));
            }
            let axis = match shape.kind {
                ShapeKind::Cylinder(a) => Some(a.index()),
                _ => None,
            };
            Ok(Drawn {
                kind: shape.kind.name(),
                axis,
                size,
                center: at(&shape.center),
                origin: Origin::Spec,
                note: String::new(),
            })
        }
        None => {
            let m = value(&body.mass)?;
            let i = [
                value(&body.inertia[0])?,
                value(&body.inertia[1])?,
                value(&body.inertia[2])?,
            ];
            let (size, thin) = equivalent_box(m, i);
            let mut note =
                "no shape in the spec: drawn as the uniform box of its mass and inertias"
                    .to_string();
            if thin {
                note.push_str(
                    " (its inertias break the triangle inequality, so no box has them: drawn thin)",
                );
            }
            Ok(Drawn {
                kind: "box",
                axis: None,
                size,
                center: reference.resolve_point(&body.center_of_mass)?,
                origin: Origin::EquivalentInertia,
                note,
            })
        }
    }
}

/// The extents of the uniform box of mass `m` with principal inertias `i`
/// (`I_x = m (b^2 + c^2) / 12`, so `a^2 = 6 (I_y + I_z - I_x) / m`), and
/// whether an extent had to be made up because no box has these inertias.
pub fn equivalent_box(m: f64, i: [f64; 3]) -> ([f64; 3], bool) {
    let squared = [0, 1, 2].map(|k| 6.0 * (i[(k + 1) % 3] + i[(k + 2) % 3] - i[k]) / m);
    let largest = squared.iter().cloned().fold(0.0, f64::max).sqrt();
    let mut thin = false;
    let size = squared.map(|s| {
        let e = s.max(0.0).sqrt();
        if e < THINNEST * largest {
            thin |= s < 0.0;
            THINNEST * largest
        } else {
            e
        }
    });
    (size, thin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_equivalent_box_has_the_inertias_it_came_from() {
        // A 0.3 x 0.2 x 0.1 m box of 2 kg, inertias by hand.
        let m = 2.0;
        let (a, b, c): (f64, f64, f64) = (0.3, 0.2, 0.1);
        let i = [
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ];
        let (size, thin) = equivalent_box(m, i);
        assert!(!thin);
        for (s, e) in size.iter().zip([a, b, c]) {
            assert!((s - e).abs() < 1e-12, "{size:?}");
        }
        // No box has I_z > I_x + I_y: drawn thin, and said so.
        let (size, thin) = equivalent_box(1.0, [1.0, 1.0, 3.0]);
        assert!(thin);
        assert!(size[2] > 0.0 && size[2] < 0.05 * size[0], "{size:?}");
    }
}
