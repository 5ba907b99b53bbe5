//! The validated spec: the types every consumer reads.

use std::collections::BTreeMap;
use std::ops::Range;

use crate::expr::Expr;
use crate::units::Dimension;
use crate::{SpecError, SpecWarning};

/// A coordinate or input: a name with its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub unit: String,
    pub doc: String,
}

/// A model parameter, its default in SI, and how the spec wrote it.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    /// Default value in SI units.
    pub value: f64,
    /// SI unit of `value`.
    pub si_unit: &'static str,
    /// The value and unit as written in the spec.
    pub written_value: f64,
    pub written_unit: String,
    pub doc: String,
    pub dimension: Dimension,
    /// The values a run may set, SI.
    pub range: ParameterRange,
}

/// The values a parameter may take, SI: `[low, high]`, the lower end left
/// out when `open_low`. Unless the spec gives a `range`, a mass, length,
/// area, inertia or density must be positive (`(0, inf]`) and anything
/// else is free; a spec gives a range for what may be zero or negative (a
/// joint's position behind the centre of mass, an area that is switched
/// off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterRange {
    pub low: f64,
    pub high: f64,
    pub open_low: bool,
}

impl ParameterRange {
    /// The range a parameter of this dimension has when its spec gives none.
    pub fn default_for(dimension: Dimension) -> ParameterRange {
        let positive = matches!(
            dimension,
            Dimension::Mass
                | Dimension::Length
                | Dimension::Area
                | Dimension::Inertia
                | Dimension::Density
        );
        ParameterRange {
            low: if positive { 0.0 } else { f64::NEG_INFINITY },
            high: f64::INFINITY,
            open_low: positive,
        }
    }

    /// The range in words, with the SI unit: `> 0 m`, `in [-inf, 0] m`.
    pub fn describe(&self, unit: &str) -> String {
        let unit = if unit == "1" {
            String::new()
        } else {
            format!(" {unit}")
        };
        if self.open_low && self.high == f64::INFINITY {
            format!("> {}{unit}", self.low)
        } else {
            let open = if self.open_low { '(' } else { '[' };
            format!("in {open}{}, {}]{unit}", self.low, self.high)
        }
    }

    pub fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.open_low {
                x > self.low
            } else {
                x >= self.low
            })
            && x <= self.high
    }
}

/// `coefficient * symbol`, or a plain number when `symbol` is `None`.
/// Frame offsets, points and centres of mass are vectors of such terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    pub coefficient: f64,
    pub symbol: Option<String>,
}

/// Axis of an elementary rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// An elementary rotation by a coordinate, an input or a parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Rotation {
    pub axis: Axis,
    pub angle: String,
    /// The angle is a parameter: the rotation is fixed in time (a joint's
    /// mounting, as a URDF's `rpy`), and adds nothing to the frame's
    /// angular velocity.
    pub constant: bool,
}

/// A frame attached to its parent. Frames are stored parents first.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub name: String,
    /// Index of the parent in [`Spec::frames`], `None` for the earth.
    pub parent: Option<usize>,
    /// Origin in the parent's coordinates.
    pub offset: [Term; 3],
    /// `R = R_1 * R_2 * ...` maps this frame's coordinates to the parent's.
    pub rotations: Vec<Rotation>,
    pub doc: String,
}

impl Frame {
    /// The rotations that move: by a coordinate or an input.
    pub fn moving_rotations(&self) -> impl Iterator<Item = &Rotation> {
        self.rotations.iter().filter(|r| !r.constant)
    }

    /// The frame's joint, when exactly one of its rotations moves: what a
    /// law's `joint_angle` and `joint_rate` read.
    pub fn joint(&self) -> Option<&Rotation> {
        let mut moving = self.moving_rotations();
        match (moving.next(), moving.next()) {
            (Some(r), None) => Some(r),
            _ => None,
        }
    }
}

/// A rigid body: its inertia tensor about the centre of mass in its
/// frame's axes is `[[I_xx, I_xy, I_xz], [I_xy, I_yy, I_yz], [I_xz, I_yz,
/// I_zz]]`, the diagonal `inertia` and, when the spec gives them, the
/// products `products` (the tensor's own entries, `I_xy = -sum m x y`, as a
/// URDF's `ixy`). Without products the frame's axes are the principal axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub frame: usize,
    pub mass: String,
    /// `I_xx`, `I_yy`, `I_zz`: parameter names.
    pub inertia: [String; 3],
    /// `I_xy`, `I_xz`, `I_yz`: parameter names.
    pub products: Option<[String; 3]>,
    pub center_of_mass: [Term; 3],
    /// How the body is drawn, when the spec says; never part of the dynamics.
    pub shape: Option<Shape>,
}

impl Body {
    /// The inertia tensor about the centre of mass in the frame's axes, with
    /// each parameter's value from `value`: the one place that lays the
    /// diagonal and the products out as a matrix.
    pub fn tensor(&self, value: impl Fn(&str) -> f64) -> [[f64; 3]; 3] {
        let d = self.inertia.each_ref().map(|n| value(n));
        let [xy, xz, yz] = match &self.products {
            Some(p) => p.each_ref().map(|n| value(n)),
            None => [0.0; 3],
        };
        [[d[0], xy, xz], [xy, d[1], yz], [xz, yz, d[2]]]
    }
}

/// How a body is drawn (never part of the dynamics).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// A solid box.
    Box,
    /// A solid ellipsoid: the largest one inside the box of the size.
    Ellipsoid,
    /// A solid elliptic cylinder along the axis, inside the box of the size.
    Cylinder(Axis),
    /// A thin box, drawn as a sheet (one extent may be 0).
    Plate,
}

impl ShapeKind {
    /// The spec's word for the kind.
    pub fn name(&self) -> &'static str {
        match self {
            ShapeKind::Box => "box",
            ShapeKind::Ellipsoid => "ellipsoid",
            ShapeKind::Cylinder(_) => "cylinder",
            ShapeKind::Plate => "plate",
        }
    }
}

/// One expression of a shape, as written, with where it is and its tree.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeExpr {
    /// The expression text, trimmed.
    pub text: String,
    /// Byte range of `text` in the spec file.
    pub span: Range<usize>,
    /// Dotted field path, e.g. `body[3].shape.size[1]`.
    pub field: String,
    /// The expression parsed, spans within `text`; its names are parameters.
    pub tree: Expr,
}

impl ShapeExpr {
    /// The value, SI, with `parameter(name)` the value of each parameter.
    pub fn value(&self, parameter: &dyn Fn(&str) -> f64) -> f64 {
        self.tree.value(&|n: &String| parameter(n))
    }
}

/// A body's drawing shape: a solid of `kind` filling a box of `size` about
/// `center`, in the body frame's axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    pub kind: ShapeKind,
    /// Full extents along the body frame's x, y, z, m.
    pub size: [ShapeExpr; 3],
    /// Centre in the body frame, m (the body's centre of mass when the spec gives none).
    pub center: [ShapeExpr; 3],
}

/// One line `name = expression` of a force law.
#[derive(Debug, Clone, PartialEq)]
pub struct Definition {
    pub name: String,
    pub expression: String,
    /// Byte range of the expression text in the spec file.
    pub span: Range<usize>,
    /// Dotted field path, for error messages.
    pub field: String,
    /// The expression parsed, spans within `expression`: what the numeric
    /// reference evaluates.
    pub tree: Expr,
}

/// A force law: definitions that end in `F_x, F_y, F_z`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceLaw {
    pub name: String,
    pub doc: String,
    pub arguments: Vec<String>,
    pub observed: Vec<String>,
    pub definitions: Vec<Definition>,
}

/// A fluid-energy law: definitions that end in the kinetic energy `T` of
/// the water a frame carries, from [`ENERGY_BUILTINS`], its arguments and
/// the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyLaw {
    pub name: String,
    pub doc: String,
    pub arguments: Vec<String>,
    pub definitions: Vec<Definition>,
}

/// A fluid-energy term of the Lagrangian: a law applied to one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FluidEnergy {
    pub name: String,
    pub frame: usize,
    /// Index into [`Spec::energy_laws`].
    pub law: usize,
    /// Argument name -> parameter name or number, as text.
    pub arguments: BTreeMap<String, String>,
    /// Byte range of the entry in the spec file, for errors found by algebra.
    pub span: Range<usize>,
    /// Dotted field path of the entry.
    pub field: String,
}

/// A named set of parameter values and law choices.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    pub name: String,
    pub doc: String,
    /// Parameter name and value in SI, in the spec's order of parameters.
    pub parameters: Vec<(String, f64)>,
    /// Selector name and the chosen option, in the spec's order of selectors.
    pub selectors: Vec<(String, String)>,
}

/// A force applied at a point of a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Force {
    pub name: String,
    pub frame: usize,
    pub point: [Term; 3],
    /// The selector that picks the law at run time, if any.
    pub selector: Option<String>,
    /// Indices into [`Spec::force_laws`]: one law, or a selector's options in order.
    pub laws: Vec<usize>,
    /// Argument name -> parameter name or number, as text.
    pub arguments: BTreeMap<String, String>,
}

/// A run-time choice between force laws.
#[derive(Debug, Clone, PartialEq)]
pub struct Selector {
    pub name: String,
    /// The option names, the default first.
    pub options: Vec<String>,
    /// The force law of each option: the option's own name, unless the
    /// selector's `laws` table maps it to another (so that two selectors may
    /// both offer `none`).
    pub laws: Vec<String>,
    pub doc: String,
}

/// How the generator derives a spec's equations (docs/model.md 12).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// The whole Lagrangian in closed form, differentiated by the CAS.
    ClosedForm,
    /// Each frame's velocities and accelerations as named quantities built
    /// from its parent's, each body's Euler-Poincare equation in its own
    /// twist, and the wrenches and composite inertias carried back to the
    /// coordinates.
    Recursive,
}

impl Route {
    /// The spec's word for the route.
    pub fn name(self) -> &'static str {
        match self {
            Route::ClosedForm => "closed-form",
            Route::Recursive => "recursive",
        }
    }
}

/// The spec's `[derivation]` table, with the defaults applied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Derivation {
    /// The route whose functions the model uses.
    pub route: Route,
    /// Whether the other route is emitted too, beside it, as the
    /// cross-check of the first (tests compare the two).
    pub cross_check: bool,
    /// Whether the spec names the route (else the generator may fall back
    /// to the closed form for a spec the recursive route cannot take).
    pub stated: bool,
}

/// The most frames for which the cross-check is emitted unless the spec
/// says otherwise: the closed-form route's derivation grows three to six
/// times per link (docs/performance.md) and is about half a minute at five
/// frames.
pub const CROSS_CHECK_MAX_FRAMES: usize = 5;

/// A validated model spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub path: String,
    pub text: String,
    pub name: String,
    pub doc: String,
    /// Nose to tail, m, when the spec gives it (`[model] body_length`).
    pub body_length: Option<f64>,
    pub coordinates: Vec<Variable>,
    pub inputs: Vec<Variable>,
    pub parameters: Vec<Parameter>,
    pub frames: Vec<Frame>,
    pub bodies: Vec<Body>,
    pub potential: String,
    pub selectors: Vec<Selector>,
    pub force_laws: Vec<ForceLaw>,
    pub forces: Vec<Force>,
    pub energy_laws: Vec<EnergyLaw>,
    /// Fluid kinetic-energy terms added to the Lagrangian, each times
    /// [`Spec::fluid_energy_scale`].
    pub fluid_energies: Vec<FluidEnergy>,
    /// The parameter that multiplies every fluid-energy term, if any.
    pub fluid_energy_scale: Option<String>,
    pub presets: Vec<Preset>,
    /// What loaded but deserves a look, in the order of the file.
    pub warnings: Vec<SpecWarning>,
    /// Which route derives the equations, and whether the other checks it.
    pub derivation: Derivation,
}

impl Spec {
    pub fn parameter(&self, name: &str) -> Option<&Parameter> {
        self.parameters.iter().find(|p| p.name == name)
    }

    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// An error at a byte range of this spec's text.
    pub fn error(&self, span: Range<usize>, field: &str, message: impl Into<String>) -> SpecError {
        SpecError::error(&self.path, &self.text, span, field, message)
    }
}
