//! `boxfish verify`: the generated equations against the numeric reference.

use clap::Args;

use boxfish::robot::Robot;
use boxfish::verify;

use super::CliError;
use super::output::print_out;

#[derive(Args, Debug, Clone)]
pub struct VerifyArgs {
    /// Number of random states.
    #[arg(long, default_value_t = 100, value_name = "N")]
    pub samples: usize,
    /// Seed of the random states (the same seed gives the same states).
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub seed: u64,
    /// Check only this model (a spec of model-spec/specs); default: every model.
    #[arg(long, value_name = "NAME")]
    pub model: Option<String>,
}

pub(super) fn verify_command(a: &VerifyArgs) -> Result<(), CliError> {
    if a.samples == 0 {
        return Err(CliError::Input("--samples must be at least 1".into()));
    }
    let models: Vec<&str> = match &a.model {
        Some(name) => {
            // An unknown name is bad input, with the same hint as elsewhere.
            Robot::new(name).map_err(CliError::Input)?;
            vec![name.as_str()]
        }
        None => Vec::new(),
    };
    let report = verify::verify(a.samples, a.seed, &models)
        .map_err(|e| CliError::Failed(format!("verify could not run: {e}")))?;
    print_out(&report.table())?;
    if report.passed() {
        Ok(())
    } else {
        let worst: Vec<String> = report
            .terms
            .iter()
            .filter(|t| !t.passed())
            .map(|t| format!("{} {} ({:.2e})", t.model, t.term, t.max_relative_error))
            .collect();
        Err(CliError::Failed(format!(
            "the generated equations differ from the reference by more than {:e} in: {}",
            verify::TOLERANCE,
            worst.join(", ")
        )))
    }
}
