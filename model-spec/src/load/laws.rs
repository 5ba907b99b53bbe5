//! `[[force_law]]`: definitions checked in order, each expression parsed
//! against the names it may read, and the binding of a law's arguments.

use std::collections::BTreeMap;
use std::ops::Range;

use super::{Loader, Symbols};
use crate::raw::{RawSpec, S};
use crate::{
    CONSTANTS, Definition, FORCE_OUTPUTS, FUNCTIONS, ForceLaw, KINEMATIC_BUILTINS, SpecError, expr,
    nearest,
};

impl Loader<'_> {
    /// Parse one expression, checking its names; `offset` is where its text
    /// starts in the file, so that an error points into the file.
    pub(super) fn parse_expression(
        &self,
        text: &str,
        offset: usize,
        field: &str,
        is_variable: &dyn Fn(&str) -> bool,
        names: &dyn Fn() -> Vec<String>,
    ) -> Result<expr::Expr, SpecError> {
        let ctx = expr::Context {
            is_variable,
            functions: FUNCTIONS,
        };
        expr::parse(text, &ctx).map_err(|e| {
            let span = offset + e.span.start..offset + e.span.end;
            let kind = if e.unknown_name.is_some() {
                ""
            } else {
                "malformed expression: "
            };
            let mut err = self.err(span, field, format!("{kind}{}", e.message));
            if let Some(name) = &e.unknown_name {
                let is_fn = e.message.contains("function");
                let candidates: Vec<String> = if is_fn {
                    FUNCTIONS.iter().map(|(f, _)| f.to_string()).collect()
                } else {
                    names()
                };
                if let Some(n) = nearest(name, candidates.iter().map(String::as_str)) {
                    err = err.with_help(format!("did you mean `{n}`?"));
                } else if is_fn {
                    let all: Vec<&str> = FUNCTIONS.iter().map(|(f, _)| *f).collect();
                    err = err.with_help(format!("the functions are {}", all.join(", ")));
                }
            }
            err
        })
    }

    pub(super) fn force_laws(
        &self,
        raw: &RawSpec,
        symbols: &Symbols,
    ) -> Result<Vec<ForceLaw>, SpecError> {
        let mut out: Vec<ForceLaw> = Vec::new();
        for (i, l) in raw.force_law.iter().enumerate() {
            let r = l.get_ref();
            if out.iter().any(|o| &o.name == r.name.get_ref()) {
                return Err(self.err(
                    r.name.span(),
                    &format!("force_law[{i}].name"),
                    "duplicated force law name",
                ));
            }
            let mut defined: Vec<String> = Vec::new();
            for (k, a) in r.arguments.iter().enumerate() {
                self.check_identifier(a, &format!("force_law[{i}].arguments[{k}]"))?;
                if symbols.dimension(a.get_ref()).is_some() || defined.contains(a.get_ref()) {
                    return Err(self.err(
                        a.span(),
                        &format!("force_law[{i}].arguments[{k}]"),
                        format!("argument `{}` shadows another name", a.get_ref()),
                    ));
                }
                defined.push(a.get_ref().clone());
            }
            let base = match &r.extends {
                None => None,
                Some(b) => Some(out.iter().find(|o| &o.name == b.get_ref()).ok_or_else(|| {
                    let mut e = self.err(
                        b.span(),
                        &format!("force_law[{i}].extends"),
                        format!("force law `{}` is not defined above this one", b.get_ref()),
                    );
                    if let Some(n) = nearest(b.get_ref(), out.iter().map(|o| o.name.as_str())) {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    }
                    e
                })?),
            };
            if let Some(b) = base
                && !r.arguments.is_empty()
            {
                return Err(self.err(
                    r.arguments[0].span(),
                    &format!("force_law[{i}].arguments"),
                    format!("an extending law takes the arguments of `{}`", b.name),
                ));
            }
            if let Some(b) = base {
                defined.clone_from(&b.arguments);
            }
            let inherited = base.map_or_else(Vec::new, |b| b.definitions.clone());
            let lines: Vec<(&S<String>, String)> = r
                .definitions
                .get_ref()
                .iter()
                .enumerate()
                .map(|(k, d)| (d, format!("force_law[{i}].definitions[{k}]")))
                .collect();
            let definitions =
                self.definitions(inherited, &lines, &defined, symbols, KINEMATIC_BUILTINS)?;
            for out_name in FORCE_OUTPUTS {
                if !definitions.iter().any(|d| d.name == out_name) {
                    return Err(self.err(
                        r.definitions.span(),
                        &format!("force_law[{i}].definitions"),
                        format!(
                            "force law `{}` never defines `{out_name}`",
                            r.name.get_ref()
                        ),
                    ));
                }
            }
            if let Some(b) = base
                && !r.observed.is_empty()
            {
                return Err(self.err(
                    r.observed[0].span(),
                    &format!("force_law[{i}].observed"),
                    format!("an extending law observes what `{}` observes", b.name),
                ));
            }
            for (k, o) in r.observed.iter().enumerate() {
                if !definitions.iter().any(|d| &d.name == o.get_ref()) {
                    return Err(self.err(
                        o.span(),
                        &format!("force_law[{i}].observed[{k}]"),
                        format!("observed `{}` is not defined by this law", o.get_ref()),
                    ));
                }
            }
            out.push(ForceLaw {
                name: r.name.get_ref().clone(),
                doc: r.doc.clone(),
                arguments: match base {
                    Some(b) => b.arguments.clone(),
                    None => r.arguments.iter().map(|a| a.get_ref().clone()).collect(),
                },
                observed: match base {
                    Some(b) => b.observed.clone(),
                    None => r.observed.iter().map(|o| o.get_ref().clone()).collect(),
                },
                definitions,
            });
        }
        Ok(out)
    }

    /// Check the lines `name = expression` of a law, after the `inherited`
    /// definitions of the law it extends (empty for a law of its own). Each
    /// expression may use the law's `arguments`, the parameters, the
    /// `builtins`, the constants and the names defined above it. A line that
    /// names an inherited definition replaces it in place (and then sees only
    /// the names above that place); any other name is defined once.
    pub(super) fn definitions(
        &self,
        inherited: Vec<Definition>,
        lines: &[(&S<String>, String)],
        arguments: &[String],
        symbols: &Symbols,
        builtins: &[&str],
    ) -> Result<Vec<Definition>, SpecError> {
        let n_inherited = inherited.len();
        let mut definitions = inherited;
        for (d, field) in lines {
            let line = d.get_ref();
            // The span of the string value includes its quotes; point inside them.
            let span = d.span();
            let inner = (span.start + 1).min(span.end)..span.end.saturating_sub(1).max(span.start);
            let Some((name, expression)) = line.split_once('=') else {
                return Err(self.err(inner, field, "expected `name = expression`"));
            };
            let name_s = name.trim();
            let name_offset = inner.start + line.find(name_s).unwrap_or(0);
            let name_span = name_offset..name_offset + name_s.len();
            let ok = name_s
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && name_s
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !ok {
                return Err(self.err(name_span, field, "expected a name before `=`"));
            }
            let replaces = definitions[..n_inherited]
                .iter()
                .position(|x| x.name == name_s);
            let own_twice = definitions[n_inherited..].iter().any(|x| x.name == name_s);
            if own_twice
                || (replaces.is_none() && arguments.iter().any(|n| n == name_s))
                || symbols.dimension(name_s).is_some()
                || builtins.contains(&name_s)
                || CONSTANTS.iter().any(|(c, _)| *c == name_s)
            {
                return Err(self.err(
                    name_span,
                    field,
                    format!("`{name_s}` is already defined; each name is defined once"),
                ));
            }
            let expr_offset = inner.start + line.len() - expression.len();
            let lead = expression.len() - expression.trim_start().len();
            let expr_trim = expression.trim();
            let expr_span = expr_offset + lead..expr_offset + lead + expr_trim.len();
            if expr_trim.is_empty() {
                return Err(self.err(inner, field, "the expression after `=` is empty"));
            }
            let above: Vec<String> = definitions[..replaces.unwrap_or(definitions.len())]
                .iter()
                .map(|x| x.name.clone())
                .collect();
            let tree = self.parse_expression(
                expr_trim,
                expr_span.start,
                field,
                &|n: &str| {
                    above.iter().any(|d| d == n)
                        || arguments.iter().any(|d| d == n)
                        || symbols.parameters.iter().any(|p| p.name == n)
                        || builtins.contains(&n)
                        || CONSTANTS.iter().any(|(c, _)| *c == n)
                },
                &|| {
                    let mut names: Vec<String> = above.clone();
                    names.extend(arguments.iter().cloned());
                    names.extend(symbols.parameters.iter().map(|p| p.name.clone()));
                    names.extend(builtins.iter().map(|s| s.to_string()));
                    names
                },
            )?;
            let definition = Definition {
                name: name_s.to_string(),
                expression: expr_trim.to_string(),
                span: expr_span,
                field: field.clone(),
                tree,
            };
            match replaces {
                Some(p) => definitions[p] = definition,
                None => definitions.push(definition),
            }
        }
        Ok(definitions)
    }

    /// Arguments of the arguments of the law of a `[[force]]` or a
    /// `[[fluid_energy]]`: each a number or a parameter, every one the law
    /// takes and no other.
    pub(super) fn bind_arguments(
        &self,
        given: &BTreeMap<String, S<String>>,
        law_name: &str,
        law_arguments: &[String],
        entry_span: Range<usize>,
        field: &str,
        symbols: &Symbols,
    ) -> Result<BTreeMap<String, String>, SpecError> {
        for a in law_arguments {
            if !given.contains_key(a) {
                return Err(self.err(
                    entry_span,
                    &format!("{field}.arguments"),
                    format!("law `{law_name}` needs the argument `{a}`"),
                ));
            }
        }
        let mut arguments = BTreeMap::new();
        for (k, v) in given {
            let field = format!("{field}.arguments.{k}");
            if !law_arguments.contains(k) {
                return Err(self.err(
                    v.span(),
                    &field,
                    format!("law `{law_name}` takes no argument `{k}`"),
                ));
            }
            let text = v.get_ref().trim();
            if text.parse::<f64>().is_err() && symbols.parameters.iter().all(|p| p.name != text) {
                let mut e = self.err(
                    v.span(),
                    &field,
                    format!("unknown symbol `{text}`: an argument is a number or a parameter"),
                );
                if let Some(n) = nearest(text, symbols.parameters.iter().map(|p| p.name.as_str())) {
                    e = e.with_help(format!("did you mean `{n}`?"));
                }
                return Err(e);
            }
            arguments.insert(k.clone(), text.to_string());
        }
        Ok(arguments)
    }
}
