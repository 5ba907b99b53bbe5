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
//! ([`Reference::applied_forces`]): the reference resolves the names of each
//! law's syntax trees (parsed by the spec's loader) to slots and walks them
//! ([`crate::eval`], a numeric evaluator, no algebra), binds the kinematic
//! built-ins from its own kinematics, and takes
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
use boxfish_model_spec::{Axis, Spec, Term};

pub use crate::applied::{AppliedForce, AppliedForces, Builtins};
pub use crate::boxfish_forces::{BoxfishForces, FinForce, FinLaw, WakeLaw};
use crate::eval::{self, Slotted};
pub use crate::kinematics::FrameMotion;
use crate::laws::{Argument, EnergyDef, LawProgram, compile_energy, compile_law};
use crate::vectors::check_len;
use num_dual::DualNum;

/// What a spec symbol stands for, resolved once so that evaluation never
/// looks names up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Symbol {
    Coordinate(usize),
    Input(usize),
    Parameter(usize),
}

/// A resolved [`Term`]: `coefficient * symbol`, or the plain number
/// `coefficient` when `symbol` is `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scaled {
    pub(crate) coefficient: f64,
    pub(crate) symbol: Option<Symbol>,
}

/// A resolved [`boxfish_model_spec::Frame`].
#[derive(Debug, Clone)]
pub(crate) struct FrameDef {
    pub(crate) parent: Option<usize>,
    pub(crate) offset: [Scaled; 3],
    pub(crate) rotations: Vec<(Axis, Symbol)>,
}

impl FrameDef {
    /// The rotations by a coordinate or an input (a parameter's is fixed).
    pub(crate) fn moving(&self) -> impl Iterator<Item = &(Axis, Symbol)> {
        self.rotations
            .iter()
            .filter(|(_, a)| !matches!(a, Symbol::Parameter(_)))
    }

    /// The one moving rotation's angle, when there is exactly one: a law's joint.
    pub(crate) fn joint(&self) -> Option<Symbol> {
        let mut moving = self.moving();
        match (moving.next(), moving.next()) {
            (Some(&(_, a)), None) => Some(a),
            _ => None,
        }
    }
}

/// A resolved [`boxfish_model_spec::Body`]: parameter indices for mass and
/// inertia, so that [`Reference::set_parameter`] takes effect everywhere.
#[derive(Debug, Clone)]
pub(crate) struct BodyDef {
    pub(crate) frame: usize,
    pub(crate) mass: usize,
    pub(crate) inertia: [usize; 3],
    /// `I_xy`, `I_xz`, `I_yz`, when the spec gives products of inertia.
    pub(crate) products: Option<[usize; 3]>,
    pub(crate) center_of_mass: [Scaled; 3],
}

/// The numeric Euler-Lagrange reference for one spec and one set of
/// parameter values.
#[derive(Debug, Clone)]
pub struct Reference {
    pub(crate) spec: Spec,
    /// Parameter values in SI, in the spec's order.
    pub(crate) values: Vec<f64>,
    pub(crate) frames: Vec<FrameDef>,
    pub(crate) bodies: Vec<BodyDef>,
    pub(crate) laws: Vec<LawProgram>,
    pub(crate) forces: Vec<ForceDef>,
    pub(crate) energies: Vec<EnergyDef>,
    /// The parameter that multiplies every fluid-energy term, if any.
    pub(crate) energy_scale: Option<usize>,
}

/// A resolved [`boxfish_model_spec::Force`].
#[derive(Debug, Clone)]
pub(crate) struct ForceDef {
    pub(crate) name: String,
    pub(crate) frame: usize,
    pub(crate) point: [Scaled; 3],
    /// Index into the spec's selectors, when a selector picks the law.
    pub(crate) selector: Option<usize>,
    /// Indices into `Reference::laws`: one law, or the selector's options.
    pub(crate) laws: Vec<usize>,
    /// In the order of the law's arguments (the options share them).
    pub(crate) arguments: Vec<Argument>,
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
                products: match &b.products {
                    Some([xy, xz, yz]) => Some([parameter(xy)?, parameter(xz)?, parameter(yz)?]),
                    None => None,
                },
                center_of_mass: vector(&b.center_of_mass)?,
            });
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
                if laws[l].uses_joint && frames[f.frame].joint().is_none() {
                    return Err(format!(
                        "force `{}`: law `{}` reads the joint angle or rate, but frame `{}` has {} moving rotations (exactly 1 needed)",
                        f.name,
                        laws[l].name,
                        spec.frames[f.frame].name,
                        frames[f.frame].moving().count()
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

    pub(crate) fn check_sizes(&self, q: &[f64], qd: Option<&[f64]>, u: &[f64], ud: Option<&[f64]>) {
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
}

impl Reference {
    /// The value table of a law (see [`crate::laws::compile_definitions`]): `builtins`,
    /// the arguments, the parameters, then each definition in turn.
    pub(crate) fn evaluate<T: DualNum<f64>>(
        &self,
        builtins: Vec<T>,
        arguments: &[Argument],
        definitions: &[Slotted],
    ) -> Vec<T> {
        let mut table = builtins;
        table.extend(arguments.iter().map(|a| match *a {
            Argument::Number(x) => T::from(x),
            Argument::Parameter(i) => T::from(self.values[i]),
        }));
        table.extend(self.values.iter().map(|&v| T::from(v)));
        for d in definitions {
            let value = eval::eval(d, &table);
            table.push(value);
        }
        table
    }
}
