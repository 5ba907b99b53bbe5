//! Output samples from states: a full sample (joint signals, accelerations,
//! observed outputs, joint torques) or the state alone.

use boxfish_model::Model;

use crate::cpg::{Gait, Signals};
use crate::evaluation::{DynamicsError, Evaluator, Workspace, finite_state, point};
use crate::output::{Detail, Sample};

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
    let mut signals = Signals::zero(l.m);
    ev.signals_in(&y, gait, &mut signals, None, &mut ws.coupling);
    let mut qdd = vec![0.0; l.n];
    ev.accelerations_into(&point(&y, &l, &signals), &mut qdd, ws)?;
    Ok(with_outputs(ev, t, y, signals, qdd))
}

/// The full sample of state `y` at `t` whose joint signals and
/// accelerations are known: its observed outputs and joint torques.
pub(crate) fn with_outputs<E: Model + ?Sized>(
    ev: &Evaluator<E>,
    t: f64,
    y: Vec<f64>,
    signals: Signals,
    qdd: Vec<f64>,
) -> Sample {
    let l = ev.layout;
    let info = ev.equations.info();
    let x = point(&y, &l, &signals);
    let mut observed = vec![0.0; info.observed_len()];
    ev.equations.observe(&x, &mut observed);
    let mut torques = vec![0.0; l.m];
    ev.equations.joint_torques(&x, &qdd, &mut torques);
    Sample {
        t,
        y,
        qdd,
        signals,
        observed,
        torques,
        info,
    }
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
