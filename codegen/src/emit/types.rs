//! The generated module's names and value types: its constants, the
//! `Parameters` struct, the law selection (`Laws`) and `Observed`.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derive::symbols::rate_name;
use crate::emit::emitter::Emitter;
use crate::emit::names::{camel, doc, lit_str};

impl Emitter<'_> {
    pub(crate) fn emit_header(&self) -> TokenStream {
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

    pub(crate) fn emit_parameters(&self) -> TokenStream {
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

    pub(crate) fn emit_law_selection(&self) -> TokenStream {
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
            let vdocs = s.options.iter().zip(&s.laws).map(|(o, l)| {
                let law = self
                    .spec
                    .force_laws
                    .iter()
                    .find(|x| &x.name == l)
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
    pub(crate) fn observed_fields(&self) -> Vec<(String, String, bool)> {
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

    pub(crate) fn emit_observed_struct(&self) -> TokenStream {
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
}
