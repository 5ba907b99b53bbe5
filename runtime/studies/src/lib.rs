//! Studies of simulated runs: [`scenario`] (what a run is, from built-ins
//! ([`builtins`]), files and `--set`), [`metrics`] and [`analysis`] (what a
//! run measures), [`output`] (CSV and JSON), [`sweep`] (grids of runs,
//! shards and their merge), [`run`] (a
//! scenario run and summarised, as the CLI and the Python package do it).
//!
//! Long jobs report to a [`Progress`] the caller gives; nothing here prints.

pub mod analysis;
pub mod builtins;
pub mod control;
pub mod metrics;
pub mod optimize;
pub mod output;
pub mod run;
pub mod scenario;
pub mod sweep;

/// Where a long job reports how far it got (the CLI draws bars from it).
pub trait Progress: Sync {
    /// A new stage of `total` steps begins.
    fn start(&self, what: &str, total: u64);
    /// `n` more steps are done.
    fn advance(&self, n: u64);
    /// A short note on the current stage (e.g. failures so far).
    fn note(&self, message: &str);
    /// The stage is over.
    fn finish(&self);
}

/// Progress nobody watches.
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: &str, _: u64) {}
    fn advance(&self, _: u64) {}
    fn note(&self, _: &str) {}
    fn finish(&self) {}
}
