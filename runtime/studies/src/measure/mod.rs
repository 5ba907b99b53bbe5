//! What a run measures: [`sample`] the quantities of one sample (position,
//! heading, velocities, forces, angles of attack, torques and power),
//! [`settled`] the run's measures once its speed settled (the paper's
//! section IV and the cost of transport), [`window`] those of its last
//! seconds, and [`table`] the one list of them with their keys, units and
//! CSV columns.

pub mod sample;
pub mod settled;
pub mod table;
pub mod window;

pub use sample::*;
pub use settled::*;
pub use window::*;
