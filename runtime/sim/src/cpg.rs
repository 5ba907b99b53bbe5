//! Central pattern generator (CPG), eq. (1) of the paper: one oscillator
//! per prescribed input of the model (the boxfish has three: left and right
//! pectoral fin, tail; a multi-link fish has one per joint).
//!
//! Each oscillator's amplitude `k` and offset `x` follow critically damped
//! second-order filters towards the commanded amplitude `K` and offset `X`,
//! and its phase `zeta` advances at the commanded frequency plus a
//! diffusive coupling to the other oscillators (eq. 1c):
//!
//! ```text
//! kdd_i   = gamma * (gamma * (K_i - k_i) - 2 * kd_i)
//! xdd_i   = eta * (eta * (X_i - x_i) - 2 * xd_i)
//! zetad_i = 2*pi*f_i + sum_j mu_ij * k_j * sin(zeta_j - zeta_i - phi_ij)
//! theta_i = x_i + k_i * sin(zeta_i)
//! ```
//!
//! The phase lags are `phi_ij = lag_i - lag_j` from one lag per oscillator
//! (zero for the boxfish, as in the paper), so that oscillator `i` trails
//! by `lag_i` once locked: a chain of joints with growing lags carries a
//! travelling wave.
//!
//! The filters are what make gait changes smooth: a step in `K`, `X` or `f`
//! never produces a jump in `theta`. (A step in `f` does make `thetad` jump,
//! because the phase rate is algebraic in `f`.)
//!
//! This module only provides the vector field and the joint signals; the
//! caller owns the integrator.

use std::f64::consts::TAU;

/// State variables per oscillator (`k, kd, x, xd, zeta`).
pub const STATES_PER_OSCILLATOR: usize = 5;

/// Offset of the amplitude `k` within an oscillator's block.
pub const AMPLITUDE: usize = 0;
/// Offset of the amplitude rate `kd` within an oscillator's block.
pub const AMPLITUDE_RATE: usize = 1;
/// Offset of the offset `x` within an oscillator's block.
pub const OFFSET: usize = 2;
/// Offset of the offset rate `xd` within an oscillator's block.
pub const OFFSET_RATE: usize = 3;
/// Offset of the phase `zeta` within an oscillator's block.
pub const PHASE: usize = 4;
/// The names of an oscillator's states, in block order.
pub const FIELD_NAMES: [&str; STATES_PER_OSCILLATOR] = ["k", "kd", "x", "xd", "zeta"];

/// Index into the state vector of `field` (e.g. [`PHASE`]) of oscillator
/// `osc`, so callers never hard-code the `5*i + j` layout.
pub const fn state_index(osc: usize, field: usize) -> usize {
    STATES_PER_OSCILLATOR * osc + field
}

/// Length of the CPG state vector of `oscillators` oscillators.
pub const fn states(oscillators: usize) -> usize {
    STATES_PER_OSCILLATOR * oscillators
}

/// Commanded gait: the set-points the oscillators converge to.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Oscillation frequency `f_i` of each oscillator, Hz.
    pub f: Vec<f64>,
    /// Target amplitude `K_i`, rad.
    pub amplitude: Vec<f64>,
    /// Target offset `X_i`, rad.
    pub offset: Vec<f64>,
    /// Phase lag `lag_i` of each oscillator, rad (`phi_ij = lag_i - lag_j`).
    pub lag: Vec<f64>,
}

impl Gait {
    /// All joints still (zero amplitude, offset and lag) at a nominal 1 Hz,
    /// so the phases are still well defined.
    pub fn still(oscillators: usize) -> Self {
        Self {
            f: vec![1.0; oscillators],
            amplitude: vec![0.0; oscillators],
            offset: vec![0.0; oscillators],
            lag: vec![0.0; oscillators],
        }
    }

    /// Number of oscillators.
    pub fn len(&self) -> usize {
        self.f.len()
    }

    /// Whether the gait drives no oscillator.
    pub fn is_empty(&self) -> bool {
        self.f.is_empty()
    }

    /// Every oscillator at `f_hz`; oscillator `osc` beats at `amplitude_rad`.
    pub fn beating(oscillators: usize, f_hz: f64, osc: usize, amplitude_rad: f64) -> Self {
        let mut g = Self::still(oscillators);
        g.f = vec![f_hz; oscillators];
        g.with_amplitude(osc, amplitude_rad)
    }

    /// Same gait with the offset `X_i` of oscillator `osc` replaced.
    /// Out-of-range `osc` leaves the gait unchanged.
    pub fn with_offset(mut self, osc: usize, offset_rad: f64) -> Self {
        if let Some(x) = self.offset.get_mut(osc) {
            *x = offset_rad;
        }
        self
    }

    /// Same gait with the amplitude `K_i` of oscillator `osc` replaced.
    /// Out-of-range `osc` leaves the gait unchanged.
    pub fn with_amplitude(mut self, osc: usize, amplitude_rad: f64) -> Self {
        if let Some(k) = self.amplitude.get_mut(osc) {
            *k = amplitude_rad;
        }
        self
    }

    /// True when every field is finite and all have one entry per
    /// oscillator; a NaN set-point would silently poison the simulation.
    pub fn is_finite(&self) -> bool {
        let n = self.f.len();
        self.amplitude.len() == n
            && self.offset.len() == n
            && self.lag.len() == n
            && self
                .f
                .iter()
                .chain(&self.amplitude)
                .chain(&self.offset)
                .chain(&self.lag)
                .all(|v| v.is_finite())
    }
}

/// Filter and coupling gains of the CPG.
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// Amplitude filter gain, 1/s (critically damped, time constant 1/gamma).
    pub gamma: f64,
    /// Offset filter gain, 1/s (critically damped, time constant 1/eta).
    pub eta: f64,
    /// Phase coupling weights `mu_ij` (row i is driven by column j), 1/s.
    pub mu: Vec<Vec<f64>>,
}

impl Gains {
    /// gamma = eta = 10 1/s and uniform all-to-all coupling mu_ij = 2
    /// (zero self-coupling, which would be meaningless: sin(0) = 0).
    pub fn uniform(oscillators: usize) -> Self {
        Self::with_coupling(oscillators, 2.0)
    }

    /// gamma = eta = 10 1/s and all-to-all coupling `mu`.
    pub fn with_coupling(oscillators: usize, mu: f64) -> Self {
        let mu = (0..oscillators)
            .map(|i| {
                (0..oscillators)
                    .map(|j| if i == j { 0.0 } else { mu })
                    .collect()
            })
            .collect();
        Self {
            gamma: 10.0,
            eta: 10.0,
            mu,
        }
    }
}

/// Joint angles and their first two time derivatives, per oscillator.
#[derive(Debug, Clone, PartialEq)]
pub struct Signals {
    /// Joint angle `theta_i`, rad.
    pub theta: Vec<f64>,
    /// Joint angular velocity, rad/s.
    pub thetad: Vec<f64>,
    /// Joint angular acceleration, rad/s^2.
    pub thetadd: Vec<f64>,
}

impl Signals {
    /// All zero, for `oscillators` oscillators.
    pub fn zero(oscillators: usize) -> Self {
        Self {
            theta: vec![0.0; oscillators],
            thetad: vec![0.0; oscillators],
            thetadd: vec![0.0; oscillators],
        }
    }
}

/// One oscillator's state, unpacked for readability.
#[derive(Clone, Copy)]
struct Osc {
    k: f64,
    kd: f64,
    x: f64,
    xd: f64,
    zeta: f64,
}

fn osc(state: &[f64], i: usize) -> Osc {
    Osc {
        k: state[state_index(i, AMPLITUDE)],
        kd: state[state_index(i, AMPLITUDE_RATE)],
        x: state[state_index(i, OFFSET)],
        xd: state[state_index(i, OFFSET_RATE)],
        zeta: state[state_index(i, PHASE)],
    }
}

/// Critically damped second-order filter towards `target`.
fn filter_accel(value: f64, rate: f64, target: f64, gain: f64) -> f64 {
    gain * (gain * (target - value) - 2.0 * rate)
}

/// Time derivative of the CPG state under a fixed `gait`, written into `d`;
/// the caller integrates it (and picks the gait, e.g. from a [`Schedule`]).
pub fn derivative(state: &[f64], gait: &Gait, gains: &Gains, d: &mut [f64]) {
    let n = gait.len();
    let mut signals = Signals::zero(n);
    evaluate(
        state,
        gait,
        gains,
        &mut signals.theta,
        &mut signals.thetad,
        &mut signals.thetadd,
        Some(d),
    );
}

/// Joint angles with analytic first and second derivatives, written into
/// `theta`, `thetad`, `thetadd` (one entry per oscillator).
///
/// The derivatives come from the chain rule through the dynamics rather
/// than finite differences, so the torques computed from them are exact for
/// the current state. The gait is treated as constant (it is piecewise
/// constant in time).
pub fn signals_into(
    state: &[f64],
    gait: &Gait,
    gains: &Gains,
    theta: &mut [f64],
    thetad: &mut [f64],
    thetadd: &mut [f64],
) {
    evaluate(state, gait, gains, theta, thetad, thetadd, None);
}

/// Oscillators handled with stack scratch (more use the heap).
const STACK_OSCILLATORS: usize = 8;

/// The joint signals and, when `d` is given, the time derivative of the CPG
/// state, in one pass: every coupling angle's sine and cosine are computed
/// once (the phase rates, their derivatives and the state derivative all
/// need them), and every value is the same expression, in the same order,
/// as the separate definitions of eq. 1.
pub fn evaluate(
    state: &[f64],
    gait: &Gait,
    gains: &Gains,
    theta: &mut [f64],
    thetad: &mut [f64],
    thetadd: &mut [f64],
    d: Option<&mut [f64]>,
) {
    let n = gait.len();
    // n x n coupling angles, then the n phases.
    if n <= STACK_OSCILLATORS {
        let mut sin = [0.0; STACK_OSCILLATORS * (STACK_OSCILLATORS + 1)];
        let mut cos = [0.0; STACK_OSCILLATORS * (STACK_OSCILLATORS + 1)];
        evaluate_with(
            state, gait, gains, theta, thetad, thetadd, d, &mut sin, &mut cos,
        );
    } else {
        let (mut sin, mut cos) = (vec![0.0; n * (n + 1)], vec![0.0; n * (n + 1)]);
        evaluate_with(
            state, gait, gains, theta, thetad, thetadd, d, &mut sin, &mut cos,
        );
    }
}

#[allow(clippy::too_many_arguments)]
fn evaluate_with(
    state: &[f64],
    gait: &Gait,
    gains: &Gains,
    theta: &mut [f64],
    thetad: &mut [f64],
    thetadd: &mut [f64],
    d: Option<&mut [f64]>,
    sin: &mut [f64],
    cos: &mut [f64],
) {
    let n = gait.len();
    // The sine and cosine of each phase zeta_i, once (after the n x n block).
    let (sin, sin_zeta) = sin.split_at_mut(n * n);
    let (cos, cos_zeta) = cos.split_at_mut(n * n);
    for i in 0..n {
        (sin_zeta[i], cos_zeta[i]) = osc(state, i).zeta.sin_cos();
    }
    // sin and cos of a_ij = zeta_j - zeta_i - phi_ij = w_j - w_i (eq. 1c,
    // phi_ij = lag_i - lag_j), row-major, from the sine and cosine of each
    // w_i = zeta_i + lag_i: n sin/cos pairs instead of n^2 (none where the
    // lag is 0, as for the boxfish: then w_i = zeta_i).
    // The diagonal is a_ii = 0; it holds sin and cos of w_i until the
    // off-diagonal entries have been formed.
    for i in 0..n {
        let (sw, cw) = if gait.lag[i] == 0.0 {
            (sin_zeta[i], cos_zeta[i])
        } else {
            (osc(state, i).zeta + gait.lag[i]).sin_cos()
        };
        sin[i * n + i] = sw;
        cos[i * n + i] = cw;
    }
    for i in 0..n {
        let (si, ci) = (sin[i * n + i], cos[i * n + i]);
        for j in (0..n).filter(|&j| j != i) {
            let (sj, cj) = (sin[j * n + j], cos[j * n + j]);
            sin[i * n + j] = sj * ci - cj * si;
            cos[i * n + j] = cj * ci + sj * si;
        }
    }
    for i in 0..n {
        sin[i * n + i] = 0.0;
        cos[i * n + i] = 1.0;
    }
    // The phase rates zd go into `thetad` first, as scratch: every
    // acceleration needs all of them.
    for (i, zd) in thetad.iter_mut().enumerate().take(n) {
        let coupling: f64 = (0..n)
            .map(|j| gains.mu[i][j] * osc(state, j).k * sin[i * n + j])
            .sum();
        *zd = TAU * gait.f[i] + coupling;
    }
    if let Some(d) = d {
        for i in 0..n {
            let o = osc(state, i);
            d[state_index(i, AMPLITUDE)] = o.kd;
            d[state_index(i, AMPLITUDE_RATE)] =
                filter_accel(o.k, o.kd, gait.amplitude[i], gains.gamma);
            d[state_index(i, OFFSET)] = o.xd;
            d[state_index(i, OFFSET_RATE)] = filter_accel(o.x, o.xd, gait.offset[i], gains.eta);
            d[state_index(i, PHASE)] = thetad[i];
        }
    }
    for i in 0..n {
        let o = osc(state, i);
        let zd_i = thetad[i];
        // zdd_i = sum_j mu_ij [kd_j sin(a_ij) + k_j cos(a_ij) (zd_j - zd_i)]
        let zdd: f64 = (0..n)
            .map(|j| {
                let oj = osc(state, j);
                gains.mu[i][j]
                    * (oj.kd * sin[i * n + j] + oj.k * cos[i * n + j] * (thetad[j] - zd_i))
            })
            .sum();
        let (s, c) = (sin_zeta[i], cos_zeta[i]);
        let kdd = filter_accel(o.k, o.kd, gait.amplitude[i], gains.gamma);
        let xdd = filter_accel(o.x, o.xd, gait.offset[i], gains.eta);
        theta[i] = o.x + o.k * s;
        thetadd[i] = xdd + kdd * s + 2.0 * o.kd * c * zd_i + o.k * (c * zdd - s * zd_i * zd_i);
    }
    for (i, rate) in thetad.iter_mut().enumerate().take(n) {
        let o = osc(state, i);
        let (s, c) = (sin_zeta[i], cos_zeta[i]);
        *rate = o.xd + o.kd * s + o.k * c * *rate;
    }
}

/// [`signals_into`] as a value.
pub fn signals(state: &[f64], gait: &Gait, gains: &Gains) -> Signals {
    let mut s = Signals::zero(gait.len());
    signals_into(
        state,
        gait,
        gains,
        &mut s.theta,
        &mut s.thetad,
        &mut s.thetadd,
    );
    s
}

/// The CPG's state at the start of a run: at rest (zero amplitude and
/// offset), each phase at `-lag_i` so that a travelling wave starts locked.
pub fn initial_state(gait: &Gait) -> Vec<f64> {
    let mut s = vec![0.0; states(gait.len())];
    for (i, lag) in gait.lag.iter().enumerate() {
        s[state_index(i, PHASE)] = -lag;
    }
    s
}

/// State in which every oscillator already sits at the gait's amplitude
/// and offset, phases at `-lag_i`. With locked phases the coupling
/// vanishes, so a simulation can start without the filter transient.
pub fn settled_state(gait: &Gait) -> Vec<f64> {
    let mut s = initial_state(gait);
    for i in 0..gait.len() {
        s[state_index(i, AMPLITUDE)] = gait.amplitude[i];
        s[state_index(i, OFFSET)] = gait.offset[i];
    }
    s
}

/// Piecewise-constant gait command over time.
///
/// The schedule itself switches abruptly; the CPG filters turn each switch
/// into a smooth transition of the fin angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    initial: Gait,
    changes: Vec<(f64, Gait)>,
}

impl Schedule {
    /// Schedule starting with `initial` and switching to each `(t, gait)`
    /// of `changes` at time `t`.
    ///
    /// Times must be finite and strictly increasing (two switches at the
    /// same time would make the first one dead), and every gait finite;
    /// otherwise a message naming the offending entry is returned.
    pub fn new(initial: Gait, changes: impl Into<Vec<(f64, Gait)>>) -> Result<Self, String> {
        let changes = changes.into();
        if !initial.is_finite() {
            return Err("initial gait has a non-finite field".to_string());
        }
        if let Some((t, g)) = changes.iter().find(|(_, g)| g.len() != initial.len()) {
            return Err(format!(
                "the gait change at t = {t} drives {} oscillators, the initial gait {}",
                g.len(),
                initial.len()
            ));
        }
        for (n, (t, gait)) in changes.iter().enumerate() {
            if !t.is_finite() {
                return Err(format!("gait change {n}: switch time {t} is not finite"));
            }
            if !gait.is_finite() {
                return Err(format!("gait change {n} (t = {t}): non-finite gait field"));
            }
            if n > 0 {
                let prev = changes[n - 1].0;
                if *t <= prev {
                    return Err(format!(
                        "gait change {n}: switch time {t} is not after the previous one ({prev})"
                    ));
                }
            }
        }
        Ok(Self { initial, changes })
    }

    /// Schedule that never changes gait.
    pub fn constant(gait: Gait) -> Self {
        Self {
            initial: gait,
            changes: Vec::new(),
        }
    }

    /// Gait in force at time `t`: the latest change with switch time
    /// `<= t` (so a switch applies from its own instant on), or the
    /// initial gait before the first change. A NaN `t` gives the initial
    /// gait.
    pub fn gait_at(&self, t: f64) -> &Gait {
        let n = self.changes.partition_point(|(ts, _)| *ts <= t);
        match n {
            0 => &self.initial,
            _ => &self.changes[n - 1].1,
        }
    }

    /// Switch times in increasing order, e.g. to stop an adaptive
    /// integrator exactly at each discontinuity of the vector field.
    pub fn switch_times(&self) -> Vec<f64> {
        self.changes.iter().map(|(t, _)| *t).collect()
    }

    /// Gait before the first switch.
    pub fn initial(&self) -> &Gait {
        &self.initial
    }

    /// The `(switch time, gait)` entries, sorted by time.
    pub fn changes(&self) -> &[(f64, Gait)] {
        &self.changes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type State = Vec<f64>;
    /// The boxfish's three oscillators, for these tests.
    const OSCILLATORS: usize = 3;
    const CPG_STATES: usize = states(OSCILLATORS);
    const LEFT: usize = 0;
    const RIGHT: usize = 1;
    const TAIL: usize = 2;
    const FIN_NAMES: [&str; 3] = ["L", "R", "T"];

    fn deriv(s: &[f64], gait: &Gait, gains: &Gains) -> State {
        let mut d = vec![0.0; s.len()];
        derivative(s, gait, gains, &mut d);
        d
    }

    fn forward(f: f64, k: f64) -> Gait {
        Gait::beating(OSCILLATORS, f, TAIL, k)
    }

    /// Classic fixed-step RK4; test-only, the library has no integrator.
    fn rk4_step(s: &State, gait: &Gait, gains: &Gains, h: f64) -> State {
        let add = |a: &State, b: &State, c: f64| -> State {
            a.iter().zip(b).map(|(x, y)| x + c * y).collect()
        };
        let k1 = deriv(s, gait, gains);
        let k2 = deriv(&add(s, &k1, 0.5 * h), gait, gains);
        let k3 = deriv(&add(s, &k2, 0.5 * h), gait, gains);
        let k4 = deriv(&add(s, &k3, h), gait, gains);
        (0..s.len())
            .map(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect()
    }

    /// Integrates from `s0` for `steps` steps of `h`, picking the gait at
    /// the start of each step; returns the states at every step.
    fn trajectory(
        s0: State,
        schedule: &Schedule,
        gains: &Gains,
        h: f64,
        steps: usize,
    ) -> Vec<State> {
        let mut out = Vec::with_capacity(steps + 1);
        out.push(s0.clone());
        let mut s = s0;
        for n in 0..steps {
            let gait = schedule.gait_at(n as f64 * h);
            s = rk4_step(&s, gait, gains, h);
            out.push(s.clone());
        }
        out
    }

    fn coupled_setup() -> (Gait, Gains, State) {
        let gait = Gait {
            f: vec![0.8, 1.3, 1.1],
            amplitude: vec![0.3, -0.2, 0.5],
            offset: vec![0.1, -0.05, 0.2],
            lag: vec![0.0, 0.7, -1.1],
        };
        let gains = Gains {
            gamma: 7.0,
            eta: 5.0,
            mu: vec![
                vec![0.0, 1.5, 2.5],
                vec![0.7, 0.0, 1.9],
                vec![3.0, 1.2, 0.0],
            ],
        };
        let mut s0 = vec![0.0; CPG_STATES];
        for (i, (k, kd, x, xd, z)) in [
            (0.05, 0.4, 0.0, -0.3, 0.0),
            (0.0, -0.2, 0.02, 0.1, 1.0),
            (0.1, 0.0, -0.1, 0.5, 2.0),
        ]
        .into_iter()
        .enumerate()
        {
            s0[state_index(i, AMPLITUDE)] = k;
            s0[state_index(i, AMPLITUDE_RATE)] = kd;
            s0[state_index(i, OFFSET)] = x;
            s0[state_index(i, OFFSET_RATE)] = xd;
            s0[state_index(i, PHASE)] = z;
        }
        (gait, gains, s0)
    }

    #[test]
    fn analytic_derivatives_match_finite_differences_with_coupling() {
        let (gait, gains, s0) = coupled_setup();
        let h = 2e-5;
        let steps = 150_000; // 3 s
        let traj = trajectory(s0, &Schedule::constant(gait.clone()), &gains, h, steps);
        let sig: Vec<Signals> = traj.iter().map(|s| signals(s, &gait, &gains)).collect();

        let mut err_d = [0.0f64; OSCILLATORS];
        let mut err_dd = [0.0f64; OSCILLATORS];
        let mut max_d = [0.0f64; OSCILLATORS];
        let mut max_dd = [0.0f64; OSCILLATORS];
        let mut max_coupling = [0.0f64; OSCILLATORS];
        for n in (1..steps).step_by(50) {
            let zd = deriv(&traj[n], &gait, &gains);
            for i in 0..OSCILLATORS {
                let fd = (sig[n + 1].theta[i] - sig[n - 1].theta[i]) / (2.0 * h);
                let fdd = (sig[n + 1].thetad[i] - sig[n - 1].thetad[i]) / (2.0 * h);
                err_d[i] = err_d[i].max((sig[n].thetad[i] - fd).abs());
                err_dd[i] = err_dd[i].max((sig[n].thetadd[i] - fdd).abs());
                max_d[i] = max_d[i].max(sig[n].thetad[i].abs());
                max_dd[i] = max_dd[i].max(sig[n].thetadd[i].abs());
                let coupling = zd[state_index(i, PHASE)] - TAU * gait.f[i];
                max_coupling[i] = max_coupling[i].max(coupling.abs());
            }
        }
        for i in 0..OSCILLATORS {
            assert!(
                max_coupling[i] > 0.1,
                "coupling not exercised on {}",
                FIN_NAMES[i]
            );
            let rel_d = err_d[i] / max_d[i];
            let rel_dd = err_dd[i] / max_dd[i];
            assert!(rel_d < 1e-6, "thetad {}: rel err {rel_d:e}", FIN_NAMES[i]);
            assert!(
                rel_dd < 1e-6,
                "thetadd {}: rel err {rel_dd:e}",
                FIN_NAMES[i]
            );
        }
    }

    #[test]
    fn signals_theta_and_derivative_consistent_with_state() {
        let (gait, gains, s0) = coupled_setup();
        let sig = signals(&s0, &gait, &gains);
        let d = deriv(&s0, &gait, &gains);
        for i in 0..OSCILLATORS {
            let k = s0[state_index(i, AMPLITUDE)];
            let x = s0[state_index(i, OFFSET)];
            let z = s0[state_index(i, PHASE)];
            assert_eq!(sig.theta[i], x + k * z.sin());
            let td = d[state_index(i, OFFSET)]
                + d[state_index(i, AMPLITUDE)] * z.sin()
                + k * z.cos() * d[state_index(i, PHASE)];
            assert!((sig.thetad[i] - td).abs() < 1e-12);
        }
    }

    #[test]
    fn forward_gait_from_rest_settles_to_commanded_tail_amplitude() {
        let k_t = 20f64.to_radians();
        let gait = forward(1.0, k_t);
        let gains = Gains::uniform(OSCILLATORS);
        let h = 1e-3;
        let steps = 3000;
        let traj = trajectory(
            vec![0.0; CPG_STATES],
            &Schedule::constant(gait.clone()),
            &gains,
            h,
            steps,
        );
        let last = &traj[steps];

        assert!((last[state_index(TAIL, AMPLITUDE)] - k_t).abs() < 1e-3);

        let period_steps = 1000; // f = 1 Hz
        let tail: Vec<f64> = traj[steps - period_steps..]
            .iter()
            .map(|s| signals(s, &gait, &gains).theta[TAIL])
            .collect();
        let max = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = tail.iter().copied().fold(f64::INFINITY, f64::min);
        let pp = max - min;
        assert!(
            (pp - 2.0 * k_t).abs() < 0.02 * 2.0 * k_t,
            "peak-to-peak {pp}"
        );

        // Pectoral fins: K = X = 0 from rest keeps k and x exactly zero, so
        // theta is exactly zero even though the coupling advances zeta.
        for s in &traj {
            let sig = signals(s, &gait, &gains);
            for fin in [LEFT, RIGHT] {
                assert_eq!(sig.theta[fin], 0.0);
                assert_eq!(sig.thetad[fin], 0.0);
                assert_eq!(sig.thetadd[fin], 0.0);
            }
        }
        for fin in [LEFT, RIGHT] {
            assert!(last[state_index(fin, PHASE)] > 0.0);
            assert_eq!(last[state_index(fin, AMPLITUDE)], 0.0);
            assert_eq!(last[state_index(fin, OFFSET)], 0.0);
        }
    }

    #[test]
    fn schedule_lookup_is_piecewise_constant_including_switch_instants() {
        let g0 = Gait::still(OSCILLATORS);
        let g1 = forward(1.0, 0.3);
        let g2 = forward(2.0, 0.3).with_offset(TAIL, 0.1);
        let sched = Schedule::new(g0.clone(), vec![(1.0, g1.clone()), (2.5, g2.clone())]).unwrap();
        assert_eq!(sched.switch_times(), vec![1.0, 2.5]);
        assert_eq!(sched.gait_at(-5.0), &g0);
        assert_eq!(sched.gait_at(0.0), &g0);
        assert_eq!(sched.gait_at(1.0 - 1e-12), &g0);
        assert_eq!(sched.gait_at(1.0), &g1);
        assert_eq!(sched.gait_at(2.0), &g1);
        assert_eq!(sched.gait_at(2.5), &g2);
        assert_eq!(sched.gait_at(1e9), &g2);
        assert_eq!(sched.gait_at(f64::NAN), &g0);
        assert_eq!(sched.initial(), &g0);
        assert_eq!(sched.changes().len(), 2);

        let c = Schedule::constant(g1.clone());
        assert!(c.switch_times().is_empty());
        assert_eq!(c.gait_at(123.0), &g1);
        // Arrays are accepted too.
        assert!(Schedule::new(g0.clone(), [(0.5, g1)]).is_ok());
        assert!(Schedule::new(g0, Vec::new()).is_ok());
    }

    #[test]
    fn schedule_rejects_unsorted_duplicate_and_non_finite_entries() {
        let g = Gait::still(OSCILLATORS);
        let c = || g.clone();
        assert!(Schedule::new(c(), vec![(2.0, c()), (1.0, c())]).is_err());
        assert!(Schedule::new(c(), vec![(1.0, c()), (1.0, c())]).is_err());
        assert!(Schedule::new(c(), vec![(f64::NAN, c())]).is_err());
        assert!(Schedule::new(c(), vec![(0.0, c()), (f64::INFINITY, c())]).is_err());
        // Every gait drives the same oscillators.
        assert!(Schedule::new(c(), vec![(1.0, Gait::still(2))]).is_err());
        let bad = forward(f64::NAN, 0.1);
        assert!(Schedule::new(bad.clone(), Vec::new()).is_err());
        assert!(Schedule::new(c(), vec![(1.0, bad)]).is_err());
    }

    #[test]
    fn frequency_switch_keeps_theta_continuous() {
        let k_t = 20f64.to_radians();
        let t_switch = 1.5;
        let sched = Schedule::new(forward(1.0, k_t), vec![(t_switch, forward(2.0, k_t))]).unwrap();
        let gains = Gains::uniform(OSCILLATORS);
        let h = 1e-3;
        let steps = 3000;
        let traj = trajectory(settled_state(sched.initial()), &sched, &gains, h, steps);

        // Signals at each step start, evaluated with the gait that step used.
        let sig: Vec<Signals> = (0..=steps)
            .map(|n| signals(&traj[n], sched.gait_at(n as f64 * h), &gains))
            .collect();
        let max_dd = sig
            .iter()
            .flat_map(|s| s.thetadd.clone())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let n_switch = (t_switch / h).round() as usize;
        let mut jump_near_switch = 0.0f64;
        for n in 0..steps {
            for i in 0..OSCILLATORS {
                let jump = (sig[n + 1].theta[i] - sig[n].theta[i]).abs();
                // Mean value theorem within one step of constant gait.
                let bound = h * sig[n].thetad[i].abs() + h * h * max_dd;
                assert!(jump <= bound + 1e-12, "step {n} fin {i}: {jump} > {bound}");
                if n.abs_diff(n_switch) <= 2 {
                    jump_near_switch = jump_near_switch.max(jump);
                }
            }
        }
        // Tail rate after the switch is at most 2*pi*2*K_T.
        assert!(jump_near_switch <= h * TAU * 2.0 * k_t * 1.01);

        // The new frequency is really in force: zeta_T advances 2*pi*2 per s.
        let dz =
            traj[steps][state_index(TAIL, PHASE)] - traj[steps - 1000][state_index(TAIL, PHASE)];
        assert!((dz - 2.0 * TAU).abs() < 1e-9, "dz = {dz}");
        let tail: Vec<f64> = sig[steps - 500..].iter().map(|s| s.theta[TAIL]).collect();
        let pp = tail.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - tail.iter().copied().fold(f64::INFINITY, f64::min);
        assert!((pp - 2.0 * k_t).abs() < 0.02 * 2.0 * k_t);
    }

    #[test]
    fn defaults_and_helpers() {
        let g = Gait::still(OSCILLATORS);
        assert_eq!(g.f, [1.0; 3]);
        assert_eq!(g.amplitude, [0.0; 3]);
        assert_eq!(g.offset, [0.0; 3]);
        let gains = Gains::uniform(OSCILLATORS);
        assert_eq!((gains.gamma, gains.eta), (10.0, 10.0));
        for i in 0..OSCILLATORS {
            for j in 0..OSCILLATORS {
                assert_eq!(gains.mu[i][j], if i == j { 0.0 } else { 2.0 });
            }
        }
        let fw = forward(1.5, 0.2);
        assert_eq!(fw.f, [1.5; 3]);
        assert_eq!(fw.amplitude, [0.0, 0.0, 0.2]);
        assert_eq!(fw.offset, [0.0; 3]);
        assert_eq!(fw.clone().with_offset(7, 1.0), fw);
        assert_eq!(
            fw.clone().with_amplitude(LEFT, 0.1).amplitude,
            [0.1, 0.0, 0.2]
        );
        assert_eq!(state_index(TAIL, PHASE), 14);
        assert_eq!(CPG_STATES, 15);

        // Settled state: amplitude/offset filters at rest, phases advance
        // at exactly 2*pi*f because equal phases cancel the coupling.
        let gait = fw.with_offset(TAIL, -0.1);
        let d = deriv(&settled_state(&gait), &gait, &gains);
        for i in 0..OSCILLATORS {
            for field in [AMPLITUDE, AMPLITUDE_RATE, OFFSET, OFFSET_RATE] {
                assert_eq!(d[state_index(i, field)], 0.0);
            }
            assert_eq!(d[state_index(i, PHASE)], TAU * 1.5);
        }
    }

    #[test]
    fn phase_lags_give_a_travelling_wave_that_stays_locked() {
        // A chain of four joints, each trailing the previous by 60 deg.
        let n = 4;
        let lag: Vec<f64> = (0..n).map(|i| i as f64 * 60f64.to_radians()).collect();
        let mut gait = Gait::still(n);
        gait.f = vec![1.5; n];
        gait.amplitude = vec![0.3; n];
        gait.lag = lag.clone();
        let gains = Gains::uniform(n);
        // Settled and locked: the coupling vanishes and every phase runs at 2 pi f.
        let s = settled_state(&gait);
        let d = deriv(&s, &gait, &gains);
        for i in 0..n {
            assert!((d[state_index(i, PHASE)] - TAU * 1.5).abs() < 1e-12);
            assert_eq!(s[state_index(i, PHASE)], -lag[i]);
        }
        // Knocked off the lags, the coupling pulls the phases back to them.
        let mut s0 = initial_state(&gait);
        s0[state_index(2, PHASE)] += 0.5;
        let h = 1e-3;
        let traj = trajectory(s0, &Schedule::constant(gait.clone()), &gains, h, 8000);
        let last = &traj[8000];
        for i in 1..n {
            let dz = last[state_index(i - 1, PHASE)] - last[state_index(i, PHASE)];
            let want = lag[i] - lag[i - 1];
            assert!(
                (dz - want).abs() < 1e-3,
                "joint {i} trails by {dz} rad, not {want}"
            );
        }
        // And the joint angles form the wave: theta_i peaks lag_i later.
        let sig = signals(last, &gait, &gains);
        let zeta0 = last[state_index(0, PHASE)];
        for (theta, lag) in sig.theta.iter().zip(&lag) {
            let expect = 0.3 * (zeta0 - lag).sin();
            assert!((theta - expect).abs() < 1e-3);
        }
    }
}
