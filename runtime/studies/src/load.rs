//! Reading a scenario: a built-in name of a robot, or a scenario file (TOML)
//! that may name its robot, start from a built-in (`base = "forward"`) and
//! set any settable name (see [`crate::scenario::vocabulary`]).

use crate::catalog;
use crate::scenario::vocabulary::{self, PRESET};
use crate::scenario::{ControllerSpec, Scenario, ScenarioError};

/// Load a scenario file. A file may name its robot (`model = "..."`,
/// else `default_model`) and start from a built-in (`base = "forward"`);
/// every other key is a settable name, at the top level or in any table
/// (`[gait]`, `[initial]`, `[parameters]`, ...), plus `[[gait_change]]`
/// entries with their time `t`.
pub fn from_toml(path: &str, text: &str, default_model: &str) -> Result<Scenario, ScenarioError> {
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
    let mut sc = catalog::builtin(&model, &base)
        .map_err(|message| ScenarioError {
            location: at("model"),
            message,
        })?
        .ok_or_else(|| ScenarioError {
            location: at("base"),
            message: format!(
                "unknown base scenario `{base}`; built-ins are {}",
                catalog::names(&model).join(", ")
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
    type Change = (f64, Vec<(vocabulary::Name, f64)>);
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
                        } else {
                            sets.push((gait_name(&sc, &kl, k)?, x));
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
                    message: "`gait_change` must be an array of tables ([[gait_change]])".into(),
                });
            }
            (_, toml::Value::Table(t)) => {
                for (k, v) in t {
                    set_value(&mut sc, &at(k), k, v)?;
                }
            }
            (_, v) => set_value(&mut sc, &loc, key, v)?,
        }
    }
    changes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut g = sc.gait.clone();
    for (t, sets) in changes {
        for (name, x) in sets {
            name.set_gait(&mut g, x);
        }
        sc.changes.push((t, g.clone()));
    }
    sc.validate(path)?;
    Ok(sc)
}

/// The gait name `key` of a `[[gait_change]]`, at `location`.
fn gait_name(sc: &Scenario, location: &str, key: &str) -> Result<vocabulary::Name, ScenarioError> {
    match vocabulary::resolve(&sc.model, key) {
        Ok(name) if name.is_gait() => Ok(name),
        _ => {
            let known = vocabulary::gait_names(&sc.model);
            let hint = match boxfish_model_spec::nearest(key, known.iter().map(String::as_str)) {
                Some(n) => format!("did you mean `{n}`?"),
                None => "a gait change sets only gait names; see `boxfish simulate --help`".into(),
            };
            Err(ScenarioError {
                location: location.to_string(),
                message: format!("unknown name `{key}`; {hint}"),
            })
        }
    }
}

fn set_value(
    sc: &mut Scenario,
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
    sc.set_at(location, key, &text)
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
/// A scenario from the command line: a built-in name of `model`, or a
/// scenario file's path (which may name its model; it must agree with an
/// explicit `model`).
pub fn scenario(arg: Option<&str>, model: Option<&str>) -> Result<Scenario, ScenarioError> {
    let arg = arg.unwrap_or("forward");
    let wanted = model.unwrap_or(catalog::DEFAULT_ROBOT);
    let bad_model = |message: String| ScenarioError {
        location: "--model".into(),
        message,
    };
    if let Some(s) = catalog::builtin(wanted, arg).map_err(bad_model)? {
        return Ok(s);
    }
    let path = std::path::Path::new(arg);
    if !path.exists() {
        return Err(ScenarioError {
            location: arg.to_string(),
            message: format!(
                "no such scenario file, and not a built-in scenario ({})",
                catalog::names(wanted).join(", ")
            ),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        location: arg.to_string(),
        message: format!("cannot read the scenario file: {e}"),
    })?;
    let sc = from_toml(arg, &text, wanted)?;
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
