//! Why a command did not succeed, and the exit status that says so.

use std::fmt;

use boxfish::scenario::ScenarioError;

/// Why a command did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub enum CliError {
    /// Bad input, found before anything ran: exit status 2.
    Input(String),
    /// A run failed or its results could not be written: exit status 1.
    Failed(String),
}

impl CliError {
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Failed(m) => write!(f, "{m}"),
        }
    }
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        CliError::Input(e.to_string())
    }
}
