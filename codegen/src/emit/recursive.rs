//! Emission of the recursive route (docs/model.md 12): every function of the
//! generated interface as one straight-line program over the frame tree
//! (see `derive/recursive.rs`), the force laws called where their kinematics are
//! known and their forces carried back with the bodies' wrenches.

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomCore, Symbol};

use crate::derive::algebra::{
    Mat3, Vec3, cross, mat_mul, mat_vec, transpose, upper_triangle, vector, zeros,
};
use crate::derive::laws::ParsedLaw;
use crate::derive::recursive::{Item, Motion, Program, Recursion, Water, Wrench};
use crate::emit::cse::Block;
use crate::emit::emitter::Emitter;
use crate::emit::law_calls::{Builtin, LawCall};
use crate::emit::law_functions::{JOINT_BUILTINS, LawVariant, VECTOR_BUILTINS};
use crate::emit::lower_instructions::Operand;
use crate::emit::signatures::{self, EquationsOfMotion, Function, RouteFunctions};
use crate::emit::stats::OpCount;
use crate::emit::stats::Stats;

/// Writes a code piece's statements from the tokens of the values it reads.
type Writer = Box<dyn Fn(&[TokenStream]) -> TokenStream>;

/// A force law's call, written at its place in the program.
struct Call {
    /// The statements, from the tokens of the values the call reads.
    write: Writer,
    /// Law operations per call: the costliest option, and the default.
    worst: OpCount,
    default: OpCount,
}

/// The recursive route's functions of one emitter.
pub(crate) struct Recursive<'a> {
    pub emitter: &'a Emitter<'a>,
    pub rec: &'a Recursion<'a>,
    pub variants: &'a [LawVariant],
}

/// The forces found by the law calls: each force's local vector and the
/// program's symbols of its observed quantities.
struct Forces {
    local: Vec<Vec3>,
    observed: Vec<Vec<Symbol>>,
}

impl Recursive<'_> {
    fn spec(&self) -> &boxfish_model_spec::Spec {
        self.emitter.spec
    }

    /// Emit `prog` with its code pieces as a function body ending in `tail`
    /// (which receives the tokens of `outputs`).
    fn body(
        &self,
        mut prog: Program,
        calls: Vec<Call>,
        outputs: Vec<Atom>,
        tail: impl Fn(&[TokenStream]) -> TokenStream,
    ) -> Result<(TokenStream, OpCount, OpCount), String> {
        prog.prune(&outputs);
        let mut leaves: HashMap<Symbol, TokenStream> = self.emitter.leaves();
        for item in &prog.items {
            match item {
                Item::Let(s, _) => {
                    let id = format_ident!("{}", s.get_stripped_name());
                    leaves.insert(*s, quote! { #id });
                }
                Item::Code { defines, .. } => {
                    for s in defines {
                        let id = format_ident!("{}", s.get_stripped_name());
                        leaves.insert(*s, quote! { #id });
                    }
                }
            }
        }
        let mut next = 0;
        let mut block = Block::new(&leaves, &mut next);
        for item in &prog.items {
            match item {
                Item::Let(_, e) => block.count(e),
                Item::Code { reads, .. } => reads.iter().for_each(|r| block.count(r)),
            }
        }
        outputs.iter().for_each(|o| block.count(o));
        let (mut worst, mut default) = (OpCount::default(), OpCount::default());
        for item in &prog.items {
            match item {
                Item::Let(s, e) => {
                    let id = format_ident!("{}", s.get_stripped_name());
                    block.bind(&id, e)?;
                }
                Item::Code { tag, reads, .. } => {
                    let call = &calls[*tag];
                    let tokens = reads
                        .iter()
                        .map(|r| block.emit(r))
                        .collect::<Result<Vec<_>, _>>()?;
                    block.statements.push((call.write)(&tokens));
                    worst.add(call.worst);
                    default.add(call.default);
                }
            }
        }
        let out = outputs
            .iter()
            .map(|o| block.emit(o))
            .collect::<Result<Vec<_>, _>>()?;
        let stmts = std::mem::take(&mut block.statements);
        let tail = tail(&out);
        let mut ops = block.ops;
        let base = ops;
        ops.add(worst);
        let mut default_ops = base;
        default_ops.add(default);
        Ok((quote! { #(#stmts)* #tail }, ops, default_ops))
    }

    /// The kinematics every function starts from.
    pub(crate) fn start(&self, prog: &mut Program) -> (Vec<Mat3>, Motion) {
        self.rec.trigonometry(prog);
        let e = self.rec.rotations(prog);
        let motion = self.rec.velocities(prog, &e);
        (e, motion)
    }

    /// Every applied force's law, called with its point's kinematics in its
    /// frame's axes: `v = v_f + w_f x r`, `vj = w_joint x r`, `vp = E^T
    /// v_parent` (docs/model.md 12d).
    fn forces(
        &self,
        prog: &mut Program,
        e: &[Mat3],
        motion: &Motion,
        calls: &mut Vec<Call>,
        observe: bool,
    ) -> Result<Forces, String> {
        let spec = self.spec();
        let sym = self.emitter.sym;
        let mut local = Vec::new();
        let mut observed_all = Vec::new();
        for f in &spec.forces {
            let name = f.name.clone();
            let frame = &spec.frames[f.frame];
            let fd = &self.rec.frames[f.frame];
            let laws: Vec<&ParsedLaw> = f.laws.iter().map(|&li| &self.emitter.laws[li]).collect();
            let r = vector(&f.point);
            let k = f.frame;
            // What the calls read, in the program; each built-in's slot in it.
            let mut reads: Vec<Atom> = Vec::new();
            let mut slots: HashMap<Builtin, std::ops::Range<usize>> = HashMap::new();
            for prefix in VECTOR_BUILTINS {
                if !laws.iter().any(|l| l.uses_vector(prefix)) {
                    continue;
                }
                let v: Vec3 = match prefix {
                    "v" => {
                        let w = cross(&motion.omega[k], &r);
                        std::array::from_fn(|i| &motion.velocity[k][i] + &w[i])
                    }
                    "vj" => cross(&fd.joint_omega, &r),
                    _ => match frame.parent {
                        Some(p) => mat_vec(&transpose(&e[k]), &motion.velocity[p]),
                        None => std::array::from_fn(|_| Atom::num(0)),
                    },
                };
                let v = prog.vector(&format!("{prefix}_local_{name}"), v);
                slots.insert(Builtin::Vector(prefix), reads.len()..reads.len() + 3);
                reads.extend(v);
            }
            for j in JOINT_BUILTINS {
                if laws.iter().any(|l| l.builtins.iter().any(|b| b == j)) {
                    let Some(r) = frame.joint() else {
                        // LawCall::new names the mistake.
                        break;
                    };
                    slots.insert(Builtin::Joint(j), reads.len()..reads.len() + 1);
                    reads.push(if j == "joint_angle" {
                        Atom::var(symbolica::symbol!(r.angle.as_str()))
                    } else {
                        Atom::var(sym.rate_symbol(spec, &r.angle))
                    });
                }
            }
            let f_syms: Vec<Symbol> = ["x", "y", "z"]
                .iter()
                .map(|a| prog.code_symbol(&format!("F_local_{name}_{a}")))
                .collect();
            let obs_syms: Vec<Symbol> = if observe {
                spec.force_laws[f.laws[0]]
                    .observed
                    .iter()
                    .map(|o| prog.code_symbol(&format!("{o}_{name}")))
                    .collect()
            } else {
                Vec::new()
            };
            let ident = |s: &Symbol| format_ident!("{}", s.get_stripped_name());
            let call = LawCall::new(
                self.emitter,
                f,
                self.variants,
                obs_syms.iter().map(ident).collect(),
            )?;
            let f_ids: Vec<Ident> = f_syms.iter().map(ident).collect();
            let (worst, default) = (call.worst, call.default);
            let write = move |tokens: &[TokenStream]| -> TokenStream {
                let local = call.local();
                call.statements(
                    |b| {
                        let range = slots[&b].clone();
                        if range.len() == 3 {
                            let t = &tokens[range];
                            quote! { [#(#t),*] }
                        } else {
                            tokens[range.start].clone()
                        }
                    },
                    |_| None,
                    quote! { let [#(#f_ids),*] = #local; },
                )
            };
            let mut defines = f_syms.clone();
            defines.extend(&obs_syms);
            let tag = calls.len();
            calls.push(Call {
                write: Box::new(write),
                worst,
                default,
            });
            prog.code(tag, reads, defines);
            local.push(std::array::from_fn(|i| Atom::var(f_syms[i])));
            observed_all.push(obs_syms);
        }
        Ok(Forces {
            local,
            observed: observed_all,
        })
    }

    /// Each frame's applied wrench, `(sum r x F, sum F)` over its forces.
    fn applied(&self, forces: &Forces) -> Vec<Wrench> {
        let spec = self.spec();
        let mut out: Vec<Wrench> = (0..spec.frames.len())
            .map(|_| Wrench {
                n: zeros(),
                f: zeros(),
            })
            .collect();
        for (f, fl) in spec.forces.iter().zip(&forces.local) {
            let r = vector(&f.point);
            let w = &mut out[f.frame];
            let m = cross(&r, fl);
            w.n = std::array::from_fn(|i| &w.n[i] + &m[i]);
            w.f = std::array::from_fn(|i| &w.f[i] + &fl[i]);
        }
        out
    }

    /// `inertial - applied` per frame.
    fn net(inertial: Vec<Wrench>, applied: &[Wrench]) -> Vec<Wrench> {
        inertial
            .into_iter()
            .zip(applied)
            .map(|(i, a)| Wrench {
                n: std::array::from_fn(|k| &i.n[k] - &a.n[k]),
                f: std::array::from_fn(|k| &i.f[k] - &a.f[k]),
            })
            .collect()
    }

    /// The right-hand side `-S^T W - dV/dq` of the root's net wrench.
    pub(crate) fn rhs(&self, prog: &mut Program, e: &[Mat3], root: &Wrench) -> Vec<Atom> {
        let gen_forces = self.rec.coordinate_forces(prog, e, root, "");
        let (dv, _) = self.rec.potential_gradient();
        gen_forces
            .iter()
            .zip(&dv)
            .map(|(g, d)| (-g - d).expand())
            .collect()
    }

    /// The fused `equations_of_motion`: kinematics, the laws, the inertial
    /// and applied wrenches carried back, and the composite inertias.
    fn fused(&self, water: Water) -> Result<(TokenStream, OpCount, OpCount), String> {
        let mut prog = Program::new(self.spec());
        let (e, motion) = self.start(&mut prog);
        let acc = self.rec.accelerations(&mut prog, &e, &motion, false);
        let mut calls = Vec::new();
        let forces = self.forces(&mut prog, &e, &motion, &mut calls, false)?;
        let h = self.rec.momenta(&mut prog, &motion, water);
        let inertial = self.rec.inertial_wrenches(&motion, &acc, &h, water);
        let own = Self::net(inertial, &self.applied(&forces));
        let w = self.rec.carry(&mut prog, &e, own, "");
        let rhs = self.rhs(&mut prog, &e, &w[0]);
        let mass = self.rec.mass_matrix(&mut prog, &e, water);
        let n = rhs.len();
        let mut outputs = upper_triangle(&mass);
        outputs.extend(rhs);
        let emitter = self.emitter;
        self.body(prog, calls, outputs, |t| {
            let upper: Vec<Operand> = t[..t.len() - n]
                .iter()
                .map(|x| Operand::code(x.clone()))
                .collect();
            let mass = emitter.symmetric(&upper);
            let r = &t[t.len() - n..];
            quote! { (#mass, [#(#r),*]) }
        })
    }

    fn mass_only(&self) -> Result<(TokenStream, OpCount), String> {
        let mut prog = Program::new(self.spec());
        self.rec.trigonometry(&mut prog);
        let e = self.rec.rotations(&mut prog);
        let mass = self.rec.mass_matrix(&mut prog, &e, Water::On);
        let emitter = self.emitter;
        let (b, ops, _) = self.body(prog, Vec::new(), upper_triangle(&mass), |t| {
            let upper: Vec<Operand> = t.iter().map(|x| Operand::code(x.clone())).collect();
            emitter.symmetric(&upper)
        })?;
        Ok((b, ops))
    }

    fn forcing_only(&self) -> Result<(TokenStream, OpCount), String> {
        let mut prog = Program::new(self.spec());
        let (e, motion) = self.start(&mut prog);
        let acc = self.rec.accelerations(&mut prog, &e, &motion, false);
        let h = self.rec.momenta(&mut prog, &motion, Water::On);
        let inertial = self.rec.inertial_wrenches(&motion, &acc, &h, Water::On);
        let w = self.rec.carry(&mut prog, &e, inertial, "");
        let rhs = self.rhs(&mut prog, &e, &w[0]);
        let (b, ops, _) = self.body(prog, Vec::new(), rhs, |t| quote! { [#(#t),*] })?;
        Ok((b, ops))
    }

    /// Q alone: the applied wrenches carried back to the coordinates.
    fn generalized_forces(&self) -> Result<(TokenStream, OpCount, OpCount), String> {
        let mut prog = Program::new(self.spec());
        let (e, motion) = self.start(&mut prog);
        let mut calls = Vec::new();
        let forces = self.forces(&mut prog, &e, &motion, &mut calls, false)?;
        let w = self.rec.carry(&mut prog, &e, self.applied(&forces), "");
        let q = self.rec.coordinate_forces(&mut prog, &e, &w[0], "");
        self.body(prog, calls, q, |t| quote! { [#(#t),*] })
    }

    fn joint_torques(&self) -> Result<(TokenStream, OpCount, OpCount), String> {
        let mut prog = Program::new(self.spec());
        let (e, motion) = self.start(&mut prog);
        let acc = self.rec.accelerations(&mut prog, &e, &motion, true);
        let mut calls = Vec::new();
        let forces = self.forces(&mut prog, &e, &motion, &mut calls, false)?;
        let h = self.rec.momenta(&mut prog, &motion, Water::On);
        let inertial = self.rec.inertial_wrenches(&motion, &acc, &h, Water::On);
        let own = Self::net(inertial, &self.applied(&forces));
        let w = self.rec.carry(&mut prog, &e, own, "");
        let (_, dv) = self.rec.potential_gradient();
        let tau: Vec<Atom> = self
            .rec
            .input_forces(&w)
            .iter()
            .zip(&dv)
            .map(|(t, d)| (t + d).expand())
            .collect();
        self.body(prog, calls, tau, |t| quote! { [#(#t),*] })
    }

    fn lagrangian(&self) -> Result<(TokenStream, OpCount), String> {
        let mut prog = Program::new(self.spec());
        let (_, motion) = self.start(&mut prog);
        let h = self.rec.momenta(&mut prog, &motion, Water::On);
        let mut l = -self.rec.potential().clone();
        for (k, hk) in h.iter().enumerate() {
            if let Some(hk) = hk {
                let w = &motion.omega[k];
                let v = &motion.velocity[k];
                for i in 0..3 {
                    l += Atom::num((1, 2)) * (&w[i] * &hk.n[i] + &v[i] * &hk.f[i]);
                }
            }
        }
        let (b, ops, _) = self.body(prog, Vec::new(), vec![l.expand()], |t| {
            let v = &t[0];
            quote! { #v }
        })?;
        Ok((b, ops))
    }

    fn momenta(&self) -> Result<(TokenStream, OpCount), String> {
        let mut prog = Program::new(self.spec());
        let (e, motion) = self.start(&mut prog);
        let h = self.rec.momenta(&mut prog, &motion, Water::On);
        let own: Vec<Wrench> = h
            .into_iter()
            .map(|x| {
                x.unwrap_or(Wrench {
                    n: zeros(),
                    f: zeros(),
                })
            })
            .collect();
        let w = self.rec.carry(&mut prog, &e, own, "");
        let p = self.rec.coordinate_forces(&mut prog, &e, &w[0], "");
        let (b, ops, _) = self.body(prog, Vec::new(), p, |t| quote! { [#(#t),*] })?;
        Ok((b, ops))
    }

    /// What a user may plot: each force in earth axes with its point's
    /// position and velocity, the laws' observed quantities, each frame's
    /// velocity and angular velocity, each body's centre of mass, and Q.
    fn observe(&self) -> Result<(TokenStream, OpCount, OpCount), String> {
        let spec = self.spec();
        let mut prog = Program::new(spec);
        let (e, motion) = self.start(&mut prog);
        let mut calls = Vec::new();
        let forces = self.forces(&mut prog, &e, &motion, &mut calls, true)?;
        let w = self.rec.carry(&mut prog, &e, self.applied(&forces), "");
        let q = self.rec.coordinate_forces(&mut prog, &e, &w[0], "");
        // Each frame's rotation to the earth's axes and its origin there.
        let mut rot: Vec<Mat3> = Vec::new();
        let mut origin: Vec<Vec3> = Vec::new();
        for (k, f) in spec.frames.iter().enumerate() {
            let offset = vector(&f.offset);
            let (r, o) = match f.parent {
                None => (e[k].clone(), offset),
                Some(p) => {
                    let o = mat_vec(&rot[p], &offset);
                    (
                        mat_mul(&rot[p], &e[k]),
                        std::array::from_fn(|i| &origin[p][i] + &o[i]),
                    )
                }
            };
            let name = &f.name;
            let r: Mat3 = std::array::from_fn(|i| {
                std::array::from_fn(|j| prog.define(&format!("R_{name}_{i}{j}"), r[i][j].clone()))
            });
            let o = prog.vector(&format!("o_{name}"), o);
            rot.push(r);
            origin.push(o);
        }
        let mut outputs: Vec<Atom> = q;
        let mut fields: Vec<(Ident, usize)> = Vec::new();
        let at = |r: &Mat3, o: &Vec3, x: &Vec3| -> Vec3 {
            let y = mat_vec(r, x);
            std::array::from_fn(|i| &o[i] + &y[i])
        };
        for ((f, fl), obs) in spec.forces.iter().zip(&forces.local).zip(&forces.observed) {
            let k = f.frame;
            let r = vector(&f.point);
            let wr = cross(&motion.omega[k], &r);
            let v_local: Vec3 = std::array::from_fn(|i| &motion.velocity[k][i] + &wr[i]);
            outputs.extend(mat_vec(&rot[k], fl));
            fields.push((format_ident!("F_{}", f.name), 3));
            outputs.extend(at(&rot[k], &origin[k], &r));
            fields.push((format_ident!("r_{}", f.name), 3));
            outputs.extend(mat_vec(&rot[k], &v_local));
            fields.push((format_ident!("v_{}", f.name), 3));
            let names = &spec.force_laws[f.laws[0]].observed;
            for (o, s) in names.iter().zip(obs) {
                outputs.push(Atom::var(*s));
                fields.push((format_ident!("{o}_{}", f.name), 1));
            }
        }
        for (k, f) in spec.frames.iter().enumerate() {
            outputs.extend(motion.velocity[k].clone());
            fields.push((format_ident!("velocity_{}", f.name), 3));
            outputs.extend(motion.omega[k].clone());
            fields.push((format_ident!("omega_{}", f.name), 3));
        }
        for b in &spec.bodies {
            outputs.extend(at(
                &rot[b.frame],
                &origin[b.frame],
                &vector(&b.center_of_mass),
            ));
            fields.push((format_ident!("cm_{}", b.name), 3));
        }
        let n = spec.coordinates.len();
        let outputs: Vec<Atom> = outputs.into_iter().map(|a| a.expand()).collect();
        self.body(prog, calls, outputs, move |t| {
            let qv = &t[..n];
            let mut at = n;
            let mut inits = Vec::new();
            for (id, len) in &fields {
                let v = &t[at..at + len];
                at += len;
                inits.push(if *len == 3 {
                    quote! { #id: [#(#v),*] }
                } else {
                    let v = &v[0];
                    quote! { #id: #v }
                });
            }
            quote! { Observed { Q: [#(#qv),*], #(#inits),* } }
        })
    }

    /// Every function of the route, with the same names and signatures as
    /// the closed-form route's, and their operation counts in `stats`.
    pub fn functions(&self, stats: &mut Stats, label: &str) -> Result<TokenStream, String> {
        let name = |f: &str| format!("{label}{f}");
        let (lag, ops) = self.lagrangian()?;
        stats.functions.push((name("lagrangian"), ops));
        let (mom, ops) = self.momenta()?;
        stats.functions.push((name("momenta"), ops));
        let (mass, ops) = self.mass_only()?;
        stats.functions.push((name("mass_matrix"), ops));
        let (forcing, ops) = self.forcing_only()?;
        stats.functions.push((name("forcing"), ops));
        let (gf, ops, d) = self.generalized_forces()?;
        stats.push(&name("generalized_forces"), ops, d);
        let (obs, ops, d) = self.observe()?;
        stats.push(&name("observe"), ops, d);
        let (dry, ops, d) = self.fused(Water::Off)?;
        stats.push(&name("equations_of_motion"), ops, d);
        let equations_of_motion = match self
            .rec
            .scale
            .filter(|_| self.rec.frames.iter().any(|f| f.water.is_some()))
        {
            None => EquationsOfMotion::One(Function {
                notes: quote! {
                    /// The equations of motion `M qdd = rhs` in one pass of the recursion
                    /// (docs/model.md 12): the mass matrix from the composite inertias and
                    /// the right-hand side `forcing + Q` from the frames' wrenches carried
                    /// back to the coordinates.
                },
                body: dry,
            }),
            Some(scale) => {
                let (wet, ops, d) = self.fused(Water::On)?;
                stats.push(&name("equations_of_motion (water on)"), ops, d);
                let s = format_ident!("{}", scale.get_stripped_name());
                EquationsOfMotion::ByScale {
                    scale: quote! { p.#s },
                    notes: quote! {
                        /// The equations of motion `M qdd = rhs` in one pass of the recursion
                        /// (docs/model.md 12): [`equations_of_motion_dry`] while the water's
                        /// scale is 0, else [`equations_of_motion_wet`].
                    },
                    dry: Function {
                        notes: quote! {
                            /// [`equations_of_motion`] with the water's scale 0: the bodies'
                            /// inertia and the applied forces.
                        },
                        body: dry,
                    },
                    wet: Function {
                        notes: quote! {
                            /// [`equations_of_motion`] with the water's scale not 0: each frame's
                            /// inertia is its bodies' plus the scaled water's (Kirchhoff's
                            /// added-mass matrix).
                        },
                        body: wet,
                    },
                }
            }
        };
        let (tau, ops, d) = self.joint_torques()?;
        stats.push(&name("joint_torques"), ops, d);
        signatures::write(
            self.emitter,
            RouteFunctions {
                lagrangian: Function {
                    notes: quote! {
                        /// The Lagrangian L = T - V (eq. 14): each frame's kinetic energy
                        /// `1/2 V . (l, p)` from its own twist and momentum.
                    },
                    body: lag,
                },
                momenta: Function {
                    notes: quote! {
                        /// Generalized momenta dL/dqd, in coordinate order: the frames'
                        /// momenta carried back to the root.
                    },
                    body: mom,
                },
                mass_matrix: Function {
                    notes: quote! {
                        /// Mass matrix M (eq. 15) from the composite inertias, symmetric; rows and
                        /// columns in coordinate order.
                    },
                    body: mass,
                },
                forcing: Function {
                    notes: quote! {
                        /// The Euler-Lagrange terms other than M qdd and Q (eqs. 15-16), so
                        /// that `M qdd = forcing + Q`: the frames' inertial wrenches at
                        /// `qdd = 0` carried back to the coordinates, negated.
                    },
                    body: forcing,
                },
                generalized_forces: Function {
                    notes: quote! {
                        /// Generalized forces Q (eq. 16) of every applied force, carried back
                        /// to the coordinates as wrenches.
                    },
                    body: gf,
                },
                equations_of_motion,
                joint_torques: Function {
                    notes: quote! {
                        /// The torque (force, for a sliding input) each input's motor supplies
                        /// to follow the prescribed motion, in input order: the wrench its
                        /// joint transmits, projected on the joint's axis, less the applied
                        /// forces' load (docs/model.md 4b, 12).
                    },
                    body: tau,
                },
                observe: obs,
            },
        )
    }
}
