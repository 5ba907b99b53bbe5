//! Central pattern generator (CPG) for the three fins, eq. (1) of the paper.
//!
//! Each fin is driven by one oscillator whose amplitude `k` and offset `x`
//! follow critically damped second-order filters towards the commanded
//! amplitude `K` and offset `X`, and whose phase `zeta` advances at the
//! commanded frequency plus a diffusive coupling to the other oscillators:
//!
//! ```text
//! kdd_i   = gamma * (gamma * (K_i - k_i) - 2 * kd_i)
//! xdd_i   = eta * (eta * (X_i - x_i) - 2 * xd_i)
//! zetad_i = 2*pi*f_i + sum_j mu_ij * k_j * sin(zeta_j - zeta_i)
//! theta_i = x_i + k_i * sin(zeta_i)
//! ```
//!
//! The filters are what make gait changes smooth: a step in `K`, `X` or `f`
//! never produces a jump in `theta`. (A step in `f` does make `thetad` jump,
//! because the phase rate is algebraic in `f`.)
//!
//! This module only provides the vector field and the fin signals; the
//! caller owns the integrator.

use std::f64::consts::TAU;

/// Number of oscillators: left pectoral, right pectoral, tail.
pub const OSCILLATORS: usize = 3;
/// State variables per oscillator (`k, kd, x, xd, zeta`).
pub const STATES_PER_OSCILLATOR: usize = 5;
/// Length of the full CPG state vector.
pub const CPG_STATES: usize = OSCILLATORS * STATES_PER_OSCILLATOR;

/// Oscillator index of the left pectoral fin.
pub const LEFT: usize = 0;
/// Oscillator index of the right pectoral fin.
pub const RIGHT: usize = 1;
/// Oscillator index of the tail.
pub const TAIL: usize = 2;
/// Short fin names, indexed like the oscillators (for labels and logs).
pub const FIN_NAMES: [&str; OSCILLATORS] = ["L", "R", "T"];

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

/// Index into the state vector of `field` (e.g. [`PHASE`]) of oscillator
/// `osc`, so callers never hard-code the `5*i + j` layout.
pub const fn state_index(osc: usize, field: usize) -> usize {
    STATES_PER_OSCILLATOR * osc + field
}

/// Commanded gait: the set-points the oscillators converge to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gait {
    /// Oscillation frequency `f_i` of each fin, Hz.
    pub f: [f64; OSCILLATORS],
    /// Target amplitude `K_i` of each fin, rad.
    pub amplitude: [f64; OSCILLATORS],
    /// Target offset `X_i` of each fin, rad.
    pub offset: [f64; OSCILLATORS],
}

impl Default for Gait {
    /// All fins still (zero amplitude and offset) at a nominal 1 Hz, so
    /// the phases are still well defined.
    fn default() -> Self {
        Self {
            f: [1.0; OSCILLATORS],
            amplitude: [0.0; OSCILLATORS],
            offset: [0.0; OSCILLATORS],
        }
    }
}

impl Gait {
    /// Straight swimming: only the tail beats (`K_T = k_tail_rad`), no
    /// offsets, all three oscillators share `f_hz` so the coupling keeps
    /// them phase-locked.
    pub fn forward(f_hz: f64, k_tail_rad: f64) -> Self {
        let mut amplitude = [0.0; OSCILLATORS];
        amplitude[TAIL] = k_tail_rad;
        Self {
            f: [f_hz; OSCILLATORS],
            amplitude,
            offset: [0.0; OSCILLATORS],
        }
    }

    /// Same gait with the offset `X_i` of fin `osc` replaced, e.g. a tail
    /// offset for turning. Out-of-range `osc` leaves the gait unchanged.
    pub fn with_offset(mut self, osc: usize, offset_rad: f64) -> Self {
        if let Some(x) = self.offset.get_mut(osc) {
            *x = offset_rad;
        }
        self
    }

    /// Same gait with the amplitude `K_i` of fin `osc` replaced.
    /// Out-of-range `osc` leaves the gait unchanged.
    pub fn with_amplitude(mut self, osc: usize, amplitude_rad: f64) -> Self {
        if let Some(k) = self.amplitude.get_mut(osc) {
            *k = amplitude_rad;
        }
        self
    }

    /// True when every field is finite; a NaN set-point would silently
    /// poison the whole simulation.
    pub fn is_finite(&self) -> bool {
        self.f
            .iter()
            .chain(&self.amplitude)
            .chain(&self.offset)
            .all(|v| v.is_finite())
    }
}

/// Filter and coupling gains of the CPG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Amplitude filter gain, 1/s (critically damped, time constant 1/gamma).
    pub gamma: f64,
    /// Offset filter gain, 1/s (critically damped, time constant 1/eta).
    pub eta: f64,
    /// Phase coupling weights `mu_ij` (row i is driven by column j), 1/s.
    pub mu: [[f64; OSCILLATORS]; OSCILLATORS],
}

impl Default for Gains {
    /// gamma = eta = 10 1/s and uniform all-to-all coupling mu_ij = 2
    /// (zero self-coupling, which would be meaningless: sin(0) = 0).
    fn default() -> Self {
        let mut mu = [[2.0; OSCILLATORS]; OSCILLATORS];
        for (i, row) in mu.iter_mut().enumerate() {
            row[i] = 0.0;
        }
        Self {
            gamma: 10.0,
            eta: 10.0,
            mu,
        }
    }
}

/// Fin angles and their first two time derivatives, per oscillator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinSignals {
    /// Fin angle `theta_i`, rad.
    pub theta: [f64; OSCILLATORS],
    /// Fin angular velocity, rad/s.
    pub thetad: [f64; OSCILLATORS],
    /// Fin angular acceleration, rad/s^2.
    pub thetadd: [f64; OSCILLATORS],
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

fn unpack(state: &[f64; CPG_STATES]) -> [Osc; OSCILLATORS] {
    std::array::from_fn(|i| Osc {
        k: state[state_index(i, AMPLITUDE)],
        kd: state[state_index(i, AMPLITUDE_RATE)],
        x: state[state_index(i, OFFSET)],
        xd: state[state_index(i, OFFSET_RATE)],
        zeta: state[state_index(i, PHASE)],
    })
}

/// Critically damped second-order filter towards `target`.
fn filter_accel(value: f64, rate: f64, target: f64, gain: f64) -> f64 {
    gain * (gain * (target - value) - 2.0 * rate)
}

/// Phase rates `zetad_i` (phase offsets phi_ij are zero).
fn phase_rates(osc: &[Osc; OSCILLATORS], gait: &Gait, gains: &Gains) -> [f64; OSCILLATORS] {
    std::array::from_fn(|i| {
        let coupling: f64 = (0..OSCILLATORS)
            .map(|j| gains.mu[i][j] * osc[j].k * (osc[j].zeta - osc[i].zeta).sin())
            .sum();
        TAU * gait.f[i] + coupling
    })
}

/// Time derivative of the CPG state under a fixed `gait`; the caller
/// integrates it (and picks the gait, e.g. from a [`Schedule`]).
pub fn derivative(state: &[f64; CPG_STATES], gait: &Gait, gains: &Gains) -> [f64; CPG_STATES] {
    let osc = unpack(state);
    let zetad = phase_rates(&osc, gait, gains);
    let mut d = [0.0; CPG_STATES];
    for (i, o) in osc.iter().enumerate() {
        d[state_index(i, AMPLITUDE)] = o.kd;
        d[state_index(i, AMPLITUDE_RATE)] = filter_accel(o.k, o.kd, gait.amplitude[i], gains.gamma);
        d[state_index(i, OFFSET)] = o.xd;
        d[state_index(i, OFFSET_RATE)] = filter_accel(o.x, o.xd, gait.offset[i], gains.eta);
        d[state_index(i, PHASE)] = zetad[i];
    }
    d
}

/// Fin angles with analytic first and second derivatives.
///
/// The derivatives come from the chain rule through the dynamics rather
/// than finite differences, so the fin-actuation torques computed from
/// them are exact for the current state. The gait is treated as constant
/// (it is piecewise constant in time).
pub fn signals(state: &[f64; CPG_STATES], gait: &Gait, gains: &Gains) -> FinSignals {
    let osc = unpack(state);
    let zd = phase_rates(&osc, gait, gains);
    // zdd_i = sum_j mu_ij [kd_j sin(z_j - z_i) + k_j cos(z_j - z_i) (zd_j - zd_i)]
    let zdd: [f64; OSCILLATORS] = std::array::from_fn(|i| {
        (0..OSCILLATORS)
            .map(|j| {
                let dz = osc[j].zeta - osc[i].zeta;
                gains.mu[i][j] * (osc[j].kd * dz.sin() + osc[j].k * dz.cos() * (zd[j] - zd[i]))
            })
            .sum()
    });

    let mut out = FinSignals {
        theta: [0.0; OSCILLATORS],
        thetad: [0.0; OSCILLATORS],
        thetadd: [0.0; OSCILLATORS],
    };
    for (i, o) in osc.iter().enumerate() {
        let (s, c) = o.zeta.sin_cos();
        let kdd = filter_accel(o.k, o.kd, gait.amplitude[i], gains.gamma);
        let xdd = filter_accel(o.x, o.xd, gait.offset[i], gains.eta);
        out.theta[i] = o.x + o.k * s;
        out.thetad[i] = o.xd + o.kd * s + o.k * c * zd[i];
        out.thetadd[i] =
            xdd + kdd * s + 2.0 * o.kd * c * zd[i] + o.k * (c * zdd[i] - s * zd[i] * zd[i]);
    }
    out
}

/// State in which every oscillator already sits at the gait's amplitude
/// and offset with phase zero. With equal phases the coupling vanishes,
/// so a simulation can start without the filter transient.
pub fn settled_state(gait: &Gait) -> [f64; CPG_STATES] {
    let mut s = [0.0; CPG_STATES];
    for i in 0..OSCILLATORS {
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

    type State = [f64; CPG_STATES];

    /// Classic fixed-step RK4; test-only, the library has no integrator.
    fn rk4_step(s: &State, gait: &Gait, gains: &Gains, h: f64) -> State {
        let add =
            |a: &State, b: &State, c: f64| -> State { std::array::from_fn(|i| a[i] + c * b[i]) };
        let k1 = derivative(s, gait, gains);
        let k2 = derivative(&add(s, &k1, 0.5 * h), gait, gains);
        let k3 = derivative(&add(s, &k2, 0.5 * h), gait, gains);
        let k4 = derivative(&add(s, &k3, h), gait, gains);
        std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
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
        out.push(s0);
        let mut s = s0;
        for n in 0..steps {
            let gait = schedule.gait_at(n as f64 * h);
            s = rk4_step(&s, gait, gains, h);
            out.push(s);
        }
        out
    }

    fn coupled_setup() -> (Gait, Gains, State) {
        let gait = Gait {
            f: [0.8, 1.3, 1.1],
            amplitude: [0.3, -0.2, 0.5],
            offset: [0.1, -0.05, 0.2],
        };
        let gains = Gains {
            gamma: 7.0,
            eta: 5.0,
            mu: [[0.0, 1.5, 2.5], [0.7, 0.0, 1.9], [3.0, 1.2, 0.0]],
        };
        let mut s0 = [0.0; CPG_STATES];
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
        let traj = trajectory(s0, &Schedule::constant(gait), &gains, h, steps);
        let sig: Vec<FinSignals> = traj.iter().map(|s| signals(s, &gait, &gains)).collect();

        let mut err_d = [0.0f64; OSCILLATORS];
        let mut err_dd = [0.0f64; OSCILLATORS];
        let mut max_d = [0.0f64; OSCILLATORS];
        let mut max_dd = [0.0f64; OSCILLATORS];
        let mut max_coupling = [0.0f64; OSCILLATORS];
        for n in (1..steps).step_by(50) {
            let zd = derivative(&traj[n], &gait, &gains);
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
        let d = derivative(&s0, &gait, &gains);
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
        let gait = Gait::forward(1.0, k_t);
        let gains = Gains::default();
        let h = 1e-3;
        let steps = 3000;
        let traj = trajectory(
            [0.0; CPG_STATES],
            &Schedule::constant(gait),
            &gains,
            h,
            steps,
        );
        let last = traj[steps];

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
        let g0 = Gait::default();
        let g1 = Gait::forward(1.0, 0.3);
        let g2 = Gait::forward(2.0, 0.3).with_offset(TAIL, 0.1);
        let sched = Schedule::new(g0, vec![(1.0, g1), (2.5, g2)]).unwrap();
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

        let c = Schedule::constant(g1);
        assert!(c.switch_times().is_empty());
        assert_eq!(c.gait_at(123.0), &g1);
        // Arrays are accepted too.
        assert!(Schedule::new(g0, [(0.5, g1)]).is_ok());
        assert!(Schedule::new(g0, Vec::new()).is_ok());
    }

    #[test]
    fn schedule_rejects_unsorted_duplicate_and_non_finite_entries() {
        let g = Gait::default();
        assert!(Schedule::new(g, vec![(2.0, g), (1.0, g)]).is_err());
        assert!(Schedule::new(g, vec![(1.0, g), (1.0, g)]).is_err());
        assert!(Schedule::new(g, vec![(f64::NAN, g)]).is_err());
        assert!(Schedule::new(g, vec![(0.0, g), (f64::INFINITY, g)]).is_err());
        let bad = Gait::forward(f64::NAN, 0.1);
        assert!(Schedule::new(bad, Vec::new()).is_err());
        assert!(Schedule::new(g, vec![(1.0, bad)]).is_err());
    }

    #[test]
    fn frequency_switch_keeps_theta_continuous() {
        let k_t = 20f64.to_radians();
        let t_switch = 1.5;
        let sched = Schedule::new(
            Gait::forward(1.0, k_t),
            vec![(t_switch, Gait::forward(2.0, k_t))],
        )
        .unwrap();
        let gains = Gains::default();
        let h = 1e-3;
        let steps = 3000;
        let traj = trajectory(settled_state(sched.initial()), &sched, &gains, h, steps);

        // Signals at each step start, evaluated with the gait that step used.
        let sig: Vec<FinSignals> = (0..=steps)
            .map(|n| signals(&traj[n], sched.gait_at(n as f64 * h), &gains))
            .collect();
        let max_dd = sig
            .iter()
            .flat_map(|s| s.thetadd)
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
        let g = Gait::default();
        assert_eq!(g.f, [1.0; 3]);
        assert_eq!(g.amplitude, [0.0; 3]);
        assert_eq!(g.offset, [0.0; 3]);
        let gains = Gains::default();
        assert_eq!((gains.gamma, gains.eta), (10.0, 10.0));
        for i in 0..OSCILLATORS {
            for j in 0..OSCILLATORS {
                assert_eq!(gains.mu[i][j], if i == j { 0.0 } else { 2.0 });
            }
        }
        let fw = Gait::forward(1.5, 0.2);
        assert_eq!(fw.f, [1.5; 3]);
        assert_eq!(fw.amplitude, [0.0, 0.0, 0.2]);
        assert_eq!(fw.offset, [0.0; 3]);
        assert_eq!(fw.with_offset(7, 1.0), fw);
        assert_eq!(fw.with_amplitude(LEFT, 0.1).amplitude, [0.1, 0.0, 0.2]);
        assert_eq!(state_index(TAIL, PHASE), 14);
        assert_eq!(CPG_STATES, 15);

        // Settled state: amplitude/offset filters at rest, phases advance
        // at exactly 2*pi*f because equal phases cancel the coupling.
        let gait = fw.with_offset(TAIL, -0.1);
        let d = derivative(&settled_state(&gait), &gait, &gains);
        for i in 0..OSCILLATORS {
            for field in [AMPLITUDE, AMPLITUDE_RATE, OFFSET, OFFSET_RATE] {
                assert_eq!(d[state_index(i, field)], 0.0);
            }
            assert_eq!(d[state_index(i, PHASE)], TAU * 1.5);
        }
    }
}
