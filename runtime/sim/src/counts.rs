//! What an integration counts: evaluations of the right-hand side and the
//! steps it accepted and rejected.

/// Integrator statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    pub evaluations: u64,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
}

impl std::ops::AddAssign for Counts {
    fn add_assign(&mut self, other: Counts) {
        self.evaluations += other.evaluations;
        self.accepted_steps += other.accepted_steps;
        self.rejected_steps += other.rejected_steps;
    }
}
