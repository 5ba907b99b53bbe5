//! The simulation layer: a generated model ([`robot`]) driven by its
//! central pattern generator ([`cpg`]), evaluated ([`evaluation`]) and
//! integrated ([`simulate`], [`integrate`]) into output samples
//! ([`output`], [`samples`]), completed for the measures ([`complete`]).
//!
//! It knows no robot by name and does no I/O: names and sizes come from the
//! model's `ModelInfo`, and what a run produced is returned as values.

pub mod complete;
pub mod control;
pub mod counts;
pub mod cpg;
pub mod dopri5;
pub mod evaluation;
pub mod integrate;
pub mod lane_number;
pub mod lanes;
pub mod ldlt;
pub mod output;
pub mod robot;
pub mod samples;
pub mod simulate;
pub mod solver;
