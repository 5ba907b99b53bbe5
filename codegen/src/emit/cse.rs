//! Common-subexpression elimination and the translation of Symbolica
//! expressions into Rust expression tokens.
//!
//! Every compound subexpression that occurs twice or more in a block becomes
//! a `let tN = ...;`, emitted before its first use. Operator precedence is
//! tracked so the emitted code has only the parentheses it needs.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomCore, AtomView, Symbol};
use symbolica::coefficient::CoefficientView;

use crate::emit::stats::OpCount;

/// How tightly an emitted expression binds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Unary,
    Primary,
}

/// How a function of the spec's expressions is written in Rust.
#[derive(Debug, Clone, Copy)]
enum Func {
    Method(&'static str),
    Atan2,
    Call(&'static str),
}

fn function_of(name: &str) -> Option<(Func, usize)> {
    Some(match name {
        "sin" => (Func::Method("sin"), 1),
        "cos" => (Func::Method("cos"), 1),
        "sqrt" => (Func::Method("sqrt"), 1),
        "abs" => (Func::Method("abs"), 1),
        "exp" => (Func::Method("exp"), 1),
        "log" => (Func::Method("ln"), 1),
        "atan2" => (Func::Atan2, 2),
        "sign" => (Func::Call("sgn"), 1),
        "atan_folded" => (Func::Call("atan_folded"), 2),
        _ => return None,
    })
}

/// A block of `let` statements being built, with its CSE state.
pub struct Block<'a> {
    leaves: &'a HashMap<Symbol, TokenStream>,
    counts: HashMap<Atom, usize>,
    cache: HashMap<Atom, TokenStream>,
    pub statements: Vec<TokenStream>,
    next_temp: &'a mut usize,
    pub ops: OpCount,
    /// Names bound to `atan2(y, x)`, with `(y, x)`: the sine and cosine of
    /// twice such an angle are written without the angle (see [`Block::with_angles`]).
    angles: HashMap<Symbol, (Atom, Atom)>,
}

impl<'a> Block<'a> {
    /// Emit `sin(2 a)` and `cos(2 a)` of each name `a` bound to
    /// `atan2(y, x)` as `sin_2atan2(y, x)` and `cos_2atan2(y, x)`, which are
    /// `2 x y / (x^2 + y^2)` and `(x^2 - y^2) / (x^2 + y^2)`: the same
    /// numbers to rounding, without the arctangent, sine and cosine (the
    /// angle itself is then only computed where it is read).
    pub fn with_angles(mut self, angles: HashMap<Symbol, (Atom, Atom)>) -> Self {
        self.angles = angles;
        self
    }

    /// `leaves` maps every symbol that may appear to its Rust tokens.
    pub fn new(leaves: &'a HashMap<Symbol, TokenStream>, next_temp: &'a mut usize) -> Self {
        Block {
            leaves,
            counts: HashMap::new(),
            cache: HashMap::new(),
            statements: Vec::new(),
            next_temp,
            ops: OpCount::default(),
            angles: HashMap::new(),
        }
    }

    /// A nested block (a `match` arm): it may reuse this block's temporaries,
    /// and its own die with it.
    pub fn child<'b>(&'b mut self) -> Block<'b> {
        Block {
            leaves: self.leaves,
            counts: HashMap::new(),
            cache: self.cache.clone(),
            statements: Vec::new(),
            next_temp: self.next_temp,
            ops: OpCount::default(),
            angles: self.angles.clone(),
        }
    }

    /// Count the occurrences of `expr`'s subexpressions. Call this for
    /// every expression of the block before emitting any of them.
    pub fn count(&mut self, expr: &Atom) {
        self.count_view(expr.as_view());
    }

    fn count_view(&mut self, view: AtomView<'_>) {
        if matches!(view, AtomView::Num(_) | AtomView::Var(_)) {
            return;
        }
        let c = self.counts.entry(view.to_owned()).or_insert(0);
        *c += 1;
        if *c > 1 {
            return;
        }
        match view {
            AtomView::Add(a) => a.iter().for_each(|v| self.count_view(v)),
            AtomView::Mul(m) => m.iter().for_each(|v| self.count_view(v)),
            AtomView::Fun(f) => f.iter().for_each(|v| self.count_view(v)),
            AtomView::Pow(p) => {
                let (b, _) = p.get_base_exp();
                self.count_view(b);
            }
            _ => {}
        }
    }

    /// Rust tokens computing `expr`, emitting shared parts as temporaries.
    pub fn emit(&mut self, expr: &Atom) -> Result<TokenStream, String> {
        let (tokens, _) = self.emit_view(expr.as_view())?;
        Ok(tokens)
    }

    /// Tokens for `expr` used as a factor of a product (parenthesized if needed).
    pub fn emit_factor(&mut self, expr: &Atom) -> Result<TokenStream, String> {
        self.operand(expr.as_view(), Prec::Unary)
    }

    /// Bind `expr` to a named local.
    pub fn bind(&mut self, name: &proc_macro2::Ident, expr: &Atom) -> Result<(), String> {
        let value = self.emit(expr)?;
        self.statements.push(quote! { let #name = #value; });
        Ok(())
    }

    fn emit_view(&mut self, view: AtomView<'_>) -> Result<(TokenStream, Prec), String> {
        match view {
            AtomView::Num(n) => number(n.get_coeff_view(), &view),
            AtomView::Var(v) => {
                let s = v.get_symbol();
                let t = self
                    .leaves
                    .get(&s)
                    .ok_or_else(|| format!("unknown symbol `{}`", s.get_stripped_name()))?;
                Ok((t.clone(), Prec::Primary))
            }
            _ => {
                let key = view.to_owned();
                if let Some(t) = self.cache.get(&key) {
                    return Ok((t.clone(), Prec::Primary));
                }
                let (tokens, prec) = self.compound(view)?;
                if self.counts.get(&key).copied().unwrap_or(0) >= 2 {
                    let ident = format_ident!("t{}", *self.next_temp);
                    *self.next_temp += 1;
                    self.statements.push(quote! { let #ident = #tokens; });
                    let t = quote! { #ident };
                    self.cache.insert(key, t.clone());
                    Ok((t, Prec::Primary))
                } else {
                    Ok((tokens, prec))
                }
            }
        }
    }

    fn operand(&mut self, view: AtomView<'_>, at_least: Prec) -> Result<TokenStream, String> {
        let (t, p) = self.emit_view(view)?;
        Ok(if p < at_least {
            quote! { (#t) }
        } else {
            t
        })
    }

    fn compound(&mut self, view: AtomView<'_>) -> Result<(TokenStream, Prec), String> {
        match view {
            AtomView::Add(a) => {
                let mut out = TokenStream::new();
                let mut first = true;
                for term in a.iter() {
                    let (negative, magnitude) = split_sign(term);
                    let t = match &magnitude {
                        Some(m) => self.operand(m.as_view(), Prec::Product)?,
                        None => self.operand(term, Prec::Product)?,
                    };
                    if first {
                        out = if negative {
                            quote! { -#t }
                        } else {
                            t
                        };
                        first = false;
                    } else {
                        self.ops.additions += 1;
                        out = if negative {
                            quote! { #out - #t }
                        } else {
                            quote! { #out + #t }
                        };
                    }
                }
                Ok((out, Prec::Sum))
            }
            AtomView::Mul(_) => {
                let (negative, magnitude) = split_sign(view);
                if let Some(m) = magnitude {
                    let t = self.operand(m.as_view(), Prec::Unary)?;
                    return Ok((quote! { -#t }, Prec::Unary));
                }
                debug_assert!(!negative);
                let AtomView::Mul(m) = view else {
                    unreachable!()
                };
                let mut numerator: Vec<TokenStream> = Vec::new();
                let mut denominator: Vec<TokenStream> = Vec::new();
                for f in m.iter() {
                    match reciprocal(f) {
                        Some(d) => denominator.push(self.operand(d.as_view(), Prec::Primary)?),
                        None => numerator.push(self.operand(f, Prec::Unary)?),
                    }
                }
                let mut out = match numerator.split_first() {
                    Some((first, rest)) => {
                        let mut out = first.clone();
                        for t in rest {
                            self.ops.multiplications += 1;
                            out = quote! { #out * #t };
                        }
                        out
                    }
                    None => quote! { 1.0 },
                };
                for d in denominator {
                    self.ops.divisions += 1;
                    out = quote! { #out / #d };
                }
                Ok((out, Prec::Product))
            }
            AtomView::Pow(p) => {
                let (base, exp) = p.get_base_exp();
                let b = self.operand(base, Prec::Primary)?;
                let AtomView::Num(e) = exp else {
                    return Err(format!("non-numeric exponent in `{}`", view.to_owned()));
                };
                match e.get_coeff_view() {
                    CoefficientView::Natural(n, 1, 0, _) if n >= 2 => {
                        self.ops.multiplications += powi_multiplications(n as u64);
                        if n == 2 {
                            Ok((quote! { #b * #b }, Prec::Product))
                        } else {
                            let n = Literal::i32_unsuffixed(n as i32);
                            Ok((quote! { #b.powi(#n) }, Prec::Primary))
                        }
                    }
                    CoefficientView::Natural(n, 1, 0, _) if n <= -1 => {
                        self.ops.divisions += 1;
                        if n == -1 {
                            Ok((quote! { 1.0 / #b }, Prec::Product))
                        } else {
                            self.ops.multiplications += powi_multiplications((-n) as u64);
                            let n = Literal::i32_unsuffixed((-n) as i32);
                            Ok((quote! { 1.0 / #b.powi(#n) }, Prec::Product))
                        }
                    }
                    CoefficientView::Natural(1, 2, 0, _) => {
                        self.ops.functions += 1;
                        Ok((quote! { #b.sqrt() }, Prec::Primary))
                    }
                    CoefficientView::Natural(-1, 2, 0, _) => {
                        self.ops.functions += 1;
                        self.ops.divisions += 1;
                        Ok((quote! { 1.0 / #b.sqrt() }, Prec::Product))
                    }
                    _ => {
                        let (e, _) = number(e.get_coeff_view(), &exp)?;
                        self.ops.functions += 1;
                        Ok((quote! { #b.powf(#e) }, Prec::Primary))
                    }
                }
            }
            AtomView::Fun(f) => {
                let name = f.get_symbol().get_stripped_name().to_string();
                let (func, arity) =
                    function_of(&name).ok_or_else(|| format!("unknown function `{name}`"))?;
                if f.get_nargs() != arity {
                    return Err(format!(
                        "function `{name}` takes {arity} argument(s), found {}",
                        f.get_nargs()
                    ));
                }
                self.ops.functions += 1;
                let args: Vec<AtomView<'_>> = f.iter().collect();
                if let Func::Method(m @ ("sin" | "cos")) = func
                    && let Some((y, x)) = double_angle(&args, &self.angles)
                {
                    // Counted as the helper's arithmetic, not as a call:
                    // x^2 + y^2, then 2 x y or x^2 - y^2, and the division.
                    self.ops.functions -= 1;
                    self.ops.divisions += 1;
                    if m == "sin" {
                        self.ops.multiplications += 4;
                        self.ops.additions += 1;
                    } else {
                        self.ops.multiplications += 2;
                        self.ops.additions += 2;
                    }
                    let helper = format_ident!("{m}_2atan2");
                    let (y, _) = self.emit_view(y.as_view())?;
                    let (x, _) = self.emit_view(x.as_view())?;
                    return Ok((quote! { #helper(#y, #x) }, Prec::Primary));
                }
                match func {
                    Func::Method(m) => {
                        let m = format_ident!("{m}");
                        let x = self.operand(args[0], Prec::Primary)?;
                        Ok((quote! { #x.#m() }, Prec::Primary))
                    }
                    Func::Atan2 => {
                        let y = self.operand(args[0], Prec::Primary)?;
                        let (x, _) = self.emit_view(args[1])?;
                        Ok((quote! { #y.atan2(#x) }, Prec::Primary))
                    }
                    Func::Call(c) => {
                        let c = format_ident!("{c}");
                        let mut ts = Vec::new();
                        for a in args {
                            ts.push(self.emit_view(a)?.0);
                        }
                        Ok((quote! { #c(#(#ts),*) }, Prec::Primary))
                    }
                }
            }
            _ => unreachable!("leaves are handled by emit_view"),
        }
    }
}

/// The symbols `expr` reads as the emitted code computes it: a sine or
/// cosine of twice an angle in `angles` reads that angle's `(y, x)` instead
/// of the angle (see [`Block::with_angles`]).
pub fn reads(expr: &Atom, angles: &HashMap<Symbol, (Atom, Atom)>) -> HashSet<Symbol> {
    let mut out = HashSet::new();
    collect_reads(expr.as_view(), angles, &mut out);
    out
}

fn collect_reads(
    view: AtomView<'_>,
    angles: &HashMap<Symbol, (Atom, Atom)>,
    out: &mut HashSet<Symbol>,
) {
    match view {
        AtomView::Var(v) => {
            out.insert(v.get_symbol());
        }
        AtomView::Num(_) => {}
        AtomView::Fun(f) => {
            let symbol = f.get_symbol();
            let name = symbol.get_stripped_name();
            let args: Vec<AtomView<'_>> = f.iter().collect();
            match double_angle(&args, angles) {
                Some((y, x)) if name == "sin" || name == "cos" => {
                    collect_reads(y.as_view(), angles, out);
                    collect_reads(x.as_view(), angles, out);
                }
                _ => args.into_iter().for_each(|a| collect_reads(a, angles, out)),
            }
        }
        AtomView::Add(a) => a.iter().for_each(|t| collect_reads(t, angles, out)),
        AtomView::Mul(m) => m.iter().for_each(|t| collect_reads(t, angles, out)),
        AtomView::Pow(p) => {
            let (b, e) = p.get_base_exp();
            collect_reads(b, angles, out);
            collect_reads(e, angles, out);
        }
    }
}

/// `(y, x)` when the single argument `args` is `2 a` for a name `a` bound
/// to `atan2(y, x)` in `angles`.
fn double_angle(
    args: &[AtomView<'_>],
    angles: &HashMap<Symbol, (Atom, Atom)>,
) -> Option<(Atom, Atom)> {
    let [AtomView::Mul(m)] = args else {
        return None;
    };
    let factors: Vec<AtomView<'_>> = m.iter().collect();
    let [a, b] = factors.as_slice() else {
        return None;
    };
    let (num, var) = match (a, b) {
        (AtomView::Num(n), AtomView::Var(v)) | (AtomView::Var(v), AtomView::Num(n)) => (n, v),
        _ => return None,
    };
    if !matches!(num.get_coeff_view(), CoefficientView::Natural(2, 1, 0, _)) {
        return None;
    }
    angles.get(&var.get_symbol()).cloned()
}

/// Multiplications `powi(n)` costs by repeated squaring.
fn powi_multiplications(n: u64) -> usize {
    (63 - n.leading_zeros() as usize) + n.count_ones() as usize - 1
}

/// A product with a negative numeric factor, as (true, the product negated).
fn split_sign(view: AtomView<'_>) -> (bool, Option<Atom>) {
    if let AtomView::Mul(m) = view
        && let Some(AtomView::Num(n)) = m.iter().find(|f| matches!(f, AtomView::Num(_)))
        && is_negative(n.get_coeff_view())
    {
        return (true, Some(-view.to_owned()));
    }
    (false, None)
}

fn is_negative(c: CoefficientView<'_>) -> bool {
    match c {
        CoefficientView::Natural(n, _, 0, _) => n < 0,
        _ => false,
    }
}

/// `x^-n` as `Some(x^n)`.
fn reciprocal(view: AtomView<'_>) -> Option<Atom> {
    if let AtomView::Pow(p) = view {
        let (base, exp) = p.get_base_exp();
        if let AtomView::Num(e) = exp
            && let CoefficientView::Natural(n, 1, 0, _) = e.get_coeff_view()
            && n < 0
        {
            return Some(if n == -1 {
                base.to_owned()
            } else {
                base.to_owned().pow(Atom::num(-n))
            });
        }
    }
    None
}

fn number(c: CoefficientView<'_>, view: &AtomView<'_>) -> Result<(TokenStream, Prec), String> {
    let value = number_value(c, view)?;
    let lit = Literal::f64_unsuffixed(value.abs());
    if value < 0.0 {
        Ok((quote! { -#lit }, Prec::Unary))
    } else {
        Ok((quote! { #lit }, Prec::Primary))
    }
}

fn number_value(c: CoefficientView<'_>, view: &AtomView<'_>) -> Result<f64, String> {
    let value = match c {
        CoefficientView::Natural(n, d, 0, _) => n as f64 / d as f64,
        CoefficientView::Large(..) => {
            // A rational of large integers, `n/d`: each part rounded to f64,
            // then divided (within about 1.5 units in the last place).
            let text = view.to_owned().to_string();
            let part = |t: &str| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("cannot write the number `{text}` as f64"))
            };
            match text.split_once('/') {
                Some((n, d)) => part(n)? / part(d)?,
                None => part(&text)?,
            }
        }
        CoefficientView::Float(..) => {
            let text = view.to_owned().to_string();
            let text = text.split('`').next().unwrap_or("");
            text.parse::<f64>()
                .map_err(|_| format!("cannot write the number `{text}` as f64"))?
        }
        _ => return Err(format!("unsupported number `{}`", view.to_owned())),
    };
    if !value.is_finite() {
        return Err(format!("the number `{}` is not finite", view.to_owned()));
    }
    Ok(value)
}

/// The value of `expr` when it is a number (`None` for anything else).
pub fn numeric_value(expr: &Atom) -> Result<Option<f64>, String> {
    let view = expr.as_view();
    match view {
        AtomView::Num(n) => number_value(n.get_coeff_view(), &view).map(Some),
        _ => Ok(None),
    }
}
