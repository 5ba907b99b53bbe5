//! Output samples from states: a full sample (joint signals, accelerations,
//! observed outputs, joint torques) or the state alone, and a run's
//! state-only samples completed on demand for the measures that read them.

use std::ops::Range;

use boxfish_model::Model;

use crate::cpg::{Gait, Signals};
use crate::evaluation::{DynamicsError, Evaluator, Workspace, finite_state, point};
use crate::output::{Detail, Run, Sample};
use crate::robot::Robot;

/// The full sample of state `y` at `t` under `gait`: the signals once, for
/// the accelerations, the observed outputs and the torques.
pub(crate) fn full<E: Model + ?Sized>(
    ev: &Evaluator<E>,
    gait: &Gait,
    t: f64,
    y: Vec<f64>,
    ws: &mut Workspace,
) -> Result<Sample, DynamicsError> {
    finite_state(&y)?;
    let l = ev.layout;
    let info = ev.equations.info();
    let mut signals = Signals::zero(l.m);
    ev.signals_in(&y, gait, &mut signals, None, &mut ws.coupling);
    let x = point(&y, &l, &signals);
    let mut qdd = vec![0.0; l.n];
    ev.accelerations_into(&x, &mut qdd, ws)?;
    let mut observed = vec![0.0; info.observed_len()];
    ev.equations.observe(&x, &mut observed);
    let mut torques = vec![0.0; l.m];
    ev.equations.joint_torques(&x, &qdd, &mut torques);
    Ok(Sample {
        t,
        y,
        qdd,
        signals,
        observed,
        torques,
        info,
    })
}

/// The sample of state `y` at `t` under `gait` on the output grid, with
/// what `detail` asks of it.
pub(crate) fn on_grid<E: Model + ?Sized>(
    ev: &Evaluator<E>,
    detail: Detail,
    gait: &Gait,
    t: f64,
    y: Vec<f64>,
    ws: &mut Workspace,
) -> Result<Sample, DynamicsError> {
    match detail {
        Detail::Full => full(ev, gait, t, y, ws),
        Detail::States => state_only(ev, t, y),
    }
}

/// Drops the last sample when it is the grid's sample at `t1`, a segment's
/// end: the segment's exact end state replaces that interpolated one.
pub(crate) fn drop_interpolated_end(samples: &mut Vec<Sample>, t1: f64, dt: f64) {
    if samples
        .last()
        .is_some_and(|s| (s.t - t1).abs() <= 1e-9 * dt)
    {
        samples.pop();
    }
}

/// The sample of state `y` at `t` with the state only.
pub(crate) fn state_only<E: Model + ?Sized>(
    ev: &Evaluator<E>,
    t: f64,
    y: Vec<f64>,
) -> Result<Sample, DynamicsError> {
    finite_state(&y)?;
    Ok(Sample {
        t,
        y,
        qdd: Vec::new(),
        signals: Signals::zero(0),
        observed: Vec::new(),
        torques: Vec::new(),
        info: ev.equations.info(),
    })
}

impl Run {
    /// Complete the samples of `range` that carry the state only, under the
    /// gait each was computed with: the same values a full run gives them.
    pub fn complete(&mut self, robot: &Robot, range: Range<usize>) -> Result<(), DynamicsError> {
        let ev = robot.evaluator();
        let mut ws = Workspace::new(ev.layout);
        for i in range {
            let s = &self.samples[i];
            if s.is_complete() {
                continue;
            }
            let done = full(&ev, self.gait_of(i), s.t, s.y.clone(), &mut ws)?;
            self.samples[i] = done;
        }
        Ok(())
    }
}
