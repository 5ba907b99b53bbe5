//! The catalogue of built-in scenarios: `forward` and `turning` for every
//! robot, and the robots' own (the boxfish's paper experiments, the
//! multi-link fishes' waves). This is the one module that knows robots by
//! name.

use crate::scenario::{ControllerSpec, Scenario, input_short_names};
use boxfish_sim::cpg::Gait;
use boxfish_sim::robot::Robot;
use boxfish_sim::simulate::{Initial, Settings};

/// The robot a command runs when it names none.
pub const DEFAULT_ROBOT: &str = "boxfish";

/// Names of the built-in scenarios of every robot.
pub const GENERIC: &[&str] = &["forward", "turning"];

/// The built-in scenarios a robot has beyond [`GENERIC`].
fn own_names(robot: &str) -> &'static [&'static str] {
    match robot {
        "boxfish" => &["heading"],
        _ => &[],
    }
}

/// Names of the built-in scenarios of a robot: [`GENERIC`] and its own.
pub fn names(robot: &str) -> Vec<&'static str> {
    let mut v = GENERIC.to_vec();
    v.extend(own_names(robot));
    v
}

/// The built-in scenario `name` of the robot `robot`: the robot's own,
/// else the generic one (`forward` beats every input at 1 Hz and 20 deg,
/// `turning` adds a 20 deg offset on the last); `Ok(None)` for a name it
/// has not, an error for an unknown robot.
pub fn builtin(robot: &str, name: &str) -> Result<Option<Scenario>, String> {
    let m = Robot::new(robot)?;
    let own = match m.info().name {
        "boxfish" => boxfish(&m, name),
        "carangiform" => carangiform(&m, name),
        "anguilliform" => anguilliform(&m, name),
        _ => None,
    };
    Ok(own.or_else(|| generic(m, name)))
}

/// [`builtin`] of the default robot.
pub fn default_builtin(name: &str) -> Option<Scenario> {
    builtin(DEFAULT_ROBOT, name).ok().flatten()
}

fn generic(m: Robot, name: &str) -> Option<Scenario> {
    let k = 20f64.to_radians();
    let n = m.info().m();
    let mut gait = m.still_gait();
    gait.amplitude = vec![k; n];
    let initial = Initial::zero(m.info().n());
    let (gait, description) = match name {
        "forward" => (gait, "every input beating at 1 Hz, 20 deg, in phase"),
        "turning" => (
            gait.with_offset(n.saturating_sub(1), k),
            "every input beating at 1 Hz, 20 deg, the last offset by 20 deg",
        ),
        _ => return None,
    };
    let duration = Settings::default().duration;
    Some(open_loop(name, description, m, gait, initial, duration))
}

/// A scenario of one gait from `initial`, open loop, the solver's default
/// settings but for its `duration` (s).
fn open_loop(
    name: &str,
    description: impl Into<String>,
    robot: Robot,
    gait: Gait,
    initial: Initial,
    duration: f64,
) -> Scenario {
    Scenario {
        name: name.into(),
        description: description.into(),
        settings: Settings {
            duration,
            ..Settings::default()
        },
        gait,
        changes: Vec::new(),
        initial,
        model: robot,
        preset: None,
        controller: None,
    }
}

/// The index of the input with gait short name `short` (`T` for `theta_T`).
fn input(m: &Robot, short: &str) -> usize {
    input_short_names(m)
        .iter()
        .position(|s| s == short)
        .unwrap_or_else(|| panic!("the {} spec has no input `{short}`", m.info().name))
}

fn boxfish(m: &Robot, name: &str) -> Option<Scenario> {
    let tail = input(m, "T");
    let mut initial = Initial::zero(m.info().n());
    let xd = m.info().coordinate("X")?;
    initial.qd[xd] = 0.1; // [choice] docs/model.md 7: 0.1 m/s along X
    let beating = |f: f64| {
        let mut g = m.still_gait();
        g.f = vec![f; g.len()];
        g.with_amplitude(tail, 20f64.to_radians())
    };
    match name {
        "forward" => Some(Scenario {
            name: "forward".into(),
            description: "Forward gait of Fig. 4: f = 1 Hz, K_T = 20 deg, pectoral fins still"
                .into(),
            settings: Settings::default(),
            gait: beating(1.0),
            changes: Vec::new(),
            initial,
            model: m.clone(),
            preset: None,
            controller: None,
        }),
        "turning" => Some(Scenario {
            name: "turning".into(),
            description: "Turning gait of Fig. 5: f = 1.2 Hz, K_T = 20 deg, X_T = 20 deg".into(),
            settings: Settings {
                duration: 40.0,
                ..Settings::default()
            },
            gait: beating(1.2).with_offset(tail, 20f64.to_radians()),
            changes: Vec::new(),
            initial,
            model: m.clone(),
            controller: None,
            preset: None,
        }),
        "heading" => Some(Scenario {
            name: "heading".into(),
            description: format!(
                "Heading control: the forward gait for {HEADING_START} s, then a PI law on the tail offset X_T turns to {HEADING_STEP} deg and holds it"
            ),
            settings: Settings {
                duration: HEADING_DURATION,
                ..Settings::default()
            },
            gait: beating(1.0),
            changes: Vec::new(),
            initial,
            model: m.clone(),
            controller: Some(ControllerSpec::heading(m, HEADING_STEP, HEADING_START)),
            preset: None,
        }),
        _ => None,
    }
}

/// The heading step of the built-in `heading` scenario: straight for
/// [`HEADING_START`] s, then a set-point [`HEADING_STEP`] deg away, held
/// until [`HEADING_DURATION`] s (a 90 deg turn at the offset limit of 30 deg
/// takes about 40 s at 1 Hz).
pub const HEADING_START: f64 = 30.0;
pub const HEADING_STEP: f64 = 90.0;
pub const HEADING_DURATION: f64 = 120.0;

/// The multi-link fish: a travelling wave down the three tail joints
/// (amplitude growing towards the caudal fin, each joint trailing the one
/// before by 60 deg, so the wave spans half a wavelength over the tail), and
/// the same wave bent by a 10 deg offset at every joint to turn.
fn carangiform(m: &Robot, name: &str) -> Option<Scenario> {
    let joints = ["1", "2", "3"].map(|j| input(m, j));
    let mut initial = Initial::zero(m.info().n());
    initial.qd[m.info().coordinate("X")?] = 0.1; // [choice] as the boxfish: 0.1 m/s along X
    let mut wave = m.still_gait();
    for (k, &j) in joints.iter().enumerate() {
        wave.amplitude[j] = (10.0 * (k + 1) as f64).to_radians();
        wave.lag[j] = (60.0 * k as f64).to_radians();
    }
    let (gait, description, duration) = match name {
        "forward" => (
            wave,
            "Travelling wave: f = 1 Hz, K = 10/20/30 deg, lags 0/60/120 deg",
            20.0,
        ),
        "turning" => {
            let mut g = wave;
            for &j in &joints {
                g.offset[j] = 10f64.to_radians();
            }
            (
                g,
                "Travelling wave bent to turn: f = 1 Hz, K = 10/20/30 deg, lags 0/60/120 deg, X = 10 deg at every joint",
                40.0,
            )
        }
        _ => return None,
    };
    Some(open_loop(
        name,
        description,
        m.clone(),
        gait,
        initial,
        duration,
    ))
}

/// Joints of the anguilliform robot, `theta_1` (behind the head) to
/// `theta_9` (the caudal fin's).
const ANGUILLIFORM_JOINTS: usize = 9;

/// Body waves along the anguilliform robot's jointed length
/// **\[choice\]**: one, as anguilliform swimmers (eels, lampreys) and
/// AmphiBot II's swimming gaits carry about one wavelength on the body. The
/// lag from one joint to the next is 2 pi times this over the joints:
/// 360/9 = 40 deg.
pub const ANGUILLIFORM_WAVES: f64 = 1.0;

/// Amplitude envelope of the anguilliform wave, deg **\[choice\]**: linear
/// from 10 deg at joint 1 to 30 deg at joint 9 (2.5 deg a joint), the
/// carangiform robot's 10-30 deg spread over the whole body, growing
/// towards the tail as an eel's does.
pub const ANGUILLIFORM_AMPLITUDE_DEG: (f64, f64) = (10.0, 30.0);

/// Offset of every joint in the anguilliform `turning` gait, deg
/// **\[choice\]**: 3 deg at each of the nine joints bends the body 27 deg
/// in all, near the carangiform turning gait's 3 x 10 = 30 deg.
pub const ANGUILLIFORM_TURN_OFFSET_DEG: f64 = 3.0;

/// The eel-like robot: a travelling wave from head to tail at 1 Hz, one
/// wavelength over the nine joints (each trailing the one before by
/// 40 deg), its amplitude growing linearly from 10 deg at joint 1 to 30 deg
/// at the fin; and the same wave bent by 3 deg at every joint to turn.
fn anguilliform(m: &Robot, name: &str) -> Option<Scenario> {
    let joints: Vec<usize> = (1..=ANGUILLIFORM_JOINTS)
        .map(|j| input(m, &j.to_string()))
        .collect();
    let mut initial = Initial::zero(m.info().n());
    initial.qd[m.info().coordinate("X")?] = 0.1; // [choice] as the boxfish: 0.1 m/s along X
    let (k_head, k_tail) = ANGUILLIFORM_AMPLITUDE_DEG;
    let n = joints.len();
    let lag_deg = 360.0 * ANGUILLIFORM_WAVES / n as f64;
    let mut wave = m.still_gait();
    for (k, &j) in joints.iter().enumerate() {
        let s = k as f64 / (n - 1) as f64;
        wave.amplitude[j] = (k_head + (k_tail - k_head) * s).to_radians();
        wave.lag[j] = (lag_deg * k as f64).to_radians();
    }
    let wave_text = format!(
        "f = 1 Hz, K = {k_head:.0} to {k_tail:.0} deg linear from joint 1 to joint {n}, lag {lag_deg:.0} deg a joint ({ANGUILLIFORM_WAVES} wavelength on the body)"
    );
    let (gait, description, duration) = match name {
        "forward" => (
            wave,
            format!("Anguilliform travelling wave: {wave_text}"),
            20.0,
        ),
        "turning" => {
            let mut g = wave;
            for &j in &joints {
                g.offset[j] = ANGUILLIFORM_TURN_OFFSET_DEG.to_radians();
            }
            (
                g,
                format!(
                    "Anguilliform travelling wave bent to turn: {wave_text}, X = {ANGUILLIFORM_TURN_OFFSET_DEG:.0} deg at every joint"
                ),
                40.0,
            )
        }
        _ => return None,
    };
    Some(open_loop(
        name,
        description,
        m.clone(),
        gait,
        initial,
        duration,
    ))
}
