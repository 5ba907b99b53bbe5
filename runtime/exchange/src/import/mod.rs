//! A URDF as a boxfish spec (TOML text), in stages: [`tree`] checks the
//! link tree, [`mass`] moves and merges mass properties, this file decides
//! each frame, body and parameter, and [`text`] writes them.
//!
//! [`with_overlay`] then adds what a URDF has no words for: the force laws.
//!
//! Links become bodies (mass, full inertia tensor, centre of mass), joints
//! frames: a joint's origin is the frame's offset and its `rpy` fixed
//! rotations (parameters), then the joint itself, a prescribed input or,
//! with `free`, a coordinate. A root link with mass gets a floating base
//! (X, Y, Z and the angles psi, theta, phi, as the fish have); fixed joints
//! merge their child into the parent. A joint axis that is not `+x`, `+y`
//! or `+z` turns the link's frame so that it is (docs/exchange.md): the
//! link's inertia and its children's origins are written in the turned
//! axes.

mod mass;
mod overlay;
mod text;
mod tree;

pub use overlay::with_overlay;

use std::collections::BTreeSet;

use mass::Mass;
use text::{Body, Frame, Parameter, Shape, SpecText, Variable};
use tree::{Source, Tree};

use crate::rotation::{self, IDENTITY, Matrix};

/// What to import and how.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// The spec's `[model] name`.
    pub name: String,
    /// Joints that become coordinates (free, moved by the dynamics) rather
    /// than prescribed inputs.
    pub free: Vec<String>,
}

/// Relative size of a product of inertia (against the largest moment) below
/// which it is rounding, not a product.
const PRODUCT_TOLERANCE: f64 = 1e-12;

/// A fixed rotation's angle below which it is rounding (rad): the turned
/// axes of a joint are products of rotations, and a zero angle is written
/// as no rotation at all.
const ANGLE_TOLERANCE: f64 = 1e-12;

const AXES: [&str; 3] = ["x", "y", "z"];

/// A name the spec language takes: letters, digits and `_`, not starting with a digit.
fn identifier(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'n');
    }
    out
}

/// Where a link sits: the link whose frame it is fixed in (itself for a
/// link that a moving joint or nothing attaches) and its pose there, in
/// the URDF's axes of both.
#[derive(Clone)]
struct Placement {
    owner: usize,
    rotation: Matrix,
    position: [f64; 3],
}

/// The spec text of the URDF `text` (read from `path`, for messages).
pub fn spec_from_urdf(path: &str, text: &str, options: &ImportOptions) -> Result<String, String> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| format!("{path}: not a URDF this reader takes: {e}"))?;
    let src = Source { path, text };
    for name in &options.free {
        if !robot.joints.iter().any(|j| &j.name == name) {
            return Err(format!("--free {name}: {path} has no joint `{name}`"));
        }
    }
    let tree = Tree::new(&robot, &src)?;
    let placement = placements(&robot, &tree);
    let masses = link_masses(&robot, &placement);
    Ok(Import::new(&robot, &tree, &src, options)
        .spec(&placement, masses)?
        .write(path))
}

/// Each link's placement: fixed joints fold a link into its parent's owner.
fn placements(robot: &urdf_rs::Robot, tree: &Tree) -> Vec<Placement> {
    let mut out: Vec<Placement> = (0..robot.links.len())
        .map(|i| Placement {
            owner: i,
            rotation: IDENTITY,
            position: [0.0; 3],
        })
        .collect();
    for &i in &tree.order {
        if let Some(j) = tree.parent_joint[i] {
            let joint = &robot.joints[j];
            if joint.joint_type == urdf_rs::JointType::Fixed {
                let p = out[tree.ends[j].0].clone();
                let at = rotation::apply(&p.rotation, joint.origin.xyz.0);
                out[i] = Placement {
                    owner: p.owner,
                    rotation: rotation::mul(&p.rotation, &rotation::from_rpy(joint.origin.rpy.0)),
                    position: [0, 1, 2].map(|k| p.position[k] + at[k]),
                };
            }
        }
    }
    out
}

/// Each owner's mass in its URDF axes, its fixed links merged in (`None`
/// for a link without mass, and for every link that is not an owner).
fn link_masses(robot: &urdf_rs::Robot, placement: &[Placement]) -> Vec<Option<Mass>> {
    let mut out: Vec<Option<Mass>> = vec![None; robot.links.len()];
    for (i, l) in robot.links.iter().enumerate() {
        let inertial = &l.inertial;
        if inertial.mass.value <= 0.0 {
            continue;
        }
        let t = &inertial.inertia;
        // The URDF's tensor is in the inertial origin's axes.
        let own = Mass {
            mass: inertial.mass.value,
            com: [0.0; 3],
            tensor: [
                [t.ixx, t.ixy, t.ixz],
                [t.ixy, t.iyy, t.iyz],
                [t.ixz, t.iyz, t.izz],
            ],
        }
        .moved(
            &rotation::from_rpy(inertial.origin.rpy.0),
            inertial.origin.xyz.0,
        );
        let p = &placement[i];
        let there = own.moved(&p.rotation, p.position);
        let o = p.owner;
        out[o] = Some(match &out[o] {
            Some(m) => m.merged(&there),
            None => there,
        });
    }
    out
}

/// The drawing shape of a link's first visual, as a spec's inline table:
/// a box, a cylinder (along the link's z, as URDF's are) or a sphere, not
/// turned by its origin's `rpy` (a mesh or a turned visual has none; the
/// page then draws the body's equivalent-inertia box).
fn shape(link: &urdf_rs::Link) -> Option<Shape> {
    let v = link.visual.first()?;
    if v.origin.rpy.0.iter().any(|a| *a != 0.0) {
        return None;
    }
    let (kind, axis, size) = match &v.geometry {
        urdf_rs::Geometry::Box { size } => ("box", None, size.0),
        urdf_rs::Geometry::Cylinder { radius, length } => {
            ("cylinder", Some("z"), [2.0 * radius, 2.0 * radius, *length])
        }
        urdf_rs::Geometry::Sphere { radius } => ("ellipsoid", None, [2.0 * radius; 3]),
        _ => return None,
    };
    Some(Shape {
        kind,
        axis,
        size,
        center: v.origin.xyz.0,
    })
}

/// The spec under construction.
struct Import<'a> {
    robot: &'a urdf_rs::Robot,
    tree: &'a Tree,
    src: &'a Source<'a>,
    options: &'a ImportOptions,
    out: SpecText,
    /// Every name given so far.
    used: BTreeSet<String>,
}

impl<'a> Import<'a> {
    fn new(
        robot: &'a urdf_rs::Robot,
        tree: &'a Tree,
        src: &'a Source<'a>,
        options: &'a ImportOptions,
    ) -> Import<'a> {
        let name = identifier(if options.name.is_empty() {
            &robot.name
        } else {
            &options.name
        });
        let doc = format!(
            "{} (from {})",
            if robot.name.is_empty() {
                "a robot".to_string()
            } else {
                format!("the URDF robot `{}`", robot.name)
            },
            src.path
        );
        Import {
            robot,
            tree,
            src,
            options,
            out: SpecText {
                name,
                doc,
                coordinates: Vec::new(),
                inputs: Vec::new(),
                parameters: Vec::new(),
                frames: Vec::new(),
                bodies: Vec::new(),
                closed_form: !options.free.is_empty(),
            },
            used: BTreeSet::new(),
        }
    }

    fn name(&mut self, name: String, what: &str) -> Result<String, String> {
        if !self.used.insert(name.clone()) {
            return Err(format!("{what}: the name `{name}` is taken"));
        }
        Ok(name)
    }

    fn parameter(&mut self, p: Parameter) -> Result<String, String> {
        let name = self.name(p.name.clone(), &p.doc)?;
        self.out.parameters.push(p);
        Ok(name)
    }

    fn spec(
        mut self,
        placement: &[Placement],
        mut masses: Vec<Option<Mass>>,
    ) -> Result<SpecText, String> {
        let robot = self.robot;
        let tree = self.tree;
        let root = tree.root;
        let floating = masses[root].is_some();
        if floating {
            for (c, unit, doc) in [
                ("X", "m", "root origin along earth X"),
                ("Y", "m", "root origin along earth Y"),
                ("Z", "m", "root origin along earth Z"),
                ("phi", "rad", "root roll"),
                ("theta", "rad", "root pitch"),
                ("psi", "rad", "root yaw"),
            ] {
                let name = self.name(c.into(), "the floating base")?;
                self.out.coordinates.push(Variable {
                    name,
                    unit,
                    doc: doc.into(),
                });
            }
        }
        // Each owner's turn: its frame's axes in its URDF axes (`v_urdf = A v_spec`).
        let mut turn: Vec<Matrix> = vec![IDENTITY; robot.links.len()];
        for &i in &tree.order {
            if placement[i].owner != i {
                continue;
            }
            let link = &robot.links[i];
            let fname = identifier(&link.name);
            match tree.parent_joint[i] {
                None => {
                    let (offset, rotations) = if floating {
                        (
                            ["X", "Y", "Z"].map(String::from),
                            vec![
                                ("z", "psi".into()),
                                ("y", "theta".into()),
                                ("x", "phi".into()),
                            ],
                        )
                    } else {
                        (["0", "0", "0"].map(String::from), Vec::new())
                    };
                    self.out.frames.push(Frame {
                        name: fname.clone(),
                        parent: "earth".into(),
                        offset,
                        rotations,
                        doc: format!(
                            "link `{}` (the URDF's root, {})",
                            link.name,
                            if floating {
                                "floating"
                            } else {
                                "fixed to the earth"
                            }
                        ),
                    });
                }
                Some(j) => turn[i] = self.joint_frame(j, placement, &turn)?,
            }
            if let Some(m) = masses[i].take() {
                // The mass in the frame's (turned) axes.
                let m = m.moved(&rotation::transpose(&turn[i]), [0.0; 3]);
                let shape = rotation::is_identity(&turn[i])
                    .then(|| shape(link))
                    .flatten();
                self.body(i, &fname, &m, shape)?;
            }
        }
        Ok(self.out)
    }

    /// The frame (or two, for a turned prismatic joint) of the moving joint
    /// `j`; returns the child's turn.
    fn joint_frame(
        &mut self,
        j: usize,
        placement: &[Placement],
        turn: &[Matrix],
    ) -> Result<Matrix, String> {
        let robot = self.robot;
        let joint = &robot.joints[j];
        let at = self.src.at("joint", &joint.name);
        let (p, child) = self.tree.ends[j];
        let from = &placement[p];
        let parent = from.owner;
        let kind = &joint.joint_type;
        let prismatic = *kind == urdf_rs::JointType::Prismatic;
        if !(prismatic
            || matches!(
                kind,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
            ))
        {
            return Err(format!(
                "{at}: joint `{}` is {kind:?}: a spec takes revolute, continuous, prismatic and fixed joints",
                joint.name,
            ));
        }
        let Some((a_child, k)) = rotation::aligned(joint.axis.xyz.0) else {
            return Err(format!(
                "{at}: joint `{}`: axis {:?} has no direction",
                joint.name, joint.axis.xyz.0
            ));
        };
        // The joint's origin in the parent owner's URDF axes, then in its frame's.
        let a_parent = turn[parent];
        let at_origin = rotation::apply(&from.rotation, joint.origin.xyz.0);
        let origin = [0, 1, 2].map(|k| from.position[k] + at_origin[k]);
        let offset = rotation::apply(&rotation::transpose(&a_parent), origin);
        let rpy = rotation::from_rpy(joint.origin.rpy.0);
        let written = rotation::is_identity(&a_parent)
            && rotation::is_identity(&from.rotation)
            && rotation::is_identity(&a_child);
        let fixed = rotation::mul(
            &rotation::mul(
                &rotation::transpose(&a_parent),
                &rotation::mul(&from.rotation, &rpy),
            ),
            &a_child,
        );
        // R = Rz(yaw) Ry(pitch) Rx(roll): the URDF's own numbers when no axes were turned.
        let [roll, pitch, yaw] = if written {
            joint.origin.rpy.0
        } else {
            rotation::rpy(&fixed)
        };
        let variable = self.name(
            identifier(&joint.name),
            &format!("{at}: joint `{}`", joint.name),
        )?;
        let mut rotations = Vec::new();
        for (axis, angle, word) in [(2, yaw, "yaw"), (1, pitch, "pitch"), (0, roll, "roll")] {
            if angle.abs() <= ANGLE_TOLERANCE {
                continue;
            }
            let name = self.parameter(Parameter {
                name: format!("{variable}_{word}"),
                value: angle,
                unit: "rad",
                doc: format!(
                    "fixed {word} of joint `{}`'s frame about its {} axis ({})",
                    joint.name,
                    AXES[axis],
                    if written {
                        format!("rpy of {at}")
                    } else {
                        format!("from the rpy of {at}, the axes turned")
                    }
                ),
                any_sign: false,
            })?;
            rotations.push((AXES[axis], name));
        }
        let unit = if prismatic { "m" } else { "rad" };
        let doc = format!(
            "joint `{}` of the URDF ({} {}, {at})",
            joint.name,
            if prismatic {
                "sliding along"
            } else {
                "turning about"
            },
            if rotation::is_identity(&a_child) {
                AXES[k].to_string()
            } else {
                format!("its axis {:?}, the frame's {}", joint.axis.xyz.0, AXES[k])
            }
        );
        let v = Variable {
            name: variable.clone(),
            unit,
            doc,
        };
        if self.options.free.contains(&joint.name) {
            self.out.coordinates.push(v);
        } else {
            self.out.inputs.push(v);
        }
        let link = &robot.links[child];
        let fname = identifier(&link.name);
        let numbers = offset.map(|x| format!("{x:?}"));
        let doc = format!(
            "link `{}`, through joint `{}` ({at})",
            link.name, joint.name
        );
        let mut parent_name = identifier(&robot.links[parent].name);
        let mut frame_offset = numbers.clone();
        if prismatic {
            if rotations.is_empty() && offset[k] == 0.0 {
                frame_offset[k] = variable.clone();
            } else {
                // The slide's axis is turned: a fixed mount frame first.
                let mount = self.name(
                    format!("{fname}_mount"),
                    &format!("{at}: joint `{}`", joint.name),
                )?;
                self.out.frames.push(Frame {
                    name: mount.clone(),
                    parent: parent_name,
                    offset: numbers,
                    rotations: std::mem::take(&mut rotations),
                    doc: format!("where joint `{}` slides from ({at})", joint.name),
                });
                parent_name = mount;
                frame_offset = ["0", "0", "0"].map(String::from);
                frame_offset[k] = variable.clone();
            }
        } else {
            rotations.push((AXES[k], variable));
        }
        self.out.frames.push(Frame {
            name: fname,
            parent: parent_name,
            offset: frame_offset,
            rotations,
            doc,
        });
        Ok(a_child)
    }

    /// Link `i`'s body: its mass, inertia and (when it has any) products as
    /// parameters, its centre of mass as numbers.
    fn body(
        &mut self,
        i: usize,
        frame: &str,
        m: &Mass,
        shape: Option<Shape>,
    ) -> Result<(), String> {
        let link = &self.robot.links[i];
        let at = self.src.at("link", &link.name);
        let b = identifier(&link.name);
        let t = m.tensor;
        let mass = self.parameter(Parameter {
            name: format!("m_{b}"),
            value: m.mass,
            unit: "kg",
            doc: format!("mass of link `{}` ({at})", link.name),
            any_sign: false,
        })?;
        let mut inertia = Vec::new();
        for (k, axis) in AXES.iter().enumerate() {
            inertia.push(self.parameter(Parameter {
                name: format!("I_{b}_{axis}"),
                value: t[k][k],
                unit: "kg m^2",
                doc: format!(
                    "inertia of link `{}` about its {axis} axis through its C.M. ({at})",
                    link.name
                ),
                any_sign: false,
            })?);
        }
        let largest = t[0][0].max(t[1][1]).max(t[2][2]);
        let pairs = [(0, 1), (0, 2), (1, 2)];
        let products = if pairs
            .iter()
            .any(|&(r, c)| t[r][c].abs() > PRODUCT_TOLERANCE * largest)
        {
            let mut names = Vec::new();
            for (r, c) in pairs {
                let axes = format!("{}{}", AXES[r], AXES[c]);
                names.push(self.parameter(Parameter {
                    name: format!("I_{b}_{axes}"),
                    value: t[r][c],
                    unit: "kg m^2",
                    doc: format!(
                        "product of inertia {axes} of link `{}` through its C.M. ({at})",
                        link.name
                    ),
                    any_sign: true,
                })?);
            }
            Some(names.try_into().expect("three products"))
        } else {
            None
        };
        self.out.bodies.push(Body {
            name: b,
            frame: frame.into(),
            mass,
            inertia: inertia.try_into().expect("three moments"),
            products,
            center_of_mass: m.com,
            shape,
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(identifier("base-link.1"), "base_link_1");
        assert_eq!(identifier("2nd"), "n2nd");
    }
}
