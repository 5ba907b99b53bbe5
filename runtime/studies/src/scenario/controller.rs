//! A scenario's `[controller]` table: what a closed-loop run steers to and
//! the law's gains, parsed and checked (the law itself is
//! [`crate::control`]).

use std::fmt::Write as _;

use boxfish_sim::robot::Robot;

use super::ScenarioError;
use super::vocabulary::input_short_names;

/// What the controller steers to.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A fixed heading, deg.
    Heading(f64),
    /// Waypoints `(X, Y)`, m, and the switching radius, m.
    Waypoints { points: Vec<[f64; 2]>, radius: f64 },
}

/// A scenario's `[controller]` table, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    pub target: Target,
    /// The input whose offset the controller drives (index into the model's inputs).
    pub input: usize,
    /// Proportional gain, deg of offset per deg of heading error.
    pub kp: f64,
    /// Integral gain, deg of offset per deg s of heading error.
    pub ki: f64,
    /// Output limit: `|u| <= limit`, deg.
    pub limit: f64,
    /// Control period, s.
    pub period: f64,
    /// Time the controller starts acting, s.
    pub start: f64,
    /// Half-width of the band the settling time is measured to, deg.
    pub band: f64,
}

/// Shortest control period accepted, s, and most ticks a run may have.
pub const MIN_PERIOD: f64 = 1e-3;
pub const MAX_TICKS: f64 = 1e6;

/// The default settling band, deg **\[choice\]**: the yaw ripple of a beat
/// is averaged away first (see `crate::measure::cycle_mean_heading`); 5 deg is
/// what a boxfish's heading can be held to against that ripple.
pub const DEFAULT_BAND: f64 = 5.0;

/// The keys of a `[controller]` table.
pub const KEYS: &[&str] = &[
    "kind",
    "heading",
    "waypoints",
    "radius",
    "input",
    "kp",
    "ki",
    "limit",
    "period",
    "start",
    "band",
];

impl ControllerSpec {
    /// The default heading controller of a model (the boxfish's tuning:
    /// see docs/control.md), steering to `heading` deg from `start` s.
    pub fn heading(model: &Robot, heading: f64, start: f64) -> ControllerSpec {
        ControllerSpec {
            target: Target::Heading(heading),
            input: model.info().m().saturating_sub(1),
            kp: -3.0,
            ki: -0.05,
            limit: 30.0,
            period: 0.1,
            start,
            band: DEFAULT_BAND,
        }
    }

    /// Parse a `[controller]` table. `at(key)` gives the location of a key
    /// for messages (`FILE:LINE`).
    pub fn from_table(
        model: &Robot,
        table: &toml::Table,
        at: &dyn Fn(&str) -> String,
    ) -> Result<ControllerSpec, ScenarioError> {
        let err = |key: &str, message: String| ScenarioError {
            location: at(key),
            message: format!("[controller] {message}"),
        };
        for key in table.keys() {
            if !KEYS.contains(&key.as_str()) {
                let hint = match boxfish_model_spec::nearest(key, KEYS.iter().copied()) {
                    Some(n) => format!("did you mean `{n}`?"),
                    None => format!("the keys are {}", KEYS.join(", ")),
                };
                return Err(err(key, format!("unknown key `{key}`; {hint}")));
            }
        }
        let number = |key: &str| -> Result<Option<f64>, ScenarioError> {
            match table.get(key) {
                None => Ok(None),
                Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
                Some(toml::Value::Float(f)) if f.is_finite() => Ok(Some(*f)),
                Some(v) => Err(err(
                    key,
                    format!("`{key}` must be a finite number, found {v}"),
                )),
            }
        };
        let kind = match table.get("kind") {
            None => "heading".to_string(),
            Some(toml::Value::String(s)) => s.clone(),
            Some(v) => {
                return Err(err(
                    "kind",
                    format!("`kind` must be \"heading\" or \"waypoints\", found {v}"),
                ));
            }
        };
        let target = match kind.as_str() {
            "heading" => {
                if table.contains_key("waypoints") {
                    return Err(err(
                        "waypoints",
                        "`waypoints` needs kind = \"waypoints\"".into(),
                    ));
                }
                let h = number("heading")?.ok_or_else(|| {
                    err(
                        "kind",
                        "a heading controller needs `heading` (deg), e.g. heading = 90".into(),
                    )
                })?;
                Target::Heading(h)
            }
            "waypoints" => {
                let list = match table.get("waypoints") {
                    Some(toml::Value::Array(a)) if !a.is_empty() => a,
                    Some(_) => {
                        return Err(err(
                            "waypoints",
                            "`waypoints` must be a non-empty list of [X, Y] pairs (m)".into(),
                        ));
                    }
                    None => {
                        return Err(err(
                            "kind",
                            "a waypoints controller needs `waypoints = [[X, Y], ...]` (m)".into(),
                        ));
                    }
                };
                let mut points = Vec::new();
                for (i, p) in list.iter().enumerate() {
                    let xy: Option<Vec<f64>> = p.as_array().and_then(|a| {
                        a.iter()
                            .map(|v| match v {
                                toml::Value::Integer(i) => Some(*i as f64),
                                toml::Value::Float(f) if f.is_finite() => Some(*f),
                                _ => None,
                            })
                            .collect()
                    });
                    match xy.as_deref() {
                        Some(&[x, y]) => points.push([x, y]),
                        _ => {
                            return Err(err(
                                "waypoints",
                                format!(
                                    "waypoint {} must be a pair of finite numbers [X, Y] (m), found {p}",
                                    i + 1
                                ),
                            ));
                        }
                    }
                }
                let radius = number("radius")?.unwrap_or(0.3);
                if radius <= 0.0 {
                    return Err(err(
                        "radius",
                        format!("`radius` must be positive, found {radius} m"),
                    ));
                }
                Target::Waypoints { points, radius }
            }
            other => {
                return Err(err(
                    "kind",
                    format!("unknown kind `{other}`; expected \"heading\" or \"waypoints\""),
                ));
            }
        };
        if matches!(target, Target::Heading(_)) && table.contains_key("radius") {
            return Err(err("radius", "`radius` needs kind = \"waypoints\"".into()));
        }
        let mut spec = ControllerSpec::heading(model, 0.0, 0.0);
        spec.target = target;
        if let Some(v) = table.get("input") {
            let short = input_short_names(model);
            let name = v.as_str().ok_or_else(|| {
                err(
                    "input",
                    format!(
                        "`input` must be the name of an input ({})",
                        short.join(", ")
                    ),
                )
            })?;
            spec.input = short.iter().position(|s| s == name).ok_or_else(|| {
                let hint = boxfish_model_spec::nearest(name, short.iter().map(String::as_str))
                    .map_or(String::new(), |n| format!(" did you mean `{n}`?"));
                err(
                    "input",
                    format!(
                        "unknown input `{name}`; the inputs are {}.{hint}",
                        short.join(", ")
                    ),
                )
            })?;
        }
        for (key, slot) in [
            ("kp", &mut spec.kp),
            ("ki", &mut spec.ki),
            ("limit", &mut spec.limit),
            ("period", &mut spec.period),
            ("start", &mut spec.start),
            ("band", &mut spec.band),
        ] {
            if let Some(v) = number(key)? {
                *slot = v;
            }
        }
        spec.check().map_err(|(key, m)| err(key, m))?;
        Ok(spec)
    }

    /// The checks of the values, as `(key, message)`.
    fn check(&self) -> Result<(), (&'static str, String)> {
        if self.limit <= 0.0 {
            return Err((
                "limit",
                format!("`limit` must be positive, found {} deg", self.limit),
            ));
        }
        if self.period < MIN_PERIOD {
            return Err((
                "period",
                format!(
                    "`period` must be at least {MIN_PERIOD} s, found {} s",
                    self.period
                ),
            ));
        }
        if self.start < 0.0 {
            return Err((
                "start",
                format!("`start` must be >= 0, found {} s", self.start),
            ));
        }
        if self.band <= 0.0 {
            return Err((
                "band",
                format!("`band` must be positive, found {} deg", self.band),
            ));
        }
        Ok(())
    }

    /// Checks that need the run's duration: at most [`MAX_TICKS`] ticks.
    pub fn check_duration(&self, duration: f64) -> Result<(), String> {
        if duration / self.period > MAX_TICKS {
            return Err(format!(
                "[controller] a period of {} s over {duration} s would make {:.1e} control ticks (at most {MAX_TICKS:.0e}); raise `period`",
                self.period,
                duration / self.period
            ));
        }
        Ok(())
    }

    /// The `[controller]` table of a scenario file.
    pub fn to_toml(&self, model: &Robot) -> String {
        let mut s = String::from("[controller] # deg, s, m; gains in deg of offset per deg (s)\n");
        match &self.target {
            Target::Heading(h) => {
                let _ = writeln!(s, "kind = \"heading\"\nheading = {h:?}");
            }
            Target::Waypoints { points, radius } => {
                let list: Vec<String> = points
                    .iter()
                    .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
                    .collect();
                let _ = writeln!(
                    s,
                    "kind = \"waypoints\"\nwaypoints = [{}]\nradius = {radius:?}",
                    list.join(", ")
                );
            }
        }
        let short = input_short_names(model);
        let _ = writeln!(
            s,
            "input = {:?}\nkp = {:?}\nki = {:?}\nlimit = {:?}\nperiod = {:?}\nstart = {:?}\nband = {:?}",
            short.get(self.input).map_or("", String::as_str),
            self.kp,
            self.ki,
            self.limit,
            self.period,
            self.start,
            self.band
        );
        s
    }
}
