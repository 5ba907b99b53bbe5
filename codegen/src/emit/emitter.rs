//! The emitter's context: what emission needs about one model, and the
//! helpers every emitted function shares (its leaves, its argument
//! unpacking, its argument-order doc). Parameters are fields of a generated
//! `Parameters` struct, never folded constants, so a sweep over any of them
//! needs no rebuild.

use std::collections::HashMap;

use boxfish_model_spec::Spec;
use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, Symbol};

use crate::derive::closed_form::{Equations, Kinematics};
use crate::derive::laws::ParsedLaw;
use crate::derive::symbols::{Symbols, rate_name};
use crate::emit::lower_instructions::Operand;
use crate::emit::names::doc;

/// Everything emission needs about one model.
pub struct Emitter<'a> {
    pub spec: &'a Spec,
    pub sym: &'a Symbols,
    /// The closed-form route's kinematics, when it is emitted.
    pub kin: Option<&'a Kinematics>,
    /// The closed-form route's equations, when it is emitted.
    pub eqs: Option<&'a Equations>,
    /// The recursive route, when it is emitted.
    pub rec: Option<&'a crate::derive::recursive::Recursion<'a>>,
    /// The potential V(q, u) of the spec's Lagrangian.
    pub potential: &'a Atom,
    pub laws: &'a [ParsedLaw],
    /// The fluid-energy laws, in the spec's order (docs/model.md 3d).
    pub energy_laws: &'a [ParsedLaw],
}

impl Emitter<'_> {
    pub(crate) fn n(&self) -> usize {
        self.spec.coordinates.len()
    }

    pub(crate) fn m(&self) -> usize {
        self.spec.inputs.len()
    }

    /// Symbol -> Rust tokens: state entries are locals unpacked from the
    /// argument arrays, parameters are fields of `p`.
    pub(crate) fn leaves(&self) -> HashMap<Symbol, TokenStream> {
        let mut map = HashMap::new();
        let groups = [
            &self.sym.q,
            &self.sym.qd,
            &self.sym.qdd,
            &self.sym.u,
            &self.sym.ud,
            &self.sym.udd,
        ];
        for g in groups {
            for s in g.iter() {
                let id = format_ident!("{}", s.get_stripped_name());
                map.insert(*s, quote! { #id });
            }
        }
        for (s, p) in self.sym.params.iter().zip(&self.spec.parameters) {
            let id = format_ident!("{}", p.name);
            map.insert(*s, quote! { p.#id });
        }
        map.extend(crate::derive::laws::constant_leaves());
        map
    }

    pub(crate) fn unpack(&self, which: &[(&str, &[Symbol])]) -> TokenStream {
        let mut out = TokenStream::new();
        for (arg, syms) in which {
            let arg = format_ident!("{arg}");
            let ids: Vec<Ident> = syms
                .iter()
                .map(|s| format_ident!("{}", s.get_stripped_name()))
                .collect();
            out.extend(quote! { let [#(#ids),*] = *#arg; });
        }
        out
    }

    /// The unpacking of each argument list the interface's functions take.
    pub(crate) fn unpacks(&self) -> Unpacks {
        let s = self.sym;
        Unpacks {
            state: self.unpack(&[("q", &s.q), ("qd", &s.qd), ("u", &s.u), ("ud", &s.ud)]),
            positions: self.unpack(&[("q", &s.q), ("u", &s.u)]),
            with_udd: self.unpack(&[
                ("q", &s.q),
                ("qd", &s.qd),
                ("u", &s.u),
                ("ud", &s.ud),
                ("udd", &s.udd),
            ]),
            with_qdd: self.unpack(&[
                ("q", &s.q),
                ("qd", &s.qd),
                ("qdd", &s.qdd),
                ("u", &s.u),
                ("ud", &s.ud),
                ("udd", &s.udd),
            ]),
        }
    }

    /// The doc line of `joint_torques`' `qdd` argument.
    pub(crate) fn qdd_doc(&self) -> TokenStream {
        let qdd_names: Vec<String> = self
            .spec
            .coordinates
            .iter()
            .map(|c| rate_name(&c.name, 2))
            .collect();
        doc(&format!(
            "- `qdd = [{}]`: the accelerations the equations of motion give at this point",
            qdd_names.join(", ")
        ))
    }

    pub(crate) fn order_doc(&self) -> TokenStream {
        let names = |v: &[String]| v.join(", ");
        let q: Vec<String> = self
            .spec
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let qd: Vec<String> = q.iter().map(|n| rate_name(n, 1)).collect();
        let u: Vec<String> = self.spec.inputs.iter().map(|c| c.name.clone()).collect();
        let ud: Vec<String> = u.iter().map(|n| rate_name(n, 1)).collect();
        let udd: Vec<String> = u.iter().map(|n| rate_name(n, 2)).collect();
        let lines = [
            String::new(),
            "Argument order:".to_string(),
            format!(
                "- `q = [{}]` (generalized coordinates, SI / rad)",
                names(&q)
            ),
            format!("- `qd = [{}]`", names(&qd)),
            format!("- `u = [{}]` (prescribed inputs)", names(&u)),
            format!("- `ud = [{}]`, `udd = [{}]`", names(&ud), names(&udd)),
            "- `p`: model parameters in SI (see [`Parameters`])".to_string(),
        ];
        lines.iter().map(|l| doc(l)).collect()
    }

    /// The doc lines of a function generic over the number `S`.
    pub(crate) fn scalar_doc(&self) -> TokenStream {
        [
            "- `S`: the number of every state entry and result: `f64` for one run, or",
            "  `boxfish_model::Lanes` for `boxfish_model::LANES` runs side by side, one a",
            "  lane (each lane bit for bit its own `f64` run); the parameters are `f64`, the",
            "  same in every lane, splat once at the top as `p_NAME`, and a number read twice",
            "  is bound once as `k_DIGITS` (`k_0_5` is 0.5)",
        ]
        .iter()
        .map(|l| doc(l))
        .collect()
    }

    /// The spec's parameter names, in declaration order.
    pub(crate) fn parameter_names(&self) -> Vec<String> {
        self.spec
            .parameters
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }

    /// The route emitted beside the model's own as its cross-check, if any.
    pub fn cross_check_route(&self) -> Option<boxfish_model_spec::Route> {
        use boxfish_model_spec::Route;
        let other = match self.spec.derivation.route {
            Route::ClosedForm => Route::Recursive,
            Route::Recursive => Route::ClosedForm,
        };
        let available = match other {
            Route::ClosedForm => self.eqs.is_some(),
            Route::Recursive => self.rec.is_some(),
        };
        (self.spec.derivation.cross_check && available).then_some(other)
    }

    /// The symmetric matrix literal from its upper triangle, row by row.
    pub(crate) fn symmetric(&self, upper: &[Operand]) -> TokenStream {
        let n = self.n();
        let at = |i: usize, j: usize| {
            let (i, j) = (i.min(j), i.max(j));
            // Rows before i hold n, n-1, ... entries.
            let k = i * n - i * (i + 1) / 2 + j;
            upper[k].tokens()
        };
        let rows = (0..n).map(|i| {
            let row = (0..n).map(|j| at(i, j));
            quote! { [#(#row),*] }
        });
        quote! { [#(#rows),*] }
    }

    /// The optimizer's inputs: every state symbol, parameter and named
    /// constant, with the tokens that read it (`udd` only where the
    /// function has it).
    pub(crate) fn inputs(
        &self,
        leaves: &HashMap<Symbol, TokenStream>,
        udd: bool,
        qdd: bool,
    ) -> Vec<(Symbol, TokenStream)> {
        let sym = self.sym;
        let empty = Vec::new();
        let udd = if udd { &sym.udd } else { &empty };
        let qdd = if qdd { &sym.qdd } else { &empty };
        [&sym.q, &sym.qd, qdd, &sym.u, &sym.ud, udd, &sym.params]
            .into_iter()
            .flatten()
            .map(|s| (*s, leaves[s].clone()))
            .chain(crate::derive::laws::constant_leaves())
            .collect()
    }
}

/// `let [..] = *q;` and the like, for each argument list.
pub(crate) struct Unpacks {
    /// `q, qd, u, ud`.
    pub state: TokenStream,
    /// `q, u`.
    pub positions: TokenStream,
    /// `q, qd, u, ud, udd`.
    pub with_udd: TokenStream,
    /// `q, qd, qdd, u, ud, udd`.
    pub with_qdd: TokenStream,
}
