//! Closed-loop scenarios: a controller that changes the gait during a run
//! from the measured state, through the simulator's
//! [`boxfish_sim::simulate::Controller`] callback.
//!
//! - **Heading control.** A PI law on the heading error drives the offset
//!   `X_I` of one input (the caudal fin's by default):
//!   `u = kp e + ki * integral(e dt)`, `X_I = X_I(scheduled) + u`, with
//!   `e = wrap(psi_ref - psi_m)` in (-180, 180] deg and `|u| <= limit`.
//!   `psi_m` is the heading averaged over the ticks of the last beat cycle
//!   (the yaw ripple of every beat would otherwise reach the fin), so the
//!   law sees the cycle-mean heading a half cycle late.
//! - **Anti-windup** by conditional integration: the integral grows only
//!   while the output is inside its limits, or when the error would bring
//!   it back inside.
//! - **Period.** The law runs at the ticks `t = k * period` only, and its
//!   output is held between ticks (a servo updates at a finite rate); the
//!   CPG's offset filter then turns each step of `X_I` into a smooth motion.
//! - **Start.** Before `start` (s) the controller measures but does not act
//!   (`u = 0`, the integral at 0).
//! - **Waypoints.** The heading set-point is the bearing from the body to
//!   the current waypoint, `atan2(Yw - Y, Xw - X)`; within `radius` of it
//!   the next one becomes current; after the last, the set-point stays the
//!   last bearing.
//!
//! Units at this interface: degrees, seconds, metres; gains in degrees of
//! offset per degree of error (`kp`) and per degree-second (`ki`). The
//! gains carry the plant's sign: a positive tail offset turns the boxfish
//! to port (psi decreasing), so its gains are negative.
//!
//! The law lives here, above [`crate::measure`] (it measures the heading
//! with [`measure::heading`], the one definition), while the simulator only
//! knows the trait it calls at ticks.

use crate::measure;
pub use crate::scenario::{ControllerSpec, Target};
use boxfish_sim::cpg::Gait;
use boxfish_sim::simulate::{Controller, Sample};

/// Wrap an angle, deg, into (-180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// One control tick, as logged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    pub t: f64,
    /// The set-point, deg (unwrapped next to the measured heading).
    pub setpoint: f64,
    /// The heading the law saw (averaged over the last beat cycle), deg.
    pub measured: f64,
    /// The output `u`, deg.
    pub output: f64,
    /// The current waypoint (0-based), for a waypoints controller.
    pub waypoint: Option<usize>,
}

/// The PI heading controller of [`ControllerSpec`], as the simulator sees it.
#[derive(Debug, Clone)]
pub struct HeadingController {
    spec: ControllerSpec,
    /// Ticks per beat cycle that the measured heading is averaged over.
    window: usize,
    recent: std::collections::VecDeque<f64>,
    integral: f64,
    output: f64,
    waypoint: usize,
    /// Times each waypoint was reached, s.
    pub reached: Vec<f64>,
    pub log: Vec<Tick>,
}

impl HeadingController {
    /// The controller of `spec` for a gait beating at `beat_hz`.
    pub fn new(spec: ControllerSpec, beat_hz: f64) -> HeadingController {
        let window = if beat_hz.is_finite() && beat_hz > 0.0 {
            ((1.0 / (beat_hz * spec.period)).round() as usize).max(1)
        } else {
            1
        };
        HeadingController {
            spec,
            window,
            recent: Default::default(),
            integral: 0.0,
            output: 0.0,
            waypoint: 0,
            reached: Vec::new(),
            log: Vec::new(),
        }
    }

    pub fn spec(&self) -> &ControllerSpec {
        &self.spec
    }

    /// The set-point at this tick, deg, in (-180, 180].
    fn setpoint(&mut self, t: f64, s: &Sample) -> f64 {
        match &self.spec.target {
            Target::Heading(h) => *h,
            Target::Waypoints { points, radius } => {
                let p = measure::position(s);
                while self.waypoint < points.len() {
                    let w = points[self.waypoint];
                    if (w[0] - p[0]).hypot(w[1] - p[1]) > *radius || t < self.spec.start {
                        break;
                    }
                    self.reached.push(t);
                    self.waypoint += 1;
                }
                // After the last waypoint, steer on for the last one's bearing
                // as it was when reached.
                if self.waypoint >= points.len() {
                    return self.log.last().map_or(0.0, |k| wrap_deg(k.setpoint));
                }
                let w = points[self.waypoint];
                (w[1] - p[1]).atan2(w[0] - p[0]).to_degrees()
            }
        }
    }
}

impl Controller for HeadingController {
    fn period(&self) -> f64 {
        self.spec.period
    }

    fn tick(&mut self, t: f64, s: &Sample) {
        let psi = measure::heading(s).to_degrees();
        self.recent.push_back(psi);
        while self.recent.len() > self.window {
            self.recent.pop_front();
        }
        let measured = self.recent.iter().sum::<f64>() / self.recent.len() as f64;
        let reference = self.setpoint(t, s);
        let e = wrap_deg(reference - measured);
        let sp = &self.spec;
        if t + 1e-9 >= sp.start {
            let dt = if self.log.last().is_some_and(|k| k.t + 1e-9 >= sp.start) {
                sp.period
            } else {
                0.0
            };
            let trial = self.integral + e * dt;
            let unclamped = sp.kp * e + sp.ki * trial;
            // Conditional integration: integrate inside the limits, or when
            // the error pulls the output back in.
            let inward = unclamped.abs() > sp.limit && (sp.ki * e) * unclamped < 0.0;
            if unclamped.abs() <= sp.limit || inward {
                self.integral = trial;
            }
            self.output = (sp.kp * e + sp.ki * self.integral).clamp(-sp.limit, sp.limit);
        } else {
            self.output = 0.0;
            self.integral = 0.0;
        }
        self.log.push(Tick {
            t,
            setpoint: measured + e,
            measured,
            output: self.output,
            waypoint: matches!(sp.target, Target::Waypoints { .. }).then_some(self.waypoint),
        });
    }

    fn apply(&self, scheduled: &Gait) -> Gait {
        let mut g = scheduled.clone();
        if let Some(x) = g.offset.get_mut(self.spec.input) {
            *x += self.output.to_radians();
        }
        g
    }
}

/// How a heading step was followed: the summary's `control`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Response {
    pub kind: &'static str,
    /// The final set-point, deg (wrapped).
    pub setpoint_deg: f64,
    /// When the controller started acting, s.
    pub start_s: f64,
    /// The settling band, deg.
    pub band_deg: f64,
    /// Time from `start` until the cycle-mean heading entered the band
    /// around the final set-point for good, s; absent if it did not.
    pub settling_time_s: Option<f64>,
    /// Largest excursion of the cycle-mean heading past the set-point, in
    /// the direction of the step, deg (0 when it never passes it).
    pub overshoot_deg: f64,
    /// The same as a percentage of the step.
    pub overshoot_pct: f64,
    /// Cycle-mean heading error at the end of the run, deg.
    pub final_error_deg: f64,
    /// Largest |output| over the run, deg (at most the limit).
    pub peak_output_deg: f64,
    /// Control ticks in the run.
    pub ticks: usize,
    /// When each waypoint was reached, s (a waypoints controller).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoints_reached_s: Option<Vec<f64>>,
}

/// Measure how a run followed its controller's final set-point: the
/// heading averaged over each last beat cycle ([`measure::cycle_mean_heading`])
/// against the band. `None` without ticks or samples.
pub fn response(c: &HeadingController, samples: &[Sample], beat_hz: f64) -> Option<Response> {
    let last = c.log.last()?;
    let sp = c.spec();
    let mean = measure::cycle_mean_heading(samples, beat_hz);
    let (t_end, psi_end) = *mean.last()?;
    // The set-point unwrapped next to the final heading.
    let reference = psi_end.to_degrees() + wrap_deg(last.setpoint - psi_end.to_degrees());
    let psi0 = mean
        .iter()
        .rev()
        .find(|(t, _)| *t <= sp.start + 1e-9)
        .map_or(mean[0].1, |p| p.1)
        .to_degrees();
    let step = reference - psi0;
    let after: Vec<(f64, f64)> = mean
        .iter()
        .filter(|(t, _)| *t >= sp.start - 1e-9)
        .map(|(t, p)| (*t, p.to_degrees()))
        .collect();
    let outside = after
        .iter()
        .rposition(|(_, p)| (p - reference).abs() > sp.band);
    let settling_time_s = match outside {
        None => Some(0.0),
        Some(i) if i + 1 < after.len() => Some(after[i + 1].0 - sp.start),
        Some(_) => None,
    };
    let dir = if step >= 0.0 { 1.0 } else { -1.0 };
    let overshoot_deg = after
        .iter()
        .map(|(_, p)| (p - reference) * dir)
        .fold(0.0, f64::max);
    let _ = t_end;
    Some(Response {
        kind: match sp.target {
            Target::Heading(_) => "heading",
            Target::Waypoints { .. } => "waypoints",
        },
        setpoint_deg: wrap_deg(last.setpoint),
        start_s: sp.start,
        band_deg: sp.band,
        settling_time_s,
        overshoot_deg,
        overshoot_pct: if step.abs() > 1e-9 {
            100.0 * overshoot_deg / step.abs()
        } else {
            0.0
        },
        final_error_deg: psi_end.to_degrees() - reference,
        peak_output_deg: c.log.iter().map(|k| k.output.abs()).fold(0.0, f64::max),
        ticks: c.log.len(),
        waypoints_reached_s: matches!(sp.target, Target::Waypoints { .. })
            .then(|| c.reached.clone()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use boxfish_sim::robot::Robot;

    #[test]
    fn wrapping() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(720.0 + 5.0), 5.0);
    }

    fn sample_at(t: f64, psi_deg: f64) -> Sample {
        let model = Robot::new("boxfish").unwrap();
        let info = model.info();
        let mut y = vec![0.0; model.layout().len()];
        y[info.heading().unwrap()] = psi_deg.to_radians();
        Sample {
            t,
            y,
            qdd: vec![0.0; info.n()],
            signals: boxfish_sim::cpg::Signals::zero(info.m()),
            observed: vec![0.0; info.observed_len()],
            torques: vec![0.0; info.m()],
            info,
        }
    }

    #[test]
    fn the_law_saturates_and_does_not_wind_up() {
        let model = Robot::new("boxfish").unwrap();
        let mut spec = ControllerSpec::heading(&model, 90.0, 1.0);
        spec.kp = 1.0;
        spec.ki = 0.5;
        spec.limit = 20.0;
        spec.period = 0.5;
        let mut c = HeadingController::new(spec, 2.0); // one tick per cycle
        // Before start: measures, no output.
        c.tick(0.0, &sample_at(0.0, 0.0));
        c.tick(0.5, &sample_at(0.5, 0.0));
        assert_eq!(c.log[1].output, 0.0);
        // A 90 deg error saturates at once; the integral stays put.
        for k in 2..20 {
            let t = k as f64 * 0.5;
            c.tick(t, &sample_at(t, 0.0));
            assert_eq!(c.log.last().unwrap().output, 20.0, "t = {t}");
        }
        assert_eq!(c.integral, 0.0, "no wind-up while saturated");
        // At the set-point the output drops to the integral's share at once.
        c.tick(10.0, &sample_at(10.0, 90.0));
        assert_eq!(c.log.last().unwrap().output, 0.0);
        // A small error inside the limits integrates: u = kp e + ki sum(e dt).
        c.tick(10.5, &sample_at(10.5, 88.0));
        let u = c.log.last().unwrap().output;
        assert!((u - (2.0 + 0.5 * 2.0 * 0.5)).abs() < 1e-12, "{u}");
        // The output goes to the chosen input's offset, in radians.
        let g = c.apply(&model.still_gait());
        assert!((g.offset[2] - u.to_radians()).abs() < 1e-15);
        assert_eq!(g.offset[0], 0.0);
    }

    #[test]
    fn the_error_takes_the_short_way_round() {
        let model = Robot::new("boxfish").unwrap();
        let mut spec = ControllerSpec::heading(&model, -170.0, 0.0);
        spec.kp = 1.0;
        spec.ki = 0.0;
        spec.limit = 100.0;
        let mut c = HeadingController::new(spec, 10.0);
        c.tick(0.0, &sample_at(0.0, 170.0));
        // From 170 to -170 deg is +20 deg, not -340.
        assert!((c.log[0].output - 20.0).abs() < 1e-9, "{:?}", c.log[0]);
        assert!((c.log[0].setpoint - 190.0).abs() < 1e-9);
    }
}
