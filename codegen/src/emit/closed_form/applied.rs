//! The closed form's one walk over the applied forces: each force's law
//! called once, with the built-in vectors it reads in its frame's axes, and
//! its force `F_NAME` in the earth's axes. Each emitted function over the
//! forces takes from it the loads it needs (on the coordinates or inputs).

use std::collections::HashMap;

use boxfish_model_spec::Force;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::symbol;

use crate::derive::algebra::{Vec3, vector};
use crate::derive::closed_form::{Kinematics, PointKinematics};
use crate::derive::laws::ParsedLaw;
use crate::emit::emitter::Emitter;
use crate::emit::law_calls::{Builtin, LawCall};
use crate::emit::law_functions::{LawVariant, VECTOR_BUILTINS};
use crate::emit::lower_instructions::{Collector, Operand, dot};
use crate::emit::stats::OpCount;

/// A function body with its operation counts: for the costliest option of
/// each selector, and for the default options.
pub(crate) type Body = (TokenStream, OpCount, OpCount);

/// Per coordinate (or input), the pairs whose dot product is its load.
pub(crate) type Loads = Vec<Vec<(Operand, Operand)>>;

/// The applied forces of one emitted function, walked once.
pub(crate) struct AppliedForces<'a> {
    e: &'a Emitter<'a>,
    pub kin: &'a Kinematics,
    variants: &'a [LawVariant],
    /// Also each point's position `r_NAME` and velocity `v_NAME` (earth
    /// axes) and the laws' observed quantities, for `observe`.
    observe: bool,
    /// The statements after the optimizer's, in order.
    pub statements: Vec<TokenStream>,
    /// Operations outside the optimizer's pass, the laws' aside.
    pub ops: OpCount,
    laws_worst: OpCount,
    laws_default: OpCount,
}

impl<'a> AppliedForces<'a> {
    pub(crate) fn new(
        e: &'a Emitter<'a>,
        variants: &'a [LawVariant],
        observe: bool,
    ) -> Result<Self, String> {
        let kin = e
            .kin
            .ok_or("the closed-form route's kinematics were not derived")?;
        Ok(AppliedForces {
            e,
            kin,
            variants,
            observe,
            statements: Vec::new(),
            ops: OpCount::default(),
            laws_worst: OpCount::default(),
            laws_default: OpCount::default(),
        })
    }

    /// Every force, and its load `F . d r / d q_k` on each coordinate.
    pub(crate) fn coordinate_loads(&mut self, block: &mut Collector) -> Result<Loads, String> {
        let mut loads = vec![Vec::new(); self.e.n()];
        for f in &self.e.spec.forces {
            let pk = self.kin.point(self.e.sym, f.frame, &vector(&f.point));
            let id = self.force(block, f, &pk)?;
            load(block, &pk.jacobian, &id, false, &mut loads)?;
        }
        Ok(loads)
    }

    /// Every force whose point an input moves, and its load
    /// `-F . d r / d u_j` on each input.
    pub(crate) fn input_loads(&mut self, block: &mut Collector) -> Result<Loads, String> {
        let mut loads = vec![Vec::new(); self.e.m()];
        for f in &self.e.spec.forces {
            let pk = self.kin.point(self.e.sym, f.frame, &vector(&f.point));
            if pk.input_jacobian.iter().flatten().all(|a| a.is_zero()) {
                continue;
            }
            let id = self.force(block, f, &pk)?;
            load(block, &pk.input_jacobian, &id, true, &mut loads)?;
        }
        Ok(loads)
    }

    /// Each entry's total: `own` (when given) plus its loads.
    pub(crate) fn totals(&mut self, own: Option<&[Operand]>, loads: &Loads) -> Vec<TokenStream> {
        loads
            .iter()
            .enumerate()
            .map(|(k, load)| {
                let mut pairs: Vec<(Operand, Operand)> = own
                    .map(|o| (Operand::Num(1.0), o[k].clone()))
                    .into_iter()
                    .collect();
                pairs.extend(load.iter().cloned());
                dot(&pairs, &mut self.ops).tokens()
            })
            .collect()
    }

    /// The body: the optimizer's statements, the walk's, then `tail`.
    pub(crate) fn finish(
        self,
        block: Collector,
        inputs: &[(Symbol, TokenStream)],
        tail: TokenStream,
    ) -> Result<Body, String> {
        let finished = block.finish(inputs)?;
        let mut base = self.ops;
        base.add(finished.lowered.ops);
        let (mut ops, mut default_ops) = (base, base);
        ops.add(self.laws_worst);
        default_ops.add(self.laws_default);
        let shared = &finished.lowered.statements;
        let stmts = &self.statements;
        let rest = finished.resolve(quote! {
            #(#stmts)*
            #tail
        });
        Ok((
            quote! {
                #(#shared)*
                #rest
            },
            ops,
            default_ops,
        ))
    }

    /// One force at its point `pk`: the built-in vectors its laws read, the
    /// law's call, and the force in the earth's axes, whose name it returns.
    fn force(
        &mut self,
        block: &mut Collector,
        f: &Force,
        pk: &PointKinematics,
    ) -> Result<Ident, String> {
        let (spec, sym, kin) = (self.e.spec, self.e.sym, self.kin);
        let name = &f.name;
        let frame = &spec.frames[f.frame];
        let fk = &kin.frames[f.frame];
        let observed = match self.observe {
            true => spec.force_laws[f.laws[0]]
                .observed
                .iter()
                .map(|o| format_ident!("{o}_{name}"))
                .collect(),
            false => Vec::new(),
        };
        let call = LawCall::new(self.e, f, self.variants, observed)?;
        let laws: Vec<&ParsedLaw> = f.laws.iter().map(|&li| &self.e.laws[li]).collect();
        let rot_id = format_ident!("rotation_{name}");
        let rot = block.emit_mat(&fk.rotation)?;
        let mut rot_named = false;
        let v_id = format_ident!("v_{name}");
        let f_id = format_ident!("F_{name}");
        let mut stmts = Vec::new();

        // The built-in vectors the laws read, in the frame's axes: bound
        // before the call when every option reads it, else in the option.
        let mut per_arm: HashMap<&str, TokenStream> = HashMap::new();
        for prefix in VECTOR_BUILTINS {
            let users = laws.iter().filter(|l| l.uses_vector(prefix)).count();
            if users == 0 && !(self.observe && prefix == "v") {
                continue;
            }
            let earth: Vec3 = match prefix {
                "v" => pk.velocity.clone(),
                "vj" => {
                    // v due to the frame's own joint angles: d r / d angle * rate.
                    let mut jv: Vec3 = [Atom::num(0), Atom::num(0), Atom::num(0)];
                    for r in frame.moving_rotations() {
                        let angle = symbol!(r.angle.as_str());
                        let rate = sym.rate_symbol(spec, &r.angle);
                        for (i, c) in jv.iter_mut().enumerate() {
                            *c = &*c + pk.position[i].derivative(angle) * Atom::var(rate);
                        }
                    }
                    jv
                }
                _ => match frame.parent {
                    Some(pi) => {
                        std::array::from_fn(|i| sym.time_derivative(&kin.frames[pi].origin[i]))
                    }
                    None => [Atom::num(0), Atom::num(0), Atom::num(0)],
                },
            };
            let terms = block.emit_vec(&earth)?;
            let full = rot.iter().flatten().chain(&terms).all(Operand::is_code);
            let earth_name = if prefix == "v" && (self.observe || (full && users > 0)) {
                // The point's velocity (observed in earth axes).
                let t = terms.iter().map(Operand::tokens);
                stmts.push(quote! { let #v_id = [#(#t),*]; });
                Some(quote! { #v_id })
            } else {
                None
            };
            if users == 0 {
                continue;
            }
            let local = rotated(
                &rot,
                &rot_id,
                &terms,
                earth_name,
                Direction::Back,
                &mut self.ops,
                &mut rot_named,
            );
            let local_id = format_ident!("{prefix}_local_{name}");
            let binding = quote! { let #local_id = #local; };
            if users == laws.len() {
                stmts.push(binding);
            } else {
                per_arm.insert(prefix, binding);
            }
        }
        if self.observe {
            let r_id = format_ident!("r_{name}");
            let r = block.emit_vec(&pk.position)?;
            let r = r.iter().map(Operand::tokens);
            stmts.push(quote! { let #r_id = [#(#r),*]; });
        }
        stmts.push(call.statements(
            |b| match b {
                Builtin::Vector(prefix) => {
                    let id = format_ident!("{prefix}_local_{name}");
                    quote! { #id }
                }
                Builtin::Joint(j) => {
                    let r = frame.joint().expect("LawCall::new checked the joint");
                    let id = if j == "joint_angle" {
                        format_ident!("{}", r.angle)
                    } else {
                        format_ident!("{}", sym.rate_symbol(spec, &r.angle).get_stripped_name())
                    };
                    quote! { #id }
                }
            },
            |b| match b {
                Builtin::Vector(prefix) => per_arm.get(prefix).cloned(),
                Builtin::Joint(_) => None,
            },
            TokenStream::new(),
        ));
        self.laws_worst.add(call.worst);
        self.laws_default.add(call.default);
        let local_f = call.local();
        let f_terms: [Operand; 3] = std::array::from_fn(|i| {
            let il = Literal::usize_unsuffixed(i);
            Operand::code(quote! { #local_f[#il] })
        });
        let earth_f = rotated(
            &rot,
            &rot_id,
            &f_terms,
            Some(quote! { #local_f }),
            Direction::Forward,
            &mut self.ops,
            &mut rot_named,
        );
        stmts.push(quote! { let #f_id = #earth_f; });
        if rot_named {
            self.statements.push(bind_rotation(&rot_id, &rot));
        }
        self.statements.extend(stmts);
        Ok(f_id)
    }
}

/// `let NAME = [[...], ...];` of a rotation's terms.
pub(crate) fn bind_rotation(id: &Ident, rot: &[[Operand; 3]; 3]) -> TokenStream {
    let rows = rot.iter().map(|row| {
        let row = row.iter().map(Operand::tokens);
        quote! { [#(#row),*] }
    });
    quote! { let #id = [#(#rows),*]; }
}

/// Add `force . jacobian[k]` (negated: `-force . jacobian[k]`) to `loads[k]`.
fn load(
    block: &mut Collector,
    jacobian: &[Vec3],
    force: &Ident,
    negated: bool,
    loads: &mut Loads,
) -> Result<(), String> {
    for (k, jac) in jacobian.iter().enumerate() {
        for (i, a) in jac.iter().enumerate() {
            if a.is_zero() {
                continue;
            }
            let t = if negated {
                block.emit(&-a)?
            } else {
                block.emit(a)?
            };
            if t.is_zero() {
                continue;
            }
            let il = Literal::usize_unsuffixed(i);
            loads[k].push((Operand::code(quote! { #force[#il] }), t));
        }
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Direction {
    /// `R w`: from the frame's axes to the earth's.
    Forward,
    /// `R^T w`: from the earth's axes to the frame's.
    Back,
}

/// `R w` or `R^T w` of terms: a call of the support function when every entry
/// is a run-time value (`rotate(&rotation_F, &w)`; `*named` is set, and the
/// caller binds `rotation_F`), else the products written out with known
/// numbers folded; `[0.0, 0.0, 0.0]` for a zero vector.
pub(crate) fn rotated(
    r: &[[Operand; 3]; 3],
    r_name: &Ident,
    w: &[Operand; 3],
    w_name: Option<TokenStream>,
    direction: Direction,
    ops: &mut OpCount,
    named: &mut bool,
) -> TokenStream {
    if w.iter().all(Operand::is_zero) {
        return quote! { [0.0, 0.0, 0.0] };
    }
    let full = r.iter().flatten().all(Operand::is_code) && w.iter().all(Operand::is_code);
    if full {
        *named = true;
        ops.multiplications += 9;
        ops.additions += 6;
        let w = match w_name {
            Some(n) => n,
            None => {
                let t = w.iter().map(Operand::tokens);
                quote! { [#(#t),*] }
            }
        };
        return match direction {
            Direction::Forward => quote! { rotate(&#r_name, &#w) },
            Direction::Back => quote! { rotate_back(&#r_name, &#w) },
        };
    }
    let entries = (0..3).map(|i| {
        let pairs: Vec<(Operand, Operand)> = (0..3)
            .map(|j| {
                let rij = match direction {
                    Direction::Forward => &r[i][j],
                    Direction::Back => &r[j][i],
                };
                (rij.clone(), w[j].clone())
            })
            .collect();
        dot(&pairs, ops).tokens()
    });
    quote! { [#(#entries),*] }
}
