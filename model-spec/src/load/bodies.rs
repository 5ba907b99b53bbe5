//! `[[body]]`: masses, inertias and centres of mass, with the positivity
//! checks and the warning for inertias no rigid body has (the drawing
//! shape is load/shapes.rs).

use super::{Loader, Symbols};
use crate::raw::{RawBody, RawSpec, S};
use crate::units::{self, Dimension};
use crate::{Body, Frame, Parameter, SpecError, SpecWarning, nearest};

/// Relative slack of the triangle inequality, so that a body that sits
/// exactly on its boundary (a thin plate: `I_z = I_x + I_y`) does not warn
/// because of rounding in the unit conversion.
pub const TRIANGLE_TOLERANCE: f64 = 1e-9;

impl Loader<'_> {
    pub(super) fn bodies(
        &self,
        raw: &RawSpec,
        frames: &[Frame],
        symbols: &Symbols,
    ) -> Result<Vec<Body>, SpecError> {
        let mut out: Vec<Body> = Vec::new();
        for (i, b) in raw.body.iter().enumerate() {
            let r = b.get_ref();
            self.check_identifier(&r.name, &format!("body[{i}].name"))?;
            if out.iter().any(|o| &o.name == r.name.get_ref()) {
                return Err(self.err(
                    r.name.span(),
                    &format!("body[{i}].name"),
                    "duplicated body name",
                ));
            }
            let frame = frames
                .iter()
                .position(|f| &f.name == r.frame.get_ref())
                .ok_or_else(|| {
                    self.err(
                        r.frame.span(),
                        &format!("body[{i}].frame"),
                        format!("frame `{}` does not exist", r.frame.get_ref()),
                    )
                })?;
            let mass = self.positive_parameter(
                &r.mass,
                &format!("body[{i}].mass"),
                symbols,
                Dimension::Mass,
                "mass",
            )?;
            let inertia_v = r.inertia.get_ref();
            if inertia_v.len() != 3 {
                return Err(self.err(
                    r.inertia.span(),
                    &format!("body[{i}].inertia"),
                    format!("expected the 3 diagonal entries, found {}", inertia_v.len()),
                ));
            }
            let mut inertia = Vec::new();
            for (k, c) in inertia_v.iter().enumerate() {
                inertia.push(self.positive_parameter(
                    c,
                    &format!("body[{i}].inertia[{k}]"),
                    symbols,
                    Dimension::Inertia,
                    "inertia (the tensor must be positive definite)",
                )?);
            }
            let products = self.products(r, i, symbols)?;
            let center_of_mass = self.vector(
                &r.center_of_mass,
                &format!("body[{i}].center_of_mass"),
                symbols,
                Dimension::Length,
            )?;
            let shape = self.shape(r, i, symbols)?;
            out.push(Body {
                name: r.name.get_ref().clone(),
                frame,
                mass,
                inertia: inertia.try_into().expect("three entries"),
                products,
                center_of_mass,
                shape,
            });
        }
        if out.is_empty() {
            return Err(self.err(0..0, "body", "the spec declares no body"));
        }
        Ok(out)
    }

    /// `products = [I_xy, I_xz, I_yz]`: parameters in an inertia's unit, of
    /// any sign; the whole tensor is checked at the defaults
    /// ([`Loader::tensor_errors`]).
    fn products(
        &self,
        r: &RawBody,
        i: usize,
        symbols: &Symbols,
    ) -> Result<Option<[String; 3]>, SpecError> {
        let Some(products) = &r.products else {
            return Ok(None);
        };
        let field = format!("body[{i}].products");
        if products.get_ref().len() != 3 {
            return Err(self.err(
                products.span(),
                &field,
                format!(
                    "expected the 3 products `[I_xy, I_xz, I_yz]`, found {}",
                    products.get_ref().len()
                ),
            ));
        }
        let mut out = Vec::new();
        for (k, c) in products.get_ref().iter().enumerate() {
            let p = self.parameter_in(
                c,
                &format!("{field}[{k}]"),
                symbols,
                Dimension::Inertia,
                "product of inertia",
            )?;
            out.push(p.name.clone());
        }
        Ok(Some(out.try_into().expect("three entries")))
    }

    /// An error for the first body whose inertia tensor at the spec's values
    /// is not positive definite (Sylvester's criterion on the leading
    /// minors); only a body with products can fail here, the diagonal being
    /// positive already.
    pub(super) fn tensor_errors(
        &self,
        raw: &RawSpec,
        bodies: &[Body],
        parameters: &[Parameter],
    ) -> Result<(), SpecError> {
        for (i, (body, r)) in bodies.iter().zip(&raw.body).enumerate() {
            let Some(products) = &r.get_ref().products else {
                continue;
            };
            let t = body.tensor(|n| value_of(parameters, n));
            let minor2 = t[0][0] * t[1][1] - t[0][1] * t[0][1];
            let det = t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[1][2])
                - t[0][1] * (t[0][1] * t[2][2] - t[1][2] * t[0][2])
                + t[0][2] * (t[0][1] * t[1][2] - t[1][1] * t[0][2]);
            if !(minor2 > 0.0 && det > 0.0) {
                return Err(self
                    .err(
                        products.span(),
                        &format!("body[{i}].products"),
                        format!(
                            "body `{}` has an inertia tensor that is not positive definite: \
                             its products are too large for its moments",
                            body.name
                        ),
                    )
                    .with_help(
                        "each product must satisfy I_xy^2 < I_xx I_yy (and so on), and the \
                         whole tensor a positive determinant",
                    ));
            }
        }
        Ok(())
    }

    pub(super) fn positive_parameter(
        &self,
        text: &S<String>,
        field: &str,
        symbols: &Symbols,
        dimension: Dimension,
        what: &str,
    ) -> Result<String, SpecError> {
        let p = self.parameter_in(text, field, symbols, dimension, what)?;
        let name = p.name.as_str();
        if p.value.is_nan() || p.value <= 0.0 {
            return Err(self.err(
                text.span(),
                field,
                format!("{what} `{name}` = {} must be positive", p.written_value),
            ));
        }
        Ok(name.to_string())
    }

    /// The parameter `text` names, which must be in `dimension`.
    fn parameter_in<'s>(
        &self,
        text: &S<String>,
        field: &str,
        symbols: &Symbols<'s>,
        dimension: Dimension,
        what: &str,
    ) -> Result<&'s Parameter, SpecError> {
        let name = text.get_ref().trim();
        let Some(p) = symbols.parameters.iter().find(|p| p.name == name) else {
            let mut e = self.err(text.span(), field, format!("`{name}` is not a parameter"));
            if let Some(n) = nearest(name, symbols.parameters.iter().map(|p| p.name.as_str())) {
                e = e.with_help(format!("did you mean `{n}`?"));
            }
            return Err(e);
        };
        if p.dimension != dimension {
            return Err(self.err(
                text.span(),
                field,
                format!(
                    "parameter `{name}` is in {}, a {what} must be in {}",
                    p.written_unit,
                    units::units_of(dimension)
                ),
            ));
        }
        Ok(p)
    }

    /// A warning for each body whose principal inertias break a triangle
    /// inequality. Only the defaults written in the spec are checked.
    pub(super) fn inertia_warnings(
        &self,
        raw: &RawSpec,
        bodies: &[Body],
        parameters: &[Parameter],
    ) -> Vec<SpecWarning> {
        let mut out = Vec::new();
        for (i, (body, r)) in bodies.iter().zip(&raw.body).enumerate() {
            let principal = principal_moments(body.tensor(|n| value_of(parameters, n)));
            let Some(a) = triangle_violation(principal) else {
                continue;
            };
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let (b, c) = (b.min(c), b.max(c));
            let message = if body.products.is_some() {
                format!(
                    "body `{}` has principal inertias that no rigid body has: {} kg m^2 \
                     exceeds {} + {} = {} kg m^2",
                    body.name,
                    short(principal[a]),
                    short(principal[b]),
                    short(principal[c]),
                    short(principal[b] + principal[c]),
                )
            } else {
                let axes = ["x", "y", "z"];
                let names = &body.inertia;
                format!(
                    "body `{}` has principal inertias that no rigid body has: `{}` = {} kg m^2 \
                     (about {}) exceeds `{}` + `{}` = {} kg m^2",
                    body.name,
                    names[a],
                    short(principal[a]),
                    axes[a],
                    names[b],
                    names[c],
                    short(principal[b] + principal[c]),
                )
            };
            let help = "a principal inertia is at most the sum of the other two, and equal \
                        to it for a thin plate normal to its axis; the spec loads as written, \
                        but a physics engine such as MuJoCo rejects such a body";
            out.push(
                SpecWarning::warning(
                    self.path,
                    self.text,
                    r.get_ref().inertia.span(),
                    format!("body[{i}].inertia"),
                    message,
                )
                .with_help(help),
            );
        }
        out
    }
}

/// A parameter's value by name (NaN for none: the loader has checked the names).
fn value_of(parameters: &[Parameter], name: &str) -> f64 {
    parameters
        .iter()
        .find(|p| p.name == name)
        .map_or(f64::NAN, |p| p.value)
}

/// The eigenvalues of a symmetric 3x3 tensor, in no particular order; the
/// diagonal itself when there are no products (so that a warning names the
/// axis).
pub fn principal_moments(t: [[f64; 3]; 3]) -> [f64; 3] {
    if t[0][1] == 0.0 && t[0][2] == 0.0 && t[1][2] == 0.0 {
        return [t[0][0], t[1][1], t[2][2]];
    }
    let m = nalgebra::Matrix3::from_fn(|i, j| t[i][j]);
    let e = nalgebra::SymmetricEigen::new(m).eigenvalues;
    [e[0], e[1], e[2]]
}

/// The axis (0, 1, 2) whose principal moment of inertia exceeds the sum of
/// the other two, if any: such a tensor may be positive definite, yet no
/// distribution of non-negative mass has it. At most one axis can fail.
///
/// Moments of a rigid body about its principal axes through any point satisfy
/// `I_a <= I_b + I_c` for every permutation, since `I_b + I_c - I_a` is twice
/// the body's second moment of mass along axis `a`. Equality is a body with
/// no extent along `a` (a thin plate); [`TRIANGLE_TOLERANCE`] lets it pass.
/// See docs/model.md 11.
pub fn triangle_violation(principal: [f64; 3]) -> Option<usize> {
    (0..3).find(|&a| {
        let others = principal[(a + 1) % 3] + principal[(a + 2) % 3];
        principal[a] > others * (1.0 + TRIANGLE_TOLERANCE)
    })
}

/// A number with at most four significant digits, without trailing zeros:
/// `8.33e-5`, `1.43e-5`.
pub(crate) fn short(x: f64) -> String {
    let s = format!("{x:.3e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_inequality() {
        // Table I's pectoral fin: I_y > I_x + I_z.
        assert_eq!(triangle_violation([0.3e-5, 8.33e-5, 1.13e-5]), Some(1));
        // Table I's tail and body.
        assert_eq!(triangle_violation([0.333e-5, 8.01e-5, 7.68e-5]), None);
        assert_eq!(triangle_violation([1045e-5, 1049e-5, 321e-5]), None);
        // A thin plate sits on the boundary, whatever the rounding.
        assert_eq!(
            triangle_violation([0.3e-5, 8.33e-5, 0.3e-5 + 8.33e-5]),
            None
        );
        assert_eq!(triangle_violation([0.3e-5, 8.33e-5, 8.63e-5]), None);
        // Just beyond it.
        assert_eq!(triangle_violation([1.0, 1.0, 2.0 + 1e-6]), Some(2));
        assert_eq!(triangle_violation([3.0, 1.0, 1.0]), Some(0));
        // Overflow of the sum cannot make a finite value fail.
        assert_eq!(triangle_violation([f64::MAX, f64::MAX, f64::MAX]), None);
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(8.33e-5), "8.33e-5");
        assert_eq!(short(0.3e-5 + 1.13e-5), "1.43e-5");
        assert_eq!(short(1e-2), "1e-2");
        assert_eq!(short(1.04567e-2), "1.046e-2");
    }
}
