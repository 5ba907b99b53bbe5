//! Fig. 6, `fig6_speed`: the steady mean speed of the forward gait against
//! frequency for K_T = 10, 20, 30 deg, in m/s and body lengths per second,
//! under each [`Variant`]; its points are also `fig6_speed.csv`.

use boxfish_studies::sweep::SWEEP_DURATION;
use boxfish_studies::{Progress, analysis, measure};
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use rayon::prelude::*;

use crate::kit::{Figure, Line, Marker, PALETTE, Panel, Series, data_range};
use crate::progress::progress_bar;
use crate::run::simulate_scenario;
use crate::variant::{Variant, scenario};

/// Frequencies of Fig. 6, Hz.
pub const FIG6_FREQUENCIES: [f64; 11] =
    [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0];
/// Tail amplitudes of Fig. 6, deg.
pub const FIG6_AMPLITUDES: [f64; 3] = [10.0, 20.0, 30.0];

/// One point of Fig. 6.
#[derive(Debug, Clone)]
pub struct SpeedPoint {
    pub variant: Variant,
    pub k_t_deg: f64,
    pub f_hz: f64,
    /// `Ok((m/s, BL/s, steady_from))` or the failure message.
    pub result: Result<(f64, f64, Option<f64>), String>,
}

fn speed_point(variant: Variant, k: f64, f: f64) -> SpeedPoint {
    let result = (|| {
        let sc = scenario(
            "forward",
            variant,
            &[
                ("f", format!("{f}")),
                ("K_T", format!("{k}")),
                ("duration", format!("{SWEEP_DURATION}")),
            ],
        )?;
        let run = simulate_scenario(&sc);
        if let Some((t, why)) = run.failed {
            return Err(format!("diverged at t = {t:.3} s ({why})"));
        }
        let m = measure::settled(&run.samples, f)?;
        Ok((
            m.mean_speed,
            m.mean_speed / super::body_length(),
            m.steady_from,
        ))
    })();
    SpeedPoint {
        variant,
        k_t_deg: k,
        f_hz: f,
        result,
    }
}

/// Every point of Fig. 6, computed in parallel on rayon's current pool.
pub fn fig6_points(progress: &dyn Progress) -> Vec<SpeedPoint> {
    let jobs: Vec<(Variant, f64, f64)> = Variant::ALL
        .iter()
        .flat_map(|&v| {
            FIG6_AMPLITUDES
                .iter()
                .flat_map(move |&k| FIG6_FREQUENCIES.iter().map(move |&f| (v, k, f)))
        })
        .collect();
    let bar = progress_bar(progress, jobs.len() as u64, "fig. 6 runs");
    let out = jobs
        .par_iter()
        .map(|&(v, k, f)| {
            let p = speed_point(v, k, f);
            bar.inc(1);
            p
        })
        .collect();
    bar.finish_and_clear();
    out
}

pub fn fig6(points: &[SpeedPoint], summary: &mut String, csv: &mut String) -> Figure {
    use std::fmt::Write;
    let _ = writeln!(
        csv,
        "variant,K_T_deg,f_hz,mean_speed_m_s,mean_speed_bl_s,steady_from_s,status,error"
    );
    for p in points {
        match &p.result {
            Ok((v, bl, st)) => {
                let _ = writeln!(
                    csv,
                    "{},{},{},{v:.6},{bl:.5},{},ok,",
                    p.variant.name(),
                    p.k_t_deg,
                    p.f_hz,
                    st.map_or(String::new(), |t| format!("{t:.2}"))
                );
            }
            Err(e) => {
                let _ = writeln!(
                    csv,
                    "{},{},{},,,,failed,\"{}\"",
                    p.variant.name(),
                    p.k_t_deg,
                    p.f_hz,
                    e.replace('"', "\"\"")
                );
            }
        }
    }
    let _ = writeln!(
        summary,
        "## Fig. 6: steady mean speed, forward gait, {SWEEP_DURATION:.0} s runs"
    );
    let mut speed = Vec::new();
    let mut bls = Vec::new();
    let mut fails: Vec<(f64, Vec<f64>, RGBColor, f64)> = Vec::new();
    for (vi, variant) in Variant::ALL.iter().enumerate() {
        for (ki, &k) in FIG6_AMPLITUDES.iter().enumerate() {
            let mine: Vec<&SpeedPoint> = points
                .iter()
                .filter(|p| p.variant == *variant && p.k_t_deg == k)
                .collect();
            let ok: Vec<(f64, f64, f64)> = mine
                .iter()
                .filter_map(|p| p.result.as_ref().ok().map(|(v, bl, _)| (p.f_hz, *v, *bl)))
                .collect();
            let failed: Vec<f64> = mine
                .iter()
                .filter(|p| p.result.is_err())
                .map(|p| p.f_hz)
                .collect();
            let unsettled = mine
                .iter()
                .filter(|p| matches!(p.result, Ok((_, _, None))))
                .count();
            let fs: Vec<f64> = ok.iter().map(|q| q.0).collect();
            let vs: Vec<f64> = ok.iter().map(|q| q.1).collect();
            let fit = analysis::linear_fit(&fs, &vs);
            let _ = writeln!(
                summary,
                "{} K_T = {k} deg: {}{}{}{}",
                variant.label(),
                ok.iter()
                    .map(|q| format!("{:.2} Hz {:.4} m/s", q.0, q.1))
                    .collect::<Vec<_>>()
                    .join(", "),
                fit.map_or(String::new(), |(m, b, r2)| {
                    let b = if b.abs() < 5e-5 { 0.0 } else { b };
                    let sign = if b < 0.0 { "-" } else { "+" };
                    format!("; line v = {m:.4} f {sign} {:.4}, r^2 = {r2:.5}", b.abs())
                }),
                if failed.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; diverged at {} Hz",
                        failed
                            .iter()
                            .map(|f| format!("{f}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                },
                if unsettled > 0 {
                    format!("; {unsettled} not settled")
                } else {
                    String::new()
                }
            );
            let color = PALETTE[ki];
            let (line, marker) = match variant {
                Variant::QuasiSteady => (Line::Solid, Marker::Dot),
                Variant::Paper => (Line::Dashed, Marker::Ring),
                Variant::PaperInertia10 => (Line::Dotted, Marker::Dot),
            };
            let label = if vi == 0 {
                format!("K_T = {k} deg, {}", variant.label())
            } else {
                format!("{k} deg, {}", variant.label())
            };
            let label = if ok.is_empty() { String::new() } else { label };
            speed.push(
                Series::line(
                    label.clone(),
                    ok.iter().map(|q| (q.0, q.1)).collect(),
                    color,
                )
                .with(line, marker),
            );
            bls.push(
                Series::line(label, ok.iter().map(|q| (q.0, q.2)).collect(), color)
                    .with(line, marker),
            );
            if *variant == Variant::Paper && !failed.is_empty() {
                // One row of crosses per amplitude, below zero.
                let at = -(ki as f64 + 1.0);
                fails.push((at, failed, color, k));
            }
        }
    }
    let _ = writeln!(summary);
    let mut a = Panel::new(
        "(a) mean forward speed",
        "tail-beat frequency f (Hz)",
        "speed (m/s)",
        speed,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    let mut b = Panel::new(
        format!(
            "(b) the same in body lengths per second (BL = {} m)",
            super::body_length()
        ),
        "tail-beat frequency f (Hz)",
        "speed (BL/s)",
        bls,
    );
    a.x_range = Some((0.4, 3.1));
    b.x_range = Some((0.4, 3.1));
    let ymax_a = data_range(&a.series, |q| q.1).1;
    let ymax_b = data_range(&b.series, |q| q.1).1;
    let rows = fails.len() as f64;
    for (p, ymax) in [(&mut a, ymax_a), (&mut b, ymax_b)] {
        let dy = 0.025 * ymax;
        for (i, (at, fs, color, k)) in fails.iter().enumerate() {
            let label = if i == 0 {
                format!("paper law diverged, K_T = {k} deg")
            } else {
                format!("{k} deg")
            };
            p.series.push(
                Series::line(label, fs.iter().map(|&f| (f, at * dy)).collect(), *color)
                    .with(Line::None, Marker::Cross),
            );
        }
        p.y_range = Some((-(rows + 1.0) * dy, ymax));
    }
    Figure {
        name: "fig6_speed",
        title: "Fig. 6 - steady mean speed against tail-beat frequency, forward gait".into(),
        notes: vec![
            format!("Cycle-averaged horizontal speed of the C.M. once settled, {SWEEP_DURATION:.0} s runs from 0.1 m/s. Solid: default quasi-steady law."),
            "Dashed with rings: the paper's law as printed (crosses below zero: it diverged). Dotted: the paper's law with the body inertia read as 1e-4 kg m^2 (x10).".into(),
        ],
        grid: (1, 2),
        size: (1700, 780),
        panels: vec![a, b],
    }
}
