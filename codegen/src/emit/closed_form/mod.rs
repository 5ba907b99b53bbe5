//! The closed-form route's functions: each Euler-Lagrange term of the whole
//! Lagrangian through Symbolica's optimizer.

pub mod applied;
pub mod equations;
pub mod observe;
pub mod torques;

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::quote;
use symbolica::atom::{Atom, Symbol};

use crate::derive::algebra::upper_triangle;
use crate::derive::closed_form::Equations;
use crate::emit::closed_form::equations::{
    equations_of_motion, equations_of_motion_with_water, generalized_forces,
};
use crate::emit::closed_form::observe::observe;
use crate::emit::closed_form::torques::joint_torques;
use crate::emit::emitter::Emitter;
use crate::emit::law_functions::LawVariant;
use crate::emit::lower_instructions::{Operand, lower};
use crate::emit::names::doc;
use crate::emit::signatures::{self, EquationsOfMotion, Function, RouteFunctions};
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
        let leaves = self.leaves();
        let (lag, ops) = self.scalar_fn(&leaves, std::slice::from_ref(&eqs.lagrangian))?;
        stats.functions.push((name("lagrangian"), ops));
        let (mom, ops) = self.scalar_fn(&leaves, &eqs.momenta)?;
        stats.functions.push((name("momenta"), ops));
        // M's upper triangle, mirrored (M is symmetric by construction).
        let (mm, ops) = self.scalar_fn(&leaves, &upper_triangle(&eqs.mass_matrix))?;
        stats.functions.push((name("mass_matrix"), ops));
        let (fo, ops) = self.scalar_fn(&leaves, &eqs.forcing)?;
        stats.functions.push((name("forcing"), ops));
        let (gf, ops, default_ops) = generalized_forces(self, &leaves, variants)?;
        stats.push(&name("generalized_forces"), ops, default_ops);
        let (obs, ops, default_ops) = observe(self, &leaves, variants)?;
        stats.push(&name("observe"), ops, default_ops);
        let (eom, ops, default_ops) = equations_of_motion(self, eqs, &leaves, variants)?;
        stats.push(&name("equations_of_motion"), ops, default_ops);
        // With a scaled water share: the pass above is the bodies' alone, and
        // a second pass has bodies and water together; the entry point picks
        // one by the scale.
        let equations_of_motion = match &eqs.split {
            None => EquationsOfMotion::One(Function {
                notes: quote! {
                    /// The equations of motion `M qdd = rhs` in one pass: the mass matrix
                    /// and the right-hand side `forcing + Q`, equal to [`mass_matrix`],
                    /// [`forcing`] plus [`generalized_forces`] to rounding. One optimizer
                    /// pass over all of them shares every common subexpression (each sine
                    /// and cosine is computed once); the force laws are the same functions.
                },
                body: eom,
            }),
            Some(split) => {
                let (wet, ops, default_ops) =
                    equations_of_motion_with_water(self, eqs, &leaves, variants)?;
                stats.push(&name("equations_of_motion (water on)"), ops, default_ops);
                let name = split.scale.get_stripped_name();
                EquationsOfMotion::ByScale {
                    scale: leaves[&split.scale].clone(),
                    notes: doc(&format!(
                        "The equations of motion `M qdd = rhs` in one pass: the mass matrix and the right-hand side `forcing + Q`, equal to [`mass_matrix`], [`forcing`] plus [`generalized_forces`] to rounding. While `{name}` is 0 the water's terms vanish and [`equations_of_motion_dry`] computes the bodies' alone; otherwise [`equations_of_motion_wet`] computes bodies and water in one pass."
                    )),
                    dry: Function {
                        notes: doc(&format!(
                            "[`equations_of_motion`] with `{name} = 0`: the bodies' terms and the applied forces, one optimizer pass over all of them (each sine and cosine once)."
                        )),
                        body: eom,
                    },
                    wet: Function {
                        notes: doc(&format!(
                            "[`equations_of_motion`] with `{name}` not 0: bodies, water and applied forces in one optimizer pass."
                        )),
                        body: wet,
                    },
                }
            }
        };
        let (tau, ops, default_ops) = joint_torques(self, eqs, &leaves, variants)?;
        stats.push(&name("joint_torques"), ops, default_ops);
        let values = |v: &[Operand]| {
            let v = v.iter().map(Operand::tokens);
            quote! { [#(#v),*] }
        };
        let body = |(stmts, value): (Vec<TokenStream>, TokenStream)| quote! { #(#stmts)* #value };
        let (lag_value, mom_values, mass, fo_values) = (
            lag.1[0].tokens(),
            values(&mom.1),
            self.symmetric(&mm.1),
            values(&fo.1),
        );
        signatures::write(
            self,
            RouteFunctions {
                lagrangian: Function {
                    notes: quote! {
                        /// The Lagrangian L = T - V (eq. 14).
                    },
                    body: body((lag.0, lag_value)),
                },
                momenta: Function {
                    notes: quote! {
                        /// Generalized momenta dL/dqd, in coordinate order.
                    },
                    body: body((mom.0, mom_values)),
                },
                mass_matrix: Function {
                    notes: quote! {
                        /// Mass matrix M = d2L / dqd dqd (eq. 15), symmetric; rows and columns in coordinate order.
                    },
                    body: body((mm.0, mass)),
                },
                forcing: Function {
                    notes: quote! {
                        /// The Euler-Lagrange terms other than M qdd and Q (eqs. 15-16):
                        /// `dL/dq - d2L/dqd dq * qd - d2L/dqd du * ud - d2L/dqd dud * udd`,
                        /// so that `M qdd = forcing + Q`.
                    },
                    body: body((fo.0, fo_values)),
                },
                generalized_forces: Function {
                    notes: quote! {
                        /// Generalized forces `Q_k = sum_j F_j . d r_j / d q_k` (eq. 16) of every applied force.
                    },
                    body: gf,
                },
                equations_of_motion,
                joint_torques: Function {
                    notes: quote! {
                        /// The torque (force, for a sliding input) each input's motor supplies
                        /// to follow the prescribed motion, in input order: the input's
                        /// Euler-Lagrange equation
                        /// `tau_j = d/dt(dL/dud_j) - dL/du_j - Q_uj`, with the time derivative
                        /// expanded by the chain rule and `Q_uj = sum_i F_i . d r_i / d u_j` the
                        /// applied forces' load on the input.
                    },
                    body: tau,
                },
                observe: obs,
            },
        )
    }

    /// Statements and value terms for a list of expressions, optimized
    /// together by Symbolica (Horner schemes, common pairs).
    #[allow(clippy::type_complexity)]
    pub(crate) fn scalar_fn(
        &self,
        leaves: &HashMap<Symbol, TokenStream>,
        exprs: &[Atom],
    ) -> Result<((Vec<TokenStream>, Vec<Operand>), OpCount), String> {
        let o = lower(exprs, &self.inputs(leaves, true, false))?;
        Ok(((o.statements, o.outputs), o.ops))
    }
}
