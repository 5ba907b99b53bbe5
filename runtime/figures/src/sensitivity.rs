//! The turning-radius sensitivity table (no figure: a Markdown table in
//! `summary.txt` and `sensitivity.csv`): the turning gait's radius under
//! the default law and the paper's, one [choice] value, inertia reading
//! or gait value changed at a time.

use boxfish_studies::{Progress, measure};
use rayon::prelude::*;

use crate::progress::progress_bar;
use crate::run::simulate_scenario;
use crate::variant::{Variant, scenario};

/// Length of the turning runs of the sensitivity table, s.
pub const SENSITIVITY_DURATION: f64 = 200.0;

type Sets = Vec<(&'static str, String)>;

/// `names` of the default parameters times `factor`, as `--set` pairs.
fn scaled(names: &[&'static str], factor: f64) -> Sets {
    let p = boxfish_sim::robot::Robot::new("boxfish").unwrap();
    names
        .iter()
        .map(|n| {
            (
                *n,
                format!("{:?}", factor * p.parameter(n).unwrap_or(f64::NAN)),
            )
        })
        .collect()
}

const BODY_INERTIA: [&str; 3] = ["I_bx", "I_by", "I_bz"];
const ALL_INERTIA: [&str; 12] = [
    "I_bx", "I_by", "I_bz", "I_Lx", "I_Ly", "I_Lz", "I_Rx", "I_Ry", "I_Rz", "I_Tx", "I_Ty", "I_Tz",
];

/// One row of the turning-radius sensitivity table: what it changes for the
/// default law and for the paper's law.
struct SensRow {
    group: &'static str,
    label: String,
    quasi_steady: Sets,
    paper: Sets,
}

fn sensitivity_rows() -> Vec<SensRow> {
    let paper = || -> Sets { vec![("force_law", "paper".to_string())] };
    // The paper's law runs only with the body inertia read as 1e-4 kg m^2:
    // its one-at-a-time rows start from there.
    let p10 = || -> Sets {
        let mut s = paper();
        s.extend(scaled(&BODY_INERTIA, 10.0));
        s
    };
    let one = |group, name: &'static str, v: &str, note: &str| {
        let mut p = p10();
        p.push((name, v.to_string()));
        SensRow {
            group,
            label: format!("{name} = {v}{note}"),
            quasi_steady: vec![(name, v.to_string())],
            paper: p,
        }
    };
    let mut rows = vec![SensRow {
        group: "baseline",
        label: "docs/model.md defaults (paper's law: body inertia x10)".into(),
        quasi_steady: vec![],
        paper: p10(),
    }];
    for (name, vals, note) in [
        ("a", &["0", "0.06"][..], " m (default 0.03)"),
        ("b", &["0.06", "0.11"][..], " m (default 0.085)"),
        ("c", &["-0.10", "-0.16"][..], " m (default -0.13)"),
        ("l_T", &["0.05", "0.07", "0.10"][..], " m (default 0.084)"),
        ("beta_T", &["0.3", "0.9"][..], " (default 0.6)"),
        ("rho", &["997", "1025"][..], " kg/m^3 (default 1000)"),
    ] {
        for v in vals {
            rows.push(one("[choice]", name, v, note));
        }
    }
    let mut pect = vec![("beta_L", "0.3".to_string()), ("beta_R", "0.3".to_string())];
    rows.push(SensRow {
        group: "[choice]",
        label: "beta_L = beta_R = 0.3 (pectoral fins still)".into(),
        quasi_steady: pect.clone(),
        paper: {
            let mut p = p10();
            p.append(&mut pect);
            p
        },
    });
    let with = |base: Sets, extra: Sets| base.into_iter().chain(extra).collect::<Sets>();
    rows.push(SensRow {
        group: "inertia reading",
        label: "body inertia as docs/model.md reads it (1e-5 kg m^2)".into(),
        quasi_steady: vec![],
        paper: paper(),
    });
    rows.push(SensRow {
        group: "inertia reading",
        label: "body inertia x10 (1e-4 kg m^2)".into(),
        quasi_steady: scaled(&BODY_INERTIA, 10.0),
        paper: p10(),
    });
    rows.push(SensRow {
        group: "inertia reading",
        label: "all inertias x10 (body and fins)".into(),
        quasi_steady: scaled(&ALL_INERTIA, 10.0),
        paper: with(paper(), scaled(&ALL_INERTIA, 10.0)),
    });
    // Table I's pectoral fins break a triangle inequality (docs/model.md
    // 11): as thin plates in their x-y planes, I_z = I_x + I_y.
    let plates = vec![
        ("I_Lz", "8.63e-5".to_string()),
        ("I_Rz", "8.63e-5".to_string()),
    ];
    rows.push(SensRow {
        group: "inertia reading",
        label: "I_Lz = I_Rz = 8.63e-5 kg m^2 (pectoral fins as thin plates: I_z = I_x + I_y)"
            .into(),
        quasi_steady: plates.clone(),
        paper: with(p10(), plates),
    });
    let box_yaw = vec![("I_bz", "0.0223".to_string())];
    rows.push(SensRow {
        group: "inertia reading",
        label:
            "I_bz = 0.0223 kg m^2 (uniform box of Table I's mass and areas), I_bx, I_by as docs/model.md"
                .into(),
        quasi_steady: box_yaw.clone(),
        paper: with(paper(), box_yaw),
    });
    for (name, vals, note) in [
        ("C_Dxz", &["0.285", "1.14"][..], " (Table I: 0.57)"),
        ("X_T", &["30", "40", "50"][..], " deg (the gait: 20)"),
    ] {
        for v in vals {
            rows.push(one("not [choice]", name, v, note));
        }
    }
    rows
}

/// The turning radius, or why there is none.
/// A table cell's text, and `(radius, speed)` when there is a circle.
type Cell = (String, Option<(f64, f64)>);

fn radius_cell(sets: &Sets) -> Cell {
    let mut sets = sets.clone();
    sets.push(("duration", format!("{SENSITIVITY_DURATION}")));
    let sc = match scenario("turning", Variant::QuasiSteady, &sets) {
        Ok(s) => s,
        Err(e) => return (format!("invalid: {e}"), None),
    };
    let run = simulate_scenario(&sc);
    if let Some((t, _)) = run.failed {
        return (format!("diverges at {t:.2} s"), None);
    }
    match measure::settled(&run.samples, measure::beat_frequency(&sc.gait)) {
        Ok(m) => match m.turning_radius {
            Some(r) => (format!("{r:.2}"), Some((r, m.mean_speed))),
            None => (
                format!(
                    "no circle (speed {:.3} m/s{})",
                    m.mean_speed,
                    if m.steady_from.is_none() {
                        ", not settled"
                    } else {
                        ""
                    }
                ),
                None,
            ),
        },
        Err(e) => (format!("cannot measure: {e}"), None),
    }
}

/// The turning-radius sensitivity table (Markdown) and its CSV.
pub fn sensitivity(progress: &dyn Progress, summary: &mut String, csv: &mut String) {
    use std::fmt::Write;
    let rows = sensitivity_rows();
    let bar = progress_bar(progress, 2 * rows.len() as u64, "sensitivity runs");
    let cells: Vec<(Cell, Cell)> = rows
        .par_iter()
        .map(|r| {
            let a = radius_cell(&r.quasi_steady);
            bar.inc(1);
            let b = radius_cell(&r.paper);
            bar.inc(1);
            (a, b)
        })
        .collect();
    bar.finish_and_clear();
    let base = cells.first().map(|c| ((c.0).1, (c.1).1));
    let rel = |v: Option<(f64, f64)>, b: Option<Option<(f64, f64)>>| match (v, b.flatten()) {
        (Some((r, _)), Some((r0, _))) if (r / r0 - 1.0).abs() >= 0.005 => {
            format!(" ({:+.0} %)", 100.0 * (r / r0 - 1.0))
        }
        _ => String::new(),
    };
    let _ = writeln!(
        summary,
        "## Turning radius sensitivity (turning gait, {SENSITIVITY_DURATION:.0} s runs; the paper: about 0.6 m)\n"
    );
    let _ = writeln!(
        summary,
        "| group | change | R, quasi-steady law (m) | R, paper's law (m) |\n|---|---|---|---|"
    );
    let _ = writeln!(csv, "group,change,law,radius_m,speed_m_s,result");
    for (r, (a, b)) in rows.iter().zip(&cells) {
        let _ = writeln!(
            summary,
            "| {} | {} | {}{} | {}{} |",
            r.group,
            r.label,
            a.0,
            rel(a.1, base.map(|x| x.0)),
            b.0,
            rel(b.1, base.map(|x| x.1))
        );
        for (law, c) in [("quasi-steady", a), ("paper", b)] {
            let _ = writeln!(
                csv,
                "{},\"{}\",{law},{},{},\"{}\"",
                r.group,
                r.label.replace('"', "'"),
                c.1.map_or(String::new(), |x| format!("{:.4}", x.0)),
                c.1.map_or(String::new(), |x| format!("{:.5}", x.1)),
                c.0
            );
        }
    }
    let _ = writeln!(summary);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_variant_with_inertia_x10_scales_the_body_only() {
        let mut sc = boxfish_studies::catalog::default_builtin("turning").unwrap();
        let before = sc.model.clone();
        Variant::PaperInertia10.apply(&mut sc).unwrap();
        assert_eq!(
            sc.model.equations.selector_by_name("fin_law"),
            Some("paper")
        );
        for n in BODY_INERTIA {
            let r = sc.model.parameter(n).unwrap() / before.parameter(n).unwrap();
            assert!((r - 10.0).abs() < 1e-12, "{n}: x{r}");
        }
        assert_eq!(sc.model.parameter("I_Ty"), before.parameter("I_Ty"));
        let all = scaled(&ALL_INERTIA, 10.0);
        assert_eq!(all.len(), 12);
        let (name, v) = &all[10];
        assert_eq!(*name, "I_Ty");
        let v: f64 = v.parse().unwrap();
        assert!((v / before.parameter("I_Ty").unwrap() - 10.0).abs() < 1e-12);
    }
}
