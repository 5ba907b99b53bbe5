//! The simulator's side of a closed loop.

use crate::cpg::Gait;
use crate::output::Sample;

/// What closes the loop: a controller the simulator calls back at its
/// control ticks, `t = k * period` (k = 0, 1, ...), with the state measured
/// there. Between ticks its outputs are held (a zero-order hold, as a servo
/// that updates at a finite rate), so the gait changes only at ticks and at
/// the schedule's own switches; the integration restarts at each, as at a
/// gait change.
///
/// The simulator knows nothing of what is controlled or how: the law lives
/// with its user (`boxfish_studies::control` has the heading controller).
pub trait Controller {
    /// Time between ticks, s; positive and finite (anything else: one tick
    /// at t = 0 only).
    fn period(&self) -> f64;
    /// A control tick at `t` with the sample measured there: update the
    /// held outputs.
    fn tick(&mut self, t: f64, measured: &Sample);
    /// The gait to run until the next tick or switch: the scheduled gait
    /// with the held outputs applied.
    fn apply(&self, scheduled: &Gait) -> Gait;
}
