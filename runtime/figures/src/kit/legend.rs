//! A series' sample in a legend: its line style and marker.

use plotters::prelude::*;

use super::series::{Line, Marker};

/// The legend's sample of a series, its line style and marker, as a fixed
/// set of elements relative to the legend anchor (unused ones transparent).
pub type Seg = ((i32, i32), (i32, i32), ShapeStyle);

pub fn legend_parts(line: Line, marker: Marker, style: ShapeStyle) -> ([Seg; 6], ShapeStyle, i32) {
    let none = ShapeStyle {
        color: TRANSPARENT,
        filled: false,
        stroke_width: 1,
    };
    let seg = |a: i32, b: i32| ((a, 0), (b, 0), style);
    let off: Seg = ((0, 0), (1, 0), none);
    let mut segs = [off; 6];
    let lines: Vec<Seg> = match line {
        Line::Solid => vec![seg(0, LEGEND_W)],
        Line::Dashed => vec![seg(0, 10), seg(26, LEGEND_W)],
        Line::Dotted => vec![seg(0, 3), seg(7, 10), seg(26, 29), seg(33, LEGEND_W)],
        Line::None => vec![],
    };
    for (k, l) in lines.into_iter().enumerate() {
        segs[k] = l;
    }
    let mid = LEGEND_W / 2;
    if marker == Marker::Cross {
        segs[4] = ((mid - 5, -5), (mid + 5, 5), style);
        segs[5] = ((mid - 5, 5), (mid + 5, -5), style);
    }
    let (dot, r) = match marker {
        Marker::Dot => (style.filled(), 4),
        Marker::Ring => (style, 6),
        _ => (none, 1),
    };
    (segs, dot, r)
}

/// Width of a legend sample, px.
pub const LEGEND_W: i32 = 36;
