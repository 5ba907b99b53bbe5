//! The figures' one font: DejaVu Sans embedded in the binary (crate
//! `dejavu`), registered as plotters' "sans-serif", so the figures render
//! the same on a machine without fonts.

use std::sync::Once;

use plotters::style::FontStyle;

static FONT: Once = Once::new();

/// Register the embedded font as plotters' "sans-serif".
pub fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}
