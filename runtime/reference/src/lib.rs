//! The reference check: [`reference`] evaluates a spec's Lagrangian and
//! applied forces numerically (automatic differentiation), sharing nothing
//! with the generator but the spec; [`verify`] compares every generated model
//! with it at random states.
//!
//! It depends on the generated code only to call it in [`verify`], never to
//! compute an expected value.

pub mod reference;
pub mod verify;
