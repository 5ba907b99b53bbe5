//! The optimiser's output folder: `evaluations.csv` (one row per
//! evaluation, in the sweep's CSV text, resumed on a rerun),
//! `optimize.toml` (what the folder is the result of) and `best.toml` (the
//! best point's scenario).

use std::collections::HashMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::optimize::args::OptimizeArgs;
use crate::optimize::objective::Verdict;
use crate::sweep::csv::{self as sweep_csv, measure_columns, split_csv_line};
use crate::sweep::point::{Outcome, csv_row};
use crate::sweep::resume::{Refusal, open_appending};

/// The value text a point's value is set and recorded with (round-trip exact).
pub(crate) fn text(v: f64) -> String {
    format!("{v:?}")
}

/// A row already in `evaluations.csv`.
pub(crate) struct Record {
    pub(crate) cost: f64,
    pub(crate) verdict: String,
}

/// The header of `evaluations.csv` for these names.
pub fn header(names: &[&str]) -> String {
    let mut cols = vec!["evaluation", "generation"];
    cols.extend(names);
    cols.extend(["cost", "verdict", "objective"]);
    sweep_csv::header(&cols)
}

/// The row (with its newline) of one evaluation: its number, generation,
/// values, cost, verdict and objective value, then the sweep's columns.
pub(crate) fn row(
    index: usize,
    generation: usize,
    point: &[String],
    (cost, verdict, value): (f64, Verdict, Option<f64>),
    outcome: &Outcome,
    wall_s: f64,
) -> String {
    let mut cols = vec![index.to_string(), generation.to_string()];
    cols.extend(point.iter().cloned());
    cols.push(text(cost));
    cols.push(verdict.as_str().into());
    cols.push(value.map_or(String::new(), text));
    csv_row(&cols, outcome, wall_s)
}

/// The record of what an output folder is the result of.
pub(crate) fn record(args: &OptimizeArgs) -> String {
    let mut t = toml::Table::new();
    t.insert("seed".into(), toml::Value::Integer(args.seed as i64));
    t.insert(
        "objective".into(),
        toml::Value::String(args.objective.describe()),
    );
    t.insert(
        "constraints".into(),
        toml::Value::Array(
            args.constraints
                .iter()
                .map(|c| toml::Value::String(c.describe()))
                .collect(),
        ),
    );
    t.insert(
        "vary".into(),
        toml::Value::Array(
            args.vary
                .iter()
                .map(|v| toml::Value::String(format!("{}={:?}:{:?}", v.name, v.low, v.high)))
                .collect(),
        ),
    );
    t.insert(
        "base_scenario".into(),
        toml::Value::String(args.base.to_toml()),
    );
    format!(
        "# The optimisation that wrote evaluations.csv beside this file; a rerun must match it.\n{}",
        toml::to_string(&t).unwrap_or_default()
    )
}

/// Read the rows already in `path` (dropping a torn last line), or create
/// it with its header.
pub(crate) fn open_rows(
    path: &Path,
    head: &str,
    n_names: usize,
) -> Result<(File, HashMap<Vec<String>, Record>), String> {
    let shown = path.display();
    let n_cols = 2 + n_names + 3 + measure_columns().len();
    let mut done = HashMap::new();
    let file = open_appending(path, head, |at, line| {
        let fields = split_csv_line(line);
        let cost = fields.get(2 + n_names).and_then(|c| c.parse::<f64>().ok());
        let (true, Some(cost)) = (fields.len() == n_cols, cost) else {
            return Err(format!(
                "{shown}:{at}: not a row of this optimisation (edited?); choose another --out or remove it"
            ));
        };
        done.insert(
            fields[2..2 + n_names].to_vec(),
            Record {
                cost,
                verdict: fields[3 + n_names].clone(),
            },
        );
        Ok(())
    })
    .map_err(|r| match r {
        Refusal::Io(m) | Refusal::Row(m) => m,
        Refusal::Foreign(_) => format!(
            "{shown} exists and is not an evaluations file of this optimisation; choose another --out or remove it"
        ),
        Refusal::NotText => {
            format!("{shown} is not a text file; choose another --out or remove it")
        }
        Refusal::OtherHeader(_) => format!(
            "{shown}:1: another header than this optimisation's (other --vary names?); choose another --out or remove it"
        ),
    })?;
    Ok((file, done))
}

/// Write `best.toml`: the base scenario with the best point's `values`
/// (evaluation `index`) set, which `boxfish simulate` replays.
pub(crate) fn write_best(
    args: &OptimizeArgs,
    names: &[&str],
    values: &[f64],
    index: usize,
) -> Result<PathBuf, String> {
    let mut sc = args.base.clone();
    for (n, v) in names.iter().zip(values) {
        sc.set(n, &text(*v)).map_err(|e| e.to_string())?;
    }
    sc.name = format!("{}-best", args.base.name);
    sc.description = format!(
        "boxfish optimize {}: evaluation {index}, {}",
        args.objective.describe(),
        names
            .iter()
            .zip(values)
            .map(|(n, v)| format!("{n} = {v:.6}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let path = args.out.join("best.toml");
    crate::record::write_atomically(&path, |w| w.write_all(sc.to_toml().as_bytes()))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}
