//! A spec's rigid robot at parameter values: each frame a link holding at
//! most one body, reached from its parent by a fixed translation, a fixed
//! rotation (the frame's leading constant rotations) and then joints in the
//! spec's order (a coordinate or input in an offset is a slide along the
//! parent's axis, each elementary rotation a hinge about its axis, `R = R_1
//! R_2 ...`). The water, the force laws and the CPG are not part of it.

use boxfish_model_spec::{ShapeExpr, ShapeKind, Spec, Term, principal_moments, triangle_violation};

use crate::rotation::{self, IDENTITY, Matrix};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Along `axis`, by the variable (m).
    Slide,
    /// About `axis`, by the variable (rad).
    Hinge,
}

/// One joint: a coordinate or an input of the spec moving a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub kind: JointKind,
    /// Unit axis in the link's frame before this joint, after the link's
    /// fixed rotation (its sign is the term's: an offset `-X` slides along
    /// `-x` of the parent).
    pub axis: [f64; 3],
    /// The spec's coordinate or input.
    pub variable: String,
    /// True for a prescribed input (the CPG drives it in boxfish).
    pub input: bool,
}

/// A body's mass properties in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    pub body: String,
    pub mass: f64,
    pub center_of_mass: [f64; 3],
    /// The inertia tensor about the centre of mass, in the frame's axes.
    pub tensor: Matrix,
    /// The spec's shape at these parameters.
    pub shape: Option<Geometry>,
}

/// A body's spec shape at parameter values, in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    pub kind: ShapeKind,
    /// Full extents along x, y, z, m.
    pub size: [f64; 3],
    pub center: [f64; 3],
}

/// The thinnest a written geometry is, m (a plate of no thickness has an
/// extent 0 in the spec, which neither format takes).
pub const THINNEST: f64 = 1e-4;

impl Geometry {
    /// The full extents, none thinner than [`THINNEST`].
    pub fn extents(&self) -> [f64; 3] {
        self.size.map(|s| s.max(THINNEST))
    }

    /// A cylinder as the round one MJCF and URDF have: its axis, the mean
    /// of its two radii across it, and its length.
    pub fn round_cylinder(&self) -> Option<(usize, f64, f64)> {
        let ShapeKind::Cylinder(axis) = self.kind else {
            return None;
        };
        let a = axis.index();
        let e = self.extents();
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        Some((a, (e[b] + e[c]) / 4.0, e[a]))
    }
}

/// One frame of the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub name: String,
    /// Index in [`RigidRobot::links`]; `None` for the earth.
    pub parent: Option<usize>,
    /// The constant part of the origin, in the parent's axes.
    pub position: [f64; 3],
    /// The fixed rotation from this link's axes before its joints to the
    /// parent's: the product of the frame's constant rotations, which must
    /// come before its moving ones.
    pub orientation: Matrix,
    pub joints: Vec<Joint>,
    pub inertial: Option<Inertial>,
}

/// The rigid robot of a spec.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidRobot {
    pub name: String,
    pub links: Vec<Link>,
    /// The spec's coordinates, in order.
    pub coordinates: Vec<String>,
}

impl RigidRobot {
    /// `spec` at the values `value(name)` of its parameters. A body no rigid
    /// body can be (a principal inertia above the sum of the other two) is
    /// an error naming it and the value that makes it a thin plate.
    pub fn new(spec: &Spec, value: &dyn Fn(&str) -> f64) -> Result<RigidRobot, String> {
        let is_coordinate = |s: &str| spec.coordinates.iter().any(|c| c.name == s);
        let is_input = |s: &str| spec.inputs.iter().any(|c| c.name == s);
        let mut links: Vec<Link> = Vec::new();
        for f in &spec.frames {
            let mut position = [0.0; 3];
            let mut joints = Vec::new();
            for (k, t) in f.offset.iter().enumerate() {
                match term(t, &is_coordinate, &is_input) {
                    TermKind::Constant => position[k] = constant(t, value),
                    TermKind::Variable(name, input) => {
                        if t.coefficient.abs() != 1.0 {
                            return Err(format!(
                                "frame `{}`: offset {} is {} times `{name}`; a joint moves by its variable itself",
                                f.name,
                                ["x", "y", "z"][k],
                                t.coefficient
                            ));
                        }
                        let mut axis = [0.0; 3];
                        axis[k] = t.coefficient;
                        joints.push(Joint {
                            kind: JointKind::Slide,
                            axis,
                            variable: name,
                            input,
                        });
                    }
                }
            }
            let mut orientation = IDENTITY;
            for r in &f.rotations {
                if r.constant {
                    if joints.iter().any(|j| j.kind == JointKind::Hinge) {
                        return Err(format!(
                            "frame `{}`: the fixed rotation by `{}` comes after a joint; these formats turn a link by a fixed rotation before its joints only",
                            f.name, r.angle
                        ));
                    }
                    orientation = rotation::mul(
                        &orientation,
                        &rotation::elementary(r.axis.index(), value(&r.angle)),
                    );
                    continue;
                }
                let mut axis = [0.0; 3];
                axis[r.axis.index()] = 1.0;
                joints.push(Joint {
                    kind: JointKind::Hinge,
                    axis,
                    variable: r.angle.clone(),
                    input: is_input(&r.angle),
                });
            }
            // A slide along the parent's axis a is along O^T a after the fixed rotation O.
            for j in joints.iter_mut().filter(|j| j.kind == JointKind::Slide) {
                j.axis = rotation::apply(&rotation::transpose(&orientation), j.axis);
            }
            links.push(Link {
                name: f.name.clone(),
                parent: f.parent,
                position,
                orientation,
                joints,
                inertial: None,
            });
        }
        for b in &spec.bodies {
            let link = &mut links[b.frame];
            if let Some(other) = &link.inertial {
                return Err(format!(
                    "bodies `{}` and `{}` share the frame `{}`; these formats take one body per link",
                    other.body, b.name, link.name
                ));
            }
            let tensor = b.tensor(|n| value(n));
            // Without products these are the diagonal itself, axis by axis.
            let inertia = principal_moments(tensor);
            if let Some(a) = triangle_violation(inertia) {
                let (o1, o2) = ((a + 1) % 3, (a + 2) % 3);
                if b.products.is_some() {
                    // Moments about turned axes: no one parameter is the fix.
                    return Err(format!(
                        "body `{}`: its principal inertias ({:e}, {:e}, {:e} kg m^2) break the triangle inequality, {:e} > {:e} + {:e}: no rigid body has them, and MuJoCo refuses them",
                        b.name,
                        inertia[0],
                        inertia[1],
                        inertia[2],
                        inertia[a],
                        inertia[o1],
                        inertia[o2]
                    ));
                }
                // The fix: a thin plate, whose moment about its normal is the
                // sum of the other two. Its normal is the shape's thinnest
                // axis where the spec draws one, else the axis that is too large.
                let normal = b
                    .shape
                    .as_ref()
                    .map(|s| {
                        let size = [0, 1, 2].map(|k| s.size[k].value(&|n| value(n)));
                        (0..3)
                            .min_by(|&i, &j| size[i].total_cmp(&size[j]))
                            .unwrap_or(a)
                    })
                    .unwrap_or(a);
                let (n1, n2) = ((normal + 1) % 3, (normal + 2) % 3);
                return Err(format!(
                    "body `{}`: its principal inertias ({} = {:e}, {} = {:e}, {} = {:e} kg m^2) break the triangle inequality, \
                     `{}` > `{}` + `{}`: no rigid body has them, and MuJoCo refuses them. \
                     As a thin plate with its normal along {} (the shape's thinnest axis, where it has a shape): `--set {}={:e}`",
                    b.name,
                    b.inertia[0],
                    inertia[0],
                    b.inertia[1],
                    inertia[1],
                    b.inertia[2],
                    inertia[2],
                    b.inertia[a],
                    b.inertia[o1],
                    b.inertia[o2],
                    ["x", "y", "z"][normal],
                    b.inertia[normal],
                    inertia[n1] + inertia[n2]
                ));
            }
            let shape = b.shape.as_ref().map(|s| {
                let v = |e: &ShapeExpr| e.value(&|n| value(n));
                Geometry {
                    kind: s.kind.clone(),
                    size: [0, 1, 2].map(|k| v(&s.size[k])),
                    center: [0, 1, 2].map(|k| v(&s.center[k])),
                }
            });
            link.inertial = Some(Inertial {
                body: b.name.clone(),
                mass: value(&b.mass),
                center_of_mass: [0, 1, 2].map(|k| constant(&b.center_of_mass[k], value)),
                tensor,
                shape,
            });
        }
        Ok(RigidRobot {
            name: spec.name.clone(),
            links,
            coordinates: spec.coordinates.iter().map(|c| c.name.clone()).collect(),
        })
    }

    /// The children of link `i` (`None`: the earth's).
    pub fn children(&self, i: Option<usize>) -> impl Iterator<Item = usize> + '_ {
        (0..self.links.len()).filter(move |&k| self.links[k].parent == i)
    }

    /// Whether link `i` moves freely in space: its origin is the coordinates
    /// `X, Y, Z` themselves and three rotations by coordinates about three
    /// different axes turn it (a floating base: MuJoCo's free joint).
    pub fn is_free(&self, i: usize) -> bool {
        let j = &self.links[i].joints;
        rotation::is_identity(&self.links[i].orientation)
            && j.len() == 6
            && j.iter().all(|j| !j.input)
            && (0..3).all(|k| j[k].kind == JointKind::Slide && j[k].axis[k] == 1.0)
            && j[3..].iter().all(|j| j.kind == JointKind::Hinge)
            && {
                let mut axes: Vec<usize> = j[3..]
                    .iter()
                    .map(|j| j.axis.iter().position(|a| *a != 0.0).unwrap_or(0))
                    .collect();
                axes.sort();
                axes == [0, 1, 2]
            }
    }
}

enum TermKind {
    Constant,
    /// A coordinate or input, and whether it is an input.
    Variable(String, bool),
}

fn term(
    t: &Term,
    is_coordinate: &dyn Fn(&str) -> bool,
    is_input: &dyn Fn(&str) -> bool,
) -> TermKind {
    match &t.symbol {
        Some(s) if is_coordinate(s) => TermKind::Variable(s.clone(), false),
        Some(s) if is_input(s) => TermKind::Variable(s.clone(), true),
        _ => TermKind::Constant,
    }
}

/// A term of numbers and a parameter, at the parameter's value.
fn constant(t: &Term, value: &dyn Fn(&str) -> f64) -> f64 {
    match &t.symbol {
        None => t.coefficient,
        Some(name) => t.coefficient * value(name),
    }
}
