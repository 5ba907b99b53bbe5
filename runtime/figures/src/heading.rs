//! `STEM.heading`: a closed-loop run's heading against time with its
//! set-point, and the controller's output (`boxfish simulate` of a
//! scenario with a `[controller]`).

use std::path::{Path, PathBuf};

use boxfish_sim::simulate::Sample;
use boxfish_studies::measure;
use plotters::prelude::SeriesLabelPosition;

use crate::kit::{
    BLUE_, Figure, GREEN_, GREY_, Line, Marker, ORANGE_, Panel, RED_, Series, register_font,
    render_at,
};
use crate::run::pts;

/// The heading of a closed-loop run against time with its set-point
/// (above), and the controller's output (below), as `STEM.png` and
/// `STEM.svg`.
pub fn heading_figure(
    stem: &Path,
    model: &boxfish_sim::robot::Robot,
    samples: &[Sample],
    controller: &boxfish_studies::control::HeadingController,
    beat_hz: f64,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let step = (samples.len() / 4000).max(1);
    let heading = pts(samples, step, |s| (s.t, measure::heading(s).to_degrees()));
    let mean: Vec<(f64, f64)> = measure::cycle_mean_heading(samples, beat_hz)
        .into_iter()
        .step_by(step)
        .map(|(t, p)| (t, p.to_degrees()))
        .collect();
    let log = &controller.log;
    let spec = controller.spec();
    let setpoint: Vec<(f64, f64)> = log
        .iter()
        .filter(|k| k.t >= spec.start - 1e-9)
        .map(|k| (k.t, k.setpoint))
        .collect();
    let band = spec.band;
    let output: Vec<(f64, f64)> = log.iter().map(|k| (k.t, k.output)).collect();
    let short = boxfish_studies::scenario::input_short_names(model);
    let input = short.get(spec.input).cloned().unwrap_or_default();
    let top = Panel::new(
        "Heading",
        "t [s]",
        "psi [deg]",
        vec![
            Series::line("psi", heading, GREY_),
            Series::line("psi, mean of the last beat cycle", mean, BLUE_),
            Series::line("set-point", setpoint.clone(), RED_).with(Line::Dashed, Marker::None),
            Series::line(
                format!("band +-{band} deg"),
                setpoint.iter().map(|&(t, p)| (t, p + band)).collect(),
                ORANGE_,
            )
            .with(Line::Dotted, Marker::None),
            Series::line(
                "",
                setpoint.iter().map(|&(t, p)| (t, p - band)).collect(),
                ORANGE_,
            )
            .with(Line::Dotted, Marker::None),
        ],
    )
    .legend(SeriesLabelPosition::LowerRight);
    let bottom = Panel::new(
        format!("Controller output (added to X_{input})"),
        "t [s]",
        "u [deg]",
        vec![Series::line("u", output, GREEN_)],
    );
    let fig = Figure {
        name: "heading",
        title: "Closed-loop heading control".into(),
        notes: vec![format!(
            "PI law on the heading error, period {} s, |u| <= {} deg, from t = {} s",
            spec.period, spec.limit, spec.start
        )],
        grid: (2, 1),
        size: (1000, 900),
        panels: vec![top, bottom],
    };
    render_at(stem, &fig)
}
