//! A spec's rigid robot in other tools' formats (docs/exchange.md).
//!
//! Data flows down: [`rigid`] evaluates a spec at parameter values into a
//! tree of links and joints (the one reading of a spec's frames for every
//! format), [`mjcf`] and [`urdf`] write it; [`import`] reads a URDF into a
//! spec's text.

pub mod import;
pub mod mjcf;
pub mod rigid;
pub mod rotation;
pub mod urdf;
mod xml;

pub use import::{ImportOptions, spec_from_urdf, with_overlay};
pub use rigid::{Joint, JointKind, Link, RigidRobot};
