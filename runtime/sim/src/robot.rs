//! A robot being simulated: its generated equations put together with the
//! CPG gains that drive its inputs, looked up and set by name.
//!
//! Nothing here knows a particular robot: sizes and names come from the
//! model's [`ModelInfo`], the equations from its [`boxfish_model::Model`]
//! implementation; one evaluation is [`crate::evaluation`].

use boxfish_model::{Model, ModelInfo, Point};

use crate::cpg::{self, Gains, Gait, Signals};
pub use crate::evaluation::{
    DynamicsError, Layout, PITCH_SINGULARITY, STATIC_COORDINATES, finite_state, point,
};
use crate::evaluation::{Evaluator, Workspace};

/// A robot being simulated: the generated equations with their parameters
/// and law choices, and the CPG gains that drive its inputs.
#[derive(Debug, Clone)]
pub struct Robot {
    pub equations: Box<dyn Model>,
    pub gains: Gains,
}

impl PartialEq for Robot {
    fn eq(&self, other: &Self) -> bool {
        let (a, b) = (&self.equations, &other.equations);
        let info = a.info();
        std::ptr::eq(info, b.info())
            && (0..info.parameters.len())
                .all(|i| a.parameter(i).to_bits() == b.parameter(i).to_bits())
            && (0..info.selectors.len()).all(|i| a.selector(i) == b.selector(i))
            && self.gains == other.gains
    }
}

/// The names of every generated model.
pub fn model_names() -> &'static [&'static str] {
    boxfish_generated::MODEL_NAMES
}

impl Robot {
    /// The generated model `name` with its spec's parameters, default laws
    /// and uniform CPG coupling.
    pub fn new(name: &str) -> Result<Robot, String> {
        let equations = boxfish_generated::new_model(name).ok_or_else(|| {
            let hint = boxfish_model_spec::nearest(name, model_names().iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            format!(
                "unknown model `{name}`{hint} (models: {})",
                model_names().join(", ")
            )
        })?;
        let m = equations.info().m();
        Ok(Robot {
            equations,
            gains: Gains::uniform(m),
        })
    }

    pub fn info(&self) -> &'static ModelInfo {
        self.equations.info()
    }

    pub fn layout(&self) -> Layout {
        Layout::of(&*self.equations)
    }

    /// A parameter by its spec name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.equations.parameter_by_name(name)
    }

    /// Set a parameter by its spec name; `Err` names an unknown one.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), String> {
        let i = self
            .info()
            .parameter(name)
            .ok_or_else(|| format!("unknown parameter `{name}`"))?;
        self.equations.set_parameter(i, value);
        Ok(())
    }

    /// Choose a selector's option by names; `Err` says what is known.
    pub fn set_selector(&mut self, name: &str, option: &str) -> Result<(), String> {
        let info = self.info();
        let i = info
            .selector(name)
            .ok_or_else(|| format!("unknown selector `{name}`"))?;
        let options = info.selectors[i].options;
        let o = options.iter().position(|o| *o == option).ok_or_else(|| {
            format!(
                "`{option}` is not an option of `{name}` (options: {})",
                options.join(", ")
            )
        })?;
        self.equations.set_selector(i, o);
        Ok(())
    }

    /// Set every parameter and selector of the model preset `name` (the
    /// spec's `[preset.NAME]`); `Err` names an unknown preset, or the entry
    /// of the preset the model refuses.
    pub fn apply_preset(&mut self, name: &str) -> Result<(), String> {
        let preset = self
            .info()
            .presets
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| format!("unknown preset `{name}`"))?;
        for (p, value) in preset.parameters {
            self.set_parameter(p, *value)?;
        }
        for (s, option) in preset.selectors {
            self.set_selector(s, option)
                .map_err(|_| format!("preset `{name}`: `{option}` is not an option of `{s}`"))?;
        }
        Ok(())
    }

    /// A still gait for this model's oscillators.
    pub fn still_gait(&self) -> Gait {
        Gait::still(self.info().m())
    }

    /// The evaluator of this robot's equations on `dyn Model` (a run
    /// dispatches to the concrete type instead: `simulate`).
    pub fn evaluator(&self) -> Evaluator<'_, dyn Model> {
        Evaluator::new(&*self.equations, &self.gains)
    }

    /// Accelerations qdd from `M qdd = rhs` at one point (a workspace of
    /// its own: a run keeps one for all its evaluations).
    pub fn accelerations(&self, x: &Point) -> Result<Vec<f64>, DynamicsError> {
        let mut qdd = vec![0.0; self.info().n()];
        let mut ws = Workspace::new(self.layout());
        self.evaluator().accelerations_into(x, &mut qdd, &mut ws)?;
        Ok(qdd)
    }

    /// The time derivative of the whole state under one gait, into `dy`.
    pub fn derivative(&self, y: &[f64], gait: &Gait, dy: &mut [f64]) -> Result<(), DynamicsError> {
        let mut ws = Workspace::new(self.layout());
        self.evaluator().derivative(y, gait, dy, &mut ws)
    }

    /// The joint signals at state `y` under `gait`.
    pub fn signals(&self, y: &[f64], gait: &Gait) -> Signals {
        cpg::signals(&y[self.layout().cpg()], gait, &self.gains)
    }

    /// The robot's own mass: the sum of its bodies' masses, kg (the water
    /// it carries along, the added mass, is not the robot's).
    pub fn mass(&self) -> f64 {
        self.info()
            .body_masses
            .iter()
            .filter_map(|m| self.parameter(m))
            .sum()
    }

    /// The kinetic energy T = L + V of the bodies and the water they carry
    /// (docs/model.md 4): the generated model's `kinetic_energy`.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64], s: &Signals) -> f64 {
        let x = Point {
            q,
            qd,
            u: &s.theta,
            ud: &s.thetad,
            udd: &s.thetadd,
        };
        self.equations.kinetic_energy(&x)
    }
}
