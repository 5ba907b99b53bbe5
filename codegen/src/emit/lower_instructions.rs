//! Symbolica's expression optimizer (Horner schemes and common-pair
//! elimination) applied to a list of outputs, and its exported instruction
//! stream translated into straight-line Rust.
//!
//! This is how the large Euler-Lagrange terms are emitted: the optimizer
//! finds far more sharing than plain subtree CSE does.
//!
//! The instruction stream reuses its slots as registers; the translation
//! renames every write (static single assignment), so each emitted
//! temporary is bound exactly once and an output is whatever temporary
//! holds it at the end. Numbers known to the generator never reach the
//! emitted code as variables: they are [`Operand::Num`] and fold away in
//! [`dot`] (no multiplications by 1, no products with 0).

use std::collections::{HashMap, HashSet};

use proc_macro2::{Ident, Literal, TokenStream, TokenTree};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::evaluate::{Instruction, Slot};

use crate::emit::cse::numeric_value;
use crate::emit::stats::OpCount;

/// A value read by the emitted code: a number the generator knows, or Rust
/// tokens (a temporary, a parameter field, an array element).
#[derive(Debug, Clone)]
pub enum Operand {
    Num(f64),
    /// Tokens; `sum` when they are a sum or difference that needs
    /// parentheses as a factor.
    Code {
        tokens: TokenStream,
        sum: bool,
    },
}

impl Operand {
    /// Tokens that bind as tightly as a primary expression (a name).
    pub fn code(tokens: TokenStream) -> Operand {
        Operand::Code { tokens, sum: false }
    }

    pub fn zero() -> Operand {
        Operand::Num(0.0)
    }

    pub fn is_zero(&self) -> bool {
        matches!(self, Operand::Num(v) if *v == 0.0)
    }

    /// Whether this is a value only known at run time.
    pub fn is_code(&self) -> bool {
        matches!(self, Operand::Code { .. })
    }

    /// The value as a standalone Rust expression.
    pub fn tokens(&self) -> TokenStream {
        match self {
            Operand::Num(v) => literal(*v),
            Operand::Code { tokens, .. } => tokens.clone(),
        }
    }

    /// The value as an operand of a product.
    fn factor(&self) -> TokenStream {
        match self {
            Operand::Num(v) if *v < 0.0 => {
                let l = literal(*v);
                quote! { (#l) }
            }
            Operand::Code { tokens, sum: true } => quote! { (#tokens) },
            other => other.tokens(),
        }
    }
}

/// An f64 literal (with its sign).
pub fn literal(v: f64) -> TokenStream {
    let l = Literal::f64_unsuffixed(v.abs());
    if v < 0.0 {
        quote! { -#l }
    } else {
        quote! { #l }
    }
}

/// `sum_i a_i * b_i` with known numbers folded: products with 0 vanish, a
/// factor 1 is dropped, a factor -1 is a subtraction. Counts what it emits.
pub fn dot(pairs: &[(Operand, Operand)], ops: &mut OpCount) -> Operand {
    let mut constant = 0.0;
    // (negative, tokens of a product)
    let mut parts: Vec<(bool, TokenStream)> = Vec::new();
    for (a, b) in pairs {
        match (a, b) {
            (Operand::Num(x), Operand::Num(y)) => constant += x * y,
            (Operand::Num(c), t) | (t, Operand::Num(c)) => {
                if *c == 0.0 {
                    continue;
                }
                let negative = *c < 0.0;
                if c.abs() == 1.0 {
                    // Only a sum needs parentheses after a minus sign.
                    parts.push((negative, if negative { t.factor() } else { t.tokens() }));
                } else {
                    ops.multiplications += 1;
                    let l = literal(c.abs());
                    let f = t.factor();
                    parts.push((negative, quote! { #l * #f }));
                }
            }
            (a, b) => {
                ops.multiplications += 1;
                let (fa, fb) = (a.factor(), b.factor());
                parts.push((false, quote! { #fa * #fb }));
            }
        }
    }
    if parts.is_empty() {
        return Operand::Num(constant);
    }
    let single_positive = parts.len() == 1 && !parts[0].0;
    ops.additions += parts.len() - 1 + usize::from(constant != 0.0);
    let mut out = TokenStream::new();
    for (k, (negative, t)) in parts.into_iter().enumerate() {
        out = match (k, negative) {
            (0, false) => t,
            (0, true) => quote! { -#t },
            (_, false) => quote! { #out + #t },
            (_, true) => quote! { #out - #t },
        };
    }
    if constant != 0.0 {
        let l = literal(constant.abs());
        out = if constant < 0.0 {
            quote! { #out - #l }
        } else {
            quote! { #out + #l }
        };
    }
    Operand::Code {
        tokens: out,
        // One positive term is a product or a name; anything else needs
        // parentheses as a factor.
        sum: !(single_positive && constant == 0.0),
    }
}

/// `a + b + ...` of terms, folded like [`dot`].
pub fn sum(terms: &[Operand], ops: &mut OpCount) -> Operand {
    let pairs: Vec<(Operand, Operand)> = terms
        .iter()
        .map(|t| (Operand::Num(1.0), t.clone()))
        .collect();
    dot(&pairs, ops)
}

/// Straight-line Rust computing `outputs` from `inputs`: statements, then one
/// term per output, and the operation count.
pub struct Lowered {
    pub statements: Vec<TokenStream>,
    pub outputs: Vec<Operand>,
    pub ops: OpCount,
}

/// Horner-scheme iterations of Symbolica's optimizer. More iterations find
/// slightly better schemes and cost generator time.
const HORNER_ITERATIONS: usize = 10;

/// A register of the instruction stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Register {
    Temp(usize),
    Out(usize),
}

/// `outputs` as functions of `inputs` (each a symbol and the Rust tokens that
/// read it), through Symbolica's optimizer, lowered to Rust.
pub fn lower(outputs: &[Atom], inputs: &[(Symbol, TokenStream)]) -> Result<Lowered, String> {
    // Numbers (zero entries of M, a constant Jacobian) are not worth a
    // variable: only the other outputs go to the optimizer.
    let mut results: Vec<Option<Operand>> = Vec::with_capacity(outputs.len());
    let mut symbolic: Vec<Atom> = Vec::new();
    let mut symbolic_index: Vec<usize> = Vec::new();
    for (i, o) in outputs.iter().enumerate() {
        match numeric_value(o)? {
            Some(v) => results.push(Some(Operand::Num(v))),
            None => {
                results.push(None);
                symbolic_index.push(i);
                symbolic.push(o.clone());
            }
        }
    }
    let mut ops = OpCount::default();
    let mut statements = Vec::new();
    if symbolic.is_empty() {
        return Ok(Lowered {
            statements,
            outputs: results.into_iter().map(Option::unwrap).collect(),
            ops,
        });
    }
    let params: Vec<Atom> = inputs.iter().map(|(s, _)| Atom::var(*s)).collect();
    let evaluator = Atom::evaluator_multiple(&symbolic, &params)
        .horner_iterations(HORNER_ITERATIONS)
        .cores(1)
        .build()
        .map_err(|e| format!("Symbolica's optimizer failed: {e:?}"))?;
    let exported = evaluator.export_instructions();
    let constants: Vec<f64> = exported
        .constants
        .iter()
        .map(|c| {
            let re = c.re.to_f64();
            if !c.im.is_zero() || !re.is_finite() {
                Err(format!("non-real constant {c:?} in the optimized code"))
            } else {
                Ok(re)
            }
        })
        .collect::<Result<_, _>>()?;

    // The current value of each register: renaming every write keeps each
    // emitted name bound once.
    let mut registers: HashMap<Register, Operand> = HashMap::new();
    let mut names = Names::default();
    let register = |slot: &Slot| match slot {
        Slot::Temp(i) => Ok(Register::Temp(*i)),
        Slot::Out(i) => Ok(Register::Out(*i)),
        other => Err(format!("the optimizer writes to {other:?}")),
    };
    let read = |slot: &Slot, registers: &HashMap<Register, Operand>| -> Result<Operand, String> {
        Ok(match slot {
            Slot::Param(i) => Operand::code(inputs[*i].1.clone()),
            Slot::Const(i) => Operand::Num(constants[*i]),
            Slot::Temp(_) | Slot::Out(_) => registers
                .get(&register(slot)?)
                .cloned()
                .ok_or_else(|| format!("{slot:?} read before it is written"))?,
        })
    };
    let bind = |slot: &Slot,
                name: Option<String>,
                value: TokenStream,
                names: &mut Names,
                statements: &mut Vec<TokenStream>,
                registers: &mut HashMap<Register, Operand>|
     -> Result<(), String> {
        let id = names.fresh(name);
        statements.push(quote! { let #id = #value; });
        registers.insert(register(slot)?, Operand::code(quote! { #id }));
        Ok(())
    };
    // Coordinates whose sine and cosine are both read: one `sin_cos` each
    // (one library call), bound at the first of the two.
    let mut trig: HashMap<(usize, &str), usize> = HashMap::new();
    for instr in &exported.instructions {
        if let Instruction::Fun(_, call, _) = instr {
            let (symbol, _tags, args) = &**call;
            if let (name @ ("sin" | "cos"), [Slot::Param(i)]) =
                (symbol.get_stripped_name(), args.as_slice())
            {
                *trig.entry((*i, name)).or_insert(0) += 1;
            }
        }
    }
    let paired = |i: usize| trig.contains_key(&(i, "sin")) && trig.contains_key(&(i, "cos"));
    let mut pairs_bound: HashMap<usize, (Operand, Operand)> = HashMap::new();
    for instr in &exported.instructions {
        match instr {
            Instruction::Add(o, args, _) => {
                let terms = args
                    .iter()
                    .map(|a| read(a, &registers))
                    .collect::<Result<Vec<_>, _>>()?;
                let value = sum(&terms, &mut ops);
                bind(
                    o,
                    None,
                    value.tokens(),
                    &mut names,
                    &mut statements,
                    &mut registers,
                )?;
            }
            Instruction::Mul(o, args, _) => {
                let mut coefficient = 1.0;
                let mut factors = Vec::new();
                for a in args {
                    match read(a, &registers)? {
                        Operand::Num(c) => coefficient *= c,
                        t => factors.push(t.factor()),
                    }
                }
                let negative = coefficient < 0.0;
                if coefficient.abs() != 1.0 {
                    factors.insert(0, literal(coefficient.abs()));
                }
                ops.multiplications += factors.len().saturating_sub(1);
                let product = match factors.split_first() {
                    None => quote! { 1.0 },
                    Some((first, rest)) => rest
                        .iter()
                        .fold(first.clone(), |acc, f| quote! { #acc * #f }),
                };
                // (-a) * b and -(a * b) are the same IEEE number.
                let value = if negative {
                    quote! { -#product }
                } else {
                    product
                };
                bind(o, None, value, &mut names, &mut statements, &mut registers)?;
            }
            Instruction::Pow(o, b, e, _) => {
                let b = read(b, &registers)?.factor();
                let value = match *e {
                    -1 => {
                        ops.divisions += 1;
                        quote! { 1.0 / #b }
                    }
                    2 => {
                        ops.multiplications += 1;
                        quote! { #b * #b }
                    }
                    e if e >= 0 => {
                        ops.multiplications += (e as usize).saturating_sub(1);
                        let l = Literal::i32_unsuffixed(e as i32);
                        quote! { #b.powi(#l) }
                    }
                    e => {
                        ops.divisions += 1;
                        ops.multiplications += ((-e) as usize).saturating_sub(1);
                        let l = Literal::i32_unsuffixed((-e) as i32);
                        quote! { 1.0 / #b.powi(#l) }
                    }
                };
                bind(o, None, value, &mut names, &mut statements, &mut registers)?;
            }
            Instruction::Powf(o, b, e, _) => {
                let b = read(b, &registers)?.factor();
                let e = read(e, &registers)?.tokens();
                ops.functions += 1;
                bind(
                    o,
                    None,
                    quote! { #b.powf(#e) },
                    &mut names,
                    &mut statements,
                    &mut registers,
                )?;
            }
            Instruction::Assign(o, v) => {
                // An alias, not a statement.
                let v = read(v, &registers)?;
                registers.insert(register(o)?, v);
            }
            Instruction::Fun(o, call, _) => {
                let (symbol, _tags, args) = &**call;
                let name = symbol.get_stripped_name();
                let method = match name {
                    "sin" => "sin",
                    "cos" => "cos",
                    "sqrt" => "sqrt",
                    "exp" => "exp",
                    "log" => "ln",
                    "abs" => "abs",
                    other => {
                        return Err(format!(
                            "the optimizer emitted an unsupported function `{other}`"
                        ));
                    }
                };
                if args.len() != 1 {
                    return Err(format!("`{name}` with {} arguments", args.len()));
                }
                if let ("sin" | "cos", Slot::Param(i)) = (method, &args[0])
                    && paired(*i)
                {
                    let (sin, cos) = match pairs_bound.get(i) {
                        Some(bound) => bound.clone(),
                        None => {
                            let x = read(&args[0], &registers)?.factor();
                            let (s_id, c_id) = match plain_name(&inputs[*i].1) {
                                Some(v) => (
                                    names.fresh(Some(format!("sin_{v}"))),
                                    names.fresh(Some(format!("cos_{v}"))),
                                ),
                                None => (names.fresh(None), names.fresh(None)),
                            };
                            ops.functions += 2;
                            statements.push(quote! { let (#s_id, #c_id) = #x.sin_cos(); });
                            let bound = (
                                Operand::code(quote! { #s_id }),
                                Operand::code(quote! { #c_id }),
                            );
                            pairs_bound.insert(*i, bound.clone());
                            bound
                        }
                    };
                    let value = if method == "sin" { sin } else { cos };
                    registers.insert(register(o)?, value);
                    continue;
                }
                // sin and cos of a coordinate get readable names (`cos_theta`):
                // each is computed once per evaluation.
                let nice = match &args[0] {
                    Slot::Param(i) => plain_name(&inputs[*i].1).map(|v| format!("{method}_{v}")),
                    _ => None,
                };
                let x = read(&args[0], &registers)?.factor();
                let m = format_ident!("{method}");
                ops.functions += 1;
                bind(
                    o,
                    nice,
                    quote! { #x.#m() },
                    &mut names,
                    &mut statements,
                    &mut registers,
                )?;
            }
            other => {
                return Err(format!(
                    "unexpected control flow in optimized code: {other:?}"
                ));
            }
        }
    }
    for (k, i) in symbolic_index.into_iter().enumerate() {
        let t = registers
            .get(&Register::Out(k))
            .cloned()
            .ok_or_else(|| format!("the optimizer never wrote output {k}"))?;
        results[i] = Some(t);
    }
    Ok(Lowered {
        statements,
        outputs: results.into_iter().map(Option::unwrap).collect(),
        ops,
    })
}

/// The names of one translation: each bound once.
#[derive(Default)]
struct Names {
    next_temp: usize,
    taken: HashSet<String>,
}

impl Names {
    /// `preferred` when it is free, else the next `tN`.
    fn fresh(&mut self, preferred: Option<String>) -> Ident {
        let name = match preferred.filter(|n| !self.taken.contains(n)) {
            Some(n) => n,
            None => {
                let n = format!("t{}", self.next_temp);
                self.next_temp += 1;
                n
            }
        };
        self.taken.insert(name.clone());
        format_ident!("{name}")
    }
}

/// The identifier when `tokens` is a single plain name.
fn plain_name(tokens: &TokenStream) -> Option<String> {
    let mut it = tokens.clone().into_iter();
    match (it.next(), it.next()) {
        (Some(TokenTree::Ident(id)), None) => Some(id.to_string()),
        _ => None,
    }
}

/// Collects expressions to be optimized together. Each gets a placeholder
/// name before the code that computes it exists; [`Finished::resolve`]
/// replaces the placeholders by the optimized values.
#[derive(Default)]
pub struct Collector {
    atoms: Vec<Atom>,
    index: HashMap<Atom, usize>,
}

/// Prefix of the placeholders (no spec name can start with it).
const PLACEHOLDER: &str = "__collected_";

impl Collector {
    /// The term of `expr`'s value: a number, or a placeholder.
    pub fn emit(&mut self, expr: &Atom) -> Result<Operand, String> {
        if let Some(v) = numeric_value(expr)? {
            return Ok(Operand::Num(v));
        }
        let next = self.atoms.len();
        let i = *self.index.entry(expr.clone()).or_insert(next);
        if i == next {
            self.atoms.push(expr.clone());
        }
        let id = format_ident!("{PLACEHOLDER}{i}");
        Ok(Operand::code(quote! { #id }))
    }

    pub fn emit_vec(&mut self, v: &[Atom; 3]) -> Result<[Operand; 3], String> {
        Ok([self.emit(&v[0])?, self.emit(&v[1])?, self.emit(&v[2])?])
    }

    pub fn emit_mat(&mut self, m: &[[Atom; 3]; 3]) -> Result<[[Operand; 3]; 3], String> {
        Ok([
            self.emit_vec(&m[0])?,
            self.emit_vec(&m[1])?,
            self.emit_vec(&m[2])?,
        ])
    }

    /// Optimize everything collected.
    pub fn finish(self, inputs: &[(Symbol, TokenStream)]) -> Result<Finished, String> {
        let lowered = lower(&self.atoms, inputs)?;
        Ok(Finished { lowered })
    }
}

/// The optimized code of a [`Collector`].
pub struct Finished {
    pub lowered: Lowered,
}

impl Finished {
    /// `tokens` with every placeholder replaced by its value.
    pub fn resolve(&self, tokens: TokenStream) -> TokenStream {
        tokens
            .into_iter()
            .flat_map(|tree| -> TokenStream {
                match tree {
                    TokenTree::Ident(id) => {
                        let s = id.to_string();
                        match s
                            .strip_prefix(PLACEHOLDER)
                            .and_then(|i| i.parse::<usize>().ok())
                        {
                            Some(i) => self.lowered.outputs[i].factor(),
                            None => TokenTree::Ident(id).into(),
                        }
                    }
                    TokenTree::Group(g) => {
                        let mut ng =
                            proc_macro2::Group::new(g.delimiter(), self.resolve(g.stream()));
                        ng.set_span(g.span());
                        TokenTree::Group(ng).into()
                    }
                    other => other.into(),
                }
            })
            .collect()
    }
}
