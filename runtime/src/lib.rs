//! boxfish: simulate the CPG-driven ostraciiform robot with the equations of
//! motion generated from its spec, and check them.
//!
//! Modules follow the pipeline after code generation: [`model`] (the
//! generated equations solved for the accelerations), [`cpg`] (the joint
//! inputs), [`simulate`] (integration), [`reference`] (the independent
//! numeric Euler-Lagrange check), [`analysis`] (what a run measures).

pub mod analysis;
pub mod builtins;
pub mod cpg;
pub mod figures;
pub mod metrics;
pub mod model;
pub mod output;
pub mod reference;
pub mod scenario;
pub mod simulate;
pub mod sweep;
pub mod verify;
