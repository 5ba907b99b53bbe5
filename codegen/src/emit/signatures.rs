//! The interface's functions as both routes write them: one signature and
//! argument doc per function, around each route's notes and body.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::emit::emitter::{Emitter, Unpacks};
use crate::emit::generic::Splats;

/// A function's notes (its first doc lines) and its body.
pub(crate) struct Function {
    pub notes: TokenStream,
    pub body: TokenStream,
}

/// `equations_of_motion`: one pass, or one pass per water state.
pub(crate) enum EquationsOfMotion {
    One(Function),
    /// The entry point picks `dry` while `scale` (the water's scale) is 0.
    ByScale {
        scale: TokenStream,
        notes: TokenStream,
        dry: Function,
        wet: Function,
    },
}

/// Every function of one route, in the order they are written.
pub(crate) struct RouteFunctions {
    pub lagrangian: Function,
    pub momenta: Function,
    pub mass_matrix: Function,
    pub forcing: Function,
    pub generalized_forces: Function,
    pub equations_of_motion: EquationsOfMotion,
    pub joint_torques: Function,
    /// `observe`'s body (its notes are the same for both routes).
    pub observe: TokenStream,
}

/// The route's functions with the interface's names and arguments.
/// `equations_of_motion` (and its dry and wet passes) is generic over the
/// number `S` (see `emit/generic.rs`); the others are `f64`.
pub(crate) fn write(e: &Emitter<'_>, f: RouteFunctions) -> Result<TokenStream, String> {
    let nl = Literal::usize_unsuffixed(e.n());
    let ml = Literal::usize_unsuffixed(e.m());
    let order = e.order_doc();
    let scalar_doc = e.scalar_doc();
    let qdd_doc = e.qdd_doc();
    let Unpacks {
        state,
        positions,
        with_udd,
        with_qdd,
    } = e.unpacks();
    let parameters = e.parameter_names();
    // One pass's body over S: the splats it reads, then the state unpacked.
    let generic_body =
        |body: &TokenStream| Splats::new(&parameters).block(quote! { #with_udd #body });
    let eom = |name: Ident, notes: &TokenStream, attributes: TokenStream, body: TokenStream| {
        quote! {
            #notes
            #order
            /// - `laws`: the force law chosen for each selector
            #scalar_doc
            #attributes
            pub fn #name<S: boxfish_model::Scalar>(q: &[S; #nl], qd: &[S; #nl], u: &[S; #ml], ud: &[S; #ml], udd: &[S; #ml], p: &Parameters, laws: &Laws) -> ([[S; #nl]; #nl], [S; #nl]) {
                #body
            }
        }
    };
    let eom = match f.equations_of_motion {
        EquationsOfMotion::One(Function { notes, body }) => eom(
            format_ident!("equations_of_motion"),
            &notes,
            TokenStream::new(),
            generic_body(&body)?,
        ),
        EquationsOfMotion::ByScale {
            scale,
            notes,
            dry,
            wet,
        } => {
            // Each pass stays a function of its own, as it was before it was
            // generic: a generic function's one caller inlines it, and the
            // two passes inlined into the entry point made one function in
            // which the f64 dry pass ran 8% more instructions (callgrind).
            let own = quote! { #[inline(never)] };
            let mut out = eom(
                format_ident!("equations_of_motion"),
                &notes,
                TokenStream::new(),
                quote! {
                    if #scale == 0.0 {
                        equations_of_motion_dry(q, qd, u, ud, udd, p, laws)
                    } else {
                        equations_of_motion_wet(q, qd, u, ud, udd, p, laws)
                    }
                },
            );
            out.extend(eom(
                format_ident!("equations_of_motion_dry"),
                &dry.notes,
                own.clone(),
                generic_body(&dry.body)?,
            ));
            out.extend(eom(
                format_ident!("equations_of_motion_wet"),
                &wet.notes,
                own,
                generic_body(&wet.body)?,
            ));
            out
        }
    };
    let RouteFunctions {
        lagrangian: Function {
            notes: lag_notes,
            body: lag,
        },
        momenta: Function {
            notes: mom_notes,
            body: mom,
        },
        mass_matrix: Function {
            notes: mass_notes,
            body: mass,
        },
        forcing: Function {
            notes: forcing_notes,
            body: forcing,
        },
        generalized_forces: Function {
            notes: gf_notes,
            body: gf,
        },
        joint_torques: Function {
            notes: tau_notes,
            body: tau,
        },
        observe: obs,
        ..
    } = f;
    Ok(quote! {
        #lag_notes
        #order
        pub fn lagrangian(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters) -> f64 {
            #state
            #lag
        }

        #mom_notes
        #order
        pub fn momenta(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters) -> [f64; #nl] {
            #state
            #mom
        }

        #mass_notes
        #order
        pub fn mass_matrix(q: &[f64; #nl], u: &[f64; #ml], p: &Parameters) -> [[f64; #nl]; #nl] {
            #positions
            #mass
        }

        #forcing_notes
        #order
        pub fn forcing(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters) -> [f64; #nl] {
            #with_udd
            #forcing
        }

        #gf_notes
        #order
        /// - `laws`: the force law chosen for each selector
        pub fn generalized_forces(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters, laws: &Laws) -> [f64; #nl] {
            #state
            #gf
        }

        #eom

        #tau_notes
        #order
        #qdd_doc
        /// - `laws`: the force law chosen for each selector
        pub fn joint_torques(q: &[f64; #nl], qd: &[f64; #nl], qdd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], udd: &[f64; #ml], p: &Parameters, laws: &Laws) -> [f64; #ml] {
            #with_qdd
            #tau
        }

        /// Everything a user may plot besides the state: each applied force, its
        /// point's position and velocity, each law's observed quantities, each
        /// frame's origin velocity and angular velocity, and Q.
        #order
        /// - `laws`: the force law chosen for each selector
        pub fn observe(q: &[f64; #nl], qd: &[f64; #nl], u: &[f64; #ml], ud: &[f64; #ml], p: &Parameters, laws: &Laws) -> Observed {
            #state
            #obs
        }
    })
}
