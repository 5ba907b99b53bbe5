//! The loader: TOML text -> [`Spec`], one stage per file, each stage
//! checking what it reads and pointing errors into the file.

mod bodies;
mod choices;
mod derivation;
mod energy;
mod forces;
mod frames;
mod laws;
mod shapes;
mod symbols;

use std::collections::HashMap;
use std::ops::Range;

use crate::raw::{RawSpec, S};
use crate::{
    BOXFISH_SPEC, BOXFISH_SPEC_PATH, CART_ARM_SPEC, CART_ARM_SPEC_PATH, CONSTANTS, ENERGY_BUILTINS,
    FUNCTIONS, KINEMATIC_BUILTINS, Spec, SpecError, nearest,
};
pub use bodies::{TRIANGLE_TOLERANCE, principal_moments, triangle_violation};
pub(crate) use symbols::Symbols;

pub(crate) struct Loader<'a> {
    pub(crate) path: &'a str,
    pub(crate) text: &'a str,
}

impl Loader<'_> {
    pub(super) fn err(
        &self,
        span: Range<usize>,
        field: &str,
        message: impl Into<String>,
    ) -> SpecError {
        SpecError::error(self.path, self.text, span, field, message)
    }

    pub(crate) fn load(&self) -> Result<Spec, SpecError> {
        let raw: RawSpec = toml::from_str(self.text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let message = e.message().trim().to_string();
            let field = enclosing_table(self.text, span.start);
            self.err(span, &field, message)
        })?;

        let coordinates = self.variables(&raw.coordinate, "coordinate")?;
        let inputs = self.variables(&raw.input, "input")?;
        let parameters = self.parameters(&raw)?;

        // Every name must be unique across coordinates, inputs and parameters.
        let mut seen: HashMap<&str, &str> = HashMap::new();
        for (kind, list) in [("coordinate", &raw.coordinate), ("input", &raw.input)] {
            for (i, v) in list.iter().enumerate() {
                let name = v.get_ref().name.get_ref().as_str();
                if let Some(prev) = seen.insert(name, kind) {
                    return Err(self.err(
                        v.get_ref().name.span(),
                        &format!("{kind}[{i}].name"),
                        format!("`{name}` is already declared as a {prev}"),
                    ));
                }
            }
        }
        for (i, p) in raw.parameter.iter().enumerate() {
            let name = p.get_ref().name.get_ref().as_str();
            if let Some(prev) = seen.insert(name, "parameter") {
                return Err(self.err(
                    p.get_ref().name.span(),
                    &format!("parameter[{i}].name"),
                    format!("duplicated parameter: `{name}` is already declared as a {prev}"),
                ));
            }
        }
        for name in seen.keys() {
            if KINEMATIC_BUILTINS.contains(name)
                || ENERGY_BUILTINS.contains(name)
                || CONSTANTS.iter().any(|(c, _)| c == name)
                || FUNCTIONS.iter().any(|(f, _)| f == name)
            {
                let span = self.find_name_span(&raw, name);
                return Err(self.err(
                    span,
                    "name",
                    format!(
                        "`{name}` is a built-in name of the law language and cannot be declared"
                    ),
                ));
            }
        }

        let symbols = Symbols {
            coordinates: &coordinates,
            inputs: &inputs,
            parameters: &parameters,
        };
        let frames = self.frames(&raw, &symbols)?;
        let bodies = self.bodies(&raw, &frames, &symbols)?;
        self.tensor_errors(&raw, &bodies, &parameters)?;
        // Warnings in the order of the file.
        let mut warnings = self.inertia_warnings(&raw, &bodies, &parameters);
        warnings.extend(self.shape_warnings(&raw.body, &bodies, &parameters));
        warnings.sort_by_key(|w| w.span().start);
        let potential = match &raw.lagrangian.get_ref().potential {
            Some(p) => {
                // The potential is a function of the coordinates, inputs and parameters.
                let start = p.span().start + 1;
                self.parse_expression(
                    p.get_ref(),
                    start,
                    "lagrangian.potential",
                    &|n: &str| symbols.dimension(n).is_some(),
                    &|| symbols.all_names().map(str::to_string).collect(),
                )?;
                p.get_ref().clone()
            }
            None => "0".to_string(),
        };
        let rule = raw.lagrangian.get_ref().rule.get_ref();
        if rule != "kinetic-energy-of-bodies" {
            return Err(self.err(
                raw.lagrangian.get_ref().rule.span(),
                "lagrangian.rule",
                format!("unknown Lagrangian rule `{rule}`; expected `kinetic-energy-of-bodies`"),
            ));
        }
        let force_laws = self.force_laws(&raw, &symbols)?;
        let selectors = self.selectors(&raw, &force_laws)?;
        let forces = self.forces(&raw, &frames, &force_laws, &selectors, &symbols)?;
        let energy_laws = self.energy_laws(&raw, &symbols)?;
        let fluid_energies = self.fluid_energies(&raw, &frames, &energy_laws, &symbols)?;
        let fluid_energy_scale = match &raw.lagrangian.get_ref().fluid_energy_scale {
            None => None,
            Some(s) => {
                let name = s.get_ref().trim();
                if symbols.parameters.iter().all(|p| p.name != name) {
                    let mut e = self.err(
                        s.span(),
                        "lagrangian.fluid_energy_scale",
                        format!("`{name}` is not a parameter"),
                    );
                    if let Some(n) =
                        nearest(name, symbols.parameters.iter().map(|p| p.name.as_str()))
                    {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    }
                    return Err(e);
                }
                Some(name.to_string())
            }
        };
        let presets = self.presets(&raw, &parameters, &selectors)?;
        let derivation = self.derivation(&raw, frames.len())?;

        Ok(Spec {
            path: self.path.to_string(),
            text: self.text.to_string(),
            name: raw.model.get_ref().name.get_ref().clone(),
            doc: raw.model.get_ref().doc.clone(),
            body_length: self.body_length(&raw)?,
            coordinates,
            inputs,
            parameters,
            frames,
            bodies,
            potential,
            selectors,
            force_laws,
            forces,
            energy_laws,
            fluid_energies,
            fluid_energy_scale,
            presets,
            warnings,
            derivation,
        })
    }

    pub(super) fn find_name_span(&self, raw: &RawSpec, name: &str) -> Range<usize> {
        raw.coordinate
            .iter()
            .chain(raw.input.iter())
            .map(|v| &v.get_ref().name)
            .chain(raw.parameter.iter().map(|p| &p.get_ref().name))
            .find(|n| n.get_ref() == name)
            .map_or(0..0, |n| n.span())
    }

    pub(super) fn check_identifier(&self, name: &S<String>, field: &str) -> Result<(), SpecError> {
        let s = name.get_ref();
        let ok = s
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if ok {
            Ok(())
        } else {
            Err(self.err(
                name.span(),
                field,
                "a name must start with a letter and hold only letters, digits and `_`",
            ))
        }
    }
}

/// The `[table]` or `[[array]]` header above a byte offset, for syntax
/// errors: `body[3]` for the fourth `[[body]]`, and `body[3].shape` when the
/// offset is inside an inline table `shape = { ... }` on its line.
fn enclosing_table(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let header = before
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['));
    let Some(header) = header else {
        return "(top level)".to_string();
    };
    let name = header.trim_matches(|c| c == '[' || c == ']').to_string();
    let mut field = if header.starts_with("[[") {
        let n = before
            .lines()
            .filter(|l| l.trim() == header)
            .count()
            .saturating_sub(1);
        format!("{name}[{n}]")
    } else {
        name
    };
    // The line up to and with the character at the offset (a `{` itself).
    let at = offset.min(text.len());
    let end = at + text[at..].chars().next().map_or(0, char::len_utf8);
    let line = text[..end].rsplit('\n').next().unwrap_or("");
    if let Some((key, _)) = line.split_once('{')
        && let Some(key) = key.trim().strip_suffix('=')
    {
        field = format!("{field}.{}", key.trim());
    }
    field
}

impl Spec {
    /// Parse and validate a spec. `path` is only used in error messages.
    pub fn parse(path: &str, text: &str) -> Result<Spec, SpecError> {
        Loader { path, text }.load()
    }

    /// The shipped boxfish spec.
    pub fn boxfish() -> Spec {
        Spec::parse(BOXFISH_SPEC_PATH, BOXFISH_SPEC).expect("the shipped boxfish spec is valid")
    }

    /// The shipped cart-arm spec.
    pub fn cart_arm() -> Spec {
        Spec::parse(CART_ARM_SPEC_PATH, CART_ARM_SPEC).expect("the shipped cart-arm spec is valid")
    }
}
