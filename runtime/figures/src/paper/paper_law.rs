//! `paper_law`: where the paper's fin law as printed (eqs. 6-10) fails
//! beside the default law: the yaw rate running away in the first second,
//! and starts from rest under both laws.

use boxfish_studies::measure;
use plotters::prelude::SeriesLabelPosition;

use crate::kit::{BLUE_, Figure, GREEN_, Line, Marker, PURPLE_, Panel, RED_, Series};
use crate::run::{pts, simulate_scenario};
use crate::variant::{Variant, scenario};

pub fn paper_law_figure(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let _ = writeln!(summary, "## The paper's fin law as printed");
    let mut rate = Vec::new();
    for (base, variant, color, line) in [
        ("forward", Variant::Paper, RED_, Line::Solid),
        ("turning", Variant::Paper, PURPLE_, Line::Solid),
        ("forward", Variant::QuasiSteady, BLUE_, Line::Dashed),
        ("turning", Variant::QuasiSteady, GREEN_, Line::Dashed),
    ] {
        let run = simulate_scenario(&scenario(base, variant, &[("duration", "1.0".into())])?);
        let end = match &run.failed {
            Some((t, why)) => {
                let last = run.samples.last().map_or(f64::NAN, measure::heading_rate);
                let _ = writeln!(
                    summary,
                    "{base}, {}: fails at t = {t:.3} s ({why}); last yaw rate sampled {last:.2} rad/s",
                    variant.label()
                );
                format!(", fails at {t:.2} s")
            }
            None => {
                let m = run
                    .samples
                    .iter()
                    .map(|s| measure::heading_rate(s).abs())
                    .fold(0.0, f64::max);
                let _ = writeln!(
                    summary,
                    "{base}, {}: runs; |yaw rate| <= {m:.3} rad/s over the first second",
                    variant.label()
                );
                String::new()
            }
        };
        rate.push(
            Series::line(
                format!("{base}, {}{end}", variant.label()),
                pts(&run.samples, 1, |s| (s.t, measure::heading_rate(s))),
                color,
            )
            .with(line, Marker::None),
        );
    }
    let mut rest = Vec::new();
    for (variant, color, line) in [
        (Variant::QuasiSteady, BLUE_, Line::Solid),
        (Variant::Paper, RED_, Line::Dashed),
    ] {
        let run = simulate_scenario(&scenario(
            "forward",
            variant,
            &[("Xd0", "0".into()), ("duration", "120".into())],
        )?);
        let last = run.samples.last().ok_or("empty run")?;
        let _ = writeln!(
            summary,
            "forward from rest (Xd0 = 0), {}: {}X = {:.4} m, Xd = {:.4} m/s at t = {:.0} s",
            variant.label(),
            run.failed
                .as_ref()
                .map_or(String::new(), |(t, w)| format!("fails at {t:.3} s ({w}); ")),
            measure::position(last)[0],
            measure::position_rate(last)[0],
            last.t
        );
        rest.push(
            Series::line(
                variant.label(),
                pts(&run.samples, 5, |s| {
                    (s.t, 1e3 * measure::position_rate(s)[0])
                }),
                color,
            )
            .with(line, Marker::None),
        );
    }
    let _ = writeln!(summary);
    let a = Panel::new(
        "(a) yaw rate in the first second, start at 0.1 m/s",
        "t (s)",
        "yaw rate dpsi/dt (rad/s)",
        rate,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    let b = Panel::new(
        "(b) forward gait started from rest (Xd0 = 0)",
        "t (s)",
        "v_x = dX/dt (mm/s)",
        rest,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    Ok(Figure {
        name: "paper_law",
        title: "Where the paper's fin law (eqs. 6-10 as printed) fails, beside the default quasi-steady law".into(),
        notes: vec![
            "(a) Forward: f = 1 Hz, K_T = 20 deg; turning: f = 1.2 Hz, X_T = 20 deg. Under the paper's law nothing damps the yaw and the solver's step collapses.".into(),
            "(b) From rest the paper's law gives no net thrust (AoA 90 deg at zero speed): the robot creeps backwards. The default law starts slowly.".into(),
        ],
        grid: (1, 2),
        size: (1700, 720),
        panels: vec![a, b],
    })
}
