//! The generated model: equations of motion derived at build time by
//! `boxfish-codegen` (Symbolica) from the specs in `model-spec/specs/`.
//!
//! Each module is one spec. The same sources are committed under
//! `generated/equations/` for reading; a test fails when they are stale.
//! Every function documents the order of its arguments; parameters are a
//! [`boxfish::Parameters`] value, so changing one needs no rebuild.

/// The boxfish robot (`model-spec/specs/boxfish.toml`).
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub mod boxfish {
    include!(concat!(env!("OUT_DIR"), "/boxfish.rs"));

    /// The equations in Markdown with LaTeX math, as generated.
    pub const EQUATIONS_MARKDOWN: &str = include_str!(concat!(env!("OUT_DIR"), "/boxfish.md"));
    /// This module's Rust source, as generated.
    pub const RUST_SOURCE: &str = include_str!(concat!(env!("OUT_DIR"), "/boxfish.rs"));
    /// Canonical texts of selected derivatives (the snapshot tests read these).
    pub const DERIVATIVES: &str =
        include_str!(concat!(env!("OUT_DIR"), "/boxfish.derivatives.txt"));
}

/// The cart with a driven arm (`model-spec/specs/cart_arm.toml`), the
/// closed-form test case of the generator.
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub mod cart_arm {
    include!(concat!(env!("OUT_DIR"), "/cart_arm.rs"));

    /// The equations in Markdown with LaTeX math, as generated.
    pub const EQUATIONS_MARKDOWN: &str = include_str!(concat!(env!("OUT_DIR"), "/cart_arm.md"));
    /// This module's Rust source, as generated.
    pub const RUST_SOURCE: &str = include_str!(concat!(env!("OUT_DIR"), "/cart_arm.rs"));
    /// Canonical texts of selected derivatives.
    pub const DERIVATIVES: &str =
        include_str!(concat!(env!("OUT_DIR"), "/cart_arm.derivatives.txt"));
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
