//! The whole generated module: its header, value types, the force laws'
//! functions, the potential, each route's functions and the interface.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::emit::cse::Block;
use crate::emit::emitter::Emitter;
use crate::emit::law_functions::LawVariant;
use crate::emit::names::doc;
use crate::emit::stats::Stats;

impl Emitter<'_> {
    pub fn emit(&self) -> Result<(TokenStream, Stats), String> {
        let mut stats = Stats::default();
        let header = self.emit_header();
        let params = self.emit_parameters();
        let laws = self.emit_law_selection();
        // the force laws, each variant once, called by both routes
        let variants = self.law_variants()?;
        let law_fns: Vec<&TokenStream> = variants.iter().map(|v| &v.function).collect();
        let route = self.spec.derivation.route;
        let primary = self.route_functions(route, &variants, &mut stats, "")?;
        let cross = match self.cross_check_route() {
            Some(other) => {
                let functions =
                    self.route_functions(other, &variants, &mut stats, "cross-check: ")?;
                let d = doc(&format!(
                    "The same functions derived by the {} route: the cross-check of the {} route's, which the model uses (tests compare the two).",
                    other.name(),
                    route.name()
                ));
                quote! {
                    #d
                    pub mod cross_check {
                        use super::*;
                        #functions
                    }
                }
            }
            None => TokenStream::new(),
        };
        let observed_struct = self.emit_observed_struct();
        let interface = self.emit_interface();
        let potential = self.emit_potential()?;
        let tokens = quote! {
            #![allow(non_snake_case, unused_variables, unused_imports, clippy::all)]
            use boxfish_model::support::lanewise::{atan_folded, cos_2atan2, sgn, sin_2atan2};
            use boxfish_model::support::{dot, rotate, rotate_back};

            #header
            #params
            #laws
            #observed_struct

            #(#law_fns)*

            #potential

            #primary

            #cross

            #interface
        };
        Ok((tokens, stats))
    }

    /// `potential(q, u, p)`: the V of L = T - V, which both routes share.
    pub(crate) fn emit_potential(&self) -> Result<TokenStream, String> {
        let nl = Literal::usize_unsuffixed(self.n());
        let ml = Literal::usize_unsuffixed(self.m());
        let leaves = self.leaves();
        let mut next = 0;
        let mut block = Block::new(&leaves, &mut next);
        block.count(self.potential);
        let value = block.emit(self.potential)?;
        let stmts = &block.statements;
        let unpack = self.unpack(&[("q", &self.sym.q), ("u", &self.sym.u)]);
        let order = self.order_doc();
        Ok(quote! {
            /// The potential V(q, u) of the Lagrangian L = T - V (the spec's
            /// `lagrangian.potential`).
            #order
            pub fn potential(q: &[f64; #nl], u: &[f64; #ml], p: &Parameters) -> f64 {
                #unpack
                #(#stmts)*
                #value
            }
        })
    }

    /// Every function of one route (lagrangian, momenta, mass_matrix,
    /// forcing, generalized_forces, equations_of_motion, joint_torques,
    /// observe), their operation counts in `stats` under `label`.
    pub(crate) fn route_functions(
        &self,
        route: boxfish_model_spec::Route,
        variants: &[LawVariant],
        stats: &mut Stats,
        label: &str,
    ) -> Result<TokenStream, String> {
        match route {
            boxfish_model_spec::Route::ClosedForm => {
                let eqs = self
                    .eqs
                    .ok_or("the closed-form route's equations were not derived")?;
                self.closed_form_functions(eqs, variants, stats, label)
            }
            boxfish_model_spec::Route::Recursive => {
                let rec = self.rec.ok_or("the recursive route was not prepared")?;
                crate::emit::recursive::Recursive {
                    emitter: self,
                    rec,
                    variants,
                }
                .functions(stats, label)
            }
        }
    }
}
