//! A URDF as a boxfish spec (TOML text): links become bodies (mass,
//! principal inertias, centre of mass as parameters and numbers), joints
//! become frames, each moving joint a prescribed input or, with `free`, a
//! coordinate; a root link with mass gets a floating base (X, Y, Z and the
//! angles psi, theta, phi, as the fish have); fixed joints merge their
//! child into the parent. What the spec language cannot say yet (a constant
//! rotation: a joint's or an inertial's `rpy`, an axis other than +x, +y,
//! +z, products of inertia) is an error naming the element and its line.

use std::collections::BTreeSet;
use std::fmt::Write;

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

/// The line (1-based) of the element `<tag ... name="NAME"`, for messages.
fn line_of(text: &str, tag: &str, name: &str) -> usize {
    let quoted = [format!("name=\"{name}\""), format!("name='{name}'")];
    let mut at = 0;
    while let Some(i) = text[at..].find(&format!("<{tag}")) {
        let start = at + i;
        let end = text[start..].find('>').map_or(text.len(), |e| start + e);
        if quoted.iter().any(|q| text[start..end].contains(q.as_str())) {
            return text[..start].matches('\n').count() + 1;
        }
        at = start + 1;
    }
    1
}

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

/// One link's mass properties in its own frame: mass, centre of mass and
/// the inertia tensor about it.
#[derive(Debug, Clone)]
struct Mass {
    mass: f64,
    com: [f64; 3],
    tensor: [[f64; 3]; 3],
}

impl Mass {
    /// Two bodies fixed together (the second's frame at `offset` in the
    /// first's, axes parallel): one body about the common centre of mass.
    fn merged(&self, other: &Mass, offset: [f64; 3]) -> Mass {
        let m = self.mass + other.mass;
        let b = [0, 1, 2].map(|k| other.com[k] + offset[k]);
        let com = [0, 1, 2].map(|k| (self.mass * self.com[k] + other.mass * b[k]) / m);
        let mut tensor = [[0.0; 3]; 3];
        for (part, at) in [(self, self.com), (other, b)] {
            let d = [0, 1, 2].map(|k| at[k] - com[k]);
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    tensor[i][j] += part.tensor[i][j] + part.mass * (dd * delta - d[i] * d[j]);
                }
            }
        }
        Mass {
            mass: m,
            com,
            tensor,
        }
    }
}

/// The spec text of the URDF `text` (read from `path`, for messages).
pub fn spec_from_urdf(path: &str, text: &str, options: &ImportOptions) -> Result<String, String> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| format!("{path}: not a URDF this reader takes: {e}"))?;
    let at = |tag: &str, name: &str| format!("{path}:{}", line_of(text, tag, name));
    for name in &options.free {
        if !robot.joints.iter().any(|j| &j.name == name) {
            return Err(format!("--free {name}: {path} has no joint `{name}`"));
        }
    }
    // The tree: every link the child of at most one joint, one root.
    let mut parent_joint = vec![None; robot.links.len()];
    // Each joint's parent and child link, by index.
    let mut ends: Vec<(usize, usize)> = Vec::with_capacity(robot.joints.len());
    let link_index = |name: &str| robot.links.iter().position(|l| l.name == name);
    for (j, joint) in robot.joints.iter().enumerate() {
        let child = link_index(&joint.child.link).ok_or_else(|| {
            format!(
                "{}: joint `{}`: no link `{}`",
                at("joint", &joint.name),
                joint.name,
                joint.child.link
            )
        })?;
        let parent = link_index(&joint.parent.link).ok_or_else(|| {
            format!(
                "{}: joint `{}`: no link `{}`",
                at("joint", &joint.name),
                joint.name,
                joint.parent.link
            )
        })?;
        ends.push((parent, child));
        if let Some(other) = parent_joint[child] {
            let other: &urdf_rs::Joint = &robot.joints[other];
            return Err(format!(
                "{}: joint `{}`: link `{}` is already the child of joint `{}`: a closed loop, which a spec's frame tree cannot hold",
                at("joint", &joint.name),
                joint.name,
                joint.child.link,
                other.name
            ));
        }
        parent_joint[child] = Some(j);
        if joint.mimic.is_some() {
            return Err(format!(
                "{}: joint `{}` mimics another: a spec has no mimic joints (make it an input of its own)",
                at("joint", &joint.name),
                joint.name
            ));
        }
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&i| robot.links[i].name.as_str())
            .collect();
        return Err(format!(
            "{path}: expected one root link, found {}: {}",
            names.len(),
            names.join(", ")
        ));
    }
    let root = roots[0];

    // Each link's mass properties, checked; fixed joints merged into the
    // nearest moving (or root) ancestor, which `owner` names.
    let mut mass: Vec<Option<Mass>> = Vec::new();
    for l in &robot.links {
        let i = &l.inertial;
        let rpy = i.origin.rpy.0;
        if rpy.iter().any(|a| *a != 0.0) {
            return Err(format!(
                "{}: link `{}`: its inertial origin is turned (rpy = {rpy:?}); a spec's inertias are along its frame's axes (not in the spec language yet)",
                at("link", &l.name),
                l.name
            ));
        }
        let t = &i.inertia;
        let tensor = [
            [t.ixx, t.ixy, t.ixz],
            [t.ixy, t.iyy, t.iyz],
            [t.ixz, t.iyz, t.izz],
        ];
        mass.push((i.mass.value > 0.0).then_some(Mass {
            mass: i.mass.value,
            com: i.origin.xyz.0,
            tensor,
        }));
    }
    // Children first (reverse of a parents-first order) so that a chain of
    // fixed joints folds up.
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        let p = order[k];
        for &(parent, child) in &ends {
            if parent == p {
                order.push(child);
            }
        }
        k += 1;
    }
    if order.len() != robot.links.len() {
        return Err(format!(
            "{path}: some links are not connected to the root `{}`",
            robot.links[root].name
        ));
    }
    // owner[i]: the link whose frame link i is fixed in; offset[i]: where
    // link i's frame sits in it.
    let mut owner: Vec<usize> = (0..robot.links.len()).collect();
    let mut offset = vec![[0.0; 3]; robot.links.len()];
    for &i in &order {
        if let Some(j) = parent_joint[i] {
            let joint = &robot.joints[j];
            let rpy = joint.origin.rpy.0;
            if rpy.iter().any(|a| *a != 0.0) {
                return Err(format!(
                    "{}: joint `{}`: its origin is turned (rpy = {rpy:?}); a spec's frames turn only by coordinates and inputs (constant rotations are not in the spec language yet)",
                    at("joint", &joint.name),
                    joint.name
                ));
            }
            if joint.joint_type == urdf_rs::JointType::Fixed {
                let p = ends[j].0;
                owner[i] = owner[p];
                offset[i] = [0, 1, 2].map(|k| offset[p][k] + joint.origin.xyz.0[k]);
            }
        }
    }
    for &i in order.iter().rev() {
        if owner[i] != i
            && let Some(m) = mass[i].take()
        {
            let o = owner[i];
            mass[o] = Some(match &mass[o] {
                Some(a) => a.merged(&m, offset[i]),
                None => Mass {
                    com: [0, 1, 2].map(|k| m.com[k] + offset[i][k]),
                    ..m
                },
            });
        }
    }

    // The spec.
    let name = identifier(if options.name.is_empty() {
        &robot.name
    } else {
        &options.name
    });
    let mut coords: Vec<(String, &str, String)> = Vec::new();
    let mut inputs: Vec<(String, &str, String)> = Vec::new();
    let mut params = String::new();
    let mut frames = String::new();
    let mut bodies = String::new();
    let mut used = BTreeSet::new();
    let floating = mass[root].is_some();
    if floating {
        for (c, unit, doc) in [
            ("X", "m", "root origin along earth X"),
            ("Y", "m", "root origin along earth Y"),
            ("Z", "m", "root origin along earth Z"),
            ("phi", "rad", "root roll"),
            ("theta", "rad", "root pitch"),
            ("psi", "rad", "root yaw"),
        ] {
            coords.push((c.into(), unit, doc.into()));
            used.insert(c.to_string());
        }
    }
    let frame_name = |i: usize| identifier(&robot.links[i].name);
    for &i in &order {
        if owner[i] != i {
            continue;
        }
        let link = &robot.links[i];
        let fname = frame_name(i);
        let _ = writeln!(frames, "\n[[frame]]\nname = \"{fname}\"");
        match parent_joint[i] {
            None => {
                frames.push_str("parent = \"earth\"\n");
                if floating {
                    frames.push_str("offset = [\"X\", \"Y\", \"Z\"]\nrotations = [[\"z\", \"psi\"], [\"y\", \"theta\"], [\"x\", \"phi\"]]\n");
                } else {
                    frames.push_str("offset = [\"0\", \"0\", \"0\"]\n");
                }
                let _ = writeln!(
                    frames,
                    "doc = \"link `{}` (the URDF's root{})\"",
                    link.name,
                    if floating {
                        ", floating"
                    } else {
                        ", fixed to the earth"
                    }
                );
            }
            Some(j) => {
                let joint = &robot.joints[j];
                let p = ends[j].0;
                let parent = owner[p];
                let xyz = [0, 1, 2].map(|k| offset[p][k] + joint.origin.xyz.0[k]);
                let axis = joint.axis.xyz.0;
                let axis_index = (0..3)
                    .find(|&k| axis[k] == 1.0 && axis.iter().filter(|a| **a != 0.0).count() == 1);
                let variable = identifier(&joint.name);
                let kind = &joint.joint_type;
                let moving = matches!(
                    kind,
                    urdf_rs::JointType::Revolute
                        | urdf_rs::JointType::Continuous
                        | urdf_rs::JointType::Prismatic
                );
                if !moving {
                    return Err(format!(
                        "{}: joint `{}` is {:?}: a spec takes revolute, continuous, prismatic and fixed joints",
                        at("joint", &joint.name),
                        joint.name,
                        kind
                    ));
                }
                let Some(k) = axis_index else {
                    return Err(format!(
                        "{}: joint `{}`: axis {axis:?}; a spec's joints turn or slide along +x, +y or +z of their frame (other axes need constant rotations, not in the spec language yet)",
                        at("joint", &joint.name),
                        joint.name
                    ));
                };
                if !used.insert(variable.clone()) {
                    return Err(format!(
                        "{}: joint `{}`: the name `{variable}` is taken",
                        at("joint", &joint.name),
                        joint.name
                    ));
                }
                let prismatic = *kind == urdf_rs::JointType::Prismatic;
                let unit = if prismatic { "m" } else { "rad" };
                let doc = format!(
                    "joint `{}` of the URDF ({} about/along {})",
                    joint.name,
                    if prismatic { "sliding" } else { "turning" },
                    ["x", "y", "z"][k]
                );
                if options.free.contains(&joint.name) {
                    coords.push((variable.clone(), unit, doc));
                } else {
                    inputs.push((variable.clone(), unit, doc));
                }
                let mut off: Vec<String> = xyz.iter().map(|x| format!("{x:?}")).collect();
                if prismatic {
                    if xyz[k] != 0.0 {
                        return Err(format!(
                            "{}: prismatic joint `{}` has its origin {} m along its own axis; a spec's offset is a constant or a variable, not their sum",
                            at("joint", &joint.name),
                            joint.name,
                            xyz[k]
                        ));
                    }
                    off[k] = variable.clone();
                }
                let _ = writeln!(frames, "parent = \"{}\"", frame_name(parent));
                let _ = writeln!(
                    frames,
                    "offset = [\"{}\", \"{}\", \"{}\"]",
                    off[0], off[1], off[2]
                );
                if !prismatic {
                    let _ = writeln!(
                        frames,
                        "rotations = [[\"{}\", \"{variable}\"]]",
                        ["x", "y", "z"][k]
                    );
                }
                let _ = writeln!(
                    frames,
                    "doc = \"link `{}`, through joint `{}` ({})\"",
                    link.name,
                    joint.name,
                    at("joint", &joint.name)
                );
            }
        }
        if let Some(m) = &mass[i] {
            let t = m.tensor;
            let largest = t[0][0].max(t[1][1]).max(t[2][2]);
            let products = [t[0][1], t[0][2], t[1][2]];
            if products
                .iter()
                .any(|p| p.abs() > PRODUCT_TOLERANCE * largest)
            {
                return Err(format!(
                    "{}: link `{}`: products of inertia (ixy, ixz, iyz = {products:?}) after merging its fixed children; a spec's inertias are principal, along the frame's axes (full tensors are not in the spec language yet)",
                    at("link", &link.name),
                    link.name
                ));
            }
            let b = identifier(&link.name);
            let _ = write!(
                params,
                "\n[[parameter]]\nname = \"m_{b}\"\nvalue = {:?}\nunit = \"kg\"\ndoc = \"mass of link `{}` ({})\"\n",
                m.mass,
                link.name,
                at("link", &link.name)
            );
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                let _ = write!(
                    params,
                    "\n[[parameter]]\nname = \"I_{b}_{axis}\"\nvalue = {:?}\nunit = \"kg m^2\"\ndoc = \"inertia of link `{}` about its {axis} axis through its C.M. ({})\"\n",
                    t[k][k],
                    link.name,
                    at("link", &link.name)
                );
            }
            let _ = write!(
                bodies,
                "\n[[body]]\nname = \"{b}\"\nframe = \"{fname}\"\nmass = \"m_{b}\"\ninertia = [\"I_{b}_x\", \"I_{b}_y\", \"I_{b}_z\"]\ncenter_of_mass = [\"{:?}\", \"{:?}\", \"{:?}\"]\n",
                m.com[0], m.com[1], m.com[2]
            );
        }
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Imported from the URDF {path} by `boxfish import`. Every number's line in it\n\
         # is in its doc. The rigid robot only: add the force laws (docs/exchange.md).\n\n\
         [model]\nname = \"{name}\"\ndoc = \"{} (from {path})\"",
        if robot.name.is_empty() {
            "a robot".to_string()
        } else {
            format!("the URDF robot `{}`", robot.name)
        }
    );
    for (c, unit, doc) in &coords {
        let _ = write!(
            out,
            "\n[[coordinate]]\nname = \"{c}\"\nunit = \"{unit}\"\ndoc = \"{doc}\"\n"
        );
    }
    for (c, unit, doc) in &inputs {
        let _ = write!(
            out,
            "\n[[input]]\nname = \"{c}\"\nunit = \"{unit}\"\ndoc = \"{doc}\"\n"
        );
    }
    out.push_str(&params);
    out.push_str(&frames);
    out.push_str(&bodies);
    out.push_str("\n[lagrangian]\nrule = \"kinetic-energy-of-bodies\"\npotential = \"0\"\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_names() {
        let text = "<robot>\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\">\n";
        assert_eq!(line_of(text, "joint", "j"), 3);
        assert_eq!(line_of(text, "link", "a"), 2);
        assert_eq!(identifier("base-link.1"), "base_link_1");
        assert_eq!(identifier("2nd"), "n2nd");
    }

    #[test]
    fn two_point_masses_merge_about_their_common_centre() {
        // Two 1 kg points 2 m apart along x: I about the middle is 2 kg m^2 about y and z.
        let point = Mass {
            mass: 1.0,
            com: [0.0; 3],
            tensor: [[0.0; 3]; 3],
        };
        let both = point.merged(&point, [2.0, 0.0, 0.0]);
        assert_eq!(both.mass, 2.0);
        assert_eq!(both.com, [1.0, 0.0, 0.0]);
        assert_eq!(
            both.tensor,
            [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]
        );
        // Apart along x and y: a product of inertia appears.
        let skew = point.merged(&point, [2.0, 2.0, 0.0]);
        assert_eq!(skew.tensor[0][1], -2.0);
    }
}
