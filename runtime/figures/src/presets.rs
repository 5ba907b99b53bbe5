//! The fluid models of docs/model.md 3d side by side: the boxfish's four
//! presets on each claim of the paper (speed against frequency, straight
//! swimming, a start from rest, yaw, forces, tail AoA, turning radius),
//! the sensitivity to the new [choice] values and to `beta_T`, and the
//! figure `presets` (speed from rest, turning paths).

use std::fmt::Write;

use rayon::prelude::*;

use boxfish_studies::analysis;
use boxfish_studies::measure::{self, Settled};
use boxfish_studies::scenario::Scenario;
use boxfish_studies::sweep::SWEEP_DURATION;
use plotters::prelude::SeriesLabelPosition;

use crate::kit::{BLUE_, Figure, GREEN_, ORANGE_, PURPLE_, Panel, Series};
use crate::run::{RunData, aoa_text, pts, simulate_scenario, within};
use crate::sensitivity::SENSITIVITY_DURATION;

/// The boxfish's presets, the default first.
pub const PRESETS: [&str; 4] = ["default", "added-mass", "reactive", "added-mass-wake"];
/// Frequencies of the speed comparison, Hz (tail amplitude 20 deg).
pub const PRESET_FREQUENCIES: [f64; 3] = [1.0, 2.0, 3.0];
/// Length of the start from rest, s.
pub const FROM_REST_DURATION: f64 = 120.0;

/// A built-in boxfish scenario under a preset, with overrides after it.
fn preset_scenario(base: &str, preset: &str, sets: &[(&str, String)]) -> Result<Scenario, String> {
    let mut sc = boxfish_studies::catalog::default_builtin(base)
        .ok_or_else(|| format!("no built-in scenario {base}"))?;
    sc.set("preset", preset).map_err(|e| e.to_string())?;
    for (k, v) in sets {
        sc.set(k, v).map_err(|e| e.to_string())?;
    }
    Ok(sc)
}

/// A run and its settled metrics, or what went wrong.
struct Measured {
    run: RunData,
    metrics: Result<Settled, String>,
}

fn measure(sc: &Scenario) -> Measured {
    let run = simulate_scenario(sc);
    let metrics = match &run.failed {
        Some((t, why)) => Err(format!("failed at {t:.2} s: {why}")),
        None => measure::settled(&run.samples, measure::beat_frequency(&sc.gait)),
    };
    Measured { run, metrics }
}

/// The cycle-mean horizontal speed over the beat that ends at each whole
/// beat `k / f`.
fn beat_speeds(samples: &[boxfish_sim::simulate::Sample], f: f64) -> Vec<(f64, f64)> {
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let v: Vec<f64> = samples.iter().map(measure::horizontal_speed).collect();
    let mut out = Vec::new();
    let mut end = 1;
    for k in 1.. {
        let tk = k as f64 / f;
        while end < t.len() && t[end] < tk - 1e-9 {
            end += 1;
        }
        if end >= t.len() {
            break;
        }
        if let Some(m) = analysis::cycle_mean(&t[..=end], &v[..=end], 1.0 / f, 1) {
            out.push((tk, m));
        }
    }
    out
}

/// The first beat end at which the beat-mean speed reaches `fraction` of
/// `steady`.
fn time_to(speeds: &[(f64, f64)], steady: f64, fraction: f64) -> Option<f64> {
    speeds
        .iter()
        .find(|(_, v)| *v >= fraction * steady)
        .map(|(t, _)| *t)
}

fn speed_at(speeds: &[(f64, f64)], t: f64) -> Option<f64> {
    speeds
        .iter()
        .find(|(tk, _)| (*tk - t).abs() < 1e-6)
        .map(|(_, v)| *v)
}

fn cell(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| {
        let text = format!("{v:.digits$}");
        // A value that rounds to zero prints as 0, whatever its sign.
        match text.strip_prefix('-') {
            Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
            _ => text,
        }
    })
}

/// Everything measured for one preset.
struct PresetRow {
    preset: &'static str,
    speeds: Vec<Result<Settled, String>>,
    forward: Measured,
    from_rest: Measured,
    rest_speeds: Vec<(f64, f64)>,
    turning: Measured,
}

fn preset_row(preset: &'static str) -> Result<PresetRow, String> {
    let long = format!("{SWEEP_DURATION}");
    let speeds = PRESET_FREQUENCIES
        .par_iter()
        .map(|f| {
            let sc = preset_scenario(
                "forward",
                preset,
                &[("f", format!("{f}")), ("duration", long.clone())],
            )?;
            measure(&sc).metrics
        })
        .collect::<Vec<_>>();
    let forward = measure(&preset_scenario(
        "forward",
        preset,
        &[("duration", long.clone())],
    )?);
    let rest = preset_scenario(
        "forward",
        preset,
        &[
            ("Xd0", "0".into()),
            ("duration", format!("{FROM_REST_DURATION}")),
        ],
    )?;
    let from_rest = measure(&rest);
    let rest_speeds = beat_speeds(&from_rest.run.samples, measure::beat_frequency(&rest.gait));
    let turning = measure(&preset_scenario(
        "turning",
        preset,
        &[("duration", format!("{SENSITIVITY_DURATION}"))],
    )?);
    Ok(PresetRow {
        preset,
        speeds,
        forward,
        from_rest,
        rest_speeds,
        turning,
    })
}

/// One variation of the sensitivity table: a label and its overrides.
fn sensitivity_sets() -> Vec<(&'static str, Vec<(&'static str, String)>)> {
    let body = ["ma_x", "ma_y", "ma_z", "Ia_x", "Ia_y", "Ia_z"];
    let spec = boxfish_sim::robot::Robot::new("boxfish").unwrap();
    let scaled = |factor: f64| -> Vec<(&'static str, String)> {
        body.iter()
            .map(|n| {
                let v = spec.parameter(n).expect("a boxfish parameter") * factor;
                (*n, format!("{v}"))
            })
            .collect()
    };
    vec![
        ("as specified", vec![]),
        ("Ca_T = 0.5", vec![("Ca_T", "0.5".into())]),
        ("he_T = 80 mm", vec![("he_T", "0.08".into())]),
        ("hj_T = 50 mm", vec![("hj_T", "0.05".into())]),
        ("body added mass x0.5", scaled(0.5)),
        ("body added mass x1.5", scaled(1.5)),
        ("beta_T = 0.3", vec![("beta_T", "0.3".into())]),
        ("beta_T = 1.0", vec![("beta_T", "1.0".into())]),
    ]
}

/// The comparison table, the sensitivity table (Markdown, into `summary`),
/// their CSV (`presets.csv`) and the figure.
pub fn presets_study(summary: &mut String, csv: &mut String) -> Result<Figure, String> {
    let rows = PRESETS
        .par_iter()
        .map(|p| preset_row(p))
        .collect::<Result<Vec<_>, _>>()?;

    let _ = writeln!(
        summary,
        "## The fluid models of docs/model.md 3d (presets), forward gait K_T = 20 deg\n"
    );
    let _ = writeln!(
        summary,
        "| preset | speed 1 / 2 / 3 Hz (m/s) | speed / f (m) | mean yaw rate at 1 Hz (deg/s) | yaw p2p (deg) | F_X, F_Y over 10-20 s (N) | tail AoA (deg) | from rest: speed at 10 s, 30 s (m/s) | time to 90 % (s) | turning radius (m) |"
    );
    let _ = writeln!(summary, "|---|---|---|---|---|---|---|---|---|---|");
    let _ = writeln!(
        csv,
        "preset,speed_1hz_m_s,speed_2hz_m_s,speed_3hz_m_s,mean_yaw_rate_deg_s,yaw_p2p_deg,fx_min_n,fx_max_n,fy_min_n,fy_max_n,aoa_min_deg,aoa_max_deg,rest_speed_10s_m_s,rest_speed_30s_m_s,time_to_90pct_s,turning_radius_m,notes"
    );
    for r in &rows {
        let mut notes: Vec<String> = Vec::new();
        let speed = |i: usize| r.speeds[i].as_ref().ok().map(|m| m.mean_speed);
        for (i, s) in r.speeds.iter().enumerate() {
            match s {
                Err(e) => notes.push(format!("{} Hz: {e}", PRESET_FREQUENCIES[i])),
                Ok(m) if m.steady_from.is_none() => {
                    notes.push(format!("{} Hz: not settled", PRESET_FREQUENCIES[i]))
                }
                Ok(_) => {}
            }
        }
        let ratio: Vec<String> = (0..PRESET_FREQUENCIES.len())
            .map(|i| cell(speed(i).map(|v| v / PRESET_FREQUENCIES[i]), 3))
            .collect();
        let fwd = r.forward.metrics.as_ref().ok();
        let window = within(&r.forward.run.samples, 10.0, 20.0);
        let range = |k: usize| {
            let y: Vec<f64> = window.iter().map(|s| measure::total_force(s)[k]).collect();
            analysis::range(&y)
        };
        let (fx, fy) = (range(0), range(1));
        let steady_rest = r.from_rest.metrics.as_ref().ok().map(|m| m.mean_speed);
        if let Err(e) = &r.from_rest.metrics {
            notes.push(format!("from rest: {e}"));
        }
        let t90 = steady_rest.and_then(|s| time_to(&r.rest_speeds, s, 0.9));
        let radius = r
            .turning
            .metrics
            .as_ref()
            .ok()
            .and_then(|m| m.turning_radius);
        if let Err(e) = &r.turning.metrics {
            notes.push(format!("turning: {e}"));
        }
        let pair =
            |x: Option<(f64, f64)>| x.map_or("-".into(), |(a, b)| format!("[{a:.3}, {b:.3}]"));
        let _ = writeln!(
            summary,
            "| `{}` | {} / {} / {} | {} | {} | {} | F_X {}, F_Y {} | {} | {}, {} | {} | {} |",
            r.preset,
            cell(speed(0), 4),
            cell(speed(1), 4),
            cell(speed(2), 4),
            ratio.join(" / "),
            cell(fwd.map(|m| m.mean_yaw_rate.to_degrees()), 3),
            cell(fwd.map(|m| m.yaw_p2p.to_degrees()), 2),
            pair(fx),
            pair(fy),
            fwd.map_or("-".into(), aoa_text),
            cell(speed_at(&r.rest_speeds, 10.0), 4),
            cell(speed_at(&r.rest_speeds, 30.0), 4),
            cell(t90, 1),
            cell(radius, 3),
        );
        let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:?}"));
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:?}",
            r.preset,
            opt(speed(0)),
            opt(speed(1)),
            opt(speed(2)),
            opt(fwd.map(|m| m.mean_yaw_rate.to_degrees())),
            opt(fwd.map(|m| m.yaw_p2p.to_degrees())),
            opt(fx.map(|x| x.0)),
            opt(fx.map(|x| x.1)),
            opt(fy.map(|x| x.0)),
            opt(fy.map(|x| x.1)),
            opt(fwd.and_then(|m| m.aoa_range).map(|r| r.0.to_degrees())),
            opt(fwd.and_then(|m| m.aoa_range).map(|r| r.1.to_degrees())),
            opt(speed_at(&r.rest_speeds, 10.0)),
            opt(speed_at(&r.rest_speeds, 30.0)),
            opt(t90),
            opt(radius),
            notes.join("; ")
        );
        if !notes.is_empty() {
            let _ = writeln!(summary, "|  | {} | | | | | | | | |", notes.join("; "));
        }
    }
    let _ = writeln!(
        summary,
        "\nSpeeds are settled cycle means of {SWEEP_DURATION:.0} s runs from 0.1 m/s; the start from rest runs {FROM_REST_DURATION:.0} s at 1 Hz (speed: mean over the beat ending at that time; 90 % of the run's settled speed); turning: the turning gait, {SENSITIVITY_DURATION:.0} s.\n"
    );

    // Sensitivity: 1 Hz forward speed and turning radius per preset.
    let sets = sensitivity_sets();
    let cells: Vec<Vec<(Option<f64>, Option<f64>)>> = sets
        .par_iter()
        .map(|(_, s)| {
            PRESETS
                .par_iter()
                .map(|p| {
                    let mut fs = s.clone();
                    fs.push(("duration", format!("{SWEEP_DURATION}")));
                    let speed = preset_scenario("forward", p, &fs)
                        .ok()
                        .and_then(|sc| measure(&sc).metrics.ok())
                        .map(|m| m.mean_speed);
                    let mut ts = s.clone();
                    ts.push(("duration", format!("{SENSITIVITY_DURATION}")));
                    let radius = preset_scenario("turning", p, &ts)
                        .ok()
                        .and_then(|sc| measure(&sc).metrics.ok())
                        .and_then(|m| m.turning_radius);
                    (speed, radius)
                })
                .collect()
        })
        .collect();
    let _ = writeln!(
        summary,
        "### Sensitivity: 1 Hz forward speed (m/s) / turning radius (m) under each preset\n"
    );
    let _ = writeln!(
        summary,
        "| change | {} |",
        PRESETS.map(|p| format!("`{p}`")).join(" | ")
    );
    let _ = writeln!(summary, "|---|---|---|---|---|");
    let _ = writeln!(csv, "\nchange,preset,speed_1hz_m_s,turning_radius_m");
    for ((label, _), row) in sets.iter().zip(&cells) {
        let shown: Vec<String> = row
            .iter()
            .map(|(v, r)| format!("{} / {}", cell(*v, 4), cell(*r, 2)))
            .collect();
        let _ = writeln!(summary, "| {label} | {} |", shown.join(" | "));
        for (p, (v, r)) in PRESETS.iter().zip(row) {
            let opt = |x: &Option<f64>| x.map_or(String::new(), |v| format!("{v:?}"));
            let _ = writeln!(csv, "{label:?},{p},{},{}", opt(v), opt(r));
        }
    }
    let _ = writeln!(summary);

    // The figure: speed from rest, and the turning paths.
    let colors = [BLUE_, ORANGE_, GREEN_, PURPLE_];
    let mut rest = Vec::new();
    let mut paths = Vec::new();
    for (r, color) in rows.iter().zip(colors) {
        rest.push(Series::line(r.preset, r.rest_speeds.clone(), color));
        let label = match r
            .turning
            .metrics
            .as_ref()
            .ok()
            .and_then(|m| m.turning_radius)
        {
            Some(radius) => format!("{}: R = {radius:.2} m", r.preset),
            None => format!("{}: no circle", r.preset),
        };
        paths.push(Series::line(
            label,
            pts(&r.turning.run.samples, 10, |x| {
                (measure::position(x)[0], measure::position(x)[1])
            }),
            color,
        ));
    }
    let mut path_panel = Panel::new(
        "(b) turning gait: path of the C.M.",
        "X (m)",
        "Y (m)",
        paths,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    path_panel.equal_aspect = true;
    Ok(Figure {
        name: "presets",
        title: "The fluid models of docs/model.md 3d (presets)".into(),
        notes: vec![format!(
            "forward gait 1 Hz, K_T = 20 deg, from rest ({FROM_REST_DURATION:.0} s); turning gait 1.2 Hz, X_T = 20 deg ({SENSITIVITY_DURATION:.0} s)"
        )],
        grid: (1, 2),
        size: (1500, 650),
        panels: vec![
            Panel::new(
                "(a) start from rest: beat-mean speed",
                "t (s)",
                "speed (m/s)",
                rest,
            )
            .legend(SeriesLabelPosition::LowerRight),
            path_panel,
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::cell;

    #[test]
    fn a_cell_that_rounds_to_zero_has_no_sign() {
        assert_eq!(cell(Some(-2.6e-7), 3), "0.000");
        assert_eq!(cell(Some(-0.0), 1), "0.0");
        assert_eq!(cell(Some(-0.0005), 3), "-0.001");
        assert_eq!(cell(Some(-1.25), 2), "-1.25");
        assert_eq!(cell(None, 2), "-");
    }
}
