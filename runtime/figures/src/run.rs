//! A run for a figure (finished, or failed with its partial samples), and
//! the samples a figure picks from it.

use boxfish_sim::simulate::{self, Sample};
use boxfish_studies::scenario::Scenario;

/// A finished or failed run: the samples, and the failure time and message.
pub struct RunData {
    pub samples: Vec<Sample>,
    pub failed: Option<(f64, String)>,
}

/// Run `sc` to its end, or to its failure with the samples up to it.
pub fn simulate_scenario(sc: &Scenario) -> RunData {
    match simulate::run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {}) {
        Ok(r) => RunData {
            samples: r.samples,
            failed: None,
        },
        Err(f) => RunData {
            failed: Some((f.t, f.cause.to_string())),
            samples: f.partial,
        },
    }
}

/// Every `step`-th sample's (x, y).
pub fn pts(samples: &[Sample], step: usize, f: impl Fn(&Sample) -> (f64, f64)) -> Vec<(f64, f64)> {
    samples.iter().step_by(step.max(1)).map(f).collect()
}

/// The samples from `t0` to `t1`, both included.
pub fn within(samples: &[Sample], t0: f64, t1: f64) -> &[Sample] {
    let a = samples.partition_point(|s| s.t < t0 - 1e-9);
    let b = samples.partition_point(|s| s.t <= t1 + 1e-9);
    &samples[a..b.max(a)]
}

/// The last fin's angle of attack at a sample, deg. Every robot these
/// figures draw (the boxfish, the carangiform fish) has fins that observe it.
pub fn tail_alpha_deg(s: &Sample) -> f64 {
    boxfish_studies::measure::caudal_alpha(s)
        .expect("the robots of the figures observe their fins' angle of attack")
        .to_degrees()
}

/// A settled run's angle-of-attack range as text: `[lo, hi]` in degrees,
/// `none` for a robot without fins.
pub fn aoa_text(m: &boxfish_studies::measure::Settled) -> String {
    m.aoa_range.map_or("none".into(), |(lo, hi)| {
        format!("[{:.1}, {:.1}]", lo.to_degrees(), hi.to_degrees())
    })
}
