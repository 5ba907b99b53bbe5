//! What the search is asked for on the command line (the box `--vary`, the
//! `--objective`, the `--constraint`s, parsed), the measures they may
//! name, and the cost of a run's outcome.

use crate::measure::Settled;
use crate::measure::table;
use crate::sweep::point::Outcome;

/// Cost of a feasible point is its objective; an infeasible one costs this
/// plus its violations.
pub const PENALTY: f64 = 1e6;
/// Cost of a run that did not settle or lacks the objective's measure.
pub const UNSETTLED_COST: f64 = 2e6;
/// Cost of a failed run.
pub const FAILED_COST: f64 = 3e6;

/// One `--vary NAME=LOW:HIGH`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    pub name: String,
    pub low: f64,
    pub high: f64,
}

/// Parse `NAME=LOW:HIGH` (LOW < HIGH, both finite).
pub fn parse_vary(spec: &str) -> Result<Vary, String> {
    let bad = |m: &str| format!("--vary {spec}: {m}");
    let (name, range) = spec
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=LOW:HIGH, e.g. f=0.5:3"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| bad("expected NAME=LOW:HIGH, e.g. f=0.5:3"))?;
    let num = |s: &str, what: &str| -> Result<f64, String> {
        match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(bad(&format!(
                "the {what} `{}` is not a finite number",
                s.trim()
            ))),
        }
    };
    let (low, high) = (num(lo, "low bound")?, num(hi, "high bound")?);
    if low >= high {
        return Err(bad("the low bound must be below the high bound"));
    }
    Ok(Vary {
        name: name.trim().to_string(),
        low,
        high,
    })
}

/// What is optimised.
#[derive(Debug, Clone, PartialEq)]
pub enum Objective {
    Maximize(String),
    Minimize(String),
    /// Bring the measure to a value: minimise `|v - value|`.
    Target {
        key: String,
        value: f64,
    },
}

impl Objective {
    pub fn key(&self) -> &str {
        match self {
            Objective::Maximize(k) | Objective::Minimize(k) | Objective::Target { key: k, .. } => k,
        }
    }

    /// The objective as written on the command line.
    pub fn describe(&self) -> String {
        match self {
            Objective::Maximize(k) => format!("max:{k}"),
            Objective::Minimize(k) => format!("min:{k}"),
            Objective::Target { key, value } => format!("{key}={value:?}"),
        }
    }
}

/// Parse `--objective`: `speed` (maximise `mean_speed`), `cost-of-transport`
/// (minimise `cost_of_transport`), `radius=R` (turning radius R m), or any
/// key as `max:KEY`, `min:KEY` or `KEY=VALUE`.
pub fn parse_objective(text: &str) -> Result<Objective, String> {
    let t = text.trim();
    let bad = |m: String| format!("--objective {t}: {m}");
    if t == "speed" {
        return Ok(Objective::Maximize("mean_speed".into()));
    }
    if t == "cost-of-transport" {
        return Ok(Objective::Minimize("cost_of_transport".into()));
    }
    if let Some(k) = t.strip_prefix("max:") {
        return Ok(Objective::Maximize(k.trim().into()));
    }
    if let Some(k) = t.strip_prefix("min:") {
        return Ok(Objective::Minimize(k.trim().into()));
    }
    if let Some((k, v)) = t.split_once('=') {
        let key = match k.trim() {
            "radius" => "turning_radius".to_string(),
            other => other.to_string(),
        };
        let value: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| bad(format!("`{}` is not a finite number", v.trim())))?;
        return Ok(Objective::Target { key, value });
    }
    Err(bad(
        "expected speed, cost-of-transport, radius=R, max:KEY, min:KEY or KEY=VALUE".into(),
    ))
}

/// `KEY<=VALUE` or `KEY>=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    pub key: String,
    /// `true` for `<=`.
    pub at_most: bool,
    pub value: f64,
}

impl Constraint {
    pub fn describe(&self) -> String {
        format!(
            "{}{}{:?}",
            self.key,
            if self.at_most { "<=" } else { ">=" },
            self.value
        )
    }

    /// How far `v` is outside the bound, relative to the bound (0 inside).
    fn violation(&self, v: f64) -> f64 {
        let excess = if self.at_most {
            v - self.value
        } else {
            self.value - v
        };
        (excess.max(0.0) / self.value.abs().max(1e-9)).min(0.1 * PENALTY)
    }
}

/// Parse `--constraint KEY<=VALUE` (or `>=`).
pub fn parse_constraint(text: &str) -> Result<Constraint, String> {
    let t = text.trim();
    let (k, v, at_most) = if let Some((k, v)) = t.split_once("<=") {
        (k, v, true)
    } else if let Some((k, v)) = t.split_once(">=") {
        (k, v, false)
    } else {
        return Err(format!(
            "--constraint {t}: expected KEY<=VALUE or KEY>=VALUE, e.g. mean_thrust<=0.1"
        ));
    };
    let value = v
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("--constraint {t}: `{}` is not a finite number", v.trim()))?;
    Ok(Constraint {
        key: k.trim().to_string(),
        at_most,
        value,
    })
}

/// The keys an objective or a constraint may name: every settled measure's
/// key, then the sweep's columns ([`table::settled_names`]).
pub fn available_keys() -> Vec<String> {
    table::settled_names()
}

/// A run's measure `key` (a key in SI, or a sweep column in its units);
/// `None` when the run has none (e.g. no turning circle) or no measure
/// has that name.
pub fn measure(m: &Settled, key: &str) -> Option<f64> {
    table::settled_value(key, m).flatten()
}

pub(crate) fn check_key(key: &str, flag: &str) -> Result<(), String> {
    let keys = available_keys();
    if keys.iter().any(|k| k == key) {
        return Ok(());
    }
    let hint = boxfish_model_spec::nearest(key, keys.iter().map(String::as_str))
        .map_or(String::new(), |n| format!("did you mean `{n}`? "));
    Err(format!(
        "{flag}: no run measures `{key}`; {hint}the available keys are {}",
        keys.join(", ")
    ))
}

/// One evaluation's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Feasible,
    Infeasible,
    Unsettled,
    Failed,
}

impl Verdict {
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Verdict::Feasible => "feasible",
            Verdict::Infeasible => "infeasible",
            Verdict::Unsettled => "unsettled",
            Verdict::Failed => "failed",
        }
    }
}

/// A point's cost and verdict, from its outcome.
pub fn cost(
    outcome: &Outcome,
    objective: &Objective,
    constraints: &[Constraint],
) -> (f64, Verdict, Option<f64>) {
    let m = match outcome {
        Outcome::Failed(_) => return (FAILED_COST, Verdict::Failed, None),
        Outcome::Ok(m) => m,
    };
    let value = measure(m, objective.key());
    let Some(v) = value.filter(|_| m.steady_from.is_some()) else {
        return (UNSETTLED_COST, Verdict::Unsettled, value);
    };
    let c = match objective {
        Objective::Maximize(_) => -v,
        Objective::Minimize(_) => v,
        Objective::Target { value: r, .. } => (v - r).abs(),
    };
    let violation: f64 = constraints
        .iter()
        .map(|k| measure(m, &k.key).map_or(1.0, |x| k.violation(x)))
        .sum();
    if violation > 0.0 {
        (PENALTY + violation, Verdict::Infeasible, Some(v))
    } else {
        (c, Verdict::Feasible, Some(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_flags() {
        assert_eq!(
            parse_vary("f=0.5:3").unwrap(),
            Vary {
                name: "f".into(),
                low: 0.5,
                high: 3.0
            }
        );
        assert!(parse_vary("f=3:0.5").is_err());
        assert!(parse_vary("f=0.5").is_err());
        assert!(parse_vary("f=a:3").is_err());
        assert_eq!(
            parse_objective("speed").unwrap(),
            Objective::Maximize("mean_speed".into())
        );
        assert_eq!(
            parse_objective("cost-of-transport").unwrap(),
            Objective::Minimize("cost_of_transport".into())
        );
        assert_eq!(
            parse_objective("radius=1.5").unwrap(),
            Objective::Target {
                key: "turning_radius".into(),
                value: 1.5
            }
        );
        assert_eq!(
            parse_objective("min:sway").unwrap(),
            Objective::Minimize("sway".into())
        );
        assert!(parse_objective("fast").is_err());
        let c = parse_constraint("mean_thrust<=0.2").unwrap();
        assert!(c.at_most && c.key == "mean_thrust" && c.value == 0.2);
        assert!(!parse_constraint("mean_speed >= 0.1").unwrap().at_most);
        assert!(parse_constraint("mean_speed<0.1").is_err());
    }

    #[test]
    fn keys_come_from_the_summary_and_the_sweep_row() {
        let keys = available_keys();
        for k in [
            "mean_speed",
            "turning_radius",
            "yaw_p2p",
            "mean_speed_m_s",
            "sway_m",
        ] {
            assert!(keys.iter().any(|x| x == k), "{k} in {keys:?}");
        }
        assert!(!keys.iter().any(|x| x == "status" || x == "wall_s"));
    }
}
