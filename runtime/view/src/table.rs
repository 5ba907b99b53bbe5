//! The samples a run page shows: the run's CSV table, column by column.
//! A page made right after a run and one made later from its CSV file read
//! the same table, so both show what the CSV says.

use boxfish_sim::robot::Robot;
use boxfish_studies::record;

/// Named columns of equal length, the CSV's header and rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTable {
    pub names: Vec<String>,
    /// `columns[j][i]`: column `j` at sample `i`.
    pub columns: Vec<Vec<f64>>,
}

impl SampleTable {
    /// The table of a run's rows, with its robot's CSV header.
    pub fn from_rows(model: &Robot, rows: &[Vec<f64>]) -> SampleTable {
        let names = record::column_names(model);
        let columns = (0..names.len())
            .map(|j| rows.iter().map(|r| r[j]).collect())
            .collect();
        SampleTable { names, columns }
    }

    /// A run's CSV file (header, then one row of numbers per sample), with
    /// `path` in its messages: `FILE:LINE: ...`.
    pub fn from_csv(path: &str, text: &str) -> Result<SampleTable, String> {
        let mut lines = text.lines().enumerate();
        let Some((_, header)) = lines.next() else {
            return Err(format!(
                "{path}:1: the file is empty (expected a CSV header)"
            ));
        };
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if names.first().map(String::as_str) != Some("t") {
            return Err(format!(
                "{path}:1: the first column must be `t` (the time), found `{}`",
                names[0]
            ));
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (i, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != names.len() {
                return Err(format!(
                    "{path}:{}: {} values, the header names {} columns",
                    i + 1,
                    cells.len(),
                    names.len()
                ));
            }
            for (j, cell) in cells.iter().enumerate() {
                let v: f64 = cell.trim().parse().map_err(|_| {
                    format!(
                        "{path}:{}: column `{}`: `{}` is not a number",
                        i + 1,
                        names[j],
                        cell.trim()
                    )
                })?;
                if !v.is_finite() {
                    return Err(format!(
                        "{path}:{}: column `{}`: {v} is not finite",
                        i + 1,
                        names[j]
                    ));
                }
                columns[j].push(v);
            }
        }
        if columns[0].is_empty() {
            return Err(format!("{path}: the file has a header but no samples"));
        }
        Ok(SampleTable { names, columns })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True when there is no sample.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|j| self.columns[j].as_slice())
    }

    /// The column called `name`, or an error naming what is missing.
    pub fn require(&self, name: &str, path: &str) -> Result<&[f64], String> {
        self.column(name)
            .ok_or_else(|| format!("{path}:1: the header has no column `{name}`"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_csv_reads_by_column() {
        let t = SampleTable::from_csv("r.csv", "t,X\n0.0,1.5\n0.1,2.5\n").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.column("X").unwrap(), [1.5, 2.5]);
        assert!(t.column("Y").is_none());
    }

    #[test]
    fn bad_csv_is_an_error_naming_the_line_and_column() {
        let e = SampleTable::from_csv("r.csv", "t,X\n0.0,1.5\n0.1,oops\n").unwrap_err();
        assert_eq!(e, "r.csv:3: column `X`: `oops` is not a number");
        let e = SampleTable::from_csv("r.csv", "t,X\n0.0\n").unwrap_err();
        assert!(e.starts_with("r.csv:2: 1 values"), "{e}");
        let e = SampleTable::from_csv("r.csv", "X,t\n").unwrap_err();
        assert!(
            e.starts_with("r.csv:1: the first column must be `t`"),
            "{e}"
        );
        let e = SampleTable::from_csv("r.csv", "t,X\n0.0,NaN\n").unwrap_err();
        assert!(e.contains("not finite"), "{e}");
        assert!(SampleTable::from_csv("r.csv", "").is_err());
        assert!(SampleTable::from_csv("r.csv", "t,X\n").is_err());
    }
}
