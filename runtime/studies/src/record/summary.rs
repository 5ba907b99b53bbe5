//! The summary of a finished run (JSON): what ran, the solver's counts, the
//! final state, and the measures of [`crate::measure::table`] (`metrics`
//! over the last seconds, `steady` once settled).

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use super::columns::cpg_state_names;
use crate::measure::table::{self, Record};
use crate::measure::{self, LastWindow, Settled};
use crate::scenario::Scenario;
use boxfish_sim::simulate::{Counts, Sample};

/// Numbers in a fixed order in JSON (serde_json's own map sorts its keys).
#[derive(Debug, Clone, PartialEq)]
pub struct Ordered(pub Vec<(String, f64)>);

impl Serialize for Ordered {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

fn settled_json<S: Serializer>(m: &Option<Settled>, s: S) -> Result<S::Ok, S::Error> {
    m.as_ref()
        .map(|m| Record::of(table::SETTLED, m))
        .serialize(s)
}

fn last_window_json<S: Serializer>(m: &Option<LastWindow>, s: S) -> Result<S::Ok, S::Error> {
    m.as_ref()
        .map(|m| Record::of(table::LAST_WINDOW, m))
        .serialize(s)
}

/// The summary file of a finished run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub description: String,
    pub force_law: String,
    pub units: &'static str,
    pub t_final: f64,
    pub duration: f64,
    pub output_interval: f64,
    pub rtol: f64,
    pub atol: f64,
    pub samples: usize,
    /// How many of `final_state`'s first entries are coordinates.
    #[serde(skip)]
    pub coordinates: usize,
    pub final_state: Ordered,
    pub final_qdd: Ordered,
    pub steps: u64,
    pub rejected_steps: u64,
    pub evaluations: u64,
    pub wall_time_s: f64,
    /// The last seconds of the run, written as [`table::LAST_WINDOW`].
    #[serde(serialize_with = "last_window_json")]
    pub metrics: Option<LastWindow>,
    /// The sweep's measures of the same run (settled cycle means), written
    /// as [`table::SETTLED`]; absent for a run shorter than one beat cycle.
    #[serde(serialize_with = "settled_json")]
    pub steady: Option<Settled>,
    /// How a closed-loop run followed its controller's set-point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<crate::control::Response>,
    /// The scenario file that reproduces this run (`boxfish simulate FILE`).
    pub scenario_toml: String,
}

impl Summary {
    /// The summary of a run of `scenario` that produced `samples` (at least one).
    pub fn new(
        scenario: &Scenario,
        samples: &[Sample],
        counts: &Counts,
        wall_time_s: f64,
    ) -> Option<Summary> {
        let last = samples.last()?;
        let model = &scenario.model;
        let info = model.info();
        let names = info
            .coordinates
            .iter()
            .chain(info.rates)
            .map(|n| n.to_string())
            .chain(cpg_state_names(model));
        let state: Vec<(String, f64)> = names.zip(last.y.iter().copied()).collect();
        let qdd = info
            .accelerations
            .iter()
            .zip(&last.qdd)
            .map(|(n, v)| (n.to_string(), *v))
            .collect();
        let st = &scenario.settings;
        // The first selector's choice (the boxfish's fin law).
        let force_law = info
            .selectors
            .first()
            .map_or("none", |s| s.options[model.equations.selector(0)]);
        Some(Summary {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            force_law: force_law.to_string(),
            units: "SI, angles in rad",
            t_final: last.t,
            duration: st.duration,
            output_interval: st.output_interval,
            rtol: st.rtol,
            atol: st.atol,
            samples: samples.len(),
            coordinates: info.n(),
            final_state: Ordered(state),
            final_qdd: Ordered(qdd),
            steps: counts.accepted_steps,
            rejected_steps: counts.rejected_steps,
            evaluations: counts.evaluations,
            wall_time_s,
            metrics: measure::last_window(samples),
            steady: measure::settled(samples, measure::beat_frequency(&scenario.gait))
                .ok()
                .map(|m| m.with_mass(model.mass())),
            control: None,
            scenario_toml: scenario.to_toml(),
        })
    }

    /// The first non-finite number of the summary, by name.
    pub fn non_finite(&self) -> Option<String> {
        let mut values: Vec<(String, f64)> = vec![
            ("t_final".into(), self.t_final),
            ("wall_time_s".into(), self.wall_time_s),
        ];
        values.extend(self.final_state.0.iter().cloned());
        values.extend(self.final_qdd.0.iter().cloned());
        let records = [
            (
                "metrics",
                self.metrics
                    .as_ref()
                    .map(|m| Record::of(table::LAST_WINDOW, m)),
            ),
            (
                "steady",
                self.steady.as_ref().map(|m| Record::of(table::SETTLED, m)),
            ),
        ];
        for (group, record) in records {
            if let Some(r) = record {
                values.extend(
                    r.0.iter()
                        .filter_map(|(k, v)| v.map(|v| (format!("{group}.{k}"), v))),
                );
            }
        }
        if let Some(c) = &self.control {
            values.extend([
                ("control.overshoot_deg".into(), c.overshoot_deg),
                ("control.final_error_deg".into(), c.final_error_deg),
                ("control.setpoint_deg".into(), c.setpoint_deg),
            ]);
        }
        values
            .into_iter()
            .find(|(_, v)| !v.is_finite())
            .map(|(n, v)| format!("`{n}` = {v}"))
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary always serializes")
    }
}
