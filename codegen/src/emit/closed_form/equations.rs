//! The closed form's `generalized_forces` and its fused
//! `equations_of_motion`, each one optimizer pass with the forces' laws.

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::quote;
use symbolica::atom::{Atom, Symbol};

use crate::derive::algebra::upper_triangle;
use crate::derive::closed_form::Equations;
use crate::emit::closed_form::applied::{AppliedForces, Body};
use crate::emit::emitter::Emitter;
use crate::emit::law_functions::LawVariant;
use crate::emit::lower_instructions::Collector;

/// `generalized_forces`: Q alone.
pub(crate) fn generalized_forces(
    e: &Emitter<'_>,
    leaves: &HashMap<Symbol, TokenStream>,
    variants: &[LawVariant],
) -> Result<Body, String> {
    let mut block = Collector::default();
    let mut applied = AppliedForces::new(e, variants, false)?;
    let loads = applied.coordinate_loads(&mut block)?;
    let q = applied.totals(None, &loads);
    applied.finish(block, &e.inputs(leaves, false, false), quote! { [#(#q),*] })
}

/// `equations_of_motion`: M and `forcing + Q` in one pass, the bodies'
/// share alone when a parameter scales the water's (then the entry point
/// picks this one or [`equations_of_motion_with_water`] by the scale).
pub(crate) fn equations_of_motion(
    e: &Emitter<'_>,
    eqs: &Equations,
    leaves: &HashMap<Symbol, TokenStream>,
    variants: &[LawVariant],
) -> Result<Body, String> {
    match &eqs.split {
        Some(s) => fused(
            e,
            leaves,
            variants,
            &upper_triangle(&s.bodies_mass_matrix),
            &s.bodies_forcing,
        ),
        None => fused(
            e,
            leaves,
            variants,
            &upper_triangle(&eqs.mass_matrix),
            &eqs.forcing,
        ),
    }
}

/// `equations_of_motion_wet`: bodies and the scaled water together.
pub(crate) fn equations_of_motion_with_water(
    e: &Emitter<'_>,
    eqs: &Equations,
    leaves: &HashMap<Symbol, TokenStream>,
    variants: &[LawVariant],
) -> Result<Body, String> {
    fused(
        e,
        leaves,
        variants,
        &upper_triangle(&eqs.mass_matrix),
        &eqs.forcing,
    )
}

/// M's upper triangle `upper`, and `forcing + Q`, in one pass.
fn fused(
    e: &Emitter<'_>,
    leaves: &HashMap<Symbol, TokenStream>,
    variants: &[LawVariant],
    upper: &[Atom],
    forcing: &[Atom],
) -> Result<Body, String> {
    let mut block = Collector::default();
    let upper = upper
        .iter()
        .map(|a| block.emit(a))
        .collect::<Result<Vec<_>, _>>()?;
    let forcing = forcing
        .iter()
        .map(|a| block.emit(a))
        .collect::<Result<Vec<_>, _>>()?;
    let mut applied = AppliedForces::new(e, variants, false)?;
    let loads = applied.coordinate_loads(&mut block)?;
    let rhs = applied.totals(Some(&forcing), &loads);
    let mass = e.symmetric(&upper);
    applied.finish(
        block,
        &e.inputs(leaves, true, false),
        quote! {
            let mass = #mass;
            let rhs = [#(#rhs),*];
            (mass, rhs)
        },
    )
}
