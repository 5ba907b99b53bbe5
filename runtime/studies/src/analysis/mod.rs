//! Trajectory analysis helpers: cycle averages, settling time, circle and
//! line fits for judging simulated swimming.
//!
//! Every function takes plain slices. Time series are `t` (strictly
//! increasing, possibly non-uniform) with samples `y` of the same length,
//! read as the piecewise-linear interpolant through the samples. Degenerate
//! input (too short, mismatched, non-finite, non-increasing, bad
//! parameters) yields `None` instead of a panic or a NaN; [`check_series`]
//! tells why a series was refused.
//!
//! [`series`] holds the numbers of a time series (cycle means, peak-to-peak,
//! settling time, ranges, a line fit) and the checks of their input;
//! [`circle`] the least-squares circle through a trajectory.

pub mod circle;
pub mod series;

pub use circle::{Circle, fit_circle};
pub use series::{
    AnalysisError, SETTLE_ABS_FLOOR, check_series, cycle_mean, linear_fit, peak_to_peak, range,
    steady_state_time,
};
