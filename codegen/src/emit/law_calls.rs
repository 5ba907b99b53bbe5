//! A force's law call as both routes write it: the function each option of
//! its selector calls, what each call passes, and the `match` over the
//! options. The routes differ only in how they pass the kinematics.

use boxfish_model_spec::Force;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derive::laws::ParsedLaw;
use crate::emit::emitter::Emitter;
use crate::emit::law_functions::{JOINT_BUILTINS, LawVariant, VECTOR_BUILTINS, variant_key};
use crate::emit::names::camel;
use crate::emit::stats::OpCount;

/// What a law's call passes before the parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Builtin {
    /// A built-in vector (`v`, `vj`, `vp`) in the frame's axes.
    Vector(&'static str),
    /// The joint's angle or rate.
    Joint(&'static str),
}

/// One option of the force's law.
struct Arm {
    option: String,
    function: Ident,
    builtins: Vec<Builtin>,
    /// The parameters the spec passes to the law's non-numeric arguments.
    parameters: Vec<Ident>,
}

/// The call of one force's law (or the match over its selector's options),
/// bound to `f_local_NAME`.
pub(crate) struct LawCall {
    arms: Vec<Arm>,
    /// The selector's type and its field in `Laws`.
    selector: Option<(Ident, Ident)>,
    /// The observed quantities' array and the names it is unpacked into,
    /// when the caller asked for them.
    observed: Option<(Ident, Vec<Ident>)>,
    local: Ident,
    /// Law operations per call: the costliest option, and the default.
    pub worst: OpCount,
    pub default: OpCount,
}

impl LawCall {
    /// Force `f`'s call; `observed` names its law's observed quantities
    /// where the caller wants them (empty: not asked for).
    pub(crate) fn new(
        e: &Emitter<'_>,
        f: &Force,
        variants: &[LawVariant],
        observed: Vec<Ident>,
    ) -> Result<LawCall, String> {
        let spec = e.spec;
        let name = &f.name;
        let frame = &spec.frames[f.frame];
        let laws: Vec<&ParsedLaw> = f.laws.iter().map(|&li| &e.laws[li]).collect();
        for law in &laws {
            if law.uses_joint && frame.joint().is_none() {
                return Err(format!(
                    "force `{name}`: law `{}` reads joint_angle/joint_rate, but frame `{}` has {} moving rotations (exactly 1 needed)",
                    law.name,
                    frame.name,
                    frame.moving_rotations().count()
                ));
            }
        }
        let selector = f.selector.as_ref().map(|sel| {
            spec.selectors
                .iter()
                .find(|s| &s.name == sel)
                .expect("validated")
        });
        let options: Vec<String> = match selector {
            Some(s) => s.options.clone(),
            None => laws.iter().map(|l| l.name.clone()).collect(),
        };
        let with_observed = !observed.is_empty();
        let (mut worst, mut first) = (OpCount::default(), None);
        let mut arms = Vec::new();
        for ((&li, law), option) in f.laws.iter().zip(&laws).zip(options) {
            let key = variant_key(law, f);
            let variant = variants
                .iter()
                .find(|v| v.law == li && v.key == key)
                .expect("every force's variant was collected");
            let ops = if with_observed {
                variant.ops.observed
            } else {
                variant.ops.force
            };
            if ops.total() > worst.total() {
                worst = ops;
            }
            first.get_or_insert(ops);
            let mut builtins: Vec<Builtin> = VECTOR_BUILTINS
                .into_iter()
                .filter(|prefix| law.uses_vector(prefix))
                .map(Builtin::Vector)
                .collect();
            builtins.extend(
                JOINT_BUILTINS
                    .into_iter()
                    .filter(|j| law.builtins.iter().any(|b| b == j))
                    .map(Builtin::Joint),
            );
            let parameters = law
                .arguments
                .iter()
                .zip(&variant.key)
                .filter(|(_, k)| k.is_none())
                .map(|(a, _)| format_ident!("{}", f.arguments[a]))
                .collect();
            arms.push(Arm {
                option,
                function: variant.name.clone(),
                builtins,
                parameters,
            });
        }
        Ok(LawCall {
            arms,
            selector: selector.map(|s| {
                (
                    format_ident!("{}", camel(&s.name)),
                    format_ident!("{}", s.name),
                )
            }),
            observed: with_observed.then(|| (format_ident!("observed_{name}"), observed)),
            local: format_ident!("f_local_{name}"),
            worst,
            default: first.unwrap_or_default(),
        })
    }

    /// The name the call's value (the force in the frame's axes) is bound to.
    pub(crate) fn local(&self) -> &Ident {
        &self.local
    }

    /// The statements of the call: `let f_local_NAME = ...;`, then `then`,
    /// then the observed quantities unpacked. `pass` writes what a built-in
    /// passes; `prelude` what an option binds before its call, if anything.
    pub(crate) fn statements(
        &self,
        pass: impl Fn(Builtin) -> TokenStream,
        prelude: impl Fn(Builtin) -> Option<TokenStream>,
        then: TokenStream,
    ) -> TokenStream {
        let observed = match &self.observed {
            Some((id, _)) => quote! { Some(&mut #id) },
            None => quote! { None },
        };
        let calls: Vec<(&str, TokenStream)> = self
            .arms
            .iter()
            .map(|arm| {
                let args = arm.builtins.iter().map(|b| pass(*b));
                let params = &arm.parameters;
                let function = &arm.function;
                let call = quote! { #function(#(#args,)* #(p.#params,)* p, #observed) };
                let before: Vec<TokenStream> =
                    arm.builtins.iter().filter_map(|b| prelude(*b)).collect();
                let body = if before.is_empty() {
                    call
                } else {
                    quote! { { #(#before)* #call } }
                };
                (arm.option.as_str(), body)
            })
            .collect();
        let value = match &self.selector {
            None => calls[0].1.clone(),
            Some((ty, field)) => {
                let arms = calls.iter().map(|(option, body)| {
                    let variant = format_ident!("{}", camel(option));
                    quote! { #ty::#variant => #body }
                });
                quote! { match laws.#field { #(#arms),* } }
            }
        };
        let local = &self.local;
        match &self.observed {
            None => quote! {
                let #local = #value;
                #then
            },
            Some((id, names)) => {
                let k = Literal::usize_unsuffixed(names.len());
                quote! {
                    let mut #id = [0.0; #k];
                    let #local = #value;
                    #then
                    let [#(#names),*] = #id;
                }
            }
        }
    }
}
