//! Force laws: the spec's definition lines parsed with Symbolica, their names
//! checked, and their arguments bound for one applied force.

use std::collections::HashSet;

use boxfish_model_spec::{FUNCTIONS, ForceLaw, KINEMATIC_BUILTINS, Spec, SpecError, nearest};
use symbolica::atom::{Atom, AtomCore, AtomView, Symbol};
use symbolica::{symbol, try_parse};

/// One parsed definition `name = expression`.
pub struct ParsedDefinition {
    pub name: String,
    pub symbol: Symbol,
    pub expression: Atom,
}

/// A force law with every expression parsed and checked.
pub struct ParsedLaw {
    pub name: String,
    pub definitions: Vec<ParsedDefinition>,
    pub arguments: Vec<String>,
    pub observed: Vec<String>,
    /// Whether the law reads `joint_angle` or `joint_rate`.
    pub uses_joint: bool,
    /// The kinematic built-ins it reads (`v_x`, `joint_rate`, ...), sorted.
    pub builtins: Vec<String>,
}

impl ParsedLaw {
    /// Whether the law reads the built-in vector `prefix` (`v`, `vj`, `vp`).
    pub fn uses_vector(&self, prefix: &str) -> bool {
        ["x", "y", "z"]
            .iter()
            .any(|a| self.builtins.contains(&format!("{prefix}_{a}")))
    }
}

/// Parse every definition of a law, and check that each name it uses is
/// known at that line: a parameter, an argument, a kinematic built-in, or a
/// name defined on an earlier line; and each function is one the emitter knows.
pub fn parse_law(spec: &Spec, law: &ForceLaw) -> Result<ParsedLaw, SpecError> {
    let mut known: Vec<String> = spec.parameters.iter().map(|p| p.name.clone()).collect();
    known.extend(law.arguments.iter().cloned());
    known.extend(KINEMATIC_BUILTINS.iter().map(|s| s.to_string()));
    let mut definitions = Vec::new();
    let mut uses_joint = false;
    let mut builtins: Vec<String> = Vec::new();
    for d in &law.definitions {
        let expression = try_parse!(d.expression.as_str()).map_err(|e| {
            spec.error(
                d.span.clone(),
                &d.field,
                format!(
                    "malformed expression: {}",
                    e.lines().next().unwrap_or("").trim()
                ),
            )
            .with_help("expressions use + - * / ^, parentheses and calls such as sin(x)")
        })?;
        let mut used = HashSet::new();
        let mut functions = Vec::new();
        collect_names(expression.as_view(), &mut used, &mut functions);
        for (f, nargs) in functions {
            match FUNCTIONS.iter().find(|(name, _)| *name == f) {
                None => {
                    let names = FUNCTIONS.iter().map(|(n, _)| *n);
                    let mut e =
                        spec.error(d.span.clone(), &d.field, format!("unknown function `{f}`"));
                    if let Some(n) = nearest(&f, names) {
                        e = e.with_help(format!("did you mean `{n}`?"));
                    } else {
                        let all: Vec<&str> = FUNCTIONS.iter().map(|(n, _)| *n).collect();
                        e = e.with_help(format!("known functions: {}", all.join(", ")));
                    }
                    return Err(e);
                }
                Some((_, arity)) if *arity != nargs => {
                    return Err(spec.error(
                        d.span.clone(),
                        &d.field,
                        format!("`{f}` takes {arity} argument(s), found {nargs}"),
                    ));
                }
                Some(_) => {}
            }
        }
        let mut used: Vec<String> = used.into_iter().collect();
        used.sort();
        for name in used {
            if name == "joint_angle" || name == "joint_rate" {
                uses_joint = true;
            }
            // (The spec loader rejects definitions named like a built-in.)
            if KINEMATIC_BUILTINS.contains(&name.as_str()) && !builtins.contains(&name) {
                builtins.push(name.clone());
            }
            if !known.contains(&name) {
                let mut e = spec.error(
                    d.span.clone(),
                    &d.field,
                    format!("unknown symbol `{name}` in the expression"),
                );
                if let Some(n) = nearest(&name, known.iter().map(String::as_str)) {
                    e = e.with_help(format!("did you mean `{n}`?"));
                }
                return Err(e);
            }
        }
        known.push(d.name.clone());
        definitions.push(ParsedDefinition {
            name: d.name.clone(),
            symbol: symbol!(d.name.as_str()),
            expression,
        });
    }
    Ok(ParsedLaw {
        name: law.name.clone(),
        definitions,
        arguments: law.arguments.clone(),
        observed: law.observed.clone(),
        uses_joint,
        builtins: {
            builtins.sort();
            builtins
        },
    })
}

fn collect_names(view: AtomView<'_>, vars: &mut HashSet<String>, funs: &mut Vec<(String, usize)>) {
    match view {
        AtomView::Var(v) => {
            let name = v.get_symbol().get_stripped_name().to_string();
            // Symbolica's built-in constants are not spec names.
            if !["𝜋", "𝑒", "𝑖"].contains(&name.as_str()) {
                vars.insert(name);
            }
        }
        AtomView::Fun(f) => {
            funs.push((
                f.get_symbol().get_stripped_name().to_string(),
                f.get_nargs(),
            ));
            f.iter().for_each(|a| collect_names(a, vars, funs));
        }
        AtomView::Add(a) => a.iter().for_each(|t| collect_names(t, vars, funs)),
        AtomView::Mul(m) => m.iter().for_each(|t| collect_names(t, vars, funs)),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            collect_names(b, vars, funs);
            collect_names(e, vars, funs);
        }
        AtomView::Num(_) => {}
    }
}

/// The bindings of a law's arguments for one applied force: each argument
/// symbol and its value, a parameter or a number.
pub fn argument_bindings(
    law: &ParsedLaw,
    force: &boxfish_model_spec::Force,
) -> Vec<(Symbol, Atom)> {
    law.arguments
        .iter()
        .map(|a| {
            let text = &force.arguments[a];
            let value = match text.parse::<f64>() {
                Ok(x) if x.fract() == 0.0 => Atom::num(x as i64),
                Ok(x) => Atom::num(x),
                Err(_) => Atom::var(symbol!(text.as_str())),
            };
            (symbol!(a.as_str()), value)
        })
        .collect()
}

/// Replace each argument symbol by its binding (a parameter or a number).
pub fn bind_arguments(expr: &Atom, bindings: &[(Symbol, Atom)]) -> Atom {
    let mut out = expr.clone();
    for (s, value) in bindings {
        out = out.replace(Atom::var(*s)).with(value.clone());
    }
    out
}

/// Substitute every definition into the later ones, so that a defined name
/// becomes an explicit function of the built-ins and parameters.
pub fn inline_definitions(
    law: &ParsedLaw,
    upto: &str,
    bindings: &[(Symbol, Atom)],
) -> Option<Atom> {
    let mut done: Vec<(Symbol, Atom)> = Vec::new();
    for d in &law.definitions {
        let mut e = bind_arguments(&d.expression, bindings);
        for (s, v) in done.iter().rev() {
            e = e.replace(Atom::var(*s)).with(v.clone());
        }
        if d.name == upto {
            return Some(e);
        }
        done.push((d.symbol, e));
    }
    None
}
