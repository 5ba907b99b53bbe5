//! Symbolica's expression optimizer (Horner schemes and common-pair
//! elimination) applied to a list of outputs, and its exported instruction
//! stream translated into straight-line Rust.
//!
//! This is how the large Euler-Lagrange terms are emitted: the optimizer
//! finds far more sharing than plain subtree CSE does.

use std::collections::HashMap;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::evaluate::{Instruction, Slot};

use crate::cse::OpCount;

/// Straight-line Rust computing `outputs` from `inputs`: statements, then one
/// token expression per output, and the operation count.
pub struct Optimized {
    pub statements: Vec<TokenStream>,
    pub outputs: Vec<TokenStream>,
    pub ops: OpCount,
}

/// Horner-scheme iterations of Symbolica's optimizer. More iterations find
/// slightly better schemes and cost generator time.
const HORNER_ITERATIONS: usize = 10;

/// Optimize `outputs` as functions of `inputs` (each a symbol and the Rust
/// tokens that read it) and translate the result.
pub fn optimize(outputs: &[Atom], inputs: &[(Symbol, TokenStream)]) -> Result<Optimized, String> {
    let params: Vec<Atom> = inputs.iter().map(|(s, _)| Atom::var(*s)).collect();
    let evaluator = Atom::evaluator_multiple(outputs, &params)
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
    let mut ops = OpCount::default();
    let mut statements = Vec::new();
    let mut out_slots: HashMap<usize, TokenStream> = HashMap::new();
    let read =
        |slot: &Slot, out_slots: &HashMap<usize, TokenStream>| -> Result<TokenStream, String> {
            Ok(match slot {
                Slot::Param(i) => inputs[*i].1.clone(),
                Slot::Const(i) => {
                    let v = constants[*i];
                    let l = Literal::f64_unsuffixed(v.abs());
                    if v < 0.0 {
                        quote! { (-#l) }
                    } else {
                        quote! { #l }
                    }
                }
                Slot::Temp(i) => {
                    let id = format_ident!("t{i}");
                    quote! { #id }
                }
                Slot::Out(i) => out_slots
                    .get(i)
                    .cloned()
                    .ok_or_else(|| format!("output {i} read before it is written"))?,
            })
        };
    let write = |slot: &Slot,
                 value: TokenStream,
                 statements: &mut Vec<TokenStream>,
                 out_slots: &mut HashMap<usize, TokenStream>| {
        let id = match slot {
            Slot::Temp(i) => format_ident!("t{i}"),
            Slot::Out(i) => {
                let id = format_ident!("out{i}");
                out_slots.insert(*i, quote! { #id });
                id
            }
            _ => unreachable!("the optimizer writes temporaries and outputs only"),
        };
        // Straight-line code: re-binding a name is the same as assigning it.
        statements.push(quote! { let #id = #value; });
    };
    for instr in &exported.instructions {
        match instr {
            Instruction::Add(o, args, _) => {
                let terms = args
                    .iter()
                    .map(|a| read(a, &out_slots))
                    .collect::<Result<Vec<_>, _>>()?;
                ops.additions += terms.len().saturating_sub(1);
                write(o, quote! { #(#terms)+* }, &mut statements, &mut out_slots);
            }
            Instruction::Mul(o, args, _) => {
                // A factor -1 is a negation, not a multiplication.
                let mut negate = false;
                let mut factors = Vec::new();
                for a in args {
                    if let Slot::Const(i) = a
                        && constants[*i] == -1.0
                    {
                        negate = !negate;
                        continue;
                    }
                    factors.push(read(a, &out_slots)?);
                }
                ops.multiplications += factors.len().saturating_sub(1);
                let product = match factors.split_first() {
                    None => quote! { 1.0 },
                    Some((first, rest)) => rest
                        .iter()
                        .fold(first.clone(), |acc, f| quote! { #acc * #f }),
                };
                // (-a) * b and -(a * b) are the same IEEE number.
                let value = if negate {
                    quote! { -#product }
                } else {
                    product
                };
                write(o, value, &mut statements, &mut out_slots);
            }
            Instruction::Pow(o, b, e, _) => {
                let b = read(b, &out_slots)?;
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
                write(o, value, &mut statements, &mut out_slots);
            }
            Instruction::Powf(o, b, e, _) => {
                let b = read(b, &out_slots)?;
                let e = read(e, &out_slots)?;
                ops.functions += 1;
                write(o, quote! { #b.powf(#e) }, &mut statements, &mut out_slots);
            }
            Instruction::Assign(o, v) => {
                let v = read(v, &out_slots)?;
                write(o, v, &mut statements, &mut out_slots);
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
                let x = read(&args[0], &out_slots)?;
                let m = format_ident!("{method}");
                ops.functions += 1;
                write(o, quote! { #x.#m() }, &mut statements, &mut out_slots);
            }
            other => {
                return Err(format!(
                    "unexpected control flow in optimized code: {other:?}"
                ));
            }
        }
    }
    let mut result = Vec::with_capacity(exported.output_count);
    for (i, expr) in outputs.iter().enumerate() {
        match out_slots.get(&i) {
            Some(t) => result.push(t.clone()),
            None if expr.is_zero() => {
                let id = format_ident!("out{i}");
                statements.push(quote! { let #id = 0.0; });
                result.push(quote! { #id });
            }
            None => return Err(format!("the optimizer never wrote output {i}")),
        }
    }
    let outputs = result;
    Ok(Optimized {
        statements,
        outputs,
        ops,
    })
}

/// Collects expressions to be optimized together; hands out the name each
/// will have (`outI`) before the code that computes them exists.
#[derive(Default)]
pub struct Collector {
    atoms: Vec<Atom>,
    index: HashMap<Atom, usize>,
}

impl Collector {
    /// The Rust name of `expr`'s value (a literal for zero).
    pub fn emit(&mut self, expr: &Atom) -> TokenStream {
        if expr.is_zero() {
            return quote! { 0.0 };
        }
        let next = self.atoms.len();
        let i = *self.index.entry(expr.clone()).or_insert(next);
        if i == next {
            self.atoms.push(expr.clone());
        }
        let id = format_ident!("out{i}");
        quote! { #id }
    }

    pub fn emit_vec(&mut self, v: &[Atom; 3]) -> TokenStream {
        let [a, b, c] = [self.emit(&v[0]), self.emit(&v[1]), self.emit(&v[2])];
        quote! { [#a, #b, #c] }
    }

    pub fn emit_mat(&mut self, m: &[[Atom; 3]; 3]) -> TokenStream {
        let [a, b, c] = [
            self.emit_vec(&m[0]),
            self.emit_vec(&m[1]),
            self.emit_vec(&m[2]),
        ];
        quote! { [#a, #b, #c] }
    }

    /// Optimize everything collected; the statements define every `outI`.
    pub fn finish(self, inputs: &[(Symbol, TokenStream)]) -> Result<Optimized, String> {
        optimize(&self.atoms, inputs)
    }
}
