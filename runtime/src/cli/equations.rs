//! `boxfish equations`: the generated equations as Markdown or Rust.

use clap::{Args, ValueEnum};

use boxfish::robot::Robot;

use super::CliError;
use super::output::print_out;

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The generated Rust module.
    Rust,
    /// Markdown with LaTeX math.
    #[value(alias = "markdown", alias = "md")]
    Latex,
}

#[derive(Args, Debug, Clone)]
pub struct EquationsArgs {
    #[arg(long, value_enum, default_value_t = Format::Latex)]
    pub format: Format,
    /// The model (a spec of model-spec/specs).
    #[arg(long, value_name = "NAME", default_value = boxfish::catalog::DEFAULT_ROBOT)]
    pub model: String,
}

pub(super) fn equations_command(a: &EquationsArgs) -> Result<(), CliError> {
    let texts = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == a.model)
        .ok_or_else(|| CliError::Input(Robot::new(&a.model).err().unwrap_or_default()))?;
    let text = match a.format {
        Format::Rust => texts.rust,
        Format::Latex => texts.markdown,
    };
    print_out(text)
}
