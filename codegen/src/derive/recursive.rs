//! The recursive route (docs/model.md 12): the equations of motion as a
//! straight-line program over the frame tree instead of one closed-form
//! Lagrangian.
//!
//! Each frame's rotation, velocity and acceleration is a named quantity
//! written in terms of its parent's and its own joint, never expanded in the
//! angles above it; each body's equation is the Euler-Poincare (Kirchhoff)
//! form of its own term of the Lagrangian in its own twist; the wrenches and
//! the composite inertias are carried back down the tree to the
//! coordinates. Symbolica does the algebra of each step (products with
//! known zeros dropped, the Hessian of each Lagrangian term in its twist);
//! [`Program`] keeps every step as one named binding.
//!
//! The route takes specs whose coordinates move the root frame only (the
//! floating or planar base of every robot here); the inputs may drive any
//! frame. Anything else is refused with an error that names what it cannot
//! take, and the spec can ask for the closed-form route instead.

use std::collections::HashSet;

use boxfish_model_spec::{Axis, ENERGY_OUTPUT, Spec};
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::symbol;

use crate::derive::algebra::{
    Mat3, Vec3, add, cross, dot, identity, mat_mul, mat_vec, sub, transpose, vector, zero, zeros,
};
use crate::derive::body_energy::rotational_energy;
use crate::derive::composite::{
    Composite, Inertia6, add6, assemble, bind_composite, mul6, rigid_part, rotate_composite,
    sum_composites, to_parent, twist_of, zero6,
};
use crate::derive::laws::{ParsedLaw, argument_bindings, inline_definitions};
use crate::derive::program::symbols_of;
pub use crate::derive::program::{Item, Program};
use crate::derive::symbols::Symbols;

/// The twist symbols a Lagrangian term is written in: the fluid-energy
/// laws' built-ins (docs/model.md 3d), angular first.
fn twist_symbols() -> [Symbol; 6] {
    ["w_x", "w_y", "w_z", "v_x", "v_y", "v_z"].map(|n| symbol!(n))
}

/// What the recursion knows of one frame before any evaluation: its local
/// rotation, offset and joint, all in terms of its own angles.
pub struct FrameData {
    /// `E`: maps this frame's coordinates to its parent's.
    pub local: Mat3,
    /// Origin in the parent's coordinates, and its time derivative.
    pub offset: Vec3,
    pub offset_rate: Vec3,
    /// Angular velocity of the frame relative to its parent, own axes.
    pub joint_omega: Vec3,
    /// The same angular velocity in the parent's axes.
    pub joint_omega_parent: Vec3,
    /// Inertia of the bodies in this frame, and of the water it carries
    /// (unscaled), from the Hessians of their Lagrangian terms.
    pub bodies: Option<Inertia6>,
    pub water: Option<Inertia6>,
}

/// The inertia of a Lagrangian term's expression in the twist symbols, or
/// why the recursive route cannot take it.
fn hessian(t: &Atom, what: &str, sym: &Symbols) -> Result<Inertia6, String> {
    let tw = twist_symbols();
    let mut h = zero6();
    for i in 0..6 {
        let d = t.derivative(tw[i]);
        for j in 0..6 {
            h[i][j] = d.derivative(tw[j]).expand();
        }
    }
    // The term must be 1/2 V^T H V with H free of the state.
    let mut quad = zero();
    for i in 0..6 {
        for j in 0..6 {
            quad += &h[i][j] * Atom::var(tw[i]) * Atom::var(tw[j]);
        }
    }
    let rest = (t - quad * Atom::num((1, 2))).expand();
    let mut state: HashSet<Symbol> = HashSet::new();
    for g in [&sym.q, &sym.qd, &sym.u, &sym.ud] {
        state.extend(g.iter().copied());
    }
    state.extend(tw);
    let mut read = HashSet::new();
    for row in &h {
        for e in row {
            symbols_of(e.as_view(), &mut read);
        }
    }
    if !rest.is_zero() || read.iter().any(|s| state.contains(s)) {
        return Err(format!(
            "the recursive route needs {what} to be a quadratic form of its frame's twist with coefficients free of the state, which it is not; set `[derivation] route = \"closed-form\"` in the spec"
        ));
    }
    Ok(h)
}

/// Elementary rotation written with the program's cosine and sine.
fn elementary(axis: Axis, c: &Atom, s: &Atom) -> Mat3 {
    let o = Atom::num(1);
    match axis {
        Axis::X => [
            [o, zero(), zero()],
            [zero(), c.clone(), -s],
            [zero(), s.clone(), c.clone()],
        ],
        Axis::Y => [
            [c.clone(), zero(), s.clone()],
            [zero(), o, zero()],
            [-s, zero(), c.clone()],
        ],
        Axis::Z => [
            [c.clone(), -s, zero()],
            [s.clone(), c.clone(), zero()],
            [zero(), zero(), o],
        ],
    }
}

fn unit(axis: Axis, rate: Atom) -> Vec3 {
    let mut e = zeros();
    e[axis.index()] = rate;
    e
}

/// The recursion over one spec's frame tree.
pub struct Recursion<'a> {
    pub spec: &'a Spec,
    pub sym: &'a Symbols,
    /// Cosine and sine symbols of each angle, and the angle.
    trig: Vec<(Symbol, Symbol, Symbol)>,
    pub frames: Vec<FrameData>,
    /// Children of each frame.
    children: Vec<Vec<usize>>,
    /// The potential V(q, u).
    potential: Atom,
    /// `fluid_energy_scale`, when the spec has one.
    pub scale: Option<Symbol>,
}

/// The state of every frame after the forward pass.
pub struct Motion {
    pub omega: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
}

/// The frames' accelerations (time derivatives of the twist components in
/// each frame's own axes).
pub struct Acceleration {
    pub alpha: Vec<Vec3>,
    pub a: Vec<Vec3>,
}

/// A wrench at a frame's origin in its own axes: moment `n`, force `f`.
#[derive(Clone)]
pub struct Wrench {
    pub n: Vec3,
    pub f: Vec3,
}

impl Wrench {
    fn zero() -> Wrench {
        Wrench {
            n: zeros(),
            f: zeros(),
        }
    }

    fn is_zero(&self) -> bool {
        self.n.iter().chain(&self.f).all(Atom::is_zero)
    }
}

/// Which inertia the inertial terms use.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Water {
    /// The bodies alone (the scale is 0).
    Off,
    /// Bodies plus the scale times the water.
    On,
}

/// Whether the recursive route can take the spec's frame tree: its
/// coordinates must move the root frame only.
pub fn supports(spec: &Spec) -> Result<(), String> {
    let coordinates: HashSet<&str> = spec.coordinates.iter().map(|c| c.name.as_str()).collect();
    for f in spec.frames.iter().skip(1) {
        let angle = f
            .rotations
            .iter()
            .find(|r| coordinates.contains(r.angle.as_str()));
        let offset = f
            .offset
            .iter()
            .find_map(|t| t.symbol.as_deref().filter(|s| coordinates.contains(s)));
        if let Some(c) = angle.map(|r| r.angle.as_str()).or(offset) {
            return Err(format!(
                "the recursive route needs the coordinates to move the root frame only, but coordinate `{c}` moves frame `{}`; set `[derivation] route = \"closed-form\"` in the spec",
                f.name
            ));
        }
    }
    if spec.frames.first().is_some_and(|f| f.parent.is_some()) {
        return Err("the first frame must hang from the earth".into());
    }
    Ok(())
}

impl<'a> Recursion<'a> {
    pub fn new(
        spec: &'a Spec,
        sym: &'a Symbols,
        potential: Atom,
        energy_laws: &[ParsedLaw],
    ) -> Result<Recursion<'a>, String> {
        supports(spec)?;
        let mut trig = Vec::new();
        let mut seen = HashSet::new();
        for f in &spec.frames {
            for r in &f.rotations {
                if seen.insert(r.angle.clone()) {
                    trig.push((
                        symbol!(format!("cos_{}", r.angle).as_str()),
                        symbol!(format!("sin_{}", r.angle).as_str()),
                        symbol!(r.angle.as_str()),
                    ));
                }
            }
        }
        let names: HashSet<&str> = spec
            .coordinates
            .iter()
            .chain(&spec.inputs)
            .map(|v| v.name.as_str())
            .chain(spec.parameters.iter().map(|p| p.name.as_str()))
            .collect();
        for (c, s, _) in &trig {
            for t in [c, s] {
                if names.contains(t.get_stripped_name()) {
                    return Err(format!(
                        "the recursive route names the cosine and sine of each angle `cos_ANGLE` and `sin_ANGLE`, and the spec declares `{}` itself: rename it",
                        t.get_stripped_name()
                    ));
                }
            }
        }
        let mut rec = Recursion {
            spec,
            sym,
            trig,
            frames: Vec::new(),
            children: vec![Vec::new(); spec.frames.len()],
            potential,
            scale: spec
                .fluid_energy_scale
                .as_ref()
                .map(|s| symbol!(s.as_str())),
        };
        for (k, f) in spec.frames.iter().enumerate() {
            if let Some(p) = f.parent {
                rec.children[p].push(k);
            }
            let cs = |angle: &str| {
                let (c, s, _) = rec
                    .trig
                    .iter()
                    .find(|(_, _, a)| a.get_stripped_name() == angle)
                    .expect("every angle has its trig symbols");
                (Atom::var(*c), Atom::var(*s))
            };
            let elems: Vec<Mat3> = f
                .rotations
                .iter()
                .map(|r| {
                    let (c, s) = cs(&r.angle);
                    elementary(r.axis, &c, &s)
                })
                .collect();
            let mut local = identity();
            for e in &elems {
                local = mat_mul(&local, e);
            }
            let rate = |angle: &str| sym.rate_of(spec, angle);
            // Own axes: sum_j (R_{j+1} ... R_k)^T e_j rate_j; the parent's:
            // sum_j (R_1 ... R_{j-1}) e_j rate_j.
            let mut joint_omega = zeros();
            let mut tail = identity();
            for (j, r) in f.rotations.iter().enumerate().rev() {
                let e = unit(r.axis, rate(&r.angle));
                joint_omega = add(&joint_omega, &mat_vec(&transpose(&tail), &e));
                tail = mat_mul(&elems[j], &tail);
            }
            let mut joint_omega_parent = zeros();
            let mut head = identity();
            for (j, r) in f.rotations.iter().enumerate() {
                let e = unit(r.axis, rate(&r.angle));
                joint_omega_parent = add(&joint_omega_parent, &mat_vec(&head, &e));
                head = mat_mul(&head, &elems[j]);
            }
            let joint_omega = joint_omega.map(|a| a.expand());
            let joint_omega_parent = joint_omega_parent.map(|a| a.expand());
            let offset = vector(&f.offset);
            let offset_rate = offset.clone().map(|a| rec.rate(&a, true));
            rec.frames.push(FrameData {
                local,
                offset,
                offset_rate,
                joint_omega,
                joint_omega_parent,
                bodies: None,
                water: None,
            });
        }
        // Each body's kinetic energy as a function of its frame's twist.
        let tw = twist_symbols().map(Atom::var);
        let (w, v) = (
            [tw[0].clone(), tw[1].clone(), tw[2].clone()],
            [tw[3].clone(), tw[4].clone(), tw[5].clone()],
        );
        for b in &spec.bodies {
            let m = Atom::var(symbol!(b.mass.as_str()));
            let c = vector(&b.center_of_mass);
            let vc = add(&v, &cross(&w, &c));
            let mut t = Atom::num((1, 2)) * m * dot(&vc, &vc);
            t += rotational_energy(b, &w);
            let h = hessian(&t, &format!("the kinetic energy of body `{}`", b.name), sym)?;
            add6(&mut rec.frames[b.frame].bodies, h);
        }
        for term in &spec.fluid_energies {
            let law = &energy_laws[term.law];
            let bindings = argument_bindings(law, &term.arguments);
            let t = inline_definitions(law, ENERGY_OUTPUT, &bindings).ok_or_else(|| {
                format!(
                    "fluid-energy law `{}` defines no `{ENERGY_OUTPUT}`",
                    law.name
                )
            })?;
            let h = hessian(&t, &format!("fluid-energy term `{}`", term.name), sym)?;
            add6(&mut rec.frames[term.frame].water, h);
        }
        Ok(rec)
    }

    /// The time derivative of an expression of the angles' cosines and sines,
    /// the coordinates, the inputs and their rates. With `accelerations`
    /// false the coordinates' accelerations are taken as zero (the
    /// right-hand side is what M qdd balances).
    fn rate(&self, e: &Atom, accelerations: bool) -> Atom {
        let sym = self.sym;
        let mut out = zero();
        let mut term = |x: Symbol, xd: Atom| {
            let d = e.derivative(x);
            if !d.is_zero() {
                out += d * xd;
            }
        };
        for (c, s, angle) in &self.trig {
            let rate = sym.rate_of(self.spec, angle.get_stripped_name());
            if rate.is_zero() {
                continue; // a fixed rotation's cosine and sine are constants
            }
            term(*c, -Atom::var(*s) * &rate);
            term(*s, Atom::var(*c) * rate);
        }
        for k in 0..sym.q.len() {
            term(sym.q[k], Atom::var(sym.qd[k]));
            term(
                sym.qd[k],
                if accelerations {
                    Atom::var(sym.qdd[k])
                } else {
                    zero()
                },
            );
        }
        for j in 0..sym.u.len() {
            term(sym.u[j], Atom::var(sym.ud[j]));
            term(sym.ud[j], Atom::var(sym.udd[j]));
        }
        out.expand()
    }

    /// Bind the cosine and sine of every angle (unused ones are pruned).
    pub fn trigonometry(&self, prog: &mut Program) {
        for (c, s, angle) in &self.trig {
            // Bound under their own symbols, which every expression here uses.
            prog.bind_as(*c, Atom::var(*angle).cos());
            prog.bind_as(*s, Atom::var(*angle).sin());
        }
    }

    fn frame_name(&self, f: usize) -> &str {
        &self.spec.frames[f].name
    }

    /// The local rotation of each frame, its compound entries bound.
    pub fn rotations(&self, prog: &mut Program) -> Vec<Mat3> {
        self.frames
            .iter()
            .enumerate()
            .map(|(k, fd)| {
                let name = format!("E_{}", self.frame_name(k));
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        prog.define(&format!("{name}_{i}{j}"), fd.local[i][j].clone())
                    })
                })
            })
            .collect()
    }

    /// Forward pass: each frame's angular velocity and origin velocity in
    /// its own axes, from its parent's (docs/model.md 12a).
    pub fn velocities(&self, prog: &mut Program, e: &[Mat3]) -> Motion {
        let mut omega: Vec<Vec3> = Vec::new();
        let mut velocity: Vec<Vec3> = Vec::new();
        for (k, (f, fd)) in self.spec.frames.iter().zip(&self.frames).enumerate() {
            let name = self.frame_name(k).to_string();
            let et = transpose(&e[k]);
            let (w, v) = match f.parent {
                None => (
                    prog.vector(&format!("omega_{name}"), fd.joint_omega.clone()),
                    prog.vector(&format!("v_{name}"), mat_vec(&et, &fd.offset_rate)),
                ),
                Some(p) => {
                    let w = add(&mat_vec(&et, &omega[p]), &fd.joint_omega);
                    let origin = add(
                        &add(&velocity[p], &cross(&omega[p], &fd.offset)),
                        &fd.offset_rate,
                    );
                    let origin = prog.vector(&format!("vo_{name}"), origin);
                    (
                        prog.vector(&format!("omega_{name}"), w),
                        prog.vector(&format!("v_{name}"), mat_vec(&et, &origin)),
                    )
                }
            };
            omega.push(w);
            velocity.push(v);
        }
        Motion { omega, velocity }
    }

    /// Forward pass of the accelerations: the time derivatives of each
    /// frame's twist components in its own axes. With `accelerations` false
    /// the coordinates' accelerations are zero.
    pub fn accelerations(
        &self,
        prog: &mut Program,
        e: &[Mat3],
        motion: &Motion,
        accelerations: bool,
    ) -> Acceleration {
        let mut alpha: Vec<Vec3> = Vec::new();
        let mut acc: Vec<Vec3> = Vec::new();
        for (k, (f, fd)) in self.spec.frames.iter().zip(&self.frames).enumerate() {
            let name = self.frame_name(k).to_string();
            let et = transpose(&e[k]);
            let joint_rate = fd.joint_omega.clone().map(|a| self.rate(&a, accelerations));
            let offset_acc = fd.offset_rate.clone().map(|a| self.rate(&a, accelerations));
            let spin = cross(&motion.omega[k], &fd.joint_omega);
            let (al, a) = match f.parent {
                // The root turns relative to the earth: its angular velocity is its joint's.
                None => (
                    joint_rate,
                    sub(
                        &mat_vec(&et, &offset_acc),
                        &cross(&fd.joint_omega, &motion.velocity[k]),
                    ),
                ),
                Some(p) => {
                    let al = add(&add(&mat_vec(&et, &alpha[p]), &spin), &joint_rate);
                    let origin = add(
                        &add(&acc[p], &cross(&alpha[p], &fd.offset)),
                        &add(&cross(&motion.omega[p], &fd.offset_rate), &offset_acc),
                    );
                    let origin = prog.vector(&format!("ao_{name}"), origin);
                    let a = sub(
                        &mat_vec(&et, &origin),
                        &cross(&fd.joint_omega, &motion.velocity[k]),
                    );
                    (al, a)
                }
            };
            alpha.push(prog.vector(&format!("alpha_{name}"), al));
            acc.push(prog.vector(&format!("a_{name}"), a));
        }
        Acceleration { alpha, a: acc }
    }

    /// The frame's inertia with or without the water.
    fn inertia(&self, k: usize, water: Water) -> Option<Inertia6> {
        let fd = &self.frames[k];
        let mut out = fd.bodies.clone();
        if water == Water::On
            && let Some(w) = &fd.water
        {
            let scale = self.scale.map_or(Atom::num(1), Atom::var);
            add6(
                &mut out,
                w.clone().map(|row| row.map(|x| (&scale * x).expand())),
            );
        }
        out
    }

    /// Each frame's momentum `(l, p) = dL/dV = I V` in its own axes, where
    /// it has inertia.
    pub fn momenta(
        &self,
        prog: &mut Program,
        motion: &Motion,
        water: Water,
    ) -> Vec<Option<Wrench>> {
        (0..self.frames.len())
            .map(|k| {
                let i6 = self.inertia(k, water)?;
                let name = self.frame_name(k).to_string();
                let twist = twist_of(&motion.omega[k], &motion.velocity[k]);
                let h = mul6(&i6, &twist);
                Some(Wrench {
                    n: prog.vector(
                        &format!("l_{name}"),
                        [h[0].clone(), h[1].clone(), h[2].clone()],
                    ),
                    f: prog.vector(
                        &format!("p_{name}"),
                        [h[3].clone(), h[4].clone(), h[5].clone()],
                    ),
                })
            })
            .collect()
    }

    /// Each frame's inertial wrench, the Euler-Poincare form of its
    /// Lagrangian terms (docs/model.md 12b): `n = I_w Vd + w x l + v x p`,
    /// `f = I_v Vd + w x p`, with `(l, p)` its momentum.
    pub fn inertial_wrenches(
        &self,
        motion: &Motion,
        acc: &Acceleration,
        momenta: &[Option<Wrench>],
        water: Water,
    ) -> Vec<Wrench> {
        (0..self.frames.len())
            .map(|k| {
                let (Some(i6), Some(h)) = (self.inertia(k, water), &momenta[k]) else {
                    return Wrench::zero();
                };
                let hd = mul6(&i6, &twist_of(&acc.alpha[k], &acc.a[k]));
                let (w, v) = (&motion.omega[k], &motion.velocity[k]);
                let n = add(
                    &add(
                        &[hd[0].clone(), hd[1].clone(), hd[2].clone()],
                        &cross(w, &h.n),
                    ),
                    &cross(v, &h.f),
                );
                let f = add(
                    &[hd[3].clone(), hd[4].clone(), hd[5].clone()],
                    &cross(w, &h.f),
                );
                Wrench { n, f }
            })
            .collect()
    }

    /// Backward pass: each frame's own wrench plus its children's, carried
    /// to its origin and axes (`f_p = E f`, `n_p = E n + d x f_p`). The
    /// result at a frame is what its joint transmits to its subtree.
    pub fn carry(
        &self,
        prog: &mut Program,
        e: &[Mat3],
        own: Vec<Wrench>,
        prefix: &str,
    ) -> Vec<Wrench> {
        let mut total: Vec<Option<Wrench>> = vec![None; self.frames.len()];
        for k in (0..self.frames.len()).rev() {
            let mut w = own[k].clone();
            for &c in &self.children[k] {
                let wc = total[c].as_ref().expect("children come after their parent");
                if wc.is_zero() {
                    continue;
                }
                let f = mat_vec(&e[c], &wc.f);
                let f = prog.vector(
                    &format!("{prefix}f_{}_{}", self.frame_name(c), "in_parent"),
                    f,
                );
                let n = add(&mat_vec(&e[c], &wc.n), &cross(&self.frames[c].offset, &f));
                w = Wrench {
                    n: add(&w.n, &n),
                    f: add(&w.f, &f),
                };
            }
            let name = self.frame_name(k).to_string();
            total[k] = Some(Wrench {
                n: prog.vector(&format!("{prefix}n_{name}"), w.n),
                f: prog.vector(&format!("{prefix}f_{name}"), w.f),
            });
        }
        total.into_iter().map(|w| w.expect("every frame")).collect()
    }

    /// The root's motion subspace in the earth's axes at its origin: the
    /// twist `(omega, v)` per unit rate of each coordinate.
    fn root_subspace(&self) -> Vec<[Atom; 6]> {
        let fd = &self.frames[0];
        self.sym
            .qd
            .iter()
            .map(|x| {
                let w = fd
                    .joint_omega_parent
                    .clone()
                    .map(|a| a.derivative(*x).expand());
                let v = fd.offset_rate.clone().map(|a| a.derivative(*x).expand());
                twist_of(&w, &v)
            })
            .collect()
    }

    /// The generalized forces of the coordinates from the root's wrench:
    /// `S_k . (E n, E f)` (the root's wrench in the earth's axes).
    pub fn coordinate_forces(
        &self,
        prog: &mut Program,
        e: &[Mat3],
        root: &Wrench,
        prefix: &str,
    ) -> Vec<Atom> {
        let n = prog.vector(&format!("{prefix}n_earth"), mat_vec(&e[0], &root.n));
        let f = prog.vector(&format!("{prefix}f_earth"), mat_vec(&e[0], &root.f));
        let w = twist_of(&n, &f);
        self.root_subspace()
            .iter()
            .map(|s| (0..6).fold(zero(), |acc, i| acc + &s[i] * &w[i]).expand())
            .collect()
    }

    /// The generalized force of each input: `S_j . W` over the frames the
    /// input moves, with each frame's joint twist per unit input rate.
    pub fn input_forces(&self, wrenches: &[Wrench]) -> Vec<Atom> {
        self.sym
            .ud
            .iter()
            .map(|x| {
                let mut out = zero();
                for (k, fd) in self.frames.iter().enumerate() {
                    let w = fd.joint_omega.clone().map(|a| a.derivative(*x));
                    let v = mat_vec(
                        &transpose(&fd.local),
                        &fd.offset_rate.clone().map(|a| a.derivative(*x)),
                    );
                    out += dot(&w, &wrenches[k].n) + dot(&v, &wrenches[k].f);
                }
                out.expand()
            })
            .collect()
    }

    /// dV/dq and dV/du.
    pub fn potential_gradient(&self) -> (Vec<Atom>, Vec<Atom>) {
        let d = |x: &Symbol| self.potential.derivative(*x).expand();
        (
            self.sym.q.iter().map(d).collect(),
            self.sym.u.iter().map(d).collect(),
        )
    }

    pub fn potential(&self) -> &Atom {
        &self.potential
    }

    /// Composite inertias carried down the tree (docs/model.md 12c), then
    /// the mass matrix `M = S^T I_c S` at the root, in the earth's axes.
    /// Rows in coordinate order; only the upper triangle is meaningful.
    pub fn mass_matrix(&self, prog: &mut Program, e: &[Mat3], water: Water) -> Vec<Vec<Atom>> {
        let nf = self.frames.len();
        let mut comp: Vec<Option<Composite>> = (0..nf).map(|_| None).collect();
        for k in (0..nf).rev() {
            let mut c = match self.frames[k].bodies.clone() {
                Some(i6) => rigid_part(&i6),
                None => Composite {
                    mass: zero(),
                    moment: zeros(),
                    rotational: [zeros(), zeros(), zeros()],
                    water: None,
                },
            };
            if water == Water::On
                && let Some(w) = &self.frames[k].water
            {
                let scale = self.scale.map_or(Atom::num(1), Atom::var);
                let scaled: Inertia6 = w.clone().map(|row| row.map(|x| (&scale * x).expand()));
                let mut total = c.water.take();
                add6(&mut total, scaled);
                c.water = total;
            }
            for &ch in &self.children[k] {
                let child = comp[ch].take().expect("children come after their parent");
                let moved = to_parent(
                    prog,
                    &e[ch],
                    &self.frames[ch].offset,
                    child,
                    self.frame_name(ch),
                );
                c = sum_composites(c, moved);
            }
            let name = self.frame_name(k).to_string();
            comp[k] = Some(bind_composite(prog, c, &format!("c_{name}")));
        }
        let root = comp[0].take().expect("the root");
        let root = rotate_composite(prog, &e[0], root, "c_earth");
        let i6 = assemble(&root);
        let s = self.root_subspace();
        let n = s.len();
        // I_c S_l, one column per coordinate.
        let cols: Vec<[Atom; 6]> = s
            .iter()
            .enumerate()
            .map(|(l, sl)| {
                let col = mul6(&i6, sl);
                let name = format!("ics_{}", self.sym.q[l].get_stripped_name());
                std::array::from_fn(|i| prog.define(&format!("{name}_{i}"), col[i].clone()))
            })
            .collect();
        (0..n)
            .map(|k| {
                (0..n)
                    .map(|l| {
                        (0..6)
                            .fold(zero(), |acc, i| acc + &s[k][i] * &cols[l][i])
                            .expand()
                    })
                    .collect()
            })
            .collect()
    }
}
