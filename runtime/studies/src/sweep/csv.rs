//! The CSV text of a sweep row, shared with the optimiser's
//! `evaluations.csv`: the measure columns, the header, quoting, and splitting a line back into fields.

use crate::measure::table;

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

pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

pub(crate) fn quoted(s: &str) -> String {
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
