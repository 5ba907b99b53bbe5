//! Force laws: the spec's definition lines parsed with Symbolica, their names
//! checked, and their arguments bound for one applied force.

use std::collections::HashSet;

use boxfish_model_spec::{
    CONSTANTS, Definition, ENERGY_BUILTINS, ENERGY_OUTPUT, EnergyLaw, FORCE_OUTPUTS, FUNCTIONS,
    ForceLaw, KINEMATIC_BUILTINS, Spec, SpecError, nearest,
};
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

/// Parse every definition of a force law (see [`parse_definitions`]).
pub fn parse_law(spec: &Spec, law: &ForceLaw) -> Result<ParsedLaw, SpecError> {
    let mut outputs: Vec<&str> = FORCE_OUTPUTS.to_vec();
    outputs.extend(law.observed.iter().map(String::as_str));
    parse_definitions(
        spec,
        &law.name,
        &law.arguments,
        &law.observed,
        &law.definitions,
        KINEMATIC_BUILTINS,
        &outputs,
    )
}

/// Parse every definition of a fluid-energy law (see [`parse_definitions`]).
pub fn parse_energy_law(spec: &Spec, law: &EnergyLaw) -> Result<ParsedLaw, SpecError> {
    parse_definitions(
        spec,
        &law.name,
        &law.arguments,
        &[],
        &law.definitions,
        ENERGY_BUILTINS,
        &[ENERGY_OUTPUT],
    )
}

/// Parse every definition of a law, and check that each name it uses is
/// known at that line: a parameter, an argument, one of `builtins`, a
/// constant, or a name defined on an earlier line; and each function is one
/// the emitter knows. Constants stay symbols, which the emitters write as
/// numbers ([`constant_leaves`]). Definitions that none of
/// `outputs` reads are dropped (a law that extends another and replaces its
/// force by zero leaves the base's force terms unread).
fn parse_definitions(
    spec: &Spec,
    name: &str,
    arguments: &[String],
    observed: &[String],
    lines: &[Definition],
    kinematic: &[&str],
    outputs: &[&str],
) -> Result<ParsedLaw, SpecError> {
    let mut known: Vec<String> = spec.parameters.iter().map(|p| p.name.clone()).collect();
    known.extend(arguments.iter().cloned());
    known.extend(kinematic.iter().map(|s| s.to_string()));
    known.extend(CONSTANTS.iter().map(|(c, _)| c.to_string()));
    let mut definitions = Vec::new();
    let mut reads: Vec<HashSet<String>> = Vec::new();
    for d in lines {
        // Decimals as exact ratios: the CAS would read them as floats.
        let text = boxfish_model_spec::expr::exact_numbers(&d.expression);
        let expression = try_parse!(text.as_str()).map_err(|e| {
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
        let mut sorted: Vec<&String> = used.iter().collect();
        sorted.sort();
        for name in sorted {
            if !known.contains(name) {
                let mut e = spec.error(
                    d.span.clone(),
                    &d.field,
                    format!("unknown symbol `{name}` in the expression"),
                );
                if let Some(n) = nearest(name, known.iter().map(String::as_str)) {
                    e = e.with_help(format!("did you mean `{n}`?"));
                }
                return Err(e);
            }
        }
        known.push(d.name.clone());
        reads.push(used);
        definitions.push(ParsedDefinition {
            name: d.name.clone(),
            symbol: symbol!(d.name.as_str()),
            expression,
        });
    }
    // Keep what the outputs read, walking up from the last line.
    let mut needed: HashSet<String> = outputs.iter().map(|s| s.to_string()).collect();
    let mut keep = vec![false; definitions.len()];
    for k in (0..definitions.len()).rev() {
        if needed.remove(&definitions[k].name) {
            keep[k] = true;
            needed.extend(reads[k].iter().cloned());
        }
    }
    let mut builtins: Vec<String> = Vec::new();
    for (k, r) in reads.iter().enumerate() {
        if keep[k] {
            builtins.extend(
                r.iter()
                    .filter(|n| kinematic.contains(&n.as_str()))
                    .cloned(),
            );
        }
    }
    builtins.sort();
    builtins.dedup();
    let definitions = definitions
        .into_iter()
        .zip(keep)
        .filter_map(|(d, k)| k.then_some(d))
        .collect();
    Ok(ParsedLaw {
        name: name.to_string(),
        definitions,
        arguments: arguments.to_vec(),
        observed: observed.to_vec(),
        uses_joint: builtins
            .iter()
            .any(|b| b == "joint_angle" || b == "joint_rate"),
        builtins,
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

/// The bindings of a law's arguments for one applied force or fluid-energy
/// term (`given` maps each argument to its text): each argument symbol and
/// its value, a parameter or a number.
pub fn argument_bindings(
    law: &ParsedLaw,
    given: &std::collections::BTreeMap<String, String>,
) -> Vec<(Symbol, Atom)> {
    law.arguments
        .iter()
        .map(|a| {
            let text = &given[a];
            let value = match text.parse::<f64>() {
                Ok(x) => crate::derive::algebra::decimal(x),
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

/// The named constants of the law language (`pi`) as Rust literals, for the
/// emitters' symbol tables. They stay symbols through the algebra, so that
/// no float enters an exact expression.
pub fn constant_leaves() -> impl Iterator<Item = (Symbol, proc_macro2::TokenStream)> {
    CONSTANTS.iter().map(|(c, value)| {
        let lit = proc_macro2::Literal::f64_unsuffixed(*value);
        (symbol!(*c), quote::quote! { #lit })
    })
}
