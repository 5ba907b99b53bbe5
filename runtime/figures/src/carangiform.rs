//! `carangiform`: the third robot, the multi-link carangiform fish (its own
//! built-in scenarios): the paths of its forward and turning waves, and its
//! steady speed against the frequency of the wave.

use boxfish_studies::measure;
use boxfish_studies::scenario::Scenario;
use plotters::prelude::SeriesLabelPosition;

use crate::kit::{BLUE_, Figure, Line, Marker, ORANGE_, Panel, Series};
use crate::run::{RunData, aoa_text, pts, simulate_scenario};

/// Frequencies of the multi-link fish's speed curve, Hz.
pub const CARANGIFORM_FREQUENCIES: [f64; 6] = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
/// Length of the multi-link fish's runs, s (its speed settles within ~30 s).
pub const CARANGIFORM_DURATION: f64 = 120.0;

/// The third robot, the multi-link carangiform fish (its own built-in
/// scenarios): the paths of its forward and turning waves, and its steady
/// speed against the frequency of the wave.
pub fn carangiform_figure(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let run_of = |name: &str, f: Option<f64>| -> Result<(Scenario, RunData), String> {
        let mut sc = boxfish_studies::catalog::builtin("carangiform", name)?
            .ok_or_else(|| format!("the carangiform has no built-in `{name}`"))?;
        sc.set("duration", &format!("{CARANGIFORM_DURATION}"))
            .map_err(|e| e.to_string())?;
        if let Some(f) = f {
            sc.set("f", &format!("{f}")).map_err(|e| e.to_string())?;
        }
        let run = simulate_scenario(&sc);
        if let Some((t, why)) = &run.failed {
            return Err(format!(
                "the carangiform `{name}` run failed at {t} s: {why}"
            ));
        }
        Ok((sc, run))
    };
    let _ = writeln!(
        summary,
        "## The multi-link carangiform fish (model `carangiform`), {CARANGIFORM_DURATION:.0} s runs"
    );
    let mut paths = Vec::new();
    for (name, color) in [("forward", BLUE_), ("turning", ORANGE_)] {
        let (sc, run) = run_of(name, None)?;
        let m = measure::settled(&run.samples, measure::beat_frequency(&sc.gait))?;
        let _ = writeln!(
            summary,
            "{name} ({}): speed {:.4} m/s ({} BL/s), turning radius {}, yaw p2p {:.2} deg, caudal AoA {} deg, steady from {}",
            sc.description,
            m.mean_speed,
            m.mean_speed_bl.map_or("-".into(), |v| format!("{v:.3}")),
            m.turning_radius
                .map_or("none".into(), |r| format!("{r:.3} m")),
            m.yaw_p2p.to_degrees(),
            aoa_text(&m),
            m.steady_from
                .map_or("never".into(), |t| format!("{t:.1} s"))
        );
        let label = match m.turning_radius {
            Some(r) => format!("{name}: R = {r:.2} m"),
            None => format!("{name}: {:.3} m/s", m.mean_speed),
        };
        paths.push(Series::line(
            label,
            pts(&run.samples, 10, |x| {
                (measure::position(x)[0], measure::position(x)[1])
            }),
            color,
        ));
    }
    let mut speeds = Vec::new();
    let _ = writeln!(summary, "forward wave, steady speed against frequency:");
    for f in CARANGIFORM_FREQUENCIES {
        let (_, run) = run_of("forward", Some(f))?;
        let m = measure::settled(&run.samples, f)?;
        let _ = writeln!(
            summary,
            "  f = {f} Hz: {:.4} m/s ({} BL/s){}",
            m.mean_speed,
            m.mean_speed_bl.map_or("-".into(), |v| format!("{v:.3}")),
            if m.steady_from.is_none() {
                ", not settled"
            } else {
                ""
            }
        );
        speeds.push((f, m.mean_speed));
    }
    let mut panels = Vec::new();
    for (series, title) in paths.into_iter().zip([
        "(a) path of the head, forward wave",
        "(b) path of the head, turning wave",
    ]) {
        let mut p = Panel::new(title, "X (m)", "Y (m)", vec![series])
            .legend(SeriesLabelPosition::UpperLeft);
        p.equal_aspect = true;
        panels.push(p);
    }
    let speed_panel = Panel::new(
        "(c) steady speed of the forward wave",
        "f (Hz)",
        "speed (m/s)",
        vec![
            Series::line("K = 10/20/30 deg, lags 0/60/120 deg", speeds, BLUE_)
                .with(Line::Solid, Marker::Dot),
        ],
    )
    .legend(SeriesLabelPosition::UpperLeft);
    Ok(Figure {
        name: "carangiform",
        title: "The multi-link carangiform fish (third robot)".into(),
        notes: vec![
            "quasi-steady plate on each of the three tail links, body drag on the head; 0.1 m/s initial speed".into(),
        ],
        grid: (1, 3),
        size: (1800, 600),
        panels: panels.into_iter().chain([speed_panel]).collect(),
    })
}
