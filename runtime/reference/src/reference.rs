//! The independent numeric reference the generated equations are checked against.
//!
//! `boxfish-codegen` derives the equations of motion symbolically at build time.
//! A bug in that pipeline (a sign in a rotation, a dropped term of the total time
//! derivative, a misread spec) would be reproduced faithfully by every test that
//! only runs the generated code. This module therefore rebuilds the same
//! Lagrangian (docs/model.md section 4) *numerically*, straight from the parsed
//! [`Spec`], and takes every derivative by forward-mode automatic differentiation
//! (`num-dual`). It shares nothing with the generator except the spec itself:
//! no generated code, no symbolic algebra, no finite differences.
//!
//! The applied forces of any spec are evaluated from the spec's force laws
//! ([`Reference::applied_forces`]): the reference parses each law's
//! expressions into a tree of its own ([`expr`], a numeric evaluator, no
//! algebra), binds the kinematic built-ins from its own kinematics, and takes
//! `Q_k = F . d r / d q_k` with its own point Jacobians. That checks how the
//! generator binds, simplifies and projects a law, not the law itself; the
//! fluid forces of the boxfish are therefore also written a second time, by
//! hand, from docs/model.md section 3 ([`Reference::boxfish_forces`]): they
//! double-check the force-law text of the boxfish spec.
//!
//! Everything here favours being obviously right over being fast: the
//! kinematics are one generic function evaluated with plain `f64` for values
//! and with dual numbers for derivatives, so there is a single code path to
//! review.

pub mod expr;

use boxfish_model_spec::{Axis, KINEMATIC_BUILTINS, Spec, Term};
use nalgebra::{DMatrix, DVector, Matrix3, U3, Vector3};
use num_dual::{Dual2DVec64, DualDVec64, DualNum, hessian, jacobian};

/// What a spec symbol stands for, resolved once so that evaluation never
/// looks names up.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Symbol {
    Coordinate(usize),
    Input(usize),
    Parameter(usize),
}

/// A resolved [`Term`]: `coefficient * symbol`, or the plain number
/// `coefficient` when `symbol` is `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scaled {
    coefficient: f64,
    symbol: Option<Symbol>,
}

/// A resolved [`boxfish_model_spec::Frame`].
#[derive(Debug, Clone)]
struct FrameDef {
    parent: Option<usize>,
    offset: [Scaled; 3],
    rotations: Vec<(Axis, Symbol)>,
}

/// A resolved [`boxfish_model_spec::Body`]: parameter indices for mass and
/// inertia, so that [`Reference::set_parameter`] takes effect everywhere.
#[derive(Debug, Clone)]
struct BodyDef {
    frame: usize,
    mass: usize,
    inertia: [usize; 3],
    center_of_mass: [Scaled; 3],
}

/// The numeric Euler-Lagrange reference for one spec and one set of
/// parameter values.
#[derive(Debug, Clone)]
pub struct Reference {
    spec: Spec,
    /// Parameter values in SI, in the spec's order.
    values: Vec<f64>,
    frames: Vec<FrameDef>,
    bodies: Vec<BodyDef>,
    laws: Vec<LawProgram>,
    forces: Vec<ForceDef>,
    energies: Vec<EnergyDef>,
    /// The parameter that multiplies every fluid-energy term, if any.
    energy_scale: Option<usize>,
}

/// Where a fluid-energy law reads its frame's motion: the origin velocity
/// and the angular velocity, both in the frame's axes.
const ENERGY_SLOTS: [&str; 6] = ["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"];

/// A resolved [`boxfish_model_spec::FluidEnergy`] with its law parsed for
/// evaluation. Its value table holds, in this order: the frame's motion
/// ([`ENERGY_SLOTS`]), the arguments, the model parameters, and one slot per
/// definition.
#[derive(Debug, Clone)]
struct EnergyDef {
    frame: usize,
    arguments: Vec<Argument>,
    definitions: Vec<expr::Expr>,
    /// Slot of the energy `T`.
    energy: usize,
}

/// Where a law reads a kinematic built-in: `v`, `vj`, `vp` (three
/// components each, the application frame's axes), the joint angle, the
/// joint rate. Slot `i` of a law's value table holds built-in `BUILTINS[i]`.
const BUILTINS: [&str; 11] = [
    "v_x",
    "v_y",
    "v_z",
    "vj_x",
    "vj_y",
    "vj_z",
    "vp_x",
    "vp_y",
    "vp_z",
    "joint_angle",
    "joint_rate",
];

/// Slots of `joint_angle` and `joint_rate`.
const JOINT_SLOTS: [usize; 2] = [9, 10];

/// A force law parsed for evaluation. Its value table holds, in this order:
/// the built-ins ([`BUILTINS`]), the arguments, the model parameters, and
/// one slot per definition, filled in the order of the definitions.
#[derive(Debug, Clone)]
struct LawProgram {
    name: String,
    n_arguments: usize,
    definitions: Vec<expr::Expr>,
    /// Slot of each observed name.
    observed: Vec<(String, usize)>,
    /// Slots of `F_x`, `F_y`, `F_z`.
    force: [usize; 3],
    /// Whether the law reads `joint_angle` or `joint_rate`.
    uses_joint: bool,
}

/// The value an applied force gives a law argument.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Argument {
    Number(f64),
    Parameter(usize),
}

/// A resolved [`boxfish_model_spec::Force`].
#[derive(Debug, Clone)]
struct ForceDef {
    name: String,
    frame: usize,
    point: [Scaled; 3],
    /// Index into the spec's selectors, when a selector picks the law.
    selector: Option<usize>,
    /// Indices into `Reference::laws`: one law, or the selector's options.
    laws: Vec<usize>,
    /// In the order of the law's arguments (the options share them).
    arguments: Vec<Argument>,
}

/// The kinematics a force law reads, at a force's point, in its frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Builtins {
    /// Velocity of the point relative to still water.
    pub v: [f64; 3],
    /// The part of `v` due to the frame's own joint angles: `sum_j (d r /
    /// d a_j) da_j/dt` over the distinct angles of the frame's rotations.
    pub vj: [f64; 3],
    /// Velocity of the parent frame's origin (zero for a child of the earth).
    pub vp: [f64; 3],
    /// The frame's joint angle and rate, when it has exactly one rotation.
    pub joint: Option<(f64, f64)>,
}

impl Builtins {
    /// The value table's first slots, in the order of [`BUILTINS`] (NaN for
    /// a joint the frame does not have).
    fn slots(&self) -> [f64; 11] {
        let (a, r) = self.joint.unwrap_or((f64::NAN, f64::NAN));
        [
            self.v[0], self.v[1], self.v[2], self.vj[0], self.vj[1], self.vj[2], self.vp[0],
            self.vp[1], self.vp[2], a, r,
        ]
    }
}

/// One applied force of the spec, evaluated from its law.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedForce {
    /// The force's name (`L`, `body`, ...).
    pub name: String,
    /// The law that gave it (the chosen option of its selector).
    pub law: String,
    /// The force in its frame's axes (`F_x, F_y, F_z` of the law).
    pub force_local: [f64; 3],
    /// The force in earth coordinates.
    pub force: [f64; 3],
    /// Point of application, earth coordinates.
    pub position: [f64; 3],
    /// Velocity of that point, earth coordinates.
    pub velocity: [f64; 3],
    /// The law's observed names with their values.
    pub observed: Vec<(String, f64)>,
    /// What the law read.
    pub builtins: Builtins,
}

/// Every applied force of the spec and their generalized forces.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedForces {
    /// `Q_k = sum_forces F . d r / d q_k`.
    pub q_forces: DVector<f64>,
    /// The load on the inputs, `Q_uj = sum_forces F . d r / d u_j`.
    pub input_forces: DVector<f64>,
    /// In the spec's order.
    pub forces: Vec<AppliedForce>,
}

/// A frame's pose and motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameMotion {
    /// Frame coordinates to earth coordinates.
    pub rotation: Matrix3<f64>,
    /// Origin, earth coordinates.
    pub origin: [f64; 3],
    /// Velocity of the origin in the frame's own axes.
    pub velocity_local: [f64; 3],
    /// Angular velocity in the frame's own axes.
    pub omega: [f64; 3],
}

/// Which fin force law of docs/model.md section 3 to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinLaw {
    /// docs/model.md 3a: flat plate in the flow seen by the fin, four-quadrant AoA.
    QuasiSteady,
    /// docs/model.md 3b: the paper's eqs. 6-10 as printed.
    Paper,
    /// docs/model.md 3d: no circulatory force; the flow angle and speed are
    /// those of [`FinLaw::QuasiSteady`].
    None,
}

/// Which trailing-edge wake force of docs/model.md 3d to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WakeLaw {
    None,
    /// `F = m'_TE V_n (1/2 V_n tau - V_t n)` at each fin's trailing edge.
    Lighthill,
}

/// One fin's force and the kinematics it was computed from, all in earth
/// coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinForce {
    /// Angle of attack (rad).
    pub alpha: f64,
    /// The speed the law uses: `|c|` for [`FinLaw::QuasiSteady`], `|v_i|` for
    /// [`FinLaw::Paper`].
    pub speed: f64,
    /// Force on the fin at its centre of pressure (N, earth frame).
    pub force: [f64; 3],
    /// Centre of pressure (m, earth frame).
    pub position: [f64; 3],
    /// Full velocity of the centre of pressure (m/s, earth frame).
    pub velocity: [f64; 3],
}

/// The boxfish's fluid forces, hand-written from docs/model.md section 3.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxfishForces {
    /// Generalized forces `Q_k = sum_j F_j . d r_j / d q_k` (fins and body drag).
    pub q_forces: DVector<f64>,
    /// Left pectoral, right pectoral, tail.
    pub fins: [FinForce; 3],
    /// Body drag at the body C.M. (N, earth frame).
    pub body_drag: [f64; 3],
    /// Wake force at each fin's trailing edge (N, earth frame), fins in the
    /// order of `fins`.
    pub wake: [[f64; 3]; 3],
}

// ------------------------------------------------------------------ vectors
//
// Small fixed-size linear algebra over any dual number. Written out instead
// of using nalgebra so that the scalar only needs `DualNum` (a `Dyn` dual is
// `Clone` but not `Copy`, and nalgebra's operators want more than that).

type V3<T> = [T; 3];
type M3<T> = [[T; 3]; 3];

/// Panics unless `x` has `len` entries: a caller's mistake, not bad input.
fn check_len(name: &str, x: &[f64], len: usize, what: &str) {
    assert_eq!(
        x.len(),
        len,
        "{name} has {} entries, the spec has {len} {what}",
        x.len()
    );
}

fn zero3<T: DualNum<f64>>() -> V3<T> {
    [T::zero(), T::zero(), T::zero()]
}

fn identity<T: DualNum<f64>>() -> M3<T> {
    let (o, z) = (T::one, T::zero);
    [[o(), z(), z()], [z(), o(), z()], [z(), z(), o()]]
}

fn add<T: DualNum<f64>>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    std::array::from_fn(|i| a[i].clone() + &b[i])
}

fn dot<T: DualNum<f64>>(a: &V3<T>, b: &V3<T>) -> T {
    a[0].clone() * &b[0] + a[1].clone() * &b[1] + a[2].clone() * &b[2]
}

fn cross<T: DualNum<f64>>(a: &V3<T>, b: &V3<T>) -> V3<T> {
    [
        a[1].clone() * &b[2] - a[2].clone() * &b[1],
        a[2].clone() * &b[0] - a[0].clone() * &b[2],
        a[0].clone() * &b[1] - a[1].clone() * &b[0],
    ]
}

/// `m * v`.
fn mat_vec<T: DualNum<f64>>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    std::array::from_fn(|i| dot(&m[i], v))
}

/// `m^T * v`.
fn mat_t_vec<T: DualNum<f64>>(m: &M3<T>, v: &V3<T>) -> V3<T> {
    std::array::from_fn(|i| {
        m[0][i].clone() * &v[0] + m[1][i].clone() * &v[1] + m[2][i].clone() * &v[2]
    })
}

fn mat_mul<T: DualNum<f64>>(a: &M3<T>, b: &M3<T>) -> M3<T> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            a[i][0].clone() * &b[0][j] + a[i][1].clone() * &b[1][j] + a[i][2].clone() * &b[2][j]
        })
    })
}

/// The elementary rotations of the spec (frame coordinates to parent
/// coordinates), as docs/model.md and the spec's header define them.
fn elementary<T: DualNum<f64>>(axis: Axis, angle: &T) -> M3<T> {
    let (s, c) = angle.sin_cos();
    let (o, z) = (T::one, T::zero);
    match axis {
        Axis::X => [[o(), z(), z()], [z(), c.clone(), -s.clone()], [z(), s, c]],
        Axis::Y => [[c.clone(), z(), s.clone()], [z(), o(), z()], [-s, z(), c]],
        Axis::Z => [[c.clone(), -s.clone(), z()], [s, c, z()], [z(), z(), o()]],
    }
}

/// The arguments of every kinematic quantity: coordinates, their rates,
/// inputs, their rates.
struct Args<'a, T> {
    q: &'a [T],
    qd: &'a [T],
    u: &'a [T],
    ud: &'a [T],
}

/// Where a frame is and how it moves.
struct FrameState<T> {
    /// Frame coordinates to earth coordinates.
    rot: M3<T>,
    /// Origin in earth coordinates.
    origin: V3<T>,
    /// Velocity of the origin in earth coordinates.
    velocity: V3<T>,
    /// Angular velocity in the frame's own coordinates.
    omega: V3<T>,
}

impl<T: DualNum<f64>> FrameState<T> {
    fn earth() -> Self {
        FrameState {
            rot: identity(),
            origin: zero3(),
            velocity: zero3(),
            omega: zero3(),
        }
    }

    /// `r = R p + o`.
    fn point_position(&self, p: &V3<T>) -> V3<T> {
        add(&self.origin, &mat_vec(&self.rot, p))
    }

    /// `v = v_o + R (omega x p + dp/dt)`: the rigid-body velocity of a point,
    /// plus its own motion in the frame when `p` holds coordinates.
    fn point_velocity(&self, p: &V3<T>, pd: &V3<T>) -> V3<T> {
        add(
            &self.velocity,
            &mat_vec(&self.rot, &add(&cross(&self.omega, p), pd)),
        )
    }
}

fn f64_slice<T: DualNum<f64>>(x: &[f64]) -> Vec<T> {
    x.iter().map(|&v| T::from(v)).collect()
}

/// Parse a law's definitions, each name resolved to its slot in a value
/// table laid out as `builtins`, the arguments, the model parameters, then
/// one slot per definition: a definition sees all of those above it.
fn compile_definitions(
    spec: &Spec,
    law: &str,
    builtins: &[&str],
    arguments: &[String],
    lines: &[boxfish_model_spec::Definition],
) -> Result<Vec<expr::Expr>, String> {
    let first_parameter = builtins.len() + arguments.len();
    let first_definition = first_parameter + spec.parameters.len();
    let mut definitions = Vec::new();
    for (k, d) in lines.iter().enumerate() {
        let resolve = |name: &str| -> Option<usize> {
            if let Some(i) = builtins.iter().position(|b| *b == name) {
                Some(i)
            } else if let Some(i) = arguments.iter().position(|a| a == name) {
                Some(builtins.len() + i)
            } else if let Some(i) = spec.parameters.iter().position(|p| p.name == name) {
                Some(first_parameter + i)
            } else {
                lines[..k]
                    .iter()
                    .rposition(|e| e.name == name)
                    .map(|i| first_definition + i)
            }
        };
        let e = expr::parse(&d.expression, &resolve)
            .map_err(|e| format!("law `{law}`, `{} = {}`: {e}", d.name, d.expression))?;
        definitions.push(e);
    }
    Ok(definitions)
}

/// Parse a force law's definitions (see [`LawProgram`] and
/// [`compile_definitions`]).
fn compile_law(spec: &Spec, law: &boxfish_model_spec::ForceLaw) -> Result<LawProgram, String> {
    let n_arguments = law.arguments.len();
    let first_definition = BUILTINS.len() + n_arguments + spec.parameters.len();
    let definitions =
        compile_definitions(spec, &law.name, &BUILTINS, &law.arguments, &law.definitions)?;
    let slot = |name: &str| -> Result<usize, String> {
        if let Some(i) = law.definitions.iter().rposition(|d| d.name == name) {
            Ok(first_definition + i)
        } else if let Some(i) = law.arguments.iter().position(|a| a == name) {
            Ok(BUILTINS.len() + i)
        } else {
            Err(format!("law `{}` does not define `{name}`", law.name))
        }
    };
    let observed = law
        .observed
        .iter()
        .map(|o| Ok((o.clone(), slot(o)?)))
        .collect::<Result<Vec<_>, String>>()?;
    let force = [slot("F_x")?, slot("F_y")?, slot("F_z")?];
    let mut read = Vec::new();
    for d in &definitions {
        d.slots(&mut read);
    }
    Ok(LawProgram {
        name: law.name.clone(),
        n_arguments,
        definitions,
        observed,
        force,
        uses_joint: read.iter().any(|s| JOINT_SLOTS.contains(s)),
    })
}

/// Parse a fluid-energy law's definitions for one term, each name resolved
/// to its slot (see [`EnergyDef`]).
fn compile_energy(
    spec: &Spec,
    term: &boxfish_model_spec::FluidEnergy,
    arguments: Vec<Argument>,
) -> Result<EnergyDef, String> {
    let law = &spec.energy_laws[term.law];
    let first_definition = ENERGY_SLOTS.len() + law.arguments.len() + spec.parameters.len();
    let definitions = compile_definitions(
        spec,
        &law.name,
        &ENERGY_SLOTS,
        &law.arguments,
        &law.definitions,
    )?;
    let energy = law
        .definitions
        .iter()
        .rposition(|d| d.name == "T")
        .map(|i| first_definition + i)
        .ok_or_else(|| format!("fluid-energy law `{}` does not define `T`", law.name))?;
    Ok(EnergyDef {
        frame: term.frame,
        arguments,
        definitions,
        energy,
    })
}

impl Reference {
    /// The reference for `spec` with the spec's default parameter values.
    ///
    /// Fails if the potential is not `"0"` (this reference only knows the
    /// kinetic-energy Lagrangian of docs/model.md 4), if a symbol does not resolve,
    /// or if the frames are not stored parents first.
    pub fn new(spec: &Spec) -> Result<Reference, String> {
        if spec.potential.trim() != "0" {
            return Err(format!(
                "the numeric reference only supports a zero potential, the spec has `{}`",
                spec.potential
            ));
        }
        let resolve = |name: &str| -> Result<Symbol, String> {
            if let Some(i) = spec.coordinates.iter().position(|v| v.name == name) {
                Ok(Symbol::Coordinate(i))
            } else if let Some(i) = spec.inputs.iter().position(|v| v.name == name) {
                Ok(Symbol::Input(i))
            } else if let Some(i) = spec.parameters.iter().position(|p| p.name == name) {
                Ok(Symbol::Parameter(i))
            } else {
                Err(format!("unknown symbol `{name}`"))
            }
        };
        let parameter = |name: &str| -> Result<usize, String> {
            match resolve(name)? {
                Symbol::Parameter(i) => Ok(i),
                _ => Err(format!("`{name}` must be a parameter")),
            }
        };
        let scaled = |t: &Term| -> Result<Scaled, String> {
            Ok(Scaled {
                coefficient: t.coefficient,
                symbol: t.symbol.as_deref().map(resolve).transpose()?,
            })
        };
        let vector = |v: &[Term; 3]| -> Result<[Scaled; 3], String> {
            Ok([scaled(&v[0])?, scaled(&v[1])?, scaled(&v[2])?])
        };

        let mut frames = Vec::new();
        for (i, f) in spec.frames.iter().enumerate() {
            if f.parent.is_some_and(|p| p >= i) {
                return Err(format!("frame `{}` comes before its parent", f.name));
            }
            let rotations = f
                .rotations
                .iter()
                .map(|r| Ok((r.axis, resolve(&r.angle)?)))
                .collect::<Result<Vec<_>, String>>()?;
            frames.push(FrameDef {
                parent: f.parent,
                offset: vector(&f.offset)?,
                rotations,
            });
        }
        let mut bodies = Vec::new();
        for b in &spec.bodies {
            if b.frame >= frames.len() {
                return Err(format!("body `{}` has no frame", b.name));
            }
            bodies.push(BodyDef {
                frame: b.frame,
                mass: parameter(&b.mass)?,
                inertia: [
                    parameter(&b.inertia[0])?,
                    parameter(&b.inertia[1])?,
                    parameter(&b.inertia[2])?,
                ],
                center_of_mass: vector(&b.center_of_mass)?,
            });
        }
        if let Some(b) = KINEMATIC_BUILTINS.iter().find(|b| !BUILTINS.contains(b)) {
            return Err(format!("the reference does not know the built-in `{b}`"));
        }
        let laws = spec
            .force_laws
            .iter()
            .map(|law| compile_law(spec, law))
            .collect::<Result<Vec<_>, String>>()?;
        // The value an applied force or a fluid-energy term gives each argument.
        let argument = |given: &std::collections::BTreeMap<String, String>,
                        names: &[String],
                        what: &str|
         -> Result<Vec<Argument>, String> {
            names
                .iter()
                .map(|a| {
                    let text = given
                        .get(a)
                        .ok_or_else(|| format!("{what} does not give the argument `{a}`"))?;
                    match text.trim().parse::<f64>() {
                        Ok(x) => Ok(Argument::Number(x)),
                        Err(_) => parameter(text.trim()).map(Argument::Parameter),
                    }
                })
                .collect()
        };
        let mut forces = Vec::new();
        for f in &spec.forces {
            let first = &spec.force_laws[f.laws[0]];
            let arguments = argument(
                &f.arguments,
                &first.arguments,
                &format!("force `{}`", f.name),
            )?;
            for &l in &f.laws {
                if spec.force_laws[l].arguments != first.arguments {
                    return Err(format!(
                        "force `{}`: the options of its selector take different arguments",
                        f.name
                    ));
                }
                if laws[l].uses_joint && spec.frames[f.frame].rotations.len() != 1 {
                    return Err(format!(
                        "force `{}`: law `{}` reads the joint angle or rate, but frame `{}` has {} rotations (exactly 1 needed)",
                        f.name,
                        laws[l].name,
                        spec.frames[f.frame].name,
                        spec.frames[f.frame].rotations.len()
                    ));
                }
            }
            let selector = match &f.selector {
                None => None,
                Some(s) => Some(
                    spec.selectors
                        .iter()
                        .position(|x| &x.name == s)
                        .ok_or_else(|| format!("force `{}`: unknown selector `{s}`", f.name))?,
                ),
            };
            forces.push(ForceDef {
                name: f.name.clone(),
                frame: f.frame,
                point: vector(&f.point)?,
                selector,
                laws: f.laws.clone(),
                arguments,
            });
        }
        let energies = spec
            .fluid_energies
            .iter()
            .map(|e| {
                let law = &spec.energy_laws[e.law];
                let what = format!("fluid energy `{}`", e.name);
                compile_energy(spec, e, argument(&e.arguments, &law.arguments, &what)?)
            })
            .collect::<Result<Vec<_>, String>>()?;
        let energy_scale = spec
            .fluid_energy_scale
            .as_deref()
            .map(parameter)
            .transpose()?;
        Ok(Reference {
            spec: spec.clone(),
            values: spec.parameters.iter().map(|p| p.value).collect(),
            frames,
            bodies,
            laws,
            forces,
            energies,
            energy_scale,
        })
    }

    /// The spec this reference was built from.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// Number of generalized coordinates.
    pub fn n(&self) -> usize {
        self.spec.coordinates.len()
    }

    /// Number of prescribed inputs.
    pub fn m(&self) -> usize {
        self.spec.inputs.len()
    }

    /// Change a parameter (SI units). Mass and inertia must stay positive,
    /// as the spec loader demands of the defaults, so that `M` stays definite.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), String> {
        let i = self
            .spec
            .parameters
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| format!("unknown parameter `{name}`"))?;
        if !value.is_finite() {
            return Err(format!("parameter `{name}` must be finite, got {value}"));
        }
        let is_inertial = self
            .bodies
            .iter()
            .any(|b| b.mass == i || b.inertia.contains(&i));
        if is_inertial && value <= 0.0 {
            return Err(format!(
                "parameter `{name}` is a mass or inertia and must be positive, got {value}"
            ));
        }
        self.values[i] = value;
        Ok(())
    }

    /// A parameter's current value (SI units).
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.spec
            .parameters
            .iter()
            .position(|p| p.name == name)
            .map(|i| self.values[i])
    }

    /// A parameter the hand-written boxfish forces cannot do without.
    fn required(&self, name: &str) -> f64 {
        self.parameter(name).unwrap_or_else(|| {
            panic!("the boxfish forces need parameter `{name}`, which the spec lacks")
        })
    }

    fn frame_required(&self, name: &str) -> usize {
        self.spec.frame_index(name).unwrap_or_else(|| {
            panic!("the boxfish forces need frame `{name}`, which the spec lacks")
        })
    }

    /// Evaluate a point given as spec terms of parameters and numbers (such
    /// as a force's point of application) to plain coordinates.
    pub fn resolve_point(&self, point: &[Term; 3]) -> Result<[f64; 3], String> {
        let mut out = [0.0; 3];
        for (o, t) in out.iter_mut().zip(point) {
            *o = match &t.symbol {
                None => t.coefficient,
                Some(name) => {
                    t.coefficient
                        * self.parameter(name).ok_or_else(|| {
                            format!(
                                "`{name}` is not a parameter: the point must be fixed in its frame"
                            )
                        })?
                }
            };
        }
        Ok(out)
    }

    fn check_sizes(&self, q: &[f64], qd: Option<&[f64]>, u: &[f64], ud: Option<&[f64]>) {
        let (n, m) = (self.n(), self.m());
        check_len("q", q, n, "coordinates");
        check_len("u", u, m, "inputs");
        if let Some(qd) = qd {
            check_len("qd", qd, n, "coordinates");
        }
        if let Some(ud) = ud {
            check_len("ud", ud, m, "inputs");
        }
    }

    // ------------------------------------------------------------ kinematics

    fn value<T: DualNum<f64>>(&self, s: &Scaled, x: &Args<T>) -> T {
        match s.symbol {
            None => T::from(s.coefficient),
            Some(Symbol::Parameter(i)) => T::from(s.coefficient * self.values[i]),
            Some(Symbol::Coordinate(i)) => x.q[i].clone() * s.coefficient,
            Some(Symbol::Input(i)) => x.u[i].clone() * s.coefficient,
        }
    }

    /// Time derivative of a term: only coordinates and inputs move.
    fn rate<T: DualNum<f64>>(&self, s: &Scaled, x: &Args<T>) -> T {
        match s.symbol {
            None | Some(Symbol::Parameter(_)) => T::zero(),
            Some(Symbol::Coordinate(i)) => x.qd[i].clone() * s.coefficient,
            Some(Symbol::Input(i)) => x.ud[i].clone() * s.coefficient,
        }
    }

    fn symbol_value<T: DualNum<f64>>(&self, s: Symbol, x: &Args<T>) -> T {
        self.value(
            &Scaled {
                coefficient: 1.0,
                symbol: Some(s),
            },
            x,
        )
    }

    fn symbol_rate<T: DualNum<f64>>(&self, s: Symbol, x: &Args<T>) -> T {
        self.rate(
            &Scaled {
                coefficient: 1.0,
                symbol: Some(s),
            },
            x,
        )
    }

    /// Every frame's pose and motion, walking the tree from the earth.
    ///
    /// For a frame with parent P and rotations `R = R_1 ... R_k` by angles
    /// `a_j`: `R_F = R_P R`, `o_F = o_P + R_P o`,
    /// `v_F = v_P + R_P (omega_P x o + do/dt)` and
    /// `omega_F = R^T omega_P + sum_j (R_{j+1} ... R_k)^T e_j da_j/dt`.
    fn frame_states<T: DualNum<f64>>(&self, x: &Args<T>) -> Vec<FrameState<T>> {
        let mut out: Vec<FrameState<T>> = Vec::with_capacity(self.frames.len());
        let earth = FrameState::earth();
        for f in &self.frames {
            let parent = f.parent.map_or(&earth, |p| &out[p]);
            let mats: Vec<M3<T>> = f
                .rotations
                .iter()
                .map(|&(axis, angle)| elementary(axis, &self.symbol_value(angle, x)))
                .collect();
            let mut local = identity();
            for m in &mats {
                local = mat_mul(&local, m);
            }
            // Walk the rotations right to left, keeping the product of those
            // to the right of the current one: its transpose carries the
            // current joint axis into this frame's coordinates (its row).
            let mut suffix: M3<T> = identity();
            let mut omega = mat_t_vec(&local, &parent.omega);
            for (j, &(axis, angle)) in f.rotations.iter().enumerate().rev() {
                let rate = self.symbol_rate(angle, x);
                let row = &suffix[axis.index()];
                omega = std::array::from_fn(|i| omega[i].clone() + row[i].clone() * &rate);
                suffix = mat_mul(&mats[j], &suffix);
            }
            let o: V3<T> = std::array::from_fn(|i| self.value(&f.offset[i], x));
            let od: V3<T> = std::array::from_fn(|i| self.rate(&f.offset[i], x));
            let state = FrameState {
                rot: mat_mul(&parent.rot, &local),
                origin: add(&parent.origin, &mat_vec(&parent.rot, &o)),
                velocity: add(
                    &parent.velocity,
                    &mat_vec(&parent.rot, &add(&cross(&parent.omega, &o), &od)),
                ),
                omega,
            };
            out.push(state);
        }
        out
    }

    /// The value table of a law (see [`compile_definitions`]): `builtins`,
    /// the arguments, the parameters, then each definition in turn.
    fn evaluate<T: DualNum<f64>>(
        &self,
        builtins: Vec<T>,
        arguments: &[Argument],
        definitions: &[expr::Expr],
    ) -> Vec<T> {
        let mut table = builtins;
        table.extend(arguments.iter().map(|a| match *a {
            Argument::Number(x) => T::from(x),
            Argument::Parameter(i) => T::from(self.values[i]),
        }));
        table.extend(self.values.iter().map(|&v| T::from(v)));
        for d in definitions {
            let value = d.eval(&table);
            table.push(value);
        }
        table
    }

    /// The kinetic energy of the water term `k` carries (docs/model.md 3d),
    /// from its frame's motion in its own axes.
    fn fluid_energy_of<T: DualNum<f64>>(&self, k: usize, fs: &FrameState<T>) -> T {
        let e = &self.energies[k];
        let v = mat_t_vec(&fs.rot, &fs.velocity);
        let builtins: Vec<T> = v.into_iter().chain(fs.omega.iter().cloned()).collect();
        self.evaluate(builtins, &e.arguments, &e.definitions)[e.energy].clone()
    }

    /// `L = sum_bodies 1/2 m v_cm.v_cm + 1/2 omega.(I omega)` (docs/model.md 4)
    /// plus the scale times every fluid-energy term (docs/model.md 3d),
    /// generic so that one function gives values and every derivative.
    fn lagrangian_of<T: DualNum<f64>>(&self, x: &Args<T>) -> T {
        let states = self.frame_states(x);
        let mut l = T::zero();
        let scale = self.energy_scale.map_or(1.0, |i| self.values[i]);
        if scale != 0.0 {
            for (k, e) in self.energies.iter().enumerate() {
                l += self.fluid_energy_of(k, &states[e.frame]) * scale;
            }
        }
        for b in &self.bodies {
            let fs = &states[b.frame];
            let p: V3<T> = std::array::from_fn(|i| self.value(&b.center_of_mass[i], x));
            let pd: V3<T> = std::array::from_fn(|i| self.rate(&b.center_of_mass[i], x));
            let v = fs.point_velocity(&p, &pd);
            l += dot(&v, &v) * (0.5 * self.values[b.mass]);
            for k in 0..3 {
                l += fs.omega[k].clone() * &fs.omega[k] * (0.5 * self.values[b.inertia[k]]);
            }
        }
        l
    }

    /// The Lagrangian's value.
    pub fn lagrangian(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> f64 {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.lagrangian_of(&Args { q, qd, u, ud })
    }

    /// `L`, its gradient and its Hessian over `z = [q, qd, u, ud]`, from one
    /// second-order dual evaluation.
    fn lagrangian_hessian(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> (f64, DVector<f64>, DMatrix<f64>) {
        // A dynamic-size dual: its derivative parts are `None` for constants
        // (parameters, zeros), which measured faster than a stack-allocated
        // `Dual2SVec64<18>` that always carries its full 18 x 18 Hessian.
        let (n, m) = (self.n(), self.m());
        let z = DVector::from_iterator(2 * (n + m), q.iter().chain(qd).chain(u).chain(ud).copied());
        hessian(
            |z: DVector<Dual2DVec64>| {
                let z = z.as_slice();
                let (q, rest) = z.split_at(n);
                let (qd, rest) = rest.split_at(n);
                let (u, ud) = rest.split_at(m);
                self.lagrangian_of(&Args { q, qd, u, ud })
            },
            &z,
        )
    }

    /// The mass matrix `M = d2L / dqd dqd`.
    ///
    /// The Lagrangian is quadratic in the rates, so `M` does not depend on
    /// them: the Hessian is taken over `qd` alone, at zero rates.
    pub fn mass_matrix(&self, q: &[f64], u: &[f64]) -> DMatrix<f64> {
        self.check_sizes(q, None, u, None);
        let (n, m) = (self.n(), self.m());
        let (_, _, h) = hessian(
            |qd: DVector<Dual2DVec64>| {
                let q = f64_slice::<Dual2DVec64>(q);
                let u = f64_slice::<Dual2DVec64>(u);
                let ud = vec![Dual2DVec64::from(0.0); m];
                self.lagrangian_of(&Args {
                    q: &q,
                    qd: qd.as_slice(),
                    u: &u,
                    ud: &ud,
                })
            },
            &DVector::zeros(n),
        );
        h
    }

    /// The right-hand side without generalized forces,
    /// `dL/dq - (d2L/dqd dq) qd - (d2L/dqd du) ud - (d2L/dqd dud) udd`,
    /// so that `M qdd = forcing + Q` (docs/model.md 4, the total time derivative of
    /// `dL/dqd` expanded with `u` prescribed).
    pub fn forcing(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
    ) -> DVector<f64> {
        self.dynamics(q, qd, u, ud, udd).1
    }

    /// `(M, forcing)` from a single Hessian over `z = [q, qd, u, ud]`, for
    /// callers that need both (cheaper than [`Self::mass_matrix`] plus
    /// [`Self::forcing`]).
    pub fn dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
    ) -> (DMatrix<f64>, DVector<f64>) {
        self.check_sizes(q, Some(qd), u, Some(ud));
        let (n, m) = (self.n(), self.m());
        check_len("udd", udd, m, "inputs");
        let (_, g, h) = self.lagrangian_hessian(q, qd, u, ud);
        // Blocks of z: q at 0, qd at n, u at 2n, ud at 2n + m.
        let (iq, iqd, iu, iud) = (0, n, 2 * n, 2 * n + m);
        let mass = h.view((iqd, iqd), (n, n)).into_owned();
        let qd_v = DVector::from_column_slice(qd);
        let ud_v = DVector::from_column_slice(ud);
        let udd_v = DVector::from_column_slice(udd);
        let forcing = g.rows(iq, n).into_owned()
            - h.view((iqd, iq), (n, n)) * qd_v
            - h.view((iqd, iu), (n, m)) * ud_v
            - h.view((iqd, iud), (n, m)) * udd_v;
        (mass, forcing)
    }

    /// The torque each input's motor supplies,
    /// `tau_j = d/dt(dL/dud_j) - dL/du_j - Q_uj`, from the same Hessian of
    /// `L` over `z = [q, qd, u, ud]` as [`Self::dynamics`]:
    /// `d/dt(dL/dud) = (d2L/dud dqd) qdd + (d2L/dud dq) qd + (d2L/dud du) ud + (d2L/dud dud) udd`.
    /// `input_forces` is `Q_u` ([`AppliedForces::input_forces`]).
    #[allow(clippy::too_many_arguments)]
    pub fn joint_torques(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
        input_forces: &DVector<f64>,
    ) -> DVector<f64> {
        self.check_sizes(q, Some(qd), u, Some(ud));
        let (n, m) = (self.n(), self.m());
        check_len("qdd", qdd, n, "coordinates");
        check_len("udd", udd, m, "inputs");
        let (_, g, h) = self.lagrangian_hessian(q, qd, u, ud);
        let (iq, iqd, iu, iud) = (0, n, 2 * n, 2 * n + m);
        let v = |x: &[f64]| DVector::from_column_slice(x);
        h.view((iud, iqd), (m, n)) * v(qdd)
            + h.view((iud, iq), (m, n)) * v(qd)
            + h.view((iud, iu), (m, m)) * v(ud)
            + h.view((iud, iud), (m, m)) * v(udd)
            - g.rows(iu, m)
            - input_forces
    }

    /// Frame poses at `(q, u)`; the rates are zero, so only positions and
    /// rotations are meaningful.
    fn poses(&self, q: &[f64], u: &[f64]) -> Vec<FrameState<f64>> {
        self.check_sizes(q, None, u, None);
        let (qd, ud) = (vec![0.0; self.n()], vec![0.0; self.m()]);
        self.frame_states(&Args {
            q,
            qd: &qd,
            u,
            ud: &ud,
        })
    }

    /// Angular velocity of a frame in its own coordinates.
    pub fn frame_angular_velocity(
        &self,
        frame: usize,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> [f64; 3] {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.frame_states(&Args { q, qd, u, ud })[frame].omega
    }

    /// Rotation of a frame: its coordinates to earth coordinates.
    pub fn frame_rotation(&self, frame: usize, q: &[f64], u: &[f64]) -> Matrix3<f64> {
        let r = self.poses(q, u)[frame].rot;
        Matrix3::from_fn(|i, j| r[i][j])
    }

    /// Position in earth coordinates of a point fixed in `frame`.
    pub fn point_position(&self, frame: usize, point: [f64; 3], q: &[f64], u: &[f64]) -> [f64; 3] {
        self.poses(q, u)[frame].point_position(&point)
    }

    /// Velocity in earth coordinates of a point fixed in `frame`.
    pub fn point_velocity(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> [f64; 3] {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.frame_states(&Args { q, qd, u, ud })[frame].point_velocity(&point, &[0.0; 3])
    }

    /// `d r / d [q, u]` (3 x (n + m)) of a point fixed in `frame`, by
    /// forward-mode AD of its position: independent of the velocity formula.
    fn position_jacobian(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DMatrix<f64> {
        self.check_sizes(q, None, u, None);
        let (n, m) = (self.n(), self.m());
        let w = DVector::from_iterator(n + m, q.iter().chain(u).copied());
        let (_, jac) = jacobian(
            |w: DVector<DualDVec64>| {
                let (q, u) = w.as_slice().split_at(n);
                let zeros_n = vec![DualDVec64::from(0.0); n];
                let zeros_m = vec![DualDVec64::from(0.0); m];
                let states = self.frame_states(&Args {
                    q,
                    qd: &zeros_n,
                    u,
                    ud: &zeros_m,
                });
                let p: V3<DualDVec64> = point.map(DualDVec64::from);
                let [x, y, z] = states[frame].point_position(&p);
                nalgebra::OVector::<DualDVec64, U3>::new(x, y, z)
            },
            &w,
        );
        DMatrix::from_fn(3, n + m, |i, j| jac[(i, j)])
    }

    /// `d r / d q` (3 x n) of a point fixed in `frame`, by AD.
    pub fn point_jacobian(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DMatrix<f64> {
        self.position_jacobian(frame, point, q, u)
            .columns(0, self.n())
            .into_owned()
    }

    /// `d r / d u` (3 x m) of a point fixed in `frame`, by AD.
    pub fn point_input_jacobian(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DMatrix<f64> {
        self.position_jacobian(frame, point, q, u)
            .columns(self.n(), self.m())
            .into_owned()
    }

    /// Generalized force `Q_k = F . d r / d q_k` of a force given in earth
    /// coordinates acting at a point fixed in `frame`.
    pub fn generalized_force_of(
        &self,
        frame: usize,
        point: [f64; 3],
        force_earth: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DVector<f64> {
        self.point_jacobian(frame, point, q, u).transpose() * Vector3::from(force_earth)
    }

    // ------------------------------------------------- the spec's own forces

    /// Every frame's pose and motion at one state.
    pub fn frame_motions(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> Vec<FrameMotion> {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.frame_states(&Args { q, qd, u, ud })
            .iter()
            .map(|s| FrameMotion {
                rotation: Matrix3::from_fn(|i, j| s.rot[i][j]),
                origin: s.origin,
                velocity_local: mat_t_vec(&s.rot, &s.velocity),
                omega: s.omega,
            })
            .collect()
    }

    /// Every body's centre of mass, earth coordinates, in the spec's order.
    pub fn centers_of_mass(&self, q: &[f64], u: &[f64]) -> Vec<[f64; 3]> {
        let poses = self.poses(q, u);
        let x = Args {
            q,
            qd: &vec![0.0; self.n()],
            u,
            ud: &vec![0.0; self.m()],
        };
        self.bodies
            .iter()
            .map(|b| {
                let p: V3<f64> = std::array::from_fn(|i| self.value(&b.center_of_mass[i], &x));
                poses[b.frame].point_position(&p)
            })
            .collect()
    }

    /// The generalized momenta `dL/dqd`, by forward-mode AD.
    pub fn momenta(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> DVector<f64> {
        self.check_sizes(q, Some(qd), u, Some(ud));
        num_dual::gradient(
            |qd: DVector<DualDVec64>| {
                let q = f64_slice::<DualDVec64>(q);
                let u = f64_slice::<DualDVec64>(u);
                let ud = f64_slice::<DualDVec64>(ud);
                self.lagrangian_of(&Args {
                    q: &q,
                    qd: qd.as_slice(),
                    u: &u,
                    ud: &ud,
                })
            },
            &DVector::from_column_slice(qd),
        )
        .1
    }

    /// Names of the applied forces, in the spec's order.
    pub fn force_names(&self) -> Vec<&str> {
        self.forces.iter().map(|f| f.name.as_str()).collect()
    }

    /// Evaluate law option `option` of applied force `force` with the
    /// built-ins `builtins` (in the order `v_x, v_y, v_z, vj_x, vj_y, vj_z,
    /// vp_x, vp_y, vp_z, joint_angle, joint_rate`), for any dual number: the
    /// force in the frame's axes and the observed values, in the order of
    /// the law's `observed`.
    pub fn law_force<T: DualNum<f64>>(
        &self,
        force: usize,
        option: usize,
        builtins: &[T; 11],
    ) -> ([T; 3], Vec<T>) {
        let f = &self.forces[force];
        let law = &self.laws[f.laws[option]];
        debug_assert_eq!(f.arguments.len(), law.n_arguments);
        let table = self.evaluate(builtins.to_vec(), &f.arguments, &law.definitions);
        (
            law.force.map(|s| table[s].clone()),
            law.observed
                .iter()
                .map(|(_, s)| table[*s].clone())
                .collect(),
        )
    }

    /// The kinematic built-ins at applied force `force`, from the reference's
    /// own kinematics: `v` from the angular velocities walked down the frame
    /// tree, `vj` from the AD Jacobian of the point's position with respect
    /// to the frame's own angles, `vp` the parent origin's velocity; all
    /// rotated into the frame's axes.
    fn builtins_at(
        &self,
        force: usize,
        states: &[FrameState<f64>],
        jac: &DMatrix<f64>,
        x: &Args<f64>,
    ) -> Builtins {
        let f = &self.forces[force];
        let fs = &states[f.frame];
        let p: V3<f64> = std::array::from_fn(|i| self.value(&f.point[i], x));
        let v = fs.point_velocity(&p, &[0.0; 3]);
        let n = self.n();
        let mut angles: Vec<Symbol> = Vec::new();
        for &(_, a) in &self.frames[f.frame].rotations {
            if !angles.contains(&a) {
                angles.push(a);
            }
        }
        let mut vj = [0.0; 3];
        for a in angles {
            let (column, rate) = match a {
                Symbol::Coordinate(i) => (i, x.qd[i]),
                Symbol::Input(i) => (n + i, x.ud[i]),
                Symbol::Parameter(_) => continue,
            };
            for (k, vjk) in vj.iter_mut().enumerate() {
                *vjk += jac[(k, column)] * rate;
            }
        }
        let vp = self.frames[f.frame]
            .parent
            .map_or([0.0; 3], |pi| states[pi].velocity);
        let rotations = &self.frames[f.frame].rotations;
        let joint = (rotations.len() == 1).then(|| {
            let a = rotations[0].1;
            (self.symbol_value(a, x), self.symbol_rate(a, x))
        });
        Builtins {
            v: mat_t_vec(&fs.rot, &v),
            vj: mat_t_vec(&fs.rot, &vj),
            vp: mat_t_vec(&fs.rot, &vp),
            joint,
        }
    }

    /// Every applied force of the spec evaluated from its law, with
    /// `options[s]` the chosen option of selector `s` (in the spec's order of
    /// selectors, each an index into its options), and the generalized forces
    /// `Q_k = sum F . d r / d q_k`.
    ///
    /// # Panics
    /// If a slice or `options` has the wrong length, or an option is out of range.
    pub fn applied_forces(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        options: &[usize],
    ) -> AppliedForces {
        self.check_sizes(q, Some(qd), u, Some(ud));
        assert_eq!(
            options.len(),
            self.spec.selectors.len(),
            "one option per selector"
        );
        let x = Args { q, qd, u, ud };
        let states = self.frame_states(&x);
        let n = self.n();
        let mut q_forces = DVector::zeros(n);
        let mut input_forces = DVector::zeros(self.m());
        let mut forces = Vec::new();
        for (k, f) in self.forces.iter().enumerate() {
            let option = f.selector.map_or(0, |s| options[s]);
            assert!(
                option < f.laws.len(),
                "option {option} of the selector of force `{}` is out of range",
                f.name
            );
            let p: V3<f64> = std::array::from_fn(|i| self.value(&f.point[i], &x));
            let jac = self.position_jacobian(f.frame, p, q, u);
            let builtins = self.builtins_at(k, &states, &jac, &x);
            let (local, observed) = self.law_force::<f64>(k, option, &builtins.slots());
            let fs = &states[f.frame];
            let earth = mat_vec(&fs.rot, &local);
            q_forces += jac.columns(0, n).transpose() * Vector3::from(earth);
            input_forces += jac.columns(n, self.m()).transpose() * Vector3::from(earth);
            let law = &self.laws[f.laws[option]];
            forces.push(AppliedForce {
                name: f.name.clone(),
                law: law.name.clone(),
                force_local: local,
                force: earth,
                position: fs.point_position(&p),
                velocity: fs.point_velocity(&p, &[0.0; 3]),
                observed: law
                    .observed
                    .iter()
                    .map(|(name, _)| name.clone())
                    .zip(observed)
                    .collect(),
                builtins,
            });
        }
        AppliedForces {
            q_forces,
            input_forces,
            forces,
        }
    }

    // ------------------------------------------------------- boxfish forces

    /// The boxfish's fluid forces, written by hand from docs/model.md sections 2
    /// and 3 without the spec's frame tree or force-law text (the tree is only
    /// used for `d r / d q` in the generalized forces). `q = [X, Y, Z, phi,
    /// theta, psi]`, `u = [theta_L, theta_R, theta_T]`.
    ///
    /// # Panics
    /// If the spec lacks one of the boxfish's parameters or frames.
    pub fn boxfish_forces(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        law: FinLaw,
        wake: WakeLaw,
    ) -> BoxfishForces {
        self.check_sizes(q, Some(qd), u, Some(ud));
        assert_eq!(
            (self.n(), self.m()),
            (6, 3),
            "the boxfish has 6 coordinates and 3 inputs"
        );
        let p = |name: &str| self.required(name);
        let (rho, c_l, c_d) = (p("rho"), p("C_Lmax"), p("C_Dmax"));
        let (a, b, c, d) = (p("a"), p("b"), p("c"), p("d"));

        // docs/model.md 1: R = Rz(psi) Ry(theta) Rx(phi), omega_b from eq. 3.
        let (phi, theta, psi) = (q[3], q[4], q[5]);
        let (phid, thetad, psid) = (qd[3], qd[4], qd[5]);
        let rot = rz(psi) * ry(theta) * rx(phi);
        let omega_b = Vector3::new(
            phid - psid * theta.sin(),
            thetad * phi.cos() + psid * phi.sin() * theta.cos(),
            -thetad * phi.sin() + psid * phi.cos() * theta.cos(),
        );
        let r_b = Vector3::new(q[0], q[1], q[2]);
        let v_b = Vector3::new(qd[0], qd[1], qd[2]);

        // docs/model.md 2: joint origins, joint axes, fin parameters.
        struct Fin {
            frame: &'static str,
            axis: Vector3<f64>,
            /// The plate's normal (3d): z for the pectorals, y for the tail.
            normal: Vector3<f64>,
            joint: Vector3<f64>,
            area: f64,
            beta: f64,
            l: f64,
            /// Chord, trailing-edge span and added-mass coefficient (3d).
            chord: f64,
            span_te: f64,
            ca: f64,
        }
        let fins = [
            Fin {
                frame: "fin_L",
                axis: Vector3::y(),
                normal: Vector3::z(),
                joint: Vector3::new(a, -b, 0.0),
                area: p("S_L"),
                beta: p("beta_L"),
                l: p("l_L"),
                chord: p("e_L"),
                span_te: p("he_L"),
                ca: p("Ca_L"),
            },
            Fin {
                frame: "fin_R",
                axis: Vector3::y(),
                normal: Vector3::z(),
                joint: Vector3::new(a, b, 0.0),
                area: p("S_R"),
                beta: p("beta_R"),
                l: p("l_R"),
                chord: p("e_R"),
                span_te: p("he_R"),
                ca: p("Ca_R"),
            },
            Fin {
                frame: "tail",
                axis: Vector3::z(),
                normal: Vector3::y(),
                joint: Vector3::new(c, -d, 0.0),
                area: p("S_T"),
                beta: p("beta_T"),
                l: p("l_T"),
                chord: p("e_T"),
                span_te: p("he_T"),
                ca: p("Ca_T"),
            },
        ];

        let mut q_forces = DVector::zeros(6);
        let mut wake_forces = [[0.0; 3]; 3];
        let mut out = [FinForce {
            alpha: 0.0,
            speed: 0.0,
            force: [0.0; 3],
            position: [0.0; 3],
            velocity: [0.0; 3],
        }; 3];
        for (i, fin) in fins.iter().enumerate() {
            let (angle, rate) = (u[i], ud[i]);
            let h = if fin.axis == Vector3::z() {
                rz(angle)
            } else {
                ry(angle)
            };
            let w = fin.axis * rate;
            let cp = Vector3::new(-fin.l, 0.0, 0.0);
            let h_cp = h * cp;
            let rho_i = h_cp + fin.joint;
            let position = rot * rho_i + r_b;
            let velocity = v_b + rot * (omega_b.cross(&rho_i) + w.cross(&h_cp));

            let (alpha, speed, force) = match law {
                FinLaw::QuasiSteady | FinLaw::None => {
                    let u_i = v_b + rot * (omega_b.cross(&rho_i) + fin.beta * w.cross(&h_cp));
                    let c_i = -(rot * h).transpose() * u_i;
                    let c_in = c_i - c_i.dot(&fin.axis) * fin.axis;
                    let speed = c_in.norm();
                    if speed == 0.0 {
                        (0.0, 0.0, Vector3::zeros())
                    } else {
                        let plate = Vector3::new(-1.0, 0.0, 0.0);
                        let normal = fin.axis.cross(&plate);
                        let mut alpha = (-c_in.dot(&normal)).atan2(c_in.dot(&plate));
                        if alpha == -std::f64::consts::PI {
                            alpha = std::f64::consts::PI; // docs/model.md: in (-pi, pi]
                        }
                        let f_fin = 0.5
                            * rho
                            * fin.area
                            * speed
                            * (c_d * (1.0 - (2.0 * alpha).cos()) * c_in
                                + c_l * (2.0 * alpha).sin() * c_in.cross(&fin.axis));
                        let f_fin = if law == FinLaw::None {
                            Vector3::zeros()
                        } else {
                            f_fin
                        };
                        (alpha, speed, rot * h * f_fin)
                    }
                }
                FinLaw::Paper => {
                    let v_bf = v_b.norm();
                    let num = fin.beta * fin.l * rate * angle.cos();
                    let den = v_bf + fin.beta * fin.l * rate * angle.sin();
                    let alpha = atan_folded(num, den) + angle;
                    let speed = velocity.norm();
                    let k = 0.5 * rho * fin.area * speed * speed;
                    let f_l = k * c_l * (2.0 * alpha.abs()).sin();
                    let f_d = k * c_d * (1.0 - (2.0 * alpha.abs()).cos());
                    let s = sgn(rate);
                    let (sa, ca) = alpha.sin_cos();
                    // Eq. 9: pectoral and tail matrices, then H_i, then R.
                    let local = if fin.axis == Vector3::z() {
                        Matrix3::new(-ca, s * sa, 0.0, sa, s * ca, 0.0, 0.0, 0.0, 1.0)
                            * Vector3::new(f_d, f_l, 0.0)
                    } else {
                        Matrix3::new(-ca, 0.0, s * sa, 0.0, 1.0, 0.0, -sa, 0.0, -s * ca)
                            * Vector3::new(f_d, 0.0, f_l)
                    };
                    (alpha, speed, rot * h * local)
                }
            };
            let frame = self.frame_required(fin.frame);
            q_forces += self.generalized_force_of(frame, cp.into(), force.into(), q, u);

            // docs/model.md 3d: the momentum shed at the trailing edge.
            if wake == WakeLaw::Lighthill {
                let te = Vector3::new(-fin.chord, 0.0, 0.0);
                let h_te = h * te;
                let v_te = v_b + rot * (omega_b.cross(&(h_te + fin.joint)) + w.cross(&h_te));
                let v_fin = (rot * h).transpose() * v_te;
                let (v_t, v_n) = (v_fin.x, v_fin.dot(&fin.normal));
                let m_te = fin.ca * std::f64::consts::PI / 4.0 * rho * fin.span_te.powi(2);
                let f_fin = m_te * v_n * (0.5 * v_n * Vector3::x() - v_t * fin.normal);
                let f_earth = rot * h * f_fin;
                q_forces += self.generalized_force_of(frame, te.into(), f_earth.into(), q, u);
                wake_forces[i] = f_earth.into();
            }
            out[i] = FinForce {
                alpha,
                speed,
                force: force.into(),
                position: position.into(),
                velocity: velocity.into(),
            };
        }

        // docs/model.md 3c: quadratic drag against each body-axis velocity component.
        let vb_body = rot.transpose() * v_b;
        let coefficients = [
            p("C_Dxy") * p("S_xy"),
            p("C_Dxz") * p("S_xz"),
            p("C_Dz") * p("S_z"),
        ];
        let drag_body =
            Vector3::from_fn(|k, _| -0.5 * rho * coefficients[k] * vb_body[k] * vb_body[k].abs());
        let drag = rot * drag_body;
        let body = self.frame_required("body");
        q_forces += self.generalized_force_of(body, [0.0; 3], drag.into(), q, u);

        BoxfishForces {
            q_forces,
            fins: out,
            body_drag: drag.into(),
            wake: wake_forces,
        }
    }
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The sign with `sgn(0) = 0` (eq. 10); `f64::signum` gives 1 at 0.
fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The acute-angle `atan(num / den)` of eq. 6, made total: `sgn(num) pi/2`
/// where the denominator vanishes, 0 when both do (never NaN).
fn atan_folded(num: f64, den: f64) -> f64 {
    if den == 0.0 {
        sgn(num) * std::f64::consts::FRAC_PI_2
    } else {
        (num / den).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    /// SplitMix64: a deterministic generator so failures reproduce.
    struct Rng(u64);

    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        /// Uniform in `[lo, hi)`.
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }

        fn vec(&mut self, len: usize, lo: f64, hi: f64) -> Vec<f64> {
            (0..len).map(|_| self.uniform(lo, hi)).collect()
        }
    }

    /// `|a - b| <= tol * (|b| + scale)`, entry by entry: relative, with the
    /// size of the whole quantity as the floor for entries that vanish.
    fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: lengths differ");
        let scale = b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                x.is_finite() && (x - y).abs() <= tol * (y.abs() + scale),
                "{what}[{i}]: {x} vs {y} (diff {:e})\n  got      {a:?}\n  expected {b:?}",
                (x - y).abs()
            );
        }
    }

    fn cart_arm() -> Reference {
        Reference::new(&Spec::cart_arm()).expect("cart-arm reference")
    }

    fn boxfish() -> Reference {
        Reference::new(&Spec::boxfish()).expect("boxfish reference")
    }

    /// The cart-arm's mass matrix and forcing in closed form.
    fn cart_arm_closed_form(
        r: &Reference,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
    ) -> (DMatrix<f64>, DVector<f64>) {
        let p = |n: &str| r.parameter(n).unwrap();
        let (m_c, i_c, m_a, i_a, c, l) = (p("m_c"), p("I_c"), p("m_a"), p("I_a"), p("c"), p("l"));
        let (psi, theta) = (q[2], u[0]);
        let (psid, thetad, thetadd) = (qd[2], ud[0], udd[0]);
        let (s1, c1) = psi.sin_cos();
        let (s12, c12) = (psi + theta).sin_cos();
        let (w1, w12) = (psid, psid + thetad);
        let (aa, bb, m) = (c * s1 + l * s12, c * c1 + l * c12, m_c + m_a);
        let mass = DMatrix::from_row_slice(
            3,
            3,
            &[
                m,
                0.0,
                -m_a * aa,
                0.0,
                m,
                m_a * bb,
                -m_a * aa,
                m_a * bb,
                i_c + i_a + m_a * (c * c + l * l + 2.0 * c * l * theta.cos()),
            ],
        );
        let forcing = DVector::from_vec(vec![
            m_a * (c * c1 * w1 * w1 + l * c12 * w12 * w12 + l * s12 * thetadd),
            m_a * (c * s1 * w1 * w1 + l * s12 * w12 * w12 - l * c12 * thetadd),
            -(i_a + m_a * l * l + m_a * c * l * theta.cos()) * thetadd
                + m_a * c * l * theta.sin() * thetad * (2.0 * psid + thetad),
        ]);
        (mass, forcing)
    }

    fn check_cart_arm(r: &Reference, rng: &mut Rng) {
        for _ in 0..20 {
            let q = rng.vec(3, -3.0, 3.0);
            let qd = rng.vec(3, -2.0, 2.0);
            let u = rng.vec(1, -3.0, 3.0);
            let ud = rng.vec(1, -2.0, 2.0);
            let udd = rng.vec(1, -5.0, 5.0);
            let (m_ref, f_ref) = cart_arm_closed_form(r, &q, &qd, &u, &ud, &udd);
            let mass = r.mass_matrix(&q, &u);
            let forcing = r.forcing(&q, &qd, &u, &ud, &udd);
            assert_close(mass.as_slice(), m_ref.as_slice(), 1e-12, "cart-arm M");
            assert_close(
                forcing.as_slice(),
                f_ref.as_slice(),
                1e-12,
                "cart-arm forcing",
            );
            let (mass2, forcing2) = r.dynamics(&q, &qd, &u, &ud, &udd);
            assert_close(
                mass2.as_slice(),
                m_ref.as_slice(),
                1e-12,
                "cart-arm M (dynamics)",
            );
            assert_close(
                forcing2.as_slice(),
                forcing.as_slice(),
                1e-15,
                "cart-arm forcing (dynamics)",
            );
        }
    }

    #[test]
    fn cart_arm_matches_closed_form() {
        check_cart_arm(&cart_arm(), &mut Rng(1));
    }

    #[test]
    fn cart_arm_closed_form_holds_for_changed_parameters() {
        let mut r = cart_arm();
        for (name, value) in [
            ("m_c", 1.3),
            ("I_c", 0.2),
            ("m_a", 0.7),
            ("I_a", 0.01),
            ("c", -0.3),
            ("l", 0.4),
        ] {
            r.set_parameter(name, value).unwrap();
            assert_eq!(r.parameter(name), Some(value));
        }
        check_cart_arm(&r, &mut Rng(2));
        assert!(r.set_parameter("no_such", 1.0).is_err());
        assert!(r.set_parameter("m_a", 0.0).is_err());
        assert!(r.set_parameter("c", f64::NAN).is_err());
    }

    #[test]
    fn cart_arm_force_at_cart_origin() {
        let r = cart_arm();
        let cart = r.spec().frame_index("cart").unwrap();
        let mut rng = Rng(3);
        for _ in 0..10 {
            let q = rng.vec(3, -3.0, 3.0);
            let u = rng.vec(1, -3.0, 3.0);
            let f = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), 0.0];
            let g = r.generalized_force_of(cart, [0.0; 3], f, &q, &u);
            assert_close(g.as_slice(), &f, 1e-15, "Q of a force at the cart origin");
        }
        // A force at the arm's C.M. also has a moment about the cart.
        let arm = r.spec().frame_index("arm").unwrap();
        let (q, u) = ([0.0, 0.0, 0.0], [0.0]);
        let (c, l) = (r.parameter("c").unwrap(), r.parameter("l").unwrap());
        let g = r.generalized_force_of(arm, [l, 0.0, 0.0], [0.0, 2.0, 0.0], &q, &u);
        assert_close(
            g.as_slice(),
            &[0.0, 2.0, 2.0 * (c + l)],
            1e-15,
            "Q of a force at the arm",
        );
    }

    /// The spec's force points and frames are the C.P.s `boxfish_forces`
    /// hand-writes (docs/model.md 2: `[-l_i, 0, 0]` in the fin frame).
    #[test]
    fn spec_force_points_are_the_hand_written_ones() {
        let r = boxfish();
        for (name, frame, l) in [
            ("L", "fin_L", "l_L"),
            ("R", "fin_R", "l_R"),
            ("T", "tail", "l_T"),
            ("body", "body", ""),
        ] {
            let force = r.spec().forces.iter().find(|f| f.name == name).unwrap();
            assert_eq!(
                force.frame,
                r.spec().frame_index(frame).unwrap(),
                "force {name}"
            );
            let expected = if l.is_empty() {
                0.0
            } else {
                -r.parameter(l).unwrap()
            };
            assert_eq!(
                r.resolve_point(&force.point).unwrap(),
                [expected, 0.0, 0.0],
                "force {name}"
            );
        }
        let joint = &r.spec().frames[r.spec().frame_index("fin_L").unwrap()].offset;
        assert!(r.resolve_point(joint).is_ok());
        let body_offset = &r.spec().frames[r.spec().frame_index("body").unwrap()].offset;
        assert!(
            r.resolve_point(body_offset).is_err(),
            "X, Y, Z are coordinates, not fixed"
        );
    }

    #[test]
    fn nonzero_potential_is_refused() {
        let mut spec = Spec::cart_arm();
        spec.potential = "m_a*9.81*X".into();
        assert!(Reference::new(&spec).is_err());
    }

    /// A boxfish state with `|pitch| < 80 deg`.
    fn boxfish_state(rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut q = rng.vec(6, -2.0, 2.0);
        q[3] = rng.uniform(-3.0, 3.0);
        q[4] = rng.uniform(-80f64.to_radians(), 80f64.to_radians());
        q[5] = rng.uniform(-3.0, 3.0);
        let qd = rng.vec(6, -1.0, 1.0);
        let u = rng.vec(3, -0.8, 0.8);
        let ud = rng.vec(3, -4.0, 4.0);
        (q, qd, u, ud)
    }

    #[test]
    fn boxfish_mass_matrix_is_symmetric_positive_definite() {
        let r = boxfish();
        let mut rng = Rng(4);
        for _ in 0..50 {
            let (q, _, u, _) = boxfish_state(&mut rng);
            let mass = r.mass_matrix(&q, &u);
            let t = mass.transpose();
            assert_close(mass.as_slice(), t.as_slice(), 1e-14, "M symmetric");
            assert!(
                mass.clone().cholesky().is_some(),
                "M not positive definite at q={q:?} u={u:?}: {mass}"
            );
        }
    }

    #[test]
    fn boxfish_body_angular_velocity_is_eq_3() {
        let r = boxfish();
        let body = r.spec().frame_index("body").unwrap();
        let mut rng = Rng(5);
        for _ in 0..50 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let (phi, theta) = (q[3], q[4]);
            let (phid, thetad, psid) = (qd[3], qd[4], qd[5]);
            let eq3 = [
                phid - psid * theta.sin(),
                thetad * phi.cos() + psid * phi.sin() * theta.cos(),
                -thetad * phi.sin() + psid * phi.cos() * theta.cos(),
            ];
            let omega = r.frame_angular_velocity(body, &q, &qd, &u, &ud);
            assert_close(&omega, &eq3, 1e-14, "omega_b");
            // Eq. 2: the body's rotation is Rz(psi) Ry(theta) Rx(phi).
            let rot = r.frame_rotation(body, &q, &u);
            let eq2 = rz(q[5]) * ry(theta) * rx(phi);
            assert_close(rot.as_slice(), eq2.as_slice(), 1e-14, "R");
        }
    }

    #[test]
    fn boxfish_translational_mass_is_total_mass() {
        let r = boxfish();
        let total: f64 = ["m_b", "m_L", "m_R", "m_T"]
            .iter()
            .map(|n| r.parameter(n).unwrap())
            .sum();
        let mut rng = Rng(6);
        for k in 0..20 {
            let (q, _, mut u, _) = boxfish_state(&mut rng);
            if k == 0 {
                u = vec![0.0; 3]; // fins at rest at their neutral angle
            }
            let mass = r.mass_matrix(&q, &u);
            let block = mass.view((0, 0), (3, 3)).into_owned();
            let expected = Matrix3::<f64>::identity() * total;
            assert_close(
                block.as_slice(),
                expected.as_slice(),
                1e-14,
                "translational block",
            );
        }
    }

    /// The velocity formula (angular velocities walked down the tree) against
    /// the AD derivative of the position: `v = (dr/dq) qd + (dr/du) ud` for
    /// points in every frame.
    #[test]
    fn point_velocity_is_derivative_of_position() {
        for r in [boxfish(), cart_arm()] {
            let (n, m) = (r.n(), r.m());
            let mut rng = Rng(7);
            for _ in 0..20 {
                let q = rng.vec(n, -1.5, 1.5);
                let qd = rng.vec(n, -1.0, 1.0);
                let u = rng.vec(m, -1.0, 1.0);
                let ud = rng.vec(m, -3.0, 3.0);
                for frame in 0..r.spec().frames.len() {
                    let p = [
                        rng.uniform(-0.2, 0.2),
                        rng.uniform(-0.2, 0.2),
                        rng.uniform(-0.2, 0.2),
                    ];
                    let v = r.point_velocity(frame, p, &q, &qd, &u, &ud);
                    let from_jac = r.point_jacobian(frame, p, &q, &u)
                        * DVector::from_column_slice(&qd)
                        + r.point_input_jacobian(frame, p, &q, &u)
                            * DVector::from_column_slice(&ud);
                    assert_close(&v, from_jac.as_slice(), 1e-13, "point velocity");
                }
            }
        }
    }

    /// The Euler-Lagrange left-hand side by a route that shares no code with
    /// the Hessian: the generalized momentum `p = dL/dqd` (a gradient)
    /// differentiated in time by central differences along a quadratic path.
    #[test]
    fn forcing_matches_momentum_rate() {
        let r = boxfish();
        let mut rng = Rng(8);
        let grad = |q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]| -> DVector<f64> {
            let (n, m) = (6, 3);
            let z =
                DVector::from_iterator(2 * (n + m), q.iter().chain(qd).chain(u).chain(ud).copied());
            num_dual::gradient(
                |z: DVector<DualDVec64>| {
                    let z = z.as_slice();
                    r.lagrangian_of(&Args {
                        q: &z[..n],
                        qd: &z[n..2 * n],
                        u: &z[2 * n..2 * n + m],
                        ud: &z[2 * n + m..],
                    })
                },
                &z,
            )
            .1
        };
        for _ in 0..10 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let qdd = rng.vec(6, -2.0, 2.0);
            let udd = rng.vec(3, -20.0, 20.0);
            let at = |t: f64| {
                let path = |x: &[f64], xd: &[f64], xdd: &[f64]| -> (Vec<f64>, Vec<f64>) {
                    (
                        (0..x.len())
                            .map(|i| x[i] + xd[i] * t + 0.5 * xdd[i] * t * t)
                            .collect(),
                        (0..x.len()).map(|i| xd[i] + xdd[i] * t).collect(),
                    )
                };
                let (qt, qdt) = path(&q, &qd, &qdd);
                let (ut, udt) = path(&u, &ud, &udd);
                grad(&qt, &qdt, &ut, &udt)
            };
            let h = 1e-4;
            let dp = (at(h).rows(6, 6) - at(-h).rows(6, 6)) / (2.0 * h);
            let dl_dq = at(0.0).rows(0, 6).into_owned();
            let lhs = dp - dl_dq; // = M qdd - forcing
            let (mass, forcing) = r.dynamics(&q, &qd, &u, &ud, &udd);
            let rhs = mass * DVector::from_column_slice(&qdd) - forcing;
            assert_close(lhs.as_slice(), rhs.as_slice(), 1e-7, "Euler-Lagrange");
        }
    }

    /// The hand-written kinematics of `boxfish_forces` against the spec's
    /// frame tree, and the Lagrangian against docs/model.md 4 written out.
    #[test]
    fn boxfish_hand_kinematics_match_frame_tree() {
        let r = boxfish();
        let mut rng = Rng(9);
        let frames = ["fin_L", "fin_R", "tail"].map(|n| r.spec().frame_index(n).unwrap());
        let ls = ["l_L", "l_R", "l_T"].map(|n| r.parameter(n).unwrap());
        let body = r.spec().frame_index("body").unwrap();
        for _ in 0..20 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let f = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
            let mut kinetic = 0.0;
            let vb = [qd[0], qd[1], qd[2]];
            let wb = r.frame_angular_velocity(body, &q, &qd, &u, &ud);
            let ib = ["I_bx", "I_by", "I_bz"].map(|n| r.parameter(n).unwrap());
            kinetic += 0.5 * r.parameter("m_b").unwrap() * vb.iter().map(|x| x * x).sum::<f64>();
            kinetic += 0.5 * (0..3).map(|k| ib[k] * wb[k] * wb[k]).sum::<f64>();
            for (i, name) in ["L", "R", "T"].iter().enumerate() {
                let cp = [-ls[i], 0.0, 0.0];
                let pos = r.point_position(frames[i], cp, &q, &u);
                let vel = r.point_velocity(frames[i], cp, &q, &qd, &u, &ud);
                assert_close(&f.fins[i].position, &pos, 1e-14, "fin C.P. position");
                assert_close(&f.fins[i].velocity, &vel, 1e-13, "fin C.P. velocity");
                // docs/model.md 2: omega_i^i = H_i^T (omega_b + w_i).
                let mut w = Vector3::from(wb);
                let h = if i == 2 {
                    w.z += ud[i];
                    rz(u[i])
                } else {
                    w.y += ud[i];
                    ry(u[i])
                };
                let wi = h.transpose() * w;
                let omega = r.frame_angular_velocity(frames[i], &q, &qd, &u, &ud);
                assert_close(&omega, wi.as_slice(), 1e-13, "fin angular velocity");
                let m = r.parameter(&format!("m_{name}")).unwrap();
                let inertia =
                    ["x", "y", "z"].map(|a| r.parameter(&format!("I_{name}{a}")).unwrap());
                kinetic += 0.5 * m * vel.iter().map(|x| x * x).sum::<f64>();
                kinetic += 0.5 * (0..3).map(|k| inertia[k] * wi[k] * wi[k]).sum::<f64>();
            }
            let l = r.lagrangian(&q, &qd, &u, &ud);
            assert!(
                (l - kinetic).abs() <= 1e-13 * kinetic,
                "L = {l}, written out {kinetic}"
            );
        }
    }

    /// docs/model.md 3a, last point: in the paper's regime (body not rotating,
    /// moving forward, `v_bf + beta l thetad sin(theta) > 0`, sgn(alpha) =
    /// sgn(thetad)) the two laws give the same AoA, and the same force once
    /// both use the speed of the same velocity triangle.
    #[test]
    fn fin_laws_agree_in_the_papers_regime() {
        for beta in [1.0, 0.6] {
            let mut r = boxfish();
            for name in ["beta_L", "beta_R", "beta_T"] {
                r.set_parameter(name, beta).unwrap();
            }
            let ls = ["l_L", "l_R", "l_T"].map(|n| r.parameter(n).unwrap());
            let areas = ["S_L", "S_R", "S_T"].map(|n| r.parameter(n).unwrap());
            let mut rng = Rng(10);
            let mut checked = 0;
            let mut skipped_sign = 0;
            for _ in 0..200 {
                let mut q = rng.vec(6, -1.0, 1.0);
                q[3] = rng.uniform(-1.0, 1.0);
                q[4] = rng.uniform(-1.0, 1.0);
                q[5] = rng.uniform(-3.0, 3.0);
                let speed = rng.uniform(0.02, 0.5);
                // Forward along the body's x axis, no rotation.
                let rot = rz(q[5]) * ry(q[4]) * rx(q[3]);
                let v = rot * Vector3::new(speed, 0.0, 0.0);
                let qd = vec![v.x, v.y, v.z, 0.0, 0.0, 0.0];
                let u = rng.vec(3, -0.7, 0.7);
                let ud = rng.vec(3, -6.0, 6.0);
                let qs = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
                let paper = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::Paper, WakeLaw::None);
                for i in 0..3 {
                    let den = speed + beta * ls[i] * ud[i] * u[i].sin();
                    if den <= 0.0 {
                        continue;
                    }
                    let (a, b) = (&qs.fins[i], &paper.fins[i]);
                    assert!(
                        (a.alpha - b.alpha).abs() <= 1e-12 * b.alpha.abs().max(1e-3),
                        "beta {beta}, fin {i}: alpha {} (quasi-steady) vs {} (paper)",
                        a.alpha,
                        b.alpha
                    );
                    if sgn(a.alpha) != sgn(ud[i]) {
                        skipped_sign += 1;
                        continue;
                    }
                    // Quasi-steady uses |c| (the beta-slowed triangle), the
                    // paper |v_i|: compare F / speed^2. The tolerance is
                    // relative to the force scale 0.5 rho S C_Lmax v^2, not to
                    // |F| alone: near alpha = 0 the AoA is a cancellation
                    // (theta_i + atan(..) ~ 0), F ~ alpha, and the two routes
                    // round alpha differently by ~1e-17 rad.
                    let scale = 0.5
                        * r.parameter("rho").unwrap()
                        * areas[i]
                        * r.parameter("C_Lmax").unwrap();
                    let fa = Vector3::from(a.force) / (a.speed * a.speed);
                    let fb = Vector3::from(b.force) / (b.speed * b.speed);
                    assert!(
                        (fa - fb).norm() <= 1e-12 * (fb.norm() + scale),
                        "beta {beta}, fin {i}: F/v^2 {fa:?} (quasi-steady) vs {fb:?} (paper), alpha {}",
                        a.alpha
                    );
                    if beta == 1.0 {
                        assert!(
                            (a.speed - b.speed).abs() <= 1e-13 * b.speed,
                            "same triangle when beta = 1"
                        );
                        let (fa, fb) = (Vector3::from(a.force), Vector3::from(b.force));
                        let scale = scale * b.speed * b.speed;
                        assert!(
                            (fa - fb).norm() <= 1e-12 * (fb.norm() + scale),
                            "beta 1, fin {i}: {fa:?} vs {fb:?}, alpha {}",
                            a.alpha
                        );
                    } else {
                        // The default beta: same direction, magnitudes in the
                        // ratio of the two speeds squared, so not equal.
                        assert!(a.speed < b.speed);
                    }
                    checked += 1;
                }
            }
            println!("beta {beta}: {checked} fin checks, {skipped_sign} skipped on sign");
            assert!(
                checked >= 200,
                "only {checked} fin checks ran (beta {beta}, {skipped_sign} skipped on sign)"
            );
        }
    }

    /// With the default beta = 0.6 the paper's `v_if = |v_i|` is not the
    /// speed of the triangle its AoA comes from: the forces differ by
    /// `|c|^2 / |v_i|^2` (documented, not hidden).
    #[test]
    fn paper_speed_is_the_full_velocity() {
        let r = boxfish();
        let q = vec![0.0; 6];
        let qd = vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let u = vec![0.0, 0.0, 0.2];
        let ud = vec![0.0, 0.0, 2.0];
        let qs = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
        let paper = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::Paper, WakeLaw::None);
        let v = Vector3::from(paper.fins[2].velocity).norm();
        assert_eq!(paper.fins[2].speed, v);
        assert!(
            qs.fins[2].speed < v,
            "the beta-slowed flow is slower than the fin"
        );
        assert!(Vector3::from(qs.fins[2].force).norm() < Vector3::from(paper.fins[2].force).norm());
    }

    #[test]
    fn tail_beat_gives_thrust() {
        let r = boxfish();
        let q = vec![0.0; 6];
        let qd = vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let u = vec![0.0; 3];
        for thetad in [0.1, 1.0, 5.0] {
            let ud = vec![0.0, 0.0, thetad];
            let f = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
            // At zero attitude the body x axis is the earth X axis.
            assert!(
                f.fins[2].force[0] > 0.0,
                "thetad_T = {thetad}: tail force {:?}",
                f.fins[2].force
            );
            assert!(f.fins[2].alpha > 0.0);
            // The beating tail's lateral force opposes its motion (tail tip
            // moving to -y for thetad > 0 with the tail behind the joint).
            assert!(f.fins[2].force[1] > 0.0);
            // Still pectoral fins in a forward flow see alpha = 0: no force.
            assert_eq!(f.fins[0].force, [0.0; 3]);
            // Eq. 11: surge drag 0.5 rho C_Dxy S_xy v^2, against the motion.
            let p = |n: &str| r.parameter(n).unwrap();
            let drag = -0.5 * p("rho") * p("C_Dxy") * p("S_xy") * 0.1 * 0.1;
            assert_close(&f.body_drag, &[drag, 0.0, 0.0], 1e-15, "body drag");
        }
    }

    #[test]
    fn robot_at_rest_has_no_forces_and_no_nan() {
        let r = boxfish();
        let mut rng = Rng(11);
        for k in 0..10 {
            let (mut q, _, mut u, _) = boxfish_state(&mut rng);
            if k == 0 {
                q = vec![0.0; 6];
                u = vec![0.0; 3];
            }
            let (qd, ud) = (vec![0.0; 6], vec![0.0; 3]);
            for law in [FinLaw::QuasiSteady, FinLaw::Paper] {
                let f = r.boxfish_forces(&q, &qd, &u, &ud, law, WakeLaw::None);
                assert!(
                    f.q_forces.iter().all(|x| *x == 0.0),
                    "{law:?}: Q = {}",
                    f.q_forces
                );
                assert_eq!(f.body_drag, [0.0; 3]);
                for fin in &f.fins {
                    assert_eq!(fin.force, [0.0; 3], "{law:?}");
                    assert!(fin.alpha.is_finite() && fin.speed == 0.0);
                }
            }
            let forcing = r.forcing(&q, &qd, &u, &ud, &[0.0; 3]);
            assert!(
                forcing.iter().all(|x| *x == 0.0),
                "forcing at rest {forcing}"
            );
        }
    }

    #[test]
    fn paper_law_guards_its_atan() {
        assert_eq!(atan_folded(0.0, 0.0), 0.0);
        assert_eq!(atan_folded(2.0, 0.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(atan_folded(-2.0, 0.0), -std::f64::consts::FRAC_PI_2);
        assert_eq!(sgn(0.0), 0.0);
        // A fin beating with the body at rest: den = 0 at theta_i = 0.
        let r = boxfish();
        let f = r.boxfish_forces(
            &[0.0; 6],
            &[0.0; 6],
            &[0.0; 3],
            &[1.0, -1.0, 2.0],
            FinLaw::Paper,
            WakeLaw::None,
        );
        for fin in &f.fins {
            assert!(
                fin.force.iter().all(|x| x.is_finite())
                    && fin.alpha.abs() == std::f64::consts::FRAC_PI_2
            );
        }
        assert!(f.q_forces.iter().all(|x| x.is_finite()));
    }

    /// The spec's force laws evaluated by the reference give the boxfish's
    /// fluid forces written by hand, under every fin law and wake law (the
    /// zero-default heave drag and tail offset switched on, so that every
    /// line counts).
    #[test]
    fn spec_laws_give_the_hand_written_boxfish_forces() {
        let mut r = boxfish();
        for (name, value) in [("S_z", 0.012), ("C_Dz", 0.4), ("d", 0.01)] {
            r.set_parameter(name, value).unwrap();
        }
        assert_eq!(
            r.force_names(),
            ["L", "R", "T", "body", "wake_L", "wake_R", "wake_T"]
        );
        let fin_laws = [
            (0, FinLaw::QuasiSteady, "quasi-steady"),
            (1, FinLaw::Paper, "paper"),
            (2, FinLaw::None, "no-fin-force"),
        ];
        let wake_laws = [(0, WakeLaw::None), (1, WakeLaw::Lighthill)];
        let mut rng = Rng(12);
        let mut wake_seen = 0.0f64;
        for _ in 0..20 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            for (option, law, law_name) in fin_laws {
                for (wake_option, wake) in wake_laws {
                    let spec = r.applied_forces(&q, &qd, &u, &ud, &[option, wake_option]);
                    let hand = r.boxfish_forces(&q, &qd, &u, &ud, law, wake);
                    let what = format!("{law:?}, {wake:?}");
                    assert_close(
                        spec.q_forces.as_slice(),
                        hand.q_forces.as_slice(),
                        1e-13,
                        &what,
                    );
                    for (i, fin) in hand.fins.iter().enumerate() {
                        let f = &spec.forces[i];
                        assert_eq!(f.law, law_name);
                        assert_close(&f.force, &fin.force, 1e-13, &what);
                        assert_close(&f.position, &fin.position, 1e-14, &what);
                        assert_close(&f.velocity, &fin.velocity, 1e-14, &what);
                        let value = |o: &str| f.observed.iter().find(|x| x.0 == o).unwrap().1;
                        let d = (value("alpha") - fin.alpha + PI).rem_euclid(TAU) - PI;
                        assert!(
                            d.abs() < 1e-13,
                            "{what} alpha {} vs {}",
                            value("alpha"),
                            fin.alpha
                        );
                        assert!((value("speed") - fin.speed).abs() < 1e-14 * fin.speed.max(1.0));
                        // The wake force at the fin's trailing edge.
                        let w = &spec.forces[4 + i];
                        assert_close(&w.force, &hand.wake[i], 1e-13, &what);
                        wake_seen = wake_seen.max(w.force[0].abs());
                    }
                    if law == FinLaw::None {
                        assert!(hand.fins.iter().all(|f| f.force == [0.0; 3]));
                    }
                    assert_close(&spec.forces[3].force, &hand.body_drag, 1e-14, &what);
                    assert!(hand.body_drag[2] != 0.0, "heave drag switched on");
                }
            }
        }
        assert!(wake_seen > 0.0, "no wake force was ever compared");
    }

    /// The kinematic built-ins against the hand-written kinematics of the
    /// tail (docs/model.md 2): `vj = H^T (w x H cp)`, `vp` the body C.M.'s velocity,
    /// all in the tail's axes; the body's drag point is its origin, so its own
    /// rotation moves it not at all (`vj = 0`), and its parent is the earth.
    #[test]
    fn builtins_are_the_hand_written_kinematics() {
        let r = boxfish();
        let mut rng = Rng(13);
        for _ in 0..20 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let f = r.applied_forces(&q, &qd, &u, &ud, &[0, 0]);
            let rot = rz(q[5]) * ry(q[4]) * rx(q[3]);
            let h = rz(u[2]);
            let cp = Vector3::new(-r.parameter("l_T").unwrap(), 0.0, 0.0);
            let w = Vector3::z() * ud[2];
            let vj = h.transpose() * w.cross(&(h * cp));
            let v_b = Vector3::new(qd[0], qd[1], qd[2]);
            let vp = (rot * h).transpose() * v_b;
            let v = (rot * h).transpose() * Vector3::from(f.forces[2].velocity);
            let b = f.forces[2].builtins;
            assert_close(&b.vj, vj.as_slice(), 1e-14, "vj");
            assert_close(&b.vp, vp.as_slice(), 1e-14, "vp");
            assert_close(&b.v, v.as_slice(), 1e-14, "v");
            assert_eq!(b.joint, Some((u[2], ud[2])));
            let body = f.forces[3].builtins;
            assert_eq!((body.vj, body.vp, body.joint), ([0.0; 3], [0.0; 3], None));
            assert_close(&body.v, (rot.transpose() * v_b).as_slice(), 1e-14, "v body");
        }
    }

    /// A law evaluates over dual numbers too: the derivative of the quadratic
    /// surge drag `-1/2 rho C S v |v|` with respect to `v` is `-rho C S |v|`.
    #[test]
    fn law_force_is_generic_over_duals() {
        let r = boxfish();
        let body = r.force_names().iter().position(|n| *n == "body").unwrap();
        let p = |n: &str| r.parameter(n).unwrap();
        for v in [-0.7, 0.3] {
            let mut b: [num_dual::Dual64; 11] = std::array::from_fn(|_| 0.1.into());
            b[0] = num_dual::Dual64::from(v).derivative();
            let (f, observed) = r.law_force(body, 0, &b);
            assert!(observed.is_empty());
            let k = p("rho") * p("C_Dxy") * p("S_xy");
            assert!((f[0].re + 0.5 * k * v * v.abs()).abs() < 1e-15);
            assert!((f[0].eps + k * v.abs()).abs() < 1e-14, "{}", f[0].eps);
            assert_eq!((f[1].eps, f[2].eps), (0.0, 0.0));
        }
    }

    /// Like the generator, the reference refuses a law that reads the joint
    /// of a frame that has none (the body has three rotations).
    #[test]
    fn a_joint_law_needs_a_frame_with_one_rotation() {
        let text = boxfish_model_spec::BOXFISH_SPEC.replace(
            "\"F_x = -1/2*rho*C_Dxy*S_xy*v_x*abs(v_x)\"",
            "\"F_x = -1/2*rho*C_Dxy*S_xy*v_x*abs(v_x)*sign(joint_rate)\"",
        );
        assert_ne!(text, boxfish_model_spec::BOXFISH_SPEC);
        let spec = Spec::parse("wrong.toml", &text).unwrap();
        let e = Reference::new(&spec).unwrap_err();
        assert!(e.contains("exactly 1 needed"), "{e}");
    }
}
