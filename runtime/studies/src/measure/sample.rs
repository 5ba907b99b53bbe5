//! The quantities a sample is measured by, each defined once here and used
//! by the CSV, the summary, the sweeps, the controller and the figures. The
//! "body" is the robot's root frame (the boxfish's box, a fish's head); its
//! position and heading are the coordinates the spec makes them
//! (`root_position`, `root_rotations` of its ModelInfo).

use boxfish_model::ModelInfo;
use boxfish_sim::simulate::Sample;

/// Where a model's measured quantities live in a sample, looked up by name
/// once per model (a sweep reads millions of samples).
struct Probe {
    velocity: Option<usize>,
    omega: Option<usize>,
    /// Offsets of every force's vector, and of the fins' only.
    forces: Vec<usize>,
    fins: Vec<usize>,
    /// The caudal fin's angle of attack.
    caudal_alpha: Option<usize>,
}

impl Probe {
    fn of(info: &ModelInfo) -> Probe {
        let at = |name: String| info.observed_offset(&name);
        let fins = fin_names(info);
        Probe {
            velocity: at(format!("velocity_{}", info.frames[0])),
            omega: at(format!("omega_{}", info.frames[0])),
            forces: force_names(info)
                .iter()
                .filter_map(|f| at(format!("F_{f}")))
                .collect(),
            fins: fins.iter().filter_map(|f| at(format!("F_{f}"))).collect(),
            caudal_alpha: fins.last().and_then(|f| at(format!("alpha_{f}"))),
        }
    }
}

/// The probe of a model, built on first use (one per model, kept for the
/// life of the process).
fn probe(info: &'static ModelInfo) -> &'static Probe {
    static PROBES: std::sync::Mutex<Vec<(usize, &'static Probe)>> =
        std::sync::Mutex::new(Vec::new());
    let key = info as *const ModelInfo as usize;
    let mut probes = PROBES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = probes.iter().find(|(k, _)| *k == key) {
        return p;
    }
    let p: &'static Probe = Box::leak(Box::new(Probe::of(info)));
    probes.push((key, p));
    p
}

fn vector_at(s: &Sample, at: Option<usize>) -> [f64; 3] {
    at.map_or([0.0; 3], |a| {
        [s.observed[a], s.observed[a + 1], s.observed[a + 2]]
    })
}

/// The torque of input `j`'s motor, N m (N for a sliding input): the
/// reaction of the prescribed motion ([`boxfish_model::Model::joint_torques`]).
pub fn torque(s: &Sample, j: usize) -> f64 {
    s.torques[j]
}

/// The mechanical power of input `j`'s motor, W: `tau_j * ud_j`, positive
/// while the motor does work on the robot and the water.
pub fn power(s: &Sample, j: usize) -> f64 {
    torque(s, j) * s.signals.thetad[j]
}

/// The power the motors draw, W: the sum over the motors of each one's
/// positive power. A hobby servo does not regenerate: the work the water or
/// the robot's inertia does on a motor (its negative power) is lost, not
/// returned to the battery or passed to another motor.
pub fn motor_power(s: &Sample) -> f64 {
    (0..s.torques.len()).map(|j| power(s, j).max(0.0)).sum()
}

/// The body's position (its root frame's origin), earth coordinates, m;
/// an axis the model does not move along reads 0.
pub fn position(s: &Sample) -> [f64; 3] {
    s.info.root_position.map(|c| c.map_or(0.0, |c| s.y[c]))
}

/// The body's velocity, earth coordinates, m/s.
pub fn position_rate(s: &Sample) -> [f64; 3] {
    let n = s.info.n();
    s.info.root_position.map(|c| c.map_or(0.0, |c| s.y[n + c]))
}

/// The heading (yaw) of the body, rad; 0 for a model that cannot turn.
pub fn heading(s: &Sample) -> f64 {
    s.info.heading().map_or(0.0, |c| s.y[c])
}

/// The heading's rate, rad/s; 0 for a model that cannot turn.
pub fn heading_rate(s: &Sample) -> f64 {
    s.info.heading().map_or(0.0, |c| s.y[s.info.n() + c])
}

/// `R^T v`: an earth-frame vector in body coordinates, with R the body's
/// rotation (for the boxfish `Rz(psi) Ry(theta) Rx(phi)`, docs/model.md 1).
pub fn to_body(s: &Sample, v: [f64; 3]) -> [f64; 3] {
    let r = s.info.root_rotation(&s.y[..s.info.n()]);
    std::array::from_fn(|j| r[0][j] * v[0] + r[1][j] * v[1] + r[2][j] * v[2])
}

/// The body's velocity in its own axes (`v_x, v_y, v_z`), m/s.
pub fn body_velocity(s: &Sample) -> [f64; 3] {
    vector_at(s, probe(s.info).velocity)
}

/// The body's angular velocity in its own axes, rad/s.
pub fn body_omega(s: &Sample) -> [f64; 3] {
    vector_at(s, probe(s.info).omega)
}

/// The applied forces' names (observed `F_NAME` vectors), in spec order.
pub fn force_names(info: &ModelInfo) -> Vec<&'static str> {
    info.observed
        .iter()
        .filter(|o| o.len == 3)
        .filter_map(|o| o.name.strip_prefix("F_"))
        .collect()
}

/// The forces with an angle of attack (observed `alpha_NAME`): the fins.
pub fn fin_names(info: &ModelInfo) -> Vec<&'static str> {
    force_names(info)
        .into_iter()
        .filter(|f| info.observed_offset(&format!("alpha_{f}")).is_some())
        .collect()
}

/// Force `name` in earth coordinates, N.
pub fn force(s: &Sample, name: &str) -> [f64; 3] {
    vector_at(s, s.info.observed_offset(&format!("F_{name}")))
}

fn sum(s: &Sample, offsets: &[usize]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for &a in offsets {
        for (k, o) in out.iter_mut().enumerate() {
            *o += s.observed[a + k];
        }
    }
    out
}

/// Sum of the fin forces, earth coordinates, N.
pub fn fin_force(s: &Sample) -> [f64; 3] {
    sum(s, &probe(s.info).fins)
}

/// All hydrodynamic forces (fins and body drag), earth coordinates, N.
pub fn total_force(s: &Sample) -> [f64; 3] {
    sum(s, &probe(s.info).forces)
}

/// The summed fin forces in body coordinates, N.
pub fn fin_force_body(s: &Sample) -> [f64; 3] {
    to_body(s, fin_force(s))
}

/// The body's acceleration in body coordinates, `R^T [Xdd, Ydd, Zdd]`,
/// m/s^2 (what an IMU at the body's origin reads, gravity aside).
pub fn body_acceleration(s: &Sample) -> [f64; 3] {
    let a = s.info.root_position.map(|c| c.map_or(0.0, |c| s.qdd[c]));
    to_body(s, a)
}

/// Horizontal speed of the body, m/s.
pub fn horizontal_speed(s: &Sample) -> f64 {
    let v = position_rate(s);
    v[0].hypot(v[1])
}

/// The angle of attack of force `name`, rad.
pub fn alpha(s: &Sample, name: &str) -> f64 {
    s.info
        .observed_offset(&format!("alpha_{name}"))
        .map_or(0.0, |at| s.observed[at])
}

/// The last fin of the spec: the caudal fin (the boxfish's tail `T`).
pub fn caudal_fin(info: &ModelInfo) -> Option<&'static str> {
    fin_names(info).last().copied()
}

/// The caudal fin's angle of attack, rad; `None` for a robot without fins
/// (one whose spec applies no force law that observes `alpha`).
pub fn caudal_alpha(s: &Sample) -> Option<f64> {
    probe(s.info).caudal_alpha.map(|a| s.observed[a])
}

/// The heading averaged over the last beat cycle at every sample,
/// `(t, mean of psi over (t - 1/f, t])`, rad: the heading with the yaw
/// ripple of each beat averaged away, as the heading controller's response
/// is measured (a shorter record at the start averages what there is).
pub fn cycle_mean_heading(samples: &[Sample], f: f64) -> Vec<(f64, f64)> {
    let period = if f.is_finite() && f > 0.0 {
        1.0 / f
    } else {
        0.0
    };
    let mut out = Vec::with_capacity(samples.len());
    let mut from = 0;
    let mut sum = 0.0;
    for (i, s) in samples.iter().enumerate() {
        sum += heading(s);
        while samples[from].t <= s.t - period + 1e-9 * period && from < i {
            sum -= heading(&samples[from]);
            from += 1;
        }
        out.push((s.t, sum / (i + 1 - from) as f64));
    }
    out
}

/// The frequency a run's cycles are measured by: that of the oscillator
/// with the largest commanded amplitude (the last of equals), Hz.
pub fn beat_frequency(gait: &boxfish_sim::cpg::Gait) -> f64 {
    let mut best = 0;
    for i in 0..gait.len() {
        if gait.amplitude[i].abs() >= gait.amplitude[best].abs() {
            best = i;
        }
    }
    gait.f.get(best).copied().unwrap_or(1.0)
}
