//! The data of a sweep's page: the grid's axes, every measure of the
//! sweep's CSV at each grid point, and the command that reruns each point.

use boxfish_studies::sweep::{RESULT_COLUMNS, measure_columns, split_csv_line};
use serde_json::{Value, json};

use crate::encode::f64s;

/// The sweep a page shows.
pub struct SweepContext<'a> {
    /// The grid's axes: names and their values' text, as the sweep ran them.
    pub axes: &'a [(String, Vec<String>)],
    /// The command a point's rerun starts with (`boxfish simulate forward
    /// --duration 20`); each point adds its `--set NAME=VALUE`.
    pub rerun: String,
}

/// Whether a CSV field and an axis value name the same number (or text).
fn same_value(field: &str, value: &str) -> bool {
    match (field.trim().parse::<f64>(), value.trim().parse::<f64>()) {
        (Ok(a), Ok(b)) => a == b,
        _ => field.trim() == value.trim(),
    }
}

/// The page data of a sweep (`kind = "sweep"`) from its CSV's text; `path`
/// names the file in messages.
pub fn sweep_data(cx: &SweepContext, path: &str, text: &str) -> Result<Value, String> {
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        return Err(format!("{path}:1: the file is empty"));
    };
    let names = split_csv_line(header);
    let axis_names: Vec<&str> = cx.axes.iter().map(|(n, _)| n.as_str()).collect();
    if names.len() < axis_names.len() || names[..axis_names.len()] != axis_names[..] {
        return Err(format!(
            "{path}:1: the header does not start with the grid's axes ({})",
            axis_names.join(", ")
        ));
    }
    let measures: Vec<String> = measure_columns()
        .into_iter()
        .filter(|m| !RESULT_COLUMNS.contains(&m.as_str()))
        .collect();
    let column = |name: &str| names.iter().position(|n| n == name);
    let measure_at: Vec<Option<usize>> = measures.iter().map(|m| column(m)).collect();
    let (status_at, error_at) = (column("status"), column("error"));
    let mut points = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); measures.len()];
    let (mut status, mut errors, mut commands) = (Vec::new(), Vec::new(), Vec::new());
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields = split_csv_line(line);
        if fields.len() != names.len() {
            return Err(format!(
                "{path}:{}: {} fields, the header names {}",
                i + 1,
                fields.len(),
                names.len()
            ));
        }
        let mut index = Vec::new();
        let mut command = cx.rerun.clone();
        for (k, (name, axis)) in cx.axes.iter().enumerate() {
            let at = axis
                .iter()
                .position(|v| same_value(&fields[k], v))
                .ok_or_else(|| {
                    format!(
                        "{path}:{}: `{}` = `{}` is not a value of the grid",
                        i + 1,
                        name,
                        fields[k]
                    )
                })?;
            index.push(at);
            command.push_str(&format!(" --set {name}={}", axis[at]));
        }
        command.push_str(" --out run.csv --html run.html");
        points.push(index);
        commands.push(command);
        for (v, at) in values.iter_mut().zip(&measure_at) {
            // An empty field (a row that failed or did not settle) is no number.
            v.push(
                at.and_then(|j| fields[j].trim().parse::<f64>().ok())
                    .filter(|x| x.is_finite())
                    .unwrap_or(f64::NAN),
            );
        }
        status.push(status_at.map_or(String::new(), |j| fields[j].clone()));
        errors.push(error_at.map_or(String::new(), |j| fields[j].clone()));
    }
    let axes: Vec<Value> = cx
        .axes
        .iter()
        .map(|(n, v)| json!({ "name": n, "values": v }))
        .collect();
    let measures: Vec<Value> = measures
        .iter()
        .zip(values)
        .map(|(m, v)| json!({ "name": m, "unit": "", "values": f64s(v) }))
        .collect();
    Ok(json!({
        "kind": "sweep",
        "axes": axes,
        "measures": measures,
        "points": points,
        "status": status,
        "errors": errors,
        "commands": commands,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_land_on_their_grid_points_with_their_commands() {
        let axes = vec![
            ("f".to_string(), vec!["0.5".to_string(), "1".to_string()]),
            ("K_T".to_string(), vec!["10".to_string()]),
        ];
        let cx = SweepContext {
            axes: &axes,
            rerun: "boxfish simulate forward".into(),
        };
        let mut header = "f,K_T,".to_string();
        header.push_str(&measure_columns().join(","));
        let blanks = ",".repeat(measure_columns().len() - 1);
        let text = format!("{header}\n1.0,10{blanks},\n0.5,10{blanks},\n");
        let d = sweep_data(&cx, "s.csv", &text).unwrap();
        assert_eq!(d["points"], json!([[1, 0], [0, 0]]));
        assert_eq!(
            d["commands"][0],
            "boxfish simulate forward --set f=1 --set K_T=10 --out run.csv --html run.html"
        );
        let e = sweep_data(&cx, "s.csv", &format!("{header}\n2,10{blanks},\n")).unwrap_err();
        assert!(
            e.contains("s.csv:2: `f` = `2` is not a value of the grid"),
            "{e}"
        );
    }
}
