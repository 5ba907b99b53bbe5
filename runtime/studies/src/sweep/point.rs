//! One grid point run: the base scenario with the point's values set, run
//! and measured, its failure caught as a message; and its expected cost.

use crate::measure::{self, Settled};
use crate::scenario::Scenario;
use crate::sweep::csv::one_line;
use crate::sweep::grid::Point;

/// What one run produced: its measures, or the one-line message of its failure.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Ok(Settled),
    Failed(String),
}

/// Run one grid point from the base scenario.
pub(crate) fn run_point(base: &Scenario, names: &[&str], point: &[String]) -> Outcome {
    let mut sc = base.clone();
    for (n, v) in names.iter().zip(point) {
        if let Err(e) = sc.set(n, v) {
            return Outcome::Failed(one_line(&format!("{n}={v}: {}", e.message)));
        }
    }
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let schedule = sc.schedule();
        let f = measure::beat_frequency(schedule.gait_at(sc.settings.duration));
        match crate::run::integrate(&sc, &schedule, |_| {}) {
            Ok((run, _)) => match measure::settled(&run.samples, f) {
                Ok(m) => Outcome::Ok(m.with_mass(sc.model.mass())),
                Err(e) => Outcome::Failed(one_line(&e)),
            },
            Err(failure) => Outcome::Failed(one_line(&failure.to_string())),
        }
    }));
    caught.unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "unknown panic".into());
        Outcome::Failed(one_line(&format!("the run panicked: {msg}")))
    })
}

/// The expected cost of a run, for ordering: duration times the highest
/// frequency of its gaits (0 for a point whose values are invalid: it
/// fails at once).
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
