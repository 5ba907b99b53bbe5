//! What one run measures, in the terms of the paper's section IV: the
//! steady mean speed (m/s and body lengths per second), the yaw and lateral
//! sway, the turning radius, the tail's angle-of-attack range and the mean
//! thrust of the fins.
//!
//! Everything is measured over whole tail-beat cycles once the swimming
//! speed has settled, with the helpers of [`crate::analysis`]:
//!
//! - **Steady state.** The speed is settled from the earliest cycle boundary
//!   after which every cycle mean lies within [`SETTLE_REL_TOL`] of the last
//!   cycle's mean ([`analysis::steady_state_time`]), provided that run of
//!   settled cycles is at least [`MIN_STEADY_CYCLES`] cycles and
//!   [`MIN_STEADY_TIME`] seconds long. A speed that
//!   still drifts by a fraction of a percent per cycle is *not* settled: the
//!   drag is quadratic, so the approach to the final speed is slow (up to
//!   250 s at 0.5 Hz from the built-in 0.1 m/s start; see
//!   [`crate::sweep::SWEEP_DURATION`]).
//! - **Window.** The means and peak-to-peak values use the last
//!   `min(settled cycles, WINDOW_CYCLES)` whole cycles; if the speed never
//!   settled, the last `min(whole cycles, UNSETTLED_CYCLES)` cycles, and
//!   [`Settled::steady_from`] is `None`.
//! - **Speed** is the norm of the horizontal velocity of the body's C.M.,
//!   `sqrt(Xd^2 + Yd^2)`, cycle-averaged **\[choice\]**: it is the speed
//!   along the path that an overhead camera tracks, valid for turning too.
//!   (The body-x velocity is smaller when the body swims with a drift
//!   angle, as in a turn.)
//! - **Turning radius**: a least-squares circle ([`analysis::fit_circle`])
//!   through the X-Y path of the whole settled part, kept only if the
//!   heading turned by at least [`MIN_TURN`] over it and the fit's RMS
//!   residual is below [`MAX_CIRCLE_RESIDUAL`] of the radius.

use super::sample::*;
use crate::analysis::{self, Circle};
use boxfish_sim::simulate::Sample;

/// Relative tolerance on cycle-mean speeds for the steady state.
pub const SETTLE_REL_TOL: f64 = 0.01;

/// Fewest whole cycles the speed must have stayed within
/// [`SETTLE_REL_TOL`] to count as settled.
pub const MIN_STEADY_CYCLES: usize = 5;

/// Shortest time, s, the speed must have stayed within [`SETTLE_REL_TOL`]
/// to count as settled (at high frequency five cycles are too short to see
/// a slow drift: 1 % in 20 s is the largest drift accepted).
pub const MIN_STEADY_TIME: f64 = 20.0;

/// Most cycles averaged once settled.
pub const WINDOW_CYCLES: usize = 10;

/// Cycles analysed when the speed never settled.
pub const UNSETTLED_CYCLES: usize = 2;

/// Least heading change over the settled part for a turning radius, rad
/// (30 deg): a straight path with a slow heading wander is not a circle.
pub const MIN_TURN: f64 = std::f64::consts::PI / 6.0;

/// Largest RMS residual of the circle fit, as a fraction of the radius.
pub const MAX_CIRCLE_RESIDUAL: f64 = 0.05;

/// The measurements of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settled {
    /// Cycle-mean horizontal speed of the body C.M., m/s.
    pub mean_speed: f64,
    /// The same in body lengths per second, for a model whose body length
    /// is in its spec (`ModelInfo::body_length`).
    pub mean_speed_bl: Option<f64>,
    /// Peak-to-peak yaw over the window after removing the steady turning
    /// trend (a straight line in time), rad.
    pub yaw_p2p: f64,
    /// Peak-to-peak lateral displacement of the C.M. perpendicular to the
    /// mean heading (the chord of the window's path), m. In a turn it
    /// includes the bulge of the arc over the window.
    pub sway: f64,
    /// Radius of the fitted circle, m; `None` if the path is not a circle.
    pub turning_radius: Option<f64>,
    /// `(min, max)` of the last fin's angle of attack (the boxfish's
    /// `alpha_T`) over the window, rad (as the run's fin law defines it);
    /// `None` for a robot without fins.
    pub aoa_range: Option<(f64, f64)>,
    /// Cycle mean of the body-x component of the summed fin forces
    /// (`R^T (F_L + F_R + F_T)`), N.
    pub mean_thrust: f64,
    /// Cycle-mean yaw rate over the window (slope of psi), rad/s; negative
    /// turns to port (psi decreasing).
    pub mean_yaw_rate: f64,
    /// Time from which the speed is settled, s; `None` if it never settled
    /// within the record (the numbers then come from its last cycles).
    pub steady_from: Option<f64>,
    /// The analysed window `(start, end)`, s.
    pub window: (f64, f64),
    /// The circle behind [`Self::turning_radius`], when there is one.
    pub circle: Option<Circle>,
    /// Cycle mean of the power the motors draw ([`motor_power`]), W.
    pub mean_power: f64,
    /// The positive work of all motors per beat cycle, J: `mean_power / f`.
    pub work_per_beat: f64,
    /// The largest |joint torque| of any input over the window, N m.
    pub peak_torque: f64,
    /// Motor energy per metre travelled, J/m: `mean_power / mean_speed`;
    /// `None` when the body does not move ([`MIN_SPEED`]).
    pub energy_per_metre: Option<f64>,
    /// Cost of transport, dimensionless: `energy_per_metre / (mass * g)`
    /// with the robot's own mass ([`Settled::with_mass`]); `None` until the
    /// mass is given, or when the body does not move.
    pub cost_of_transport: Option<f64>,
}

/// Standard gravity, m/s^2: the weight in the cost of transport.
pub const G: f64 = 9.80665;

/// Below this cycle-mean speed, m/s, a run has no energy per metre (nor a
/// cost of transport): the body hardly moves.
pub const MIN_SPEED: f64 = 1e-6;

impl Settled {
    /// The same with the cost of transport of a robot of `mass` kg, its own
    /// mass: the sum of its bodies' masses ([`boxfish_sim::robot::Robot::mass`]).
    /// The water it carries (the added mass) is left out on purpose: the
    /// cost of transport compares the energy spent with the weight carried,
    /// and the added mass is no weight (a neutrally buoyant robot is carried
    /// by the water), and it changes with the fluid model while the robot
    /// does not.
    pub fn with_mass(mut self, mass: f64) -> Settled {
        self.cost_of_transport = self
            .energy_per_metre
            .filter(|_| mass.is_finite() && mass > 0.0)
            .map(|e| e / (mass * G));
        self
    }
}

/// The cycles a settled measure averages over, found from the states alone,
/// with the sample times and speeds it was found from: found once by a
/// summary-only run ([`window`]) before it completes the window's samples,
/// and measured after ([`settled_in`]).
pub struct Window {
    t: Vec<f64>,
    speed: Vec<f64>,
    /// The tail's frequency, Hz, and its period, s.
    f: f64,
    period: f64,
    steady_from: Option<f64>,
    cycles: usize,
    /// The window's start, s, and its first sample.
    w0: f64,
    first: usize,
}

/// The window of a run whose tail beats at `f` Hz, from its speed.
pub fn window(samples: &[Sample], f: f64) -> Result<Window, String> {
    if !(f.is_finite() && f > 0.0) {
        return Err(format!("the gait frequency must be positive, found {f} Hz"));
    }
    let period = 1.0 / f;
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let speed: Vec<f64> = samples.iter().map(horizontal_speed).collect();
    if let Err(e) = analysis::check_series(&t, &speed, 2) {
        return Err(format!("the run cannot be measured: {e}"));
    }
    let (t0, t_end) = (t[0], t[t.len() - 1]);
    let whole = ((t_end - t0) / period * (1.0 + 1e-9)).floor();
    if whole < 1.0 {
        return Err(format!(
            "the run is {:.3} s long, shorter than one tail-beat cycle ({period:.3} s at {f} Hz)",
            t_end - t0
        ));
    }
    let whole = whole as usize;
    let steady_from =
        analysis::steady_state_time(&t, &speed, period, SETTLE_REL_TOL).filter(|&ts| {
            ((t_end - ts) / period).round() as usize >= MIN_STEADY_CYCLES
                && t_end - ts >= MIN_STEADY_TIME - 1e-9
        });
    let cycles = match steady_from {
        Some(ts) => (((t_end - ts) / period).round() as usize).clamp(1, WINDOW_CYCLES),
        None => whole.min(UNSETTLED_CYCLES),
    };
    let w0 = (t_end - cycles as f64 * period).max(t0);
    let first = t.partition_point(|&x| x < w0 - 1e-9 * period);
    Ok(Window {
        t,
        speed,
        f,
        period,
        steady_from,
        cycles,
        w0,
        first,
    })
}

impl Window {
    /// The first sample whose forces, torques and signals [`settled_in`]
    /// reads (the one before the window, for the cycle means'
    /// interpolation at its start): a summary-only run completes the
    /// samples from there on ([`boxfish_sim::simulate::Run::complete`]) and
    /// leaves the rest as states.
    pub fn detailed_from(&self) -> usize {
        self.first.saturating_sub(1)
    }
}

/// Measure a run whose tail beats at `f` Hz (the gait's tail frequency).
/// Every sample's state is read; forces, torques and signals only from
/// its window's [`Window::detailed_from`] on.
///
/// Fails for a record shorter than one whole cycle, a non-positive
/// frequency, or non-finite samples.
pub fn settled(samples: &[Sample], f: f64) -> Result<Settled, String> {
    settled_in(samples, window(samples, f)?)
}

/// [`settled`] over the window `w` found from these samples' states.
pub fn settled_in(samples: &[Sample], w: Window) -> Result<Settled, String> {
    let lo = w.detailed_from();
    let Window {
        t,
        speed,
        f,
        period,
        steady_from,
        cycles,
        w0,
        first,
    } = w;
    let t_end = t[t.len() - 1];
    let bad = |what: &str| format!("the run's {what} is not finite or cannot be averaged");
    let mean_speed =
        analysis::cycle_mean(&t, &speed, period, cycles).ok_or_else(|| bad("speed"))?;
    let win = &samples[first..];
    let tw = &t[first..];
    // Forces and power from the sample before the window on (the cycle
    // means interpolate at the window's start): the same means as over the
    // whole record.
    let detailed = &samples[lo..];
    let td = &t[lo..];

    // Yaw, less its steady trend. The trend is the change of the cycle-mean
    // yaw from the window's first cycle to its last, which is exact for a
    // linear drift plus any periodic ripple (a least-squares line is not).
    let psi_all: Vec<f64> = samples.iter().map(heading).collect();
    let slope = if cycles >= 2 {
        let mean_n = |n: usize| analysis::cycle_mean(&t, &psi_all, period, n);
        let last = mean_n(1).ok_or_else(|| bad("yaw"))?;
        let (m_n, m_n1) = (mean_n(cycles), mean_n(cycles - 1));
        let first = cycles as f64 * m_n.ok_or_else(|| bad("yaw"))?
            - (cycles - 1) as f64 * m_n1.ok_or_else(|| bad("yaw"))?;
        (last - first) / ((cycles - 1) as f64 * period)
    } else {
        (psi_all[psi_all.len() - 1] - heading(&win[0])) / (t_end - tw[0]).max(f64::MIN_POSITIVE)
    };
    let psi = &psi_all[first..];
    let detrended: Vec<f64> = tw
        .iter()
        .zip(psi)
        .map(|(x, p)| p - slope * (x - tw[0]))
        .collect();
    let (lo, hi) = analysis::range(&detrended).ok_or_else(|| bad("yaw"))?;
    let yaw_p2p = hi - lo;

    // Sway: lateral displacement from the window's chord.
    let (a, b) = (position(&win[0]), position(&win[win.len() - 1]));
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let chord = dx.hypot(dy);
    let (ux, uy) = if chord > 1e-12 {
        (dx / chord, dy / chord)
    } else {
        let h = heading(&win[0]);
        (h.cos(), h.sin())
    };
    let lateral: Vec<f64> = win
        .iter()
        .map(|s| {
            let p = position(s);
            -(p[0] - a[0]) * uy + (p[1] - a[1]) * ux
        })
        .collect();
    let (lo, hi) = analysis::range(&lateral).ok_or_else(|| bad("position"))?;
    let sway = hi - lo;

    let aoa_range = match win.iter().map(caudal_alpha).collect::<Option<Vec<f64>>>() {
        Some(alpha) => Some(analysis::range(&alpha).ok_or_else(|| bad("tail angle of attack"))?),
        None => None,
    };

    let thrust: Vec<f64> = detailed.iter().map(|s| fin_force_body(s)[0]).collect();
    let mean_thrust =
        analysis::cycle_mean(td, &thrust, period, cycles).ok_or_else(|| bad("fin force"))?;

    let circle = steady_from.and_then(|ts| turning_circle(samples, ts));

    let drawn: Vec<f64> = detailed.iter().map(motor_power).collect();
    let mean_power =
        analysis::cycle_mean(td, &drawn, period, cycles).ok_or_else(|| bad("motor power"))?;
    let peak_torque = win
        .iter()
        .flat_map(|s| s.torques.iter().map(|x| x.abs()))
        .fold(0.0, f64::max);
    let energy_per_metre = (mean_speed > MIN_SPEED).then(|| mean_power / mean_speed);
    Ok(Settled {
        mean_speed,
        mean_speed_bl: samples[0].info.body_length.map(|l| mean_speed / l),
        yaw_p2p,
        sway,
        turning_radius: circle.map(|c| c.radius),
        aoa_range,
        mean_thrust,
        mean_yaw_rate: slope,
        steady_from,
        window: (w0, t_end),
        circle,
        mean_power,
        work_per_beat: mean_power / f,
        peak_torque,
        energy_per_metre,
        cost_of_transport: None,
    })
}

/// The circle through the X-Y path from `from` (s) on, if the path is one:
/// the heading turned by [`MIN_TURN`] or more and the fit's RMS residual is
/// at most [`MAX_CIRCLE_RESIDUAL`] of the radius.
pub fn turning_circle(samples: &[Sample], from: f64) -> Option<Circle> {
    let part: Vec<&Sample> = samples.iter().filter(|s| s.t >= from).collect();
    let (first, last) = (part.first()?, part.last()?);
    if (heading(last) - heading(first)).abs() < MIN_TURN {
        return None;
    }
    let x: Vec<f64> = part.iter().map(|s| position(s)[0]).collect();
    let y: Vec<f64> = part.iter().map(|s| position(s)[1]).collect();
    let c = analysis::fit_circle(&x, &y)?;
    (c.rms_residual <= MAX_CIRCLE_RESIDUAL * c.radius).then_some(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use boxfish_generated::boxfish::INFO;
    use boxfish_sim::cpg::Signals;
    use std::f64::consts::TAU;

    /// A boxfish sample at time t with pose q, rates qd, tail AoA alpha and
    /// tail force f_t (everything else zero).
    fn sample(t: f64, q: [f64; 6], qd: [f64; 6], alpha: f64, f_t: [f64; 3]) -> Sample {
        let mut y = vec![0.0; 27];
        y[..6].copy_from_slice(&q);
        y[6..12].copy_from_slice(&qd);
        let mut observed = vec![0.0; INFO.observed_len()];
        observed[INFO.observed_offset("alpha_T").unwrap()] = alpha;
        let at = INFO.observed_offset("F_T").unwrap();
        observed[at..at + 3].copy_from_slice(&f_t);
        Sample {
            t,
            y,
            qdd: vec![0.0; 6],
            signals: Signals::zero(3),
            observed,
            torques: vec![0.0; 3],
            info: &INFO,
        }
    }

    fn pose(q: [f64; 6]) -> Sample {
        sample(0.0, q, [0.0; 6], 0.0, [0.0; 3])
    }

    /// Straight swimming along a heading h at speed v with a yaw ripple of
    /// amplitude ay and a lateral sway of amplitude s, at f Hz.
    fn straight(v: f64, h: f64, ay: f64, s: f64, f: f64, dur: f64) -> Vec<Sample> {
        let w = TAU * f;
        (0..=(dur * 100.0).round() as usize)
            .map(|k| {
                let t = k as f64 * 0.01;
                let lat = s * (w * t).sin();
                let latd = s * w * (w * t).cos();
                let (sh, ch) = h.sin_cos();
                let q = [
                    v * t * ch - lat * sh,
                    v * t * sh + lat * ch,
                    0.0,
                    0.0,
                    0.0,
                    h + ay * (w * t).sin(),
                ];
                let qd = [v * ch - latd * sh, v * sh + latd * ch, 0.0, 0.0, 0.0, 0.0];
                // Thrust of 0.3 N along the heading, oscillating laterally.
                let fx = 0.3 + 0.1 * (w * t).sin();
                let fy = 0.5 * (w * t).cos();
                let f_t = [fx * ch - fy * sh, fx * sh + fy * ch, 0.0];
                sample(t, q, qd, 0.4 * (w * t).cos(), f_t)
            })
            .collect()
    }

    #[test]
    fn to_body_inverts_the_rotation() {
        // Body x axis after yaw 90 deg points along earth +Y.
        let b = to_body(&pose([0.0, 0.0, 0.0, 0.0, 0.0, TAU / 4.0]), [0.0, 1.0, 0.0]);
        assert!((b[0] - 1.0).abs() < 1e-15 && b[1].abs() < 1e-15);
        // R = Rz Ry Rx applied to e, then R^T, gives e back.
        let (phi, th, psi) = (0.3, -0.2, 1.1);
        let e = [0.2, -0.7, 0.4];
        let rx = |v: [f64; 3], a: f64| {
            [
                v[0],
                a.cos() * v[1] - a.sin() * v[2],
                a.sin() * v[1] + a.cos() * v[2],
            ]
        };
        let ry = |v: [f64; 3], a: f64| {
            [
                a.cos() * v[0] + a.sin() * v[2],
                v[1],
                -a.sin() * v[0] + a.cos() * v[2],
            ]
        };
        let rz = |v: [f64; 3], a: f64| {
            [
                a.cos() * v[0] - a.sin() * v[1],
                a.sin() * v[0] + a.cos() * v[1],
                v[2],
            ]
        };
        let earth = rz(ry(rx(e, phi), th), psi);
        let back = to_body(&pose([0.0, 0.0, 0.0, phi, th, psi]), earth);
        for i in 0..3 {
            assert!((back[i] - e[i]).abs() < 1e-14, "{back:?}");
        }
    }

    #[test]
    fn straight_swimming_measures_its_construction() {
        let (v, h, ay, s, f) = (0.12, 0.4, 0.05, 0.001, 2.0);
        let m = settled(&straight(v, h, ay, s, f, 40.0), f).unwrap();
        // Horizontal speed includes the sway velocity: mean of
        // |(v, s w cos)| over a cycle, a little above v.
        assert!(m.mean_speed > v && m.mean_speed < v * 1.01, "{m:?}");
        assert!(
            (m.mean_speed_bl.unwrap() - m.mean_speed / INFO.body_length.unwrap()).abs() < 1e-15
        );
        // Sampled every 0.01 s, the peaks are missed by up to 0.2 %.
        assert!((m.yaw_p2p - 2.0 * ay).abs() < 5e-4, "{m:?}");
        assert!((m.sway - 2.0 * s).abs() < 1e-5, "{m:?}");
        assert_eq!(m.turning_radius, None);
        let (lo, hi) = m.aoa_range.unwrap();
        assert!((lo + 0.4).abs() < 1e-9 && (hi - 0.4).abs() < 1e-9);
        // The yaw ripple tilts the 0.3 N: its body-x mean is 0.3 (1 - ay^2 / 4).
        assert!(
            (m.mean_thrust - 0.3 * (1.0 - ay * ay / 4.0)).abs() < 2e-5,
            "{m:?}"
        );
        assert!(m.mean_yaw_rate.abs() < 1e-3);
        assert!(m.steady_from.is_some_and(|t| t.abs() < 1e-9), "{m:?}");
        assert!((m.window.1 - m.window.0 - WINDOW_CYCLES as f64 / f).abs() < 1e-9);
    }

    #[test]
    fn circle_gives_its_radius_and_yaw_rate() {
        let (r, v, f) = (0.6, 0.1, 1.2);
        let om = -v / r; // turning to port
        let w = TAU * f;
        let samples: Vec<Sample> = (0..=6000)
            .map(|k| {
                let t = k as f64 * 0.01;
                let h = om * t;
                let ripple = 0.05 * (w * t).sin();
                let q = [
                    r * (-h).sin(),
                    -r * (1.0 - h.cos()),
                    0.0,
                    0.0,
                    0.0,
                    h + ripple,
                ];
                let qd = [v * h.cos(), v * h.sin(), 0.0, 0.0, 0.0, om];
                sample(t, q, qd, -0.2 + 0.3 * (w * t).sin(), [0.0; 3])
            })
            .collect();
        // The built path starts at the origin heading +X and turns to -Y.
        assert!(samples[100].y[1] < 0.0);
        let m = settled(&samples, f).unwrap();
        let rad = m.turning_radius.expect("a circle");
        assert!((rad - r).abs() < 1e-6, "{m:?}");
        assert!((m.mean_yaw_rate - om).abs() < 0.01, "{m:?}");
        assert!((m.mean_speed - v).abs() < 1e-9);
        assert!((m.yaw_p2p - 0.1).abs() < 2e-3, "{m:?}");
    }

    #[test]
    fn drifting_speed_is_not_settled() {
        // Speed creeping up by 0.5 % per cycle never settles to 1 %.
        let f = 1.0;
        let samples: Vec<Sample> = (0..=3000)
            .map(|k| {
                let t = k as f64 * 0.01;
                let v = 0.1 * (1.005f64).powf(t);
                sample(t, [0.0; 6], [v, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, [0.0; 3])
            })
            .collect();
        let m = settled(&samples, f).unwrap();
        assert_eq!(m.steady_from, None, "{m:?}");
        assert!((m.window.1 - m.window.0 - UNSETTLED_CYCLES as f64).abs() < 1e-9);
    }

    #[test]
    fn slow_drift_at_high_frequency_is_not_settled() {
        // 0.1 % per cycle at 2 Hz: ten cycles stay within 1 %, but only 5 s.
        let f = 2.0;
        let speed = |t: f64| 0.1 * (1.0f64 - 0.002 * t);
        let samples: Vec<Sample> = (0..=6000)
            .map(|k| {
                let t = k as f64 * 0.01;
                sample(
                    t,
                    [0.0; 6],
                    [speed(t), 0.0, 0.0, 0.0, 0.0, 0.0],
                    0.0,
                    [0.0; 3],
                )
            })
            .collect();
        let m = settled(&samples, f).unwrap();
        assert_eq!(m.steady_from, None, "{m:?}");
        // The same record holding still is settled over all of it.
        let still: Vec<Sample> = samples
            .iter()
            .map(|s| sample(s.t, [0.0; 6], [0.1, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, [0.0; 3]))
            .collect();
        let m = settled(&still, f).unwrap();
        assert!(m.steady_from.is_some_and(|t| t.abs() < 1e-9), "{m:?}");
    }

    #[test]
    fn refuses_what_it_cannot_measure() {
        let s = straight(0.1, 0.0, 0.0, 0.0, 1.0, 0.5);
        assert!(settled(&s, 1.0).unwrap_err().contains("shorter than one"));
        assert!(settled(&s, 0.0).is_err());
        assert!(settled(&s, f64::NAN).is_err());
        assert!(settled(&[], 1.0).is_err());
        let mut s = straight(0.1, 0.0, 0.0, 0.0, 1.0, 3.0);
        s[50].y[6] = f64::NAN;
        assert!(settled(&s, 1.0).is_err());
    }
}
