//! The closed-form route's functions: each Euler-Lagrange term of the whole
//! Lagrangian through Symbolica's optimizer.

pub mod applied;
pub mod equations;
pub mod observe;
pub mod torques;

use std::collections::HashMap;

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use symbolica::atom::{Atom, Symbol};

use crate::derive::algebra::upper_triangle;
use crate::derive::closed_form::Equations;
use crate::emit::closed_form::equations::{
    equations_of_motion, equations_of_motion_with_water, generalized_forces,
};
use crate::emit::closed_form::observe::observe;
use crate::emit::closed_form::torques::joint_torques;
use crate::emit::emitter::{Emitter, Unpacks};
use crate::emit::law_functions::LawVariant;
use crate::emit::lower_instructions::{Term, lower};
use crate::emit::names::doc;
use crate::emit::stats::{OpCount, Stats};

impl Emitter<'_> {
    /// The closed-form route's functions: each Euler-Lagrange term of the
    /// whole Lagrangian through Symbolica's optimizer.
    pub(crate) fn closed_form_functions(
        &self,
        eqs: &Equations,
        variants: &[LawVariant],
        stats: &mut Stats,
        label: &str,
    ) -> Result<TokenStream, String> {
        let name = |f: &str| format!("{label}{f}");
        let n = self.n();
        let m = self.m();
        let order = self.order_doc();
        let leaves = self.leaves();
        let Unpacks {
            state: unpack_qqd,
            positions: unpack_qu,
            with_udd: unpack_all,
            with_qdd: unpack_torques,
        } = self.unpacks();
        let qdd_doc = self.qdd_doc();
        let nl = Literal::usize_unsuffixed(n);
        let ml = Literal::usize_unsuffixed(m);
        // lagrangian
        let (lag, ops) = self.scalar_fn(&leaves, std::slice::from_ref(&eqs.lagrangian))?;
        stats.functions.push((name("lagrangian"), ops));
        let lag_value = lag.1[0].tokens();
        let lag_stmts = &lag.0;

        // momenta
        let (mom, ops) = self.scalar_fn(&leaves, &eqs.momenta)?;
        stats.functions.push((name("momenta"), ops));
        let (mom_stmts, mom_values) = mom;
        let mom_values: Vec<TokenStream> = mom_values.iter().map(Term::tokens).collect();

        // mass matrix: upper triangle, mirrored (M is symmetric by construction)
        let (mm, ops) = self.scalar_fn(&leaves, &upper_triangle(&eqs.mass_matrix))?;
        stats.functions.push((name("mass_matrix"), ops));
        let (mm_stmts, mm_values) = mm;
        let mass = self.symmetric(&mm_values);

        // forcing
        let (fo, ops) = self.scalar_fn(&leaves, &eqs.forcing)?;
        stats.functions.push((name("forcing"), ops));
        let (fo_stmts, fo_values) = fo;
        let fo_values: Vec<TokenStream> = fo_values.iter().map(Term::tokens).collect();

        let (gf_body, ops, default_ops) = generalized_forces(self, &leaves, variants)?;
        stats.push(&name("generalized_forces"), ops, default_ops);
        let (obs_body, ops, default_ops) = observe(self, &leaves, variants)?;
        stats.push(&name("observe"), ops, default_ops);
        let (eom_body, ops, default_ops) = equations_of_motion(self, eqs, &leaves, variants)?;
        stats.push(&name("equations_of_motion"), ops, default_ops);
        // With a scaled water share: the pass above is the bodies' alone, and
        // a second pass has bodies and water together; the entry point picks
        // one by the scale.
        let eom = match &eqs.split {
            None => quote! {
                /// The equations of motion `M qdd = rhs` in one pass: the mass matrix
                /// and the right-hand side `forcing + Q`, equal to [`mass_matrix`],
                /// [`forcing`] plus [`generalized_forces`] to rounding. One optimizer
                /// pass over all of them shares every common subexpression (each sine
                /// and cosine is computed once); the force laws are the same functions.
                #order
                /// - `laws`: the force law chosen for each selector
                pub fn equations_of_motion(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters, laws: &Laws) -> ([[f64; #nl]; #nl], [f64; #nl]) {
                    #unpack_all
                    #eom_body
                }
            },
            Some(split) => {
                let (wet_body, ops, default_ops) =
                    equations_of_motion_with_water(self, eqs, &leaves, variants)?;
                stats.push(&name("equations_of_motion (water on)"), ops, default_ops);
                let scale = &leaves[&split.scale];
                let name = split.scale.get_stripped_name();
                let entry = doc(&format!(
                    "The equations of motion `M qdd = rhs` in one pass: the mass matrix and the right-hand side `forcing + Q`, equal to [`mass_matrix`], [`forcing`] plus [`generalized_forces`] to rounding. While `{name}` is 0 the water's terms vanish and [`equations_of_motion_dry`] computes the bodies' alone; otherwise [`equations_of_motion_wet`] computes bodies and water in one pass."
                ));
                let dry = doc(&format!(
                    "[`equations_of_motion`] with `{name} = 0`: the bodies' terms and the applied forces, one optimizer pass over all of them (each sine and cosine once)."
                ));
                let wet = doc(&format!(
                    "[`equations_of_motion`] with `{name}` not 0: bodies, water and applied forces in one optimizer pass."
                ));
                quote! {
                    #entry
                    #order
                    /// - `laws`: the force law chosen for each selector
                    pub fn equations_of_motion(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters, laws: &Laws) -> ([[f64; #nl]; #nl], [f64; #nl]) {
                        if #scale == 0.0 {
                            equations_of_motion_dry(q, qd, u, ud, udd, p, laws)
                        } else {
                            equations_of_motion_wet(q, qd, u, ud, udd, p, laws)
                        }
                    }

                    #dry
                    #order
                    /// - `laws`: the force law chosen for each selector
                    pub fn equations_of_motion_dry(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters, laws: &Laws) -> ([[f64; #nl]; #nl], [f64; #nl]) {
                        #unpack_all
                        #eom_body
                    }

                    #wet
                    #order
                    /// - `laws`: the force law chosen for each selector
                    pub fn equations_of_motion_wet(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters, laws: &Laws) -> ([[f64; #nl]; #nl], [f64; #nl]) {
                        #unpack_all
                        #wet_body
                    }
                }
            }
        };
        let (tau_body, ops, default_ops) = joint_torques(self, eqs, &leaves, variants)?;
        stats.push(&name("joint_torques"), ops, default_ops);
        Ok(quote! {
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
                #mass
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

            #eom

            /// The torque (force, for a sliding input) each input's motor supplies
            /// to follow the prescribed motion, in input order: the input's
            /// Euler-Lagrange equation
            /// `tau_j = d/dt(dL/dud_j) - dL/du_j - Q_uj`, with the time derivative
            /// expanded by the chain rule and `Q_uj = sum_i F_i . d r_i / d u_j` the
            /// applied forces' load on the input.
            #order
            #qdd_doc
            /// - `laws`: the force law chosen for each selector
            pub fn joint_torques(q: &[f64; #nl], qd: &[f64; #nl], qdd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters, laws: &Laws) -> [f64; #ml] {
                #unpack_torques
                #tau_body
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

        })
    }

    /// Statements and value terms for a list of expressions, optimized
    /// together by Symbolica (Horner schemes, common pairs).
    #[allow(clippy::type_complexity)]
    pub(crate) fn scalar_fn(
        &self,
        leaves: &HashMap<Symbol, TokenStream>,
        exprs: &[Atom],
    ) -> Result<((Vec<TokenStream>, Vec<Term>), OpCount), String> {
        let o = lower(exprs, &self.inputs(leaves, true, false))?;
        Ok(((o.statements, o.outputs), o.ops))
    }
}
