//! The closed form's `observe`: each force with its point's position and
//! velocity and its law's observed quantities, each frame's motion, each
//! body's centre of mass, and Q.

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use symbolica::atom::Symbol;

use crate::derive::algebra::{Vec3, vector};
use crate::emit::closed_form::applied::{AppliedForces, Body, Direction, bind_rotation, rotated};
use crate::emit::emitter::Emitter;
use crate::emit::law_functions::LawVariant;
use crate::emit::lower_instructions::{Collector, Operand};

pub(crate) fn observe(
    e: &Emitter<'_>,
    leaves: &HashMap<Symbol, TokenStream>,
    variants: &[LawVariant],
) -> Result<Body, String> {
    let (spec, sym) = (e.spec, e.sym);
    let mut block = Collector::default();
    let mut applied = AppliedForces::new(e, variants, true)?;
    let kin = applied.kin;
    let loads = applied.coordinate_loads(&mut block)?;
    let mut inits = Vec::new();
    for f in &spec.forces {
        let name = &f.name;
        let (fi, ri, vi) = (
            format_ident!("F_{name}"),
            format_ident!("r_{name}"),
            format_ident!("v_{name}"),
        );
        inits.push(quote! { #fi, #ri, #vi, });
        for o in &spec.force_laws[f.laws[0]].observed {
            let id = format_ident!("{o}_{name}");
            inits.push(quote! { #id, });
        }
    }
    for (fk, fr) in kin.frames.iter().zip(&spec.frames) {
        let vid = format_ident!("velocity_{}", fr.name);
        let wid = format_ident!("omega_{}", fr.name);
        let rot_id = format_ident!("rotation_{}", fr.name);
        let v: Vec3 = std::array::from_fn(|i| sym.time_derivative(&fk.origin[i]));
        let rv = block.emit_vec(&v)?;
        let rw = block.emit_vec(&fk.omega)?;
        let rr = block.emit_mat(&fk.rotation)?;
        let mut named = false;
        let local = rotated(
            &rr,
            &rot_id,
            &rv,
            None,
            Direction::Back,
            &mut applied.ops,
            &mut named,
        );
        if named {
            applied.statements.push(bind_rotation(&rot_id, &rr));
        }
        let rw = rw.iter().map(Operand::tokens);
        applied
            .statements
            .push(quote! { let #vid = #local; let #wid = [#(#rw),*]; });
        inits.push(quote! { #vid, #wid, });
    }
    for b in &spec.bodies {
        let id = format_ident!("cm_{}", b.name);
        let c = kin.point(sym, b.frame, &vector(&b.center_of_mass)).position;
        let rc = block.emit_vec(&c)?;
        let rc = rc.iter().map(Operand::tokens);
        applied.statements.push(quote! { let #id = [#(#rc),*]; });
        inits.push(quote! { #id, });
    }
    let q = applied.totals(None, &loads);
    applied.finish(
        block,
        &e.inputs(leaves, false, false),
        quote! {
            let Q = [#(#q),*];
            Observed { Q, #(#inits)* }
        },
    )
}
