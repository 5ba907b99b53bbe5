//! How the spec's names become Rust names and literals.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `fin-angle`, `fin_angle` -> `FinAngle`: a selector's type, an option's variant.
pub(crate) fn camel(name: &str) -> String {
    name.split(['-', '_'])
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// A string literal.
pub(crate) fn lit_str(s: &str) -> Literal {
    Literal::string(s)
}

/// A `#[doc]` line.
pub(crate) fn doc(s: &str) -> TokenStream {
    let s = format!(" {s}");
    quote! { #[doc = #s] }
}

/// The name of an input's torque: `theta_L -> tau_L` (the suffix after the
/// first `_`, as the rates keep it), `s -> tau_s`.
pub fn torque_name(input: &str) -> String {
    match input.split_once('_') {
        Some((_, tail)) => format!("tau_{tail}"),
        None => format!("tau_{input}"),
    }
}

/// `drag-law` -> `drag_law`: a law's function name.
pub(crate) fn snake(name: &str) -> String {
    name.replace('-', "_").to_lowercase()
}
