//! What `verify` reports: per term the largest relative error, per model a
//! summary, and the table `boxfish verify` prints.

use std::fmt::Write as _;

use super::{PARAMETER_FACTOR, TOLERANCE};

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
