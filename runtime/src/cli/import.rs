//! `boxfish import`: a URDF as a spec file (`boxfish-exchange`), checked by
//! the spec loader before it is written.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;

use boxfish::exchange::{ImportOptions, spec_from_urdf, with_overlay};
use boxfish_model_spec::Spec;

use super::CliError;
use super::output::{check_output_path, say, write_file};

#[derive(Args, Debug, Clone)]
pub struct ImportArgs {
    /// The URDF file.
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,
    /// The spec to write (`model-spec/specs/NAME.toml`: `cargo build` then derives its equations).
    #[arg(long, value_name = "FILE.toml", required = true)]
    pub out: PathBuf,
    /// The model's name; default: the stem of `--out`.
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// A joint that becomes a free coordinate rather than a prescribed input; repeatable.
    #[arg(long, value_name = "JOINT")]
    pub free: Vec<String>,
    /// Spec tables to add after the imported robot: the force laws, the forces applied with them
    /// and their parameters (docs/exchange.md), kept apart so that the URDF can be imported again.
    #[arg(long, value_name = "FILE.toml")]
    pub forces: Option<PathBuf>,
}

pub(super) fn import_command(a: &ImportArgs) -> Result<(), CliError> {
    check_output_path(&a.out, "--out")?;
    let shown = a.urdf.display().to_string();
    let text = std::fs::read_to_string(&a.urdf)
        .map_err(|e| CliError::Input(format!("cannot read {shown}: {e}")))?;
    let name = a.name.clone().unwrap_or_else(|| {
        a.out
            .file_stem()
            .map_or("imported".into(), |s| s.to_string_lossy().into_owned())
    });
    let options = ImportOptions {
        name,
        free: a.free.clone(),
    };
    let spec = spec_from_urdf(&shown, &text, &options).map_err(CliError::Input)?;
    // What is written must load as a spec.
    let out = a.out.display().to_string();
    Spec::parse(&out, &spec).map_err(|e| {
        CliError::Failed(format!(
            "the spec made from {shown} does not load (a bug of the import; please report it): {e}"
        ))
    })?;
    let spec = match &a.forces {
        None => spec,
        Some(path) => {
            let overlay_path = path.display().to_string();
            let overlay = std::fs::read_to_string(path)
                .map_err(|e| CliError::Input(format!("cannot read {overlay_path}: {e}")))?;
            with_overlay(&out, &spec, &overlay_path, &overlay).map_err(CliError::Input)?
        }
    };
    write_file(&a.out, "spec", |w| w.write_all(spec.as_bytes()))?;
    say(&if a.forces.is_some() {
        format!("wrote {out}: `cargo build` derives its equations")
    } else {
        format!(
            "wrote {out}: add force laws to it (`--forces`, docs/exchange.md), then `cargo build` derives its equations"
        )
    });
    Ok(())
}
