//! The data of a run's page: the scene, the columns it plots (grouped by
//! what they measure), the scenario and the summary.

use std::f64::consts::PI;

use boxfish_model_spec::Spec;
use boxfish_sim::robot::Robot;
use boxfish_studies::record::{self, Column, ColumnKind, Summary};
use boxfish_studies::scenario::Scenario;
use serde_json::{Value, json};

use crate::encode::{f32s, f64s};
use crate::scene::Scene;
use crate::shapes::Origin;
use crate::table::SampleTable;

/// One plot of the page: a title and which columns it holds (the unit shown
/// and its factor come from the columns' SI unit: [`shown`]).
struct Plot {
    title: &'static str,
    kinds: &'static [ColumnKind],
    /// Only columns in this SI unit (empty: any).
    si_unit: &'static str,
}

/// The plots every run page has, in order (a plot with no column is left
/// out: a robot without fins has no angles of attack).
const PLOTS: &[Plot] = &[
    Plot {
        title: "Velocity of the root frame (its own axes)",
        kinds: &[ColumnKind::BodyVelocity],
        si_unit: "",
    },
    Plot {
        title: "Position",
        kinds: &[ColumnKind::Coordinate],
        si_unit: "m",
    },
    Plot {
        title: "Attitude and other angles",
        kinds: &[ColumnKind::Coordinate],
        si_unit: "rad",
    },
    Plot {
        title: "Inputs (joint angles)",
        kinds: &[ColumnKind::Input],
        si_unit: "",
    },
    Plot {
        title: "Angles of attack",
        kinds: &[ColumnKind::AngleOfAttack],
        si_unit: "",
    },
    Plot {
        title: "Total hydrodynamic force (earth axes)",
        kinds: &[ColumnKind::TotalForce],
        si_unit: "",
    },
    Plot {
        title: "Joint torques",
        kinds: &[ColumnKind::Torque],
        si_unit: "",
    },
    Plot {
        title: "Power",
        kinds: &[ColumnKind::Power],
        si_unit: "",
    },
];

/// Kinds of column the page carries beyond its plots, for the chooser
/// (the CPG's internal states, accelerations and generalized forces stay
/// in the CSV: they would double the page).
const CHOOSABLE: &[ColumnKind] = &[
    ColumnKind::Rate,
    ColumnKind::BodyOmega,
    ColumnKind::InputRate,
    ColumnKind::LawScalar,
    ColumnKind::Energy,
];

/// Shown unit and factor of an SI unit: angles in degrees.
fn shown(unit: &str) -> (String, f64) {
    match unit {
        "rad" => ("deg".into(), 180.0 / PI),
        "rad/s" => ("deg/s".into(), 180.0 / PI),
        u => (u.into(), 1.0),
    }
}

/// What a run page shows besides its samples.
pub struct RunContext<'a> {
    pub spec: Spec,
    pub model: &'a Robot,
    /// The page's heading.
    pub title: String,
    /// The scenario file that reruns it.
    pub scenario_toml: String,
    /// The run's summary (its JSON), when at hand.
    pub summary: Option<Value>,
    /// Where the samples came from, for messages (`run.csv`, `the run`).
    pub source: String,
}

/// The page data of a run (`kind = "run"`).
pub fn run_data(cx: &RunContext, table: &SampleTable) -> Result<Value, String> {
    let scene = Scene::new(&cx.spec, cx.model, table, &cx.source)?;
    let known = record::columns(cx.model);
    let column_of = |name: &str| known.iter().find(|c| c.name == name);
    // The columns sent: those of the plots, the forces' and the choosable ones.
    let mut sent: Vec<&Column> = Vec::new();
    let mut plots = Vec::new();
    for p in PLOTS {
        let members: Vec<&Column> = known
            .iter()
            .filter(|c| {
                p.kinds.contains(&c.kind)
                    && (p.si_unit.is_empty() || c.unit == p.si_unit)
                    && table.column(&c.name).is_some()
            })
            .collect();
        if members.is_empty() {
            continue;
        }
        let (unit, _) = shown(&members[0].unit);
        let indices: Vec<usize> = members.iter().map(|c| index_in(&mut sent, c)).collect();
        plots.push(json!({ "title": p.title, "unit": unit, "columns": indices }));
    }
    let mut forces = Vec::new();
    for f in &scene.forces {
        let mut idx = Vec::new();
        for name in &f.columns {
            let c = column_of(name).ok_or_else(|| {
                format!("{}: column `{name}` is not one of the model's", cx.source)
            })?;
            idx.push(index_in(&mut sent, c));
        }
        forces.push(json!({ "name": f.name, "frame": f.frame, "point": f.point, "columns": idx }));
    }
    for c in &known {
        if CHOOSABLE.contains(&c.kind) && table.column(&c.name).is_some() {
            index_in(&mut sent, c);
        }
    }
    let columns: Vec<Value> = sent
        .iter()
        .map(|c| {
            let (unit, scale) = shown(&c.unit);
            let values = table
                .column(&c.name)
                .expect("sent columns are in the table");
            json!({
                "name": c.name,
                "unit": unit,
                "scale": scale,
                "doc": c.doc,
                "values": f32s(values.iter().copied()),
            })
        })
        .collect();
    let frames: Vec<Value> = scene
        .frames
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let position = f.position.iter().flatten().copied();
            json!({
                "name": f.name,
                // The root frame's origin exactly as the table has it.
                "position": if k == 0 { f64s(position) } else { f32s(position) },
                "rotation": f32s(f.rotation.iter().flatten().copied()),
            })
        })
        .collect();
    let bodies: Vec<Value> = scene
        .bodies
        .iter()
        .map(|b| {
            json!({
                "name": b.name,
                "frame": b.frame,
                "kind": b.drawn.kind,
                "axis": b.drawn.axis,
                "size": b.drawn.size,
                "center": b.drawn.center,
                "from_spec": b.drawn.origin == Origin::Spec,
                "note": b.drawn.note,
            })
        })
        .collect();
    let t = table.require("t", &cx.source)?;
    Ok(json!({
        "kind": "run",
        "title": cx.title,
        "model": cx.model.info().name,
        "body_length": cx.spec.body_length,
        "samples": table.len(),
        "t": f64s(t.iter().copied()),
        "columns": columns,
        "plots": plots,
        "frames": frames,
        "bodies": bodies,
        "root": scene.root,
        "forces": forces,
        "scenario": cx.scenario_toml,
        "summary": cx.summary,
    }))
}

/// The spec `model` was generated from.
pub fn spec_of(model: &Robot) -> Result<Spec, String> {
    boxfish_reference::verify::model_spec(model.info().name)
}

/// The index of `c` in `sent`, added when it is not there yet.
fn index_in<'a>(sent: &mut Vec<&'a Column>, c: &'a Column) -> usize {
    match sent.iter().position(|s| s.name == c.name) {
        Some(i) => i,
        None => {
            sent.push(c);
            sent.len() - 1
        }
    }
}

/// The whole page of a run of `sc` whose samples are `table`, with its
/// summary when at hand; `source` names the samples in messages.
pub fn run_page(
    sc: &Scenario,
    table: &SampleTable,
    summary: Option<&Summary>,
    source: &str,
) -> Result<String, String> {
    let data = run_data(&run_context(sc, summary, source)?, table)?;
    Ok(crate::page::html(&title(sc), &sc.description, &data))
}

/// What a run page of `sc` shows besides its samples.
pub fn run_context<'a>(
    sc: &'a Scenario,
    summary: Option<&Summary>,
    source: &str,
) -> Result<RunContext<'a>, String> {
    let summary = summary
        .map(|s| serde_json::from_str(&s.to_json()))
        .transpose()
        .map_err(|e| format!("the run's summary is not JSON: {e}"))?;
    Ok(RunContext {
        spec: spec_of(&sc.model)?,
        model: &sc.model,
        title: title(sc),
        scenario_toml: sc.to_toml(),
        summary,
        source: source.to_string(),
    })
}

/// The heading of a run's page.
fn title(sc: &Scenario) -> String {
    format!("boxfish: {} ({})", sc.name, sc.model.info().name)
}
