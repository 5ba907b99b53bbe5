//! The generator: model spec -> Symbolica derivation -> Rust source, a
//! Markdown/LaTeX rendering of the equations, and canonical derivative texts
//! for snapshot tests.
//!
//! Two stages, data flowing down: [`derive`] turns the spec into Symbolica
//! expressions (the force laws parsed, then the closed-form route's
//! Euler-Lagrange terms or the recursive route's program over the frame
//! tree); [`emit`] writes them as Rust and as the equations page.
//! [`generate`] runs both.
//!
//! Only this crate links Symbolica, and only the build script of
//! `boxfish-generated` (or the `boxfish-codegen` command) calls it.

// Spec errors carry the spec text to render themselves; they are rare and
// end the run.
#![allow(clippy::result_large_err)]

pub mod derive;
pub mod emit;

use std::time::{Duration, Instant};

use boxfish_model_spec::{Route, Spec, SpecError};

use crate::derive::closed_form::{self, Equations, Kinematics, lagrangian};
use crate::derive::symbols::{Symbols, rate_name};
use crate::emit::emitter::Emitter;
use crate::emit::stats::Stats;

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

/// Run the whole pipeline on a spec file's text. `stamp` goes into the
/// header (see `boxfish_stamp`): the caller computes it, from the spec text
/// and the generator's sources on disk.
pub fn generate(path: &str, text: &str, stamp: &str) -> Result<Generated, CodegenError> {
    let start = Instant::now();
    let spec = Spec::parse(path, text)?;
    check_names(&spec)?;
    let laws = spec
        .force_laws
        .iter()
        .map(|l| crate::derive::laws::parse_law(&spec, l))
        .collect::<Result<Vec<_>, _>>()?;
    let potential_text = boxfish_model_spec::expr::exact_numbers(&spec.potential);
    let potential = symbolica::try_parse!(potential_text.as_str()).map_err(|e| {
        let span = potential_span(&spec);
        CodegenError::Spec(spec.error(
            span,
            "lagrangian.potential",
            format!("malformed expression: {e}"),
        ))
    })?;
    let energy_laws = spec
        .energy_laws
        .iter()
        .map(|l| crate::derive::laws::parse_energy_law(&spec, l))
        .collect::<Result<Vec<_>, _>>()?;
    let sym = Symbols::new(&spec);
    // A spec that does not name its route and that the recursive route
    // cannot take (a coordinate below the root) gets the closed form.
    let mut spec = spec;
    if !spec.derivation.stated
        && spec.derivation.route == Route::Recursive
        && let Err(why) = crate::derive::recursive::supports(&spec)
    {
        eprintln!(
            "boxfish-codegen: {}: the closed-form route, since {why}",
            spec.path
        );
        spec.derivation.route = Route::ClosedForm;
    }
    let derivation = spec.derivation.clone();
    let needs_closed_form = derivation.route == Route::ClosedForm || derivation.cross_check;
    // The closed form first: Symbolica orders terms by when their symbols
    // were first made, and its texts should not depend on the other route.
    let closed = if needs_closed_form {
        let kin = Kinematics::new(&spec, &sym);
        let fluid = spec
            .fluid_energies
            .iter()
            .map(|e| closed_form::fluid_energy(&sym, &kin, e, &energy_laws[e.law]))
            .collect::<Result<Vec<_>, _>>()
            .map_err(CodegenError::Internal)?;
        let bodies = lagrangian(&spec, &sym, &kin, potential.clone());
        let (water, scale) = closed_form::water_lagrangian(&spec, &fluid);
        let eqs = Equations::derive(&sym, bodies, water, scale);
        closed_form::check_definite(&spec, &sym, &eqs.mass_matrix, &fluid)?;
        Some((kin, eqs))
    } else {
        None
    };
    // The closed form's derivative texts before anything of the other route
    // exists (the order Symbolica prints terms in follows the symbols made).
    let closed_texts = closed.as_ref().map(|(kin, eqs)| {
        crate::emit::math::derivative_texts(&Emitter {
            spec: &spec,
            sym: &sym,
            kin: Some(kin),
            eqs: Some(eqs),
            rec: None,
            potential: &potential,
            laws: &laws,
            energy_laws: &energy_laws,
        })
    });
    // The recursive route when it is the spec's or its cross-check; a spec
    // it cannot take is an error when it asked for it.
    let rec = match crate::derive::recursive::Recursion::new(
        &spec,
        &sym,
        potential.clone(),
        &energy_laws,
    ) {
        Ok(r) => Some(r),
        Err(e) if derivation.route == Route::Recursive => {
            return Err(CodegenError::Spec(spec.error(
                derivation_span(&spec),
                "derivation.route",
                e,
            )));
        }
        Err(_) => None,
    };
    let emitter = Emitter {
        spec: &spec,
        sym: &sym,
        kin: closed.as_ref().map(|c| &c.0),
        eqs: closed.as_ref().map(|c| &c.1),
        rec: rec.as_ref(),
        potential: &potential,
        laws: &laws,
        energy_laws: &energy_laws,
    };
    let derivatives = closed_texts.unwrap_or_else(|| crate::emit::math::derivative_texts(&emitter));
    let (tokens, stats) = emitter.emit().map_err(CodegenError::Internal)?;
    let math = crate::emit::math::render(&emitter);
    let elapsed = start.elapsed();
    let token_text = tokens.to_string();
    let file: syn::File = syn::parse2(tokens).map_err(|e| {
        let _ = std::fs::write(std::env::temp_dir().join("boxfish-unparsable.rs"), &token_text);
        CodegenError::Internal(format!("emitted code does not parse: {e} (tokens written to the temp dir, boxfish-unparsable.rs)"))
    })?;
    let body = prettyplease::unparse(&file);
    let rust = format!(
        "// @generated by boxfish-codegen from {path}. Do not edit: edit the spec and run `cargo build`.\n\
         {}\n\
         // Operation counts per evaluation (after CSE): {}\n\n{body}",
        boxfish_stamp::stamp_line(stamp),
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

/// Where the spec's `[derivation]` table is (the file's start without one).
fn derivation_span(spec: &Spec) -> std::ops::Range<usize> {
    match spec.text.find("[derivation]") {
        Some(at) => at..at + "[derivation]".len(),
        None => 0..0,
    }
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
