//! Fig. 5, `fig5_turning`: the turning gait (built-in `turning`): (a) path
//! and fitted circle, (b) body-frame lateral force F_yb, (c) tail AoA.

use boxfish_studies::{analysis, measure};
use plotters::prelude::SeriesLabelPosition;

use crate::kit::{BLACK_, BLUE_, Figure, GREY_, Line, Marker, ORANGE_, Panel, Series};
use crate::run::{aoa_text, pts, simulate_scenario, tail_alpha_deg, within};
use crate::variant::{Variant, scenario};

/// Length of the turning run of Fig. 5, s: long enough for a full circle.
pub const FIG5_DURATION: f64 = 260.0;

pub fn fig5(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let dur = ("duration", format!("{FIG5_DURATION}"));
    let qs = simulate_scenario(&scenario(
        "turning",
        Variant::QuasiSteady,
        std::slice::from_ref(&dur),
    )?);
    let p10 = simulate_scenario(&scenario(
        "turning",
        Variant::PaperInertia10,
        std::slice::from_ref(&dur),
    )?);
    let paper = simulate_scenario(&scenario(
        "turning",
        Variant::Paper,
        std::slice::from_ref(&dur),
    )?);
    let _ = writeln!(
        summary,
        "## Fig. 5: turning gait (f = 1.2 Hz, K_T = 20 deg, X_T = 20 deg), {FIG5_DURATION:.0} s"
    );
    let mut panels = Vec::new();
    for (row, (run, variant, color)) in [
        (&qs, Variant::QuasiSteady, BLUE_),
        (&p10, Variant::PaperInertia10, ORANGE_),
    ]
    .into_iter()
    .enumerate()
    {
        if let Some((t, why)) = &run.failed {
            return Err(format!(
                "the turning run under the {} failed at {t} s: {why}",
                variant.label()
            ));
        }
        let m = measure::settled(&run.samples, 1.2)?;
        let _ = writeln!(
            summary,
            "{}: turning radius {} (fit rms residual {}), speed {:.4} m/s, mean yaw rate {:.4} rad/s (V/|r| = {:.3} m), yaw p2p (detrended) {:.2} deg, tail AoA {} deg, steady from {}",
            variant.label(),
            m.turning_radius
                .map_or("none".into(), |r| format!("{r:.3} m")),
            m.circle
                .map_or("-".into(), |c| format!("{:.4} m", c.rms_residual)),
            m.mean_speed,
            m.mean_yaw_rate,
            m.mean_speed / m.mean_yaw_rate.abs(),
            m.yaw_p2p.to_degrees(),
            aoa_text(&m),
            m.steady_from
                .map_or("never".into(), |t| format!("{t:.1} s"))
        );
        let s = &run.samples;
        let mut traj = vec![Series::line(
            "path of the C.M.",
            pts(s, 10, |x| {
                (measure::position(x)[0], measure::position(x)[1])
            }),
            color,
        )];
        let title = match m.circle {
            Some(c) => {
                let circle: Vec<(f64, f64)> = (0..=180)
                    .map(|k| {
                        let a = (2.0 * k as f64).to_radians();
                        (
                            c.center.0 + c.radius * a.cos(),
                            c.center.1 + c.radius * a.sin(),
                        )
                    })
                    .collect();
                traj.push(
                    Series::line(
                        format!("fitted circle, R = {:.2} m", c.radius),
                        circle,
                        BLACK_,
                    )
                    .with(Line::Dotted, Marker::None),
                );
                format!(
                    "({}) path, {}: R = {:.2} m",
                    ["a", "d"][row],
                    variant.label(),
                    c.radius
                )
            }
            None => format!(
                "({}) path, {}: not a circle",
                ["a", "d"][row],
                variant.label()
            ),
        };
        let mut a =
            Panel::new(title, "X (m)", "Y (m)", traj).legend(SeriesLabelPosition::MiddleMiddle);
        a.equal_aspect = true;
        let w = within(s, 20.0, 30.0);
        let f_yb: Vec<f64> = w
            .iter()
            .map(|x| measure::to_body(x, measure::total_force(x))[1])
            .collect();
        let f_fin: Vec<f64> = w.iter().map(|x| measure::fin_force_body(x)[1]).collect();
        let tw: Vec<f64> = w.iter().map(|x| x.t).collect();
        let mean = analysis::cycle_mean(&tw, &f_yb, 1.0 / 1.2, 12).unwrap_or(f64::NAN);
        let mean_fin = analysis::cycle_mean(&tw, &f_fin, 1.0 / 1.2, 12).unwrap_or(f64::NAN);
        let r = analysis::range(&f_yb).unwrap_or((f64::NAN, f64::NAN));
        let al = analysis::range(&w.iter().map(tail_alpha_deg).collect::<Vec<_>>())
            .unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            summary,
            "  20-30 s: F_yb in [{:.3}, {:.3}] N, cycle mean {:.4} N (fins alone {:.4} N); tail AoA in [{:.1}, {:.1}] deg",
            r.0, r.1, mean, mean_fin, al.0, al.1
        );
        let zero = Series::line("", vec![(20.0, 0.0), (30.0, 0.0)], GREY_)
            .with(Line::Dotted, Marker::None);
        let fy = Series::line("", tw.iter().copied().zip(f_yb).collect(), color);
        let al_s = Series::line("", pts(w, 1, |x| (x.t, tail_alpha_deg(x))), color);
        panels.push(a);
        panels.push(Panel::new(
            format!(
                "({}) lateral force F_yb, {}",
                ["b", "e"][row],
                variant.label()
            ),
            "t (s)",
            "F_yb (N)",
            vec![zero, fy],
        ));
        let zero = Series::line("", vec![(20.0, 0.0), (30.0, 0.0)], GREY_)
            .with(Line::Dotted, Marker::None);
        panels.push(Panel::new(
            format!(
                "({}) tail angle of attack, {}",
                ["c", "f"][row],
                variant.label()
            ),
            "t (s)",
            "alpha_T (deg)",
            vec![zero, al_s],
        ));
    }
    let paper_fail = paper.failed.as_ref().map(|(t, _)| *t);
    let _ = writeln!(
        summary,
        "paper law with the default (1e-5 kg m^2) inertia: {}\n",
        paper
            .failed
            .as_ref()
            .map_or("ran".to_string(), |(t, why)| format!(
                "diverges at t = {t:.3} s ({why})"
            ))
    );
    Ok(Figure {
        name: "fig5_turning",
        title: "Fig. 5 - turning, f = 1.2 Hz, K_T = 20 deg, tail offset X_T = 20 deg, start at 0.1 m/s (the paper: radius about 0.6 m)".into(),
        notes: vec![
            "Top: default quasi-steady law. Bottom: the paper's law with the body inertia read as 1e-4 kg m^2 (x10); with the default 1e-5 kg m^2 reading".into(),
            format!(
                "it diverges at t = {} s. F_yb: y_b (starboard) component of all hydrodynamic forces, R^T F; (b, c, e, f) show 10 s of steady turning.",
                paper_fail.map_or("-".into(), |t| format!("{t:.2}"))
            ),
            "Earth Z points down, so this X-Y view (Y up the page) is from below: seen from above, the robot turns to its left (port), as the tail offset asks.".into(),
        ],
        grid: (2, 3),
        size: (1800, 1180),
        panels,
    })
}
