//! The CSV text of a sweep row, shared with the optimiser's
//! `evaluations.csv`: the measure columns, the header, quoting, a row of an
//! outcome, and splitting a line back into fields.

use crate::measure::table::{self, SETTLED};
use crate::sweep::point::Outcome;

/// The columns of a sweep row after the grid's: every measure with a CSV
/// column ([`crate::measure::table::SETTLED`]), then [`RESULT_COLUMNS`].
pub fn measure_columns() -> Vec<String> {
    let mut v = table::columns();
    v.extend(RESULT_COLUMNS.iter().map(|c| c.to_string()));
    v
}

/// The columns of a sweep row that are not measures of the run.
pub const RESULT_COLUMNS: [&str; 3] = ["status", "error", "wall_s"];

/// The header line (with its newline) of a sweep over these axes.
pub fn header(names: &[&str]) -> String {
    let mut cols: Vec<String> = names.iter().map(|n| csv_field(n)).collect();
    cols.extend(measure_columns());
    cols.join(",") + "\n"
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// Split one CSV line (no newline) into its fields, honouring quotes.
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut in_quotes = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, in_quotes) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => in_quotes = !in_quotes,
            (',', false) => fields.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    fields.push(cur);
    fields
}

/// `s` on one line: every run of whitespace one space.
pub(crate) fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The CSV row (with its newline) of one finished run.
pub(crate) fn csv_row(point: &[String], outcome: &Outcome, wall_s: f64) -> String {
    let mut cols: Vec<String> = point.iter().map(|v| csv_field(v)).collect();
    match outcome {
        Outcome::Ok(m) => {
            cols.extend(
                SETTLED
                    .iter()
                    .filter(|c| c.column.is_some())
                    .map(|c| c.cell(m)),
            );
            cols.push("ok".into());
            cols.push(String::new());
        }
        Outcome::Failed(msg) => {
            cols.extend(std::iter::repeat_n(String::new(), table::columns().len()));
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
