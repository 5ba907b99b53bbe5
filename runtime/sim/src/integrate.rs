//! The integration itself: the state (q, qd, CPG; 27 numbers for the
//! boxfish) integrated with an adaptive Dormand-Prince 5(4) solver
//! (`ode_solvers`), segment by segment between gait changes and control
//! ticks, with output samples from the solver's continuous output on the
//! global grid `k * output_interval`.
//!
//! Generic over the equations' type and the state's dimension: the static
//! path runs a concrete generated type on a fixed-size state (no heap in a
//! step), the dynamic one `dyn Model` on a heap vector; `simulate`
//! dispatches once per run.

use std::cell::RefCell;

use boxfish_model::Model;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
use ode_solvers::System;

use crate::control::Controller;
use crate::cpg::{Gait, Schedule};
use crate::dopri5::{LaneSystem, StepError};
use crate::evaluation::{DynamicsError, Evaluator, Workspace, finite_state};
use crate::output::{Cause, Failure, Run, Sample, Settings};
use crate::samples as sample;
use crate::solver::{self, Counts};

/// The system seen by the solver during one gait segment.
struct Segment<'a, E: Model + ?Sized> {
    ev: Evaluator<'a, E>,
    gait: Gait,
    ws: &'a RefCell<Workspace>,
    error: &'a RefCell<Option<(f64, Vec<f64>, DynamicsError)>>,
}

impl<E: Model + ?Sized, D: Dim> System<f64, OVector<f64, D>> for Segment<'_, E>
where
    DefaultAllocator: Allocator<D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        self.derivative(t, y.as_slice(), dy.as_mut_slice());
    }

    fn solout(&mut self, _t: f64, y: &OVector<f64, D>, _dy: &OVector<f64, D>) -> bool {
        self.failed(y.as_slice())
    }
}

impl<E: Model + ?Sized> Segment<'_, E> {
    /// `dy` at `(t, y)`, or NaN with the first failure recorded.
    fn derivative(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let mut ws = self.ws.borrow_mut();
        if let Err(e) = self.ev.derivative(y, &self.gait, dy, &mut ws) {
            let mut slot = self.error.borrow_mut();
            if slot.is_none() {
                *slot = Some((t, y.to_vec(), e));
            }
            dy.fill(f64::NAN);
        }
    }

    /// Whether the integration must stop: a failed evaluation, or a state
    /// that is not finite.
    fn failed(&self, y: &[f64]) -> bool {
        self.error.borrow().is_some() || finite_state(y).is_err()
    }
}

impl<E: Model + ?Sized> LaneSystem<f64> for Segment<'_, E> {
    fn derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        Segment::derivative(self, t, y, dy);
    }
    fn derivative_of_lane(&mut self, _: usize, t: f64, y: &[f64], dy: &mut [f64]) {
        Segment::derivative(self, t, y, dy);
    }
    fn stop(&mut self, _: usize, y: &[f64]) -> bool {
        self.failed(y)
    }
}

/// Two instants closer than this, s, are one boundary (a tick that falls on
/// a gait switch, up to the rounding of `k * period`).
const SAME_INSTANT: f64 = 1e-9;

/// Integrate `ev`'s equations from the state `y` (layout
/// [`crate::evaluation::Layout`], length `D`) for `settings.duration`
/// seconds, segment by segment between gait switches and control ticks.
/// `names` names the coordinates and rates for a failure's message.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate<E: Model + ?Sized, D: Dim>(
    ev: Evaluator<E>,
    mut y: Vec<f64>,
    names: Vec<(String, String)>,
    schedule: &Schedule,
    settings: &Settings,
    mut controller: Option<&mut dyn Controller>,
    mut progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>>
where
    DefaultAllocator: Allocator<D>,
    OVector<f64, D>: std::ops::Mul<f64, Output = OVector<f64, D>>,
{
    let ws = RefCell::new(Workspace::new(ev.layout));
    let mut samples: Vec<Sample> = Vec::with_capacity(settings.grid_len());
    let mut gaits: Vec<(usize, Gait)> = Vec::new();
    let mut counts = Counts::default();
    let end = settings.duration;
    let dt = settings.output_interval;
    // Segment boundaries: gait switches inside (0, end), control ticks, end.
    let switches = schedule.switches_within(end);
    let period = controller
        .as_ref()
        .map(|c| c.period())
        .filter(|p| p.is_finite() && *p > 0.0);
    let mut next_switch = 0;
    let mut next_tick: u64 = 1;
    let mut t0 = 0.0;
    // The tick at t = 0 measures the initial state under the held gait.
    let mut gait = match controller.as_deref_mut() {
        Some(c) => {
            let held = c.apply(schedule.gait_at(0.0));
            let fail = Cause::Dynamics;
            match sample::full(&ev, &held, 0.0, y.clone(), &mut ws.borrow_mut()) {
                Ok(s) => c.tick(0.0, &s),
                Err(e) => {
                    return Err(Box::new(Failure {
                        t: 0.0,
                        state: y,
                        names,
                        cause: fail(e),
                        partial: samples,
                        counts,
                    }));
                }
            }
            c.apply(schedule.gait_at(0.0))
        }
        None => schedule.gait_at(0.0).clone(),
    };
    while t0 < end {
        let mut t1 = end;
        if let Some(&s) = switches.get(next_switch) {
            t1 = t1.min(s);
        }
        let mut is_tick = false;
        if let Some(p) = period {
            let tick = next_tick as f64 * p;
            if tick <= t1 + SAME_INSTANT {
                is_tick = true;
                if tick < t1 - SAME_INSTANT {
                    t1 = tick;
                }
            }
        }
        while switches
            .get(next_switch)
            .is_some_and(|&s| s <= t1 + SAME_INSTANT)
        {
            next_switch += 1;
        }
        if is_tick {
            next_tick += 1;
        }
        let fail = |t: f64, state: Vec<f64>, cause: Cause, samples: Vec<Sample>, counts: Counts| {
            Box::new(Failure {
                t,
                state,
                names: names.clone(),
                cause,
                partial: samples,
                counts,
            })
        };
        gaits.push((samples.len(), gait.clone()));
        if samples.is_empty() {
            match sample::full(&ev, &gait, t0, y.clone(), &mut ws.borrow_mut()) {
                Ok(s) => samples.push(s),
                Err(e) => return Err(fail(t0, y, Cause::Dynamics(e), samples, counts)),
            }
        }
        let error = RefCell::new(None);
        let segment = || Segment {
            ev,
            gait: gait.clone(),
            ws: &ws,
            error: &error,
        };
        let stretch = solver::stretch::<_, D>(
            settings.solver,
            segment,
            t0,
            t1,
            dt,
            y.clone(),
            settings.rtol,
            settings.atol,
        );
        counts += stretch.counts;
        // Up to the first state that is not finite (the samples refuse it).
        for (t, y) in stretch.grid {
            match sample::on_grid(&ev, settings.detail, &gait, t, y, &mut ws.borrow_mut()) {
                Ok(s) => samples.push(s),
                Err(_) => break,
            }
        }
        if let Some((t, state, e)) = error.borrow_mut().take() {
            return Err(fail(t, state, Cause::Dynamics(e), samples, counts));
        }
        match stretch.error {
            Some(StepError::StepSizeUnderflow { x }) => {
                let state = samples.last().map_or(y, |s| s.y.clone());
                return Err(fail(x, state, Cause::StepSizeTooSmall, samples, counts));
            }
            Some(StepError::MaxSteps { x }) => {
                let state = samples.last().map_or(y, |s| s.y.clone());
                return Err(fail(x, state, Cause::MaxStepsReached, samples, counts));
            }
            Some(StepError::Stiff { x }) => {
                let state = samples.last().map_or(y, |s| s.y.clone());
                return Err(fail(x, state, Cause::Stiff, samples, counts));
            }
            None => {}
        }
        let Some(last) = stretch.end_state else {
            return Err(fail(t0, y, Cause::StepSizeTooSmall, samples, counts));
        };
        y = last;
        // The exact end state replaces an interpolated sample at t1, and is
        // appended when t1 is not on the output grid (a state that is not
        // finite fails here, the sample refuses it).
        sample::drop_interpolated_end(&mut samples, t1, dt);
        match sample::full(&ev, &gait, t1, y.clone(), &mut ws.borrow_mut()) {
            Ok(s) => samples.push(s),
            Err(e) => return Err(fail(t1, y, Cause::Dynamics(e), samples, counts)),
        }
        t0 = t1;
        progress(t1);
        if t1 >= end {
            break;
        }
        gait = match controller.as_deref_mut() {
            Some(c) => {
                if is_tick && let Some(measured) = samples.last() {
                    c.tick(t1, measured);
                }
                c.apply(schedule.gait_at(t1))
            }
            None => schedule.gait_at(t1).clone(),
        };
    }
    Ok(Run {
        samples,
        counts,
        gaits,
    })
}
