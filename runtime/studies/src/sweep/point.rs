//! One grid point run: the base scenario with the point's values set, run
//! and measured, its failure caught as a message; its CSV row; and its
//! expected cost.

use crate::measure::Settled;
use crate::measure::table;
use crate::scenario::Scenario;
use crate::sweep::csv::{csv_field, one_line, quoted};
use crate::sweep::grid::Point;

/// What one run produced: its measures, or the one-line message of its failure.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Ok(Settled),
    Failed(String),
}

/// The base scenario with a point's values set, or the one-line message
/// that names the value it refused.
pub(crate) fn point_scenario(
    base: &Scenario,
    names: &[&str],
    point: &[String],
) -> Result<Scenario, String> {
    let mut sc = base.clone();
    for (n, v) in names.iter().zip(point) {
        if let Err(e) = sc.set(n, v) {
            return Err(one_line(&format!("{n}={v}: {}", e.message)));
        }
    }
    Ok(sc)
}

/// Run `points`, side by side where they can share lanes when `lanes` is
/// set ([`crate::run::settle_lanes`]), else one by one
/// ([`crate::run::settle`]); a panic fails every point of the batch with
/// its message.
pub(crate) fn run_batch(
    base: &Scenario,
    names: &[&str],
    points: &[&[String]],
    lanes: bool,
) -> Vec<Outcome> {
    let made: Vec<Result<Scenario, String>> = points
        .iter()
        .map(|p| point_scenario(base, names, p))
        .collect();
    let runnable: Vec<Scenario> = made
        .iter()
        .filter_map(|m| m.as_ref().ok().cloned())
        .collect();
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if lanes {
            crate::run::settle_lanes(&runnable)
        } else {
            runnable
                .iter()
                .map(|sc| crate::run::settle(sc, &sc.schedule()))
                .collect()
        }
    }));
    let mut settled = match caught {
        Ok(results) => results
            .into_iter()
            .map(|r| match r {
                Ok(m) => Outcome::Ok(m),
                Err(e) => Outcome::Failed(one_line(&e)),
            })
            .collect::<Vec<_>>()
            .into_iter(),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            let failed = Outcome::Failed(one_line(&format!("the run panicked: {msg}")));
            vec![failed; runnable.len()].into_iter()
        }
    };
    made.into_iter()
        .map(|m| match m {
            Ok(_) => settled.next().expect("one outcome per runnable point"),
            Err(message) => Outcome::Failed(message),
        })
        .collect()
}

pub(crate) fn expected_cost(base: &Scenario, names: &[&str], point: &Point) -> f64 {
    let mut sc = base.clone();
    for (n, v) in names.iter().zip(point) {
        if sc.set(n, v).is_err() {
            return 0.0;
        }
    }
    let f_max = std::iter::once(&sc.gait)
        .chain(sc.changes.iter().map(|(_, g)| g))
        .flat_map(|g| g.f.iter().copied())
        .fold(0.0, f64::max);
    sc.settings.duration * f_max
}

/// The CSV row (with its newline) of one finished run.
pub(crate) fn csv_row(point: &[String], outcome: &Outcome, wall_s: f64) -> String {
    let mut cols: Vec<String> = point.iter().map(|v| csv_field(v)).collect();
    match outcome {
        Outcome::Ok(m) => {
            cols.extend(table::with_columns().map(|c| c.cell(m)));
            cols.push("ok".into());
            cols.push(String::new());
        }
        Outcome::Failed(msg) => {
            cols.extend(table::with_columns().map(|_| String::new()));
            cols.push("failed".into());
            cols.push(quoted(msg));
        }
    }
    cols.push(format!("{wall_s:.3}"));
    cols.join(",") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::csv::{measure_columns, split_csv_line};

    #[test]
    fn csv_lines_round_trip_quotes_and_commas() {
        let point = vec!["0.5".to_string(), "paper".to_string()];
        let line = csv_row(
            &point,
            &Outcome::Failed("it \"blew\" up, at t = 1 s".into()),
            0.25,
        );
        let fields = split_csv_line(line.trim_end());
        assert_eq!(fields.len(), 2 + measure_columns().len());
        assert_eq!(fields[0], "0.5");
        let at = |c: &str| 2 + measure_columns().iter().position(|x| x == c).unwrap();
        assert_eq!(fields[at("status")], "failed");
        assert_eq!(fields[at("error")], "it \"blew\" up, at t = 1 s");
        assert_eq!(fields[at("wall_s")], "0.250");
        assert_eq!(fields[at("cost_of_transport")], "");
        assert_eq!(split_csv_line("a,\"b,c\",,d"), ["a", "b,c", "", "d"]);
    }
}
