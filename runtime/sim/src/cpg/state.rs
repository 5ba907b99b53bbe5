//! The layout of the CPG's state vector (five states per oscillator) and
//! the states a run starts from.

use crate::cpg::gait::Gait;

/// State variables per oscillator (`k, kd, x, xd, zeta`).
pub const STATES_PER_OSCILLATOR: usize = 5;

/// Offset of the amplitude `k` within an oscillator's block.
pub const AMPLITUDE: usize = 0;
/// Offset of the amplitude rate `kd` within an oscillator's block.
pub const AMPLITUDE_RATE: usize = 1;
/// Offset of the offset `x` within an oscillator's block.
pub const OFFSET: usize = 2;
/// Offset of the offset rate `xd` within an oscillator's block.
pub const OFFSET_RATE: usize = 3;
/// Offset of the phase `zeta` within an oscillator's block.
pub const PHASE: usize = 4;
/// The names of an oscillator's states, in block order.
pub const FIELD_NAMES: [&str; STATES_PER_OSCILLATOR] = ["k", "kd", "x", "xd", "zeta"];

/// Index into the state vector of `field` (e.g. [`PHASE`]) of oscillator
/// `osc`, so callers never hard-code the `5*i + j` layout.
pub const fn state_index(osc: usize, field: usize) -> usize {
    STATES_PER_OSCILLATOR * osc + field
}

/// Length of the CPG state vector of `oscillators` oscillators.
pub const fn states(oscillators: usize) -> usize {
    STATES_PER_OSCILLATOR * oscillators
}

/// The CPG's state at the start of a run: at rest (zero amplitude and
/// offset), each phase at `-lag_i` so that a travelling wave starts locked.
pub fn initial_state(gait: &Gait) -> Vec<f64> {
    let mut s = vec![0.0; states(gait.len())];
    for (i, lag) in gait.lag.iter().enumerate() {
        s[state_index(i, PHASE)] = -lag;
    }
    s
}

/// State in which every oscillator already sits at the gait's amplitude
/// and offset, phases at `-lag_i`. With locked phases the coupling
/// vanishes, so a simulation can start without the filter transient.
pub fn settled_state(gait: &Gait) -> Vec<f64> {
    let mut s = initial_state(gait);
    for i in 0..gait.len() {
        s[state_index(i, AMPLITUDE)] = gait.amplitude[i];
        s[state_index(i, OFFSET)] = gait.offset[i];
    }
    s
}
