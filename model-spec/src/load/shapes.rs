//! A body's `shape`: how it is drawn. Its kind and axis, its size and
//! centre as expressions of the parameters, checked at the spec's defaults,
//! and the warning for a shape whose inertia as a uniform solid is far from
//! the body's. Nothing here reaches the dynamics.

use super::bodies::short;
use super::{Loader, Symbols};
use crate::raw::{RawBody, RawShape, S};
use crate::{
    Axis, Body, Parameter, SHAPE_INERTIA_FACTOR, Shape, ShapeExpr, ShapeKind, SpecError,
    SpecWarning, nearest, shape_inertia,
};

/// The spec's words for the kinds, in the order of [`ShapeKind`].
const KINDS: [&str; 4] = ["box", "ellipsoid", "cylinder", "plate"];

impl Loader<'_> {
    /// The drawing shape of body `i`, if the spec gives one.
    pub(super) fn shape(
        &self,
        body: &RawBody,
        i: usize,
        symbols: &Symbols,
    ) -> Result<Option<Shape>, SpecError> {
        let Some(raw) = &body.shape else {
            return Ok(None);
        };
        let r: &RawShape = raw.get_ref();
        let field = format!("body[{i}].shape");
        let kind = self.shape_kind(r, &field)?;
        let size = r.size.get_ref();
        if size.len() != 3 {
            return Err(self.err(
                r.size.span(),
                &format!("{field}.size"),
                format!(
                    "expected the 3 full extents along x, y and z, found {}",
                    size.len()
                ),
            ));
        }
        let mut sizes = Vec::new();
        for (k, s) in size.iter().enumerate() {
            sizes.push(self.shape_expr(s, &format!("{field}.size[{k}]"), symbols)?);
        }
        let sizes: [ShapeExpr; 3] = sizes.try_into().expect("three extents");
        self.check_extents(&kind, &sizes, symbols.parameters)?;
        // Without a centre, the shape sits on the body's centre of mass.
        let (center, center_field) = match &r.center {
            Some(c) => (c, format!("{field}.center")),
            None => (&body.center_of_mass, format!("body[{i}].center_of_mass")),
        };
        if center.get_ref().len() != 3 {
            return Err(self.err(
                center.span(),
                &center_field,
                format!("expected 3 components, found {}", center.get_ref().len()),
            ));
        }
        let mut centre = Vec::new();
        for (k, c) in center.get_ref().iter().enumerate() {
            let e = self.shape_expr(c, &format!("{center_field}[{k}]"), symbols)?;
            let v = e.value(&|n: &str| default_of(symbols.parameters, n));
            if !v.is_finite() {
                return Err(self.err(
                    e.span.clone(),
                    &e.field,
                    format!("the centre is {v} at the spec's defaults; it must be finite"),
                ));
            }
            centre.push(e);
        }
        Ok(Some(Shape {
            kind,
            size: sizes,
            center: centre.try_into().expect("three components"),
        }))
    }

    /// The kind, with the axis a cylinder needs and nothing else has.
    fn shape_kind(&self, r: &RawShape, field: &str) -> Result<ShapeKind, SpecError> {
        let word = r.kind.get_ref().trim();
        let kind = match word {
            "box" => ShapeKind::Box,
            "ellipsoid" => ShapeKind::Ellipsoid,
            "plate" => ShapeKind::Plate,
            "cylinder" => {
                let Some(axis) = &r.axis else {
                    return Err(self
                        .err(
                            r.kind.span(),
                            &format!("{field}.axis"),
                            "a cylinder needs the axis it extends along",
                        )
                        .with_help("add `axis = \"x\"` (or `\"y\"`, `\"z\"`) to the shape"));
                };
                let axis = match axis.get_ref().trim() {
                    "x" => Axis::X,
                    "y" => Axis::Y,
                    "z" => Axis::Z,
                    _ => {
                        return Err(self.err(
                            axis.span(),
                            &format!("{field}.axis"),
                            "axis must be `x`, `y` or `z`",
                        ));
                    }
                };
                ShapeKind::Cylinder(axis)
            }
            _ => {
                let mut e = self.err(
                    r.kind.span(),
                    &format!("{field}.kind"),
                    format!(
                        "unknown shape kind `{word}`; expected one of {}",
                        KINDS.map(|k| format!("`{k}`")).join(", ")
                    ),
                );
                if let Some(n) = nearest(word, KINDS) {
                    e = e.with_help(format!("did you mean `{n}`?"));
                }
                return Err(e);
            }
        };
        if let (Some(axis), false) = (&r.axis, matches!(kind, ShapeKind::Cylinder(_))) {
            return Err(self.err(
                axis.span(),
                &format!("{field}.axis"),
                format!("only a cylinder has an axis; a {} has none", kind.name()),
            ));
        }
        Ok(kind)
    }

    /// One expression of a shape: numbers, constants, functions and
    /// parameters, nothing that moves.
    fn shape_expr(
        &self,
        text: &S<String>,
        field: &str,
        symbols: &Symbols,
    ) -> Result<ShapeExpr, SpecError> {
        // The span of the string value includes its quotes; point inside them.
        let span = text.span();
        let inner = (span.start + 1).min(span.end)..span.end.saturating_sub(1).max(span.start);
        let written = text.get_ref();
        let trimmed = written.trim();
        let lead = written.len() - written.trim_start().len();
        let start = (inner.start + lead).min(inner.end);
        let expr_span = start..(start + trimmed.len()).min(inner.end);
        // Every name parses, so that one that is not a parameter is named as such.
        let tree = self.parse_expression(trimmed, start, field, &|_| true, &Vec::new)?;
        tree.try_map_names(&mut |name: &String, at| {
            if symbols.parameters.iter().any(|p| &p.name == name) {
                return Ok(());
            }
            let at = start + at.start..start + at.end;
            let mut e = self.err(
                at,
                field,
                format!("`{name}` is not a parameter; a shape reads only parameters and numbers"),
            );
            if let Some(n) = nearest(name, symbols.parameters.iter().map(|p| p.name.as_str())) {
                e = e.with_help(format!("did you mean `{n}`?"));
            }
            Err(e)
        })?;
        Ok(ShapeExpr {
            text: trimmed.to_string(),
            span: expr_span,
            field: field.to_string(),
            tree,
        })
    }

    /// Every extent positive at the spec's defaults; a plate may have one 0.
    fn check_extents(
        &self,
        kind: &ShapeKind,
        sizes: &[ShapeExpr; 3],
        parameters: &[Parameter],
    ) -> Result<(), SpecError> {
        let mut zero: Option<&ShapeExpr> = None;
        for s in sizes {
            let v = s.value(&|n: &str| default_of(parameters, n));
            if v > 0.0 && v.is_finite() {
                continue;
            }
            if v == 0.0 && *kind == ShapeKind::Plate && zero.is_none() {
                zero = Some(s);
                continue;
            }
            let message = if v == 0.0 && *kind == ShapeKind::Plate {
                format!(
                    "the extent is 0 m at the spec's defaults, and so is `{}`: a plate may be flat \
                     along one axis only",
                    zero.map_or("", |z| z.field.as_str())
                )
            } else {
                format!(
                    "the extent is {v} m at the spec's defaults; it must be positive{}",
                    if *kind == ShapeKind::Plate {
                        " (or 0 along one axis, for a plate)"
                    } else {
                        ""
                    }
                )
            };
            return Err(self.err(s.span.clone(), &s.field, message));
        }
        Ok(())
    }

    /// A warning for each body whose principal inertia on some axis is more
    /// than [`SHAPE_INERTIA_FACTOR`] times larger or smaller than that of its
    /// shape as a uniform solid of the body's mass. Only the spec's defaults
    /// are checked.
    pub(super) fn shape_warnings(
        &self,
        raw: &[S<RawBody>],
        bodies: &[Body],
        parameters: &[Parameter],
    ) -> Vec<SpecWarning> {
        let value = |n: &str| default_of(parameters, n);
        let mut out = Vec::new();
        for (i, (body, r)) in bodies.iter().zip(raw).enumerate() {
            let (Some(shape), Some(raw_shape)) = (&body.shape, &r.get_ref().shape) else {
                continue;
            };
            let size = shape.size.each_ref().map(|s| s.value(&value));
            let center = shape.center.each_ref().map(|c| c.value(&value));
            let com = body
                .center_of_mass
                .each_ref()
                .map(|t| t.coefficient * t.symbol.as_deref().map_or(1.0, value));
            let offset = [0, 1, 2].map(|k| center[k] - com[k]);
            let solid = shape_inertia(&shape.kind, size, offset, value(&body.mass));
            let axes = ["x", "y", "z"];
            let mut off = Vec::new();
            for k in 0..3 {
                let spec = value(&body.inertia[k]);
                let ratio = (spec / solid[k]).max(solid[k] / spec);
                if ratio > SHAPE_INERTIA_FACTOR {
                    let than = if spec > solid[k] { "larger" } else { "smaller" };
                    off.push(format!(
                        "about {}, `{}` = {} kg m^2 is {ratio:.3} times {than} than the shape's {} \
                         kg m^2",
                        axes[k],
                        body.inertia[k],
                        short(spec),
                        short(solid[k]),
                    ));
                }
            }
            if off.is_empty() {
                continue;
            }
            let message = format!(
                "body `{}` has an inertia more than {SHAPE_INERTIA_FACTOR} times off that of its \
                 {} shape taken as a uniform solid of its mass: {}",
                body.name,
                shape.kind.name(),
                off.join("; "),
            );
            let help = "the shape only draws the body and never enters the dynamics; a shape \
                        whose uniform-solid inertia is this far from the body's is drawn the \
                        wrong size, or the inertia is not what the body is (a factor of 4 in \
                        inertia is a factor of 2 in radius of gyration)";
            out.push(
                SpecWarning::warning(
                    self.path,
                    self.text,
                    raw_shape.span(),
                    format!("body[{i}].shape"),
                    message,
                )
                .with_help(help),
            );
        }
        out
    }
}

/// The default value (SI) of parameter `name`, NaN for any other name.
fn default_of(parameters: &[Parameter], name: &str) -> f64 {
    parameters
        .iter()
        .find(|p| p.name == name)
        .map_or(f64::NAN, |p| p.value)
}
