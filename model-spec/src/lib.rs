//! The robot as data.
//!
//! A model spec is a TOML file that names a robot's generalized coordinates,
//! prescribed inputs, parameters (with units), frames, rigid bodies,
//! Lagrangian rule and force laws. This crate parses it, converts every
//! parameter to SI, and checks everything that can be checked without
//! algebra: names, units, the frame tree, masses and inertias. Force-law
//! expressions are parsed by [`expr`] into a syntax tree (kept beside the
//! text) that the numeric reference evaluates; `boxfish-codegen` reads the
//! text with Symbolica.
//!
//! A body may carry a drawing shape ([`Shape`]) for pictures of the robot;
//! it never enters the dynamics.
//!
//! What is allowed but suspicious (an inertia no rigid body can have, or one
//! far from that of the body's drawing shape) loads and is listed in
//! [`Spec::warnings`], each a [`SpecWarning`] that points
//! into the file like an error does.
//!
//! The crate does not depend on Symbolica, so the runtime can read the same
//! spec for its independent numeric reference.

// A SpecError carries the spec text so it can render itself; errors are rare
// and end the run, so their size does not matter.
#![allow(clippy::result_large_err)]

pub mod diagnostic;
pub mod expr;
mod load;
mod names;
mod raw;
mod shape;
mod shipped;
mod spec;
pub mod units;

pub use diagnostic::{Diagnostic, Severity, SpecError, SpecWarning, line_column, nearest};
pub use load::{TRIANGLE_TOLERANCE, principal_moments, triangle_violation};
pub use names::*;
pub use shape::{SHAPE_INERTIA_FACTOR, shape_inertia};
pub use shipped::*;
pub use spec::*;
