//! Expressions as text for people: plain (stable across runs, for the
//! snapshot texts) and LaTeX with the spec's names typeset.

use symbolica::atom::{Atom, AtomCore};
use symbolica::printer::PrintOptions;

use crate::derive::symbols::rate_name;
use crate::emit::emitter::Emitter;

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega",
];

/// Plain text of an expression, without namespaces: stable across runs.
pub fn plain(a: &Atom) -> String {
    format!("{}", a.printer(PrintOptions::file_no_namespace()))
}

/// LaTeX of an expression, with the spec's names typeset as symbols:
/// `theta_L -> \theta_{L}`, `thetad_L -> \dot{\theta}_{L}`, `psidd -> \ddot{\psi}`.
pub fn latex(a: &Atom, emitter: &Emitter<'_>) -> String {
    let opts = PrintOptions {
        hide_all_namespaces: true,
        ..PrintOptions::latex()
    };
    let raw = format!("{}", a.printer(opts));
    typeset_names(&raw, emitter)
}

pub(crate) fn name_latex(name: &str) -> String {
    let (head, tail) = match name.split_once('_') {
        Some((h, t)) => (h, Some(t)),
        None => (name, None),
    };
    let head = if GREEK.contains(&head) {
        format!("\\{head}")
    } else {
        head.to_string()
    };
    match tail {
        Some(t) => format!("{head}_{{{}}}", t.replace('_', ",")),
        None => head,
    }
}

fn typeset_names(raw: &str, emitter: &Emitter<'_>) -> String {
    let spec = emitter.spec;
    let mut map: Vec<(String, String)> = Vec::new();
    for v in spec.coordinates.iter().chain(spec.inputs.iter()) {
        let base = name_latex(&v.name);
        let (h, t) = match base.split_once('_') {
            Some((h, t)) => (h.to_string(), format!("_{t}")),
            None => (base.clone(), String::new()),
        };
        map.push((rate_name(&v.name, 2), format!("\\ddot{{{h}}}{t}")));
        map.push((rate_name(&v.name, 1), format!("\\dot{{{h}}}{t}")));
        map.push((v.name.clone(), base));
    }
    for p in &spec.parameters {
        map.push((p.name.clone(), name_latex(&p.name)));
    }
    for law in &spec.force_laws {
        for d in &law.definitions {
            map.push((d.name.clone(), name_latex(&d.name)));
        }
        for a in &law.arguments {
            map.push((a.clone(), name_latex(a)));
        }
    }
    for b in boxfish_model_spec::KINEMATIC_BUILTINS {
        map.push((b.to_string(), name_latex(b)));
    }
    // Replace whole identifiers only.
    let mut out = String::new();
    let chars: Vec<char> = raw.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_ascii_alphabetic()
            && (i == 0 || !(chars[i - 1] == '\\' || chars[i - 1].is_ascii_alphanumeric()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let word: String = chars[start..i].iter().collect();
            match map.iter().find(|(n, _)| *n == word) {
                Some((_, l)) => out.push_str(&format!("{{{l}}}")),
                None => out.push_str(&word),
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}
