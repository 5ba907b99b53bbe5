//! Fig. 7, `fig7_yaw_accel`: yaw and body-frame accelerations a_x, a_y at
//! 1 to 3 Hz over a few seconds of steady swimming, offset like the
//! paper's Fig. 7.

use boxfish_sim::simulate::Sample;
use boxfish_studies::{analysis, measure};
use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;

use crate::kit::{Figure, PALETTE, Panel, Series, data_range};
use crate::run::{simulate_scenario, within};
use crate::variant::{Variant, scenario};

/// Frequencies of Fig. 7, Hz, and the yaw offsets the paper's caption gives, deg.
pub const FIG7_FREQUENCIES: [f64; 5] = [1.0, 1.5, 2.0, 2.5, 3.0];
pub const FIG7_YAW_OFFSETS: [f64; 5] = [0.0, 40.0, 60.0, 80.0, 100.0];
/// Length of the runs of Fig. 7, s, and the steady window shown at their end.
pub const FIG7_DURATION: f64 = 60.0;
pub const FIG7_WINDOW: f64 = 3.0;

pub fn fig7(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let runs: Vec<Result<(f64, Vec<Sample>), String>> = FIG7_FREQUENCIES
        .par_iter()
        .map(|&f| {
            let sc = scenario(
                "forward",
                Variant::QuasiSteady,
                &[
                    ("f", format!("{f}")),
                    ("duration", format!("{FIG7_DURATION}")),
                ],
            )?;
            let run = simulate_scenario(&sc);
            match run.failed {
                Some((t, why)) => Err(format!("the {f} Hz run failed at {t} s: {why}")),
                None => Ok((
                    f,
                    within(&run.samples, FIG7_DURATION - FIG7_WINDOW, FIG7_DURATION).to_vec(),
                )),
            }
        })
        .collect();
    let runs: Vec<(f64, Vec<Sample>)> = runs.into_iter().collect::<Result<_, _>>()?;
    let _ = writeln!(
        summary,
        "## Fig. 7: yaw and body-frame accelerations, forward gait K_T = 20 deg, {FIG7_WINDOW} s at the end of {FIG7_DURATION} s runs"
    );
    let p2p = |v: &[f64]| analysis::range(v).map_or(f64::NAN, |(a, b)| b - a);
    let mut max_ax: f64 = 0.0;
    let mut max_ay: f64 = 0.0;
    let mut stats = Vec::new();
    for (f, w) in &runs {
        let acc: Vec<[f64; 3]> = w.iter().map(measure::body_acceleration).collect();
        let ax: Vec<f64> = acc.iter().map(|a| a[0]).collect();
        let ay: Vec<f64> = acc.iter().map(|a| a[1]).collect();
        let psi: Vec<f64> = w.iter().map(|s| measure::heading(s).to_degrees()).collect();
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
        let _ = writeln!(
            summary,
            "{f} Hz: yaw p2p {:.2} deg; a_x p2p {:.4} m/s^2 (rms {:.4}); a_y p2p {:.4} m/s^2 (rms {:.4}); |a_y|/|a_x| (p2p) = {:.2}",
            p2p(&psi),
            p2p(&ax),
            rms(&ax),
            p2p(&ay),
            rms(&ay),
            p2p(&ay) / p2p(&ax)
        );
        max_ax = max_ax.max(p2p(&ax));
        max_ay = max_ay.max(p2p(&ay));
        stats.push((*f, psi, ax, ay, w.first().map_or(0.0, |s| s.t)));
    }
    let _ = writeln!(summary);
    let nice = |x: f64| {
        let e = 10f64.powf(x.log10().floor());
        [1.0, 2.0, 2.5, 5.0, 10.0]
            .iter()
            .map(|m| m * e)
            .find(|v| *v >= x)
            .unwrap_or(10.0 * e)
    };
    // Offsets in the pattern of the paper's yaw offsets (0, 2, 3, 4, 5 steps).
    // One step for both accelerations, so that (b) and (c) share a scale.
    let step_a = nice(0.55 * max_ax.max(max_ay));
    let pattern = [0.0, 2.0, 3.0, 4.0, 5.0];
    let mut yaw = Vec::new();
    let mut axs = Vec::new();
    let mut ays = Vec::new();
    for (i, (f, psi, ax, ay, t0)) in stats.iter().enumerate() {
        let w = &runs[i].1;
        let t: Vec<f64> = w.iter().map(|s| s.t - t0).collect();
        let c = PALETTE[i];
        let off = |v: &[f64], o: f64| {
            t.iter()
                .copied()
                .zip(v.iter().map(|x| x + o))
                .collect::<Vec<_>>()
        };
        let lab = |o: f64, unit: &str| {
            // Offsets are multiples of a round step: print them short.
            let o = (o * 1e6).round() / 1e6;
            if o == 0.0 {
                format!("{f} Hz")
            } else {
                format!("{f} Hz (+{o} {unit})")
            }
        };
        yaw.push(Series::line(
            lab(FIG7_YAW_OFFSETS[i], "deg"),
            off(psi, FIG7_YAW_OFFSETS[i]),
            c,
        ));
        let oax = pattern[i] * step_a;
        let oay = pattern[i] * step_a;
        axs.push(Series::line(lab(oax, "m/s^2"), off(ax, oax), c));
        ays.push(Series::line(lab(oay, "m/s^2"), off(ay, oay), c));
    }
    let mut panels = vec![
        Panel::new("(a) yaw angle", "t (s)", "yaw psi + offset (deg)", yaw)
            .legend(SeriesLabelPosition::UpperRight),
        Panel::new(
            "(b) acceleration along x_b",
            "t (s)",
            "a_x + offset (m/s^2)",
            axs,
        )
        .legend(SeriesLabelPosition::UpperRight),
        Panel::new(
            "(c) acceleration along y_b",
            "t (s)",
            "a_y + offset (m/s^2)",
            ays,
        )
        .legend(SeriesLabelPosition::UpperRight),
    ];
    let acc_range = {
        let (a0, a1) = data_range(&panels[1].series, |q| q.1);
        let (b0, b1) = data_range(&panels[2].series, |q| q.1);
        (a0.min(b0), a1.max(b1))
    };
    for (i, p) in panels.iter_mut().enumerate() {
        let (lo, hi) = if i == 0 {
            data_range(&p.series, |q| q.1)
        } else {
            acc_range
        };
        // Room above for the legend.
        p.y_range = Some((lo, hi + 0.45 * (hi - lo)));
        p.x_range = Some((0.0, FIG7_WINDOW));
    }
    Ok(Figure {
        name: "fig7_yaw_accel",
        title: "Fig. 7 - yaw and body-frame accelerations in steady forward swimming, K_T = 20 deg (quasi-steady law)".into(),
        notes: vec![format!(
            "The last {FIG7_WINDOW} s of {FIG7_DURATION} s runs; t counts from the window start. a = R^T [Xdd, Ydd, Zdd] (the C.M.'s acceleration in body axes); (b) and (c) share one scale. Offsets as in the legends."
        )],
        grid: (1, 3),
        size: (1800, 720),
        panels,
    })
}
