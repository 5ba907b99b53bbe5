//! The reference check: [`reference`] evaluates a spec's Lagrangian and
//! applied forces numerically (automatic differentiation), sharing nothing
//! with the generator but the spec; [`verify`] compares every generated model
//! with it at random states.
//!
//! It depends on the generated code only to call it in [`verify`], never to
//! compute an expected value.

mod applied;
mod boxfish_forces;
mod dynamics;
pub mod eval;
mod kinematics;
mod laws;
pub mod reference;
mod rng;
#[cfg(test)]
mod test_support;
mod vectors;
pub mod verify;
