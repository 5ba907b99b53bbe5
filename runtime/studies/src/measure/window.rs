//! What a run measured over its last seconds, settled or not: the quick
//! look of every summary (`metrics` in the summary's JSON), also for a run
//! too short for [`super::settled`].

use crate::analysis;
use boxfish_sim::simulate::Sample;

use super::sample;

/// Length of the window the metrics average over, s (the last 5 s, or the
/// whole run when it is shorter).
pub const METRICS_WINDOW: f64 = 5.0;

/// What a run measured, over the last [`METRICS_WINDOW`] seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct LastWindow {
    /// The window actually used, s.
    pub window_s: f64,
    /// Time mean of `v_x` (body-frame surge velocity of the body C.M.), m/s.
    pub mean_forward_speed: f64,
    /// `max - min` of the yaw psi, rad.
    pub yaw_peak_to_peak: f64,
    /// Mean yaw rate `(psi_end - psi_start) / window`, rad/s.
    pub mean_yaw_rate: f64,
    /// Smallest and largest angle of attack of the last fin (the
    /// boxfish's tail), rad; `None` for a robot without fins.
    pub tail_aoa_min: Option<f64>,
    pub tail_aoa_max: Option<f64>,
    /// Straight-line distance of the body C.M. from its start, over the whole run, m.
    pub displacement: f64,
    /// Length of the sampled path of the body C.M., over the whole run, m.
    pub path_length: f64,
}

/// Metrics of a run's samples; `None` with fewer than two samples.
pub fn last_window(samples: &[Sample]) -> Option<LastWindow> {
    if samples.len() < 2 {
        return None;
    }
    let first = samples.first()?;
    let last = samples.last()?;
    let window = METRICS_WINDOW.min(last.t - first.t);
    if window.is_nan() || window <= 0.0 {
        return None;
    }
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let vx: Vec<f64> = samples
        .iter()
        .map(|s| sample::body_velocity(s)[0])
        .collect();
    let psi: Vec<f64> = samples.iter().map(sample::heading).collect();
    let start = t.partition_point(|&ti| ti < last.t - window * (1.0 + 1e-12));
    let alpha: Option<Vec<f64>> = samples[start..].iter().map(sample::caudal_alpha).collect();
    let (tail_aoa_min, tail_aoa_max) = match alpha {
        Some(alpha) => {
            let (lo, hi) = analysis::range(&alpha)?;
            (Some(lo), Some(hi))
        }
        None => (None, None),
    };
    let dist = |a: &Sample, b: &Sample| {
        let (pa, pb) = (sample::position(a), sample::position(b));
        ((0..3).map(|k| (pa[k] - pb[k]).powi(2)).sum::<f64>()).sqrt()
    };
    Some(LastWindow {
        window_s: window,
        mean_forward_speed: analysis::cycle_mean(&t, &vx, window, 1)?,
        yaw_peak_to_peak: analysis::peak_to_peak(&t, &psi, window, 1)?,
        mean_yaw_rate: (sample::heading(last) - sample::heading(&samples[start]))
            / (last.t - samples[start].t),
        tail_aoa_min,
        tail_aoa_max,
        displacement: dist(last, first),
        path_length: samples.windows(2).map(|w| dist(&w[1], &w[0])).sum(),
    })
}
