//! The figures: the paper's figures 4-7 regenerated from the boxfish model,
//! one on where the paper's fin law as printed fails, the fluid models side
//! by side, the multi-link fish and the eel ([`write_figures`], each as PNG
//! and SVG, with the numbers behind them in `summary.txt` and CSV files),
//! and the plots of single commands: a closed-loop run's heading
//! ([`heading_figure`]) and the optimiser's convergence
//! ([`convergence_figure`]).
//!
//! - `paper/`: `fig4_forward`, `fig5_turning`, `fig6_speed`,
//!   `fig7_yaw_accel`, `paper_law`;
//! - `presets`: the fluid models of docs/model.md 3d (the boxfish's
//!   presets): speed from rest and turning paths, with the comparison and
//!   sensitivity tables in `summary.txt` and `presets.csv`;
//! - `carangiform`, `anguilliform`: the multi-link fish and the eel;
//! - `sensitivity`: the turning-radius table (`sensitivity.csv`, no
//!   figure);
//! - `heading`, `convergence`: one figure each, for `boxfish simulate`
//!   and `boxfish optimize`.
//!
//! Every figure is drawn with the plotting kit (`kit/`) from a run of
//! `boxfish-studies`; nothing in `boxfish-studies` depends on this crate.
//! All text uses DejaVu Sans embedded in the binary (crate `dejavu`), so the
//! figures render the same on a machine without fonts.

use std::path::{Path, PathBuf};

use boxfish_studies::Progress;

mod anguilliform;
mod carangiform;
mod convergence;
mod heading;
mod kit;
mod paper;
mod presets;
mod progress;
mod run;
mod sensitivity;
mod variant;

pub use carangiform::{CARANGIFORM_DURATION, CARANGIFORM_FREQUENCIES};
pub use convergence::convergence_figure;
pub use heading::heading_figure;
pub use paper::fig5::FIG5_DURATION;
pub use paper::fig6::{FIG6_AMPLITUDES, FIG6_FREQUENCIES, SpeedPoint, fig6_points};
pub use paper::fig7::{FIG7_DURATION, FIG7_FREQUENCIES, FIG7_WINDOW, FIG7_YAW_OFFSETS};
pub use sensitivity::SENSITIVITY_DURATION;
pub use variant::Variant;

use kit::{register_font, render};
use progress::progress_bar;

/// Write every figure (PNG and SVG) into `out_dir`; returns the files written.
///
/// Also writes `summary.txt` (the numbers quoted in
/// `docs/paper-comparison.md`, with the turning-radius sensitivity table),
/// `fig6_speed.csv` (the data of Fig. 6), `sensitivity.csv` and
/// `presets.csv` (the fluid models of docs/model.md 3d side by side).
/// The runs are spread over rayon's current thread pool.
pub fn write_figures(out_dir: &Path, progress: &dyn Progress) -> Result<Vec<PathBuf>, String> {
    register_font();
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let mut summary = String::from(
        "# Numbers behind the figures (written by `boxfish figures`; see docs/paper-comparison.md)\n\n",
    );
    let mut files = Vec::new();
    let points = fig6_points(progress);
    let step = progress_bar(progress, 8, "figures");
    let mut csv = String::new();
    let mut figs = Vec::new();
    figs.push(paper::fig4::fig4(&mut summary)?);
    step.inc(1);
    figs.push(paper::fig5::fig5(&mut summary)?);
    step.inc(1);
    figs.push(paper::fig6::fig6(&points, &mut summary, &mut csv));
    step.inc(1);
    figs.push(paper::fig7::fig7(&mut summary)?);
    step.inc(1);
    figs.push(paper::paper_law::paper_law_figure(&mut summary)?);
    step.inc(1);
    figs.push(carangiform::carangiform_figure(&mut summary)?);
    step.inc(1);
    figs.push(anguilliform::anguilliform_figure(&mut summary)?);
    step.inc(1);
    let mut presets_csv = String::new();
    figs.push(presets::presets_study(&mut summary, &mut presets_csv)?);
    step.inc(1);
    for fig in &figs {
        files.extend(render(out_dir, fig)?);
    }
    step.finish_and_clear();
    let mut sens = String::new();
    sensitivity::sensitivity(progress, &mut summary, &mut sens);
    for (name, text) in [
        ("summary.txt", &summary),
        ("fig6_speed.csv", &csv),
        ("sensitivity.csv", &sens),
        ("presets.csv", &presets_csv),
    ] {
        let p = out_dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        files.push(p);
    }
    Ok(files)
}
