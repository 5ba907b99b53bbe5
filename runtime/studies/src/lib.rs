//! Studies of simulated runs, from the bottom up: [`analysis`] (numbers of
//! a time series), [`measure`] (what a sample and a run measure, and the
//! one table of measures), [`scenario`] (what a run is, and the one
//! vocabulary of settable names), [`catalog`] (the built-in scenarios, the
//! one place that knows robots by name), [`load`] (a scenario from a name
//! or a file), [`control`] (closed-loop laws), [`record`] (CSV and JSON),
//! [`run`] (a scenario run and summarised), [`sweep`] (grids of runs,
//! shards and their merge), [`optimize`] (the gait search).
//!
//! Long jobs report to a [`Progress`] the caller gives; nothing here prints.

pub mod analysis;
pub mod catalog;
pub mod control;
pub mod load;
pub mod measure;
pub mod optimize;
pub mod record;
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
