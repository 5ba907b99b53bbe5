//! `boxfish verify`: the generated equations against the independent
//! numeric reference ([`crate::reference::Reference`], automatic
//! differentiation of the same Lagrangian and the fluid forces written a
//! second time by hand) at random states.
//!
//! Per term (mass matrix, forcing, generalized forces under each fin law,
//! each fin's angle of attack and earth-frame force, ...) the report gives
//! the largest relative error over all entries and samples, with
//!
//! ```text
//! relative error = |generated - reference| / max(|reference|, scale)
//! scale          = the largest |reference| of that term over all samples
//! ```
//!
//! so that entries which happen to vanish are judged against the size of
//! the whole quantity. Angles are compared modulo 2 pi.

use std::fmt::Write as _;

use boxfish_generated::{boxfish as gen_boxfish, cart_arm as gen_cart};
use boxfish_model_spec::Spec;

use crate::reference::{self, Reference};

/// The largest relative error a term may have.
pub const TOLERANCE: f64 = 1e-9;

/// Half-width of the pitch range sampled, rad (|pitch| < 80 deg).
pub const MAX_PITCH: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// Range of the random factor every model parameter is scaled by, per sample.
pub const PARAMETER_FACTOR: (f64, f64) = (0.8, 1.2);

/// One compared quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct TermReport {
    /// `boxfish` or `cart_arm`.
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

/// Everything `verify` compared.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub samples: usize,
    pub seed: u64,
    pub terms: Vec<TermReport>,
}

impl Report {
    /// True when every term is within [`TOLERANCE`].
    pub fn passed(&self) -> bool {
        self.terms.iter().all(TermReport::passed)
    }

    /// The table `boxfish verify` prints.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Generated equations vs the numeric Euler-Lagrange reference (automatic differentiation, forces by hand)."
        );
        let _ = writeln!(
            s,
            "{} random states (seed {}): |pitch| < 80 deg, other angles in [-180, 180] deg, positions, rates and joint angles in [-1, 1],\n\
             joint rates in [-2, 2], joint accelerations in [-5, 5] (SI, rad); every model parameter scaled by a random factor in [{}, {}].",
            self.samples, self.seed, PARAMETER_FACTOR.0, PARAMETER_FACTOR.1
        );
        let _ = writeln!(
            s,
            "relative error = |generated - reference| / max(|reference|, scale), scale = the largest |reference| of the term over all samples\n\
             (for the parameter values: of each parameter); angles compared modulo 2 pi. Tolerance {TOLERANCE:e}.\n"
        );
        let name_w = self
            .terms
            .iter()
            .map(|t| t.term.len())
            .max()
            .unwrap_or(4)
            .max(4);
        let _ = writeln!(
            s,
            "{:<9} {:<name_w$} {:>7} {:>10} {:>14}  {:<6} worst at",
            "model", "term", "entries", "scale", "max rel. error", "result"
        );
        for t in &self.terms {
            let _ = writeln!(
                s,
                "{:<9} {:<name_w$} {:>7} {:>10.3e} {:>14.3e}  {:<6} {}",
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
        let failed = self.terms.iter().filter(|t| !t.passed()).count();
        if failed == 0 {
            let _ = writeln!(
                s,
                "\nall {} terms within {TOLERANCE:e}: PASS",
                self.terms.len()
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

/// SplitMix64: small, deterministic, any seed (0 included) is fine.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn array<const K: usize>(&mut self, lo: f64, hi: f64) -> [f64; K] {
        std::array::from_fn(|_| self.uniform(lo, hi))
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

fn names(prefix: &str, parts: &[&str]) -> Vec<String> {
    parts.iter().map(|p| format!("{prefix}{p}")).collect()
}

fn matrix_names(prefix: &str, rows: &[&str]) -> Vec<String> {
    let mut v = Vec::new();
    for a in rows {
        for b in rows {
            v.push(format!("{prefix}[{a},{b}]"));
        }
    }
    v
}

fn flatten<const K: usize>(m: &[[f64; K]; K]) -> Vec<f64> {
    m.iter().flat_map(|r| r.iter().copied()).collect()
}

/// Row-major entries of a reference matrix.
fn flatten_ref(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Compare at `samples` random states drawn from `seed`.
pub fn verify(samples: usize, seed: u64) -> Result<Report, String> {
    if samples == 0 {
        return Err("`--samples` must be at least 1".into());
    }
    let mut rng = Rng::new(seed);
    let mut terms = boxfish_terms(samples, &mut rng)?;
    terms.extend(cart_arm_terms(samples, &mut rng)?);
    Ok(Report {
        samples,
        seed,
        terms: terms.iter().map(Term::report).collect(),
    })
}

fn boxfish_terms(samples: usize, rng: &mut Rng) -> Result<Vec<Term>, String> {
    const MODEL: &str = "boxfish";
    let base = Reference::new(&Spec::boxfish())?;
    if base.n() != gen_boxfish::N_COORDINATES || base.m() != gen_boxfish::N_INPUTS {
        return Err(format!(
            "the reference has {} coordinates and {} inputs, the generated code {} and {}",
            base.n(),
            base.m(),
            gen_boxfish::N_COORDINATES,
            gen_boxfish::N_INPUTS
        ));
    }
    let coords = gen_boxfish::COORDINATES;
    let fins = ["L", "R", "T"];
    let xyz = ["X", "Y", "Z"];
    let laws = [
        (
            gen_boxfish::FinLaw::QuasiSteady,
            reference::FinLaw::QuasiSteady,
        ),
        (gen_boxfish::FinLaw::Paper, reference::FinLaw::Paper),
    ];

    let param_names: Vec<String> = gen_boxfish::PARAMETER_NAMES
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut t_params = Term::new(MODEL, "parameter defaults", param_names).per_entry();
    let mut t_mass = Term::new(MODEL, "M (mass matrix)", matrix_names("M", &coords));
    let mut t_forcing = Term::new(MODEL, "forcing", names("f_", &coords));
    let mut t_pos = Term::new(
        MODEL,
        "fin C.P. positions",
        fin_vector_names("r", &fins, &xyz),
    );
    let mut t_vel = Term::new(
        MODEL,
        "fin C.P. velocities",
        fin_vector_names("v", &fins, &xyz),
    );
    let mut per_law: Vec<Vec<Term>> = Vec::new();
    for (law, _) in &laws {
        let l = law.name();
        let mut v = vec![Term::new(MODEL, format!("Q {l}"), names("Q_", &coords))];
        for f in fins {
            v.push(Term::new(MODEL, format!("alpha_{f} {l}"), vec![format!("alpha_{f}")]).angle());
        }
        for f in fins {
            v.push(Term::new(
                MODEL,
                format!("F_{f} {l}"),
                names(&format!("F_{f}_"), &xyz),
            ));
        }
        v.push(Term::new(
            MODEL,
            format!("fin speeds {l}"),
            names("speed_", &fins),
        ));
        v.push(Term::new(
            MODEL,
            format!("F_body {l}"),
            names("F_body_", &xyz),
        ));
        per_law.push(v);
    }

    let defaults = gen_boxfish::Parameters::default();
    let ref_defaults: Vec<f64> = gen_boxfish::PARAMETER_NAMES
        .iter()
        .map(|n| {
            base.parameter(n)
                .ok_or_else(|| format!("the boxfish spec has no parameter `{n}`"))
        })
        .collect::<Result<_, _>>()?;
    t_params.push(&defaults.values(), &ref_defaults)?;

    for _ in 0..samples {
        // Parameters: each scaled by its own random factor.
        let mut p = defaults;
        let mut r = base.clone();
        for (name, v) in gen_boxfish::PARAMETER_NAMES.iter().zip(defaults.values()) {
            let x = v * rng.uniform(PARAMETER_FACTOR.0, PARAMETER_FACTOR.1);
            p.set(name, x)?;
            r.set_parameter(name, x)?;
        }
        let mut q: [f64; 6] = rng.array(-1.0, 1.0);
        q[3] = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        q[4] = rng.uniform(-MAX_PITCH, MAX_PITCH);
        q[5] = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let qd: [f64; 6] = rng.array(-1.0, 1.0);
        let u: [f64; 3] = rng.array(-1.0, 1.0);
        let ud: [f64; 3] = rng.array(-2.0, 2.0);
        let udd: [f64; 3] = rng.array(-5.0, 5.0);

        let (m_ref, f_ref) = r.dynamics(&q, &qd, &u, &ud, &udd);
        t_mass.push(
            &flatten(&gen_boxfish::mass_matrix(&q, &u, &p)),
            &flatten_ref(&m_ref),
        )?;
        t_forcing.push(
            &gen_boxfish::forcing(&q, &qd, &u, &ud, &udd, &p),
            f_ref.as_slice(),
        )?;

        for ((law, ref_law), t) in laws.iter().zip(per_law.iter_mut()) {
            let laws = gen_boxfish::Laws { fin_law: *law };
            let g = gen_boxfish::generalized_forces(&q, &qd, &u, &ud, &p, &laws);
            let o = gen_boxfish::observe(&q, &qd, &u, &ud, &p, &laws);
            let f = r.boxfish_forces(&q, &qd, &u, &ud, *ref_law);
            t[0].push(&g, f.q_forces.as_slice())?;
            let alphas = [o.alpha_L, o.alpha_R, o.alpha_T];
            let forces = [o.F_L, o.F_R, o.F_T];
            for i in 0..3 {
                t[1 + i].push(&[alphas[i]], &[f.fins[i].alpha])?;
                t[4 + i].push(&forces[i], &f.fins[i].force)?;
            }
            t[7].push(&[o.speed_L, o.speed_R, o.speed_T], &f.fins.map(|x| x.speed))?;
            t[8].push(&o.F_body, &f.body_drag)?;
            if *law == gen_boxfish::FinLaw::QuasiSteady {
                let gp: Vec<f64> = [o.r_L, o.r_R, o.r_T].concat();
                let rp: Vec<f64> = f.fins.iter().flat_map(|x| x.position).collect();
                t_pos.push(&gp, &rp)?;
                let gv: Vec<f64> = [o.v_L, o.v_R, o.v_T].concat();
                let rv: Vec<f64> = f.fins.iter().flat_map(|x| x.velocity).collect();
                t_vel.push(&gv, &rv)?;
            }
        }
    }
    let mut out = vec![t_params, t_mass, t_forcing, t_pos, t_vel];
    for v in per_law {
        out.extend(v);
    }
    Ok(out)
}

fn fin_vector_names(prefix: &str, fins: &[&str], axes: &[&str]) -> Vec<String> {
    let mut v = Vec::new();
    for f in fins {
        for a in axes {
            v.push(format!("{prefix}_{f}_{a}"));
        }
    }
    v
}

/// The cart-arm: M, forcing, and Q of its linear damping `F = -k_d v` at each
/// force's point (in the cart's coordinates; an isotropic damping gives the
/// same `-k_d v` in earth coordinates).
fn cart_arm_terms(samples: usize, rng: &mut Rng) -> Result<Vec<Term>, String> {
    const MODEL: &str = "cart_arm";
    let spec = Spec::cart_arm();
    let base = Reference::new(&spec)?;
    if base.n() != gen_cart::N_COORDINATES || base.m() != gen_cart::N_INPUTS {
        return Err(
            "the cart-arm reference and generated code disagree on the number of coordinates"
                .into(),
        );
    }
    let mut points = Vec::new();
    for force in &spec.forces {
        let law = force
            .laws
            .first()
            .and_then(|&i| spec.force_laws.get(i))
            .map(|l| l.name.as_str());
        if law != Some("linear-damping") || force.laws.len() != 1 {
            return Err(format!(
                "the cart-arm force `{}` does not use the one law this check knows (linear-damping)",
                force.name
            ));
        }
        points.push((force.frame, force.point.clone()));
    }
    let coords = gen_cart::COORDINATES;
    let mut t_params = Term::new(
        MODEL,
        "parameter defaults",
        gen_cart::PARAMETER_NAMES
            .iter()
            .map(|s| s.to_string())
            .collect(),
    )
    .per_entry();
    let mut t_mass = Term::new(MODEL, "M (mass matrix)", matrix_names("M", &coords));
    let mut t_forcing = Term::new(MODEL, "forcing", names("f_", &coords));
    let mut t_q = Term::new(MODEL, "Q linear-damping", names("Q_", &coords));

    let defaults = gen_cart::Parameters::default();
    let ref_defaults: Vec<f64> = gen_cart::PARAMETER_NAMES
        .iter()
        .map(|n| {
            base.parameter(n)
                .ok_or_else(|| format!("the cart-arm spec has no parameter `{n}`"))
        })
        .collect::<Result<_, _>>()?;
    t_params.push(&defaults.values(), &ref_defaults)?;

    for _ in 0..samples {
        let mut p = defaults;
        let mut r = base.clone();
        for (name, v) in gen_cart::PARAMETER_NAMES.iter().zip(defaults.values()) {
            let x = v * rng.uniform(PARAMETER_FACTOR.0, PARAMETER_FACTOR.1);
            p.set(name, x)?;
            r.set_parameter(name, x)?;
        }
        let mut q: [f64; 3] = rng.array(-1.0, 1.0);
        q[2] = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let qd: [f64; 3] = rng.array(-1.0, 1.0);
        let u: [f64; 1] = [rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)];
        let ud: [f64; 1] = rng.array(-2.0, 2.0);
        let udd: [f64; 1] = rng.array(-5.0, 5.0);

        let (m_ref, f_ref) = r.dynamics(&q, &qd, &u, &ud, &udd);
        t_mass.push(
            &flatten(&gen_cart::mass_matrix(&q, &u, &p)),
            &flatten_ref(&m_ref),
        )?;
        t_forcing.push(
            &gen_cart::forcing(&q, &qd, &u, &ud, &udd, &p),
            f_ref.as_slice(),
        )?;

        let k_d = r.parameter("k_d").ok_or("the cart-arm spec has no `k_d`")?;
        let mut q_ref = nalgebra::DVector::<f64>::zeros(3);
        for (frame, point) in &points {
            let point = r.resolve_point(point)?;
            let v = r.point_velocity(*frame, point, &q, &qd, &u, &ud);
            q_ref += r.generalized_force_of(*frame, point, v.map(|x| -k_d * x), &q, &u);
        }
        let g = gen_cart::generalized_forces(&q, &qd, &u, &ud, &p, &gen_cart::Laws::default());
        t_q.push(&g, q_ref.as_slice())?;
    }
    Ok(vec![t_params, t_mass, t_forcing, t_q])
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
    /// every sample (a check that cannot fail) would show a zero scale.
    #[test]
    fn a_few_samples_pass_and_exercise_every_term() {
        let report = verify(3, 11).unwrap();
        assert!(report.passed(), "{}", report.table());
        assert!(report.terms.len() >= 20);
        for t in &report.terms {
            assert!(
                t.scale > 0.0,
                "{} {} is zero at every sample",
                t.model,
                t.term
            );
        }
        assert!(verify(0, 1).is_err());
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
