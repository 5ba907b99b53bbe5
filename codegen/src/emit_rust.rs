//! Emission: the derived equations as a formatted Rust module.
//!
//! Each symbolic result has its emitter here: `mass_matrix`, `forcing`,
//! `momenta`, `lagrangian`, `generalized_forces` and `observe`. Parameters
//! are fields of a generated `Parameters` struct, never folded constants, so
//! a sweep over any of them needs no rebuild.

use std::collections::HashMap;

use boxfish_model_spec::Spec;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::symbol;

use crate::cse::{Block, OpCount};
use crate::derive::{Equations, Kinematics, Symbols, Vec3, rate_name, vector};
use crate::laws::{ParsedLaw, argument_bindings, bind_arguments};
use crate::optimize::{Collector, optimize};

/// Everything emission needs about one model.
pub struct Model<'a> {
    pub spec: &'a Spec,
    pub sym: &'a Symbols,
    pub kin: &'a Kinematics,
    pub eqs: &'a Equations,
    pub laws: &'a [ParsedLaw],
}

/// Operation counts of each emitted function.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub functions: Vec<(String, OpCount)>,
}

fn camel(name: &str) -> String {
    name.split(['-', '_'])
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

fn lit_str(s: &str) -> Literal {
    Literal::string(s)
}

fn doc(s: &str) -> TokenStream {
    let s = format!(" {s}");
    quote! { #[doc = #s] }
}

impl Model<'_> {
    fn n(&self) -> usize {
        self.spec.coordinates.len()
    }

    fn m(&self) -> usize {
        self.spec.inputs.len()
    }

    /// Symbol -> Rust tokens: state entries are locals unpacked from the
    /// argument arrays, parameters are fields of `p`.
    fn leaves(&self) -> HashMap<Symbol, TokenStream> {
        let mut map = HashMap::new();
        let groups = [
            &self.sym.q,
            &self.sym.qd,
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
        map
    }

    fn unpack(&self, which: &[(&str, &[Symbol])]) -> TokenStream {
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

    fn order_doc(&self) -> TokenStream {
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

    pub fn emit(&self) -> Result<(TokenStream, Stats), String> {
        let mut stats = Stats::default();
        let n = self.n();
        let m = self.m();
        let header = self.emit_header();
        let params = self.emit_parameters();
        let laws = self.emit_law_selection();
        let order = self.order_doc();
        let leaves = self.leaves();

        // lagrangian
        let (lag, ops) = self.scalar_fn(&leaves, std::slice::from_ref(&self.eqs.lagrangian))?;
        stats.functions.push(("lagrangian".into(), ops));
        let lag_value = &lag.1[0];
        let lag_stmts = &lag.0;
        let unpack_qqd = self.unpack(&[
            ("q", &self.sym.q),
            ("qd", &self.sym.qd),
            ("u", &self.sym.u),
            ("ud", &self.sym.ud),
        ]);

        // momenta
        let (mom, ops) = self.scalar_fn(&leaves, &self.eqs.momenta)?;
        stats.functions.push(("momenta".into(), ops));
        let (mom_stmts, mom_values) = mom;

        // mass matrix: upper triangle, mirrored (M is symmetric by construction)
        let mut upper = Vec::new();
        for i in 0..n {
            for j in i..n {
                upper.push(self.eqs.mass_matrix[i][j].clone());
            }
        }
        let (mm, ops) = self.scalar_fn(&leaves, &upper)?;
        stats.functions.push(("mass_matrix".into(), ops));
        let (mm_stmts, mm_values) = mm;
        let mut assigns = Vec::new();
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                let v = &mm_values[k];
                k += 1;
                let (il, jl) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
                if i == j {
                    assigns.push(quote! { m[#il][#jl] = #v; });
                } else {
                    assigns.push(quote! { m[#il][#jl] = #v; m[#jl][#il] = m[#il][#jl]; });
                }
            }
        }
        let unpack_qu = self.unpack(&[("q", &self.sym.q), ("u", &self.sym.u)]);

        // forcing
        let (fo, ops) = self.scalar_fn(&leaves, &self.eqs.forcing)?;
        stats.functions.push(("forcing".into(), ops));
        let (fo_stmts, fo_values) = fo;
        let unpack_all = self.unpack(&[
            ("q", &self.sym.q),
            ("qd", &self.sym.qd),
            ("u", &self.sym.u),
            ("ud", &self.sym.ud),
            ("udd", &self.sym.udd),
        ]);

        // generalized forces and observed quantities
        let (gf_body, ops) = self.forces_body(&leaves, false)?;
        stats.functions.push(("generalized_forces".into(), ops));
        let (obs_body, ops) = self.forces_body(&leaves, true)?;
        stats.functions.push(("observe".into(), ops));
        let observed_struct = self.emit_observed_struct();
        let interface = self.emit_interface();

        let nl = Literal::usize_unsuffixed(n);
        let ml = Literal::usize_unsuffixed(m);
        let tokens = quote! {
            #![allow(non_snake_case, unused_variables, unused_imports, clippy::all)]
            use boxfish_model::support::{atan_folded, dot, rotate, rotate_back, sgn};

            #header
            #params
            #laws
            #observed_struct

            /// The Lagrangian L = T - V (eq. 14).
            #order
            pub fn lagrangian(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters) -> f64 {
                #unpack_qqd
                #(#lag_stmts)*
                #lag_value
            }

            /// Generalized momenta dL/dqd, in coordinate order.
            #order
            pub fn momenta(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters) -> [f64; #nl] {
                #unpack_qqd
                #(#mom_stmts)*
                [#(#mom_values),*]
            }

            /// Mass matrix M = d2L / dqd dqd (eq. 15), symmetric; rows and columns in coordinate order.
            #order
            pub fn mass_matrix(q: &[f64; #nl], u: &[f64; #ml], p: &Parameters) -> [[f64; #nl]; #nl] {
                #unpack_qu
                #(#mm_stmts)*
                let mut m = [[0.0; #nl]; #nl];
                #(#assigns)*
                m
            }

            /// The Euler-Lagrange terms other than M qdd and Q (eqs. 15-16):
            /// `dL/dq - d2L/dqd dq * qd - d2L/dqd du * ud - d2L/dqd dud * udd`,
            /// so that `M qdd = forcing + Q`.
            #order
            pub fn forcing(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters) -> [f64; #nl] {
                #unpack_all
                #(#fo_stmts)*
                [#(#fo_values),*]
            }

            /// Generalized forces `Q_k = sum_j F_j . d r_j / d q_k` (eq. 16) of every applied force.
            #order
            /// - `laws`: the force law chosen for each selector
            pub fn generalized_forces(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters, laws: &Laws) -> [f64; #nl] {
                #unpack_qqd
                #gf_body
            }

            /// Everything a user may plot besides the state: each applied force, its
            /// point's position and velocity, each law's observed quantities, each
            /// frame's origin velocity and angular velocity, and Q.
            #order
            /// - `laws`: the force law chosen for each selector
            pub fn observe(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters, laws: &Laws) -> Observed {
                #unpack_qqd
                #obs_body
            }

            #interface
        };
        Ok((tokens, stats))
    }

    /// Statements and value tokens for a list of expressions, optimized
    /// together by Symbolica (Horner schemes, common pairs).
    #[allow(clippy::type_complexity)]
    fn scalar_fn(
        &self,
        leaves: &HashMap<Symbol, TokenStream>,
        exprs: &[Atom],
    ) -> Result<((Vec<TokenStream>, Vec<TokenStream>), OpCount), String> {
        let sym = self.sym;
        let inputs: Vec<(Symbol, TokenStream)> =
            [&sym.q, &sym.qd, &sym.u, &sym.ud, &sym.udd, &sym.params]
                .into_iter()
                .flatten()
                .map(|s| (*s, leaves[s].clone()))
                .collect();
        let o = optimize(exprs, &inputs)?;
        Ok(((o.statements, o.outputs), o.ops))
    }

    fn emit_header(&self) -> TokenStream {
        let spec = self.spec;
        let q: Vec<Literal> = spec.coordinates.iter().map(|c| lit_str(&c.name)).collect();
        let qd: Vec<Literal> = spec
            .coordinates
            .iter()
            .map(|c| lit_str(&rate_name(&c.name, 1)))
            .collect();
        let qdd: Vec<Literal> = spec
            .coordinates
            .iter()
            .map(|c| lit_str(&rate_name(&c.name, 2)))
            .collect();
        let u: Vec<Literal> = spec.inputs.iter().map(|c| lit_str(&c.name)).collect();
        let n = Literal::usize_unsuffixed(self.n());
        let m = Literal::usize_unsuffixed(self.m());
        let name = lit_str(&spec.name);
        let frames: Vec<Literal> = spec.frames.iter().map(|f| lit_str(&f.name)).collect();
        let nf = Literal::usize_unsuffixed(spec.frames.len());
        let bodies: Vec<Literal> = spec.bodies.iter().map(|b| lit_str(&b.name)).collect();
        let nb = Literal::usize_unsuffixed(spec.bodies.len());
        quote! {
            /// Name of the model, from its spec.
            pub const MODEL: &str = #name;
            /// Number of generalized coordinates.
            pub const N_COORDINATES: usize = #n;
            /// Number of prescribed inputs.
            pub const N_INPUTS: usize = #m;
            /// Generalized coordinates, in the order of every `q` argument.
            pub const COORDINATES: [&str; #n] = [#(#q),*];
            /// Their rates, in the order of every `qd` argument.
            pub const RATES: [&str; #n] = [#(#qd),*];
            /// Their accelerations, in the order of `qdd`.
            pub const ACCELERATIONS: [&str; #n] = [#(#qdd),*];
            /// Prescribed inputs, in the order of every `u` argument.
            pub const INPUTS: [&str; #m] = [#(#u),*];
            /// Frames, parents first.
            pub const FRAMES: [&str; #nf] = [#(#frames),*];
            /// Rigid bodies.
            pub const BODIES: [&str; #nb] = [#(#bodies),*];
        }
    }

    fn emit_parameters(&self) -> TokenStream {
        let ps = &self.spec.parameters;
        let np = Literal::usize_unsuffixed(ps.len());
        let fields = ps.iter().map(|p| {
            let id = format_ident!("{}", p.name);
            let d = doc(&format!(
                "{} [{}]. Spec default: {} {}.",
                p.doc, p.si_unit, p.written_value, p.written_unit
            ));
            quote! { #d pub #id: f64, }
        });
        let defaults = ps.iter().map(|p| {
            let id = format_ident!("{}", p.name);
            let v = Literal::f64_unsuffixed(p.value.abs());
            if p.value < 0.0 {
                quote! { #id: -#v, }
            } else {
                quote! { #id: #v, }
            }
        });
        let names: Vec<Literal> = ps.iter().map(|p| lit_str(&p.name)).collect();
        let units: Vec<Literal> = ps.iter().map(|p| lit_str(p.si_unit)).collect();
        let docs: Vec<Literal> = ps.iter().map(|p| lit_str(&p.doc)).collect();
        let get_arms = ps.iter().map(|p| {
            let id = format_ident!("{}", p.name);
            let s = lit_str(&p.name);
            quote! { #s => Some(self.#id), }
        });
        let set_arms = ps.iter().map(|p| {
            let id = format_ident!("{}", p.name);
            let s = lit_str(&p.name);
            quote! { #s => self.#id = value, }
        });
        let values = ps.iter().map(|p| {
            let id = format_ident!("{}", p.name);
            quote! { self.#id }
        });
        quote! {
            /// Model parameters, in SI units. `Default` holds the spec's values.
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct Parameters {
                #(#fields)*
            }

            impl Default for Parameters {
                fn default() -> Self {
                    Parameters { #(#defaults)* }
                }
            }

            /// Parameter names, in declaration order.
            pub const PARAMETER_NAMES: [&str; #np] = [#(#names),*];
            /// SI unit of each parameter.
            pub const PARAMETER_UNITS: [&str; #np] = [#(#units),*];
            /// One-line note of each parameter, from the spec.
            pub const PARAMETER_DOCS: [&str; #np] = [#(#docs),*];

            impl Parameters {
                /// A parameter's value by its spec name.
                pub fn get(&self, name: &str) -> Option<f64> {
                    match name {
                        #(#get_arms)*
                        _ => None,
                    }
                }

                /// Set a parameter by its spec name; `Err` names an unknown one.
                pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
                    match name {
                        #(#set_arms)*
                        _ => return Err(format!("unknown parameter `{name}`")),
                    }
                    Ok(())
                }

                /// All values, in the order of [`PARAMETER_NAMES`].
                pub fn values(&self) -> [f64; #np] {
                    [#(#values),*]
                }
            }
        }
    }

    fn emit_law_selection(&self) -> TokenStream {
        let mut enums = TokenStream::new();
        let mut fields = Vec::new();
        for s in &self.spec.selectors {
            let ty = format_ident!("{}", camel(&s.name));
            let field = format_ident!("{}", s.name);
            let variants: Vec<Ident> = s
                .options
                .iter()
                .map(|o| format_ident!("{}", camel(o)))
                .collect();
            let names: Vec<Literal> = s.options.iter().map(|o| lit_str(o)).collect();
            let first = &variants[0];
            let count = Literal::usize_unsuffixed(variants.len());
            let d = doc(&s.doc);
            let vdocs = s.options.iter().map(|o| {
                let law = self
                    .spec
                    .force_laws
                    .iter()
                    .find(|l| &l.name == o)
                    .expect("validated");
                doc(&format!("`{}`: {}", o, law.doc))
            });
            enums.extend(quote! {
                #d
                #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
                pub enum #ty {
                    #[default]
                    #(#vdocs #variants,)*
                }

                impl #ty {
                    /// Every option, the default first.
                    pub const ALL: [#ty; #count] = [#(#ty::#variants),*];
                    /// The spec name of each option, in the order of [`Self::ALL`].
                    pub const NAMES: [&str; #count] = [#(#names),*];

                    /// The spec name of this option.
                    pub fn name(self) -> &'static str {
                        match self { #(#ty::#variants => #names,)* }
                    }

                    /// The option with this spec name.
                    pub fn from_name(name: &str) -> Option<Self> {
                        match name { #(#names => Some(#ty::#variants),)* _ => None }
                    }
                }
            });
            let fd = doc(&format!("Which option of `{}` to use.", s.name));
            fields.push(quote! { #fd pub #field: #ty, });
            let _ = first;
        }
        quote! {
            #enums
            /// The force law chosen for each selector of the spec.
            #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
            pub struct Laws {
                #(#fields)*
            }
        }
    }

    /// Observed outputs: (field name, doc, is a 3-vector).
    fn observed_fields(&self) -> Vec<(String, String, bool)> {
        let mut out = Vec::new();
        for f in &self.spec.forces {
            let law = &self.spec.force_laws[f.laws[0]];
            let frame = &self.spec.frames[f.frame].name;
            out.push((
                format!("F_{}", f.name),
                format!("Force `{}` in earth coordinates [N].", f.name),
                true,
            ));
            out.push((
                format!("r_{}", f.name),
                format!(
                    "Position of the point of force `{}` (frame `{frame}`), earth coordinates [m].",
                    f.name
                ),
                true,
            ));
            out.push((
                format!("v_{}", f.name),
                format!(
                    "Velocity of the point of force `{}`, earth coordinates [m/s].",
                    f.name
                ),
                true,
            ));
            for o in &law.observed {
                out.push((
                    format!("{o}_{}", f.name),
                    format!("`{o}` of force `{}`, as its law defines it.", f.name),
                    false,
                ));
            }
        }
        for fr in &self.spec.frames {
            out.push((
                format!("velocity_{}", fr.name),
                format!(
                    "Velocity of the origin of frame `{}`, in its own coordinates [m/s].",
                    fr.name
                ),
                true,
            ));
            out.push((
                format!("omega_{}", fr.name),
                format!(
                    "Angular velocity of frame `{}`, in its own coordinates [rad/s].",
                    fr.name
                ),
                true,
            ));
        }
        for b in &self.spec.bodies {
            out.push((
                format!("cm_{}", b.name),
                format!(
                    "Centre of mass of body `{}`, earth coordinates [m].",
                    b.name
                ),
                true,
            ));
        }
        out
    }

    /// The model as the runtime sees it: `INFO` (names and sizes), a value
    /// type holding parameters and law choices, and its `boxfish_model::Model`
    /// implementation, so the runtime needs no model-specific code.
    fn emit_interface(&self) -> TokenStream {
        let spec = self.spec;
        let n = self.n();
        let m = self.m();
        let nl = Literal::usize_unsuffixed(n);
        let ml = Literal::usize_unsuffixed(m);
        let ty = format_ident!("{}", camel(&spec.name));
        let name = lit_str(&spec.name);
        let model_doc = lit_str(&spec.doc);
        let q_units: Vec<Literal> = spec.coordinates.iter().map(|c| lit_str(&c.unit)).collect();
        let u_units: Vec<Literal> = spec.inputs.iter().map(|c| lit_str(&c.unit)).collect();
        let input_rate = |k: usize| -> Vec<Literal> {
            spec.inputs
                .iter()
                .map(|c| lit_str(&rate_name(&c.name, k)))
                .collect()
        };
        let (ud_names, udd_names) = (input_rate(1), input_rate(2));
        let params = spec.parameters.iter().map(|p| {
            let (pn, pu, pd) = (lit_str(&p.name), lit_str(p.si_unit), lit_str(&p.doc));
            let v = Literal::f64_unsuffixed(p.value.abs());
            let v = if p.value < 0.0 {
                quote! { -#v }
            } else {
                quote! { #v }
            };
            quote! { boxfish_model::ParameterInfo { name: #pn, unit: #pu, doc: #pd, default: #v } }
        });
        let selectors = spec.selectors.iter().map(|s| {
            let (sn, sd) = (lit_str(&s.name), lit_str(&s.doc));
            let ty = format_ident!("{}", camel(&s.name));
            quote! { boxfish_model::SelectorInfo { name: #sn, doc: #sd, options: &#ty::NAMES } }
        });
        let mut observed = vec![quote! {
            boxfish_model::ObservedInfo { name: "Q", doc: "Generalized forces, coordinate order (eq. 16).", len: #nl }
        }];
        let mut flatten = vec![quote! { out[0..#nl].copy_from_slice(&o.Q); }];
        let mut at = n;
        for (field, d, vector) in self.observed_fields() {
            let (fl, dl) = (lit_str(&field), lit_str(&d));
            let id = format_ident!("{field}");
            let a = Literal::usize_unsuffixed(at);
            if vector {
                let b = Literal::usize_unsuffixed(at + 3);
                observed
                    .push(quote! { boxfish_model::ObservedInfo { name: #fl, doc: #dl, len: 3 } });
                flatten.push(quote! { out[#a..#b].copy_from_slice(&o.#id); });
                at += 3;
            } else {
                observed
                    .push(quote! { boxfish_model::ObservedInfo { name: #fl, doc: #dl, len: 1 } });
                flatten.push(quote! { out[#a] = o.#id; });
                at += 1;
            }
        }
        let total = Literal::usize_unsuffixed(at);
        let get_arms = spec.parameters.iter().enumerate().map(|(i, p)| {
            let (il, id) = (Literal::usize_unsuffixed(i), format_ident!("{}", p.name));
            quote! { #il => self.params.#id, }
        });
        let set_arms = spec.parameters.iter().enumerate().map(|(i, p)| {
            let (il, id) = (Literal::usize_unsuffixed(i), format_ident!("{}", p.name));
            quote! { #il => self.params.#id = value, }
        });
        let sel_get = spec.selectors.iter().enumerate().map(|(i, s)| {
            let (il, field, sty) = (
                Literal::usize_unsuffixed(i),
                format_ident!("{}", s.name),
                format_ident!("{}", camel(&s.name)),
            );
            quote! { #il => #sty::ALL.iter().position(|o| *o == self.laws.#field).unwrap_or(0), }
        });
        let sel_set = spec.selectors.iter().enumerate().map(|(i, s)| {
            let (il, field, sty) = (
                Literal::usize_unsuffixed(i),
                format_ident!("{}", s.name),
                format_ident!("{}", camel(&s.name)),
            );
            quote! { #il => self.laws.#field = #sty::ALL[option], }
        });
        let np = Literal::usize_unsuffixed(spec.parameters.len());
        let ns = Literal::usize_unsuffixed(spec.selectors.len());
        let coordinate = |name: &str| spec.coordinates.iter().position(|c| c.name == name);
        let root = &spec.frames[0];
        let root_position =
            root.offset
                .iter()
                .map(|t| match t.symbol.as_deref().and_then(coordinate) {
                    Some(c) if t.coefficient == 1.0 => {
                        let c = Literal::usize_unsuffixed(c);
                        quote! { Some(#c) }
                    }
                    _ => quote! { None },
                });
        // Listed only when every angle is a coordinate (a root turned by an
        // input has no rotation the runtime could compose from q alone).
        let root_rotations: Vec<TokenStream> = root
            .rotations
            .iter()
            .map(|r| {
                let c = Literal::usize_unsuffixed(coordinate(&r.angle)?);
                let a = Literal::usize_unsuffixed(r.axis.index());
                Some(quote! { (#a, #c) })
            })
            .collect::<Option<Vec<_>>>()
            .unwrap_or_default();
        let type_doc = doc(&format!(
            "The `{}` model as the runtime sees it: its parameters and law choices, with the equations (see [`INFO`] for every name).",
            spec.name
        ));
        quote! {
            /// Names and sizes of this model, for the runtime.
            pub static INFO: boxfish_model::ModelInfo = boxfish_model::ModelInfo {
                name: #name,
                doc: #model_doc,
                coordinates: &COORDINATES,
                coordinate_units: &[#(#q_units),*],
                rates: &RATES,
                accelerations: &ACCELERATIONS,
                inputs: &INPUTS,
                input_units: &[#(#u_units),*],
                input_rates: &[#(#ud_names),*],
                input_accelerations: &[#(#udd_names),*],
                parameters: &[#(#params),*],
                selectors: &[#(#selectors),*],
                observed: &[#(#observed),*],
                frames: &FRAMES,
                bodies: &BODIES,
                root_position: [#(#root_position),*],
                root_rotations: &[#(#root_rotations),*],
            };

            /// Number of scalars [`boxfish_model::Model::observe`] writes.
            pub const OBSERVED_LEN: usize = #total;

            #type_doc
            #[derive(Debug, Clone, Copy, PartialEq, Default)]
            pub struct #ty {
                /// Parameter values (SI).
                pub params: Parameters,
                /// The force law chosen for each selector.
                pub laws: Laws,
            }

            /// This model with the spec's parameters and default laws, for the runtime.
            pub fn new_model() -> Box<dyn boxfish_model::Model> {
                Box::new(#ty::default())
            }

            impl boxfish_model::Model for #ty {
                fn info(&self) -> &'static boxfish_model::ModelInfo {
                    &INFO
                }

                fn parameter(&self, index: usize) -> f64 {
                    match index {
                        #(#get_arms)*
                        _ => panic!("parameter index {index} out of range (the model has {})", #np),
                    }
                }

                fn set_parameter(&mut self, index: usize, value: f64) {
                    match index {
                        #(#set_arms)*
                        _ => panic!("parameter index {index} out of range (the model has {})", #np),
                    }
                }

                fn selector(&self, index: usize) -> usize {
                    match index {
                        #(#sel_get)*
                        _ => panic!("selector index {index} out of range (the model has {})", #ns),
                    }
                }

                fn set_selector(&mut self, index: usize, option: usize) {
                    match index {
                        #(#sel_set)*
                        _ => panic!("selector index {index} out of range (the model has {})", #ns),
                    }
                }

                fn equations_of_motion(&self, x: &boxfish_model::Point, mass: &mut [f64], rhs: &mut [f64]) {
                    let (q, qd, u, ud, udd) = arrays(x);
                    let m = mass_matrix(q, u, &self.params);
                    let f = forcing(q, qd, u, ud, udd, &self.params);
                    let g = generalized_forces(q, qd, u, ud, &self.params, &self.laws);
                    for i in 0..#nl {
                        mass[#nl * i..#nl * (i + 1)].copy_from_slice(&m[i]);
                        rhs[i] = f[i] + g[i];
                    }
                }

                fn observe(&self, x: &boxfish_model::Point, out: &mut [f64]) {
                    let (q, qd, u, ud, _) = arrays(x);
                    let o = observe(q, qd, u, ud, &self.params, &self.laws);
                    #(#flatten)*
                }

                fn lagrangian(&self, x: &boxfish_model::Point) -> f64 {
                    let (q, qd, u, ud, _) = arrays(x);
                    lagrangian(q, qd, u, ud, &self.params)
                }

                fn momenta(&self, x: &boxfish_model::Point, out: &mut [f64]) {
                    let (q, qd, u, ud, _) = arrays(x);
                    out.copy_from_slice(&momenta(q, qd, u, ud, &self.params));
                }

                fn boxed(&self) -> Box<dyn boxfish_model::Model> {
                    Box::new(*self)
                }

                fn as_any(&self) -> &dyn std::any::Any {
                    self
                }
            }

            /// The point's slices as this model's arrays (a wrong length is a caller's bug).
            #[allow(clippy::type_complexity)]
            fn arrays<'a>(x: &boxfish_model::Point<'a>) -> (&'a [f64; #nl], &'a [f64; #nl], &'a [f64; #ml], &'a [f64; #ml], &'a [f64; #ml]) {
                let bad = "a Point of the wrong size for this model";
                (
                    x.q.try_into().expect(bad),
                    x.qd.try_into().expect(bad),
                    x.u.try_into().expect(bad),
                    x.ud.try_into().expect(bad),
                    x.udd.try_into().expect(bad),
                )
            }
        }
    }

    fn emit_observed_struct(&self) -> TokenStream {
        let n = Literal::usize_unsuffixed(self.n());
        let fields = self.observed_fields().into_iter().map(|(name, d, vector)| {
            let id = format_ident!("{name}");
            let d = doc(&d);
            if vector {
                quote! { #d pub #id: [f64; 3], }
            } else {
                quote! { #d pub #id: f64, }
            }
        });
        quote! {
            /// Quantities derived from the state that the equations of motion
            /// eliminate but a user may want to plot (see [`observe`]).
            #[derive(Debug, Clone, Copy, PartialEq, Default)]
            pub struct Observed {
                /// Generalized forces, coordinate order (eq. 16).
                pub Q: [f64; #n],
                #(#fields)*
            }
        }
    }

    /// The body of `generalized_forces` (observe = false) or `observe`.
    fn forces_body(
        &self,
        leaves: &HashMap<Symbol, TokenStream>,
        observe: bool,
    ) -> Result<(TokenStream, OpCount), String> {
        let spec = self.spec;
        let sym = self.sym;
        let n = self.n();
        let mut extra_ops = OpCount::default();

        // Symbolic kinematics of every applied force's point.
        struct Site {
            rotation: [[Atom; 3]; 3],
            position: Vec3,
            velocity: Vec3,
            joint_velocity: Vec3,
            parent_velocity: Vec3,
            jacobian: Vec<Vec3>,
        }
        let mut sites = Vec::new();
        for f in &spec.forces {
            let frame = &spec.frames[f.frame];
            let fk = &self.kin.frames[f.frame];
            let pk = self.kin.point(sym, f.frame, &vector(&f.point));
            // v due to the frame's own joint angles: d r / d angle * rate.
            let mut joint_velocity: Vec3 = [Atom::num(0), Atom::num(0), Atom::num(0)];
            for r in &frame.rotations {
                let angle = symbol!(r.angle.as_str());
                let rate = sym.rate_of(spec, &r.angle);
                for (i, jv) in joint_velocity.iter_mut().enumerate() {
                    *jv = &*jv + pk.position[i].derivative(angle) * Atom::var(rate);
                }
            }
            let parent_velocity: Vec3 = match frame.parent {
                Some(pi) => {
                    std::array::from_fn(|i| sym.time_derivative(&self.kin.frames[pi].origin[i]))
                }
                None => [Atom::num(0), Atom::num(0), Atom::num(0)],
            };
            sites.push(Site {
                rotation: fk.rotation.clone(),
                position: pk.position,
                velocity: pk.velocity,
                joint_velocity,
                parent_velocity,
                jacobian: pk.jacobian,
            });
        }

        let mut block = Collector::default();
        let frame_extras: Vec<(Vec3, Vec3, [[Atom; 3]; 3])> = if observe {
            self.kin
                .frames
                .iter()
                .map(|fk| {
                    let v: Vec3 = std::array::from_fn(|i| sym.time_derivative(&fk.origin[i]));
                    (v, fk.omega.clone(), fk.rotation.clone())
                })
                .collect()
        } else {
            Vec::new()
        };
        let body_cms: Vec<Vec3> = if observe {
            spec.bodies
                .iter()
                .map(|b| {
                    self.kin
                        .point(sym, b.frame, &vector(&b.center_of_mass))
                        .position
                })
                .collect()
        } else {
            Vec::new()
        };
        let mut per_force = Vec::new();
        let mut q_terms: Vec<Vec<TokenStream>> = vec![Vec::new(); n];
        let mut observed_inits = Vec::new();
        for (f, s) in spec.forces.iter().zip(&sites) {
            let name = &f.name;
            let rot_id = format_ident!("rotation_{name}");
            let v_id = format_ident!("v_{name}");
            let r_id = format_ident!("r_{name}");
            let f_id = format_ident!("F_{name}");
            let local_v = format_ident!("v_local_{name}");
            let local_vj = format_ident!("vj_local_{name}");
            let local_vp = format_ident!("vp_local_{name}");
            let rot = block.emit_mat(&s.rotation);
            let v = block.emit_vec(&s.velocity);
            let vj = block.emit_vec(&s.joint_velocity);
            let vp = block.emit_vec(&s.parent_velocity);
            let mut stmts = vec![
                quote! { let #rot_id = #rot; },
                quote! { let #v_id = #v; },
                quote! { let #local_v = rotate_back(&#rot_id, &#v_id); },
                quote! { let #local_vj = rotate_back(&#rot_id, &#vj); },
                quote! { let #local_vp = rotate_back(&#rot_id, &#vp); },
            ];
            // three rotate_back (15 flops each)
            extra_ops.multiplications += 27;
            extra_ops.additions += 18;
            if observe {
                let r = block.emit_vec(&s.position);
                stmts.push(quote! { let #r_id = #r; });
            }

            // The law, or a match over the selector's options.
            let frame = &spec.frames[f.frame];
            let mut builtin_leaves = leaves.clone();
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let kl = Literal::usize_unsuffixed(k);
                builtin_leaves.insert(
                    symbol!(format!("v_{axis}").as_str()),
                    quote! { #local_v[#kl] },
                );
                builtin_leaves.insert(
                    symbol!(format!("vj_{axis}").as_str()),
                    quote! { #local_vj[#kl] },
                );
                builtin_leaves.insert(
                    symbol!(format!("vp_{axis}").as_str()),
                    quote! { #local_vp[#kl] },
                );
            }
            if frame.rotations.len() == 1 {
                let a = &frame.rotations[0].angle;
                let aid = format_ident!("{a}");
                let rid = format_ident!("{}", sym.rate_of(spec, a).get_stripped_name());
                builtin_leaves.insert(symbol!("joint_angle"), quote! { #aid });
                builtin_leaves.insert(symbol!("joint_rate"), quote! { #rid });
            }
            let observed_names = &spec.force_laws[f.laws[0]].observed;
            let mut arms = Vec::new();
            let mut arm_ops: Vec<OpCount> = Vec::new();
            for &li in &f.laws {
                let law = &self.laws[li];
                if law.uses_joint && frame.rotations.len() != 1 {
                    return Err(format!(
                        "force `{name}`: law `{}` reads joint_angle/joint_rate, but frame `{}` has {} rotations (exactly 1 needed)",
                        law.name,
                        frame.name,
                        frame.rotations.len()
                    ));
                }
                let bindings = argument_bindings(law, f);
                let mut arm_leaves = builtin_leaves.clone();
                for d in &law.definitions {
                    let id = format_ident!("{}", d.name);
                    arm_leaves.insert(d.symbol, quote! { #id });
                }
                // Arm temporaries live in the arm's own scope.
                let mut arm_next = 0;
                let mut arm = Block::new(&arm_leaves, &mut arm_next);
                let bound: Vec<Atom> = law
                    .definitions
                    .iter()
                    .map(|d| bind_arguments(&d.expression, &bindings))
                    .collect();
                for b in &bound {
                    arm.count(b);
                }
                for (d, b) in law.definitions.iter().zip(&bound) {
                    let id = format_ident!("{}", d.name);
                    arm.bind(&id, b).map_err(|e| {
                        format!("force `{name}`, law `{}`, `{}`: {e}", law.name, d.name)
                    })?;
                }
                let obs: Vec<Ident> = observed_names
                    .iter()
                    .map(|o| format_ident!("{o}"))
                    .collect();
                let body = &arm.statements;
                let out = if observe {
                    quote! { ([F_x, F_y, F_z], #(#obs),*) }
                } else {
                    quote! { [F_x, F_y, F_z] }
                };
                arm_ops.push(arm.ops);
                arms.push((law.name.clone(), quote! { { #(#body)* #out } }));
            }
            // Count the most expensive option (a run uses one of them).
            let worst = arm_ops
                .iter()
                .copied()
                .max_by_key(OpCount::total)
                .unwrap_or_default();
            extra_ops.add(worst);
            let local_f = format_ident!("f_local_{name}");
            let obs_ids: Vec<Ident> = observed_names
                .iter()
                .map(|o| format_ident!("{o}_{name}"))
                .collect();
            let pattern = if observe {
                quote! { (#local_f, #(#obs_ids),*) }
            } else {
                quote! { #local_f }
            };
            let value = match &f.selector {
                None => arms.remove(0).1,
                Some(sel) => {
                    let s = spec
                        .selectors
                        .iter()
                        .find(|s| &s.name == sel)
                        .expect("validated");
                    let ty = format_ident!("{}", camel(&s.name));
                    let field = format_ident!("{}", s.name);
                    let match_arms = arms.into_iter().map(|(law, body)| {
                        let variant = format_ident!("{}", camel(&law));
                        quote! { #ty::#variant => #body }
                    });
                    quote! { match laws.#field { #(#match_arms),* } }
                }
            };
            stmts.push(quote! { let #pattern = #value; });
            stmts.push(quote! { let #f_id = rotate(&#rot_id, &#local_f); });
            extra_ops.multiplications += 9;
            extra_ops.additions += 6;
            // Q_k += F . d r / d q_k
            for (k, jac) in s.jacobian.iter().enumerate() {
                if jac.iter().all(|a| a.is_zero()) {
                    continue;
                }
                let mut parts = Vec::new();
                for (i, a) in jac.iter().enumerate() {
                    if a.is_zero() {
                        continue;
                    }
                    let il = Literal::usize_unsuffixed(i);
                    let t = block.emit(a);
                    parts.push(quote! { #f_id[#il] * #t });
                    extra_ops.multiplications += 1;
                }
                extra_ops.additions +=
                    parts.len().saturating_sub(1) + usize::from(!q_terms[k].is_empty());
                q_terms[k].push(quote! { #(#parts)+* });
            }
            per_force.push(stmts);
            if observe {
                observed_inits.push(quote! { #f_id, #r_id, #v_id, });
                for o in &obs_ids {
                    observed_inits.push(quote! { #o, });
                }
            }
        }
        let q_values: Vec<TokenStream> = q_terms
            .iter()
            .map(|t| {
                if t.is_empty() {
                    quote! { 0.0 }
                } else {
                    quote! { #(#t)+* }
                }
            })
            .collect();

        let mut frame_stmts = Vec::new();
        if observe {
            for ((v, w, r), fr) in frame_extras.iter().zip(&spec.frames) {
                let vid = format_ident!("velocity_{}", fr.name);
                let wid = format_ident!("omega_{}", fr.name);
                let rv = block.emit_vec(v);
                let rw = block.emit_vec(w);
                let rr = block.emit_mat(r);
                frame_stmts.push(quote! { let #vid = rotate_back(&#rr, &#rv); let #wid = #rw; });
                observed_inits.push(quote! { #vid, #wid, });
            }
            for (c, b) in body_cms.iter().zip(&spec.bodies) {
                let id = format_ident!("cm_{}", b.name);
                let rc = block.emit_vec(c);
                frame_stmts.push(quote! { let #id = #rc; });
                observed_inits.push(quote! { #id, });
            }
        }
        let sym = self.sym;
        let inputs: Vec<(Symbol, TokenStream)> = [&sym.q, &sym.qd, &sym.u, &sym.ud, &sym.params]
            .into_iter()
            .flatten()
            .map(|s| (*s, leaves[s].clone()))
            .collect();
        let optimized = block.finish(&inputs)?;
        let mut ops = optimized.ops;
        ops.add(extra_ops);
        let shared = optimized.statements;
        let per_force = per_force.into_iter().flatten();
        let tail = if observe {
            quote! {
                let Q = [#(#q_values),*];
                Observed { Q, #(#observed_inits)* }
            }
        } else {
            quote! { [#(#q_values),*] }
        };
        Ok((
            quote! {
                #(#shared)*
                #(#per_force)*
                #(#frame_stmts)*
                #tail
            },
            ops,
        ))
    }
}
