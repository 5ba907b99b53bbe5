//! Eq. (1): the right-hand side of the oscillators (the amplitude and
//! offset filters, the coupled phases) and the joint signals they produce.

use std::f64::consts::TAU;

use crate::cpg::gait::Gait;
use crate::cpg::state::{
    AMPLITUDE, AMPLITUDE_RATE, OFFSET, OFFSET_RATE, PHASE, STATES_PER_OSCILLATOR, state_index,
};
use crate::lane_number::LaneNumber;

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
struct Osc<S> {
    k: S,
    kd: S,
    x: S,
    xd: S,
    zeta: S,
}

#[inline(always)]
fn osc<S: LaneNumber>(state: &[S], i: usize) -> Osc<S> {
    Osc {
        k: state[state_index(i, AMPLITUDE)],
        kd: state[state_index(i, AMPLITUDE_RATE)],
        x: state[state_index(i, OFFSET)],
        xd: state[state_index(i, OFFSET_RATE)],
        zeta: state[state_index(i, PHASE)],
    }
}

/// A sum in order, as `f64`'s `Sum` folds it (from -0.0).
#[inline(always)]
fn sum<S: LaneNumber>(terms: impl Iterator<Item = S>) -> S {
    terms.fold(S::splat(-0.0), |a, b| a + b)
}

/// Critically damped second-order filter towards `target`.
#[inline(always)]
fn filter_accel<S: LaneNumber>(value: S, rate: S, target: S, gain: f64) -> S {
    let gain = S::splat(gain);
    gain * (gain * (target - value) - S::splat(2.0) * rate)
}

/// A gait's commands, as the numbers the CPG runs on: one gait's on `f64`,
/// or one gait a lane on [`boxfish_model::Lanes`].
#[derive(Debug, Clone, Copy)]
pub struct Commands<'a, S> {
    pub f: &'a [S],
    pub amplitude: &'a [S],
    pub offset: &'a [S],
    pub lag: &'a [S],
}

impl<'a> Commands<'a, f64> {
    /// One gait's commands.
    pub fn of(gait: &'a Gait) -> Self {
        Commands {
            f: &gait.f,
            amplitude: &gait.amplitude,
            offset: &gait.offset,
            lag: &gait.lag,
        }
    }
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
        let gait = Commands::of(gait);
        evaluate_sized(
            state, gait, gains, theta, thetad, thetadd, d, &mut sin, &mut cos,
        );
    } else {
        let (mut sin, mut cos) = (vec![0.0; n * (n + 1)], vec![0.0; n * (n + 1)]);
        let gait = Commands::of(gait);
        evaluate_sized(
            state, gait, gains, theta, thetad, thetadd, d, &mut sin, &mut cos,
        );
    }
}

/// Room for the sines and cosines of the coupling angles of a CPG's
/// oscillators, kept from one evaluation to the next so that a run's steps
/// allocate nothing (the eel's nine oscillators are more than the stack
/// scratch of [`evaluate`] holds).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scratch<S = f64> {
    sin: Vec<S>,
    cos: Vec<S>,
}

impl<S: LaneNumber> Scratch<S> {
    /// Scratch for `oscillators` oscillators.
    pub fn new(oscillators: usize) -> Self {
        let len = oscillators * (oscillators + 1);
        Scratch {
            sin: vec![S::splat(0.0); len],
            cos: vec![S::splat(0.0); len],
        }
    }
}

/// [`evaluate`] with the caller's scratch (sized for the gait's
/// oscillators by [`Scratch::new`]).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_in(
    state: &[f64],
    gait: &Gait,
    gains: &Gains,
    theta: &mut [f64],
    thetad: &mut [f64],
    thetadd: &mut [f64],
    d: Option<&mut [f64]>,
    scratch: &mut Scratch,
) {
    let gait = Commands::of(gait);
    evaluate_lanes(state, gait, gains, theta, thetad, thetadd, d, scratch);
}

/// [`evaluate_in`] on any number: on [`boxfish_model::Lanes`], every lane
/// under its own gait, each lane bit for bit its `f64` evaluation.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_lanes<S: LaneNumber>(
    state: &[S],
    gait: Commands<S>,
    gains: &Gains,
    theta: &mut [S],
    thetad: &mut [S],
    thetadd: &mut [S],
    d: Option<&mut [S]>,
    scratch: &mut Scratch<S>,
) {
    let Scratch { sin, cos } = scratch;
    evaluate_sized(state, gait, gains, theta, thetad, thetadd, d, sin, cos);
}

/// [`evaluate_with`] compiled for each oscillator count up to
/// [`STACK_OSCILLATORS`], so that its loops over the oscillators have
/// constant bounds (unrolled, without bounds checks), and for any count
/// beyond.
#[allow(clippy::too_many_arguments)]
fn evaluate_sized<S: LaneNumber>(
    state: &[S],
    gait: Commands<S>,
    gains: &Gains,
    theta: &mut [S],
    thetad: &mut [S],
    thetadd: &mut [S],
    d: Option<&mut [S]>,
    sin: &mut [S],
    cos: &mut [S],
) {
    macro_rules! sizes {
        ($($k:literal)*) => {
            match gait.f.len() {
                $($k => evaluate_with::<S, $k>(state, gait, gains, theta, thetad, thetadd, d, sin, cos),)*
                _ => evaluate_with::<S, 0>(state, gait, gains, theta, thetad, thetadd, d, sin, cos),
            }
        };
    }
    sizes!(1 2 3 4 5 6 7 8);
}

/// The CPG's evaluation for `N` oscillators (`N = 0`: as many as the gait
/// has).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn evaluate_with<S: LaneNumber, const N: usize>(
    state: &[S],
    gait: Commands<S>,
    gains: &Gains,
    theta: &mut [S],
    thetad: &mut [S],
    thetadd: &mut [S],
    d: Option<&mut [S]>,
    sin: &mut [S],
    cos: &mut [S],
) {
    let n = if N == 0 { gait.f.len() } else { N };
    let (theta, thetad, thetadd) = (&mut theta[..n], &mut thetad[..n], &mut thetadd[..n]);
    // The state's blocks, one slice for the bounds checks to test once.
    let oscs = &state[..STATES_PER_OSCILLATOR * n];
    let osc = |i: usize| osc(oscs, i);
    // The sine and cosine of each phase zeta_i, once (after the n x n block).
    let (sin, sin_zeta) = sin.split_at_mut(n * n);
    let (cos, cos_zeta) = cos.split_at_mut(n * n);
    let (sin_zeta, cos_zeta) = (&mut sin_zeta[..n], &mut cos_zeta[..n]);
    for i in 0..n {
        (sin_zeta[i], cos_zeta[i]) = osc(i).zeta.sin_cos();
    }
    // sin and cos of a_ij = zeta_j - zeta_i - phi_ij = w_j - w_i (eq. 1c,
    // phi_ij = lag_i - lag_j), row-major, from the sine and cosine of each
    // w_i = zeta_i + lag_i: n sin/cos pairs instead of n^2 (none where the
    // lag is 0, as for the boxfish: then w_i = zeta_i).
    // The diagonal is a_ii = 0; it holds sin and cos of w_i until the
    // off-diagonal entries have been formed.
    for i in 0..n {
        let mut no_lag = [false; boxfish_model::LANES];
        let no_lag = &mut no_lag[..S::COUNT];
        for (k, z) in no_lag.iter_mut().enumerate() {
            *z = gait.lag[i].lane(k) == 0.0;
        }
        let (sw, cw) = if no_lag.iter().all(|&z| z) {
            (sin_zeta[i], cos_zeta[i])
        } else {
            let (sw, cw) = (osc(i).zeta + gait.lag[i]).sin_cos();
            (
                S::select(no_lag, sin_zeta[i], sw),
                S::select(no_lag, cos_zeta[i], cw),
            )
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
        sin[i * n + i] = S::splat(0.0);
        cos[i * n + i] = S::splat(1.0);
    }
    // The phase rates zd go into `thetad` first, as scratch: every
    // acceleration needs all of them.
    for (i, zd) in thetad.iter_mut().enumerate() {
        let (mu, sin) = (&gains.mu[i][..n], &sin[i * n..(i + 1) * n]);
        let coupling = sum(mu
            .iter()
            .zip(oscs.chunks_exact(STATES_PER_OSCILLATOR))
            .zip(sin)
            .map(|((&m, b), &s)| S::splat(m) * b[AMPLITUDE] * s));
        *zd = S::splat(TAU) * gait.f[i] + coupling;
    }
    if let Some(d) = d {
        let d = &mut d[..STATES_PER_OSCILLATOR * n];
        for (i, di) in d.chunks_exact_mut(STATES_PER_OSCILLATOR).enumerate() {
            let o = osc(i);
            di[AMPLITUDE] = o.kd;
            di[AMPLITUDE_RATE] = filter_accel(o.k, o.kd, gait.amplitude[i], gains.gamma);
            di[OFFSET] = o.xd;
            di[OFFSET_RATE] = filter_accel(o.x, o.xd, gait.offset[i], gains.eta);
            di[PHASE] = thetad[i];
        }
    }
    for i in 0..n {
        let o = osc(i);
        let zd_i = thetad[i];
        let (mu, sin, cos) = (
            &gains.mu[i][..n],
            &sin[i * n..(i + 1) * n],
            &cos[i * n..(i + 1) * n],
        );
        // zdd_i = sum_j mu_ij [kd_j sin(a_ij) + k_j cos(a_ij) (zd_j - zd_i)]
        let zdd = sum(mu
            .iter()
            .zip(oscs.chunks_exact(STATES_PER_OSCILLATOR))
            .zip(sin.iter().zip(cos))
            .zip(thetad.iter())
            .map(|(((&m, b), (&s, &c)), &zd_j)| {
                S::splat(m) * (b[AMPLITUDE_RATE] * s + b[AMPLITUDE] * c * (zd_j - zd_i))
            }));
        let (s, c) = (sin_zeta[i], cos_zeta[i]);
        let kdd = filter_accel(o.k, o.kd, gait.amplitude[i], gains.gamma);
        let xdd = filter_accel(o.x, o.xd, gait.offset[i], gains.eta);
        theta[i] = o.x + o.k * s;
        thetadd[i] =
            xdd + kdd * s + S::splat(2.0) * o.kd * c * zd_i + o.k * (c * zdd - s * zd_i * zd_i);
    }
    for (i, rate) in thetad.iter_mut().enumerate() {
        let o = osc(i);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpg::gait::Schedule;
    use crate::cpg::state::{initial_state, settled_state, states};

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
            // glibc's sine here; the CPG's is the vector one (within 2 ulp).
            let theta = x + k * z.sin();
            assert!((sig.theta[i] - theta).abs() <= 4.0 * f64::EPSILON * (x.abs() + k.abs()));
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
