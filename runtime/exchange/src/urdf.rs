//! The rigid robot as a URDF: a link per frame with its inertial and
//! shape, and a joint per coordinate or input. URDF gives each link one
//! joint, so a frame moved by several gets massless links between them,
//! named `FRAME__VARIABLE`; a free root is the tree's root link (ROS's
//! floating base, which the file itself cannot state).

use std::fmt::Write;

use crate::rigid::{JointKind, RigidRobot};
use crate::rotation;
use crate::xml::{escaped, numbers};

/// The URDF text of `robot`; `command` is the command that wrote it.
pub fn write(robot: &RigidRobot, command: &str) -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- The rigid robot `{}` of boxfish, written by: {}\n     \
         Only the rigid bodies: no fluid law, no added mass, no CPG. Axes: boxfish's earth\n     \
         axes (x forward, y starboard, z down). Each joint is named after boxfish's\n     \
         coordinate or input it moves by (docs/exchange.md). -->",
        escaped(&robot.name),
        escaped(command)
    );
    let _ = writeln!(out, "<robot name=\"{}\">", escaped(&robot.name));
    let roots: Vec<usize> = robot.children(None).collect();
    let world = roots
        .iter()
        .any(|&r| !robot.is_free(r) && !robot.links[r].joints.is_empty())
        || roots.len() > 1;
    if world {
        out.push_str("  <link name=\"world\"/>\n");
    }
    for (i, link) in robot.links.iter().enumerate() {
        // The chain of joints from the parent to this link.
        let parent = match link.parent {
            Some(p) => robot.links[p].name.clone(),
            None => "world".to_string(),
        };
        let free = link.parent.is_none() && robot.is_free(i);
        let joints: Vec<_> = if free {
            Vec::new()
        } else {
            link.joints.iter().collect()
        };
        let mut from = parent;
        let mut origin = link.position;
        let mut rpy = if rotation::is_identity(&link.orientation) {
            [0.0; 3]
        } else {
            rotation::rpy(&link.orientation)
        };
        if link.parent.is_none() && !world {
            // The root link, floating: nothing attaches it.
            origin = [0.0; 3];
        } else if joints.is_empty() {
            joint_xml(
                &mut out,
                &format!("{}__fixed", link.name),
                "fixed",
                &from,
                &link.name,
                (origin, rpy),
                None,
            );
        }
        for (k, j) in joints.iter().enumerate() {
            let to = if k + 1 == joints.len() {
                link.name.clone()
            } else {
                let middle = format!("{}__{}", link.name, j.variable);
                let _ = writeln!(out, "  <link name=\"{}\"/>", escaped(&middle));
                middle
            };
            let kind = match j.kind {
                JointKind::Slide => "prismatic",
                JointKind::Hinge => "continuous",
            };
            joint_xml(
                &mut out,
                &j.variable,
                kind,
                &from,
                &to,
                (origin, rpy),
                Some(j.axis),
            );
            origin = [0.0; 3];
            rpy = [0.0; 3];
            from = to;
        }
        let _ = writeln!(out, "  <link name=\"{}\">", escaped(&link.name));
        if let Some(b) = &link.inertial {
            let _ = writeln!(
                out,
                "    <inertial> <!-- body {} -->\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      <mass value=\"{}\"/>\n      \
                 <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>",
                escaped(&b.body),
                numbers(&b.center_of_mass),
                numbers(&[b.mass]),
                numbers(&[b.tensor[0][0]]),
                numbers(&[b.tensor[0][1]]),
                numbers(&[b.tensor[0][2]]),
                numbers(&[b.tensor[1][1]]),
                numbers(&[b.tensor[1][2]]),
                numbers(&[b.tensor[2][2]])
            );
            if let Some(g) = &b.shape {
                let (geometry, rpy) = match g.round_cylinder() {
                    Some((a, radius, length)) => {
                        // URDF's cylinder runs along its z: turned onto x or y.
                        let rpy = match a {
                            0 => [0.0, std::f64::consts::FRAC_PI_2, 0.0],
                            1 => [std::f64::consts::FRAC_PI_2, 0.0, 0.0],
                            _ => [0.0; 3],
                        };
                        (
                            format!(
                                "<cylinder radius=\"{}\" length=\"{}\"/>",
                                numbers(&[radius]),
                                numbers(&[length])
                            ),
                            rpy,
                        )
                    }
                    // URDF has no ellipsoid: the box it fills.
                    None => (
                        format!("<box size=\"{}\"/>", numbers(&g.extents())),
                        [0.0; 3],
                    ),
                };
                let _ = writeln!(
                    out,
                    "    <visual>\n      <origin xyz=\"{}\" rpy=\"{}\"/>\n      <geometry>{geometry}</geometry>\n    </visual>",
                    numbers(&g.center),
                    numbers(&rpy)
                );
            }
        }
        out.push_str("  </link>\n");
    }
    out.push_str("</robot>\n");
    Ok(out)
}

fn joint_xml(
    out: &mut String,
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    (origin, rpy): ([f64; 3], [f64; 3]),
    axis: Option<[f64; 3]>,
) {
    let _ = writeln!(out, "  <joint name=\"{}\" type=\"{kind}\">", escaped(name));
    let _ = writeln!(
        out,
        "    <parent link=\"{}\"/>\n    <child link=\"{}\"/>",
        escaped(parent),
        escaped(child)
    );
    let _ = writeln!(
        out,
        "    <origin xyz=\"{}\" rpy=\"{}\"/>",
        numbers(&origin),
        numbers(&rpy)
    );
    if let Some(a) = axis {
        let _ = writeln!(out, "    <axis xyz=\"{}\"/>", numbers(&a));
    }
    if kind == "prismatic" {
        out.push_str(
            "    <limit lower=\"-1000\" upper=\"1000\" effort=\"1e6\" velocity=\"1e3\"/>\n",
        );
    }
    out.push_str("  </joint>\n");
}
