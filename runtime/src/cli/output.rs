//! Standard output and error, and the files a command writes.

use std::io::{self, Write};
use std::path::Path;

use boxfish::record;

use super::CliError;

/// A line on standard error; a closed stderr is not worth a panic.
pub(super) fn say(text: &str) {
    let _ = writeln!(io::stderr().lock(), "{text}");
}

/// Text on standard output; a closed pipe (`| head`) ends quietly.
pub(super) fn print_out(text: &str) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Failed(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// An output file's folder must exist before a run starts.
pub(super) fn check_output_path(path: &Path, flag: &str) -> Result<(), CliError> {
    let shown = path.display();
    if path.file_name().is_none() || path.is_dir() {
        return Err(CliError::Input(format!(
            "{flag} {shown}: expected a file path, not a folder"
        )));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(CliError::Input(format!(
            "{flag} {shown}: the folder `{}` does not exist (boxfish does not create folders for output files; create it first)",
            dir.display()
        )));
    }
    Ok(())
}

pub(super) fn write_file(
    path: &Path,
    what: &str,
    f: impl FnOnce(&mut io::BufWriter<std::fs::File>) -> io::Result<()>,
) -> Result<(), CliError> {
    record::write_atomically(path, f)
        .map_err(|e| CliError::Failed(format!("cannot write the {what} {}: {e}", path.display())))
}

/// `N runs in T s (R runs/s)`: what a sweep or an optimisation ran, over
/// the wall time it took.
pub(super) fn throughput(runs: usize, wall_s: f64) -> String {
    let rate = if wall_s > 0.0 {
        runs as f64 / wall_s
    } else {
        0.0
    };
    format!("{runs} runs in {wall_s:.2} s ({rate:.0} runs/s)")
}
