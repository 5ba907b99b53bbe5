//! The grid of a sweep: its axes parsed from `--grid NAME=VALUES`, its
//! points (the cartesian product, first axis slowest) and a shard's share.

use std::collections::HashSet;

use crate::scenario::{Scenario, settable_names_of};

/// Most values one axis may have, and most runs one sweep may have.
const MAX_AXIS_VALUES: usize = 100_000;
const MAX_RUNS: usize = 10_000_000;

/// Parse `NAME=VALUES`, VALUES being `start:stop:step` or `a,b,c`.
///
/// A range's values are `start + k*step` up to `stop` inclusive (with a
/// tolerance of 1e-6 steps for float rounding), printed with as many
/// decimals as the most precise of the three numbers, so that the same
/// command always writes the same text. A list's items are kept as text
/// (e.g. `force_law=paper,quasi-steady`). The name and the values are
/// checked against the scenario only when the sweep runs.
pub fn parse_grid(spec: &str) -> Result<(String, Vec<String>), String> {
    let (name, values) = spec
        .split_once('=')
        .ok_or_else(|| format!("`{spec}`: a grid is NAME=start:stop:step or NAME=a,b,c"))?;
    let name = name.trim();
    if name.is_empty() || name.contains(|c: char| c.is_whitespace() || c == ',' || c == '"') {
        return Err(format!(
            "`{spec}`: the grid needs a parameter name before `=`"
        ));
    }
    let values = values.trim();
    if values.is_empty() {
        return Err(format!("`{spec}`: no values after `{name}=`"));
    }
    let out = if values.contains(':') {
        parse_range(values).map_err(|e| format!("`{spec}`: {e}"))?
    } else {
        let items: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
        if let Some(i) = items.iter().position(|v| v.is_empty()) {
            return Err(format!("`{spec}`: value {} of the list is empty", i + 1));
        }
        if let Some(v) = items
            .iter()
            .find(|v| v.contains(|c: char| c == '"' || c.is_whitespace()))
        {
            return Err(format!("`{spec}`: the value `{v}` has a quote or a space"));
        }
        let mut seen = HashSet::new();
        if let Some(v) = items.iter().find(|v| !seen.insert(v.as_str())) {
            return Err(format!("`{spec}`: the value `{v}` is listed twice"));
        }
        if items.len() > MAX_AXIS_VALUES {
            return Err(format!("`{spec}`: more than {MAX_AXIS_VALUES} values"));
        }
        items
    };
    Ok((name.to_string(), out))
}

fn parse_range(text: &str) -> Result<Vec<String>, String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    if parts.len() != 3 {
        return Err("a range is start:stop:step (three numbers)".into());
    }
    let num = |what: &str, s: &str| -> Result<f64, String> {
        let x: f64 = s
            .parse()
            .map_err(|_| format!("the range's {what} `{s}` is not a number"))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("the range's {what} `{s}` is not finite"))
        }
    };
    let (start, stop, step) = (
        num("start", parts[0])?,
        num("stop", parts[1])?,
        num("step", parts[2])?,
    );
    if step <= 0.0 {
        return Err(format!("the step must be positive, found {}", parts[2]));
    }
    if stop < start {
        return Err(format!(
            "the stop {} is below the start {}",
            parts[1], parts[0]
        ));
    }
    let steps = ((stop - start) / step + 1e-6).floor();
    if !(steps.is_finite() && steps < MAX_AXIS_VALUES as f64) {
        return Err(format!("the range has more than {MAX_AXIS_VALUES} values"));
    }
    let decimals = parts.iter().map(|p| decimals(p)).max().unwrap_or(0);
    let values = (0..=steps as usize)
        .map(|k| {
            let v = start + k as f64 * step;
            let s = format!("{v:.decimals$}");
            // No "-0.0" from rounding.
            if s.parse::<f64>() == Ok(0.0) {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        })
        .collect::<Vec<_>>();
    let mut seen = HashSet::new();
    if values.iter().any(|v| !seen.insert(v.clone())) {
        return Err("the step is too small for the values to differ as printed".into());
    }
    Ok(values)
}

/// Decimals needed to print the number `s` as written (`0.25` -> 2,
/// `1e-3` -> 3, `2.5e1` -> 0), at most 12.
fn decimals(s: &str) -> usize {
    let lower = s.to_ascii_lowercase();
    let (mantissa, exp) = match lower.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i64>().unwrap_or(0)),
        None => (lower.clone(), 0),
    };
    let frac = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i64;
    (frac - exp).clamp(0, 12) as usize
}

/// One grid point: the value text of every axis.
pub(crate) type Point = Vec<String>;

/// The grid's points in order (first axis slowest).
pub(crate) fn points(grid: &[(String, Vec<String>)]) -> Vec<Point> {
    let mut out: Vec<Point> = vec![Vec::new()];
    for (_, values) in grid {
        out = out
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(v.clone());
                    q
                })
            })
            .collect();
    }
    out
}

/// The axes of `--grid NAME=VALUES` items, every name checked against
/// what `base` accepts (a bad value is not an error here: it becomes a
/// failed row). The error is an input error's message.
pub fn grid_axes(specs: &[String], base: &Scenario) -> Result<Vec<(String, Vec<String>)>, String> {
    let grid = specs
        .iter()
        .map(|g| parse_grid(g).map_err(|e| format!("--grid {g}: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let known = settable_names_of(&base.model);
    for (g, (name, _)) in specs.iter().zip(&grid) {
        if !known.iter().any(|k| k == name) {
            let hint = boxfish_model_spec::nearest(name, known.iter().map(String::as_str))
                .map_or_else(
                    || "; `boxfish simulate --help` lists the names".to_string(),
                    |n| format!("; did you mean `{n}`?"),
                );
            return Err(format!("--grid {g}: unknown name `{name}`{hint}"));
        }
    }
    Ok(grid)
}

/// The grid points of this shard, with their index in the whole grid,
/// after checking the grid and the shard.
pub(crate) fn shard_points(
    base: &Scenario,
    grid: &[(String, Vec<String>)],
    shard: Option<(usize, usize)>,
) -> Result<Vec<(usize, Point)>, String> {
    if grid.is_empty() {
        return Err("a sweep needs at least one grid axis (--grid NAME=VALUES)".into());
    }
    let names: Vec<&str> = grid.iter().map(|(n, _)| n.as_str()).collect();
    let known = settable_names_of(&base.model);
    for (i, (name, values)) in grid.iter().enumerate() {
        if names[..i].contains(&name.as_str()) {
            return Err(format!("the grid names `{name}` twice"));
        }
        if !known.iter().any(|k| k == name) {
            let hint = boxfish_model_spec::nearest(name, known.iter().map(String::as_str))
                .map_or(String::new(), |n| format!("; did you mean `{n}`?"));
            return Err(format!("the grid sweeps an unknown name `{name}`{hint}"));
        }
        if values.is_empty() {
            return Err(format!("the grid axis `{name}` has no values"));
        }
    }
    let n_runs = grid
        .iter()
        .try_fold(1usize, |acc, (_, v)| acc.checked_mul(v.len()));
    match n_runs {
        Some(n) if n <= MAX_RUNS => {}
        _ => return Err(format!("the grid has more than {MAX_RUNS} points")),
    }
    let (shard_i, shard_n) = shard.unwrap_or((1, 1));
    if shard_n == 0 || shard_i == 0 || shard_i > shard_n {
        return Err(format!("--shard {shard_i}/{shard_n}: needs 1 <= I <= N"));
    }
    Ok(points(grid)
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % shard_n == shard_i - 1)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_follow_the_written_number() {
        assert_eq!(decimals("0.25"), 2);
        assert_eq!(decimals("3"), 0);
        assert_eq!(decimals("1e-3"), 3);
        assert_eq!(decimals("2.5e1"), 0);
        assert_eq!(decimals("1.25E-1"), 3);
    }

    #[test]
    fn points_are_the_product_first_axis_slowest() {
        let g = vec![
            ("a".to_string(), vec!["1".to_string(), "2".to_string()]),
            (
                "b".to_string(),
                vec!["x".to_string(), "y".to_string(), "z".to_string()],
            ),
        ];
        let p = points(&g);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], ["1", "x"]);
        assert_eq!(p[1], ["1", "y"]);
        assert_eq!(p[5], ["2", "z"]);
    }
}
