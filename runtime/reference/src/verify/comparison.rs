//! One compared quantity collected over the samples, the names of its
//! entries, and one choice of every selector's option.

use std::collections::HashMap;

use nalgebra::DMatrix;

use super::report::TermReport;

/// Collects the generated and reference values of one term over the samples.
pub(super) struct Comparison {
    pub(super) model: &'static str,
    pub(super) name: String,
    pub(super) entry_names: Vec<String>,
    pub(super) angle: bool,
    /// Judge each entry against its own scale (for lists of unrelated
    /// numbers, such as the parameter values).
    pub(super) per_entry: bool,
    pub(super) pairs: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Comparison {
    pub(super) fn new(
        model: &'static str,
        name: impl Into<String>,
        entry_names: Vec<String>,
    ) -> Comparison {
        Comparison {
            model,
            name: name.into(),
            entry_names,
            angle: false,
            per_entry: false,
            pairs: Vec::new(),
        }
    }

    pub(super) fn angle(mut self) -> Comparison {
        self.angle = true;
        self
    }

    pub(super) fn per_entry(mut self) -> Comparison {
        self.per_entry = true;
        self
    }

    pub(super) fn push(&mut self, generated: &[f64], reference: &[f64]) -> Result<(), String> {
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

    pub(super) fn report(&self) -> TermReport {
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

pub(super) fn vector_names(prefix: &str, axes: [&str; 3]) -> Vec<String> {
    axes.iter().map(|a| format!("{prefix}_{a}")).collect()
}

pub(super) const EARTH_AXES: [&str; 3] = ["X", "Y", "Z"];
pub(super) const OWN_AXES: [&str; 3] = ["x", "y", "z"];

pub(super) fn matrix_names(prefix: &str, rows: &[&str]) -> Vec<String> {
    let mut v = Vec::new();
    for a in rows {
        for b in rows {
            v.push(format!("{prefix}[{a},{b}]"));
        }
    }
    v
}

/// Row-major entries of a reference matrix.
pub(super) fn flatten_ref(m: &DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// The terms of one model, by name, in the order of the table.
pub(super) struct Comparisons {
    pub(super) list: Vec<Comparison>,
    pub(super) index: HashMap<String, usize>,
}

impl Comparisons {
    pub(super) fn add(&mut self, term: Comparison) {
        self.index.insert(term.name.clone(), self.list.len());
        self.list.push(term);
    }

    pub(super) fn push(
        &mut self,
        name: &str,
        generated: &[f64],
        reference: &[f64],
    ) -> Result<(), String> {
        let i = *self
            .index
            .get(name)
            .ok_or_else(|| format!("verify has no term `{name}`"))?;
        self.list[i].push(generated, reference)
    }
}

/// One choice of every selector's option.
pub(super) struct Config {
    /// `fin_law = paper, added_mass on`, empty for a model without selectors.
    pub(super) label: String,
    pub(super) options: Vec<usize>,
    /// Whether the fluid-energy terms are on (`None`: the model has none).
    pub(super) energy: Option<bool>,
}

impl Config {
    pub(super) fn name(&self, base: &str) -> String {
        if self.label.is_empty() {
            base.to_string()
        } else {
            format!("{base} ({})", self.label)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_error_uses_the_term_scale_and_wraps_angles() {
        let mut t = Comparison::new("m", "x", vec!["a".into(), "b".into()]);
        t.push(&[1.0, 1e-3 + 1e-6], &[1.0, 1e-3]).unwrap();
        t.push(&[2.0, 0.0], &[2.0 + 2e-6, 0.0]).unwrap();
        let r = t.report();
        assert_eq!(r.scale, 2.0 + 2e-6);
        // 1e-6 / 2.000002 on entry b of sample 0, 2e-6 / 2.000002 on a of sample 1.
        assert!((r.max_relative_error - 2e-6 / (2.0 + 2e-6)).abs() < 1e-15);
        assert_eq!((r.worst_sample, r.worst_entry.as_str()), (1, "a"));

        let mut a = Comparison::new("m", "alpha", vec!["alpha".into()]).angle();
        a.push(&[-std::f64::consts::PI + 1e-12], &[std::f64::consts::PI])
            .unwrap();
        assert!(a.report().max_relative_error < 1e-11);

        let mut n = Comparison::new("m", "nan", vec!["a".into()]);
        n.push(&[f64::NAN], &[1.0]).unwrap();
        assert!(!n.report().passed(), "a NaN must fail");
    }
}
