//! The run-time choices: `[selector.*]` (which law a force uses) and
//! `[preset.*]` (named parameter values and choices).

use super::Loader;
use crate::raw::RawSpec;
use crate::units;
use crate::{ForceLaw, Parameter, Preset, Selector, SpecError, nearest};

impl Loader<'_> {
    pub(super) fn selectors(
        &self,
        raw: &RawSpec,
        laws: &[ForceLaw],
    ) -> Result<Vec<Selector>, SpecError> {
        let mut out = Vec::new();
        for (name, s) in &raw.selector {
            let r = s.get_ref();
            let field = format!("selector.{name}.options");
            if r.options.get_ref().is_empty() {
                return Err(self.err(
                    r.options.span(),
                    &field,
                    "a selector needs at least one option",
                ));
            }
            for (k, v) in &r.laws {
                if !r.options.get_ref().iter().any(|o| o.get_ref() == k) {
                    return Err(self.err(
                        v.span(),
                        &format!("selector.{name}.laws.{k}"),
                        format!("`{k}` is not an option of this selector"),
                    ));
                }
            }
            let mut first: Option<&ForceLaw> = None;
            let mut law_names = Vec::new();
            for o in r.options.get_ref() {
                if r.options
                    .get_ref()
                    .iter()
                    .filter(|x| x.get_ref() == o.get_ref())
                    .count()
                    > 1
                {
                    return Err(self.err(
                        o.span(),
                        &field,
                        format!("option `{}` is listed twice", o.get_ref()),
                    ));
                }
                let (law_name, span, law_field) = match r.laws.get(o.get_ref()) {
                    Some(l) => (
                        l.get_ref(),
                        l.span(),
                        format!("selector.{name}.laws.{}", o.get_ref()),
                    ),
                    None => (o.get_ref(), o.span(), field.clone()),
                };
                let Some(law) = laws.iter().find(|l| &l.name == law_name) else {
                    let mut e = self.err(
                        span,
                        &law_field,
                        format!("force law `{law_name}` does not exist"),
                    );
                    if let Some(n) = nearest(law_name, laws.iter().map(|l| l.name.as_str())) {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    }
                    return Err(e);
                };
                if let Some(f) = first
                    && (f.arguments != law.arguments || f.observed != law.observed)
                {
                    return Err(self.err(
                        span,
                        &law_field,
                        format!(
                            "options of one selector must share arguments and observed names; `{}` differs from `{}`",
                            law.name, f.name
                        ),
                    ));
                }
                first = first.or(Some(law));
                law_names.push(law_name.clone());
            }
            out.push(Selector {
                name: name.clone(),
                options: r
                    .options
                    .get_ref()
                    .iter()
                    .map(|o| o.get_ref().clone())
                    .collect(),
                laws: law_names,
                doc: r.doc.clone(),
            });
        }
        Ok(out)
    }

    pub(super) fn presets(
        &self,
        raw: &RawSpec,
        parameters: &[Parameter],
        selectors: &[Selector],
    ) -> Result<Vec<Preset>, SpecError> {
        let mut out = Vec::new();
        for (name, p) in &raw.preset {
            let r = p.get_ref();
            let mut values = Vec::new();
            for param in parameters {
                let Some(v) = r.parameters.get(&param.name) else {
                    continue;
                };
                let field = format!("preset.{name}.parameters.{}", param.name);
                if !v.get_ref().is_finite() {
                    return Err(self.err(v.span(), &field, "the value must be a finite number"));
                }
                // Written in the parameter's own unit, like its default.
                let factor = units::lookup(&param.written_unit).map_or(1.0, |(_, f)| f);
                values.push((param.name.clone(), v.get_ref() * factor));
            }
            if let Some((k, v)) = r
                .parameters
                .iter()
                .find(|(k, _)| parameters.iter().all(|p| &p.name != *k))
            {
                let mut e = self.err(
                    v.span(),
                    &format!("preset.{name}.parameters.{k}"),
                    format!("`{k}` is not a parameter"),
                );
                if let Some(n) = nearest(k, parameters.iter().map(|p| p.name.as_str())) {
                    e = e.with_help(format!("did you mean `{n}`?"));
                }
                return Err(e);
            }
            let mut chosen = Vec::new();
            for (k, v) in &r.selectors {
                let field = format!("preset.{name}.selectors.{k}");
                let Some(s) = selectors.iter().find(|s| &s.name == k) else {
                    let mut e = self.err(v.span(), &field, format!("`{k}` is not a selector"));
                    if let Some(n) = nearest(k, selectors.iter().map(|s| s.name.as_str())) {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    }
                    return Err(e);
                };
                if !s.options.contains(v.get_ref()) {
                    let mut e = self.err(
                        v.span(),
                        &field,
                        format!("`{}` is not an option of `{k}`", v.get_ref()),
                    );
                    if let Some(n) = nearest(v.get_ref(), s.options.iter().map(String::as_str)) {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    } else {
                        e = e.with_help(format!("the options are {}", s.options.join(", ")));
                    }
                    return Err(e);
                }
            }
            for s in selectors {
                if let Some(v) = r.selectors.get(&s.name) {
                    chosen.push((s.name.clone(), v.get_ref().clone()));
                }
            }
            out.push(Preset {
                name: name.clone(),
                doc: r.doc.clone(),
                parameters: values,
                selectors: chosen,
            });
        }
        Ok(out)
    }
}
