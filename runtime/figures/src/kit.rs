//! The plotting kit every figure draws with, on plotters: a [`series`]
//! (points and how they look) in a [`panel`] (one chart, with its
//! [`legend`]), panels in a [`figure`] (a titled grid with notes), a figure
//! [`render`]ed to PNG and SVG in the embedded [`font`], in the colours of
//! the [`palette`].

pub mod figure;
pub mod font;
pub mod legend;
pub mod palette;
pub mod panel;
pub mod render;
pub mod series;

pub use figure::Figure;
pub use font::register_font;
pub use palette::{BLACK_, BLUE_, GREEN_, GREY_, ORANGE_, PALETTE, PURPLE_, RED_};
pub use panel::{Panel, data_range};
pub use render::{render, render_at};
pub use series::{Line, Marker, Series};
