//! `boxfish simulate` (and `boxfish` alone): one run, its CSV, scenario
//! file, summary and, for a closed-loop run, its heading plot.

use std::io::{self, IsTerminal, Write};
use std::path::PathBuf;

use clap::Args;

use boxfish::record::{self, Summary};
use boxfish::run::{self, RunError};

use super::CliError;
use super::base::with_preset;
use super::output::{check_output_path, print_out, say, write_file};
use super::progress::progress_bar;
use super::view::{check_page_path, run_page};

#[derive(Args, Debug, Default, Clone)]
pub struct SimulateArgs {
    /// Built-in scenario (`forward`: Fig. 4, `turning`: Fig. 5, `heading`: a closed-loop 90 deg heading step) or the path of a scenario file (TOML).
    #[arg(value_name = "SCENARIO")]
    pub scenario: Option<String>,
    /// The model to run (a spec of model-spec/specs); default: a scenario file's own, else boxfish.
    #[arg(long, value_name = "NAME")]
    pub model: Option<String>,
    /// Simulated time, s (shorthand for `--set duration=S`).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<String>,
    /// Relative tolerance of the solver (shorthand for `--set rtol=X`).
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub rtol: Option<String>,
    /// Absolute tolerance of the solver (shorthand for `--set atol=X`).
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub atol: Option<String>,
    /// A named model preset (docs/model.md 3d: `added-mass`, `reactive`, `added-mass-wake`, `default`), applied before every `--set`.
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Override one setting, gait or model parameter; repeatable, applied in order (`--help` lists the names).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Write every output sample to this CSV file (and the scenario to STEM.scenario.toml beside it;
    /// a closed-loop run also plots its heading to STEM.heading.png and .svg).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
    /// Write the run's summary as JSON to this file, or to standard output with `-`.
    #[arg(long, value_name = "FILE.json|-")]
    pub summary: Option<String>,
    /// Write the run as one self-contained page to open in a browser: the
    /// robot animated, its time series and its summary (docs/view.md).
    #[arg(long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
}

/// The human summary of a run.
pub fn human_summary(s: &Summary) -> String {
    let mut out = String::new();
    let state = |name: &str| {
        s.final_state
            .0
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |(_, v)| *v)
    };
    let law = if s.force_law == "none" {
        String::new()
    } else {
        format!(" ({} fin law)", s.force_law)
    };
    out.push_str(&format!(
        "boxfish simulate {}{law}: {}\n",
        s.scenario, s.description
    ));
    out.push_str(&format!(
        "  final time           {:.3} s ({} samples)\n",
        s.t_final, s.samples
    ));
    let has = |name: &str| s.final_state.0.iter().any(|(n, _)| n == name);
    if ["X", "Y", "Z", "psi"].iter().all(|n| has(n)) {
        out.push_str(&format!(
            "  final position       X = {:.4} m, Y = {:.4} m, Z = {:.4} m, yaw {:.2} deg\n",
            state("X"),
            state("Y"),
            state("Z"),
            state("psi").to_degrees()
        ));
    } else {
        // A model of other coordinates: each by its name, in SI and rad.
        let coordinates: Vec<String> = s
            .final_state
            .0
            .iter()
            .take(s.coordinates)
            .map(|(n, v)| format!("{n} = {v:.4}"))
            .collect();
        out.push_str(&format!(
            "  final coordinates    {} (SI, rad)\n",
            coordinates.join(", ")
        ));
    }
    if let Some(m) = &s.metrics {
        out.push_str(&format!(
            "  distance             {:.4} m from the start, path {:.4} m\n",
            m.displacement, m.path_length
        ));
        out.push_str(&format!(
            "  forward speed        {:.4} m/s (mean body-frame v_x over the last {:.3} s)\n",
            m.mean_forward_speed, m.window_s
        ));
        out.push_str(&format!(
            "  yaw                  {:.3} deg peak-to-peak, mean rate {:.3} deg/s (last {:.3} s)\n",
            m.yaw_peak_to_peak.to_degrees(),
            m.mean_yaw_rate.to_degrees(),
            m.window_s
        ));
        if let (Some(lo), Some(hi)) = (m.tail_aoa_min, m.tail_aoa_max) {
            out.push_str(&format!(
                "  tail angle of attack {:.2} .. {:.2} deg (last {:.3} s; the last fin's)\n",
                lo.to_degrees(),
                hi.to_degrees(),
                m.window_s
            ));
        }
    }
    if let Some(c) = &s.control {
        let settle = c.settling_time_s.map_or_else(
            || format!("not within +-{} deg by the end", c.band_deg),
            |t| format!("{t:.2} s to within +-{} deg", c.band_deg),
        );
        out.push_str(&format!(
            "  {} control      set-point {:.2} deg from t = {} s: settling {settle} (heading averaged over each beat), overshoot {:.2} deg ({:.1} %), final error {:.2} deg, peak output {:.1} deg\n",
            c.kind, c.setpoint_deg, c.start_s, c.overshoot_deg, c.overshoot_pct, c.final_error_deg, c.peak_output_deg
        ));
        if let Some(r) = &c.waypoints_reached_s {
            let times: Vec<String> = r.iter().map(|t| format!("{t:.1} s")).collect();
            out.push_str(&format!(
                "  waypoints reached    {} at {}\n",
                r.len(),
                if times.is_empty() {
                    "-".to_string()
                } else {
                    times.join(", ")
                }
            ));
        }
    }
    out.push_str(&format!(
        "  solver               {} steps ({} rejected), {} evaluations, rtol {:e}, atol {:e}\n",
        s.steps, s.rejected_steps, s.evaluations, s.rtol, s.atol
    ));
    out.push_str(&format!("  wall time            {:.3} s\n", s.wall_time_s));
    out
}

/// Where the summary goes.
enum SummaryTarget {
    Stdout,
    File(PathBuf),
}

pub(super) fn simulate_command(a: &SimulateArgs) -> Result<(), CliError> {
    // 1. The scenario, every override, and every output path: input errors
    //    are all found before the run starts.
    let sc = run::load_scenario(&run::Request {
        scenario: a.scenario.clone(),
        model: a.model.clone(),
        sets: with_preset(a.preset.as_deref(), &a.set),
        duration: a.duration.clone(),
        rtol: a.rtol.clone(),
        atol: a.atol.clone(),
    })?;
    let schedule = run::prepare(&sc).map_err(CliError::Input)?;
    let st = sc.settings;
    if let Some(p) = &a.out {
        check_output_path(p, "--out")?;
    }
    check_page_path(a.html.as_deref())?;
    let summary_target = match a.summary.as_deref() {
        None => None,
        Some("-") => Some(SummaryTarget::Stdout),
        Some(p) => {
            let p = PathBuf::from(p);
            check_output_path(&p, "--summary")?;
            if a.out.as_deref() == Some(p.as_path()) {
                return Err(CliError::Input(format!(
                    "--out and --summary both name {}",
                    p.display()
                )));
            }
            Some(SummaryTarget::File(p))
        }
    };

    // 2. The run. The progress bar (a terminal only) advances per gait segment.
    let pb = progress_bar(
        io::stderr().is_terminal(),
        st.duration,
        &format!("simulating {}", sc.name),
    );
    let result = run::execute(&sc, &schedule, |t| {
        pb.set_position((t * 1000.0).round() as u64);
    });
    pb.finish_and_clear();
    let scenario_path = a.out.as_deref().map(|p| record::beside(p, "scenario.toml"));

    // 3. Failure: the samples so far go to STEM.partial.csv, no summary.
    let out = match result {
        Ok(out) => out,
        Err(RunError::Failed(failure)) => {
            let mut msg = failure.to_string();
            if let Some(out) = &a.out {
                let (rows, _) = record::rows(&failure.partial, &sc.model, st.output_interval);
                let partial = record::beside(out, "partial.csv");
                write_file(&partial, "partial CSV", |w| {
                    record::write_csv(w, &sc.model, &rows)
                })?;
                msg.push_str(&format!(
                    "\n  the {} samples up to t = {:.3} s were written to {} (not to {}); no summary was written.",
                    rows.len(),
                    rows.last().map_or(0.0, |r| r[0]),
                    partial.display(),
                    out.display()
                ));
                if let Some(sp) = &scenario_path {
                    write_file(sp, "scenario file", |w| {
                        w.write_all(sc.to_toml().as_bytes())
                    })?;
                    msg.push_str(&format!(
                        "\n  rerun it with `boxfish simulate {}`.",
                        sp.display()
                    ));
                }
            } else {
                msg.push_str("\n  (with --out FILE.csv the samples up to the failure are kept in FILE.partial.csv)");
            }
            return Err(CliError::Failed(msg));
        }
        // 4. Nothing non-finite may reach a file.
        Err(RunError::NonFinite { mut message, rows }) => {
            if let Some(out) = &a.out {
                let partial = record::beside(out, "partial.csv");
                write_file(&partial, "partial CSV", |w| {
                    record::write_csv(w, &sc.model, &rows)
                })?;
                message.push_str(&format!(
                    "; the {} finite rows before it are in {}",
                    rows.len(),
                    partial.display()
                ));
            }
            return Err(CliError::Failed(message));
        }
        Err(RunError::Internal(m)) => return Err(CliError::Failed(m)),
        Err(RunError::Input(m)) => return Err(CliError::Input(m)),
    };
    let (rows, summary) = (&out.rows, &out.summary);
    let mut wrote = Vec::new();
    if let Some(path) = &a.out {
        write_file(path, "CSV file", |w| record::write_csv(w, &sc.model, rows))?;
        wrote.push(format!("{} ({} rows)", path.display(), rows.len()));
        // A closed-loop run: its heading against the set-point, beside the CSV.
        if let Some(c) = &out.controller {
            let stem = record::beside(path, "heading");
            let beat = boxfish::measure::beat_frequency(schedule.gait_at(st.duration));
            let files =
                boxfish::figures::heading_figure(&stem, &sc.model, &out.run.samples, c, beat)
                    .map_err(CliError::Failed)?;
            wrote.extend(files.iter().map(|f| f.display().to_string()));
        }
    }
    if let Some(sp) = &scenario_path {
        write_file(sp, "scenario file", |w| {
            w.write_all(sc.to_toml().as_bytes())
        })?;
        wrote.push(sp.display().to_string());
    }
    if let Some(page) = &a.html {
        wrote.push(run_page(page, &sc, rows, Some(summary))?);
    }
    let human = human_summary(summary);
    match &summary_target {
        Some(SummaryTarget::Stdout) => {
            print_out(&(summary.to_json() + "\n"))?;
            say(&human);
        }
        Some(SummaryTarget::File(p)) => {
            write_file(p, "summary", |w| writeln!(w, "{}", summary.to_json()))?;
            wrote.push(p.display().to_string());
            print_out(&human)?;
        }
        None => print_out(&human)?,
    }
    if !wrote.is_empty() {
        say(&format!("wrote {}", wrote.join(", ")));
    }
    Ok(())
}
