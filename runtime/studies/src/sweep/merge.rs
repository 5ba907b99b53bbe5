//! The record a sweep writes beside its CSV (`STEM.sweep.toml`), and the
//! merge of the shards of one sweep.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::scenario::Scenario;
use crate::sweep::csv::{header, measure_columns, split_csv_line};
use crate::sweep::grid::{Point, points};

/// What a sweep file is the result of: written beside it as
/// `STEM.sweep.toml`, so that shards can be checked against each other.
#[derive(Debug, Clone, PartialEq)]
pub struct GridRecord {
    /// The base scenario, as a scenario file.
    pub base: String,
    /// The axes and their values' text.
    pub grid: Vec<(String, Vec<String>)>,
    /// `(i, n)`: shard i of n.
    pub shard: (usize, usize),
}

impl GridRecord {
    /// The record of a sweep of `grid` from `base` (the whole grid without a shard).
    pub(crate) fn of(
        base: &Scenario,
        grid: &[(String, Vec<String>)],
        shard: Option<(usize, usize)>,
    ) -> GridRecord {
        GridRecord {
            base: base.to_toml(),
            grid: grid.to_vec(),
            shard: shard.unwrap_or((1, 1)),
        }
    }

    /// The record as TOML.
    pub fn to_toml(&self) -> String {
        let mut t = toml::Table::new();
        t.insert("shard".into(), toml::Value::Integer(self.shard.0 as i64));
        t.insert("shards".into(), toml::Value::Integer(self.shard.1 as i64));
        let axes = self
            .grid
            .iter()
            .map(|(n, v)| {
                let mut a = toml::Table::new();
                a.insert("name".into(), toml::Value::String(n.clone()));
                a.insert(
                    "values".into(),
                    toml::Value::Array(v.iter().cloned().map(toml::Value::String).collect()),
                );
                toml::Value::Table(a)
            })
            .collect();
        t.insert("axis".into(), toml::Value::Array(axes));
        t.insert(
            "base_scenario".into(),
            toml::Value::String(self.base.clone()),
        );
        format!(
            "# The sweep that wrote the CSV beside this file (`boxfish sweep merge` reads it).\n{}",
            toml::to_string(&t).unwrap_or_default()
        )
    }

    /// Read a record written by [`Self::to_toml`].
    pub fn parse(path: &Path) -> Result<GridRecord, String> {
        let shown = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {shown}: {e} (a sweep writes it beside its CSV)"))?;
        let t: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            format!("{shown}: not a sweep record: {}", e.message())
        })?;
        let bad = |what: &str| format!("{shown}: not a sweep record ({what})");
        let int = |k: &str| {
            t.get(k)
                .and_then(toml::Value::as_integer)
                .and_then(|v| usize::try_from(v).ok())
                .ok_or_else(|| bad(k))
        };
        let shard = (int("shard")?, int("shards")?);
        let base = t
            .get("base_scenario")
            .and_then(toml::Value::as_str)
            .ok_or_else(|| bad("base_scenario"))?
            .to_string();
        let mut grid = Vec::new();
        for a in t
            .get("axis")
            .and_then(toml::Value::as_array)
            .ok_or_else(|| bad("axis"))?
        {
            let name = a
                .get("name")
                .and_then(toml::Value::as_str)
                .ok_or_else(|| bad("axis name"))?;
            let values = a
                .get("values")
                .and_then(toml::Value::as_array)
                .ok_or_else(|| bad("axis values"))?
                .iter()
                .map(|v| {
                    v.as_str()
                        .map(String::from)
                        .ok_or_else(|| bad("axis values"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            grid.push((name.to_string(), values));
        }
        Ok(GridRecord { base, grid, shard })
    }
}

/// `STEM.sweep.toml` beside a sweep's CSV.
pub fn record_path(csv: &Path) -> PathBuf {
    crate::record::beside(csv, "sweep.toml")
}

/// What [`merge`] joined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MergeReport {
    pub shards: usize,
    pub rows: usize,
}

/// Join the CSVs of the shards of one sweep into `out`, every grid point
/// exactly once. Each shard's record (`STEM.sweep.toml`) must name the same
/// base scenario and grid and a distinct shard of the same count, all
/// shards must be there, and each shard's rows must be exactly its grid
/// points: a shard of another grid, a row twice, a missing row or a torn
/// last line (a shard killed while writing; rerun it to finish) is an
/// error naming the file and line. `out` is written atomically.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<MergeReport, String> {
    let Some(first) = shards.first() else {
        return Err("sweep merge needs at least one shard file".into());
    };
    let reference = GridRecord::parse(&record_path(first))?;
    let names: Vec<&str> = reference.grid.iter().map(|(n, _)| n.as_str()).collect();
    let head = header(&names);
    let all = points(&reference.grid);
    let n = reference.shard.1;
    let mut seen_shards = vec![None::<&PathBuf>; n];
    let mut rows: Vec<(usize, String)> = Vec::new();
    let mut owner: std::collections::HashMap<Point, (String, usize)> = Default::default();
    for path in shards {
        let shown = path.display().to_string();
        let rec = GridRecord::parse(&record_path(path))?;
        if rec.base != reference.base || rec.grid != reference.grid || rec.shard.1 != n {
            return Err(format!(
                "{shown} is a shard of another sweep than {} (its base scenario, grid or shard count differs)",
                first.display()
            ));
        }
        let i = rec.shard.0;
        if i == 0 || i > n {
            return Err(format!("{shown}: shard {i} of {n} is out of range"));
        }
        if let Some(other) = seen_shards[i - 1] {
            return Err(format!(
                "{shown} and {} are both shard {i}/{n}",
                other.display()
            ));
        }
        seen_shards[i - 1] = Some(path);
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
        if !text.is_empty() && !text.ends_with('\n') {
            let line = text.lines().count();
            return Err(format!(
                "{shown}:{line}: the last line is torn (the shard was stopped while writing); rerun the shard to finish it"
            ));
        }
        let mut lines = text.lines();
        if lines.next().map(|h| format!("{h}\n")) != Some(head.clone()) {
            return Err(format!("{shown}:1: the header is not that of this grid"));
        }
        let width = names.len() + measure_columns().len();
        for (k, line) in lines.enumerate() {
            let at = k + 2;
            let fields = split_csv_line(line);
            if fields.len() != width {
                return Err(format!(
                    "{shown}:{at}: expected {width} fields, found {}",
                    fields.len()
                ));
            }
            let point: Point = fields[..names.len()].to_vec();
            let Some(index) = all.iter().position(|p| *p == point) else {
                return Err(format!(
                    "{shown}:{at}: the point {} is not on the grid",
                    point.join(", ")
                ));
            };
            if index % n != i - 1 {
                return Err(format!(
                    "{shown}:{at}: the point {} belongs to shard {} of {n}, not {i}",
                    point.join(", "),
                    index % n + 1
                ));
            }
            if let Some((f, l)) = owner.insert(point.clone(), (shown.clone(), at)) {
                return Err(format!(
                    "the point {} is in {f}:{l} and again in {shown}:{at}",
                    point.join(", ")
                ));
            }
            rows.push((index, format!("{line}\n")));
        }
    }
    if let Some(missing) = seen_shards.iter().position(Option::is_none) {
        return Err(format!("shard {}/{n} is missing", missing + 1));
    }
    if let Some(p) = all.iter().find(|p| !owner.contains_key(*p)) {
        return Err(format!(
            "the point {} has no row (its shard has not finished: rerun it)",
            p.join(", ")
        ));
    }
    rows.sort_by_key(|(i, _)| *i);
    crate::record::write_atomically(out, |w| {
        w.write_all(head.as_bytes())?;
        for (_, r) in &rows {
            w.write_all(r.as_bytes())?;
        }
        Ok(())
    })
    .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    let record = GridRecord {
        shard: (1, 1),
        ..reference
    };
    crate::record::write_atomically(&record_path(out), |w| {
        w.write_all(record.to_toml().as_bytes())
    })
    .map_err(|e| format!("cannot write {}: {e}", record_path(out).display()))?;
    Ok(MergeReport {
        shards: n,
        rows: rows.len(),
    })
}
