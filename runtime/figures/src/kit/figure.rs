//! A figure: a title, a grid of panels and notes under them.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::panel::{Panel, draw_panel, pe};

pub struct Figure {
    pub name: &'static str,
    pub title: String,
    pub notes: Vec<String>,
    pub grid: (usize, usize),
    pub size: (u32, u32),
    pub panels: Vec<Panel>,
}

pub fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    segmented: bool,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(pe)?;
    let (w, h) = root.dim_in_pixel();
    let (top, rest) = root.split_vertically(48);
    let centre =
        TextStyle::from(("sans-serif", 25).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
    top.draw_text(&fig.title, &centre, (w as i32 / 2, 26))
        .map_err(pe)?;
    let foot = 24 * fig.notes.len() as u32 + if fig.notes.is_empty() { 0 } else { 12 };
    let (body, bottom) = rest.split_vertically(h - 48 - foot);
    let note_style = TextStyle::from(("sans-serif", 17).into_font()).color(&RGBColor(60, 60, 60));
    for (i, n) in fig.notes.iter().enumerate() {
        bottom
            .draw_text(n, &note_style, (24, 4 + 24 * i as i32))
            .map_err(pe)?;
    }
    for (cell, p) in body.split_evenly(fig.grid).iter().zip(&fig.panels) {
        draw_panel(cell, p, segmented)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kit::{BLUE_, Panel, Series, register_font};

    fn small_figure() -> Figure {
        let series = vec![Series::line(
            "a line",
            vec![(0.0, 0.0), (1.0, 2.0), (2.0, 1.0)],
            BLUE_,
        )];
        Figure {
            name: "test",
            title: "Title text".into(),
            notes: vec!["a note".into()],
            grid: (1, 1),
            size: (480, 360),
            panels: vec![
                Panel::new("(a) panel", "t (s)", "y (m)", series)
                    .legend(SeriesLabelPosition::UpperLeft),
            ],
        }
    }

    #[test]
    fn text_renders_with_the_embedded_font() {
        register_font();
        let fig = small_figure();
        let (w, h) = fig.size;
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            draw_figure(&root, &fig, true).unwrap();
            root.present().unwrap();
        }
        // The title strip holds nothing but the title's glyphs.
        let dark = (12..40)
            .flat_map(|y| (0..w).map(move |x| ((y * w + x) * 3) as usize))
            .filter(|&i| buf[i] < 128)
            .count();
        assert!(
            dark > 100,
            "only {dark} dark pixels where the title should be"
        );
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
            draw_figure(&root, &fig, false).unwrap();
            root.present().unwrap();
        }
        for text in [
            "Title text",
            "a note",
            "(a) panel",
            "t (s)",
            "y (m)",
            "a line",
        ] {
            assert!(svg.contains(text), "the SVG lacks `{text}`");
        }
    }
}
