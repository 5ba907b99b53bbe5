//! The generated model: equations of motion derived at build time by
//! `boxfish-codegen` (Symbolica) from the specs in `model-spec/specs/`.
//!
//! Each module is one spec, discovered by the build script: a new
//! `model-spec/specs/NAME.toml` becomes the module `NAME`. The same sources
//! are committed under `generated/equations/` for reading, and the build
//! uses them as they are while their stamp is current (so a fresh clone
//! compiles no Symbolica); a test fails when they are stale.
//! Every function documents the order of its arguments; parameters are a
//! [`boxfish::Parameters`] value, so changing one needs no rebuild.

include!(concat!(env!("OUT_DIR"), "/models.rs"));

/// The texts the generator wrote for one spec (the committed-copies and
/// snapshot tests go through these, so they cover every spec).
#[derive(Debug, Clone, Copy)]
pub struct GeneratedTexts {
    /// The model's name: the spec's file stem and the module's name.
    pub name: &'static str,
    /// The spec, relative to the workspace root.
    pub spec_path: &'static str,
    /// The spec's text, as the build read it.
    pub spec: &'static str,
    /// The Rust module.
    pub rust: &'static str,
    /// The equations in Markdown with LaTeX math.
    pub markdown: &'static str,
    /// Canonical texts of selected derivatives.
    pub derivatives: &'static str,
}

/// The sections `== title ==` of a derivative text, in order.
pub fn derivative_sections(text: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("== ") {
        let after = &rest[start + 3..];
        let Some(end) = after.find(" ==\n") else {
            break;
        };
        let title = &after[..end];
        let body_start = &after[end + 4..];
        let body_end = body_start.find("\n== ").map_or(body_start.len(), |i| i + 1);
        out.push((title, body_start[..body_end].trim_end()));
        rest = &body_start[body_end..];
    }
    out
}
