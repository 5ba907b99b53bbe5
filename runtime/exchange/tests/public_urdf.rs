//! A URDF that nobody here wrote: Drake's copy of the Franka Panda arm
//! (`tests/data/public/`, Apache-2.0), seven revolute joints turned by
//! `rpy`, products of inertia on every link. Its import is held against
//! the URDF itself, read by this test's own kinematics: every link's
//! pose, and the kinetic energy at random states, from the joint tree as
//! the URDF writes it (`T_child = T_parent T_origin(xyz, rpy) R(axis,
//! q)`), with velocities by central differences. Nothing here uses the
//! importer's reading of frames or inertias.

use boxfish_exchange::{ImportOptions, RigidRobot, spec_from_urdf, urdf};
use boxfish_model_spec::Spec;
use boxfish_reference::reference::Reference;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

const PATH: &str = "runtime/exchange/tests/data/public/panda_arm.urdf";
const URDF: &str = include_str!("data/public/panda_arm.urdf");
/// The shipped spec that `boxfish import` made of it.
const SHIPPED: &str = include_str!("../../../model-spec/specs/panda.toml");

fn options() -> ImportOptions {
    ImportOptions {
        name: "panda".into(),
        free: Vec::new(),
    }
}

/// A small deterministic generator (xorshift), numbers in [-a, a].
struct Numbers(u64);

impl Numbers {
    fn next(&mut self, a: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        a * (2.0 * (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    }
    fn many(&mut self, n: usize, a: f64) -> Vec<f64> {
        (0..n).map(|_| self.next(a)).collect()
    }
}

/// Every link's pose in the earth, by the URDF's own definitions: the root
/// at `(X, Y, Z)` turned `Rz(psi) Ry(theta) Rx(phi)`, each joint's child at
/// its origin, turned about its axis by its angle or slid along it (fixed
/// joints not at all). The joints must be listed parents first.
fn poses(
    robot: &urdf_rs::Robot,
    base: &[f64],
    angles: &[f64],
) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    let mut out = vec![(Matrix3::identity(), Vector3::zeros()); robot.links.len()];
    let index = |name: &str| robot.links.iter().position(|l| l.name == name).unwrap();
    let euler = |r: f64, p: f64, y: f64| *Rotation3::from_euler_angles(r, p, y).matrix();
    let root = robot
        .links
        .iter()
        .position(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .unwrap();
    out[root] = (
        euler(base[3], base[4], base[5]),
        Vector3::new(base[0], base[1], base[2]),
    );
    let mut moving = 0;
    // The file lists the joints parents first.
    for j in &robot.joints {
        let (rp, pp) = out[index(&j.parent.link)];
        let o = &j.origin;
        let r_origin = euler(o.rpy[0], o.rpy[1], o.rpy[2]);
        let axis = Unit::new_normalize(Vector3::from(j.axis.xyz.0));
        let (turn, slide) = match j.joint_type {
            urdf_rs::JointType::Fixed => (Matrix3::identity(), Vector3::zeros()),
            urdf_rs::JointType::Prismatic => {
                moving += 1;
                (Matrix3::identity(), axis.into_inner() * angles[moving - 1])
            }
            _ => {
                moving += 1;
                (
                    *Rotation3::from_axis_angle(&axis, angles[moving - 1]).matrix(),
                    Vector3::zeros(),
                )
            }
        };
        out[index(&j.child.link)] = (
            rp * r_origin * turn,
            pp + rp * (Vector3::from(o.xyz.0) + r_origin * slide),
        );
    }
    out
}

/// The URDF's kinetic energy at `(base, angles)` moving at `(base_rates,
/// rates)`: each link's `1/2 m |v_c|^2 + 1/2 w . (I w)` in earth axes.
fn kinetic_energy(
    robot: &urdf_rs::Robot,
    base: &[f64],
    angles: &[f64],
    base_rates: &[f64],
    rates: &[f64],
) -> f64 {
    let h = 1e-5;
    let at = |t: f64| {
        let b: Vec<f64> = (0..6).map(|k| base[k] + t * base_rates[k]).collect();
        let a: Vec<f64> = (0..angles.len())
            .map(|k| angles[k] + t * rates[k])
            .collect();
        poses(robot, &b, &a)
    };
    let (now, ahead, behind) = (at(0.0), at(h), at(-h));
    let mut t = 0.0;
    for (k, link) in robot.links.iter().enumerate() {
        let i = &link.inertial;
        if i.mass.value == 0.0 {
            continue;
        }
        let o = &i.origin;
        let r_in = *Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]).matrix();
        let c = |(r, p): (Matrix3<f64>, Vector3<f64>)| p + r * Vector3::from(o.xyz.0);
        let v = (c(ahead[k]) - c(behind[k])) / (2.0 * h);
        let rdot = (ahead[k].0 - behind[k].0) / (2.0 * h);
        let w = rdot * now[k].0.transpose(); // skew(omega) in earth axes
        let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        let n = &i.inertia;
        let own = Matrix3::new(
            n.ixx, n.ixy, n.ixz, n.ixy, n.iyy, n.iyz, n.ixz, n.iyz, n.izz,
        );
        let r = now[k].0 * r_in;
        let inertia = r * own * r.transpose();
        t += 0.5 * i.mass.value * v.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
    }
    t
}

#[test]
fn the_shipped_panda_is_what_the_import_makes_of_the_urdf() {
    let text = spec_from_urdf(PATH, URDF, &options()).unwrap();
    assert!(
        text == SHIPPED,
        "model-spec/specs/panda.toml differs from `boxfish import {PATH} --name panda`: run it again"
    );
    let spec = Spec::parse("panda.toml", &text).unwrap();
    assert!(spec.warnings.is_empty(), "{:?}", spec.warnings);
    // Seven joints, each turned by its rpy: a fixed rotation and the joint.
    assert_eq!(spec.inputs.len(), 7);
    assert_eq!(
        spec.bodies.len(),
        8,
        "link8 hangs on a fixed joint: merged into link7"
    );
    let turned = spec
        .frames
        .iter()
        .filter(|f| f.rotations.iter().any(|r| r.constant))
        .count();
    assert_eq!(turned, 6);
    assert!(spec.bodies.iter().all(|b| b.products.is_some()));
}

#[test]
fn every_link_sits_where_the_urdf_puts_it() {
    let robot = urdf_rs::read_from_string(URDF).unwrap();
    let spec = Spec::parse("panda.toml", SHIPPED).unwrap();
    let reference = Reference::new(&spec).unwrap();
    let mut rng = Numbers(0x2545_f491_4f6c_dd1d);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let (q, u) = (rng.many(6, 1.0), rng.many(7, 2.0));
        let urdf = poses(&robot, &q, &u);
        for (k, f) in spec.frames.iter().enumerate() {
            let link = robot.links.iter().position(|l| l.name == f.name).unwrap();
            let (r, p) = urdf[link];
            let origin = reference.point_position(k, [0.0; 3], &q, &u);
            let rotation = reference.frame_rotation(k, &q, &u);
            worst = worst.max((Vector3::from(origin) - p).amax());
            worst = worst.max((rotation - r).amax());
        }
    }
    eprintln!("panda: largest difference of a link's pose from the URDF's {worst:.1e}");
    assert!(worst < 1e-13, "{worst:e}");
}

#[test]
fn the_kinetic_energy_is_the_urdfs() {
    let robot = urdf_rs::read_from_string(URDF).unwrap();
    let spec = Spec::parse("panda.toml", SHIPPED).unwrap();
    let reference = Reference::new(&spec).unwrap();
    let mut rng = Numbers(0x9e37_79b9_7f4a_7c15);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let (q, qd) = (rng.many(6, 1.0), rng.many(6, 1.0));
        let (u, ud) = (rng.many(7, 2.0), rng.many(7, 2.0));
        let urdf = kinetic_energy(&robot, &q, &u, &qd, &ud);
        let ours = reference.lagrangian(&q, &qd, &u, &ud);
        worst = worst.max((ours - urdf).abs() / urdf);
    }
    eprintln!("panda: largest relative difference of T from the URDF's {worst:.1e}");
    // The central differences' own error is about h^2 = 1e-10.
    assert!(worst < 1e-8, "{worst:e}");
}

#[test]
fn the_panda_comes_back_from_its_own_urdf_with_its_equations() {
    let spec = Spec::parse("panda.toml", SHIPPED).unwrap();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    let robot = RigidRobot::new(&spec, &value).unwrap();
    let text = urdf::write(&robot, "the test").unwrap();
    let again = spec_from_urdf("again.urdf", &text, &options()).unwrap();
    let again = Spec::parse("again.toml", &again).unwrap();
    let (a, b) = (
        Reference::new(&spec).unwrap(),
        Reference::new(&again).unwrap(),
    );
    let mut rng = Numbers(0x1234_5678_9abc_def1);
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        let (q, qd) = (rng.many(6, 1.0), rng.many(6, 1.0));
        let (u, ud, udd) = (rng.many(7, 2.0), rng.many(7, 2.0), rng.many(7, 5.0));
        let (ma, fa) = a.dynamics(&q, &qd, &u, &ud, &udd);
        let (mb, fb) = b.dynamics(&q, &qd, &u, &ud, &udd);
        worst = worst.max((&ma - &mb).amax() / ma.amax());
        worst = worst.max((&fa - &fb).amax() / fa.amax());
    }
    assert!(worst < 1e-12, "{worst:e}");
}

/// A robot written to turn every corner of the import: axes `-z`, `(1, 1,
/// 0)` and `(0, -1, 0)`, joints and a fixed joint turned by `rpy`, an
/// inertial turned by its own `rpy`, a prismatic joint along a skew axis,
/// products of inertia everywhere.
const TURNED: &str = r#"<robot name="turned">
  <link name="base"><inertial><origin xyz="0.1 0 0.02" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.05" ixy="0.004" ixz="-0.002" iyy="0.06" iyz="0.001" izz="0.07"/></inertial></link>
  <link name="a"><inertial><origin xyz="0 0.05 0.1" rpy="0.1 0.2 0.3"/><mass value="0.7"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="-0.002" izz="0.008"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0.0003" iyy="0.009" iyz="0" izz="0.009"/></inertial></link>
  <link name="c"><inertial><origin xyz="0 0 0.03" rpy="0.4 0 -0.2"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/></inertial></link>
  <link name="d"><inertial><origin xyz="0.01 0.02 0" rpy="0 0 0"/><mass value="0.4"/>
    <inertia ixx="0.003" ixy="-0.0002" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial></link>
  <link name="e"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.2"/>
    <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0007"/></inertial></link>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0.3 0 0.1" rpy="0.3 -0.2 0.5"/><axis xyz="0 0 -1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jb" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.1 0.2" rpy="0 0.7 0"/><axis xyz="1 1 0"/></joint>
  <joint name="jc" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.25 0 0" rpy="0.4 0 0"/></joint>
  <joint name="jd" type="prismatic"><parent link="c"/><child link="d"/>
    <origin xyz="0.05 0.02 0" rpy="0 0 0.6"/><axis xyz="0 1 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="je" type="revolute"><parent link="d"/><child link="e"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

#[test]
fn a_robot_with_turned_axes_keeps_its_poses_and_kinetic_energy() {
    let robot = urdf_rs::read_from_string(TURNED).unwrap();
    let text = spec_from_urdf("turned.urdf", TURNED, &ImportOptions::default()).unwrap();
    let spec = Spec::parse("turned.toml", &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let reference = Reference::new(&spec).unwrap();
    let m = spec.inputs.len();
    assert_eq!(m, 4, "ja, jb, jd, je");
    let mut rng = Numbers(0x0bad_cafe_f00d_1234);
    let (mut pose, mut energy): (f64, f64) = (0.0, 0.0);
    // A link's frame is its URDF axes turned by a constant: the same at every state.
    let mut turn: Vec<Option<Matrix3<f64>>> = vec![None; spec.frames.len()];
    for _ in 0..20 {
        let (q, qd) = (rng.many(6, 1.0), rng.many(6, 1.0));
        let (u, ud) = (rng.many(m, 1.0), rng.many(m, 1.0));
        let urdf = poses(&robot, &q, &u);
        for (k, f) in spec.frames.iter().enumerate() {
            let Some(link) = robot.links.iter().position(|l| l.name == f.name) else {
                continue; // a prismatic joint's mount
            };
            let (r, p) = urdf[link];
            let origin = reference.point_position(k, [0.0; 3], &q, &u);
            pose = pose.max((Vector3::from(origin) - p).amax());
            let a = r.transpose() * reference.frame_rotation(k, &q, &u);
            let first = *turn[k].get_or_insert(a);
            pose = pose.max((a - first).amax());
        }
        let t = kinetic_energy(&robot, &q, &u, &qd, &ud);
        energy = energy.max((reference.lagrangian(&q, &qd, &u, &ud) - t).abs() / t);
    }
    eprintln!("turned robot: poses within {pose:.1e}, T within {energy:.1e} (relative)");
    assert!(pose < 1e-13, "{pose:e}\n{text}");
    assert!(energy < 1e-8, "{energy:e}\n{text}");
}
