//! The one interface between a generated model and the runtime.
//!
//! Every spec's generated module implements [`Model`]: what its coordinates,
//! inputs, parameters, selectors and observed outputs are called (a
//! [`ModelInfo`]), the model's parameter values and law choices, and the
//! equations of motion `M qdd = rhs` at a [`Point`]. The runtime is written
//! against this trait only, so a new spec runs with no Rust edit.
//!
//! [`support`] holds the few helpers the generated code calls (rotations,
//! the guarded `sgn` and `atan`), once for every model.

pub mod scalar;
pub mod support;

pub use scalar::{LANES, Lanes, Scalar};

/// A model parameter as the spec declares it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterInfo {
    /// Spec name (`l_T`, `C_Lmax`, ...).
    pub name: &'static str,
    /// SI unit, as text (`kg m^2`).
    pub unit: &'static str,
    /// One-line note from the spec, with its `[choice]` mark where it has one.
    pub doc: &'static str,
    /// The spec's value, in SI.
    pub default: f64,
    /// The values a run may set, SI: `[low, high]`, `low` itself excluded
    /// when `open_low` (the spec's `range`, or its default: a mass, length,
    /// area, inertia or density is positive, anything else free).
    pub low: f64,
    pub high: f64,
    pub open_low: bool,
}

/// A run-time choice between force laws (for example the fin law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectorInfo {
    /// Spec name (`fin_law`).
    pub name: &'static str,
    /// One-line note from the spec.
    pub doc: &'static str,
    /// The options' names, the default first.
    pub options: &'static [&'static str],
}

/// A named set of parameter values and law choices declared by the spec
/// (for example the fluid models of docs/model.md 3d).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetInfo {
    /// Preset name (`reactive`).
    pub name: &'static str,
    /// One-line note from the spec.
    pub doc: &'static str,
    /// Parameter names with their values in SI.
    pub parameters: &'static [(&'static str, f64)],
    /// Selector names with the chosen option.
    pub selectors: &'static [(&'static str, &'static str)],
}

/// One observed output: a quantity the equations eliminate but a user may
/// want to plot (a force, a point's velocity, an angle of attack, ...).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservedInfo {
    /// Field name (`F_T`, `alpha_T`, `omega_body`).
    pub name: &'static str,
    /// What it is, with its unit.
    pub doc: &'static str,
    /// 1 for a scalar, 3 for a vector (x, y, z), `n` for the generalized forces `Q`.
    pub len: usize,
}

/// Everything about a model that is names and sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// The model's name: its spec's file stem.
    pub name: &'static str,
    /// One-line description from the spec.
    pub doc: &'static str,
    /// Nose to tail, m, where the spec gives it (`[model] body_length`):
    /// speeds in body lengths per second.
    pub body_length: Option<f64>,
    /// Generalized coordinates, in the order of every `q`.
    pub coordinates: &'static [&'static str],
    /// Their units (`m`, `rad`).
    pub coordinate_units: &'static [&'static str],
    /// Their rates (`Xd`), in the order of every `qd`.
    pub rates: &'static [&'static str],
    /// Their accelerations (`Xdd`), in the order of `qdd`.
    pub accelerations: &'static [&'static str],
    /// Prescribed inputs (joint angles), in the order of every `u`.
    pub inputs: &'static [&'static str],
    /// Their units.
    pub input_units: &'static [&'static str],
    /// The inputs' rates (`thetad_T`), in the order of every `ud`.
    pub input_rates: &'static [&'static str],
    /// The inputs' accelerations (`thetadd_T`), in the order of every `udd`.
    pub input_accelerations: &'static [&'static str],
    /// The torque (force, for a sliding input) each input's motor supplies,
    /// `tau_<input suffix>` (`tau_T`), in the order of [`Model::joint_torques`].
    pub torques: &'static [&'static str],
    /// Parameters, in declaration order.
    pub parameters: &'static [ParameterInfo],
    /// Run-time force-law selectors.
    pub selectors: &'static [SelectorInfo],
    /// Named presets, in name order.
    pub presets: &'static [PresetInfo],
    /// Observed outputs, in the order [`Model::observe`] writes them.
    pub observed: &'static [ObservedInfo],
    /// Frames, parents first; the first is the root (child of earth).
    pub frames: &'static [&'static str],
    /// Rigid bodies.
    pub bodies: &'static [&'static str],
    /// The parameter that is each body's mass, in the order of `bodies`.
    pub body_masses: &'static [&'static str],
    /// How the root frame moves: along earth X, Y, Z its origin is the
    /// coordinate with this index (when the spec's offset is exactly that
    /// coordinate), else fixed.
    pub root_position: [Option<usize>; 3],
    /// The root frame's elementary rotations in the spec's order
    /// (`R = R1 R2 ...`, own axes to earth): axis (0 = x, 1 = y, 2 = z) and
    /// the coordinate that is its angle. Empty when an angle is not a
    /// coordinate.
    pub root_rotations: &'static [(usize, usize)],
}

impl ModelInfo {
    /// Number of generalized coordinates.
    pub fn n(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of prescribed inputs.
    pub fn m(&self) -> usize {
        self.inputs.len()
    }

    /// Index of a coordinate by name.
    pub fn coordinate(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| *c == name)
    }

    /// Index of an input by name.
    pub fn input(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|c| *c == name)
    }

    /// Index of a parameter by name.
    pub fn parameter(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// Index of a selector by name.
    pub fn selector(&self, name: &str) -> Option<usize> {
        self.selectors.iter().position(|s| s.name == name)
    }

    /// Every combination of the selectors' options, as option indices in
    /// selector order, the last selector varying fastest (one empty
    /// combination for a model without selectors).
    pub fn selector_combinations(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new()];
        for s in self.selectors {
            out = out
                .into_iter()
                .flat_map(|c| {
                    (0..s.options.len()).map(move |o| {
                        let mut c = c.clone();
                        c.push(o);
                        c
                    })
                })
                .collect();
        }
        out
    }

    /// The coordinate of the root frame's rotation about the vertical (earth
    /// z) axis, when its first rotation is one: the heading.
    pub fn heading(&self) -> Option<usize> {
        self.root_rotations
            .first()
            .filter(|(axis, _)| *axis == 2)
            .map(|(_, c)| *c)
    }

    /// The root frame's rotation matrix (own axes to earth) at `q`.
    pub fn root_rotation(&self, q: &[f64]) -> [[f64; 3]; 3] {
        let mut r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for &(axis, c) in self.root_rotations {
            r = support::mat_mul(&r, &support::elementary(axis, q[c]));
        }
        r
    }

    /// Number of scalars [`Model::observe`] writes.
    pub fn observed_len(&self) -> usize {
        self.observed.iter().map(|o| o.len).sum()
    }

    /// Offset of an observed output in what [`Model::observe`] writes.
    pub fn observed_offset(&self, name: &str) -> Option<usize> {
        let mut at = 0;
        for o in self.observed {
            if o.name == name {
                return Some(at);
            }
            at += o.len;
        }
        None
    }
}

/// The state of the motion at one instant: coordinates and rates, and the
/// prescribed inputs with their first two time derivatives. Lengths are the
/// model's `n` (q, qd) and `m` (u, ud, udd). `Point<Lanes>` is the points
/// of [`LANES`] runs, one a lane.
#[derive(Debug, Clone, Copy)]
pub struct Point<'a, S = f64> {
    pub q: &'a [S],
    pub qd: &'a [S],
    pub u: &'a [S],
    pub ud: &'a [S],
    pub udd: &'a [S],
}

/// A generated model with its parameter values and law choices.
///
/// Slices passed in must have the lengths of [`ModelInfo`] (`n`, `m`,
/// `n * n`, [`ModelInfo::observed_len`]); a wrong length is a bug of the
/// caller and panics.
pub trait Model: Send + Sync + std::fmt::Debug {
    /// Names and sizes.
    fn info(&self) -> &'static ModelInfo;

    /// The value of parameter `index` (SI), in the order of `info().parameters`.
    fn parameter(&self, index: usize) -> f64;

    /// Set parameter `index` (SI).
    fn set_parameter(&mut self, index: usize, value: f64);

    /// The chosen option of selector `index`, as an index into its options.
    fn selector(&self, index: usize) -> usize;

    /// Choose option `option` of selector `index`.
    fn set_selector(&mut self, index: usize, option: usize);

    /// The equations of motion at one point: the mass matrix M (row-major,
    /// `n * n`, symmetric) and the right-hand side `forcing + Q` (`n`), so
    /// that `M qdd = rhs` (eqs. 15-16).
    /// One pass of the generated `equations_of_motion` (common subexpressions
    /// shared across M, the forcing and Q).
    fn equations_of_motion(&self, x: &Point, mass: &mut [f64], rhs: &mut [f64]);

    /// [`Model::equations_of_motion`] of [`LANES`] runs at once, one a lane
    /// (the same parameters and laws for every lane): each lane's M and
    /// right-hand side are bit for bit those of its own evaluation. This
    /// default evaluates lane by lane; a generated model evaluates its
    /// generic equations on [`Lanes`] (SIMD arithmetic).
    fn equations_of_motion_lanes(&self, x: &Point<Lanes>, mass: &mut [Lanes], rhs: &mut [Lanes]) {
        let lanes = |v: &[Lanes], i: usize| -> Vec<f64> { v.iter().map(|l| l.lane(i)).collect() };
        let (n, m) = (x.q.len(), mass.len());
        let mut out: Vec<(Vec<f64>, Vec<f64>)> = Vec::with_capacity(LANES);
        for i in 0..LANES {
            let (q, qd, u, ud, udd) = (
                lanes(x.q, i),
                lanes(x.qd, i),
                lanes(x.u, i),
                lanes(x.ud, i),
                lanes(x.udd, i),
            );
            let point = Point {
                q: &q,
                qd: &qd,
                u: &u,
                ud: &ud,
                udd: &udd,
            };
            let (mut mi, mut ri) = (vec![0.0; m], vec![0.0; n]);
            self.equations_of_motion(&point, &mut mi, &mut ri);
            out.push((mi, ri));
        }
        for (k, v) in mass.iter_mut().enumerate() {
            *v = Lanes::new(std::array::from_fn(|i| out[i].0[k]));
        }
        for (k, v) in rhs.iter_mut().enumerate() {
            *v = Lanes::new(std::array::from_fn(|i| out[i].1[k]));
        }
    }

    /// The same from the three separate generated functions `mass_matrix`,
    /// `forcing` and `generalized_forces` (equal to [`Model::equations_of_motion`]
    /// to rounding): for tests, and for the benchmark that compares the two.
    fn equations_of_motion_separate(&self, x: &Point, mass: &mut [f64], rhs: &mut [f64]);

    /// The observed outputs at one point, flattened in the order of
    /// `info().observed` (vectors as x, y, z).
    fn observe(&self, x: &Point, out: &mut [f64]);

    /// The torque each input's motor supplies to follow the prescribed
    /// motion (`m`, input order, named by `info().torques`):
    /// `tau_j = d/dt(dL/dud_j) - dL/du_j - Q_uj`, where `qdd` (`n`) are the
    /// accelerations the equations of motion give at `x` and `Q_uj` is the
    /// applied forces' load on input j.
    fn joint_torques(&self, x: &Point, qdd: &[f64], out: &mut [f64]);
    /// The Lagrangian L = T - V.
    fn lagrangian(&self, x: &Point) -> f64;

    /// The kinetic energy T = L + V of the bodies and of the water they carry
    /// (the fluid-energy terms times their scale): what the CSV's `E_kin`
    /// reports. It is not `qd . dL/dqd - L` over the coordinates, which
    /// equals T only while the joints are still.
    fn kinetic_energy(&self, x: &Point) -> f64;

    /// The generalized momenta dL/dqd.
    fn momenta(&self, x: &Point, out: &mut [f64]);

    /// A copy behind a new box (models are values: a sweep clones one per run).
    fn boxed(&self) -> Box<dyn Model>;

    /// The concrete model, for typed access (`downcast_ref::<Boxfish>()`
    /// gives its `Parameters` struct and law enums).
    fn as_any(&self) -> &dyn std::any::Any;

    /// A parameter's value by name.
    fn parameter_by_name(&self, name: &str) -> Option<f64> {
        self.info().parameter(name).map(|i| self.parameter(i))
    }

    /// The chosen option's name of a selector, by the selector's name.
    fn selector_by_name(&self, name: &str) -> Option<&'static str> {
        let info = self.info();
        let i = info.selector(name)?;
        Some(info.selectors[i].options[self.selector(i)])
    }
}

impl Clone for Box<dyn Model> {
    fn clone(&self) -> Self {
        self.boxed()
    }
}
