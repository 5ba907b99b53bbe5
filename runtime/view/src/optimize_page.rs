//! The data of an optimisation's page: every evaluation's cost and point in
//! the varied box (from its `evaluations.csv`), and the best gait's run.

use boxfish_studies::optimize::{PENALTY, Vary};
use boxfish_studies::sweep::split_csv_line;
use serde_json::{Value, json};

use crate::encode::f64s;

/// The optimisation a page shows.
pub struct OptimizeContext<'a> {
    /// The objective, as `boxfish optimize` describes it.
    pub objective: String,
    pub vary: &'a [Vary],
    /// The best gait's run page data ([`crate::run_data`]), when it ran.
    pub best_run: Option<Value>,
}

/// The page data of an optimisation (`kind = "optimize"`) from the text of
/// its `evaluations.csv`; `path` names the file in messages.
pub fn optimize_data(cx: &OptimizeContext, path: &str, text: &str) -> Result<Value, String> {
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        return Err(format!("{path}:1: the file is empty"));
    };
    let names = split_csv_line(header);
    let column = |name: &str| {
        names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| format!("{path}:1: the header has no column `{name}`"))
    };
    let evaluation_at = column("evaluation")?;
    let cost_at = column("cost")?;
    let vary_at = cx
        .vary
        .iter()
        .map(|v| column(&v.name))
        .collect::<Result<Vec<_>, _>>()?;
    // (evaluation, cost, values), in evaluation order.
    let mut rows: Vec<(u64, f64, Vec<f64>)> = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields = split_csv_line(line);
        let number = |j: usize, what: &str| -> Result<f64, String> {
            fields
                .get(j)
                .and_then(|f| f.trim().parse::<f64>().ok())
                .ok_or_else(|| format!("{path}:{}: column `{what}` is not a number", i + 1))
        };
        let evaluation = number(evaluation_at, "evaluation")? as u64;
        let cost = number(cost_at, "cost")?;
        let values = vary_at
            .iter()
            .zip(cx.vary)
            .map(|(&j, v)| number(j, &v.name))
            .collect::<Result<Vec<_>, _>>()?;
        rows.push((evaluation, cost, values));
    }
    rows.sort_by_key(|r| r.0);
    let best = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.1 < PENALTY)
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .map(|(i, _)| i);
    let vary: Vec<Value> = cx
        .vary
        .iter()
        .enumerate()
        .map(|(k, v)| {
            json!({
                "name": v.name,
                "bounds": [v.low, v.high],
                "values": f64s(rows.iter().map(|r| r.2[k])),
            })
        })
        .collect();
    Ok(json!({
        "kind": "optimize",
        "objective": cx.objective,
        "penalty": PENALTY,
        "costs": f64s(rows.iter().map(|r| r.1)),
        "vary": vary,
        "best": best,
        "best_evaluation": best.map(|i| rows[i].0),
        "best_run": cx.best_run,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluations_in_order_and_the_best_feasible_one() {
        let vary = [Vary {
            name: "f".into(),
            low: 0.5,
            high: 3.0,
        }];
        let cx = OptimizeContext {
            objective: "max mean_speed".into(),
            vary: &vary,
            best_run: None,
        };
        let text = "evaluation,generation,f,cost,verdict\n2,0,1.5,-0.2,ok\n1,0,0.7,-0.1,ok\n3,1,2.9,3000000.0,failed\n";
        let d = optimize_data(&cx, "e.csv", text).unwrap();
        assert_eq!(
            d["best"], 1,
            "evaluation 2 is the second in order and the lowest cost"
        );
        let e = optimize_data(&cx, "e.csv", "evaluation,f,cost\n1,x,0\n").unwrap_err();
        assert_eq!(e, "e.csv:2: column `f` is not a number");
    }
}
