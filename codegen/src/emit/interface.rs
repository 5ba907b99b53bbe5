//! The model as the runtime sees it: `INFO`, the value type holding
//! parameters and law choices, and its `boxfish_model::Model` impl.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derive::symbols::rate_name;
use crate::emit::emitter::Emitter;
use crate::emit::names::{camel, doc, lit_str, torque_name};

impl Emitter<'_> {
    /// The model as the runtime sees it: `INFO` (names and sizes), a value
    /// type holding parameters and law choices, and its `boxfish_model::Model`
    /// implementation, so the runtime needs no model-specific code.
    pub(crate) fn emit_interface(&self) -> TokenStream {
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
        let body_masses: Vec<Literal> = spec.bodies.iter().map(|b| lit_str(&b.mass)).collect();
        let torque_names: Vec<Literal> = spec
            .inputs
            .iter()
            .map(|c| lit_str(&torque_name(&c.name)))
            .collect();
        let params = spec.parameters.iter().map(|p| {
            let (pn, pu, pd) = (lit_str(&p.name), lit_str(p.si_unit), lit_str(&p.doc));
            let v = number(p.value);
            let (low, high, open_low) = (number(p.range.low), number(p.range.high), p.range.open_low);
            quote! {
                boxfish_model::ParameterInfo {
                    name: #pn, unit: #pu, doc: #pd, default: #v, low: #low, high: #high, open_low: #open_low,
                }
            }
        });
        let body_length = match spec.body_length {
            Some(l) => {
                let l = number(l);
                quote! { Some(#l) }
            }
            None => quote! { None },
        };
        let selectors = spec.selectors.iter().map(|s| {
            let (sn, sd) = (lit_str(&s.name), lit_str(&s.doc));
            let ty = format_ident!("{}", camel(&s.name));
            quote! { boxfish_model::SelectorInfo { name: #sn, doc: #sd, options: &#ty::NAMES } }
        });
        let presets = spec.presets.iter().map(|p| {
            let (pn, pd) = (lit_str(&p.name), lit_str(&p.doc));
            let values = p.parameters.iter().map(|(k, v)| {
                let k = lit_str(k);
                let lit = Literal::f64_unsuffixed(v.abs());
                if *v < 0.0 {
                    quote! { (#k, -#lit) }
                } else {
                    quote! { (#k, #lit) }
                }
            });
            let chosen = p.selectors.iter().map(|(k, v)| {
                let (k, v) = (lit_str(k), lit_str(v));
                quote! { (#k, #v) }
            });
            quote! {
                boxfish_model::PresetInfo {
                    name: #pn,
                    doc: #pd,
                    parameters: &[#(#values),*],
                    selectors: &[#(#chosen),*],
                }
            }
        });
        let (observed, total) = self.observed_info();
        let total = Literal::usize_unsuffixed(total);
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
        let own_impl = self.model_impl(&ty, &TokenStream::new());
        let cross = match self.cross_check_route() {
            None => quote! {
                /// This model derived by its other route, for the tests that compare
                /// the two: none is emitted for this spec.
                pub fn new_cross_check_model() -> Option<Box<dyn boxfish_model::Model>> {
                    None
                }
            },
            Some(route) => {
                let cty = format_ident!("{}CrossCheck", camel(&spec.name));
                let d = doc(&format!(
                    "The `{}` model with the functions of the {} route ([`cross_check`]), for the tests that compare the two routes.",
                    spec.name,
                    route.name()
                ));
                let cross_impl = self.model_impl(&cty, &quote! { cross_check:: });
                quote! {
                    #d
                    #[derive(Debug, Clone, Copy, PartialEq, Default)]
                    pub struct #cty {
                        /// Parameter values (SI).
                        pub params: Parameters,
                        /// The force law chosen for each selector.
                        pub laws: Laws,
                    }

                    /// This model derived by its other route ([`cross_check`]), with the
                    /// spec's parameters and default laws.
                    pub fn new_cross_check_model() -> Option<Box<dyn boxfish_model::Model>> {
                        Some(Box::new(#cty::default()))
                    }

                    #cross_impl
                }
            }
        };
        let type_doc = doc(&format!(
            "The `{}` model as the runtime sees it: its parameters and law choices, with the equations (see [`INFO`] for every name).",
            spec.name
        ));
        quote! {
            /// Names and sizes of this model, for the runtime.
            pub static INFO: boxfish_model::ModelInfo = boxfish_model::ModelInfo {
                name: #name,
                doc: #model_doc,
                body_length: #body_length,
                coordinates: &COORDINATES,
                coordinate_units: &[#(#q_units),*],
                rates: &RATES,
                accelerations: &ACCELERATIONS,
                inputs: &INPUTS,
                input_units: &[#(#u_units),*],
                input_rates: &[#(#ud_names),*],
                input_accelerations: &[#(#udd_names),*],
                torques: &[#(#torque_names),*],
                body_masses: &[#(#body_masses),*],
                parameters: &[#(#params),*],
                selectors: &[#(#selectors),*],
                presets: &[#(#presets),*],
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

            #own_impl

            #cross

            /// The point's slices as this model's arrays (a wrong length is a caller's bug),
            /// of `f64` or of `boxfish_model::Lanes`.
            #[allow(clippy::type_complexity)]
            fn arrays<'a, S>(x: &boxfish_model::Point<'a, S>) -> (&'a [S; #nl], &'a [S; #nl], &'a [S; #ml], &'a [S; #ml], &'a [S; #ml]) {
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

    /// The `ObservedInfo` of every observed output, and their total length.
    pub(crate) fn observed_info(&self) -> (Vec<TokenStream>, usize) {
        let nl = Literal::usize_unsuffixed(self.n());
        let mut observed = vec![quote! {
            boxfish_model::ObservedInfo { name: "Q", doc: "Generalized forces, coordinate order (eq. 16).", len: #nl }
        }];
        let mut at = self.n();
        for (field, d, vector) in self.observed_fields() {
            let (fl, dl) = (lit_str(&field), lit_str(&d));
            let len = if vector { 3 } else { 1 };
            let ll = Literal::usize_unsuffixed(len);
            observed.push(quote! { boxfish_model::ObservedInfo { name: #fl, doc: #dl, len: #ll } });
            at += len;
        }
        (observed, at)
    }

    /// The statements that flatten an `Observed` `o` into `out`.
    pub(crate) fn observed_flatten(&self) -> Vec<TokenStream> {
        let nl = Literal::usize_unsuffixed(self.n());
        let mut flatten = vec![quote! { out[0..#nl].copy_from_slice(&o.Q); }];
        let mut at = self.n();
        for (field, _, vector) in self.observed_fields() {
            let id = format_ident!("{field}");
            let a = Literal::usize_unsuffixed(at);
            if vector {
                let b = Literal::usize_unsuffixed(at + 3);
                flatten.push(quote! { out[#a..#b].copy_from_slice(&o.#id); });
                at += 3;
            } else {
                flatten.push(quote! { out[#a] = o.#id; });
                at += 1;
            }
        }
        flatten
    }

    /// `impl boxfish_model::Model for TY`, calling the functions under `path`.
    pub(crate) fn model_impl(&self, ty: &Ident, path: &TokenStream) -> TokenStream {
        let spec = self.spec;
        let n = self.n();
        let nl = Literal::usize_unsuffixed(n);
        let np = Literal::usize_unsuffixed(spec.parameters.len());
        let ns = Literal::usize_unsuffixed(spec.selectors.len());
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
        let flatten = self.observed_flatten();
        quote! {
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
                    let (m, r) = #path equations_of_motion(q, qd, u, ud, udd, &self.params, &self.laws);
                    for i in 0..#nl {
                        mass[#nl * i..#nl * (i + 1)].copy_from_slice(&m[i]);
                    }
                    rhs.copy_from_slice(&r);
                }

                fn equations_of_motion_lanes(&self, x: &boxfish_model::Point<boxfish_model::Lanes>, mass: &mut [boxfish_model::Lanes], rhs: &mut [boxfish_model::Lanes]) {
                    let (q, qd, u, ud, udd) = arrays(x);
                    let (m, r) = #path equations_of_motion(q, qd, u, ud, udd, &self.params, &self.laws);
                    for i in 0..#nl {
                        mass[#nl * i..#nl * (i + 1)].copy_from_slice(&m[i]);
                    }
                    rhs.copy_from_slice(&r);
                }

                fn equations_of_motion_separate(&self, x: &boxfish_model::Point, mass: &mut [f64], rhs: &mut [f64]) {
                    let (q, qd, u, ud, udd) = arrays(x);
                    let m = #path mass_matrix(q, u, &self.params);
                    let f = #path forcing(q, qd, u, ud, udd, &self.params);
                    let g = #path generalized_forces(q, qd, u, ud, &self.params, &self.laws);
                    for i in 0..#nl {
                        mass[#nl * i..#nl * (i + 1)].copy_from_slice(&m[i]);
                        rhs[i] = f[i] + g[i];
                    }
                }

                fn observe(&self, x: &boxfish_model::Point, out: &mut [f64]) {
                    let (q, qd, u, ud, _) = arrays(x);
                    let o = #path observe(q, qd, u, ud, &self.params, &self.laws);
                    #(#flatten)*
                }

                fn joint_torques(&self, x: &boxfish_model::Point, qdd: &[f64], out: &mut [f64]) {
                    let (q, qd, u, ud, udd) = arrays(x);
                    let qdd = qdd.try_into().expect("qdd of the wrong size for this model");
                    out.copy_from_slice(&#path joint_torques(q, qd, qdd, u, ud, udd, &self.params, &self.laws));
                }

                fn lagrangian(&self, x: &boxfish_model::Point) -> f64 {
                    let (q, qd, u, ud, _) = arrays(x);
                    #path lagrangian(q, qd, u, ud, &self.params)
                }

                fn kinetic_energy(&self, x: &boxfish_model::Point) -> f64 {
                    let (q, qd, u, ud, _) = arrays(x);
                    #path lagrangian(q, qd, u, ud, &self.params) + potential(q, u, &self.params)
                }

                fn momenta(&self, x: &boxfish_model::Point, out: &mut [f64]) {
                    let (q, qd, u, ud, _) = arrays(x);
                    out.copy_from_slice(&#path momenta(q, qd, u, ud, &self.params));
                }

                fn boxed(&self) -> Box<dyn boxfish_model::Model> {
                    Box::new(*self)
                }

                fn as_any(&self) -> &dyn std::any::Any {
                    self
                }
            }

        }
    }
}

/// A number as a Rust expression: its sign written out, infinities by name.
fn number(x: f64) -> TokenStream {
    if x == f64::INFINITY {
        quote! { f64::INFINITY }
    } else if x == f64::NEG_INFINITY {
        quote! { f64::NEG_INFINITY }
    } else {
        let v = Literal::f64_unsuffixed(x.abs());
        if x < 0.0 {
            quote! { -#v }
        } else {
            quote! { #v }
        }
    }
}
