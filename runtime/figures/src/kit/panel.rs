//! One chart: a panel's title, axes and series, and how it is drawn (the
//! ranges, an equal aspect, the legend).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{LEGEND_W, legend_parts};
use super::series::{Line, Marker, Series};

pub struct Panel {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub series: Vec<Series>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub equal_aspect: bool,
    pub legend: Option<SeriesLabelPosition>,
}

impl Panel {
    pub fn new(
        title: impl Into<String>,
        x_desc: impl Into<String>,
        y_desc: impl Into<String>,
        series: Vec<Series>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            series,
            x_range: None,
            y_range: None,
            equal_aspect: false,
            legend: None,
        }
    }
    pub fn legend(mut self, pos: SeriesLabelPosition) -> Self {
        self.legend = Some(pos);
        self
    }
}

pub fn pe<E: std::fmt::Display>(e: E) -> String {
    format!("drawing failed: {e}")
}

pub fn data_range(series: &[Series], pick: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in series.iter().flat_map(|s| s.pts.iter()) {
        let v = pick(p);
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = 0.5 * (1.0 + lo.abs()) * 1e-3;
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

const Y_LABEL_AREA: u32 = 80;
const X_LABEL_AREA: u32 = 52;
const CAPTION: u32 = 22;
const MARGIN: u32 = 12;

/// `segmented`: draw solid lines segment by segment. The bitmap backend
/// needs it: its joins of lines wider than 1 px shoot out of the chart at
/// sharp corners (plotters issue #549).
pub fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    segmented: bool,
) -> Result<(), String> {
    let (mut x0, mut x1) = p.x_range.unwrap_or_else(|| data_range(&p.series, |q| q.0));
    let (mut y0, mut y1) = p.y_range.unwrap_or_else(|| data_range(&p.series, |q| q.1));
    if p.equal_aspect {
        let (w, h) = area.dim_in_pixel();
        let pw = w.saturating_sub(Y_LABEL_AREA + 2 * MARGIN).max(1) as f64;
        let ph = h.saturating_sub(X_LABEL_AREA + CAPTION + 3 * MARGIN).max(1) as f64;
        let (sx, sy) = ((x1 - x0) / pw, (y1 - y0) / ph);
        if sx > sy {
            let c = 0.5 * (y0 + y1);
            (y0, y1) = (c - 0.5 * sx * ph, c + 0.5 * sx * ph);
        } else {
            let c = 0.5 * (x0 + x1);
            (x0, x1) = (c - 0.5 * sy * pw, c + 0.5 * sy * pw);
        }
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", CAPTION))
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_desc)
        .y_desc(&p.y_desc)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .x_labels(7)
        .y_labels(7)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(pe)?;
    let mut any_label = false;
    for s in &p.series {
        let style = ShapeStyle {
            color: s.color.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        let (segs, dot, radius) = legend_parts(s.line, s.marker, style);
        let legend = move |(x, y): (i32, i32)| {
            let path = |k: usize| PathElement::new(vec![segs[k].0, segs[k].1], segs[k].2);
            EmptyElement::at((x, y))
                + path(0)
                + path(1)
                + path(2)
                + path(3)
                + path(4)
                + path(5)
                + Circle::new((LEGEND_W / 2, 0), radius, dot)
        };
        let labelled = !s.label.is_empty();
        any_label |= labelled;
        if s.marker != Marker::None {
            let a = match s.marker {
                Marker::Cross => chart
                    .draw_series(s.pts.iter().map(|&q| Cross::new(q, 6, style)))
                    .map_err(pe)?,
                Marker::Ring => chart
                    .draw_series(s.pts.iter().map(|&q| Circle::new(q, 6, style)))
                    .map_err(pe)?,
                _ => chart
                    .draw_series(s.pts.iter().map(|&q| Circle::new(q, 4, style.filled())))
                    .map_err(pe)?,
            };
            if labelled && s.line == Line::None {
                a.label(s.label.clone()).legend(legend);
            }
        }
        if s.line != Line::None {
            let pts = s.pts.clone();
            let a = match s.line {
                Line::Dashed => chart
                    .draw_series(DashedLineSeries::new(pts, 10, 6, style))
                    .map_err(pe)?,
                Line::Dotted => chart
                    .draw_series(DashedLineSeries::new(pts, 3, 4, style))
                    .map_err(pe)?,
                _ if segmented => chart
                    .draw_series(
                        pts.windows(2)
                            .map(|w| PathElement::new(vec![w[0], w[1]], style)),
                    )
                    .map_err(pe)?,
                _ => chart.draw_series(LineSeries::new(pts, style)).map_err(pe)?,
            };
            if labelled {
                a.label(s.label.clone()).legend(legend);
            }
        }
    }
    if let (Some(pos), true) = (p.legend.clone(), any_label) {
        chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 15))
            .legend_area_size(LEGEND_W + 6)
            .draw()
            .map_err(pe)?;
    }
    Ok(())
}
