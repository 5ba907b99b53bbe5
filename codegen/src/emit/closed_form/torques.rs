//! The closed form's `joint_torques`: each input's Euler-Lagrange terms
//! less the applied forces' load on it.

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::quote;
use symbolica::atom::Symbol;

use crate::derive::closed_form::Equations;
use crate::emit::closed_form::applied::{AppliedForces, Body};
use crate::emit::emitter::Emitter;
use crate::emit::law_functions::LawVariant;
use crate::emit::lower_instructions::Collector;

/// `tau_j = (the input's Euler-Lagrange terms) - sum F . d r / d u_j`.
pub(crate) fn joint_torques(
    e: &Emitter<'_>,
    eqs: &Equations,
    leaves: &HashMap<Symbol, TokenStream>,
    variants: &[LawVariant],
) -> Result<Body, String> {
    let mut block = Collector::default();
    let own = eqs
        .torques
        .iter()
        .map(|a| block.emit(a))
        .collect::<Result<Vec<_>, _>>()?;
    let mut applied = AppliedForces::new(e, variants, false)?;
    let loads = applied.input_loads(&mut block)?;
    let tau = applied.totals(Some(&own), &loads);
    applied.finish(block, &e.inputs(leaves, true, true), quote! { [#(#tau),*] })
}
