//! A function body written over `f64` made generic over the number
//! `S: boxfish_model::Scalar` (one run, or `Lanes`: one run a lane).
//!
//! The body's arithmetic stays as it was emitted, token for token; only its
//! leaves change type. The parameters (`f64` fields of `p`, the same in
//! every lane) read as `p.NAME` become `p_NAME`, bound once at the top as
//! `let p_NAME = S::splat(p.NAME);`, and each number becomes `S::splat(..)`:
//! inline where it occurs once, else bound once as `k_DIGITS` (`k_0_5` is
//! 0.5). For `S = f64` every splat is the number itself, so the generic
//! function is the `f64` one bit for bit; for `Lanes` every operation is the
//! `f64` operation in each lane.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Group, Ident, Literal, Spacing, TokenStream, TokenTree};
use quote::{format_ident, quote};

/// The splats bound so far in a generic function: a nested block (a law's
/// observed quantities) reuses its enclosing block's and binds its own.
#[derive(Debug, Clone)]
pub(crate) struct Splats<'a> {
    /// The spec's parameters, in declaration order.
    parameters: &'a [String],
    /// Names already bound in an enclosing block.
    bound: HashSet<String>,
}

/// What one block reads: its parameters and numbers, and every identifier.
#[derive(Default)]
struct Reads {
    parameters: HashSet<String>,
    /// Each number's text, in order of first occurrence, and its count.
    numbers: Vec<String>,
    counts: HashMap<String, usize>,
    idents: HashSet<String>,
}

impl<'a> Splats<'a> {
    pub(crate) fn new(parameters: &'a [String]) -> Self {
        Splats {
            parameters,
            bound: HashSet::new(),
        }
    }

    /// `body` over `S`: the `let` statements of the splats it needs that no
    /// enclosing block bound (they are now bound), then the body with its
    /// leaves replaced.
    pub(crate) fn block(&mut self, body: TokenStream) -> Result<TokenStream, String> {
        let mut reads = Reads::default();
        self.scan(body.clone(), &mut reads);
        let mut bindings = Vec::new();
        for name in self.parameters {
            if !reads.parameters.contains(name) {
                continue;
            }
            let id = parameter_ident(name);
            if self.bind(&id, &reads)? {
                let field = format_ident!("{name}");
                bindings.push(quote! { let #id = S::splat(p.#field); });
            }
        }
        let mut named: HashSet<String> = HashSet::new();
        for text in &reads.numbers {
            let id = number_ident(text);
            let repeated = reads.counts[text] >= 2;
            if self.bound.contains(&id.to_string()) {
                named.insert(text.clone());
            } else if repeated {
                self.bind(&id, &reads)?;
                let lit = number_literal(text);
                bindings.push(quote! { let #id = S::splat(#lit); });
                named.insert(text.clone());
            }
        }
        let body = self.rewrite(body, &named);
        Ok(quote! { #(#bindings)* #body })
    }

    /// Record `id` as bound (false when an enclosing block bound it); an
    /// error when the body already has a name `id`.
    fn bind(&mut self, id: &Ident, reads: &Reads) -> Result<bool, String> {
        let name = id.to_string();
        if reads.idents.contains(&name) {
            return Err(format!(
                "the generic equations' name `{name}` is already a name of the spec"
            ));
        }
        Ok(self.bound.insert(name))
    }

    fn scan(&self, tokens: TokenStream, reads: &mut Reads) {
        let trees: Vec<TokenTree> = tokens.into_iter().collect();
        for (i, tree) in trees.iter().enumerate() {
            match tree {
                TokenTree::Group(g) => self.scan(g.stream(), reads),
                TokenTree::Ident(id) => {
                    reads.idents.insert(id.to_string());
                    if let Some(name) = self.parameter_at(&trees, i) {
                        reads.parameters.insert(name);
                    }
                }
                TokenTree::Literal(l) => {
                    if let Some(text) = number_text(l) {
                        let c = reads.counts.entry(text.clone()).or_insert(0);
                        if *c == 0 {
                            reads.numbers.push(text);
                        }
                        *c += 1;
                    }
                }
                TokenTree::Punct(_) => {}
            }
        }
    }

    /// The parameter's name when `trees[i..]` is `p . NAME`.
    fn parameter_at(&self, trees: &[TokenTree], i: usize) -> Option<String> {
        match (&trees[i], trees.get(i + 1), trees.get(i + 2)) {
            (TokenTree::Ident(p), Some(TokenTree::Punct(dot)), Some(TokenTree::Ident(field)))
                if p == "p"
                    && dot.as_char() == '.'
                    && dot.spacing() == Spacing::Alone
                    && self.parameters.iter().any(|n| field == n) =>
            {
                Some(field.to_string())
            }
            _ => None,
        }
    }

    fn rewrite(&self, tokens: TokenStream, named: &HashSet<String>) -> TokenStream {
        let trees: Vec<TokenTree> = tokens.into_iter().collect();
        let mut out = TokenStream::new();
        let mut i = 0;
        while i < trees.len() {
            if let Some(name) = self.parameter_at(&trees, i) {
                out.extend([TokenTree::Ident(parameter_ident(&name))]);
                i += 3;
                continue;
            }
            match &trees[i] {
                TokenTree::Group(g) => {
                    let mut ng = Group::new(g.delimiter(), self.rewrite(g.stream(), named));
                    ng.set_span(g.span());
                    out.extend([TokenTree::Group(ng)]);
                }
                TokenTree::Literal(l) if number_text(l).is_some() => {
                    let text = number_text(l).unwrap_or_default();
                    if named.contains(&text) {
                        out.extend([TokenTree::Ident(number_ident(&text))]);
                    } else {
                        let lit = number_literal(&text);
                        // A call binds as tightly as the number did.
                        out.extend(quote! { S::splat(#lit) });
                    }
                }
                other => out.extend([other.clone()]),
            }
            i += 1;
        }
        out
    }
}

/// `p_NAME`.
fn parameter_ident(name: &str) -> Ident {
    format_ident!("p_{name}")
}

/// `k_0_5` for 0.5, `k_1` for 1.0, `k_m2` for -2.0.
fn number_ident(text: &str) -> Ident {
    let t = text.strip_suffix(".0").unwrap_or(text);
    let t = t.replace('-', "m").replace('.', "_");
    format_ident!("k_{t}")
}

/// The text of a float literal (`0.5`, `-2.0`), `None` for any other
/// literal (an integer, a string).
fn number_text(l: &Literal) -> Option<String> {
    let text = l.to_string();
    let digits = text.strip_prefix('-').unwrap_or(&text);
    let is_float = digits.starts_with(|c: char| c.is_ascii_digit())
        && digits.contains('.')
        && digits.parse::<f64>().is_ok();
    is_float.then_some(text)
}

fn number_literal(text: &str) -> TokenStream {
    text.parse()
        .expect("a float literal's text is a float literal")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        ["rho", "S_L", "b"].map(String::from).to_vec()
    }

    #[test]
    fn parameters_splat_once_and_repeated_numbers_are_named() {
        let params = names();
        let mut splats = Splats::new(&params);
        let body = quote! {
            let k = 0.5 * speed * p.rho * area;
            let x = [0.0, -(p.b * 0.5), p.rho.sqrt()];
            let y = law(v, p.S_L, p, None).powi(3);
            let z = 1.0 / k;
        };
        let got = splats.block(body).unwrap().to_string();
        let want = quote! {
            let p_rho = S::splat(p.rho);
            let p_S_L = S::splat(p.S_L);
            let p_b = S::splat(p.b);
            let k_0_5 = S::splat(0.5);
            let k = k_0_5 * speed * p_rho * area;
            let x = [S::splat(0.0), -(p_b * k_0_5), p_rho.sqrt()];
            let y = law(v, p_S_L, p, None).powi(3);
            let z = S::splat(1.0) / k;
        }
        .to_string();
        assert_eq!(got, want);
    }

    #[test]
    fn a_nested_block_reuses_the_enclosing_splats() {
        let params = names();
        let mut splats = Splats::new(&params);
        splats.block(quote! { let a = p.rho * 2.0 * 2.0; }).unwrap();
        let got = splats
            .block(quote! { let c = p.rho * p.b * 2.0 * 3.0; })
            .unwrap()
            .to_string();
        let want = quote! {
            let p_b = S::splat(p.b);
            let c = p_rho * p_b * k_2 * S::splat(3.0);
        }
        .to_string();
        assert_eq!(got, want);
    }

    #[test]
    fn a_name_the_spec_already_has_is_refused() {
        let params = names();
        let mut splats = Splats::new(&params);
        let e = splats.block(quote! { let p_rho = p.rho; }).unwrap_err();
        assert!(e.contains("`p_rho`"), "{e}");
    }
}
