//! The paper's figures (placeholder: being written).

use std::path::{Path, PathBuf};

/// Write every figure (PNG and SVG) into `out_dir`; returns the files written.
pub fn write_figures(out_dir: &Path, progress: bool) -> Result<Vec<PathBuf>, String> {
    let _ = progress;
    Err(format!("figures are not implemented yet ({})", out_dir.display()))
}
