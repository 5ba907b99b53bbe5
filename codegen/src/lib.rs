//! The generator: model spec -> Symbolica derivation -> Rust source, a
//! Markdown/LaTeX rendering of the equations, and canonical derivative texts
//! for snapshot tests.
//!
//! Pipeline (one module each): [`laws`] parses the force-law expressions,
//! [`derive`] builds kinematics, the Lagrangian and the Euler-Lagrange terms,
//! [`cse`] and [`emit_rust`] write Rust, [`emit_math`] writes the equations
//! for people. [`generate`] runs them all.
//!
//! Only this crate links Symbolica, and only the build script of
//! `boxfish-generated` (or the `boxfish-codegen` command) calls it.

// Spec errors carry the spec text to render themselves; they are rare and
// end the run.
#![allow(clippy::result_large_err)]

pub mod cse;
pub mod derive;
pub mod emit_math;
pub mod emit_rust;
pub mod laws;
pub mod optimize;

use std::time::{Duration, Instant};

use boxfish_model_spec::{Spec, SpecError};

use crate::derive::{Equations, Kinematics, Symbols, lagrangian, rate_name};
use crate::emit_rust::{Model, Stats};

/// What the generator writes for one spec.
pub struct Generated {
    /// Formatted Rust module with the `@generated` header.
    pub rust: String,
    /// The equations as Markdown with LaTeX math.
    pub math: String,
    /// Canonical texts of selected derivatives, for snapshot tests.
    pub derivatives: String,
    /// Operation counts per emitted function.
    pub stats: Stats,
    /// Time spent deriving and emitting (not formatting or writing).
    pub elapsed: Duration,
}

/// A generator failure: a mistake in the spec, or an internal error.
#[derive(Debug)]
pub enum CodegenError {
    Spec(SpecError),
    Internal(String),
}

impl std::fmt::Display for CodegenError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CodegenError::Spec(e) => write!(f, "{}", e.render()),
            CodegenError::Internal(e) => write!(f, "internal generator error: {e}"),
        }
    }
}

impl std::error::Error for CodegenError {}

impl From<SpecError> for CodegenError {
    fn from(e: SpecError) -> Self {
        CodegenError::Spec(e)
    }
}

/// A fingerprint of the generator's own source: part of the stamp that
/// decides whether the build script must run Symbolica again.
pub fn generator_fingerprint() -> u64 {
    const SOURCES: &[&str] = &[
        include_str!("lib.rs"),
        include_str!("cse.rs"),
        include_str!("derive.rs"),
        include_str!("emit_math.rs"),
        include_str!("emit_rust.rs"),
        include_str!("laws.rs"),
        include_str!("optimize.rs"),
        include_str!("../Cargo.toml"),
    ];
    let mut h = Fnv::default();
    for s in SOURCES.iter().chain(boxfish_model_spec::SOURCES) {
        h.write(s.as_bytes());
    }
    h.finish()
}

/// FNV-1a: a stable hash (std's hasher may change between releases).
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// The stamp of one generation: spec text + generator source.
pub fn stamp(spec_text: &str) -> String {
    let mut h = Fnv::default();
    h.write(spec_text.as_bytes());
    h.write(&generator_fingerprint().to_le_bytes());
    format!("{:016x}", h.finish())
}

/// Run the whole pipeline on a spec file's text.
pub fn generate(path: &str, text: &str) -> Result<Generated, CodegenError> {
    let start = Instant::now();
    let spec = Spec::parse(path, text)?;
    check_names(&spec)?;
    let laws = spec
        .force_laws
        .iter()
        .map(|l| laws::parse_law(&spec, l))
        .collect::<Result<Vec<_>, _>>()?;
    let potential = symbolica::try_parse!(spec.potential.as_str()).map_err(|e| {
        let span = potential_span(&spec);
        CodegenError::Spec(spec.error(
            span,
            "lagrangian.potential",
            format!("malformed expression: {e}"),
        ))
    })?;
    let sym = Symbols::new(&spec);
    let kin = Kinematics::new(&spec, &sym);
    let l = lagrangian(&spec, &sym, &kin, potential);
    let eqs = Equations::derive(&sym, l);
    let model = Model {
        spec: &spec,
        sym: &sym,
        kin: &kin,
        eqs: &eqs,
        laws: &laws,
    };
    let (tokens, stats) = model.emit().map_err(CodegenError::Internal)?;
    let math = emit_math::render(&model);
    let derivatives = emit_math::derivative_texts(&model);
    let elapsed = start.elapsed();
    let token_text = tokens.to_string();
    let file: syn::File = syn::parse2(tokens).map_err(|e| {
        let _ = std::fs::write(std::env::temp_dir().join("boxfish-unparsable.rs"), &token_text);
        CodegenError::Internal(format!("emitted code does not parse: {e} (tokens written to the temp dir, boxfish-unparsable.rs)"))
    })?;
    let body = prettyplease::unparse(&file);
    let rust = format!(
        "// @generated by boxfish-codegen from {path}. Do not edit: edit the spec and run `cargo build`.\n\
         // stamp: {}\n\
         // Operation counts per evaluation (after CSE): {}\n\n{body}",
        stamp(text),
        stats
            .functions
            .iter()
            .map(|(name, o)| format!("{name} {}", o.total()))
            .collect::<Vec<_>>()
            .join(", "),
    );
    Ok(Generated {
        rust,
        math,
        derivatives,
        stats,
        elapsed,
    })
}

fn potential_span(spec: &Spec) -> std::ops::Range<usize> {
    match spec.text.find("potential") {
        Some(i) => i..i + "potential".len(),
        None => 0..0,
    }
}

/// Names the generator derives (rates, accelerations) must not collide with
/// the spec's own names.
fn check_names(spec: &Spec) -> Result<(), CodegenError> {
    let mut declared: Vec<&str> = spec.coordinates.iter().map(|c| c.name.as_str()).collect();
    declared.extend(spec.inputs.iter().map(|c| c.name.as_str()));
    declared.extend(spec.parameters.iter().map(|p| p.name.as_str()));
    let derived = spec
        .coordinates
        .iter()
        .flat_map(|c| [rate_name(&c.name, 1), rate_name(&c.name, 2)])
        .chain(
            spec.inputs
                .iter()
                .flat_map(|c| [rate_name(&c.name, 1), rate_name(&c.name, 2)]),
        );
    for d in derived {
        if declared.contains(&d.as_str()) {
            let at = spec
                .text
                .find(&format!("\"{d}\""))
                .map_or(0..0, |i| i..i + d.len() + 2);
            return Err(CodegenError::Spec(spec.error(
                at,
                "name",
                format!("`{d}` is the generated name of a rate; choose another name"),
            )));
        }
    }
    for law in &spec.force_laws {
        for d in &law.definitions {
            let is_temp = d
                .name
                .strip_prefix('t')
                .is_some_and(|r| !r.is_empty() && r.chars().all(|c| c.is_ascii_digit()));
            if is_temp {
                return Err(CodegenError::Spec(spec.error(
                    d.span.clone(),
                    &d.field,
                    format!("`{}` is reserved for the generator's temporaries", d.name),
                )));
            }
        }
    }
    Ok(())
}
