//! The anguilliform robot (model `anguilliform`, the eel): a snapshot of its
//! body wave over one beat, and its steady speed against the wave's
//! frequency and against its wavelength (waves on the body).

use std::fmt::Write;

use rayon::prelude::*;

use boxfish_studies::measure;
use boxfish_studies::scenario::Scenario;
use plotters::prelude::{RGBColor, SeriesLabelPosition};

use crate::kit::{BLUE_, Figure, GREEN_, Line, Marker, ORANGE_, Panel, RED_, Series};
use crate::run::{RunData, simulate_scenario};

/// Frequencies of the speed curve, Hz (one wave on the body).
pub const ANGUILLIFORM_FREQUENCIES: [f64; 4] = [0.5, 1.0, 1.5, 2.0];
/// Waves on the body of the wavelength curve (f = 1 Hz).
pub const ANGUILLIFORM_WAVES: [f64; 5] = [0.5, 0.75, 1.0, 1.25, 1.5];
/// Length of each run, s (the speed settles within about 10 s).
pub const ANGUILLIFORM_DURATION: f64 = 40.0;
/// When the body-wave snapshot starts, s (after the start-up).
const SNAPSHOT_FROM: f64 = 30.0;

/// The built-in forward wave at frequency `f` with `waves` wavelengths on
/// the body (the lag between neighbouring joints 360 deg * waves / joints).
fn wave(f: f64, waves: f64) -> Result<Scenario, String> {
    let mut sc = boxfish_studies::catalog::builtin("anguilliform", "forward")?
        .ok_or("the anguilliform robot has no built-in `forward`")?;
    sc.set("duration", &format!("{ANGUILLIFORM_DURATION}"))
        .map_err(|e| e.to_string())?;
    sc.set("f", &format!("{f}")).map_err(|e| e.to_string())?;
    let joints = sc.gait.lag.len();
    for (k, lag) in sc.gait.lag.iter_mut().enumerate() {
        *lag = (360.0 * waves / joints as f64 * k as f64).to_radians();
    }
    Ok(sc)
}

fn finished(sc: &Scenario, what: &str) -> Result<RunData, String> {
    let run = simulate_scenario(sc);
    match &run.failed {
        Some((t, why)) => Err(format!(
            "the anguilliform {what} run failed at {t} s: {why}"
        )),
        None => Ok(run),
    }
}

/// The figure, and its numbers in `summary`.
pub fn anguilliform_figure(summary: &mut String) -> Result<Figure, String> {
    let _ = writeln!(
        summary,
        "## The anguilliform robot (model `anguilliform`), {ANGUILLIFORM_DURATION:.0} s runs"
    );
    // (a) the bodies' centres of mass at eight instants of one beat, each
    // relative to the head's position at that instant.
    let sc = wave(1.0, 1.0)?;
    let run = finished(&sc, "forward")?;
    let info = sc.model.info();
    let cms: Vec<usize> = info
        .bodies
        .iter()
        .map(|b| {
            info.observed_offset(&format!("cm_{b}"))
                .ok_or_else(|| format!("no observed centre of mass of body `{b}`"))
        })
        .collect::<Result<_, _>>()?;
    let colors: [RGBColor; 4] = [BLUE_, ORANGE_, GREEN_, RED_];
    let mut snapshots = Vec::new();
    for (k, color) in colors.into_iter().enumerate() {
        let t = SNAPSHOT_FROM + k as f64 / 4.0;
        let s = run
            .samples
            .iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .ok_or("no samples")?;
        let head = (s.observed[cms[0]], s.observed[cms[0] + 1]);
        let line: Vec<(f64, f64)> = cms
            .iter()
            .map(|&at| (s.observed[at] - head.0, s.observed[at + 1] - head.1))
            .collect();
        snapshots.push(
            Series::line(format!("t = T0 + {k}/4 beat"), line, color)
                .with(Line::Solid, Marker::Dot),
        );
    }
    let m = measure::settled(&run.samples, 1.0)?;
    let _ = writeln!(
        summary,
        "forward ({}): speed {:.4} m/s ({} BL/s), yaw p2p {:.2} deg, steady from {}",
        sc.description,
        m.mean_speed,
        m.mean_speed_bl.map_or("-".into(), |v| format!("{v:.3}")),
        m.yaw_p2p.to_degrees(),
        m.steady_from
            .map_or("never".into(), |t| format!("{t:.1} s"))
    );
    // (b) and (c): the steady speed of each wave, the runs in parallel.
    let cases: Vec<(f64, f64)> = ANGUILLIFORM_FREQUENCIES
        .iter()
        .map(|&f| (f, 1.0))
        .chain(ANGUILLIFORM_WAVES.iter().map(|&w| (1.0, w)))
        .collect();
    let speeds: Vec<(f64, f64, f64, bool)> = cases
        .par_iter()
        .map(|&(f, w)| {
            let sc = wave(f, w)?;
            let run = finished(&sc, &format!("f = {f} Hz, {w} waves"))?;
            let m = measure::settled(&run.samples, f)?;
            Ok((f, w, m.mean_speed, m.steady_from.is_some()))
        })
        .collect::<Result<_, String>>()?;
    let note = |settled: bool| if settled { "" } else { ", not settled" };
    let _ = writeln!(
        summary,
        "steady speed against frequency (one wave on the body):"
    );
    for (f, _, v, settled) in &speeds[..ANGUILLIFORM_FREQUENCIES.len()] {
        let _ = writeln!(summary, "  f = {f} Hz: {v:.4} m/s{}", note(*settled));
    }
    let _ = writeln!(
        summary,
        "steady speed against waves on the body (f = 1 Hz):"
    );
    for (_, w, v, settled) in &speeds[ANGUILLIFORM_FREQUENCIES.len()..] {
        let _ = writeln!(summary, "  {w} waves: {v:.4} m/s{}", note(*settled));
    }
    let by_f: Vec<(f64, f64)> = speeds[..ANGUILLIFORM_FREQUENCIES.len()]
        .iter()
        .map(|(f, _, v, _)| (*f, *v))
        .collect();
    let by_w: Vec<(f64, f64)> = speeds[ANGUILLIFORM_FREQUENCIES.len()..]
        .iter()
        .map(|(_, w, v, _)| (*w, *v))
        .collect();
    let mut body = Panel::new(
        "(a) body wave over one beat, head at the origin",
        "X - X_head (m)",
        "Y - Y_head (m)",
        snapshots,
    )
    .legend(SeriesLabelPosition::LowerLeft);
    body.equal_aspect = true;
    let f_panel = Panel::new(
        "(b) steady speed against frequency",
        "f (Hz)",
        "speed (m/s)",
        vec![Series::line("one wave on the body", by_f, BLUE_).with(Line::Solid, Marker::Dot)],
    )
    .legend(SeriesLabelPosition::UpperLeft);
    let w_panel = Panel::new(
        "(c) steady speed against wavelength",
        "waves on the body",
        "speed (m/s)",
        vec![Series::line("f = 1 Hz", by_w, ORANGE_).with(Line::Solid, Marker::Dot)],
    )
    .legend(SeriesLabelPosition::UpperRight);
    Ok(Figure {
        name: "anguilliform",
        title: "The anguilliform robot (eel): body wave and speed".into(),
        notes: vec![
            "quasi-steady plate on each of the nine links, body drag on the head; amplitude 10 to 30 deg head to tail; 0.1 m/s initial speed".into(),
        ],
        grid: (1, 3),
        size: (1800, 600),
        panels: vec![body, f_panel, w_panel],
    })
}
