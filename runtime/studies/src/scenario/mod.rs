//! Scenarios: everything a run needs (gait and its changes, initial state,
//! model-parameter overrides, force law, solver settings), from a built-in
//! name, a TOML file, and `--set NAME=VALUE` overrides.
//!
//! A scenario file and `--set` share one vocabulary of names (see
//! [`Scenario::set`]), so anything a flag can change a file can fix, and a
//! run is reproducible from the file [`Scenario::to_toml`] writes.
//!
//! Units at this interface: lengths in m, times in s, frequencies in Hz,
//! angles in degrees, angular rates in deg/s. Robot parameters are SI, by
//! their spec names.

mod controller;
pub mod vocabulary;
mod write;

use std::fmt;

use boxfish_sim::cpg::{Gait, Schedule};
use boxfish_sim::robot::Robot;
use boxfish_sim::simulate::{Initial, Settings};

pub use controller::{ControllerSpec, DEFAULT_BAND, KEYS, MAX_TICKS, MIN_PERIOD, Target};
pub use vocabulary::{
    Domain, FIRST_SELECTOR_ALIAS, Name, PRESET, gait_names, input_short_names, settable_names_of,
};

/// A complete, validated description of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub settings: Settings,
    pub gait: Gait,
    /// Gait changes `(t, gait)`, sorted by time.
    pub changes: Vec<(f64, Gait)>,
    pub initial: Initial,
    pub model: Robot,
    /// The model preset applied last by name, if any (its values are in
    /// `model`; later overrides may have changed some of them).
    pub preset: Option<String>,
    /// A controller that closes the loop during the run (`[controller]`).
    pub controller: Option<ControllerSpec>,
}

/// A mistake in a scenario or an override.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// Where: `FILE:LINE` or `--set`.
    pub location: String,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location, self.message)
    }
}

impl std::error::Error for ScenarioError {}

impl Scenario {
    /// Apply `NAME=VALUE` as `--set` does.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), ScenarioError> {
        self.set_at("--set", name, value)?;
        self.validate("--set")
    }

    /// Apply `NAME=VALUE`, with `location` (`FILE:LINE`, `--set`) for
    /// messages; the domains are checked by [`Scenario::validate`].
    pub fn set_at(&mut self, location: &str, name: &str, value: &str) -> Result<(), ScenarioError> {
        let err = |message: String| ScenarioError {
            location: location.to_string(),
            message,
        };
        let resolved = vocabulary::resolve(&self.model, name).map_err(err)?;
        resolved.set(self, value).map_err(err)
    }

    /// Set every parameter and selector a model preset names.
    pub(crate) fn apply_preset(&mut self, name: &str) -> Result<(), String> {
        let info = self.model.info();
        if !info.presets.iter().any(|p| p.name == name) {
            let names: Vec<&str> = info.presets.iter().map(|p| p.name).collect();
            if names.is_empty() {
                return Err(format!("the model `{}` has no presets", info.name));
            }
            let hint = match boxfish_model_spec::nearest(name, names.iter().copied()) {
                Some(n) => format!("did you mean `{n}`?"),
                None => format!("the presets are {}", names.join(", ")),
            };
            return Err(format!("unknown preset `{name}`; {hint}"));
        }
        self.model.apply_preset(name)?;
        self.preset = Some(name.to_string());
        Ok(())
    }

    /// Reject values no run can use: every numeric name's value against its
    /// domain (the gait's at every change too), then what needs the whole
    /// scenario.
    pub fn validate(&self, location: &str) -> Result<(), ScenarioError> {
        let err = |message: String| {
            Err(ScenarioError {
                location: location.to_string(),
                message,
            })
        };
        for name in vocabulary::names(&self.model) {
            if let Some(vocabulary::Value::Number(v)) = name.value(self)
                && !name.domain(&self.model).contains(v)
            {
                return err(name.outside_domain(&self.model, v));
            }
        }
        for (t, g) in &self.changes {
            if !t.is_finite() || *t < 0.0 {
                return err(format!("a gait change time must be >= 0, found {t}"));
            }
            if let Some(message) = gait_outside_domain(&self.model, g) {
                return err(format!("at the gait change at {t} s: {message}"));
            }
        }
        if let Some(c) = &self.controller
            && let Err(m) = c.check_duration(self.settings.duration)
        {
            return err(m);
        }
        if let Err(e) = Schedule::new(self.gait.clone(), self.changes.clone()) {
            return err(format!("invalid gait changes: {e}"));
        }
        Ok(())
    }

    /// The gait schedule of this scenario.
    pub fn schedule(&self) -> Schedule {
        Schedule::new(self.gait.clone(), self.changes.clone()).expect("validated scenario")
    }
}

/// The first gait name of `g` outside its domain, as a message.
fn gait_outside_domain(robot: &Robot, g: &Gait) -> Option<String> {
    vocabulary::names(robot)
        .into_iter()
        .filter_map(|name| match name {
            Name::Gait(field, i) => Some((name, vocabulary::gait_value(g, field, i))),
            _ => None,
        })
        .find(|(name, v)| !name.domain(robot).contains(*v))
        .map(|(name, v)| name.outside_domain(robot, v))
}
