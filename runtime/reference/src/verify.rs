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

use std::collections::HashMap;
use std::fmt::Write as _;

use boxfish_model::{Model, ModelInfo, Point};
use boxfish_model_spec::Spec;
use nalgebra::DMatrix;

use crate::reference::{self, Reference};
pub use crate::rng::Rng;

/// The largest relative error a term may have.
pub const TOLERANCE: f64 = 1e-9;

/// Half-width of the pitch range sampled, rad (|pitch| < 80 deg).
pub const MAX_PITCH: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// Range of the random factor every model parameter is scaled by, per sample.
pub const PARAMETER_FACTOR: (f64, f64) = (0.8, 1.2);

/// One compared quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct TermReport {
    /// The model's name.
    pub model: &'static str,
    pub term: String,
    /// Entries per sample.
    pub entries: usize,
    /// Largest |reference| over all entries and samples.
    pub scale: f64,
    /// Largest relative error.
    pub max_relative_error: f64,
    /// Where it occurred: sample index and entry name.
    pub worst_sample: usize,
    pub worst_entry: String,
}

impl TermReport {
    pub fn passed(&self) -> bool {
        self.max_relative_error <= TOLERANCE
    }
}

/// The worst term of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSummary {
    pub model: &'static str,
    /// Number of terms compared.
    pub terms: usize,
    /// Number of them beyond [`TOLERANCE`].
    pub failed: usize,
    /// The largest relative error of any of its terms, and that term.
    pub worst_relative_error: f64,
    pub worst_term: String,
}

/// Everything `verify` compared.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub samples: usize,
    pub seed: u64,
    /// The models compared, in order.
    pub models: Vec<&'static str>,
    pub terms: Vec<TermReport>,
}

impl Report {
    /// True when every term is within [`TOLERANCE`].
    pub fn passed(&self) -> bool {
        self.terms.iter().all(TermReport::passed)
    }

    /// The terms of one model.
    pub fn model_terms<'a>(&'a self, model: &'a str) -> impl Iterator<Item = &'a TermReport> {
        self.terms.iter().filter(move |t| t.model == model)
    }

    /// Per model: how many terms, how many failed, the worst.
    pub fn summaries(&self) -> Vec<ModelSummary> {
        self.models
            .iter()
            .map(|&model| {
                let mut s = ModelSummary {
                    model,
                    terms: 0,
                    failed: 0,
                    worst_relative_error: 0.0,
                    worst_term: "-".into(),
                };
                for t in self.model_terms(model) {
                    s.terms += 1;
                    s.failed += usize::from(!t.passed());
                    if t.max_relative_error > s.worst_relative_error || s.worst_term == "-" {
                        s.worst_relative_error = t.max_relative_error;
                        s.worst_term = t.term.clone();
                    }
                }
                s
            })
            .collect()
    }

    /// The table `boxfish verify` prints.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Generated equations vs the numeric Euler-Lagrange reference (automatic differentiation of the spec's Lagrangian,\n\
             applied forces from the spec's force laws evaluated by the reference; the boxfish's fluid forces also written by hand)."
        );
        let _ = writeln!(
            s,
            "{} random states per model (seed {}): |pitch| < 80 deg (the middle of three root rotations), other angles in [-180, 180] deg,\n\
             positions, rates and joint angles in [-1, 1], joint rates in [-2, 2], joint accelerations in [-5, 5] (SI, rad);\n\
             every model parameter scaled by a random factor in [{}, {}] (one whose default is 0: the median size of the spec's other\n\
             parameters of its dimension, so that no term is switched off); every option of every selector.",
            self.samples, self.seed, PARAMETER_FACTOR.0, PARAMETER_FACTOR.1
        );
        let _ = writeln!(
            s,
            "relative error = |generated - reference| / max(|reference|, scale), scale = the largest |reference| of the term over all samples\n\
             (for the parameter values: of each parameter); hand-written angles compared modulo 2 pi. Tolerance {TOLERANCE:e}.\n"
        );
        let name_w = self
            .terms
            .iter()
            .map(|t| t.term.len())
            .max()
            .unwrap_or(4)
            .max(4);
        let model_w = self
            .models
            .iter()
            .map(|m| m.len())
            .max()
            .unwrap_or(5)
            .max(5);
        let _ = writeln!(
            s,
            "{:<model_w$} {:<name_w$} {:>7} {:>10} {:>14}  {:<6} worst at",
            "model", "term", "entries", "scale", "max rel. error", "result"
        );
        for t in &self.terms {
            let _ = writeln!(
                s,
                "{:<model_w$} {:<name_w$} {:>7} {:>10.3e} {:>14.3e}  {:<6} {}",
                t.model,
                t.term,
                t.entries,
                t.scale,
                t.max_relative_error,
                if t.passed() { "ok" } else { "FAIL" },
                if t.worst_entry == "-" {
                    "-".to_string()
                } else {
                    format!("sample {}, {}", t.worst_sample, t.worst_entry)
                }
            );
        }
        let _ = writeln!(
            s,
            "\n{:<model_w$} {:>5} {:>6} {:>16}  {:<6} worst term",
            "model", "terms", "failed", "worst rel. error", "result"
        );
        for m in self.summaries() {
            let _ = writeln!(
                s,
                "{:<model_w$} {:>5} {:>6} {:>16.3e}  {:<6} {}",
                m.model,
                m.terms,
                m.failed,
                m.worst_relative_error,
                if m.failed == 0 { "ok" } else { "FAIL" },
                m.worst_term
            );
        }
        let failed = self.terms.iter().filter(|t| !t.passed()).count();
        if failed == 0 {
            let _ = writeln!(
                s,
                "\nall {} terms of {} model(s) within {TOLERANCE:e}: PASS",
                self.terms.len(),
                self.models.len()
            );
        } else {
            let _ = writeln!(
                s,
                "\n{failed} of {} terms exceed {TOLERANCE:e}: FAIL",
                self.terms.len()
            );
        }
        s
    }
}

/// Collects the generated and reference values of one term over the samples.
struct Term {
    model: &'static str,
    name: String,
    entry_names: Vec<String>,
    angle: bool,
    /// Judge each entry against its own scale (for lists of unrelated
    /// numbers, such as the parameter values).
    per_entry: bool,
    pairs: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Term {
    fn new(model: &'static str, name: impl Into<String>, entry_names: Vec<String>) -> Term {
        Term {
            model,
            name: name.into(),
            entry_names,
            angle: false,
            per_entry: false,
            pairs: Vec::new(),
        }
    }

    fn angle(mut self) -> Term {
        self.angle = true;
        self
    }

    fn per_entry(mut self) -> Term {
        self.per_entry = true;
        self
    }

    fn push(&mut self, generated: &[f64], reference: &[f64]) -> Result<(), String> {
        if generated.len() != self.entry_names.len() || reference.len() != self.entry_names.len() {
            return Err(format!(
                "{} {}: {} generated and {} reference entries, expected {}",
                self.model,
                self.name,
                generated.len(),
                reference.len(),
                self.entry_names.len()
            ));
        }
        self.pairs.push((generated.to_vec(), reference.to_vec()));
        Ok(())
    }

    fn report(&self) -> TermReport {
        let scale = self
            .pairs
            .iter()
            .flat_map(|(_, r)| r.iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let entry_scale: Vec<f64> = (0..self.entry_names.len())
            .map(|i| {
                self.pairs
                    .iter()
                    .fold(0.0f64, |m, (_, r)| m.max(r[i].abs()))
            })
            .collect();
        let mut worst = (0.0f64, 0usize, usize::MAX);
        for (k, (g, r)) in self.pairs.iter().enumerate() {
            for (i, (a, b)) in g.iter().zip(r).enumerate() {
                let scale = if self.per_entry {
                    entry_scale[i]
                } else {
                    scale
                };
                let mut diff = a - b;
                if self.angle {
                    diff = (diff + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                }
                let den = b.abs().max(scale);
                let rel = if !a.is_finite() || !b.is_finite() {
                    f64::INFINITY
                } else if diff == 0.0 {
                    0.0
                } else if den > 0.0 {
                    diff.abs() / den
                } else {
                    f64::INFINITY
                };
                if rel > worst.0 {
                    worst = (rel, k, i);
                }
            }
        }
        TermReport {
            model: self.model,
            term: self.name.clone(),
            entries: self.entry_names.len(),
            scale,
            max_relative_error: worst.0,
            worst_sample: worst.1,
            worst_entry: self
                .entry_names
                .get(worst.2)
                .cloned()
                .unwrap_or_else(|| "-".into()),
        }
    }
}

fn vector_names(prefix: &str, axes: [&str; 3]) -> Vec<String> {
    axes.iter().map(|a| format!("{prefix}_{a}")).collect()
}

const EARTH_AXES: [&str; 3] = ["X", "Y", "Z"];
const OWN_AXES: [&str; 3] = ["x", "y", "z"];

fn matrix_names(prefix: &str, rows: &[&str]) -> Vec<String> {
    let mut v = Vec::new();
    for a in rows {
        for b in rows {
            v.push(format!("{prefix}[{a},{b}]"));
        }
    }
    v
}

/// Row-major entries of a reference matrix.
fn flatten_ref(m: &DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// The terms of one model, by name, in the order of the table.
struct Terms {
    list: Vec<Term>,
    index: HashMap<String, usize>,
}

impl Terms {
    fn add(&mut self, term: Term) {
        self.index.insert(term.name.clone(), self.list.len());
        self.list.push(term);
    }

    fn push(&mut self, name: &str, generated: &[f64], reference: &[f64]) -> Result<(), String> {
        let i = *self
            .index
            .get(name)
            .ok_or_else(|| format!("verify has no term `{name}`"))?;
        self.list[i].push(generated, reference)
    }
}

/// One choice of every selector's option.
struct Config {
    /// `fin_law = paper, added_mass on`, empty for a model without selectors.
    label: String,
    options: Vec<usize>,
    /// Whether the fluid-energy terms are on (`None`: the model has none).
    energy: Option<bool>,
}

impl Config {
    fn name(&self, base: &str) -> String {
        if self.label.is_empty() {
            base.to_string()
        } else {
            format!("{base} ({})", self.label)
        }
    }
}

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
    let mut terms = Terms {
        list: Vec::new(),
        index: HashMap::new(),
    };
    let name = info.name;
    let new = |t: &str, entries: Vec<String>| Term::new(name, t, entries);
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
        terms: terms.list.iter().map(Term::report).collect(),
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

/// The boxfish's fluid forces written by hand ([`Reference::boxfish_forces`])
/// against the generated ones, under each fin law and wake law.
struct HandTerms {
    /// Index of the `fin_law` selector.
    fin_selector: usize,
    /// Option index of each fin law.
    fin_laws: Vec<(usize, reference::FinLaw)>,
    /// Index of the `wake_law` selector.
    wake_selector: usize,
    /// Option index of each wake law.
    wake_laws: Vec<(usize, reference::WakeLaw)>,
}

const FINS: [&str; 3] = ["L", "R", "T"];

impl HandTerms {
    /// For the boxfish: its spec must have what the hand-written forces read.
    fn new(model: &dyn Model, spec: &Spec) -> Result<Option<HandTerms>, String> {
        let info = model.info();
        if info.name != "boxfish" {
            return Ok(None);
        }
        let forces: Vec<&str> = spec.forces.iter().map(|f| f.name.as_str()).collect();
        let (Some(fin_selector), Some(wake_selector), true, true) = (
            info.selector("fin_law"),
            info.selector("wake_law"),
            forces == ["L", "R", "T", "body", "wake_L", "wake_R", "wake_T"],
            (info.n(), info.m()) == (6, 3),
        ) else {
            return Err(
                "boxfish: the hand-written fluid forces need 6 coordinates, 3 inputs, the forces L, R, T, body, wake_L, wake_R, wake_T and the selectors fin_law and wake_law"
                    .into(),
            );
        };
        let mut fin_laws = Vec::new();
        for (i, o) in info.selectors[fin_selector].options.iter().enumerate() {
            let law = match *o {
                "quasi-steady" => reference::FinLaw::QuasiSteady,
                "paper" => reference::FinLaw::Paper,
                "none" => reference::FinLaw::None,
                other => {
                    return Err(format!(
                        "boxfish: no hand-written fin law `{other}` to compare with"
                    ));
                }
            };
            fin_laws.push((i, law));
        }
        let mut wake_laws = Vec::new();
        for (i, o) in info.selectors[wake_selector].options.iter().enumerate() {
            let law = match *o {
                "none" => reference::WakeLaw::None,
                "lighthill" => reference::WakeLaw::Lighthill,
                other => {
                    return Err(format!(
                        "boxfish: no hand-written wake law `{other}` to compare with"
                    ));
                }
            };
            wake_laws.push((i, law));
        }
        Ok(Some(HandTerms {
            fin_selector,
            fin_laws,
            wake_selector,
            wake_laws,
        }))
    }

    fn fin_law_name(law: reference::FinLaw) -> &'static str {
        match law {
            reference::FinLaw::QuasiSteady => "quasi-steady",
            reference::FinLaw::Paper => "paper",
            reference::FinLaw::None => "none",
        }
    }

    fn wake_law_name(law: reference::WakeLaw) -> &'static str {
        match law {
            reference::WakeLaw::None => "none",
            reference::WakeLaw::Lighthill => "lighthill",
        }
    }

    fn add_terms(&self, terms: &mut Terms, model: &'static str) {
        let coords = ["X", "Y", "Z", "phi", "theta", "psi"];
        let fin_vectors = |prefix: &str| -> Vec<String> {
            FINS.iter()
                .flat_map(|f| vector_names(&format!("{prefix}_{f}"), EARTH_AXES))
                .collect()
        };
        terms.add(Term::new(
            model,
            "hand: fin C.P. positions",
            fin_vectors("r"),
        ));
        terms.add(Term::new(
            model,
            "hand: fin C.P. velocities",
            fin_vectors("v"),
        ));
        for &(_, wake) in &self.wake_laws {
            for &(_, law) in &self.fin_laws {
                let l = Self::fin_law_name(law);
                let w = Self::wake_law_name(wake);
                terms.add(Term::new(
                    model,
                    format!("hand: Q {l}, wake {w}"),
                    coords.iter().map(|c| format!("Q_{c}")).collect(),
                ));
            }
            if wake != reference::WakeLaw::None {
                let w = Self::wake_law_name(wake);
                terms.add(Term::new(
                    model,
                    format!("hand: wake forces {w}"),
                    fin_vectors("F_wake"),
                ));
            }
        }
        for &(_, law) in &self.fin_laws {
            let l = Self::fin_law_name(law);
            for f in FINS {
                terms.add(
                    Term::new(
                        model,
                        format!("hand: alpha_{f} {l}"),
                        vec![format!("alpha_{f}")],
                    )
                    .angle(),
                );
            }
            for f in FINS {
                terms.add(Term::new(
                    model,
                    format!("hand: F_{f} {l}"),
                    vector_names(&format!("F_{f}"), EARTH_AXES),
                ));
            }
            terms.add(Term::new(
                model,
                format!("hand: fin speeds {l}"),
                FINS.iter().map(|f| format!("speed_{f}")).collect(),
            ));
            terms.add(Term::new(
                model,
                format!("hand: F_body {l}"),
                vector_names("F_body", EARTH_AXES),
            ));
        }
    }

    fn compare(
        &self,
        terms: &mut Terms,
        r: &Reference,
        x: &Point,
        config: &Config,
        info: &ModelInfo,
        out: &[f64],
    ) -> Result<(), String> {
        let observed = |o: &str| observed_slice(info, out, o);
        let (fin_option, wake_option) = (
            config.options[self.fin_selector],
            config.options[self.wake_selector],
        );
        let (Some(&(_, law)), Some(&(_, wake))) = (
            self.fin_laws.iter().find(|(i, _)| *i == fin_option),
            self.wake_laws.iter().find(|(i, _)| *i == wake_option),
        ) else {
            return Ok(());
        };
        let (l, w) = (Self::fin_law_name(law), Self::wake_law_name(wake));
        let hand = r.boxfish_forces(x.q, x.qd, x.u, x.ud, law, wake);
        terms.push(
            &format!("hand: Q {l}, wake {w}"),
            observed("Q"),
            hand.q_forces.as_slice(),
        )?;
        if wake != reference::WakeLaw::None {
            let generated: Vec<f64> = FINS
                .iter()
                .flat_map(|f| observed(&format!("F_wake_{f}")).to_vec())
                .collect();
            let by_hand: Vec<f64> = hand.wake.iter().flatten().copied().collect();
            terms.push(&format!("hand: wake forces {w}"), &generated, &by_hand)?;
        }
        for (i, f) in FINS.iter().enumerate() {
            terms.push(
                &format!("hand: alpha_{f} {l}"),
                observed(&format!("alpha_{f}")),
                &[hand.fins[i].alpha],
            )?;
            terms.push(
                &format!("hand: F_{f} {l}"),
                observed(&format!("F_{f}")),
                &hand.fins[i].force,
            )?;
        }
        let speeds: Vec<f64> = FINS
            .iter()
            .flat_map(|f| observed(&format!("speed_{f}")).to_vec())
            .collect();
        terms.push(
            &format!("hand: fin speeds {l}"),
            &speeds,
            &hand.fins.map(|f| f.speed),
        )?;
        terms.push(
            &format!("hand: F_body {l}"),
            observed("F_body"),
            &hand.body_drag,
        )?;
        if law == reference::FinLaw::QuasiSteady {
            let gen_r: Vec<f64> = FINS
                .iter()
                .flat_map(|f| observed(&format!("r_{f}")).to_vec())
                .collect();
            let gen_v: Vec<f64> = FINS
                .iter()
                .flat_map(|f| observed(&format!("v_{f}")).to_vec())
                .collect();
            let ref_r: Vec<f64> = hand.fins.iter().flat_map(|f| f.position).collect();
            let ref_v: Vec<f64> = hand.fins.iter().flat_map(|f| f.velocity).collect();
            terms.push("hand: fin C.P. positions", &gen_r, &ref_r)?;
            terms.push("hand: fin C.P. velocities", &gen_v, &ref_v)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_error_uses_the_term_scale_and_wraps_angles() {
        let mut t = Term::new("m", "x", vec!["a".into(), "b".into()]);
        t.push(&[1.0, 1e-3 + 1e-6], &[1.0, 1e-3]).unwrap();
        t.push(&[2.0, 0.0], &[2.0 + 2e-6, 0.0]).unwrap();
        let r = t.report();
        assert_eq!(r.scale, 2.0 + 2e-6);
        // 1e-6 / 2.000002 on entry b of sample 0, 2e-6 / 2.000002 on a of sample 1.
        assert!((r.max_relative_error - 2e-6 / (2.0 + 2e-6)).abs() < 1e-15);
        assert_eq!((r.worst_sample, r.worst_entry.as_str()), (1, "a"));

        let mut a = Term::new("m", "alpha", vec!["alpha".into()]).angle();
        a.push(&[-std::f64::consts::PI + 1e-12], &[std::f64::consts::PI])
            .unwrap();
        assert!(a.report().max_relative_error < 1e-11);

        let mut n = Term::new("m", "nan", vec!["a".into()]);
        n.push(&[f64::NAN], &[1.0]).unwrap();
        assert!(!n.report().passed(), "a NaN must fail");
    }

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

    #[test]
    fn rng_is_deterministic_and_in_range() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..100 {
            let x = a.uniform(-2.0, 3.0);
            assert_eq!(x, b.uniform(-2.0, 3.0));
            assert!((-2.0..3.0).contains(&x));
        }
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }
}
