//! What the URDF cannot say, added to its import: an overlay file of spec
//! tables (force laws, the forces applied with them, their parameters,
//! selectors, presets, more frames or bodies, `[derivation]`), written
//! after the imported robot, so that the robot can be imported again when
//! its CAD changes without losing the water. The combined text is checked
//! by the spec loader, and a mistake in the overlay is reported at the
//! overlay's own file and line.

use boxfish_model_spec::{Diagnostic, Spec};

/// The tables only the URDF gives: an overlay may not write them.
const FROM_THE_URDF: [&str; 4] = ["model", "coordinate", "input", "lagrangian"];

/// The spec text `spec` (to be written to `spec_path`) with the overlay
/// `overlay` (read from `overlay_path`) after it, loaded once to check it.
pub fn with_overlay(
    spec_path: &str,
    spec: &str,
    overlay_path: &str,
    overlay: &str,
) -> Result<String, String> {
    for (k, line) in overlay.lines().enumerate() {
        let header = line
            .trim()
            .trim_start_matches('[')
            .trim_end_matches(']')
            .trim();
        if line.trim_start().starts_with('[') && FROM_THE_URDF.contains(&header) {
            return Err(format!(
                "{overlay_path}:{}: `{}`: the URDF gives the model, its coordinates, inputs and Lagrangian; an overlay adds parameters, frames, bodies, laws, forces, selectors, presets and `[derivation]`",
                k + 1,
                line.trim()
            ));
        }
    }
    let mut text = spec.to_string();
    text.push_str(&format!(
        "\n# ---------------------------------------------------------------- from {overlay_path}\n"
    ));
    let start = text.len();
    text.push_str(overlay);
    if !text.ends_with('\n') {
        text.push('\n');
    }
    match Spec::parse(spec_path, &text) {
        Ok(_) => Ok(text),
        Err(e) if e.span().start >= start => {
            // The mistake is the overlay's: shown in its own file.
            let span = e.span();
            let mut at = Diagnostic::error(
                overlay_path,
                overlay,
                span.start - start..(span.end - start).min(overlay.len()),
                e.field.clone(),
                e.message.clone(),
            );
            if let Some(h) = &e.help {
                at = at.with_help(h.clone());
            }
            Err(at.render())
        }
        Err(e) => Err(format!(
            "{overlay_path} does not fit the robot of the URDF:\n{}",
            e.render()
        )),
    }
}
