//! `boxfish export`: a model's rigid robot as MJCF (MuJoCo) or URDF
//! (`boxfish-exchange`), at the values `--preset` and `--set` give.

use std::io::Write;
use std::path::PathBuf;

use clap::{Args, ValueEnum};

use boxfish::exchange::{RigidRobot, mjcf, urdf};
use boxfish::run;

use super::CliError;
use super::base::with_preset;
use super::output::{check_output_path, say, write_file};

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// MuJoCo's MJCF.
    Mjcf,
    /// ROS's URDF.
    Urdf,
}

#[derive(Args, Debug, Clone)]
pub struct ExportArgs {
    /// The model (a spec of model-spec/specs); default: boxfish.
    #[arg(long, value_name = "NAME")]
    pub model: Option<String>,
    #[arg(long, value_enum)]
    pub format: Format,
    /// A named model preset, applied before every `--set`.
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// A model parameter's value (as for `simulate`); repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// The file to write.
    #[arg(long, value_name = "FILE", required = true)]
    pub out: PathBuf,
}

pub(super) fn export_command(a: &ExportArgs) -> Result<(), CliError> {
    check_output_path(&a.out, "--out")?;
    let sc = run::load_scenario(&run::Request {
        model: a.model.clone(),
        sets: with_preset(a.preset.as_deref(), &a.set),
        ..Default::default()
    })?;
    let spec = boxfish::verify::model_spec(sc.model.info().name).map_err(CliError::Failed)?;
    let value = |name: &str| sc.model.parameter(name).unwrap_or(f64::NAN);
    let robot = RigidRobot::new(&spec, &value).map_err(CliError::Input)?;
    let format = match a.format {
        Format::Mjcf => "mjcf",
        Format::Urdf => "urdf",
    };
    let mut command = format!(
        "boxfish export --model {} --format {format}",
        sc.model.info().name
    );
    if let Some(p) = &a.preset {
        command.push_str(&format!(" --preset {p}"));
    }
    for s in &a.set {
        command.push_str(&format!(" --set {s}"));
    }
    let text = match a.format {
        Format::Mjcf => mjcf::write(&robot, &command),
        Format::Urdf => urdf::write(&robot, &command),
    }
    .map_err(CliError::Input)?;
    write_file(&a.out, "robot file", |w| w.write_all(text.as_bytes()))?;
    say(&format!("wrote {}", a.out.display()));
    Ok(())
}
