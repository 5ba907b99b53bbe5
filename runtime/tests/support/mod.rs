//! Helpers of the integration tests.

// A test file uses only part of the driver.
#[allow(dead_code)]
pub mod browser;
