//! The closed-form route: from the spec's frames and bodies to the Lagrangian, the mass
//! matrix, the rest of the Euler-Lagrange equations, and the kinematics every
//! applied force needs. All algebra is Symbolica's.

use boxfish_model_spec::{Axis, ENERGY_OUTPUT, FluidEnergy, Spec};

use crate::derive::body_energy::rotational_energy;

use crate::derive::symbols::Symbols;

use crate::derive::algebra::{
    Mat3, Vec3, add, dot, identity, mat_mul, mat_vec, transpose, vector, zero,
};
use crate::derive::laws::{ParsedLaw, argument_bindings, inline_definitions};
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::symbol;

/// Elementary rotation by `angle` about `axis` (right-hand rule).
fn elementary(axis: Axis, angle: &Atom) -> Mat3 {
    let (c, s) = (angle.cos(), angle.sin());
    let o = Atom::num(1);
    let z = zero;
    match axis {
        Axis::X => [[o, z(), z()], [z(), c.clone(), -&s], [z(), s, c]],
        Axis::Y => [[c.clone(), z(), s.clone()], [z(), o, z()], [-&s, z(), c]],
        Axis::Z => [[c.clone(), -&s, z()], [s, c, z()], [z(), z(), o]],
    }
}

/// Kinematics of one frame, all as functions of (q, qd, u, ud).
pub struct FrameKinematics {
    /// Maps this frame's coordinates to the earth's.
    pub rotation: Mat3,
    /// Origin in earth coordinates.
    pub origin: Vec3,
    /// Angular velocity in this frame's own coordinates.
    pub omega: Vec3,
    /// Angular velocity due to this frame's own joint rates, own coordinates.
    pub joint_omega: Vec3,
}

/// Kinematics of a point fixed in a frame.
pub struct PointKinematics {
    pub position: Vec3,
    /// Velocity in earth coordinates.
    pub velocity: Vec3,
    /// d position / d q_k, one vector per coordinate.
    pub jacobian: Vec<Vec3>,
    /// d position / d u_j, one vector per input.
    pub input_jacobian: Vec<Vec3>,
}

pub struct Kinematics {
    pub frames: Vec<FrameKinematics>,
}

impl Kinematics {
    pub fn new(spec: &Spec, sym: &Symbols) -> Kinematics {
        let rate_of = |angle: &str| sym.rate_of(spec, angle);
        let mut frames: Vec<FrameKinematics> = Vec::new();
        for f in &spec.frames {
            // R = R_1 R_2 ... R_k, and the joint part of omega in own coordinates:
            // sum_j (R_{j+1} ... R_k)^T e_j * rate_j.
            let elems: Vec<Mat3> = f
                .rotations
                .iter()
                .map(|r| elementary(r.axis, &Atom::var(symbol!(r.angle.as_str()))))
                .collect();
            let mut local = identity();
            for e in &elems {
                local = mat_mul(&local, e);
            }
            let mut joint_omega: Vec3 = [zero(), zero(), zero()];
            let mut tail = identity(); // R_{j+1} ... R_k, built from the end
            for (j, r) in f.rotations.iter().enumerate().rev() {
                let mut e = [zero(), zero(), zero()];
                e[r.axis.index()] = rate_of(&r.angle);
                joint_omega = add(&joint_omega, &mat_vec(&transpose(&tail), &e));
                tail = mat_mul(&elems[j], &tail);
            }
            let offset = vector(&f.offset);
            let (rotation, origin, omega) = match f.parent {
                None => (local.clone(), offset, joint_omega.clone()),
                Some(p) => {
                    let parent = &frames[p];
                    let rotation = mat_mul(&parent.rotation, &local);
                    let origin = add(&mat_vec(&parent.rotation, &offset), &parent.origin);
                    let omega = add(&mat_vec(&transpose(&local), &parent.omega), &joint_omega);
                    (rotation, origin, omega)
                }
            };
            frames.push(FrameKinematics {
                rotation,
                origin,
                omega,
                joint_omega,
            });
        }
        Kinematics { frames }
    }

    pub fn point(&self, sym: &Symbols, frame: usize, point: &Vec3) -> PointKinematics {
        let f = &self.frames[frame];
        let position = add(&mat_vec(&f.rotation, point), &f.origin);
        let velocity = std::array::from_fn(|i| sym.time_derivative(&position[i]));
        let jacobian = sym
            .q
            .iter()
            .map(|x| std::array::from_fn(|i| position[i].derivative(*x)))
            .collect();
        let input_jacobian = sym
            .u
            .iter()
            .map(|x| std::array::from_fn(|i| position[i].derivative(*x)))
            .collect();
        PointKinematics {
            position,
            velocity,
            jacobian,
            input_jacobian,
        }
    }
}

/// The symbolic equations of motion `M(q,u) qdd = forcing(q,qd,u,ud,udd) + Q`.
pub struct Equations {
    pub lagrangian: Atom,
    /// dL/dqd_k.
    pub momenta: Vec<Atom>,
    /// d2L / dqd_k dqd_l.
    pub mass_matrix: Vec<Vec<Atom>>,
    /// dL/dq_k - sum_l d2L/dqd_k dq_l qd_l - sum_j (d2L/dqd_k du_j ud_j + d2L/dqd_k dud_j udd_j).
    pub forcing: Vec<Atom>,
    /// The Euler-Lagrange expression of each input: the joint torque less the
    /// applied forces' load, `tau_j + Q_uj = d/dt(dL/dud_j) - dL/du_j` with
    /// the time derivative expanded by the chain rule,
    /// `sum_k (d2L/dud_j dqd_k qdd_k + d2L/dud_j dq_k qd_k) + sum_i (d2L/dud_j du_i ud_i + d2L/dud_j dud_i udd_i) - dL/du_j`.
    pub torques: Vec<Atom>,
    /// The bodies' share of M and the forcing, kept when the water is
    /// scaled by a parameter (docs/model.md 3d), so that the fused
    /// evaluation can leave the water out while the scale is 0.
    pub split: Option<Split>,
}

/// M and the forcing are `bodies + scale * water`: the scale and the bodies'
/// share.
pub struct Split {
    /// The spec's `fluid_energy_scale` parameter.
    pub scale: Symbol,
    pub bodies_mass_matrix: Vec<Vec<Atom>>,
    pub bodies_forcing: Vec<Atom>,
}

/// One fluid-energy term (docs/model.md 3d) as a function of (q, qd, u, ud):
/// its law's `T` with the arguments bound and the built-ins replaced by the
/// frame's origin velocity and angular velocity, both in the frame's axes.
pub fn fluid_energy(
    sym: &Symbols,
    kin: &Kinematics,
    term: &FluidEnergy,
    law: &ParsedLaw,
) -> Result<Atom, String> {
    let bindings = argument_bindings(law, &term.arguments);
    let mut t = inline_definitions(law, ENERGY_OUTPUT, &bindings).ok_or_else(|| {
        format!(
            "fluid-energy law `{}` defines no `{ENERGY_OUTPUT}`",
            law.name
        )
    })?;
    let f = &kin.frames[term.frame];
    let velocity: Vec3 = std::array::from_fn(|i| sym.time_derivative(&f.origin[i]));
    let v = mat_vec(&transpose(&f.rotation), &velocity);
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        t = t
            .replace(Atom::var(symbol!(format!("v_{axis}").as_str())))
            .with(v[k].clone())
            .replace(Atom::var(symbol!(format!("w_{axis}").as_str())))
            .with(f.omega[k].clone());
    }
    Ok(t)
}

/// Eq. 14: the kinetic energy of every body, less the potential.
pub fn lagrangian(spec: &Spec, sym: &Symbols, kin: &Kinematics, potential: Atom) -> Atom {
    let half = Atom::num((1, 2));
    let mut l = -potential;
    for b in &spec.bodies {
        let m = Atom::var(symbol!(b.mass.as_str()));
        let cm = kin.point(sym, b.frame, &vector(&b.center_of_mass));
        let omega = &kin.frames[b.frame].omega;
        l = l + &half * m * dot(&cm.velocity, &cm.velocity) + rotational_energy(b, omega);
    }
    l
}

/// The Euler-Lagrange terms of one Lagrangian.
struct Terms {
    momenta: Vec<Atom>,
    mass_matrix: Vec<Vec<Atom>>,
    forcing: Vec<Atom>,
    torques: Vec<Atom>,
}

/// The Euler-Lagrange terms of one Lagrangian: momenta, mass matrix,
/// forcing and the inputs' torque terms, each passed through `normal` (a
/// normal form, or nothing).
fn euler_lagrange(sym: &Symbols, lagrangian: &Atom, normal: impl Fn(&Atom) -> Atom) -> Terms {
    let momenta: Vec<Atom> = sym
        .qd
        .iter()
        .map(|x| normal(&lagrangian.derivative(*x)))
        .collect();
    let mass_matrix: Vec<Vec<Atom>> = momenta
        .iter()
        .map(|p| sym.qd.iter().map(|x| normal(&p.derivative(*x))).collect())
        .collect();
    let mut forcing = Vec::with_capacity(sym.q.len());
    for (k, p) in momenta.iter().enumerate() {
        let mut f = lagrangian.derivative(sym.q[k]);
        for (x, xd) in sym.q.iter().zip(&sym.qd) {
            f -= p.derivative(*x) * Atom::var(*xd);
        }
        for ((x, xd), xdd) in sym.u.iter().zip(&sym.ud).zip(&sym.udd) {
            f = f - p.derivative(*x) * Atom::var(*xd) - p.derivative(*xd) * Atom::var(*xdd);
        }
        forcing.push(normal(&f));
    }
    // d/dt(dL/dud_j) by the chain rule, less dL/du_j.
    let mut torques = Vec::with_capacity(sym.u.len());
    for (j, ud) in sym.ud.iter().enumerate() {
        let p = lagrangian.derivative(*ud);
        let mut t = -lagrangian.derivative(sym.u[j]);
        for ((x, xd), xdd) in sym
            .q
            .iter()
            .zip(&sym.qd)
            .zip(&sym.qdd)
            .chain(sym.u.iter().zip(&sym.ud).zip(&sym.udd))
        {
            t = t + p.derivative(*xd) * Atom::var(*xdd) + p.derivative(*x) * Atom::var(*xd);
        }
        torques.push(normal(&t));
    }
    Terms {
        momenta,
        mass_matrix,
        forcing,
        torques,
    }
}

impl Equations {
    /// The equations of `L = bodies + scale * water`, where `water` is the
    /// sum of the fluid-energy terms and `scale` the spec's
    /// `fluid_energy_scale` (1 when it has none). The bodies' terms are
    /// brought to the trigonometric normal form (in it the Horner optimizer
    /// finds the most sharing). The water's are not: their velocities are
    /// rotated into the frames' own axes, and expanding those products
    /// multiplies the size of the equations more than tenfold, while the
    /// factored derivatives share their rotations and velocities through the
    /// optimizer's subexpression elimination.
    pub fn derive(sym: &Symbols, bodies: Atom, water: Atom, scale: Option<Symbol>) -> Equations {
        let t = euler_lagrange(sym, &bodies, trig_reduce);
        if water.is_zero() {
            return Equations {
                lagrangian: bodies,
                momenta: t.momenta,
                mass_matrix: t.mass_matrix,
                forcing: t.forcing,
                torques: t.torques,
                split: None,
            };
        }
        let w = euler_lagrange(sym, &water, Atom::clone);
        let k = scale.map_or(Atom::num(1), Atom::var);
        let total = |a: &Atom, b: &Atom| a + &k * b;
        let totals = |a: &[Atom], b: &[Atom]| -> Vec<Atom> {
            a.iter().zip(b).map(|(a, b)| total(a, b)).collect()
        };
        let mass_matrix = t
            .mass_matrix
            .iter()
            .zip(&w.mass_matrix)
            .map(|(a, b)| totals(a, b))
            .collect();
        Equations {
            lagrangian: &bodies + &k * &water,
            momenta: totals(&t.momenta, &w.momenta),
            mass_matrix,
            forcing: totals(&t.forcing, &w.forcing),
            torques: totals(&t.torques, &w.torques),
            split: scale.map(|scale| Split {
                scale,
                bodies_mass_matrix: t.mass_matrix,
                bodies_forcing: t.forcing,
            }),
        }
    }
}

/// The sum of the fluid-energy terms (docs/model.md 3d) and the symbol of
/// the spec's `fluid_energy_scale` parameter, if it has one.
pub fn water_lagrangian(spec: &Spec, fluid: &[Atom]) -> (Atom, Option<Symbol>) {
    let mut sum = Atom::num(0);
    for t in fluid {
        sum += t;
    }
    let scale = spec
        .fluid_energy_scale
        .as_ref()
        .map(|s| symbol!(s.as_str()));
    (sum, scale)
}

/// Brings a polynomial in sines and cosines to a normal form: every
/// `sin(x)^k` with k >= 2 is rewritten through sin^2 = 1 - cos^2 and the
/// result expanded, until nothing changes. Two expressions equal as
/// trigonometric polynomials of independent angles then print the same, and
/// terms such as `m*(sin(psi)^2 + cos(psi)^2)` collapse to `m`.
pub fn trig_reduce(expr: &Atom) -> Atom {
    let mut cur = expr.expand();
    for _ in 0..16 {
        let mut next = cur.clone();
        for k in (2..=12).rev() {
            let pattern = symbolica::parse!(format!("sin(x_)^{k}"));
            let rhs = symbolica::parse!(format!("sin(x_)^{}*(1-cos(x_)^2)", k - 2));
            next = next.replace(pattern).with(rhs);
        }
        let next = next.expand();
        if next == cur {
            return cur;
        }
        cur = next;
    }
    cur
}

/// The mass matrix of the bodies alone and of each fluid-energy term
/// switched on, at the spec's default state (every coordinate, input and
/// rate zero, every parameter at its default, the scale at 1), checked for
/// positive definiteness term by term in the spec's order: the first term
/// after which `M` is no longer positive definite is reported with its
/// place in the spec.
pub fn check_definite(
    spec: &Spec,
    sym: &Symbols,
    mass_matrix: &[Vec<Atom>],
    fluid: &[Atom],
) -> Result<(), boxfish_model_spec::SpecError> {
    let mut values: ahash::HashMap<Atom, f64> = ahash::HashMap::default();
    for s in sym.q.iter().chain(&sym.qd).chain(&sym.u).chain(&sym.ud) {
        values.insert(Atom::var(*s), 0.0);
    }
    for (s, p) in sym.params.iter().zip(&spec.parameters) {
        values.insert(Atom::var(*s), p.value);
    }
    for (c, v) in boxfish_model_spec::CONSTANTS {
        values.insert(Atom::var(symbol!(*c)), *v);
    }
    if let Some(scale) = &spec.fluid_energy_scale {
        // The bodies alone first.
        values.insert(Atom::var(symbol!(scale.as_str())), 0.0);
    }
    let n = sym.q.len();
    let numeric = |e: &Atom| -> f64 { e.evaluate(&values).unwrap_or(f64::NAN) };
    let mut m = nalgebra::DMatrix::from_fn(n, n, |i, j| numeric(&mass_matrix[i][j]));
    for (term, t) in spec.fluid_energies.iter().zip(fluid) {
        let p: Vec<Atom> = sym.qd.iter().map(|x| t.derivative(*x)).collect();
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] += numeric(&p[i].derivative(sym.qd[j]));
            }
        }
        let definite = m.iter().all(|x| x.is_finite()) && m.clone().cholesky().is_some();
        if !definite {
            return Err(spec
                .error(
                    term.span.clone(),
                    &term.field,
                    format!(
                        "with fluid-energy term `{}` switched on, the mass matrix is not positive definite at the default state",
                        term.name
                    ),
                )
                .with_help("a kinetic energy must be a positive definite quadratic form of the velocities: check the signs and sizes of its coefficients"));
        }
    }
    Ok(())
}
