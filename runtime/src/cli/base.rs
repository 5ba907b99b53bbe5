//! The scenario a run starts from: `--preset` before every `--set`, and the
//! base scenario of every run of a sweep or an optimisation.

use clap::Args;

use boxfish::scenario;
use boxfish::sweep;

use super::CliError;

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
    pub(super) fn scenario(&self) -> Result<boxfish::scenario::Scenario, CliError> {
        sweep::base_scenario(
            self.scenario.as_deref(),
            self.model.as_deref(),
            self.duration,
            &with_preset(self.preset.as_deref(), &self.set),
        )
        .map_err(CliError::Input)
    }
}

impl BaseArgs {
    /// The `boxfish simulate` command that runs this base scenario (a sweep's
    /// point adds its own `--set`s to it).
    pub(super) fn simulate_command(&self) -> String {
        let mut words = vec!["boxfish".to_string(), "simulate".to_string()];
        words.extend(self.scenario.iter().map(|s| shell_word(s)));
        if let Some(m) = &self.model {
            words.push(format!("--model {}", shell_word(m)));
        }
        if let Some(p) = &self.preset {
            words.push(format!("--preset {}", shell_word(p)));
        }
        for s in &self.set {
            words.push(format!("--set {}", shell_word(s)));
        }
        if let Some(d) = self.duration {
            words.push(format!("--duration {d}"));
        }
        words.join(" ")
    }
}

/// `s` as one word of a POSIX shell command.
fn shell_word(s: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "_-.,:=/+@%".contains(c);
    if !s.is_empty() && s.chars().all(plain) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// `--preset NAME` is the first override (`preset=NAME`), so every `--set`
/// after it wins.
pub(super) fn with_preset(preset: Option<&str>, sets: &[String]) -> Vec<String> {
    preset
        .map(|p| format!("{}={p}", scenario::PRESET))
        .into_iter()
        .chain(sets.iter().cloned())
        .collect()
}
