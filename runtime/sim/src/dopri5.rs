//! The Dormand-Prince 5(4) stepper of `ode_solvers` 0.6 (its `Dopri5`,
//! with its continuous output), reproduced operation for operation over
//! [`LaneNumber`]s: one run on `f64`, or up to [`boxfish_model::LANES`] runs on
//! [`boxfish_model::Lanes`], **each lane with its own step size**, its own
//! accepted and rejected steps and its own end. No crate steps lanes
//! independently, and sharing steps made a batch as slow as its hardest
//! run (docs/performance.md, "Runs side by side").
//!
//! Every lane takes the steps, the step sizes and the dense output the
//! crate takes for that run alone, bit for bit:
//! `tests::the_stepper_takes_ode_solvers_steps` integrates with both and
//! compares every state and count. What it does not copy is storage: the
//! crate keeps every step's state and its dense polynomial in growing
//! vectors; here a step's polynomial is handed to the caller when the step
//! is accepted and dropped after.
//!
//! The stages, the error estimate and the dense output run on the lanes
//! together; the error norm, the step-size controller and the initial step
//! run lane by lane in `f64`, as the crate computes them.

use crate::counts::Counts;
use crate::lane_number::LaneNumber;
use boxfish_model::LANES;

/// Dormand-Prince 5(4): the stages' coefficients `a`, their times `c`, the
/// dense output's `d` and the error estimate's `e` (the 4th-order
/// solution's difference), as `ode_solvers` writes them.
mod tableau {
    pub const A: [&[f64]; 6] = [
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    /// The weights of the stages 1, 3, 4, 5, 6 and 7 (stage 2's is zero).
    pub const D: [f64; 6] = [
        -12715105075.0 / 11282082432.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ];
    /// The times of the stages 2 to 7, in steps.
    pub const C: [f64; 6] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    pub const E: [f64; 6] = [
        71.0 / 57600.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
}

/// The crate's limits: steps per integration, and how often (in accepted
/// steps) its stiffness test runs, the test's threshold and count.
const MAX_STEPS: u32 = 100_000;
const STIFF_EVERY: u64 = 1000;
const STIFF_THRESHOLD: f64 = 3.25;
const STIFF_TRIES: u32 = 15;
const NON_STIFF_RESET: u32 = 6;

/// Why a lane's integration stopped short of its end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError {
    /// The step size fell below the rounding of the time, at `x`.
    StepSizeUnderflow { x: f64 },
    /// More than the crate's 100,000 steps, at `x`.
    MaxSteps { x: f64 },
    /// The stiffness test fired 15 times, at `x`.
    Stiff { x: f64 },
}

/// A system the stepper integrates: every lane's derivative at once, and
/// one lane's alone (for a lane's initial step, taken while the other
/// lanes are between steps). The two must agree bit for bit on a lane.
pub trait LaneSystem<S: LaneNumber> {
    /// `dy = f(t, y)` in every lane (`y` and `dy` of the state's length).
    fn derivative(&mut self, t: S, y: &[S], dy: &mut [S]);
    /// Lane `lane`'s derivative alone, in `f64`.
    fn derivative_of_lane(&mut self, lane: usize, t: f64, y: &[f64], dy: &mut [f64]);
    /// Whether lane `lane` must stop after its accepted step (its
    /// derivative failed somewhere, or its state is not finite): the
    /// crate's `solout`.
    fn stop(&mut self, lane: usize, y: &[f64]) -> bool;
}

/// One lane's clock, step size and the controller's memory (the crate's
/// PI controller: alpha 0.17, beta 0.04, factors 0.2 to 10, safety 0.9).
#[derive(Debug, Clone, Copy, Default)]
struct Control {
    active: bool,
    x: f64,
    x_end: f64,
    h: f64,
    h_max: f64,
    posneg: f64,
    last: bool,
    steps: u32,
    fac_old: f64,
    reject: bool,
    stiff: u32,
    non_stiff: u32,
    counts: Counts,
}

/// The crate's `sign(a, b)`: |a| with the sign of b (b = 0 counts as negative).
fn sign(a: f64, b: f64) -> f64 {
    if b > 0.0 { a.abs() } else { -a.abs() }
}

impl Control {
    /// `Controller::accept`: whether the step of error `err` and size `h`
    /// is accepted, and the next step size.
    fn accept(&mut self, err: f64, h: f64) -> (bool, f64) {
        const ALPHA: f64 = 0.2 - 0.04 * 0.75;
        const BETA: f64 = 0.04;
        const FACC1: f64 = 1.0 / 0.2;
        const FACC2: f64 = 1.0 / 10.0;
        const SAFETY: f64 = 0.9;
        let fac11 = err.powf(ALPHA);
        let mut fac = fac11 * self.fac_old.powf(-BETA);
        fac = FACC2.max(FACC1.min(fac / SAFETY));
        let mut h_new = h / fac;
        if err <= 1.0 {
            self.fac_old = err.max(1.0e-4);
            if h_new.abs() > self.h_max {
                h_new = self.posneg * self.h_max;
            }
            if self.reject {
                h_new = self.posneg * h_new.abs().min(h.abs());
            }
            self.reject = false;
            (true, h_new)
        } else {
            self.reject = true;
            (false, h / FACC1.min(fac11 / SAFETY))
        }
    }
}

/// What one step did in one lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// No integration in this lane (idle, or finished before).
    Idle,
    Rejected,
    /// An accepted step from `x_old` to `x` of size `h`; `done` when the
    /// lane reached its end or was stopped by [`LaneSystem::stop`].
    Accepted {
        x_old: f64,
        x: f64,
        h: f64,
        done: bool,
    },
    /// The lane's integration failed before the step.
    Failed(StepError),
}

/// An accepted step's dense output in one lane: the crate's order-4
/// polynomial, `y(x_old + theta h)`.
pub struct Dense<'a, S> {
    rcont: &'a [Vec<S>; 5],
    lane: usize,
    x_old: f64,
    h: f64,
}

impl<S: LaneNumber> Dense<'_, S> {
    /// The step's end.
    pub fn end(&self) -> f64 {
        self.x_old + self.h
    }

    /// The state at `t` within the step, into `out`: the crate's
    /// `ContinuousOutputModel::evaluate`.
    pub fn at(&self, t: f64, out: &mut [f64]) {
        let theta = (t - self.x_old) / self.h;
        let (theta, theta1) = (S::splat(theta), S::splat(1.0 - theta));
        let [c0, c1, c2, c3, c4] = self.rcont;
        let i = self.lane;
        let terms = c0.iter().zip(c1).zip(c2).zip(c3).zip(c4);
        // Every lane at once (as cheap as one), lane `i` kept.
        for (o, ((((&a, &b), &c), &d), &e)) in out.iter_mut().zip(terms) {
            let mut r = d + e * theta1;
            r = c + r * theta;
            r = b + r * theta1;
            *o = (a + r * theta).lane(i);
        }
    }
}

/// The stepper's state: every lane's solution, its seven stages, and the
/// dense polynomial of the step just taken; allocated once, so that a step
/// allocates nothing.
pub struct Stepper<S: LaneNumber> {
    len: usize,
    y: Vec<S>,
    k: [Vec<S>; 7],
    y_next: Vec<S>,
    y_stiff: Vec<S>,
    /// The error estimate, the 5th- less the 4th-order solution.
    estimate: Vec<S>,
    rcont: [Vec<S>; 5],
    control: Vec<Control>,
    rtol: f64,
    atol: f64,
    /// One lane's state and two derivatives, for its initial step.
    scratch: [Vec<f64>; 3],
}

impl<S: LaneNumber> Stepper<S> {
    /// A stepper for states of `len` numbers, every lane idle.
    pub fn new(len: usize, rtol: f64, atol: f64) -> Self {
        let zeros = || vec![S::splat(0.0); len];
        Stepper {
            len,
            y: zeros(),
            k: std::array::from_fn(|_| zeros()),
            y_next: zeros(),
            y_stiff: zeros(),
            estimate: zeros(),
            rcont: std::array::from_fn(|_| zeros()),
            control: vec![Control::default(); S::COUNT],
            rtol,
            atol,
            scratch: std::array::from_fn(|_| vec![0.0; len]),
        }
    }

    /// Lane `lane`'s current state (its last accepted step's end).
    pub fn state(&self, lane: usize, out: &mut [f64]) {
        for (o, v) in out.iter_mut().zip(&self.y) {
            *o = v.lane(lane);
        }
    }

    /// Lane `lane`'s counts since its start.
    pub fn counts(&self, lane: usize) -> Counts {
        self.control[lane].counts
    }

    /// Start lane `lane` at `(x, y0)` towards `x_end`: the crate's initial
    /// step (`hinit`, two evaluations) and its first stage (a third).
    pub fn start(
        &mut self,
        sys: &mut impl LaneSystem<S>,
        lane: usize,
        x: f64,
        x_end: f64,
        y0: &[f64],
    ) {
        let (rtol, atol) = (self.rtol, self.atol);
        let posneg = sign(1.0, x_end - x);
        let h_max = (x_end - x).abs();
        let [f0, f1, y1] = &mut self.scratch;
        sys.derivative_of_lane(lane, x, y0, f0);
        let (mut d0, mut d1) = (0.0, 0.0);
        for (&yi, &fi) in y0.iter().zip(f0.iter()) {
            let sci = atol + yi.abs() * rtol;
            d0 += (yi / sci) * (yi / sci);
            d1 += (fi / sci) * (fi / sci);
        }
        let mut h0 = if d0 < 1.0e-10 || d1 < 1.0e-10 {
            1.0e-6
        } else {
            0.01 * (d0 / d1).sqrt()
        };
        h0 = sign(h0.min(h_max), posneg);
        for ((o, &yi), &fi) in y1.iter_mut().zip(y0).zip(f0.iter()) {
            *o = yi + fi * h0;
        }
        sys.derivative_of_lane(lane, x + h0, y1, f1);
        let mut d2 = 0.0;
        for ((&yi, &a), &b) in y0.iter().zip(f0.iter()).zip(f1.iter()) {
            let sci = atol + yi.abs() * rtol;
            d2 += ((b - a) / sci) * ((b - a) / sci);
        }
        d2 = d2.sqrt() / h0;
        let h1 = if d1.sqrt().max(d2.abs()) <= 1.0e-15 {
            1.0e-6_f64.max(h0.abs() * 1.0e-3)
        } else {
            (0.01 / d1.sqrt().max(d2)).powf(1.0 / 5.0)
        };
        let h = sign((100.0 * h0.abs()).min(h1.min(h_max)), posneg);
        // The first stage, at the start (the crate evaluates it again).
        sys.derivative_of_lane(lane, x, y0, f0);
        for j in 0..self.len {
            self.y[j] = self.y[j].with_lane(lane, y0[j]);
            self.k[0][j] = self.k[0][j].with_lane(lane, f0[j]);
        }
        self.control[lane] = Control {
            active: true,
            x,
            x_end,
            h,
            h_max,
            posneg,
            last: false,
            steps: 0,
            fac_old: 1.0e-4,
            reject: false,
            stiff: 0,
            non_stiff: 0,
            counts: Counts {
                evaluations: 3,
                ..Counts::default()
            },
        };
    }

    /// Lane `lane` stops integrating (its run is done, or it failed).
    pub fn stop(&mut self, lane: usize) {
        self.control[lane].active = false;
    }

    /// One step in every active lane. `accepted(lane, dense)` is told each
    /// accepted step's dense output before the lane moves on; the events
    /// say what happened in each lane.
    pub fn step(
        &mut self,
        sys: &mut impl LaneSystem<S>,
        mut accepted: impl FnMut(usize, &Dense<S>),
    ) -> [Event; LANES] {
        let mut events = [Event::Idle; LANES];
        let mut hs = [0.0; LANES];
        let mut any = false;
        for (i, c) in self.control.iter_mut().enumerate() {
            if !c.active {
                continue;
            }
            if c.steps > MAX_STEPS {
                c.active = false;
                events[i] = Event::Failed(StepError::MaxSteps { x: c.x });
                continue;
            }
            if 0.1 * c.h.abs() <= f64::EPSILON * c.x.abs() {
                c.active = false;
                events[i] = Event::Failed(StepError::StepSizeUnderflow { x: c.x });
                continue;
            }
            if (c.x + 1.01 * c.h - c.x_end) * c.posneg > 0.0 {
                c.h = c.x_end - c.x;
                c.last = true;
            }
            c.steps += 1;
            hs[i] = c.h;
            any = true;
        }
        if !any {
            return events;
        }
        // An idle lane steps by 0 from where it is: its numbers are unused.
        let h = S::from_lanes(&hs[..S::COUNT]);
        let mut xs = [0.0; LANES];
        for (x, c) in xs.iter_mut().zip(&self.control) {
            *x = c.x;
        }
        self.stages(sys, S::from_lanes(&xs[..S::COUNT]), h);
        let errors = error_norm(&self.y, &self.y_next, &self.estimate, self.rtol, self.atol);
        let mut accept = [false; LANES];
        for i in 0..S::COUNT {
            let c = &mut self.control[i];
            if !c.active {
                continue;
            }
            c.counts.evaluations += 6;
            let (ok, h_new) = c.accept(errors.lane(i), c.h);
            if !ok {
                c.last = false;
                if c.counts.accepted_steps >= 1 {
                    c.counts.rejected_steps += 1;
                }
                c.h = h_new;
                events[i] = Event::Rejected;
                continue;
            }
            c.counts.accepted_steps += 1;
            if c.counts.accepted_steps.is_multiple_of(STIFF_EVERY) || c.stiff > 0 {
                let h_lamb = stiffness(&self.k[1], &self.k[5], &self.y_next, &self.y_stiff, i, c.h);
                if h_lamb > STIFF_THRESHOLD {
                    c.stiff += 1;
                    c.non_stiff = 0;
                    if c.stiff == STIFF_TRIES {
                        c.active = false;
                        events[i] = Event::Failed(StepError::Stiff { x: c.x });
                        continue;
                    }
                } else {
                    c.non_stiff += 1;
                    if c.non_stiff == NON_STIFF_RESET {
                        c.stiff = 0;
                    }
                }
            }
            let x_old = c.x;
            c.x += c.h;
            events[i] = Event::Accepted {
                x_old,
                x: c.x,
                h: c.h,
                done: c.last,
            };
            c.h = h_new;
            accept[i] = true;
        }
        self.dense_rest(h);
        for (i, &ok) in accept.iter().enumerate() {
            if !ok {
                continue;
            }
            let Event::Accepted { x_old, h, .. } = events[i] else {
                continue;
            };
            accepted(
                i,
                &Dense {
                    rcont: &self.rcont,
                    lane: i,
                    x_old,
                    h,
                },
            );
        }
        self.advance(&accept[..S::COUNT]);
        for (i, event) in events.iter_mut().enumerate().take(S::COUNT) {
            let Event::Accepted { x_old, x, h, done } = *event else {
                continue;
            };
            let [y, ..] = &mut self.scratch;
            for (o, v) in y.iter_mut().zip(&self.y) {
                *o = v.lane(i);
            }
            let stop = sys.stop(i, y);
            if done || stop {
                self.control[i].active = false;
                *event = Event::Accepted {
                    x_old,
                    x,
                    h,
                    done: true,
                };
            }
        }
        events
    }

    /// The six stages from `y` with step sizes `h`, the 5th-order solution
    /// into `y_next`, the dense output's last coefficient and the error
    /// estimate, as the crate orders the operations.
    fn stages(&mut self, sys: &mut impl LaneSystem<S>, x: S, h: S) {
        for s in 1..7 {
            // y + sum_j (k_j h) a_sj, summed over j in order (stage-major
            // loops add the same terms in the same order as the crate).
            self.y_next.copy_from_slice(&self.y);
            for (kj, &a) in self.k.iter().zip(tableau::A[s - 1]) {
                let a = S::splat(a);
                for (acc, &k) in self.y_next.iter_mut().zip(kj) {
                    *acc += k * h * a;
                }
            }
            sys.derivative(
                x + h * S::splat(tableau::C[s - 1]),
                &self.y_next,
                &mut self.k[s],
            );
            if s == 5 {
                self.y_stiff.copy_from_slice(&self.y_next);
            }
        }
        // Stage 7 (at the step's end) becomes stage 2's slot: first same as last.
        let (left, right) = self.k.split_at_mut(6);
        std::mem::swap(&mut left[1], &mut right[0]);
        weigh(&self.k, &tableau::D, h, &mut self.rcont[4]);
        weigh(&self.k, &tableau::E, h, &mut self.estimate);
    }

    /// The dense output's other four coefficients, in every lane (only
    /// the accepted lanes' are read).
    fn dense_rest(&mut self, h: S) {
        let [r0, r1, r2, r3, _] = &mut self.rcont;
        r0.copy_from_slice(&self.y);
        let terms = self
            .y
            .iter()
            .zip(&self.y_next)
            .zip(&self.k[0])
            .zip(&self.k[1]);
        for ((((&y, &y_next), &k1), &k7), ((a, b), c)) in
            terms.zip(r1.iter_mut().zip(r2.iter_mut()).zip(r3.iter_mut()))
        {
            let ydiff = y_next - y;
            let bspl = k1 * h - ydiff;
            *a = ydiff;
            *b = bspl;
            *c = -k7 * h + ydiff - bspl;
        }
    }

    /// The accepted lanes move to their step's end, their first stage the
    /// last one's.
    fn advance(&mut self, accept: &[bool]) {
        if accept.iter().all(|&a| a) {
            self.y.copy_from_slice(&self.y_next);
            let (k0, rest) = self.k.split_at_mut(1);
            k0[0].copy_from_slice(&rest[0]);
            return;
        }
        for j in 0..self.len {
            self.y[j] = S::select(accept, self.y_next[j], self.y[j]);
            self.k[0][j] = S::select(accept, self.k[1][j], self.k[0][j]);
        }
    }
}

/// `(k1 w0 + k3 w1 + k4 w2 + k5 w3 + k6 w4 + k7 w5) h` into `out`, summed
/// in that order (`k[1]` holds stage 7).
fn weigh<S: LaneNumber>(k: &[Vec<S>; 7], w: &[f64; 6], h: S, out: &mut [S]) {
    let w = w.map(S::splat);
    let terms = k[0]
        .iter()
        .zip(&k[2])
        .zip(&k[3])
        .zip(&k[4])
        .zip(&k[5])
        .zip(&k[1]);
    for (o, (((((&k1, &k3), &k4), &k5), &k6), &k7)) in out.iter_mut().zip(terms) {
        *o = (k1 * w[0] + k3 * w[1] + k4 * w[2] + k5 * w[3] + k6 * w[4] + k7 * w[5]) * h;
    }
}

/// The crate's error norm in every lane: the RMS of the error estimate
/// over `atol + max(|y|, |y_next|) rtol`, with the crate's operations in
/// its order in each lane.
fn error_norm<S: LaneNumber>(y: &[S], y_next: &[S], est: &[S], rtol: f64, atol: f64) -> S {
    let (rtol, atol) = (S::splat(rtol), S::splat(atol));
    let mut err = S::splat(0.0);
    for ((&a, &b), &e) in y.iter().zip(y_next).zip(est) {
        let sc = atol + a.abs().max(b.abs()) * rtol;
        err += (e / sc) * (e / sc);
    }
    (err / S::splat(y.len() as f64)).sqrt()
}

/// The crate's stiffness estimate `h |lambda|` in lane `i`.
fn stiffness<S: LaneNumber>(
    k7: &[S],
    k6: &[S],
    y_next: &[S],
    y_stiff: &[S],
    i: usize,
    h: f64,
) -> f64 {
    let dot = |a: &[S], b: &[S]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p.lane(i) - q.lane(i)) * (p.lane(i) - q.lane(i)))
            .sum::<f64>()
    };
    let num = dot(k7, k6);
    let den = dot(y_next, y_stiff);
    if den > 0.0 {
        h * (num / den).sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DVector;
    use ode_solvers::continuous_output_model::ContinuousOutputModel;
    use ode_solvers::{Dopri5, System};

    use super::*;
    use crate::cpg::Gait;
    use crate::output::Initial;
    use crate::robot::{Robot, model_names};
    use crate::simulate::initial_state;
    use crate::solver::{self, Solver};

    /// A robot under one gait, for both solvers.
    struct Beating<'a> {
        robot: &'a Robot,
        gait: &'a Gait,
    }

    impl System<f64, DVector<f64>> for Beating<'_> {
        fn system(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
            self.robot
                .derivative(y.as_slice(), self.gait, dy.as_mut_slice())
                .unwrap();
        }
    }

    impl LaneSystem<f64> for Beating<'_> {
        fn derivative(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
            self.robot.derivative(y, self.gait, dy).unwrap();
        }
        fn derivative_of_lane(&mut self, _: usize, t: f64, y: &[f64], dy: &mut [f64]) {
            LaneSystem::derivative(self, t, y, dy);
        }
        fn stop(&mut self, _: usize, _: &[f64]) -> bool {
            false
        }
    }

    /// Output times and states.
    type Grid = Vec<(f64, Vec<f64>)>;

    /// The grid's states and the end state as the crate's own `Dopri5` and
    /// its `ContinuousOutputModel` give them (the runtime's solver before
    /// the stepper).
    fn crate_run(
        sys: Beating,
        (t0, t1, dt): (f64, f64, f64),
        y0: &[f64],
        (rtol, atol): (f64, f64),
    ) -> (Grid, Vec<f64>, Counts) {
        let y0 = DVector::from_column_slice(y0);
        let mut stepper = Dopri5::new(sys, t0, t1, dt, y0, rtol, atol);
        let mut dense = ContinuousOutputModel::new();
        let stats = stepper
            .integrate_with_continuous_output_model(&mut dense)
            .unwrap();
        let end = stepper.y_out().last().unwrap().as_slice().to_vec();
        let reached = *stepper.x_out().last().unwrap();
        let mut grid = Vec::new();
        let mut k = (t0 / dt + 1e-9).floor() as u64 + 1;
        loop {
            let t = k as f64 * dt;
            if t > t1 + 1e-9 * dt || t > reached + 1e-12 {
                break;
            }
            k += 1;
            let Some(y) = dense.evaluate(t.min(t1)) else {
                break;
            };
            grid.push((t.min(t1), y.as_slice().to_vec()));
        }
        (grid, end, stats.into())
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn the_stepper_takes_ode_solvers_steps() {
        for &name in model_names() {
            let robot = Robot::new(name).unwrap();
            let mut gait = robot.still_gait();
            for (j, k) in gait.amplitude.iter_mut().enumerate() {
                *k = 0.4 + 0.03 * j as f64;
            }
            gait.f.iter_mut().for_each(|f| *f = 2.0);
            let init = Initial::zero(robot.info().n());
            let y0 = initial_state(&robot, &init, &gait);
            // Off the grid at both ends, and a tolerance that rejects steps.
            let span = (0.013, 1.234, 0.02);
            let mut rejected = 0;
            for tol in [(1e-2, 1e-5), (1e-3, 1e-6), (3e-6, 3e-9)] {
                let sys = || Beating {
                    robot: &robot,
                    gait: &gait,
                };
                let (grid, end, counts) = crate_run(sys(), span, &y0, tol);
                let ours = solver::stretch::<_, nalgebra::Dyn>(
                    Solver::Dopri5,
                    sys,
                    span.0,
                    span.1,
                    span.2,
                    y0.clone(),
                    tol.0,
                    tol.1,
                );
                assert!(ours.error.is_none(), "{name}");
                assert_eq!(ours.counts, counts, "{name} at {tol:?}");
                assert_eq!(grid.len(), ours.grid.len(), "{name}");
                for ((t, y), (u, z)) in grid.iter().zip(&ours.grid) {
                    assert_eq!(t.to_bits(), u.to_bits(), "{name}");
                    assert_eq!(bits(y), bits(z), "{name} at t = {t}");
                }
                assert_eq!(bits(&end), bits(&ours.end_state.unwrap()), "{name}");
                rejected += counts.rejected_steps;
            }
            assert!(rejected > 0, "{name}: no step was rejected");
        }
    }
}
