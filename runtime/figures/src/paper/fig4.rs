//! Fig. 4, `fig4_forward`: the forward gait (built-in `forward`, f = 1 Hz,
//! K_T = 20 deg): (a) X-Y path, (b) v_x, (c) yaw, (d) F_X, (e) F_Y, (f)
//! tail AoA, with the numbers quoted in docs/paper-comparison.md.

use boxfish_sim::simulate::Sample;
use boxfish_studies::sweep::SWEEP_DURATION;
use boxfish_studies::{analysis, measure};

use crate::kit::{BLUE_, Figure, Panel, Series};
use crate::run::{aoa_text, pts, simulate_scenario, tail_alpha_deg, within};
use crate::variant::{Variant, scenario};

pub fn fig4(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let sc = scenario("forward", Variant::QuasiSteady, &[])?;
    let run = simulate_scenario(&sc);
    if let Some((t, why)) = run.failed {
        return Err(format!("the forward run failed at {t} s: {why}"));
    }
    let s = &run.samples;
    let paper = simulate_scenario(&scenario("forward", Variant::Paper, &[])?);
    let paper_fail = paper.failed.as_ref().map(|(t, _)| *t);
    let long = simulate_scenario(&scenario(
        "forward",
        Variant::QuasiSteady,
        &[("duration", format!("{SWEEP_DURATION}"))],
    )?);
    let m = measure::settled(&long.samples, 1.0)?;
    let steady_p2p = |f: &dyn Fn(&Sample) -> f64| {
        let t: Vec<f64> = long.samples.iter().map(|x| x.t).collect();
        let y: Vec<f64> = long.samples.iter().map(f).collect();
        analysis::peak_to_peak(&t, &y, 1.0, 10).unwrap_or(f64::NAN)
    };
    let ripple = (
        steady_p2p(&|x| measure::position_rate(x)[0]),
        steady_p2p(&|x| measure::total_force(x)[0]),
        steady_p2p(&|x| measure::total_force(x)[1]),
    );
    let last = s.last().ok_or("empty forward run")?;
    let _ = writeln!(
        summary,
        "## Fig. 4: forward gait (f = 1 Hz, K_T = 20 deg, quasi-steady law)"
    );
    let _ = writeln!(
        summary,
        "after {:.0} s: X = {:.3} m, Y = {:.4} m, path heading atan2(Y, X) = {:.3} deg, yaw psi = {:.2} deg",
        last.t,
        measure::position(last)[0],
        measure::position(last)[1],
        measure::position(last)[1]
            .atan2(measure::position(last)[0])
            .to_degrees(),
        measure::heading(last).to_degrees()
    );
    let psi_mean_10_20 = analysis::cycle_mean(
        &s.iter().map(|x| x.t).collect::<Vec<_>>(),
        &s.iter().map(measure::heading).collect::<Vec<_>>(),
        1.0,
        10,
    )
    .unwrap_or(f64::NAN);
    let w = within(s, 10.0, 20.0);
    let rng = |f: &dyn Fn(&Sample) -> f64| {
        analysis::range(&w.iter().map(f).collect::<Vec<_>>()).unwrap_or((f64::NAN, f64::NAN))
    };
    let vx = rng(&|x| measure::position_rate(x)[0]);
    let fx = rng(&|x| measure::total_force(x)[0]);
    let fy = rng(&|x| measure::total_force(x)[1]);
    let _ = writeln!(
        summary,
        "cycle-mean yaw over 10-20 s = {:.2} deg",
        psi_mean_10_20.to_degrees()
    );
    let _ = writeln!(
        summary,
        "10-20 s: v_x in [{:.4}, {:.4}] m/s, F_X in [{:.3}, {:.3}] N, F_Y in [{:.3}, {:.3}] N",
        vx.0, vx.1, fx.0, fx.1, fy.0, fy.1
    );
    let _ = writeln!(
        summary,
        "steady ({:.0} s run): speed {:.4} m/s ({:.3} BL/s), yaw p2p {:.2} deg, sway {:.2} mm, tail AoA {} deg, mean fin thrust {:.4} N, steady from {}",
        SWEEP_DURATION,
        m.mean_speed,
        m.mean_speed / super::body_length(),
        m.yaw_p2p.to_degrees(),
        1e3 * m.sway,
        aoa_text(&m),
        m.mean_thrust,
        m.steady_from
            .map_or("never".into(), |t| format!("{t:.1} s"))
    );
    let _ = writeln!(
        summary,
        "steady ripple over the last 10 cycles: v_x p2p {:.4} m/s, F_X p2p {:.4} N, F_Y p2p {:.4} N",
        ripple.0, ripple.1, ripple.2
    );
    let _ = writeln!(
        summary,
        "paper law, same gait: {}",
        paper
            .failed
            .as_ref()
            .map_or("ran".to_string(), |(t, why)| format!(
                "diverges at t = {t:.3} s ({why})"
            ))
    );
    // The same gait under the paper's law with the body inertia x10, where
    // that law runs: its heading after the start.
    let p10 = simulate_scenario(&scenario("forward", Variant::PaperInertia10, &[])?);
    if let (None, Some(l)) = (&p10.failed, p10.samples.last()) {
        let t: Vec<f64> = p10.samples.iter().map(|x| x.t).collect();
        let psi: Vec<f64> = p10.samples.iter().map(measure::heading).collect();
        let mean = analysis::cycle_mean(&t, &psi, 1.0, 10).unwrap_or(f64::NAN);
        let _ = writeln!(
            summary,
            "{}, same gait, after {:.0} s: X = {:.3} m, Y = {:.4} m, path heading {:.3} deg, cycle-mean yaw over 10-20 s {:.2} deg\n",
            Variant::PaperInertia10.label(),
            l.t,
            measure::position(l)[0],
            measure::position(l)[1],
            measure::position(l)[1]
                .atan2(measure::position(l)[0])
                .to_degrees(),
            mean.to_degrees()
        );
    }
    let ts = within(s, 0.0, 10.0);
    let traj = Panel::new(
        "(a) trajectory (0-20 s)",
        "X (m)",
        "Y (mm)",
        vec![Series::line(
            "path of the C.M.",
            pts(s, 2, |x| {
                (measure::position(x)[0], 1e3 * measure::position(x)[1])
            }),
            BLUE_,
        )],
    );
    let series = |f: fn(&Sample) -> f64| vec![Series::line("", pts(ts, 1, |x| (x.t, f(x))), BLUE_)];
    let panels = vec![
        traj,
        Panel::new(
            "(b) velocity v_x",
            "t (s)",
            "v_x = dX/dt (m/s)",
            series(|x| measure::position_rate(x)[0]),
        ),
        Panel::new(
            "(c) yaw angle",
            "t (s)",
            "yaw psi (deg)",
            series(|x| measure::heading(x).to_degrees()),
        ),
        Panel::new(
            "(d) force F_X (= Q_X)",
            "t (s)",
            "F_X (N)",
            series(|x| measure::total_force(x)[0]),
        ),
        Panel::new(
            "(e) force F_Y (= Q_Y)",
            "t (s)",
            "F_Y (N)",
            series(|x| measure::total_force(x)[1]),
        ),
        Panel::new(
            "(f) tail angle of attack",
            "t (s)",
            "alpha_T (deg)",
            series(tail_alpha_deg),
        ),
    ];
    Ok(Figure {
        name: "fig4_forward",
        title: "Fig. 4 - forward swimming, f = 1 Hz, K_T = 20 deg, start at 0.1 m/s (quasi-steady fin law)".into(),
        notes: vec![
            "F_X, F_Y: all hydrodynamic forces (three fins and body drag) in earth axes. Time series show the first 10 s.".into(),
            format!(
                "The paper's fin law as printed diverges on this gait at t = {} s (yaw rate running away): see paper_law.png.",
                paper_fail.map_or("-".into(), |t| format!("{t:.2}"))
            ),
        ],
        grid: (2, 3),
        size: (1650, 1000),
        panels,
    })
}
