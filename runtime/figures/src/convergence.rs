//! `convergence`: the optimiser's cost per evaluation and the best so far
//! (`boxfish optimize`, from its report).

use std::path::{Path, PathBuf};

use plotters::prelude::SeriesLabelPosition;

use crate::kit::{BLUE_, Figure, GREY_, Line, Marker, Panel, Series, register_font, render_at};

/// The optimiser's convergence: every evaluation's cost and the best so far
/// against the evaluation number, as `STEM.png` and `STEM.svg`. Penalised
/// points (cost at or above `penalty`) are left out of the scatter.
pub fn convergence_figure(
    stem: &Path,
    objective: &str,
    costs: &[f64],
    penalty: f64,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let mut best = f64::INFINITY;
    let mut best_pts = Vec::new();
    let mut all = Vec::new();
    for (i, &c) in costs.iter().enumerate() {
        let x = (i + 1) as f64;
        if c < penalty {
            all.push((x, c));
        }
        if c < best {
            best = c;
        }
        if best < penalty {
            best_pts.push((x, best));
        }
    }
    let panel = Panel::new(
        format!("Objective: {objective} (lower is better)"),
        "evaluation",
        "cost",
        vec![
            Series::line("evaluation", all, GREY_).with(Line::None, Marker::Dot),
            Series::line("best so far", best_pts, BLUE_),
        ],
    )
    .legend(SeriesLabelPosition::UpperRight);
    let fig = Figure {
        name: "convergence",
        title: "boxfish optimize: convergence".into(),
        notes: vec![format!(
            "{} evaluations; penalised points (failed, unsettled or infeasible) are not drawn",
            costs.len()
        )],
        grid: (1, 1),
        size: (1000, 650),
        panels: vec![panel],
    };
    render_at(stem, &fig)
}
