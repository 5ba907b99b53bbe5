//! The rigid robot as MuJoCo's MJCF: a body per link with its `inertial`,
//! its joints, and its shape as a geom that neither collides nor adds mass.

use std::fmt::Write;

use boxfish_model_spec::ShapeKind;

use crate::rigid::{JointKind, Link, RigidRobot};
use crate::rotation;
use crate::xml::{escaped, numbers};

/// The MJCF text of `robot`; `command` is the command that wrote it (for
/// the header).
pub fn write(robot: &RigidRobot, command: &str) -> Result<String, String> {
    let mut out = String::new();
    out.push_str(&header(robot, command));
    let _ = writeln!(out, "<mujoco model=\"{}\">", escaped(&robot.name));
    out.push_str("  <!-- Masses and inertias are the spec's (inertial), never the geoms'. -->\n");
    out.push_str("  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>\n");
    out.push_str(
        "  <!-- boxfish's robots are neutrally buoyant: no gravity, and no water (see the header). -->\n",
    );
    out.push_str("  <option gravity=\"0 0 0\"/>\n  <worldbody>\n");
    for i in robot.children(None) {
        body(robot, i, 2, &mut out)?;
    }
    out.push_str("  </worldbody>\n</mujoco>\n");
    Ok(out)
}

fn body(robot: &RigidRobot, i: usize, depth: usize, out: &mut String) -> Result<(), String> {
    let link: &Link = &robot.links[i];
    let pad = "  ".repeat(depth);
    // A fixed rotation as the body's x and y axes in its parent's (the
    // orientation's first two columns).
    let axes = if rotation::is_identity(&link.orientation) {
        String::new()
    } else {
        let o = &link.orientation;
        format!(
            " xyaxes=\"{}\"",
            numbers(&[o[0][0], o[1][0], o[2][0], o[0][1], o[1][1], o[2][1]])
        )
    };
    let _ = writeln!(
        out,
        "{pad}<body name=\"{}\" pos=\"{}\"{axes}>",
        escaped(&link.name),
        numbers(&link.position)
    );
    if robot.is_free(i) {
        let _ = writeln!(out, "{pad}  <freejoint name=\"{}\"/>", escaped(&link.name));
    } else {
        for j in &link.joints {
            let kind = match j.kind {
                JointKind::Slide => "slide",
                JointKind::Hinge => "hinge",
            };
            let what = if j.input {
                "prescribed input"
            } else {
                "coordinate"
            };
            let _ = writeln!(
                out,
                "{pad}  <joint name=\"{}\" type=\"{kind}\" axis=\"{}\"/> <!-- boxfish {what} -->",
                escaped(&j.variable),
                numbers(&j.axis)
            );
        }
    }
    match &link.inertial {
        Some(b) => {
            let t = &b.tensor;
            let inertia = if t[0][1] == 0.0 && t[0][2] == 0.0 && t[1][2] == 0.0 {
                format!("diaginertia=\"{}\"", numbers(&[t[0][0], t[1][1], t[2][2]]))
            } else {
                format!(
                    "fullinertia=\"{}\"",
                    numbers(&[t[0][0], t[1][1], t[2][2], t[0][1], t[0][2], t[1][2]])
                )
            };
            let _ = writeln!(
                out,
                "{pad}  <inertial pos=\"{}\" mass=\"{}\" {inertia}/> <!-- body {} -->",
                numbers(&b.center_of_mass),
                numbers(&[b.mass]),
                escaped(&b.body)
            );
            if let Some(g) = &b.shape {
                let half = g.extents().map(|e| e / 2.0);
                let geom = match (&g.kind, g.round_cylinder()) {
                    (ShapeKind::Ellipsoid, _) => {
                        format!("type=\"ellipsoid\" size=\"{}\"", numbers(&half))
                    }
                    (_, Some((a, radius, length))) => {
                        // MuJoCo's cylinder runs along the geom's z.
                        let mut zaxis = [0.0; 3];
                        zaxis[a] = 1.0;
                        format!(
                            "type=\"cylinder\" size=\"{}\" zaxis=\"{}\"",
                            numbers(&[radius, length / 2.0]),
                            numbers(&zaxis)
                        )
                    }
                    _ => format!("type=\"box\" size=\"{}\"", numbers(&half)),
                };
                let _ = writeln!(
                    out,
                    "{pad}  <geom name=\"{}\" {geom} pos=\"{}\" contype=\"0\" conaffinity=\"0\" rgba=\"0.9 0.7 0.2 1\"/>",
                    escaped(&b.body),
                    numbers(&g.center)
                );
            }
        }
        None if !link.joints.is_empty() => {
            return Err(format!(
                "frame `{}` moves but carries no body: MuJoCo needs mass on every moving body",
                link.name
            ));
        }
        None => {}
    }
    for c in robot.children(Some(i)) {
        body(robot, c, depth + 1, out)?;
    }
    let _ = writeln!(out, "{pad}</body>");
    Ok(())
}

/// The header comment: what the file is, and how boxfish's state maps to
/// MuJoCo's `qpos` and `qvel`.
fn header(robot: &RigidRobot, command: &str) -> String {
    let mut h = String::new();
    let _ = writeln!(h, "<!--");
    let _ = writeln!(
        h,
        "  The rigid robot `{}` of boxfish, written by:",
        escaped(&robot.name)
    );
    let _ = writeln!(h, "    {}", escaped(command));
    h.push_str(
        "  Only the rigid bodies are here: boxfish's fluid laws (fin forces, drag,\n  \
         the water's added mass) and the CPG are not exported. The axes are\n  \
         boxfish's earth axes (x forward, y starboard, z down).\n\n  \
         From boxfish's state (q, qd; inputs u, ud) to MuJoCo's (docs/exchange.md):\n",
    );
    for (i, link) in robot.links.iter().enumerate() {
        if robot.is_free(i) {
            let names: Vec<&str> = link.joints.iter().map(|j| j.variable.as_str()).collect();
            let axes: Vec<&str> = link.joints[3..]
                .iter()
                .map(|j| ["x", "y", "z"][j.axis.iter().position(|a| *a != 0.0).unwrap_or(0)])
                .collect();
            let _ = writeln!(
                h,
                "  - free joint `{}`: qpos = [{}, {}, {}, quaternion (w, x, y, z) of\n    \
                 R = R{}({}) R{}({}) R{}({})], qvel = [{}d, {}d, {}d, the angular velocity in\n    \
                 the body's own axes: w = sum over the rotations k of (R_k+1 ... R_3)^T e_k times the k-th rate]",
                link.name,
                names[0],
                names[1],
                names[2],
                axes[0],
                names[3],
                axes[1],
                names[4],
                axes[2],
                names[5],
                names[0],
                names[1],
                names[2]
            );
        } else {
            for j in &link.joints {
                let _ = writeln!(
                    h,
                    "  - joint `{v}`: qpos = {v}, qvel = {v}'s rate{}",
                    if j.input {
                        " (a prescribed input in boxfish: drive it, for example with a position actuator)"
                    } else {
                        ""
                    },
                    v = j.variable
                );
            }
        }
    }
    h.push_str("-->\n");
    h
}
