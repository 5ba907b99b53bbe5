//! `boxfish verify`: the generated equations of every model against the
//! independent numeric reference ([`crate::reference::Reference`]) at random
//! states with randomly scaled parameters.
//!
//! For each model, through the [`boxfish_model::Model`] trait only, it
//! compares with the reference evaluated from the model's spec: the
//! Lagrangian and the momenta, the mass matrix `M`, the right-hand side
//! `forcing + Q`, the generalized forces `Q` and the joint torques `tau`
//! (at the reference's own accelerations) under every option of every
//! selector, and per applied force its earth-frame force and the scalars its
//! law observes (the reference evaluates the spec's force laws itself), the
//! points the forces act at, the frames' motions and the bodies' centres of
//! mass: every observed output of the model. For the boxfish it also
//! compares the fluid forces with those written a second time by hand from
//! docs/model.md section 3, which check the spec's own force-law text.
//!
//! Per term the report gives the largest relative error over all entries
//! and samples, with
//!
//! ```text
//! relative error = |generated - reference| / max(|reference|, scale)
//! scale          = the largest |reference| of that term over all samples
//! ```
//!
//! so that entries which happen to vanish are judged against the size of
//! the whole quantity. The hand-written angles of attack are compared
//! modulo 2 pi (that law folds them into (-pi, pi]).

mod comparison;
mod hand;
mod report;

use std::collections::HashMap;

use boxfish_model::{Model, ModelInfo, Point};
use boxfish_model_spec::Spec;

use crate::reference::Reference;
pub use crate::rng::Rng;
use comparison::{
    Comparison, Comparisons, Config, EARTH_AXES, OWN_AXES, flatten_ref, matrix_names, vector_names,
};
use hand::HandTerms;
pub use report::{ModelSummary, Report, TermReport};

/// The largest relative error a term may have.
pub const TOLERANCE: f64 = 1e-9;

/// Half-width of the pitch range sampled, rad (|pitch| < 80 deg).
pub const MAX_PITCH: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// Range of the random factor every model parameter is scaled by, per sample.
pub const PARAMETER_FACTOR: (f64, f64) = (0.8, 1.2);

/// The spec a generated model was built from, parsed.
pub fn model_spec(name: &str) -> Result<Spec, String> {
    let texts = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == name)
        .ok_or_else(|| {
            format!(
                "no generated model `{name}` (models: {})",
                boxfish_generated::MODEL_NAMES.join(", ")
            )
        })?;
    Spec::parse(texts.spec_path, texts.spec).map_err(|e| e.to_string())
}

/// Compare the generated models `models` (every model when empty) with the
/// reference at `samples` random states drawn from `seed`. Each model draws
/// its states from `seed` afresh, so one model's figures do not depend on
/// which others run.
pub fn verify(samples: usize, seed: u64, models: &[&str]) -> Result<Report, String> {
    let names: Vec<&str> = if models.is_empty() {
        boxfish_generated::MODEL_NAMES.to_vec()
    } else {
        models.to_vec()
    };
    let mut report = Report {
        samples,
        seed,
        models: Vec::new(),
        terms: Vec::new(),
    };
    for name in names {
        let model = boxfish_generated::new_model(name).ok_or_else(|| {
            format!(
                "unknown model `{name}` (models: {})",
                boxfish_generated::MODEL_NAMES.join(", ")
            )
        })?;
        let spec = model_spec(name)?;
        let r = verify_against(model.as_ref(), &spec, samples, seed)?;
        report.models.extend(r.models);
        report.terms.extend(r.terms);
    }
    Ok(report)
}

/// Compare one generated model with the reference built from `spec`: its
/// own spec normally, a deliberately wrong one in the tests that show a
/// wrong law fails.
pub fn verify_against(
    model: &dyn Model,
    spec: &Spec,
    samples: usize,
    seed: u64,
) -> Result<Report, String> {
    if samples == 0 {
        return Err("`--samples` must be at least 1".into());
    }
    let info = model.info();
    let base = Reference::new(spec).map_err(|e| format!("{}: {e}", info.name))?;
    check_same_model(model, spec)?;
    let (n, m) = (info.n(), info.m());
    let mut rng = Rng::new(seed);
    let sizes = typical_sizes(spec);

    // Every combination of the selectors' options, and with a fluid-energy
    // scale (docs/model.md 3d) each with the fluid terms off and on.
    let scale = spec
        .fluid_energy_scale
        .as_deref()
        .and_then(|s| info.parameter(s));
    let combos = info.selector_combinations();
    let energy_states: Vec<Option<bool>> = match scale {
        None => vec![None],
        Some(_) => vec![Some(false), Some(true)],
    };
    let mut configs = Vec::new();
    for &energy in &energy_states {
        for options in &combos {
            let mut label: Vec<String> = info
                .selectors
                .iter()
                .zip(options)
                .map(|(s, &o)| format!("{} = {}", s.name, s.options[o]))
                .collect();
            if let (Some(on), Some(i)) = (energy, scale) {
                let p = info.parameters[i].name;
                label.push(format!("{p} {}", if on { "on" } else { "off" }));
            }
            configs.push(Config {
                label: label.join(", "),
                options: options.clone(),
                energy,
            });
        }
    }
    let hand = HandTerms::new(model, spec)?;

    // The terms, in the order of the table.
    let mut terms = Comparisons {
        list: Vec::new(),
        index: HashMap::new(),
    };
    let name = info.name;
    let new = |t: &str, entries: Vec<String>| Comparison::new(name, t, entries);
    let coords = info.coordinates;
    terms.add(
        new(
            "parameter defaults",
            info.parameters.iter().map(|p| p.name.to_string()).collect(),
        )
        .per_entry(),
    );
    let energy_label = |on: Option<bool>, base: &str| match (on, scale) {
        (Some(on), Some(i)) => format!(
            "{base} ({} {})",
            info.parameters[i].name,
            if on { "on" } else { "off" }
        ),
        _ => base.to_string(),
    };
    for &on in &energy_states {
        terms.add(new(&energy_label(on, "L (Lagrangian)"), vec!["L".into()]));
        terms.add(new(
            &energy_label(on, "p = dL/dqd (momenta)"),
            coords.iter().map(|c| format!("p_{c}")).collect(),
        ));
        terms.add(new(
            &energy_label(on, "M (mass matrix)"),
            matrix_names("M", coords),
        ));
    }
    for c in &configs {
        terms.add(new(
            &c.name("rhs = forcing + Q"),
            coords.iter().map(|c| format!("rhs_{c}")).collect(),
        ));
        terms.add(new(
            &c.name("Q"),
            coords.iter().map(|c| format!("Q_{c}")).collect(),
        ));
        terms.add(new(
            &c.name("tau (joint torques)"),
            info.torques.iter().map(|t| t.to_string()).collect(),
        ));
    }
    let mut observed_names: Vec<String> = vec!["Q".into()];
    for f in &spec.forces {
        let fname = &f.name;
        for &l in &f.laws {
            let law = &spec.force_laws[l];
            terms.add(new(
                &format!("F_{fname} {}", law.name),
                vector_names(&format!("F_{fname}"), EARTH_AXES),
            ));
            for o in &law.observed {
                terms.add(new(
                    &format!("{o}_{fname} {}", law.name),
                    vec![format!("{o}_{fname}")],
                ));
            }
        }
        observed_names.push(format!("F_{fname}"));
        observed_names.push(format!("r_{fname}"));
        observed_names.push(format!("v_{fname}"));
        for o in &spec.force_laws[f.laws[0]].observed {
            observed_names.push(format!("{o}_{fname}"));
        }
    }
    let per_force = |prefix: &str| -> Vec<String> {
        spec.forces
            .iter()
            .flat_map(|f| vector_names(&format!("{prefix}_{}", f.name), EARTH_AXES))
            .collect()
    };
    let has_forces = !spec.forces.is_empty();
    if has_forces {
        terms.add(new("force points r (earth)", per_force("r")));
        terms.add(new("force points v (earth)", per_force("v")));
    }
    let per_frame = |prefix: &str| -> Vec<String> {
        spec.frames
            .iter()
            .flat_map(|f| vector_names(&format!("{prefix}_{}", f.name), OWN_AXES))
            .collect()
    };
    terms.add(new("frame velocities (own axes)", per_frame("velocity")));
    terms.add(new(
        "frame angular velocities (own axes)",
        per_frame("omega"),
    ));
    terms.add(new(
        "body centres of mass (earth)",
        spec.bodies
            .iter()
            .flat_map(|b| vector_names(&format!("cm_{}", b.name), EARTH_AXES))
            .collect(),
    ));
    for f in &spec.frames {
        observed_names.push(format!("velocity_{}", f.name));
        observed_names.push(format!("omega_{}", f.name));
    }
    for b in &spec.bodies {
        observed_names.push(format!("cm_{}", b.name));
    }
    // Every observed output is compared, and nothing else is looked for.
    for o in info.observed {
        if !observed_names.iter().any(|x| x == o.name) {
            return Err(format!(
                "{name}: the observed output `{}` has no reference to compare with",
                o.name
            ));
        }
    }
    for o in &observed_names {
        if info.observed_offset(o).is_none() {
            return Err(format!("{name}: the generated model observes no `{o}`"));
        }
    }
    if let Some(h) = &hand {
        h.add_terms(&mut terms, name);
    }

    let defaults_ref: Vec<f64> = info
        .parameters
        .iter()
        .map(|p| base.parameter(p.name).unwrap_or(f64::NAN))
        .collect();
    let defaults_gen: Vec<f64> = info.parameters.iter().map(|p| p.default).collect();
    terms.push("parameter defaults", &defaults_gen, &defaults_ref)?;

    let pitch = (info.root_rotations.len() == 3).then(|| info.root_rotations[1].1);
    for _ in 0..samples {
        // Parameters: each scaled by its own random factor.
        let mut generated = model.boxed();
        let mut r = base.clone();
        for (i, p) in info.parameters.iter().enumerate() {
            let size = if p.default != 0.0 {
                p.default
            } else {
                sizes[i]
            };
            let x = size * rng.uniform(PARAMETER_FACTOR.0, PARAMETER_FACTOR.1);
            generated.set_parameter(i, x);
            r.set_parameter(p.name, x)?;
        }
        let q: Vec<f64> = (0..n)
            .map(|i| {
                if Some(i) == pitch {
                    rng.uniform(-MAX_PITCH, MAX_PITCH)
                } else if info.coordinate_units[i] == "rad" {
                    rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    rng.uniform(-1.0, 1.0)
                }
            })
            .collect();
        let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let u: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let ud: Vec<f64> = (0..m).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let udd: Vec<f64> = (0..m).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let point = Point {
            q: &q,
            qd: &qd,
            u: &u,
            ud: &ud,
            udd: &udd,
        };

        // The sampled scale is the "on" value.
        let scale_on = scale.map(|i| generated.parameter(i));
        let mut dynamics = Vec::new();
        for &on in &energy_states {
            if let (Some(on), Some(i), Some(x)) = (on, scale, scale_on) {
                let value = if on { x } else { 0.0 };
                generated.set_parameter(i, value);
                r.set_parameter(info.parameters[i].name, value)?;
            }
            let (m_ref, f_ref) = r.dynamics(&q, &qd, &u, &ud, &udd);
            terms.push(
                &energy_label(on, "L (Lagrangian)"),
                &[generated.lagrangian(&point)],
                &[r.lagrangian(&q, &qd, &u, &ud)],
            )?;
            let mut momenta = vec![0.0; n];
            generated.momenta(&point, &mut momenta);
            terms.push(
                &energy_label(on, "p = dL/dqd (momenta)"),
                &momenta,
                r.momenta(&q, &qd, &u, &ud).as_slice(),
            )?;
            dynamics.push((on, m_ref, f_ref));
        }
        for (ci, c) in configs.iter().enumerate() {
            for (s, &o) in c.options.iter().enumerate() {
                generated.set_selector(s, o);
            }
            if let (Some(on), Some(i), Some(x)) = (c.energy, scale, scale_on) {
                let value = if on { x } else { 0.0 };
                generated.set_parameter(i, value);
                r.set_parameter(info.parameters[i].name, value)?;
            }
            let (_, m_ref, f_ref) = dynamics
                .iter()
                .find(|(on, _, _)| *on == c.energy)
                .expect("one per energy state");
            // The first configuration of each energy state checks M.
            let first_of_state = configs[..ci].iter().all(|x| x.energy != c.energy);
            let mut mass = vec![0.0; n * n];
            let mut rhs = vec![0.0; n];
            generated.equations_of_motion(&point, &mut mass, &mut rhs);
            let mut out = vec![0.0; info.observed_len()];
            generated.observe(&point, &mut out);
            let observed = |o: &str| observed_slice(info, &out, o);
            let forces = r.applied_forces(&q, &qd, &u, &ud, &c.options);
            if first_of_state {
                terms.push(
                    &energy_label(c.energy, "M (mass matrix)"),
                    &mass,
                    &flatten_ref(m_ref),
                )?;
            }
            let rhs_ref = f_ref + &forces.q_forces;
            terms.push(&c.name("rhs = forcing + Q"), &rhs, rhs_ref.as_slice())?;
            terms.push(&c.name("Q"), observed("Q"), forces.q_forces.as_slice())?;
            // The torques at the reference's own accelerations.
            let qdd = m_ref
                .clone()
                .lu()
                .solve(&rhs_ref)
                .ok_or_else(|| format!("{name}: the reference's mass matrix is singular"))?;
            let tau_ref =
                r.joint_torques(&q, &qd, qdd.as_slice(), &u, &ud, &udd, &forces.input_forces);
            let mut tau = vec![0.0; m];
            generated.joint_torques(&point, qdd.as_slice(), &mut tau);
            terms.push(&c.name("tau (joint torques)"), &tau, tau_ref.as_slice())?;
            for f in &forces.forces {
                let fname = &f.name;
                terms.push(
                    &format!("F_{fname} {}", f.law),
                    observed(&format!("F_{fname}")),
                    &f.force,
                )?;
                for (o, value) in &f.observed {
                    terms.push(
                        &format!("{o}_{fname} {}", f.law),
                        observed(&format!("{o}_{fname}")),
                        &[*value],
                    )?;
                }
            }
            if ci == 0 {
                if has_forces {
                    let gen_r: Vec<f64> = spec
                        .forces
                        .iter()
                        .flat_map(|f| observed(&format!("r_{}", f.name)).to_vec())
                        .collect();
                    let gen_v: Vec<f64> = spec
                        .forces
                        .iter()
                        .flat_map(|f| observed(&format!("v_{}", f.name)).to_vec())
                        .collect();
                    let ref_r: Vec<f64> = forces.forces.iter().flat_map(|f| f.position).collect();
                    let ref_v: Vec<f64> = forces.forces.iter().flat_map(|f| f.velocity).collect();
                    terms.push("force points r (earth)", &gen_r, &ref_r)?;
                    terms.push("force points v (earth)", &gen_v, &ref_v)?;
                }
                let motions = r.frame_motions(&q, &qd, &u, &ud);
                let collect = |prefix: &str| -> Vec<f64> {
                    spec.frames
                        .iter()
                        .flat_map(|f| observed(&format!("{prefix}_{}", f.name)).to_vec())
                        .collect()
                };
                terms.push(
                    "frame velocities (own axes)",
                    &collect("velocity"),
                    &motions
                        .iter()
                        .flat_map(|x| x.velocity_local)
                        .collect::<Vec<_>>(),
                )?;
                terms.push(
                    "frame angular velocities (own axes)",
                    &collect("omega"),
                    &motions.iter().flat_map(|x| x.omega).collect::<Vec<_>>(),
                )?;
                let gen_cm: Vec<f64> = spec
                    .bodies
                    .iter()
                    .flat_map(|b| observed(&format!("cm_{}", b.name)).to_vec())
                    .collect();
                let ref_cm: Vec<f64> = r.centers_of_mass(&q, &u).into_iter().flatten().collect();
                terms.push("body centres of mass (earth)", &gen_cm, &ref_cm)?;
            }
            if let Some(h) = &hand {
                h.compare(&mut terms, &r, &point, c, info, &out)?;
            }
        }
    }
    Ok(Report {
        samples,
        seed,
        models: vec![name],
        terms: terms.list.iter().map(Comparison::report).collect(),
    })
}

/// The observed output `name` in what [`Model::observe`] wrote (empty when
/// the model has no such output: the term then reports the length mismatch).
fn observed_slice<'a>(info: &ModelInfo, out: &'a [f64], name: &str) -> &'a [f64] {
    match (
        info.observed_offset(name),
        info.observed.iter().find(|x| x.name == name),
    ) {
        (Some(at), Some(o)) => &out[at..at + o.len],
        _ => &[],
    }
}

/// The generated model and the spec name the same things in the same order.
fn check_same_model(model: &dyn Model, spec: &Spec) -> Result<(), String> {
    let info = model.info();
    let differ = |what: &str, generated: Vec<&str>, from_spec: Vec<&str>| {
        if generated == from_spec {
            Ok(())
        } else {
            Err(format!(
                "{}: the generated model's {what} are {generated:?}, the spec's {from_spec:?}",
                info.name
            ))
        }
    };
    differ(
        "coordinates",
        info.coordinates.to_vec(),
        spec.coordinates.iter().map(|v| v.name.as_str()).collect(),
    )?;
    differ(
        "inputs",
        info.inputs.to_vec(),
        spec.inputs.iter().map(|v| v.name.as_str()).collect(),
    )?;
    differ(
        "parameters",
        info.parameters.iter().map(|p| p.name).collect(),
        spec.parameters.iter().map(|p| p.name.as_str()).collect(),
    )?;
    differ(
        "frames",
        info.frames.to_vec(),
        spec.frames.iter().map(|f| f.name.as_str()).collect(),
    )?;
    differ(
        "bodies",
        info.bodies.to_vec(),
        spec.bodies.iter().map(|b| b.name.as_str()).collect(),
    )?;
    differ(
        "selectors",
        info.selectors.iter().map(|s| s.name).collect(),
        spec.selectors.iter().map(|s| s.name.as_str()).collect(),
    )?;
    for (g, s) in info.selectors.iter().zip(&spec.selectors) {
        differ(
            &format!("options of `{}`", s.name),
            g.options.to_vec(),
            s.options.iter().map(String::as_str).collect(),
        )?;
    }
    Ok(())
}

/// What each parameter is scaled from: its default, or, for a default of
/// 0 (a term switched off, such as the boxfish's heave drag), the median size
/// of the spec's nonzero parameters of the same dimension (0 when there is
/// none), so that the term the parameter switches off is compared too.
fn typical_sizes(spec: &Spec) -> Vec<f64> {
    spec.parameters
        .iter()
        .map(|p| {
            if p.value != 0.0 {
                return p.value;
            }
            let mut same: Vec<f64> = spec
                .parameters
                .iter()
                .filter(|o| o.dimension == p.dimension && o.value != 0.0)
                .map(|o| o.value.abs())
                .collect();
            same.sort_by(f64::total_cmp);
            same.get(same.len() / 2).copied().unwrap_or(0.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every term compares something: a term whose reference is zero at
    /// every sample (a check that cannot fail) would show a zero scale. The
    /// test suite runs every model (`runtime/tests/verify.rs`); this is the
    /// small one.
    #[test]
    fn a_few_samples_pass_and_exercise_every_term() {
        let report = verify(3, 11, &["cart_arm"]).unwrap();
        assert!(report.passed(), "{}", report.table());
        assert_eq!(report.models, ["cart_arm"]);
        assert!(report.terms.len() >= 10, "{}", report.table());
        for t in &report.terms {
            assert!(
                t.scale > 0.0,
                "{} {} is zero at every sample",
                t.model,
                t.term
            );
        }
        let summary = &report.summaries()[0];
        assert_eq!((summary.terms, summary.failed), (report.terms.len(), 0));
        assert!(verify(0, 1, &["cart_arm"]).is_err());
        let e = verify(1, 1, &["no_such_model"]).unwrap_err();
        assert!(e.contains("unknown model"), "{e}");
    }
}
