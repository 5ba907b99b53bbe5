//! A straight-line program: named scalar quantities, each bound once, in
//! order, as a function of the state, the parameters and the quantities
//! before it, with places where the emitter writes code of its own (a
//! force law's call). The recursive route (`recursive.rs`) builds its
//! equations as such programs; `emit_recursive.rs` writes them as Rust.

use std::collections::{HashMap, HashSet};

use boxfish_model_spec::Spec;
use symbolica::atom::{Atom, AtomCore, AtomView, Symbol};
use symbolica::symbol;

use crate::derive::algebra::Vec3;

/// One statement of a [`Program`].
pub enum Item {
    /// `let name = expression;`
    Let(Symbol, Atom),
    /// Code written by the emitter at this place (a force law's call), which
    /// reads the values of `reads` and defines the symbols `defines`.
    Code {
        /// Index into the caller's table of code pieces.
        tag: usize,
        reads: Vec<Atom>,
        defines: Vec<Symbol>,
    },
}

/// A straight-line program: each quantity bound once, in order, as a
/// function of the state, the parameters and the quantities before it.
pub struct Program {
    pub items: Vec<Item>,
    /// Definition -> the atom that stands for it (a binding, or its negation).
    seen: HashMap<Atom, Atom>,
    /// Names that a binding must not take (the spec's own names).
    reserved: HashSet<String>,
    used: HashSet<String>,
}

impl Program {
    pub fn new(spec: &Spec) -> Program {
        let mut reserved: HashSet<String> = HashSet::new();
        for v in spec.coordinates.iter().chain(&spec.inputs) {
            for k in 0..3 {
                reserved.insert(crate::derive::symbols::rate_name(&v.name, k));
            }
        }
        for p in &spec.parameters {
            reserved.insert(p.name.clone());
        }
        for (c, _) in boxfish_model_spec::CONSTANTS {
            reserved.insert(c.to_string());
        }
        for w in [
            "p", "q", "qd", "qdd", "u", "ud", "udd", "laws", "mass", "rhs",
        ] {
            reserved.insert(w.to_string());
        }
        Program {
            items: Vec::new(),
            seen: HashMap::new(),
            reserved,
            used: HashSet::new(),
        }
    }

    fn fresh(&mut self, name: &str) -> Symbol {
        let mut candidate = name.to_string();
        let mut k = 1;
        // `tN` are the emitter's temporaries.
        let temp_like = |s: &str| {
            s.len() > 1 && s.starts_with('t') && s[1..].chars().all(|c| c.is_ascii_digit())
        };
        while self.reserved.contains(&candidate)
            || self.used.contains(&candidate)
            || temp_like(&candidate)
        {
            k += 1;
            candidate = format!("{name}_{k}");
        }
        self.used.insert(candidate.clone());
        symbol!(candidate.as_str())
    }

    /// The atom that stands for `expr`: the expression itself when it is a
    /// number, a symbol or a negated symbol; an earlier binding of the same
    /// expression (or of its negation); else a new binding `name`.
    pub fn define(&mut self, name: &str, expr: Atom) -> Atom {
        let expr = expr.expand();
        if is_simple(&expr) {
            return expr;
        }
        if let Some(a) = self.seen.get(&expr) {
            return a.clone();
        }
        let negated = (-&expr).expand();
        if let Some(a) = self.seen.get(&negated) {
            return (-a).expand();
        }
        let s = self.fresh(name);
        let a = Atom::var(s);
        self.seen.insert(expr.clone(), a.clone());
        self.items.push(Item::Let(s, expr));
        a
    }

    /// [`Program::define`] of each component, named `name_x`, `name_y`, `name_z`.
    pub fn vector(&mut self, name: &str, v: Vec3) -> Vec3 {
        let [x, y, z] = v;
        [
            self.define(&format!("{name}_x"), x),
            self.define(&format!("{name}_y"), y),
            self.define(&format!("{name}_z"), z),
        ]
    }

    /// Bind `expr` under the given symbol (one the caller made, such as an
    /// angle's cosine that expressions already read).
    pub fn bind_as(&mut self, s: Symbol, expr: Atom) {
        self.used.insert(s.get_stripped_name().to_string());
        self.items.push(Item::Let(s, expr));
    }

    /// A new symbol for code the emitter writes (a force law's result).
    pub fn code_symbol(&mut self, name: &str) -> Symbol {
        self.fresh(name)
    }

    pub fn code(&mut self, tag: usize, reads: Vec<Atom>, defines: Vec<Symbol>) {
        self.items.push(Item::Code {
            tag,
            reads,
            defines,
        });
    }

    /// Drop every binding that neither `outputs` nor a code piece reads,
    /// directly or through other bindings.
    pub fn prune(&mut self, outputs: &[Atom]) {
        let mut live: HashSet<Symbol> = HashSet::new();
        for o in outputs {
            symbols_of(o.as_view(), &mut live);
        }
        let mut keep = vec![true; self.items.len()];
        for (k, item) in self.items.iter().enumerate().rev() {
            match item {
                Item::Let(s, e) => {
                    if live.contains(s) {
                        symbols_of(e.as_view(), &mut live);
                    } else {
                        keep[k] = false;
                    }
                }
                Item::Code { reads, .. } => {
                    for r in reads {
                        symbols_of(r.as_view(), &mut live);
                    }
                }
            }
        }
        let mut k = 0;
        self.items.retain(|_| {
            k += 1;
            keep[k - 1]
        });
    }

    /// The bindings, in order (for the equations page).
    pub fn lets(&self) -> impl Iterator<Item = (&Symbol, &Atom)> {
        self.items.iter().filter_map(|i| match i {
            Item::Let(s, e) => Some((s, e)),
            Item::Code { .. } => None,
        })
    }
}

pub(crate) fn symbols_of(view: AtomView<'_>, out: &mut HashSet<Symbol>) {
    match view {
        AtomView::Var(v) => {
            out.insert(v.get_symbol());
        }
        AtomView::Num(_) => {}
        AtomView::Fun(f) => f.iter().for_each(|a| symbols_of(a, out)),
        AtomView::Add(a) => a.iter().for_each(|t| symbols_of(t, out)),
        AtomView::Mul(m) => m.iter().for_each(|t| symbols_of(t, out)),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            symbols_of(b, out);
            symbols_of(e, out);
        }
    }
}

/// A number, a symbol, or minus a symbol: free to use where it stands.
fn is_simple(a: &Atom) -> bool {
    match a.as_view() {
        AtomView::Num(_) | AtomView::Var(_) => true,
        AtomView::Mul(_) => matches!((-a).expand().as_view(), AtomView::Var(_)),
        _ => false,
    }
}
