//! Helpers of the integration tests (a test file uses part of them).

#[allow(dead_code)]
pub mod browser;
#[allow(dead_code)]
pub mod cli;
