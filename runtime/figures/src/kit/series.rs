//! A series: its points, its colour, its line and its marker.

use plotters::style::RGBColor;

#[derive(Clone, Copy, PartialEq)]
pub enum Line {
    Solid,
    Dashed,
    Dotted,
    /// Markers only.
    None,
}

#[derive(Clone, Copy, PartialEq)]
pub enum Marker {
    None,
    Dot,
    /// Hollow circle, larger than a dot (visible over a coinciding line).
    Ring,
    Cross,
}

pub struct Series {
    pub label: String,
    pub pts: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub line: Line,
    pub marker: Marker,
}

impl Series {
    pub fn line(label: impl Into<String>, pts: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.into(),
            pts,
            color,
            line: Line::Solid,
            marker: Marker::None,
        }
    }
    pub fn with(mut self, line: Line, marker: Marker) -> Self {
        self.line = line;
        self.marker = marker;
        self
    }
}
