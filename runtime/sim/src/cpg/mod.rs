//! Central pattern generator (CPG), eq. (1) of the paper: one oscillator
//! per prescribed input of the model (the boxfish has three: left and right
//! pectoral fin, tail; a multi-link fish has one per joint).
//!
//! Each oscillator's amplitude `k` and offset `x` follow critically damped
//! second-order filters towards the commanded amplitude `K` and offset `X`,
//! and its phase `zeta` advances at the commanded frequency plus a
//! diffusive coupling to the other oscillators (eq. 1c):
//!
//! ```text
//! kdd_i   = gamma * (gamma * (K_i - k_i) - 2 * kd_i)
//! xdd_i   = eta * (eta * (X_i - x_i) - 2 * xd_i)
//! zetad_i = 2*pi*f_i + sum_j mu_ij * k_j * sin(zeta_j - zeta_i - phi_ij)
//! theta_i = x_i + k_i * sin(zeta_i)
//! ```
//!
//! The phase lags are `phi_ij = lag_i - lag_j` from one lag per oscillator
//! (zero for the boxfish, as in the paper), so that oscillator `i` trails
//! by `lag_i` once locked: a chain of joints with growing lags carries a
//! travelling wave.
//!
//! The filters are what make gait changes smooth: a step in `K`, `X` or `f`
//! never produces a jump in `theta`. (A step in `f` does make `thetad` jump,
//! because the phase rate is algebraic in `f`.)
//!
//! This module only provides the vector field and the joint signals; the
//! caller owns the integrator.
//!
//! [`state`] names the state vector's layout, [`gait`] is the command (a
//! gait and its schedule), [`oscillator`] the right-hand side of eq. (1)
//! and the joint signals.

pub mod gait;
pub mod oscillator;
pub mod state;

pub use gait::{Gait, Schedule};
pub use oscillator::{
    Commands, Gains, Scratch, Signals, derivative, evaluate, evaluate_in, evaluate_lanes, signals,
    signals_into,
};
pub use state::{
    AMPLITUDE, AMPLITUDE_RATE, FIELD_NAMES, OFFSET, OFFSET_RATE, PHASE, STATES_PER_OSCILLATOR,
    initial_state, settled_state, state_index, states,
};
