//! The `boxfish` command line: argument parsing (clap) and the subcommands.
//!
//! Exit status: 0 on success, 2 for an input error (a bad flag, name, value,
//! scenario file or output path, found before anything runs), 1 when a run
//! fails (numerically, or a file cannot be written) or `verify` finds a
//! mismatch.

use std::ffi::OsString;
use std::fmt;
use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use boxfish::catalog;
use boxfish::record::{self, Summary};
use boxfish::robot::Robot;
use boxfish::run::{self, RunError};
use boxfish::scenario::{self, ScenarioError};
use boxfish::sweep::{self, SweepArgs};
use boxfish::verify;

/// Why a command did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub enum CliError {
    /// Bad input, found before anything ran: exit status 2.
    Input(String),
    /// A run failed or its results could not be written: exit status 1.
    Failed(String),
}

impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Failed(m) => write!(f, "{m}"),
        }
    }
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        CliError::Input(e.to_string())
    }
}

const ABOUT: &str = "Simulate the CPG-driven boxfish robot with equations of motion generated from its spec, and check them.";

const LONG_ABOUT: &str = "\
Simulate the CPG-driven ostraciiform robot fish of \"Dynamic Modeling of an Ostraciiform Robotic Fish \
Based on Angle of Attack Theory\": a rigid body with two pectoral fins and a tail, whose joint angles \
follow a central pattern generator (eq. 1). The equations of motion M(q, u) qdd = f + Q are derived \
symbolically at build time from model-spec/specs/boxfish.toml; `boxfish verify` checks them, and those \
of every other spec, against an independent numeric Euler-Lagrange reference.

Without a subcommand, `boxfish` runs `boxfish simulate forward` and prints a summary.

Frames and units: earth frame X forward (at the start), Y to starboard, Z down; body frame x_b forward, \
y_b starboard, z_b down; orientation R = Rz(psi) Ry(theta) Rx(phi) (yaw, pitch, roll). At the interface \
(flags, scenario files) angles are in degrees and initial angular rates in deg/s, frequencies in Hz, \
everything else SI. Output files are SI with angles in radians.

Fin force laws (`--set force_law=...`, docs/model.md 3):
  quasi-steady  (default) flat plate in the flow each fin actually sees, four-quadrant angle of attack;
                agrees with the paper's eqs. 6-9 where the paper's assumptions hold, well-posed everywhere.
  paper         eqs. 6-10 as printed. The robot cannot start from rest under it, and the turning gait
                diverges within about a second (docs/model.md 9): the run then fails cleanly with status 1.
  none          no circulatory fin force (docs/model.md 3d), for the `reactive` preset.

The water's inertia and the wake force (docs/model.md 3d) are off by default; `--preset NAME`
switches them on: added-mass, reactive, added-mass-wake (and default, the paper's model).

Exit status: 0 success; 1 a run failed (numerically or writing a file) or verify found a mismatch; \
2 bad input (flag, name, value, scenario file, output folder).";

#[derive(Parser, Debug)]
#[command(name = "boxfish", version, about = ABOUT, long_about = LONG_ABOUT)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate a gait: a built-in scenario or a scenario file, with overrides.
    Simulate(SimulateArgs),
    /// Check the generated equations against the numeric reference at random states.
    Verify(VerifyArgs),
    /// Print the generated equations (Markdown with LaTeX math) or their Rust source.
    Equations(EquationsArgs),
    /// Run a scenario over a grid of parameter values, one CSV row per run.
    Sweep(SweepCliArgs),
    /// Search a box of gait or model values for the best objective (particle swarm), one CSV row per run.
    Optimize(OptimizeCliArgs),
    /// Write the paper's figures (PNG and SVG).
    Figures(FiguresArgs),
}

/// The scenario every run of a sweep or an optimisation starts from.
#[derive(Args, Debug, Clone)]
pub struct BaseArgs {
    /// Built-in scenario or scenario file every run starts from.
    #[arg(value_name = "SCENARIO")]
    pub scenario: Option<String>,
    /// The model to run; default: a scenario file's own, else boxfish.
    #[arg(long, value_name = "NAME")]
    pub model: Option<String>,
    /// A named model preset (docs/model.md 3d: `added-mass`, `reactive`, `added-mass-wake`, `default`), applied before every `--set`.
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Override the base scenario first (as for `simulate`); repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Simulated time of each run, s. Default: a scenario file's own duration,
    /// or 300 s for a built-in scenario (long enough for the speed to settle
    /// at 0.5 Hz; rows that never settle say so).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
}

impl BaseArgs {
    /// The base scenario, every override applied (`sweep::base_scenario`).
    fn scenario(&self) -> Result<boxfish::scenario::Scenario, CliError> {
        sweep::base_scenario(
            self.scenario.as_deref(),
            self.model.as_deref(),
            self.duration,
            &with_preset(self.preset.as_deref(), &self.set),
        )
        .map_err(CliError::Input)
    }
}

#[derive(Args, Debug, Clone)]
pub struct OptimizeCliArgs {
    #[command(flatten)]
    pub base: BaseArgs,
    /// One searched name and its bounds, e.g. `f=0.5:3`; repeatable.
    #[arg(long, value_name = "NAME=LOW:HIGH", required = true)]
    pub vary: Vec<String>,
    /// `speed` (maximise mean_speed), `cost-of-transport`, `radius=R` (m), or `max:KEY`, `min:KEY`, `KEY=VALUE`.
    #[arg(long, value_name = "GOAL", required = true)]
    pub objective: String,
    /// A bound on a measure, `KEY<=VALUE` or `KEY>=VALUE`; repeatable.
    #[arg(long, value_name = "KEY<=VALUE")]
    pub constraint: Vec<String>,
    /// Most simulations (whole generations of the swarm).
    #[arg(long, value_name = "N", default_value_t = 60)]
    pub budget: usize,
    /// Runs at a time within a generation (default and 0: one per CPU core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Seed of the swarm (a rerun with the same seed reuses the folder's rows).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Output folder: evaluations.csv, best.toml, convergence.png/.svg, optimize.toml.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: PathBuf,
}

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
}

#[derive(Args, Debug, Clone)]
pub struct VerifyArgs {
    /// Number of random states.
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub samples: usize,
    /// Seed of the random states (the same seed gives the same states).
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub seed: u64,
    /// Check only this model (a spec of model-spec/specs); default: every model.
    #[arg(long, value_name = "NAME")]
    pub model: Option<String>,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The generated Rust module.
    Rust,
    /// Markdown with LaTeX math.
    #[value(alias = "markdown", alias = "md")]
    Latex,
}

#[derive(Args, Debug, Clone)]
pub struct EquationsArgs {
    #[arg(long, value_enum, default_value_t = Format::Latex)]
    pub format: Format,
    /// The model (a spec of model-spec/specs).
    #[arg(long, value_name = "NAME", default_value = "boxfish")]
    pub model: String,
}

#[derive(Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepCliArgs {
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    #[command(flatten)]
    pub base: BaseArgs,
    /// One axis of the grid: `NAME=start:stop:step` or `NAME=a,b,c`; repeatable (the grid is their product).
    #[arg(long, value_name = "NAME=VALUES", required = true)]
    pub grid: Vec<String>,
    /// The CSV file of results, one row per run.
    #[arg(long, value_name = "FILE.csv", required = true)]
    pub out: Option<PathBuf>,
    /// Runs at a time (default and 0: one per CPU core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only part I of N disjoint parts of the grid (1-based), e.g. `--shard 2/4`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

#[derive(Subcommand, Debug, Clone)]
pub enum SweepAction {
    /// Join the CSVs of a sweep's shards (`--shard I/N` runs) into one,
    /// every grid point once, after checking they are shards of one sweep.
    Merge(MergeArgs),
}

#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shards' CSV files (each with its STEM.sweep.toml beside it).
    #[arg(value_name = "SHARD.csv", required = true)]
    pub shards: Vec<PathBuf>,
    /// The joined CSV.
    #[arg(long, value_name = "ALL.csv")]
    pub out: PathBuf,
}

#[derive(Args, Debug, Clone)]
pub struct FiguresArgs {
    /// Folder to write the figures into (created if missing).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
}

/// The clap command with the help that depends on the model (settable names).
pub fn command() -> clap::Command {
    Cli::command().mut_subcommand("simulate", |c| c.after_long_help(simulate_help()))
}

/// Parse arguments (clap's own errors exit with status 2, `--help` with 0).
pub fn parse_from<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let matches = command().try_get_matches_from(args)?;
    Cli::from_arg_matches(&matches)
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = match parse_from(std::env::args_os()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            say(&format!("error: {e}"));
            ExitCode::from(e.exit_code())
        }
    }
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => {
            simulate_command(&SimulateArgs::default())?;
            say("(`boxfish --help` lists the commands; `boxfish simulate --help` the settings.)");
            Ok(())
        }
        Some(Command::Simulate(a)) => simulate_command(&a),
        Some(Command::Verify(a)) => verify_command(&a),
        Some(Command::Equations(a)) => equations_command(&a),
        Some(Command::Sweep(a)) => sweep_command(&a),
        Some(Command::Optimize(a)) => optimize_command(&a),
        Some(Command::Figures(a)) => figures_command(&a),
    }
}

// ------------------------------------------------------------------ helpers

/// A line on standard error; a closed stderr is not worth a panic.
fn say(text: &str) {
    let _ = writeln!(io::stderr().lock(), "{text}");
}

/// Text on standard output; a closed pipe (`| head`) ends quietly.
fn print_out(text: &str) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Failed(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// An output file's folder must exist before a run starts.
fn check_output_path(path: &Path, flag: &str) -> Result<(), CliError> {
    let shown = path.display();
    if path.file_name().is_none() || path.is_dir() {
        return Err(CliError::Input(format!(
            "{flag} {shown}: expected a file path, not a folder"
        )));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(CliError::Input(format!(
            "{flag} {shown}: the folder `{}` does not exist (boxfish does not create folders for output files; create it first)",
            dir.display()
        )));
    }
    Ok(())
}

fn write_file(
    path: &Path,
    what: &str,
    f: impl FnOnce(&mut io::BufWriter<std::fs::File>) -> io::Result<()>,
) -> Result<(), CliError> {
    record::write_atomically(path, f)
        .map_err(|e| CliError::Failed(format!("cannot write the {what} {}: {e}", path.display())))
}

fn progress_bar(enabled: bool, duration: f64, what: &str) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new((duration * 1000.0).round().max(1.0) as u64);
    let style = ProgressStyle::with_template(
        "{spinner} {msg} [{elapsed_precise}] {wide_bar} {pos}/{len} ms simulated",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb.set_message(what.to_string());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

/// The library's [`boxfish::Progress`] drawn as a bar on standard error,
/// only when it is a terminal (a log or a pipe gets nothing).
struct TerminalProgress {
    bar: std::sync::Mutex<ProgressBar>,
    enabled: bool,
}

impl TerminalProgress {
    fn new() -> Self {
        TerminalProgress {
            bar: std::sync::Mutex::new(ProgressBar::hidden()),
            enabled: io::stderr().is_terminal(),
        }
    }
}

impl boxfish::Progress for TerminalProgress {
    fn start(&self, what: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let b = ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(&format!(
            "{what} {{bar:40}} {{pos}}/{{len}}, {{elapsed}} elapsed, ETA {{eta}} {{msg}}"
        )) {
            b.set_style(style);
        }
        if let Ok(mut bar) = self.bar.lock() {
            *bar = b;
        }
    }
    fn advance(&self, n: u64) {
        if let Ok(bar) = self.bar.lock() {
            bar.inc(n);
        }
    }
    fn note(&self, message: &str) {
        if let Ok(bar) = self.bar.lock() {
            bar.set_message(message.to_string());
        }
    }
    fn finish(&self) {
        if let Ok(bar) = self.bar.lock() {
            bar.finish_and_clear();
        }
    }
}

// ----------------------------------------------------------------- simulate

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
        out.push_str(&format!(
            "  tail angle of attack {:.2} .. {:.2} deg (last {:.3} s)\n",
            m.tail_aoa_min.to_degrees(),
            m.tail_aoa_max.to_degrees(),
            m.window_s
        ));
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

/// `--preset NAME` is the first override (`preset=NAME`), so every `--set`
/// after it wins.
fn with_preset(preset: Option<&str>, sets: &[String]) -> Vec<String> {
    preset
        .map(|p| format!("{}={p}", scenario::PRESET))
        .into_iter()
        .chain(sets.iter().cloned())
        .collect()
}

fn simulate_command(a: &SimulateArgs) -> Result<(), CliError> {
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

fn simulate_help() -> String {
    let mut s = String::new();
    s.push_str(
        "Examples:\n  boxfish simulate                                  # forward gait, 20 s, summary on screen\n  \
         boxfish simulate turning --duration 10 --out turn.csv --summary turn.json\n  \
         boxfish simulate forward --set f=2 --set K_T=30 --set force_law=paper --out fast.csv\n  \
         boxfish simulate my_gait.toml --summary -          # JSON summary on standard output\n\n",
    );
    s.push_str(
        "Scenario files: TOML, every key one of the names below (at the top level or in any table such as \
         [gait], [initial], [parameters]), `base = \"forward\"` to start from a built-in, and [[gait_change]] \
         tables with their time `t` (s) and gait names. `--out run.csv` also writes run.scenario.toml beside it: \
         `boxfish simulate run.scenario.toml` reproduces the run exactly.\n\n",
    );
    s.push_str(
        "Units at the interface: angles in degrees, initial angular rates in deg/s, frequencies in Hz, \
         everything else SI. Names (for --set and scenario files):\n",
    );
    let model = Robot::new(catalog::DEFAULT_ROBOT).expect("the default robot is shipped");
    let names = scenario::vocabulary::names(&model);
    let spelled: Vec<String> = names.iter().map(|n| n.spelling(&model)).collect();
    let w = spelled.iter().map(|n| n.len()).max().unwrap_or(8);
    for (n, name) in spelled.iter().zip(&names) {
        s.push_str(&format!("  {n:<w$}  {}\n", name.help(&model)));
    }
    s.push_str(
        "\nOutputs: one CSV row per output sample (every `output_interval` s, from t = 0), SI units and radians. \
         Upper-case X, Y, Z are earth axes, lower-case x, y, z body axes. Columns:\n",
    );
    for c in record::columns(&model) {
        s.push_str(&format!("  {:<12} [{}] {}\n", c.name, c.unit, c.doc));
    }
    s.push_str(&format!(
        "\nOther models (--model NAME; names and columns follow each spec): {}.\n",
        boxfish_generated::MODEL_NAMES.join(", ")
    ));
    s.push_str(
        "\nThe summary (--summary) holds t_final, final_state (q, qd and the CPG states), final_qdd, the solver's \
         steps, rejected_steps and evaluations, wall_time_s, metrics over the last 5 s (mean forward speed, yaw \
         peak-to-peak, tail angle of attack range), `steady` (the sweep's measures: settled cycle-mean speed along the path, \
         yaw, sway, turning radius, thrust) and the scenario file text.\n\n\
         Files are written to a temporary file and renamed into place when complete. A run that fails \
         numerically writes the samples up to the failure to STEM.partial.csv, no summary, and exits with status 1.\n",
    );
    s
}

// ------------------------------------------------------------------- verify

fn verify_command(a: &VerifyArgs) -> Result<(), CliError> {
    if a.samples == 0 {
        return Err(CliError::Input("--samples must be at least 1".into()));
    }
    let models: Vec<&str> = match &a.model {
        Some(name) => {
            // An unknown name is bad input, with the same hint as elsewhere.
            Robot::new(name).map_err(CliError::Input)?;
            vec![name.as_str()]
        }
        None => Vec::new(),
    };
    let report = verify::verify(a.samples, a.seed, &models)
        .map_err(|e| CliError::Failed(format!("verify could not run: {e}")))?;
    print_out(&report.table())?;
    if report.passed() {
        Ok(())
    } else {
        let worst: Vec<String> = report
            .terms
            .iter()
            .filter(|t| !t.passed())
            .map(|t| format!("{} {} ({:.2e})", t.model, t.term, t.max_relative_error))
            .collect();
        Err(CliError::Failed(format!(
            "the generated equations differ from the reference by more than {:e} in: {}",
            verify::TOLERANCE,
            worst.join(", ")
        )))
    }
}

// ---------------------------------------------------------------- equations

fn equations_command(a: &EquationsArgs) -> Result<(), CliError> {
    let texts = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == a.model)
        .ok_or_else(|| CliError::Input(Robot::new(&a.model).err().unwrap_or_default()))?;
    let text = match a.format {
        Format::Rust => texts.rust,
        Format::Latex => texts.markdown,
    };
    print_out(text)
}

// -------------------------------------------------------- sweep and figures

/// `I/N` with 1 <= I <= N.
fn parse_shard(text: &str) -> Result<(usize, usize), CliError> {
    let bad = || {
        CliError::Input(format!(
            "--shard `{text}`: expected I/N with 1 <= I <= N, e.g. `--shard 2/4`"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

fn merge_command(a: &MergeArgs) -> Result<(), CliError> {
    check_output_path(&a.out, "--out")?;
    if a.shards.contains(&a.out) {
        return Err(CliError::Input(format!(
            "--out {} is one of the shards",
            a.out.display()
        )));
    }
    let r = sweep::merge(&a.shards, &a.out).map_err(CliError::Input)?;
    eprintln!(
        "merged {} shards: {} rows, every grid point once, into {}",
        r.shards,
        r.rows,
        a.out.display()
    );
    Ok(())
}

fn sweep_command(a: &SweepCliArgs) -> Result<(), CliError> {
    if let Some(SweepAction::Merge(m)) = &a.action {
        return merge_command(m);
    }
    let Some(out) = a.out.clone() else {
        return Err(CliError::Input("sweep needs --out FILE.csv".into()));
    };
    let base = a.base.scenario()?;
    // Unknown names are input errors here; a bad value becomes a failed row
    // of the sweep, which goes on.
    let grid = sweep::grid_axes(&a.grid, &base).map_err(CliError::Input)?;
    check_output_path(&out, "--out")?;
    let jobs = a.jobs.unwrap_or(0);
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let args = SweepArgs {
        base,
        grid,
        out,
        jobs,
        shard,
    };
    let report = sweep::run_sweep(&args, &TerminalProgress::new()).map_err(CliError::Failed)?;
    print_out(&format!(
        "sweep: {} grid points, {} ran, {} skipped (already in {}), {} failed, {} not settled\n",
        report.total,
        report.ran,
        report.skipped,
        args.out.display(),
        report.failed,
        report.unsettled
    ))
}

fn optimize_command(a: &OptimizeCliArgs) -> Result<(), CliError> {
    use boxfish::optimize;
    let base = a.base.scenario()?;
    let vary = a
        .vary
        .iter()
        .map(|v| optimize::parse_vary(v))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::Input)?;
    let objective = optimize::parse_objective(&a.objective).map_err(CliError::Input)?;
    let constraints = a
        .constraint
        .iter()
        .map(|c| optimize::parse_constraint(c))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::Input)?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::Input(format!(
            "--out {}: exists and is not a folder",
            a.out.display()
        )));
    }
    let args = optimize::OptimizeArgs {
        base,
        vary,
        objective,
        constraints,
        budget: a.budget,
        jobs: a.jobs.unwrap_or(0),
        seed: a.seed,
        out: a.out.clone(),
    };
    optimize::check(&args).map_err(CliError::Input)?;
    let r = optimize::run_optimize(&args, &TerminalProgress::new()).map_err(CliError::Failed)?;
    let convergence = boxfish::figures::convergence_figure(
        &args.out.join("convergence"),
        &args.objective.describe(),
        &r.costs,
        optimize::PENALTY,
    )
    .map_err(CliError::Failed)?;
    let mut text = format!(
        "optimize: {} evaluations ({} particles x {} generations), {} simulated, {} reused from {}, {} proposed twice, {} failed, {:.1} s\n",
        r.evaluations,
        r.particles,
        r.generations,
        r.evaluations - r.reused - r.repeated,
        r.reused,
        r.csv.display(),
        r.repeated,
        r.failed,
        r.wall_s
    );
    let files: Vec<String> = r
        .best_scenario
        .iter()
        .chain(&convergence)
        .map(|p| p.display().to_string())
        .collect();
    match &r.best {
        Some((values, cost, index)) => {
            let point: Vec<String> = args
                .vary
                .iter()
                .zip(values)
                .map(|(v, x)| format!("{} = {x:.6}", v.name))
                .collect();
            text.push_str(&format!(
                "  best: evaluation {index}, {}, cost {cost:.6} ({})\n  wrote {}\n",
                point.join(", "),
                args.objective.describe(),
                files.join(", ")
            ));
            print_out(&text)
        }
        None => {
            print_out(&text)?;
            Err(CliError::Failed(format!(
                "no evaluation was feasible (every run failed, did not settle or broke a constraint; see {})",
                r.csv.display()
            )))
        }
    }
}

fn figures_command(a: &FiguresArgs) -> Result<(), CliError> {
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::Input(format!(
            "--out {}: exists and is not a folder",
            a.out.display()
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Failed(format!("cannot create the folder {}: {e}", a.out.display()))
    })?;
    let files = boxfish::figures::write_figures(&a.out, &TerminalProgress::new())
        .map_err(CliError::Failed)?;
    let mut text = String::new();
    for f in files {
        text.push_str(&format!("{}\n", f.display()));
    }
    print_out(&text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clap_definition_is_consistent() {
        command().debug_assert();
    }

    #[test]
    fn shard_parsing() {
        assert_eq!(parse_shard("2/4"), Ok((2, 4)));
        for bad in ["0/4", "5/4", "2", "a/b", "1/0", ""] {
            assert!(matches!(parse_shard(bad), Err(CliError::Input(_))), "{bad}");
        }
    }
}
