//! Derivation: the spec's frames, bodies and laws as Symbolica expressions,
//! by either route. Nothing here writes Rust.

pub mod algebra;
pub mod body_energy;
pub mod closed_form;
pub mod composite;
pub mod laws;
pub mod program;
pub mod recursive;
pub mod symbols;
