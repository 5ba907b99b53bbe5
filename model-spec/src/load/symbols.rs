//! The declared names: coordinates, inputs and parameters (converted to SI),
//! and the lookup of a name's dimension that every later stage uses.

use super::Loader;
use crate::raw::{self, RawSpec, S};
use crate::units::{self, Dimension};
use crate::{Parameter, ParameterRange, SpecError, Variable};

impl Loader<'_> {
    pub(super) fn variables(
        &self,
        list: &[S<raw::RawNamed>],
        kind: &str,
    ) -> Result<Vec<Variable>, SpecError> {
        let mut out = Vec::new();
        for (i, v) in list.iter().enumerate() {
            let r = v.get_ref();
            self.check_identifier(&r.name, &format!("{kind}[{i}].name"))?;
            let unit = match &r.unit {
                Some(u) => {
                    let Some((dim, factor)) = units::lookup(u.get_ref()) else {
                        return Err(self.err(
                            u.span(),
                            &format!("{kind}[{i}].unit"),
                            "unknown unit; expected `m` or `rad`",
                        ));
                    };
                    if !matches!(dim, Dimension::Length | Dimension::Angle) || factor != 1.0 {
                        return Err(self.err(
                            u.span(),
                            &format!("{kind}[{i}].unit"),
                            "a coordinate or input must be in `m` or `rad`",
                        ));
                    }
                    u.get_ref().clone()
                }
                None => {
                    return Err(self.err(
                        v.span(),
                        &format!("{kind}[{i}].unit"),
                        format!("`{}` has no unit; expected `m` or `rad`", r.name.get_ref()),
                    ));
                }
            };
            out.push(Variable {
                name: r.name.get_ref().clone(),
                unit,
                doc: r.doc.clone(),
            });
        }
        Ok(out)
    }

    pub(super) fn parameters(&self, raw: &RawSpec) -> Result<Vec<Parameter>, SpecError> {
        let mut out = Vec::new();
        for (i, p) in raw.parameter.iter().enumerate() {
            let r = p.get_ref();
            self.check_identifier(&r.name, &format!("parameter[{i}].name"))?;
            let Some(unit) = &r.unit else {
                return Err(self
                    .err(
                        p.span(),
                        &format!("parameter[{i}].unit"),
                        format!("parameter `{}` has no unit", r.name.get_ref()),
                    )
                    .with_help(format!("add `unit = ...`, one of {}", units::known_units())));
            };
            let Some((dimension, factor)) = units::lookup(unit.get_ref()) else {
                return Err(self
                    .err(
                        unit.span(),
                        &format!("parameter[{i}].unit"),
                        format!("unknown unit for parameter `{}`", r.name.get_ref()),
                    )
                    .with_help(format!("expected one of {}", units::known_units())));
            };
            let value = *r.value.get_ref();
            if !value.is_finite() {
                return Err(self.err(
                    r.value.span(),
                    &format!("parameter[{i}].value"),
                    "the value must be a finite number",
                ));
            }
            let range = match &r.range {
                None => ParameterRange::default_for(dimension),
                Some(written) => match written.get_ref().as_slice() {
                    &[low, high] if !low.is_nan() && !high.is_nan() && low < high => {
                        ParameterRange {
                            low: low * factor,
                            high: high * factor,
                            open_low: false,
                        }
                    }
                    _ => {
                        return Err(self.err(
                            written.span(),
                            &format!("parameter[{i}].range"),
                            "the range must be `[low, high]` with low < high (in the parameter's unit; `-inf` and `inf` for no bound)",
                        ));
                    }
                },
            };
            if !range.contains(value * factor) {
                let (field, span) = match &r.range {
                    Some(w) => (format!("parameter[{i}].range"), w.span()),
                    None => (format!("parameter[{i}].value"), r.value.span()),
                };
                return Err(self
                    .err(
                        span,
                        &field,
                        format!(
                            "the value of `{}` is outside its range {}",
                            r.name.get_ref(),
                            range.describe(dimension.si_unit())
                        ),
                    )
                    .with_help(
                        "a mass, length, area, inertia or density must be positive unless the parameter gives `range = [low, high]` (e.g. `range = [-inf, 0]` for a position behind the centre of mass)",
                    ));
            }
            out.push(Parameter {
                name: r.name.get_ref().clone(),
                value: value * factor,
                si_unit: dimension.si_unit(),
                written_value: value,
                written_unit: unit.get_ref().clone(),
                doc: r.doc.clone(),
                dimension,
                range,
            });
        }
        Ok(out)
    }

    /// `[model] body_length`, in m.
    pub(super) fn body_length(&self, raw: &RawSpec) -> Result<Option<f64>, SpecError> {
        let Some(written) = &raw.model.get_ref().body_length else {
            return Ok(None);
        };
        let text = written.get_ref().trim();
        let parsed = text.split_once(' ').and_then(|(number, unit)| {
            let x: f64 = number.trim().parse().ok()?;
            match units::lookup(unit)? {
                (Dimension::Length, factor) if x.is_finite() && x > 0.0 => Some(x * factor),
                _ => None,
            }
        });
        parsed.map(Some).ok_or_else(|| {
            self.err(
                written.span(),
                "model.body_length",
                format!("`{text}` is not a positive length"),
            )
            .with_help("write the number and a length unit, e.g. `body_length = \"0.41 m\"`")
        })
    }
}

/// The names a spec declares, with their dimensions.
pub(crate) struct Symbols<'a> {
    pub(crate) coordinates: &'a [Variable],
    pub(crate) inputs: &'a [Variable],
    pub(crate) parameters: &'a [Parameter],
}

impl Symbols<'_> {
    pub(super) fn dimension(&self, name: &str) -> Option<Dimension> {
        let var_dim = |v: &Variable| {
            if v.unit == "rad" {
                Dimension::Angle
            } else {
                Dimension::Length
            }
        };
        self.coordinates
            .iter()
            .chain(self.inputs.iter())
            .find(|v| v.name == name)
            .map(var_dim)
            .or_else(|| {
                self.parameters
                    .iter()
                    .find(|p| p.name == name)
                    .map(|p| p.dimension)
            })
    }

    pub(super) fn all_names(&self) -> impl Iterator<Item = &str> {
        self.coordinates
            .iter()
            .chain(self.inputs.iter())
            .map(|v| v.name.as_str())
            .chain(self.parameters.iter().map(|p| p.name.as_str()))
    }
}
