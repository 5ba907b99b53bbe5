//! The simulation layer: a generated model ([`robot`]) driven by its
//! central pattern generator ([`cpg`]) and integrated ([`simulate`]).
//!
//! It knows no robot by name and does no I/O: names and sizes come from the
//! model's `ModelInfo`, and what a run produced is returned as values.

pub mod cpg;
pub mod robot;
pub mod simulate;
