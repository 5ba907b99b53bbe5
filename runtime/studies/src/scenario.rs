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

use boxfish_sim::cpg::{Gait, Schedule};
use boxfish_sim::model::Model;
use boxfish_sim::simulate::{Initial, Settings};

use crate::control::ControllerSpec;

/// The model a scenario runs when it names none.
pub const DEFAULT_MODEL: &str = "boxfish";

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

const SETTING_NAMES: &[&str] = &["duration", "rtol", "atol", "output_interval"];
const GAIN_NAMES: &[&str] = &["gamma", "eta", "mu"];
/// The settable name that applies one of the model's presets.
pub const PRESET: &str = "preset";
/// The historical name of a model's first selector (the boxfish's fin law).
pub const FIRST_SELECTOR_ALIAS: &str = "force_law";

/// The short name of each input in the gait vocabulary: the input names
/// without the prefix they all share up to an `_` (`theta_L` -> `L`,
/// `theta_2` -> `2`), or the whole name when there is none.
pub fn input_short_names(model: &Model) -> Vec<String> {
    let inputs = model.info().inputs;
    let prefix = match inputs.first().and_then(|i| i.rfind('_')) {
        Some(at) if inputs.len() > 1 => {
            let p = &inputs[0][..=at];
            if inputs.iter().all(|i| i.starts_with(p) && i.len() > p.len()) {
                p.len()
            } else {
                0
            }
        }
        _ => 0,
    };
    inputs.iter().map(|i| i[prefix..].to_string()).collect()
}

/// The gait names of a model: `f`, then per input `f_I`, `K_I`, `X_I`,
/// `lag_I` (Hz and degrees).
pub fn gait_names(model: &Model) -> Vec<String> {
    let short = input_short_names(model);
    let mut v = vec!["f".to_string()];
    for kind in ["f", "K", "X", "lag"] {
        v.extend(short.iter().map(|i| format!("{kind}_{i}")));
    }
    v
}

/// The initial-state names: `NAME0` of every coordinate and rate.
pub fn initial_names(model: &Model) -> Vec<String> {
    let info = model.info();
    info.coordinates
        .iter()
        .chain(info.rates)
        .map(|c| format!("{c}0"))
        .collect()
}

/// Every name `--set` and scenario files accept for a model, for messages
/// and completion: gait, initial state, solver, CPG gains, selectors
/// (and `force_law` for the first), model parameters.
pub fn settable_names_of(model: &Model) -> Vec<String> {
    let info = model.info();
    let mut v = gait_names(model);
    v.extend(initial_names(model));
    v.extend(SETTING_NAMES.iter().map(|s| s.to_string()));
    v.extend(GAIN_NAMES.iter().map(|s| s.to_string()));
    if !info.selectors.is_empty() {
        v.push(FIRST_SELECTOR_ALIAS.to_string());
    }
    if !info.presets.is_empty() {
        v.push(PRESET.to_string());
    }
    v.extend(info.selectors.iter().map(|s| s.name.to_string()));
    v.extend(info.parameters.iter().map(|p| p.name.to_string()));
    v
}

/// [`settable_names_of`] the default model.
pub fn settable_names() -> Vec<String> {
    settable_names_of(&Model::boxfish())
}

/// Names of the built-in scenarios of every model.
pub const BUILTINS: &[&str] = &["forward", "turning"];

/// Names of the built-in scenarios of a model: [`BUILTINS`] and its own
/// ([`crate::builtins::own_names`]).
pub fn builtin_names(model: &str) -> Vec<&'static str> {
    let mut v = BUILTINS.to_vec();
    v.extend(crate::builtins::own_names(model));
    v
}

impl Scenario {
    /// A built-in scenario of the default model (the boxfish).
    pub fn builtin(name: &str) -> Option<Scenario> {
        Scenario::builtin_of(DEFAULT_MODEL, name).ok().flatten()
    }

    /// A built-in scenario of a model: the model's own (see
    /// [`crate::builtins`]), else the generic one: `forward` beats every
    /// input at 1 Hz and 20 deg, `turning` adds a 20 deg offset on the last.
    pub fn builtin_of(model: &str, name: &str) -> Result<Option<Scenario>, String> {
        let m = Model::new(model)?;
        if let Some(s) = crate::builtins::scenario(&m, name) {
            return Ok(Some(s));
        }
        let k = 20f64.to_radians();
        let n = m.info().m();
        let mut gait = m.still_gait();
        gait.amplitude = vec![k; n];
        let initial = Initial::zero(m.info().n());
        let (gait, description) = match name {
            "forward" => (gait, "every input beating at 1 Hz, 20 deg, in phase"),
            "turning" => (
                gait.with_offset(n.saturating_sub(1), k),
                "every input beating at 1 Hz, 20 deg, the last offset by 20 deg",
            ),
            _ => return Ok(None),
        };
        Ok(Some(Scenario {
            name: name.into(),
            description: description.into(),
            settings: Settings::default(),
            gait,
            changes: Vec::new(),
            initial,
            model: m,
            preset: None,
            controller: None,
        }))
    }

    /// Load a scenario file. A file may name its model (`model = "..."`,
    /// else `default_model`) and start from a built-in (`base = "forward"`);
    /// every other key is a settable name, at the top level or in any table
    /// (`[gait]`, `[initial]`, `[parameters]`, ...), plus `[[gait_change]]`
    /// entries with their time `t`.
    pub fn from_toml(
        path: &str,
        text: &str,
        default_model: &str,
    ) -> Result<Scenario, ScenarioError> {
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
        let string_key = |key: &str, what: &str| match table.get(key) {
            Some(toml::Value::String(b)) => Ok(Some(b.clone())),
            Some(_) => Err(ScenarioError {
                location: at(key),
                message: format!("`{key}` must be {what}"),
            }),
            None => Ok(None),
        };
        let model = string_key("model", "the name of a model, e.g. \"boxfish\"")?
            .unwrap_or_else(|| default_model.to_string());
        let base = string_key("base", "the name of a built-in scenario, e.g. \"forward\"")?
            .unwrap_or_else(|| "forward".to_string());
        let mut sc = Scenario::builtin_of(&model, &base)
            .map_err(|message| ScenarioError {
                location: at("model"),
                message,
            })?
            .ok_or_else(|| ScenarioError {
                location: at("base"),
                message: format!(
                    "unknown base scenario `{base}`; built-ins are {}",
                    builtin_names(&model).join(", ")
                ),
            })?;
        sc.name = std::path::Path::new(path)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario")
            .to_string();
        // A preset first, so that every other key of the file overrides it.
        if let Some(p) = string_key(PRESET, "the name of a model preset")? {
            sc.set_at(&at(PRESET), PRESET, &p)?;
        }
        let gait_vocabulary = gait_names(&sc.model);
        type Change = (f64, Vec<(String, f64, String)>);
        let mut changes: Vec<Change> = Vec::new();
        for (key, value) in &table {
            let loc = at(key);
            match (key.as_str(), value) {
                ("base" | "model" | PRESET, _) => {}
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
                            } else if gait_vocabulary.contains(k) {
                                sets.push((k.clone(), x, kl));
                            } else {
                                return Err(unknown(
                                    &kl,
                                    k,
                                    &gait_vocabulary,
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
                ("controller", toml::Value::Table(t)) => {
                    let within = |k: &str| match key_line_in(text, "controller", k) {
                        Some(l) => format!("{path}:{l}"),
                        None => loc.clone(),
                    };
                    sc.controller = Some(ControllerSpec::from_table(&sc.model, t, &within)?);
                }
                ("controller", _) => {
                    return Err(ScenarioError {
                        location: loc,
                        message: "`controller` must be a table ([controller])".into(),
                    });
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
        let mut g = sc.gait.clone();
        let short = input_short_names(&sc.model);
        for (t, sets) in changes {
            for (k, x, loc) in sets {
                apply_gait(&mut g, &short, &k, x).map_err(|m| ScenarioError {
                    location: loc,
                    message: m,
                })?;
            }
            sc.changes.push((t, g.clone()));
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
                    message: format!("`{key}` must be a number (or a law name for a selector)"),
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
        let info = self.model.info();
        if name == PRESET {
            return self
                .apply_preset(value.trim().trim_matches('"'))
                .map_err(err);
        }
        let selector = if name == FIRST_SELECTOR_ALIAS {
            info.selectors.first()
        } else {
            info.selectors.iter().find(|s| s.name == name)
        };
        if let Some(sel) = selector {
            let v = value.trim().trim_matches('"');
            return self.model.set_selector(sel.name, v).map_err(|_| {
                err(format!(
                    "unknown force law `{v}`; expected one of {}",
                    sel.options.join(", ")
                ))
            });
        }
        let known = settable_names_of(&self.model);
        if !known.iter().any(|k| k == name) {
            return Err(unknown(
                location,
                name,
                &known,
                "valid names are the CPG parameters, initial state, solver settings, the force-law selectors and the model parameters; ",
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
        if gait_names(&self.model).iter().any(|g| g == name) {
            let short = input_short_names(&self.model);
            apply_gait(&mut self.gait, &short, name, x).map_err(err)?;
            return Ok(());
        }
        if let Some(i) = initial_names(&self.model).iter().position(|n| n == name) {
            let n = info.n();
            // Angles and angular rates in degrees at this interface.
            let v = if info.coordinate_units[i % n] == "rad" {
                x.to_radians()
            } else {
                x
            };
            if i < n {
                self.initial.q[i] = v;
            } else {
                self.initial.qd[i - n] = v;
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
                let m = info.m();
                self.model.gains = boxfish_sim::cpg::Gains {
                    mu: boxfish_sim::cpg::Gains::with_coupling(m, x).mu,
                    ..self.model.gains.clone()
                };
            }
            _ => self.model.set_parameter(name, x).map_err(err)?,
        }
        Ok(())
    }

    /// Set every parameter and selector a model preset names.
    fn apply_preset(&mut self, name: &str) -> Result<(), String> {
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
        let short = input_short_names(&self.model);
        for (t, g) in
            std::iter::once((0.0, &self.gait)).chain(self.changes.iter().map(|(t, g)| (*t, g)))
        {
            if !t.is_finite() || t < 0.0 {
                return err(format!("a gait change time must be >= 0, found {t}"));
            }
            for (k, f) in short.iter().zip(&g.f) {
                if f.is_nan() || *f <= 0.0 {
                    return err(format!("frequency `f_{k}` must be positive, found {f} Hz"));
                }
            }
        }
        if let Some(c) = &self.controller
            && let Err(m) = c.check_duration(s.duration)
        {
            return err(m);
        }
        let gains = &self.model.gains;
        if gains.gamma.is_nan() || gains.gamma <= 0.0 || gains.eta.is_nan() || gains.eta <= 0.0 {
            return err("the CPG gains `gamma` and `eta` must be positive".into());
        }
        if let Err(e) = Schedule::new(self.gait.clone(), self.changes.clone()) {
            return err(format!("invalid gait changes: {e}"));
        }
        for (i, p) in self.model.info().parameters.iter().enumerate() {
            let v = self.model.equations.parameter(i);
            // Masses and inertias, by their dimension.
            let positive = p.unit == "kg" || p.unit == "kg m^2";
            if positive && (v.is_nan() || v <= 0.0) {
                return err(format!(
                    "model parameter `{}` (a mass or inertia) must be positive, found {v}",
                    p.name
                ));
            }
        }
        Ok(())
    }

    /// The gait schedule of this scenario.
    pub fn schedule(&self) -> Schedule {
        Schedule::new(self.gait.clone(), self.changes.clone()).expect("validated scenario")
    }

    /// A scenario file that reproduces this scenario exactly.
    pub fn to_toml(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let info = self.model.info();
        let short = input_short_names(&self.model);
        let _ = writeln!(
            s,
            "# boxfish scenario, written by `boxfish`; rerun with `boxfish simulate THIS_FILE`."
        );
        if info.name != DEFAULT_MODEL {
            let _ = writeln!(s, "model = {:?}", info.name);
        }
        if let Some(p) = &self.preset {
            let _ = writeln!(
                s,
                "# The preset first; the values below are the resolved ones and win.\n{PRESET} = {p:?}"
            );
        }
        let _ = writeln!(
            s,
            "name = {:?}\ndescription = {:?}",
            self.name, self.description
        );
        for (i, sel) in info.selectors.iter().enumerate() {
            let key = if i == 0 {
                FIRST_SELECTOR_ALIAS
            } else {
                sel.name
            };
            let option = sel.options[self.model.equations.selector(i)];
            let _ = writeln!(s, "{key} = {option:?}");
        }
        let _ = writeln!(s);
        let st = &self.settings;
        let _ = writeln!(
            s,
            "[solver]\nduration = {:?}\nrtol = {:?}\natol = {:?}\noutput_interval = {:?}\n",
            st.duration, st.rtol, st.atol, st.output_interval
        );
        let _ = writeln!(s, "[gait] # Hz and degrees");
        write_gait(&mut s, &short, &self.gait);
        for (t, c) in &self.changes {
            let _ = writeln!(s, "\n[[gait_change]]\nt = {t:?}");
            write_gait(&mut s, &short, c);
        }
        let _ = writeln!(s, "\n[initial] # m, m/s, degrees, deg/s");
        let n = info.n();
        for (i, name) in initial_names(&self.model).iter().enumerate() {
            let v = if i < n {
                self.initial.q[i]
            } else {
                self.initial.qd[i - n]
            };
            let v = if info.coordinate_units[i % n] == "rad" {
                v.to_degrees()
            } else {
                v
            };
            let _ = writeln!(s, "{name} = {v:?}");
        }
        let gn = &self.model.gains;
        let mu = gn.mu.first().and_then(|r| r.get(1)).copied().unwrap_or(2.0);
        let _ = writeln!(
            s,
            "\n[cpg_gains]\ngamma = {:?}\neta = {:?}\nmu = {:?}",
            gn.gamma, gn.eta, mu
        );
        let _ = writeln!(s, "\n[parameters] # SI, by spec name");
        for (i, p) in info.parameters.iter().enumerate() {
            let _ = writeln!(s, "{} = {:?}", p.name, self.model.equations.parameter(i));
        }
        if let Some(c) = &self.controller {
            let _ = write!(s, "\n{}", c.to_toml(&self.model));
        }
        s
    }
}

/// One gait's lines: per input `f_I`, `K_I`, `X_I` and, when any is not
/// zero, the lags (so a boxfish file keeps its form).
fn write_gait(s: &mut String, short: &[String], g: &Gait) {
    use std::fmt::Write;
    for (i, name) in short.iter().enumerate() {
        let _ = writeln!(
            s,
            "f_{name} = {:?}\nK_{name} = {:?}\nX_{name} = {:?}",
            g.f[i],
            g.amplitude[i].to_degrees(),
            g.offset[i].to_degrees()
        );
    }
    if g.lag.iter().any(|l| *l != 0.0) {
        for (i, name) in short.iter().enumerate() {
            let _ = writeln!(s, "lag_{name} = {:?}", g.lag[i].to_degrees());
        }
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

/// The 1-based line of `key = ...` inside the table `[table]`, for messages.
fn key_line_in(text: &str, table: &str, key: &str) -> Option<usize> {
    let mut inside = false;
    for (i, l) in text.lines().enumerate() {
        let l = l.trim_start();
        if l.starts_with('[') {
            inside = l.trim_end().split('#').next().map(str::trim) == Some(&format!("[{table}]"));
            continue;
        }
        if inside
            && l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        {
            return Some(i + 1);
        }
    }
    key_line(text, table)
}

fn unknown(location: &str, name: &str, known: &[String], context: &str) -> ScenarioError {
    let hint = match boxfish_model_spec::nearest(name, known.iter().map(String::as_str)) {
        Some(n) => format!("did you mean `{n}`?"),
        None => format!("{context}see `boxfish simulate --help`"),
    };
    ScenarioError {
        location: location.to_string(),
        message: format!("unknown name `{name}`; {hint}"),
    }
}

fn apply_gait(g: &mut Gait, short: &[String], name: &str, x: f64) -> Result<(), String> {
    if name == "f" {
        g.f = vec![x; g.len()];
        return Ok(());
    }
    let (kind, which) = name
        .split_once('_')
        .ok_or_else(|| format!("unknown gait name `{name}`"))?;
    let i = short
        .iter()
        .position(|s| s == which)
        .ok_or_else(|| format!("unknown gait name `{name}`"))?;
    match kind {
        "f" => g.f[i] = x,
        "K" => g.amplitude[i] = x.to_radians(),
        "X" => g.offset[i] = x.to_radians(),
        "lag" => g.lag[i] = x.to_radians(),
        _ => return Err(format!("unknown gait name `{name}`")),
    }
    Ok(())
}

/// A scenario from the command line: a built-in name of `model`, or a
/// scenario file's path (which may name its model; it must agree with an
/// explicit `model`).
pub fn load(arg: Option<&str>, model: Option<&str>) -> Result<Scenario, ScenarioError> {
    let arg = arg.unwrap_or("forward");
    let wanted = model.unwrap_or(DEFAULT_MODEL);
    let bad_model = |message: String| ScenarioError {
        location: "--model".into(),
        message,
    };
    if let Some(s) = Scenario::builtin_of(wanted, arg).map_err(bad_model)? {
        return Ok(s);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(ScenarioError {
            location: arg.to_string(),
            message: format!(
                "no such scenario file, and not a built-in scenario ({})",
                builtin_names(wanted).join(", ")
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        location: arg.to_string(),
        message: format!("cannot read the scenario file: {e}"),
    })?;
    let sc = Scenario::from_toml(arg, &text, wanted)?;
    if let Some(m) = model
        && sc.model.info().name != m
    {
        return Err(bad_model(format!(
            "the scenario file {arg} is for the model `{}`, not `{m}`",
            sc.model.info().name
        )));
    }
    Ok(sc)
}
