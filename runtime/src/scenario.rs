//! Scenarios: everything a run needs (gait and its changes, initial state,
//! model-parameter overrides, force law, solver settings), from a built-in
//! name, a TOML file, and `--set NAME=VALUE` overrides.
//!
//! A scenario file and `--set` share one vocabulary of names (see
//! [`Scenario::set`]), so anything a flag can change a file can fix, and a
//! run is reproducible from the file [`Scenario::to_toml`] writes.
//!
//! Units at this interface: lengths in m, times in s, frequencies in Hz,
//! angles in degrees, angular rates in deg/s. Model parameters are SI, by
//! their spec names.

use std::fmt;

use crate::cpg::{Gains, Gait, LEFT, RIGHT, Schedule, TAIL};
use crate::model::{FinLaw, Model, Parameters};
use crate::simulate::{Initial, Settings};
use boxfish_generated::boxfish as generated;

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
    pub model: Model,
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

const GAIT_NAMES: &[&str] = &[
    "f", "f_L", "f_R", "f_T", "K_L", "K_R", "K_T", "X_L", "X_R", "X_T",
];
const INITIAL_NAMES: &[&str] = &[
    "X0", "Y0", "Z0", "phi0", "theta0", "psi0", "Xd0", "Yd0", "Zd0", "phid0", "thetad0", "psid0",
];
const SETTING_NAMES: &[&str] = &["duration", "rtol", "atol", "output_interval"];
const GAIN_NAMES: &[&str] = &["gamma", "eta", "mu"];

/// Every name `--set` and scenario files accept, for messages and completion.
pub fn settable_names() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = Vec::new();
    v.extend(GAIT_NAMES);
    v.extend(INITIAL_NAMES);
    v.extend(SETTING_NAMES);
    v.extend(GAIN_NAMES);
    v.push("force_law");
    v.extend(generated::PARAMETER_NAMES);
    v
}

/// Names of the built-in scenarios.
pub const BUILTINS: &[&str] = &["forward", "turning"];

impl Scenario {
    /// A built-in scenario (MODEL.md 7): `forward` (Fig. 4) or `turning` (Fig. 5).
    pub fn builtin(name: &str) -> Option<Scenario> {
        let mut initial = Initial::default();
        initial.qd[0] = 0.1; // [choice] MODEL.md 7: 0.1 m/s along X
        let model = Model::default();
        match name {
            "forward" => Some(Scenario {
                name: "forward".into(),
                description: "Forward gait of Fig. 4: f = 1 Hz, K_T = 20 deg, pectoral fins still"
                    .into(),
                settings: Settings::default(),
                gait: Gait::forward(1.0, 20f64.to_radians()),
                changes: Vec::new(),
                initial,
                model,
            }),
            "turning" => Some(Scenario {
                name: "turning".into(),
                description: "Turning gait of Fig. 5: f = 1.2 Hz, K_T = 20 deg, X_T = 20 deg"
                    .into(),
                settings: Settings {
                    duration: 40.0,
                    ..Settings::default()
                },
                gait: Gait::forward(1.2, 20f64.to_radians()).with_offset(TAIL, 20f64.to_radians()),
                changes: Vec::new(),
                initial,
                model,
            }),
            _ => None,
        }
    }

    /// Load a scenario file. A file may start from a built-in (`base = "forward"`);
    /// every other key is a settable name, at the top level or in any table
    /// (`[gait]`, `[initial]`, `[parameters]`, ...), plus `[[gait_change]]`
    /// entries with their time `t`.
    pub fn from_toml(path: &str, text: &str) -> Result<Scenario, ScenarioError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| boxfish_model_spec::line_column(text, s.start).0);
            ScenarioError {
                location: match line {
                    Some(l) => format!("{path}:{l}"),
                    None => path.to_string(),
                },
                message: format!("malformed scenario file: {}", e.message().trim()),
            }
        })?;
        let at = |key: &str| match key_line(text, key) {
            Some(l) => format!("{path}:{l}"),
            None => path.to_string(),
        };
        let base = match table.get("base") {
            Some(toml::Value::String(b)) => b.clone(),
            Some(_) => {
                return Err(ScenarioError {
                    location: at("base"),
                    message: "`base` must be the name of a built-in scenario, e.g. \"forward\""
                        .into(),
                });
            }
            None => "forward".to_string(),
        };
        let mut sc = Scenario::builtin(&base).ok_or_else(|| ScenarioError {
            location: at("base"),
            message: format!(
                "unknown base scenario `{base}`; built-ins are {}",
                BUILTINS.join(", ")
            ),
        })?;
        sc.name = std::path::Path::new(path)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario")
            .to_string();
        type Change = (f64, Vec<(String, f64, String)>);
        let mut changes: Vec<Change> = Vec::new();
        for (key, value) in &table {
            let loc = at(key);
            match (key.as_str(), value) {
                ("base", _) => {}
                ("name", toml::Value::String(v)) => sc.name = v.clone(),
                ("description", toml::Value::String(v)) => sc.description = v.clone(),
                ("name" | "description", _) => {
                    return Err(ScenarioError {
                        location: loc,
                        message: format!("`{key}` must be a string"),
                    });
                }
                ("gait_change", toml::Value::Array(list)) => {
                    for item in list {
                        let toml::Value::Table(t) = item else {
                            return Err(ScenarioError {
                                location: loc,
                                message: "each [[gait_change]] must be a table".into(),
                            });
                        };
                        let mut time = None;
                        let mut sets = Vec::new();
                        for (k, v) in t {
                            let kl = at(k);
                            let x = number(v).ok_or_else(|| ScenarioError {
                                location: kl.clone(),
                                message: format!("`{k}` must be a number"),
                            })?;
                            if k == "t" {
                                time = Some(x);
                            } else if GAIT_NAMES.contains(&k.as_str()) {
                                sets.push((k.clone(), x, kl));
                            } else {
                                return Err(unknown(
                                    &kl,
                                    k,
                                    GAIT_NAMES,
                                    "a gait change sets only gait names; ",
                                ));
                            }
                        }
                        let t = time.ok_or_else(|| ScenarioError {
                            location: loc.clone(),
                            message: "a [[gait_change]] needs its time `t` (s)".into(),
                        })?;
                        changes.push((t, sets));
                    }
                }
                ("gait_change", _) => {
                    return Err(ScenarioError {
                        location: loc,
                        message: "`gait_change` must be an array of tables ([[gait_change]])"
                            .into(),
                    });
                }
                (_, toml::Value::Table(t)) => {
                    for (k, v) in t {
                        sc.set_value(&at(k), k, v)?;
                    }
                }
                (_, v) => sc.set_value(&loc, key, v)?,
            }
        }
        changes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut g = sc.gait;
        for (t, sets) in changes {
            for (k, x, loc) in sets {
                apply_gait(&mut g, &k, x).map_err(|m| ScenarioError {
                    location: loc,
                    message: m,
                })?;
            }
            sc.changes.push((t, g));
        }
        sc.validate(path)?;
        Ok(sc)
    }

    fn set_value(
        &mut self,
        location: &str,
        key: &str,
        value: &toml::Value,
    ) -> Result<(), ScenarioError> {
        let text = match value {
            toml::Value::String(s) => s.clone(),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::Float(f) => format!("{f:?}"),
            _ => {
                return Err(ScenarioError {
                    location: location.into(),
                    message: format!("`{key}` must be a number (or a law name for `force_law`)"),
                });
            }
        };
        self.set_at(location, key, &text)
    }

    /// Apply `NAME=VALUE` as `--set` does.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), ScenarioError> {
        self.set_at("--set", name, value)?;
        self.validate("--set")
    }

    fn set_at(&mut self, location: &str, name: &str, value: &str) -> Result<(), ScenarioError> {
        let err = |message: String| ScenarioError {
            location: location.to_string(),
            message,
        };
        if name == "force_law" {
            let v = value.trim().trim_matches('"');
            self.model.laws.fin_law = FinLaw::from_name(v).ok_or_else(|| {
                err(format!(
                    "unknown force law `{v}`; expected one of {}",
                    FinLaw::NAMES.join(", ")
                ))
            })?;
            return Ok(());
        }
        let known = settable_names();
        if !known.contains(&name) {
            return Err(unknown(
                location,
                name,
                &known,
                "valid names are the CPG parameters, initial state, solver settings, `force_law` and the model parameters; ",
            ));
        }
        let x: f64 = value
            .trim()
            .parse()
            .map_err(|_| err(format!("`{name}` needs a number, found `{value}`")))?;
        if !x.is_finite() {
            return Err(err(format!(
                "`{name}` must be a finite number, found `{value}`"
            )));
        }
        if GAIT_NAMES.contains(&name) {
            apply_gait(&mut self.gait, name, x).map_err(err)?;
            return Ok(());
        }
        if let Some(i) = INITIAL_NAMES.iter().position(|n| *n == name) {
            // Angles and angular rates in degrees at this interface.
            let v = if i % 6 >= 3 { x.to_radians() } else { x };
            if i < 6 {
                self.initial.q[i] = v;
            } else {
                self.initial.qd[i - 6] = v;
            }
            return Ok(());
        }
        match name {
            "duration" => self.settings.duration = x,
            "rtol" => self.settings.rtol = x,
            "atol" => self.settings.atol = x,
            "output_interval" => self.settings.output_interval = x,
            "gamma" => self.model.gains.gamma = x,
            "eta" => self.model.gains.eta = x,
            "mu" => {
                for i in 0..3 {
                    for j in 0..3 {
                        self.model.gains.mu[i][j] = if i == j { 0.0 } else { x };
                    }
                }
            }
            _ => self.model.params.set(name, x).map_err(err)?,
        }
        Ok(())
    }

    /// Reject values no run can use.
    pub fn validate(&self, location: &str) -> Result<(), ScenarioError> {
        let err = |message: String| {
            Err(ScenarioError {
                location: location.to_string(),
                message,
            })
        };
        let s = &self.settings;
        for (name, v) in [
            ("duration", s.duration),
            ("rtol", s.rtol),
            ("atol", s.atol),
            ("output_interval", s.output_interval),
        ] {
            if v.is_nan() || v <= 0.0 || !v.is_finite() {
                return err(format!("`{name}` must be positive, found {v}"));
            }
        }
        if s.rtol >= 1.0 {
            return err(format!("`rtol` must be below 1, found {}", s.rtol));
        }
        for (t, g) in
            std::iter::once((0.0, &self.gait)).chain(self.changes.iter().map(|(t, g)| (*t, g)))
        {
            if !t.is_finite() || t < 0.0 {
                return err(format!("a gait change time must be >= 0, found {t}"));
            }
            for (k, f) in ["f_L", "f_R", "f_T"].iter().zip(g.f) {
                if f.is_nan() || f <= 0.0 {
                    return err(format!("frequency `{k}` must be positive, found {f} Hz"));
                }
            }
        }
        let gains: &Gains = &self.model.gains;
        if gains.gamma.is_nan() || gains.gamma <= 0.0 || gains.eta.is_nan() || gains.eta <= 0.0 {
            return err("the CPG gains `gamma` and `eta` must be positive".into());
        }
        if let Err(e) = Schedule::new(self.gait, self.changes.clone()) {
            return err(format!("invalid gait changes: {e}"));
        }
        let p: &Parameters = &self.model.params;
        for (name, v) in generated::PARAMETER_NAMES.iter().zip(p.values()) {
            let positive = name.starts_with("m_") || name.starts_with("I_");
            if positive && (v.is_nan() || v <= 0.0) {
                return err(format!(
                    "model parameter `{name}` (a mass or inertia) must be positive, found {v}"
                ));
            }
        }
        Ok(())
    }

    /// The gait schedule of this scenario.
    pub fn schedule(&self) -> Schedule {
        Schedule::new(self.gait, self.changes.clone()).expect("validated scenario")
    }

    /// A scenario file that reproduces this scenario exactly.
    pub fn to_toml(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let g = &self.gait;
        let _ = writeln!(
            s,
            "# boxfish scenario, written by `boxfish`; rerun with `boxfish simulate THIS_FILE`."
        );
        let _ = writeln!(
            s,
            "name = {:?}\ndescription = {:?}",
            self.name, self.description
        );
        let _ = writeln!(s, "force_law = {:?}\n", self.model.laws.fin_law.name());
        let st = &self.settings;
        let _ = writeln!(
            s,
            "[solver]\nduration = {:?}\nrtol = {:?}\natol = {:?}\noutput_interval = {:?}\n",
            st.duration, st.rtol, st.atol, st.output_interval
        );
        let _ = writeln!(s, "[gait] # Hz and degrees");
        write_gait(&mut s, g);
        for (t, c) in &self.changes {
            let _ = writeln!(s, "\n[[gait_change]]\nt = {t:?}");
            write_gait(&mut s, c);
        }
        let _ = writeln!(s, "\n[initial] # m, m/s, degrees, deg/s");
        for (i, n) in INITIAL_NAMES.iter().enumerate() {
            let v = if i < 6 {
                self.initial.q[i]
            } else {
                self.initial.qd[i - 6]
            };
            let v = if i % 6 >= 3 { v.to_degrees() } else { v };
            let _ = writeln!(s, "{n} = {v:?}");
        }
        let gn = &self.model.gains;
        let _ = writeln!(
            s,
            "\n[cpg_gains]\ngamma = {:?}\neta = {:?}\nmu = {:?}",
            gn.gamma, gn.eta, gn.mu[0][1]
        );
        let _ = writeln!(s, "\n[parameters] # SI, by spec name");
        for (n, v) in generated::PARAMETER_NAMES
            .iter()
            .zip(self.model.params.values())
        {
            let _ = writeln!(s, "{n} = {v:?}");
        }
        s
    }
}

fn write_gait(s: &mut String, g: &Gait) {
    use std::fmt::Write;
    for (i, fin) in ["L", "R", "T"].iter().enumerate() {
        let _ = writeln!(
            s,
            "f_{fin} = {:?}\nK_{fin} = {:?}\nX_{fin} = {:?}",
            g.f[i],
            g.amplitude[i].to_degrees(),
            g.offset[i].to_degrees()
        );
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// The 1-based line where `key = ...` first appears, for messages.
fn key_line(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
                || l.trim() == format!("[{key}]")
                || l.trim() == format!("[[{key}]]")
        })
        .map(|i| i + 1)
}

fn unknown(location: &str, name: &str, known: &[&str], context: &str) -> ScenarioError {
    let hint = match boxfish_model_spec::nearest(name, known.iter().copied()) {
        Some(n) => format!("did you mean `{n}`?"),
        None => format!("{context}see `boxfish simulate --help`"),
    };
    ScenarioError {
        location: location.to_string(),
        message: format!("unknown name `{name}`; {hint}"),
    }
}

fn apply_gait(g: &mut Gait, name: &str, x: f64) -> Result<(), String> {
    let fin = |s: &str| match s {
        "L" => LEFT,
        "R" => RIGHT,
        _ => TAIL,
    };
    match name {
        "f" => g.f = [x; 3],
        _ => {
            let (kind, which) = name
                .split_once('_')
                .ok_or_else(|| format!("unknown gait name `{name}`"))?;
            let i = fin(which);
            match kind {
                "f" => g.f[i] = x,
                "K" => g.amplitude[i] = x.to_radians(),
                "X" => g.offset[i] = x.to_radians(),
                _ => return Err(format!("unknown gait name `{name}`")),
            }
        }
    }
    Ok(())
}

/// A scenario from the command line: a built-in name, or a scenario file's path.
pub fn load(arg: Option<&str>) -> Result<Scenario, ScenarioError> {
    let arg = arg.unwrap_or("forward");
    if let Some(s) = Scenario::builtin(arg) {
        return Ok(s);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(ScenarioError {
            location: arg.to_string(),
            message: format!(
                "no such scenario file, and not a built-in scenario ({})",
                BUILTINS.join(", ")
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        location: arg.to_string(),
        message: format!("cannot read the scenario file: {e}"),
    })?;
    Scenario::from_toml(arg, &text)
}
