//! The paper's figures 4-7 regenerated from this model, plus one figure on
//! where the paper's fin law as printed fails, each as PNG and SVG, with the
//! numbers behind them in `summary.txt` and `fig6_speed.csv`.
//!
//! - `fig4_forward`: forward gait (built-in `forward`, f = 1 Hz, K_T = 20 deg):
//!   (a) X-Y path, (b) v_x, (c) yaw, (d) F_X, (e) F_Y, (f) tail AoA.
//! - `fig5_turning`: turning gait (built-in `turning`): (a) path and fitted
//!   circle, (b) body-frame lateral force F_yb, (c) tail AoA.
//! - `fig6_speed`: steady mean speed against frequency for K_T = 10, 20,
//!   30 deg, in m/s and body lengths per second.
//! - `fig7_yaw_accel`: yaw and body-frame accelerations a_x, a_y at 1 to 3 Hz
//!   over a few seconds of steady swimming, offset like the paper's Fig. 7.
//! - `presets`: the fluid models of docs/model.md 3d (the boxfish's
//!   presets): speed from rest and turning paths, with the comparison and
//!   sensitivity tables in `summary.txt` and `presets.csv`.
//! - `paper_law`: the yaw rate of the `paper` law running away, and starts
//!   from rest under both laws.
//!
//! Both fin laws are drawn where they run. The `paper` law with Table I's
//! inertia read as 1e-5 kg m^2 (the model's default) diverges within the
//! first second for the forward gait at K_T >= 20 deg and for the turning
//! gait; read as 1e-4 kg m^2 for the body (the variant "paper, I_b x10") it
//! runs, and is drawn beside the default law for comparison.
//!
//! All text uses DejaVu Sans embedded in the binary (crate `dejavu`), so the
//! figures render the same on a machine without fonts.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rayon::prelude::*;

mod anguilliform;
mod presets;

use crate::Progress;
use crate::analysis;
use crate::catalog;
use crate::catalog::BOXFISH_BODY_LENGTH as BODY_LENGTH;
use crate::measure;
use crate::scenario::Scenario;
use crate::sweep::SWEEP_DURATION;
use boxfish_sim::simulate::{self, Sample};

/// Frequencies of Fig. 6, Hz.
pub const FIG6_FREQUENCIES: [f64; 11] =
    [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0];
/// Tail amplitudes of Fig. 6, deg.
pub const FIG6_AMPLITUDES: [f64; 3] = [10.0, 20.0, 30.0];
/// Frequencies of Fig. 7, Hz, and the yaw offsets the paper's caption gives, deg.
pub const FIG7_FREQUENCIES: [f64; 5] = [1.0, 1.5, 2.0, 2.5, 3.0];
pub const FIG7_YAW_OFFSETS: [f64; 5] = [0.0, 40.0, 60.0, 80.0, 100.0];
/// Length of the turning run of Fig. 5, s: long enough for a full circle.
pub const FIG5_DURATION: f64 = 260.0;
/// Length of the runs of Fig. 7, s, and the steady window shown at their end.
pub const FIG7_DURATION: f64 = 60.0;
pub const FIG7_WINDOW: f64 = 3.0;

/// The three model variants drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The default fin law (docs/model.md 3a) with the default parameters.
    QuasiSteady,
    /// Eqs. 6-10 as printed (docs/model.md 3b), default parameters.
    Paper,
    /// Eqs. 6-10 with the body inertia of Table I read as 1e-4 kg m^2
    /// (`I_bx, I_by, I_bz` times 10).
    PaperInertia10,
}

impl Variant {
    pub const ALL: [Variant; 3] = [
        Variant::QuasiSteady,
        Variant::Paper,
        Variant::PaperInertia10,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Variant::QuasiSteady => "quasi-steady (default)",
            Variant::Paper => "paper law",
            Variant::PaperInertia10 => "paper law, I_b x10",
        }
    }

    /// Short name for files.
    pub fn name(self) -> &'static str {
        match self {
            Variant::QuasiSteady => "quasi-steady",
            Variant::Paper => "paper",
            Variant::PaperInertia10 => "paper-Ib10",
        }
    }

    /// Apply the variant to a scenario.
    pub fn apply(self, sc: &mut Scenario) -> Result<(), String> {
        let set = |sc: &mut Scenario, k: &str, v: &str| sc.set(k, v).map_err(|e| e.to_string());
        match self {
            Variant::QuasiSteady => set(sc, "force_law", "quasi-steady"),
            Variant::Paper => set(sc, "force_law", "paper"),
            Variant::PaperInertia10 => {
                set(sc, "force_law", "paper")?;
                for n in ["I_bx", "I_by", "I_bz"] {
                    let v = sc
                        .model
                        .parameter(n)
                        .ok_or_else(|| format!("no parameter {n}"))?;
                    set(sc, n, &format!("{:?}", 10.0 * v))?;
                }
                Ok(())
            }
        }
    }
}

// ------------------------------------------------------------------ data

/// A finished or failed run: the samples, and the failure time and message.
struct RunData {
    samples: Vec<Sample>,
    failed: Option<(f64, String)>,
}

fn simulate_scenario(sc: &Scenario) -> RunData {
    match simulate::run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {}) {
        Ok(r) => RunData {
            samples: r.samples,
            failed: None,
        },
        Err(f) => RunData {
            failed: Some((f.t, f.cause.to_string())),
            samples: f.partial,
        },
    }
}

fn scenario(base: &str, variant: Variant, sets: &[(&str, String)]) -> Result<Scenario, String> {
    let mut sc =
        catalog::default_builtin(base).ok_or_else(|| format!("no built-in scenario {base}"))?;
    variant.apply(&mut sc)?;
    for (k, v) in sets {
        sc.set(k, v).map_err(|e| e.to_string())?;
    }
    Ok(sc)
}

/// One point of Fig. 6.
#[derive(Debug, Clone)]
pub struct SpeedPoint {
    pub variant: Variant,
    pub k_t_deg: f64,
    pub f_hz: f64,
    /// `Ok((m/s, BL/s, steady_from))` or the failure message.
    pub result: Result<(f64, f64, Option<f64>), String>,
}

fn speed_point(variant: Variant, k: f64, f: f64) -> SpeedPoint {
    let result = (|| {
        let sc = scenario(
            "forward",
            variant,
            &[
                ("f", format!("{f}")),
                ("K_T", format!("{k}")),
                ("duration", format!("{SWEEP_DURATION}")),
            ],
        )?;
        let run = simulate_scenario(&sc);
        if let Some((t, why)) = run.failed {
            return Err(format!("diverged at t = {t:.3} s ({why})"));
        }
        let m = measure::settled(&run.samples, f)?;
        Ok((m.mean_speed, m.mean_speed / BODY_LENGTH, m.steady_from))
    })();
    SpeedPoint {
        variant,
        k_t_deg: k,
        f_hz: f,
        result,
    }
}

/// Every point of Fig. 6, computed in parallel on rayon's current pool.
pub fn fig6_points(progress: &dyn Progress) -> Vec<SpeedPoint> {
    let jobs: Vec<(Variant, f64, f64)> = Variant::ALL
        .iter()
        .flat_map(|&v| {
            FIG6_AMPLITUDES
                .iter()
                .flat_map(move |&k| FIG6_FREQUENCIES.iter().map(move |&f| (v, k, f)))
        })
        .collect();
    let bar = progress_bar(progress, jobs.len() as u64, "fig. 6 runs");
    let out = jobs
        .par_iter()
        .map(|&(v, k, f)| {
            let p = speed_point(v, k, f);
            bar.inc(1);
            p
        })
        .collect();
    bar.finish_and_clear();
    out
}

/// A stage of a long job on the caller's [`Progress`].
struct Stage<'a>(&'a dyn Progress);

fn progress_bar<'a>(progress: &'a dyn Progress, len: u64, what: &str) -> Stage<'a> {
    progress.start(what, len);
    Stage(progress)
}

impl Stage<'_> {
    fn inc(&self, n: u64) {
        self.0.advance(n);
    }
    fn finish_and_clear(&self) {
        self.0.finish();
    }
}

// ------------------------------------------------------------- drawing

const BLUE_: RGBColor = RGBColor(31, 119, 180);
const ORANGE_: RGBColor = RGBColor(230, 120, 20);
const GREEN_: RGBColor = RGBColor(44, 160, 44);
const RED_: RGBColor = RGBColor(214, 39, 40);
const PURPLE_: RGBColor = RGBColor(148, 103, 189);
const GREY_: RGBColor = RGBColor(110, 110, 110);
const BLACK_: RGBColor = RGBColor(0, 0, 0);
const PALETTE: [RGBColor; 5] = [BLUE_, ORANGE_, GREEN_, RED_, PURPLE_];

#[derive(Clone, Copy, PartialEq)]
enum Line {
    Solid,
    Dashed,
    Dotted,
    /// Markers only.
    None,
}

#[derive(Clone, Copy, PartialEq)]
enum Marker {
    None,
    Dot,
    /// Hollow circle, larger than a dot (visible over a coinciding line).
    Ring,
    Cross,
}

struct Series {
    label: String,
    pts: Vec<(f64, f64)>,
    color: RGBColor,
    line: Line,
    marker: Marker,
}

impl Series {
    fn line(label: impl Into<String>, pts: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.into(),
            pts,
            color,
            line: Line::Solid,
            marker: Marker::None,
        }
    }
    fn with(mut self, line: Line, marker: Marker) -> Self {
        self.line = line;
        self.marker = marker;
        self
    }
}

struct Panel {
    title: String,
    x_desc: String,
    y_desc: String,
    series: Vec<Series>,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    equal_aspect: bool,
    legend: Option<SeriesLabelPosition>,
}

impl Panel {
    fn new(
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
    fn legend(mut self, pos: SeriesLabelPosition) -> Self {
        self.legend = Some(pos);
        self
    }
}

fn pe<E: std::fmt::Display>(e: E) -> String {
    format!("drawing failed: {e}")
}

fn data_range(series: &[Series], pick: impl Fn(&(f64, f64)) -> f64) -> (f64, f64) {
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
fn draw_panel<DB: DrawingBackend>(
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

/// The legend's sample of a series, its line style and marker, as a fixed
/// set of elements relative to the legend anchor (unused ones transparent).
type Seg = ((i32, i32), (i32, i32), ShapeStyle);

fn legend_parts(line: Line, marker: Marker, style: ShapeStyle) -> ([Seg; 6], ShapeStyle, i32) {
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
const LEGEND_W: i32 = 36;

struct Figure {
    name: &'static str,
    title: String,
    notes: Vec<String>,
    grid: (usize, usize),
    size: (u32, u32),
    panels: Vec<Panel>,
}

fn draw_figure<DB: DrawingBackend>(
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

fn render(out_dir: &Path, fig: &Figure) -> Result<Vec<PathBuf>, String> {
    render_at(&out_dir.join(fig.name), fig)
}

/// Write `STEM.png` and `STEM.svg`.
fn render_at(stem: &Path, fig: &Figure) -> Result<Vec<PathBuf>, String> {
    let with = |ext: &str| {
        let mut name = stem.file_name().unwrap_or_default().to_os_string();
        name.push(format!(".{ext}"));
        stem.with_file_name(name)
    };
    let (png, svg) = (with("png"), with("svg"));
    {
        let (w, h) = fig.size;
        let mut pixels = vec![0u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, fig.size).into_drawing_area();
            draw_figure(&root, fig, true)?;
            root.present()
                .map_err(|e| format!("cannot draw {}: {e}", png.display()))?;
        }
        write_png(&png, fig.size, &pixels)
            .map_err(|e| format!("cannot write {}: {e}", png.display()))?;
    }
    {
        let root = SVGBackend::new(&svg, fig.size).into_drawing_area();
        draw_figure(&root, fig, false)?;
        root.present()
            .map_err(|e| format!("cannot write {}: {e}", svg.display()))?;
    }
    Ok(vec![png, svg])
}

/// An 8-bit RGB image as a PNG file.
fn write_png(path: &Path, (w, h): (u32, u32), rgb: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // Line art: adaptive filtering and strong deflate keep the committed
    // figures small.
    encoder.set_compression(png::Compression::Best);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

static FONT: Once = Once::new();

/// Register the embedded font as plotters' "sans-serif".
fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

// ------------------------------------------------------------ figures

/// Every `step`-th sample's (x, y).
fn pts(samples: &[Sample], step: usize, f: impl Fn(&Sample) -> (f64, f64)) -> Vec<(f64, f64)> {
    samples.iter().step_by(step.max(1)).map(f).collect()
}

fn within(samples: &[Sample], t0: f64, t1: f64) -> &[Sample] {
    let a = samples.partition_point(|s| s.t < t0 - 1e-9);
    let b = samples.partition_point(|s| s.t <= t1 + 1e-9);
    &samples[a..b.max(a)]
}

fn fig4(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let sc = scenario("forward", Variant::QuasiSteady, &[])?;
    let run = simulate_scenario(&sc);
    if let Some((t, why)) = run.failed {
        return Err(format!("the forward run failed at {t} s: {why}"));
    }
    let s = &run.samples;
    let paper = simulate_scenario(&scenario("forward", Variant::Paper, &[])?);
    let paper_fail = paper.failed.as_ref().map(|(t, _)| *t);
    let long = simulate_scenario(&scenario(
        "forward",
        Variant::QuasiSteady,
        &[("duration", format!("{SWEEP_DURATION}"))],
    )?);
    let m = measure::settled(&long.samples, 1.0)?;
    let steady_p2p = |f: &dyn Fn(&Sample) -> f64| {
        let t: Vec<f64> = long.samples.iter().map(|x| x.t).collect();
        let y: Vec<f64> = long.samples.iter().map(f).collect();
        analysis::peak_to_peak(&t, &y, 1.0, 10).unwrap_or(f64::NAN)
    };
    let ripple = (
        steady_p2p(&|x| measure::position_rate(x)[0]),
        steady_p2p(&|x| measure::total_force(x)[0]),
        steady_p2p(&|x| measure::total_force(x)[1]),
    );
    let last = s.last().ok_or("empty forward run")?;
    let _ = writeln!(
        summary,
        "## Fig. 4: forward gait (f = 1 Hz, K_T = 20 deg, quasi-steady law)"
    );
    let _ = writeln!(
        summary,
        "after {:.0} s: X = {:.3} m, Y = {:.4} m, path heading atan2(Y, X) = {:.3} deg, yaw psi = {:.2} deg",
        last.t,
        measure::position(last)[0],
        measure::position(last)[1],
        measure::position(last)[1]
            .atan2(measure::position(last)[0])
            .to_degrees(),
        measure::heading(last).to_degrees()
    );
    let psi_mean_10_20 = analysis::cycle_mean(
        &s.iter().map(|x| x.t).collect::<Vec<_>>(),
        &s.iter().map(measure::heading).collect::<Vec<_>>(),
        1.0,
        10,
    )
    .unwrap_or(f64::NAN);
    let w = within(s, 10.0, 20.0);
    let rng = |f: &dyn Fn(&Sample) -> f64| {
        analysis::range(&w.iter().map(f).collect::<Vec<_>>()).unwrap_or((f64::NAN, f64::NAN))
    };
    let vx = rng(&|x| measure::position_rate(x)[0]);
    let fx = rng(&|x| measure::total_force(x)[0]);
    let fy = rng(&|x| measure::total_force(x)[1]);
    let _ = writeln!(
        summary,
        "cycle-mean yaw over 10-20 s = {:.2} deg",
        psi_mean_10_20.to_degrees()
    );
    let _ = writeln!(
        summary,
        "10-20 s: v_x in [{:.4}, {:.4}] m/s, F_X in [{:.3}, {:.3}] N, F_Y in [{:.3}, {:.3}] N",
        vx.0, vx.1, fx.0, fx.1, fy.0, fy.1
    );
    let _ = writeln!(
        summary,
        "steady ({:.0} s run): speed {:.4} m/s ({:.3} BL/s), yaw p2p {:.2} deg, sway {:.2} mm, tail AoA [{:.1}, {:.1}] deg, mean fin thrust {:.4} N, steady from {}",
        SWEEP_DURATION,
        m.mean_speed,
        m.mean_speed / BODY_LENGTH,
        m.yaw_p2p.to_degrees(),
        1e3 * m.sway,
        m.aoa_range.0.to_degrees(),
        m.aoa_range.1.to_degrees(),
        m.mean_thrust,
        m.steady_from
            .map_or("never".into(), |t| format!("{t:.1} s"))
    );
    let _ = writeln!(
        summary,
        "steady ripple over the last 10 cycles: v_x p2p {:.4} m/s, F_X p2p {:.4} N, F_Y p2p {:.4} N",
        ripple.0, ripple.1, ripple.2
    );
    let _ = writeln!(
        summary,
        "paper law, same gait: {}",
        paper
            .failed
            .as_ref()
            .map_or("ran".to_string(), |(t, why)| format!(
                "diverges at t = {t:.3} s ({why})"
            ))
    );
    // The same gait under the paper's law with the body inertia x10, where
    // that law runs: its heading after the start.
    let p10 = simulate_scenario(&scenario("forward", Variant::PaperInertia10, &[])?);
    if let (None, Some(l)) = (&p10.failed, p10.samples.last()) {
        let t: Vec<f64> = p10.samples.iter().map(|x| x.t).collect();
        let psi: Vec<f64> = p10.samples.iter().map(measure::heading).collect();
        let mean = analysis::cycle_mean(&t, &psi, 1.0, 10).unwrap_or(f64::NAN);
        let _ = writeln!(
            summary,
            "{}, same gait, after {:.0} s: X = {:.3} m, Y = {:.4} m, path heading {:.3} deg, cycle-mean yaw over 10-20 s {:.2} deg\n",
            Variant::PaperInertia10.label(),
            l.t,
            measure::position(l)[0],
            measure::position(l)[1],
            measure::position(l)[1]
                .atan2(measure::position(l)[0])
                .to_degrees(),
            mean.to_degrees()
        );
    }
    let ts = within(s, 0.0, 10.0);
    let traj = Panel::new(
        "(a) trajectory (0-20 s)",
        "X (m)",
        "Y (mm)",
        vec![Series::line(
            "path of the C.M.",
            pts(s, 2, |x| {
                (measure::position(x)[0], 1e3 * measure::position(x)[1])
            }),
            BLUE_,
        )],
    );
    let series = |f: fn(&Sample) -> f64| vec![Series::line("", pts(ts, 1, |x| (x.t, f(x))), BLUE_)];
    let panels = vec![
        traj,
        Panel::new(
            "(b) velocity v_x",
            "t (s)",
            "v_x = dX/dt (m/s)",
            series(|x| measure::position_rate(x)[0]),
        ),
        Panel::new(
            "(c) yaw angle",
            "t (s)",
            "yaw psi (deg)",
            series(|x| measure::heading(x).to_degrees()),
        ),
        Panel::new(
            "(d) force F_X (= Q_X)",
            "t (s)",
            "F_X (N)",
            series(|x| measure::total_force(x)[0]),
        ),
        Panel::new(
            "(e) force F_Y (= Q_Y)",
            "t (s)",
            "F_Y (N)",
            series(|x| measure::total_force(x)[1]),
        ),
        Panel::new(
            "(f) tail angle of attack",
            "t (s)",
            "alpha_T (deg)",
            series(|x| measure::caudal_alpha(x).to_degrees()),
        ),
    ];
    Ok(Figure {
        name: "fig4_forward",
        title: "Fig. 4 - forward swimming, f = 1 Hz, K_T = 20 deg, start at 0.1 m/s (quasi-steady fin law)".into(),
        notes: vec![
            "F_X, F_Y: all hydrodynamic forces (three fins and body drag) in earth axes. Time series show the first 10 s.".into(),
            format!(
                "The paper's fin law as printed diverges on this gait at t = {} s (yaw rate running away): see paper_law.png.",
                paper_fail.map_or("-".into(), |t| format!("{t:.2}"))
            ),
        ],
        grid: (2, 3),
        size: (1650, 1000),
        panels,
    })
}

fn fig5(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let dur = ("duration", format!("{FIG5_DURATION}"));
    let qs = simulate_scenario(&scenario(
        "turning",
        Variant::QuasiSteady,
        std::slice::from_ref(&dur),
    )?);
    let p10 = simulate_scenario(&scenario(
        "turning",
        Variant::PaperInertia10,
        std::slice::from_ref(&dur),
    )?);
    let paper = simulate_scenario(&scenario(
        "turning",
        Variant::Paper,
        std::slice::from_ref(&dur),
    )?);
    let _ = writeln!(
        summary,
        "## Fig. 5: turning gait (f = 1.2 Hz, K_T = 20 deg, X_T = 20 deg), {FIG5_DURATION:.0} s"
    );
    let mut panels = Vec::new();
    for (row, (run, variant, color)) in [
        (&qs, Variant::QuasiSteady, BLUE_),
        (&p10, Variant::PaperInertia10, ORANGE_),
    ]
    .into_iter()
    .enumerate()
    {
        if let Some((t, why)) = &run.failed {
            return Err(format!(
                "the turning run under the {} failed at {t} s: {why}",
                variant.label()
            ));
        }
        let m = measure::settled(&run.samples, 1.2)?;
        let _ = writeln!(
            summary,
            "{}: turning radius {} (fit rms residual {}), speed {:.4} m/s, mean yaw rate {:.4} rad/s (V/|r| = {:.3} m), yaw p2p (detrended) {:.2} deg, tail AoA [{:.1}, {:.1}] deg, steady from {}",
            variant.label(),
            m.turning_radius
                .map_or("none".into(), |r| format!("{r:.3} m")),
            m.circle
                .map_or("-".into(), |c| format!("{:.4} m", c.rms_residual)),
            m.mean_speed,
            m.mean_yaw_rate,
            m.mean_speed / m.mean_yaw_rate.abs(),
            m.yaw_p2p.to_degrees(),
            m.aoa_range.0.to_degrees(),
            m.aoa_range.1.to_degrees(),
            m.steady_from
                .map_or("never".into(), |t| format!("{t:.1} s"))
        );
        let s = &run.samples;
        let mut traj = vec![Series::line(
            "path of the C.M.",
            pts(s, 10, |x| {
                (measure::position(x)[0], measure::position(x)[1])
            }),
            color,
        )];
        let title = match m.circle {
            Some(c) => {
                let circle: Vec<(f64, f64)> = (0..=180)
                    .map(|k| {
                        let a = (2.0 * k as f64).to_radians();
                        (
                            c.center.0 + c.radius * a.cos(),
                            c.center.1 + c.radius * a.sin(),
                        )
                    })
                    .collect();
                traj.push(
                    Series::line(
                        format!("fitted circle, R = {:.2} m", c.radius),
                        circle,
                        BLACK_,
                    )
                    .with(Line::Dotted, Marker::None),
                );
                format!(
                    "({}) path, {}: R = {:.2} m",
                    ["a", "d"][row],
                    variant.label(),
                    c.radius
                )
            }
            None => format!(
                "({}) path, {}: not a circle",
                ["a", "d"][row],
                variant.label()
            ),
        };
        let mut a =
            Panel::new(title, "X (m)", "Y (m)", traj).legend(SeriesLabelPosition::MiddleMiddle);
        a.equal_aspect = true;
        let w = within(s, 20.0, 30.0);
        let f_yb: Vec<f64> = w
            .iter()
            .map(|x| measure::to_body(x, measure::total_force(x))[1])
            .collect();
        let f_fin: Vec<f64> = w.iter().map(|x| measure::fin_force_body(x)[1]).collect();
        let tw: Vec<f64> = w.iter().map(|x| x.t).collect();
        let mean = analysis::cycle_mean(&tw, &f_yb, 1.0 / 1.2, 12).unwrap_or(f64::NAN);
        let mean_fin = analysis::cycle_mean(&tw, &f_fin, 1.0 / 1.2, 12).unwrap_or(f64::NAN);
        let r = analysis::range(&f_yb).unwrap_or((f64::NAN, f64::NAN));
        let al = analysis::range(
            &w.iter()
                .map(|x| measure::caudal_alpha(x).to_degrees())
                .collect::<Vec<_>>(),
        )
        .unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            summary,
            "  20-30 s: F_yb in [{:.3}, {:.3}] N, cycle mean {:.4} N (fins alone {:.4} N); tail AoA in [{:.1}, {:.1}] deg",
            r.0, r.1, mean, mean_fin, al.0, al.1
        );
        let zero = Series::line("", vec![(20.0, 0.0), (30.0, 0.0)], GREY_)
            .with(Line::Dotted, Marker::None);
        let fy = Series::line("", tw.iter().copied().zip(f_yb).collect(), color);
        let al_s = Series::line(
            "",
            pts(w, 1, |x| (x.t, measure::caudal_alpha(x).to_degrees())),
            color,
        );
        panels.push(a);
        panels.push(Panel::new(
            format!(
                "({}) lateral force F_yb, {}",
                ["b", "e"][row],
                variant.label()
            ),
            "t (s)",
            "F_yb (N)",
            vec![zero, fy],
        ));
        let zero = Series::line("", vec![(20.0, 0.0), (30.0, 0.0)], GREY_)
            .with(Line::Dotted, Marker::None);
        panels.push(Panel::new(
            format!(
                "({}) tail angle of attack, {}",
                ["c", "f"][row],
                variant.label()
            ),
            "t (s)",
            "alpha_T (deg)",
            vec![zero, al_s],
        ));
    }
    let paper_fail = paper.failed.as_ref().map(|(t, _)| *t);
    let _ = writeln!(
        summary,
        "paper law with the default (1e-5 kg m^2) inertia: {}\n",
        paper
            .failed
            .as_ref()
            .map_or("ran".to_string(), |(t, why)| format!(
                "diverges at t = {t:.3} s ({why})"
            ))
    );
    Ok(Figure {
        name: "fig5_turning",
        title: "Fig. 5 - turning, f = 1.2 Hz, K_T = 20 deg, tail offset X_T = 20 deg, start at 0.1 m/s (the paper: radius about 0.6 m)".into(),
        notes: vec![
            "Top: default quasi-steady law. Bottom: the paper's law with the body inertia read as 1e-4 kg m^2 (x10); with the default 1e-5 kg m^2 reading".into(),
            format!(
                "it diverges at t = {} s. F_yb: y_b (starboard) component of all hydrodynamic forces, R^T F; (b, c, e, f) show 10 s of steady turning.",
                paper_fail.map_or("-".into(), |t| format!("{t:.2}"))
            ),
            "Earth Z points down, so this X-Y view (Y up the page) is from below: seen from above, the robot turns to its left (port), as the tail offset asks.".into(),
        ],
        grid: (2, 3),
        size: (1800, 1180),
        panels,
    })
}

fn fig6(points: &[SpeedPoint], summary: &mut String, csv: &mut String) -> Figure {
    use std::fmt::Write;
    let _ = writeln!(
        csv,
        "variant,K_T_deg,f_hz,mean_speed_m_s,mean_speed_bl_s,steady_from_s,status,error"
    );
    for p in points {
        match &p.result {
            Ok((v, bl, st)) => {
                let _ = writeln!(
                    csv,
                    "{},{},{},{v:.6},{bl:.5},{},ok,",
                    p.variant.name(),
                    p.k_t_deg,
                    p.f_hz,
                    st.map_or(String::new(), |t| format!("{t:.2}"))
                );
            }
            Err(e) => {
                let _ = writeln!(
                    csv,
                    "{},{},{},,,,failed,\"{}\"",
                    p.variant.name(),
                    p.k_t_deg,
                    p.f_hz,
                    e.replace('"', "\"\"")
                );
            }
        }
    }
    let _ = writeln!(
        summary,
        "## Fig. 6: steady mean speed, forward gait, {SWEEP_DURATION:.0} s runs"
    );
    let mut speed = Vec::new();
    let mut bls = Vec::new();
    let mut fails: Vec<(f64, Vec<f64>, RGBColor, f64)> = Vec::new();
    for (vi, variant) in Variant::ALL.iter().enumerate() {
        for (ki, &k) in FIG6_AMPLITUDES.iter().enumerate() {
            let mine: Vec<&SpeedPoint> = points
                .iter()
                .filter(|p| p.variant == *variant && p.k_t_deg == k)
                .collect();
            let ok: Vec<(f64, f64, f64)> = mine
                .iter()
                .filter_map(|p| p.result.as_ref().ok().map(|(v, bl, _)| (p.f_hz, *v, *bl)))
                .collect();
            let failed: Vec<f64> = mine
                .iter()
                .filter(|p| p.result.is_err())
                .map(|p| p.f_hz)
                .collect();
            let unsettled = mine
                .iter()
                .filter(|p| matches!(p.result, Ok((_, _, None))))
                .count();
            let fs: Vec<f64> = ok.iter().map(|q| q.0).collect();
            let vs: Vec<f64> = ok.iter().map(|q| q.1).collect();
            let fit = analysis::linear_fit(&fs, &vs);
            let _ = writeln!(
                summary,
                "{} K_T = {k} deg: {}{}{}{}",
                variant.label(),
                ok.iter()
                    .map(|q| format!("{:.2} Hz {:.4} m/s", q.0, q.1))
                    .collect::<Vec<_>>()
                    .join(", "),
                fit.map_or(String::new(), |(m, b, r2)| {
                    let b = if b.abs() < 5e-5 { 0.0 } else { b };
                    let sign = if b < 0.0 { "-" } else { "+" };
                    format!("; line v = {m:.4} f {sign} {:.4}, r^2 = {r2:.5}", b.abs())
                }),
                if failed.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; diverged at {} Hz",
                        failed
                            .iter()
                            .map(|f| format!("{f}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                },
                if unsettled > 0 {
                    format!("; {unsettled} not settled")
                } else {
                    String::new()
                }
            );
            let color = PALETTE[ki];
            let (line, marker) = match variant {
                Variant::QuasiSteady => (Line::Solid, Marker::Dot),
                Variant::Paper => (Line::Dashed, Marker::Ring),
                Variant::PaperInertia10 => (Line::Dotted, Marker::Dot),
            };
            let label = if vi == 0 {
                format!("K_T = {k} deg, {}", variant.label())
            } else {
                format!("{k} deg, {}", variant.label())
            };
            let label = if ok.is_empty() { String::new() } else { label };
            speed.push(
                Series::line(
                    label.clone(),
                    ok.iter().map(|q| (q.0, q.1)).collect(),
                    color,
                )
                .with(line, marker),
            );
            bls.push(
                Series::line(label, ok.iter().map(|q| (q.0, q.2)).collect(), color)
                    .with(line, marker),
            );
            if *variant == Variant::Paper && !failed.is_empty() {
                // One row of crosses per amplitude, below zero.
                let at = -(ki as f64 + 1.0);
                fails.push((at, failed, color, k));
            }
        }
    }
    let _ = writeln!(summary);
    let mut a = Panel::new(
        "(a) mean forward speed",
        "tail-beat frequency f (Hz)",
        "speed (m/s)",
        speed,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    let mut b = Panel::new(
        format!("(b) the same in body lengths per second (BL = {BODY_LENGTH} m)"),
        "tail-beat frequency f (Hz)",
        "speed (BL/s)",
        bls,
    );
    a.x_range = Some((0.4, 3.1));
    b.x_range = Some((0.4, 3.1));
    let ymax_a = data_range(&a.series, |q| q.1).1;
    let ymax_b = data_range(&b.series, |q| q.1).1;
    let rows = fails.len() as f64;
    for (p, ymax) in [(&mut a, ymax_a), (&mut b, ymax_b)] {
        let dy = 0.025 * ymax;
        for (i, (at, fs, color, k)) in fails.iter().enumerate() {
            let label = if i == 0 {
                format!("paper law diverged, K_T = {k} deg")
            } else {
                format!("{k} deg")
            };
            p.series.push(
                Series::line(label, fs.iter().map(|&f| (f, at * dy)).collect(), *color)
                    .with(Line::None, Marker::Cross),
            );
        }
        p.y_range = Some((-(rows + 1.0) * dy, ymax));
    }
    Figure {
        name: "fig6_speed",
        title: "Fig. 6 - steady mean speed against tail-beat frequency, forward gait".into(),
        notes: vec![
            format!("Cycle-averaged horizontal speed of the C.M. once settled, {SWEEP_DURATION:.0} s runs from 0.1 m/s. Solid: default quasi-steady law."),
            "Dashed with rings: the paper's law as printed (crosses below zero: it diverged). Dotted: the paper's law with the body inertia read as 1e-4 kg m^2 (x10).".into(),
        ],
        grid: (1, 2),
        size: (1700, 780),
        panels: vec![a, b],
    }
}

fn fig7(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let runs: Vec<Result<(f64, Vec<Sample>), String>> = FIG7_FREQUENCIES
        .par_iter()
        .map(|&f| {
            let sc = scenario(
                "forward",
                Variant::QuasiSteady,
                &[
                    ("f", format!("{f}")),
                    ("duration", format!("{FIG7_DURATION}")),
                ],
            )?;
            let run = simulate_scenario(&sc);
            match run.failed {
                Some((t, why)) => Err(format!("the {f} Hz run failed at {t} s: {why}")),
                None => Ok((
                    f,
                    within(&run.samples, FIG7_DURATION - FIG7_WINDOW, FIG7_DURATION).to_vec(),
                )),
            }
        })
        .collect();
    let runs: Vec<(f64, Vec<Sample>)> = runs.into_iter().collect::<Result<_, _>>()?;
    let _ = writeln!(
        summary,
        "## Fig. 7: yaw and body-frame accelerations, forward gait K_T = 20 deg, {FIG7_WINDOW} s at the end of {FIG7_DURATION} s runs"
    );
    let p2p = |v: &[f64]| analysis::range(v).map_or(f64::NAN, |(a, b)| b - a);
    let mut max_ax: f64 = 0.0;
    let mut max_ay: f64 = 0.0;
    let mut stats = Vec::new();
    for (f, w) in &runs {
        let acc: Vec<[f64; 3]> = w.iter().map(measure::body_acceleration).collect();
        let ax: Vec<f64> = acc.iter().map(|a| a[0]).collect();
        let ay: Vec<f64> = acc.iter().map(|a| a[1]).collect();
        let psi: Vec<f64> = w.iter().map(|s| measure::heading(s).to_degrees()).collect();
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
        let _ = writeln!(
            summary,
            "{f} Hz: yaw p2p {:.2} deg; a_x p2p {:.4} m/s^2 (rms {:.4}); a_y p2p {:.4} m/s^2 (rms {:.4}); |a_y|/|a_x| (p2p) = {:.2}",
            p2p(&psi),
            p2p(&ax),
            rms(&ax),
            p2p(&ay),
            rms(&ay),
            p2p(&ay) / p2p(&ax)
        );
        max_ax = max_ax.max(p2p(&ax));
        max_ay = max_ay.max(p2p(&ay));
        stats.push((*f, psi, ax, ay, w.first().map_or(0.0, |s| s.t)));
    }
    let _ = writeln!(summary);
    let nice = |x: f64| {
        let e = 10f64.powf(x.log10().floor());
        [1.0, 2.0, 2.5, 5.0, 10.0]
            .iter()
            .map(|m| m * e)
            .find(|v| *v >= x)
            .unwrap_or(10.0 * e)
    };
    // Offsets in the pattern of the paper's yaw offsets (0, 2, 3, 4, 5 steps).
    // One step for both accelerations, so that (b) and (c) share a scale.
    let step_a = nice(0.55 * max_ax.max(max_ay));
    let pattern = [0.0, 2.0, 3.0, 4.0, 5.0];
    let mut yaw = Vec::new();
    let mut axs = Vec::new();
    let mut ays = Vec::new();
    for (i, (f, psi, ax, ay, t0)) in stats.iter().enumerate() {
        let w = &runs[i].1;
        let t: Vec<f64> = w.iter().map(|s| s.t - t0).collect();
        let c = PALETTE[i];
        let off = |v: &[f64], o: f64| {
            t.iter()
                .copied()
                .zip(v.iter().map(|x| x + o))
                .collect::<Vec<_>>()
        };
        let lab = |o: f64, unit: &str| {
            // Offsets are multiples of a round step: print them short.
            let o = (o * 1e6).round() / 1e6;
            if o == 0.0 {
                format!("{f} Hz")
            } else {
                format!("{f} Hz (+{o} {unit})")
            }
        };
        yaw.push(Series::line(
            lab(FIG7_YAW_OFFSETS[i], "deg"),
            off(psi, FIG7_YAW_OFFSETS[i]),
            c,
        ));
        let oax = pattern[i] * step_a;
        let oay = pattern[i] * step_a;
        axs.push(Series::line(lab(oax, "m/s^2"), off(ax, oax), c));
        ays.push(Series::line(lab(oay, "m/s^2"), off(ay, oay), c));
    }
    let mut panels = vec![
        Panel::new("(a) yaw angle", "t (s)", "yaw psi + offset (deg)", yaw)
            .legend(SeriesLabelPosition::UpperRight),
        Panel::new(
            "(b) acceleration along x_b",
            "t (s)",
            "a_x + offset (m/s^2)",
            axs,
        )
        .legend(SeriesLabelPosition::UpperRight),
        Panel::new(
            "(c) acceleration along y_b",
            "t (s)",
            "a_y + offset (m/s^2)",
            ays,
        )
        .legend(SeriesLabelPosition::UpperRight),
    ];
    let acc_range = {
        let (a0, a1) = data_range(&panels[1].series, |q| q.1);
        let (b0, b1) = data_range(&panels[2].series, |q| q.1);
        (a0.min(b0), a1.max(b1))
    };
    for (i, p) in panels.iter_mut().enumerate() {
        let (lo, hi) = if i == 0 {
            data_range(&p.series, |q| q.1)
        } else {
            acc_range
        };
        // Room above for the legend.
        p.y_range = Some((lo, hi + 0.45 * (hi - lo)));
        p.x_range = Some((0.0, FIG7_WINDOW));
    }
    Ok(Figure {
        name: "fig7_yaw_accel",
        title: "Fig. 7 - yaw and body-frame accelerations in steady forward swimming, K_T = 20 deg (quasi-steady law)".into(),
        notes: vec![format!(
            "The last {FIG7_WINDOW} s of {FIG7_DURATION} s runs; t counts from the window start. a = R^T [Xdd, Ydd, Zdd] (the C.M.'s acceleration in body axes); (b) and (c) share one scale. Offsets as in the legends."
        )],
        grid: (1, 3),
        size: (1800, 720),
        panels,
    })
}

fn paper_law_figure(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let _ = writeln!(summary, "## The paper's fin law as printed");
    let mut rate = Vec::new();
    for (base, variant, color, line) in [
        ("forward", Variant::Paper, RED_, Line::Solid),
        ("turning", Variant::Paper, PURPLE_, Line::Solid),
        ("forward", Variant::QuasiSteady, BLUE_, Line::Dashed),
        ("turning", Variant::QuasiSteady, GREEN_, Line::Dashed),
    ] {
        let run = simulate_scenario(&scenario(base, variant, &[("duration", "1.0".into())])?);
        let end = match &run.failed {
            Some((t, why)) => {
                let last = run.samples.last().map_or(f64::NAN, measure::heading_rate);
                let _ = writeln!(
                    summary,
                    "{base}, {}: fails at t = {t:.3} s ({why}); last yaw rate sampled {last:.2} rad/s",
                    variant.label()
                );
                format!(", fails at {t:.2} s")
            }
            None => {
                let m = run
                    .samples
                    .iter()
                    .map(|s| measure::heading_rate(s).abs())
                    .fold(0.0, f64::max);
                let _ = writeln!(
                    summary,
                    "{base}, {}: runs; |yaw rate| <= {m:.3} rad/s over the first second",
                    variant.label()
                );
                String::new()
            }
        };
        rate.push(
            Series::line(
                format!("{base}, {}{end}", variant.label()),
                pts(&run.samples, 1, |s| (s.t, measure::heading_rate(s))),
                color,
            )
            .with(line, Marker::None),
        );
    }
    let mut rest = Vec::new();
    for (variant, color, line) in [
        (Variant::QuasiSteady, BLUE_, Line::Solid),
        (Variant::Paper, RED_, Line::Dashed),
    ] {
        let run = simulate_scenario(&scenario(
            "forward",
            variant,
            &[("Xd0", "0".into()), ("duration", "120".into())],
        )?);
        let last = run.samples.last().ok_or("empty run")?;
        let _ = writeln!(
            summary,
            "forward from rest (Xd0 = 0), {}: {}X = {:.4} m, Xd = {:.4} m/s at t = {:.0} s",
            variant.label(),
            run.failed
                .as_ref()
                .map_or(String::new(), |(t, w)| format!("fails at {t:.3} s ({w}); ")),
            measure::position(last)[0],
            measure::position_rate(last)[0],
            last.t
        );
        rest.push(
            Series::line(
                variant.label(),
                pts(&run.samples, 5, |s| {
                    (s.t, 1e3 * measure::position_rate(s)[0])
                }),
                color,
            )
            .with(line, Marker::None),
        );
    }
    let _ = writeln!(summary);
    let a = Panel::new(
        "(a) yaw rate in the first second, start at 0.1 m/s",
        "t (s)",
        "yaw rate dpsi/dt (rad/s)",
        rate,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    let b = Panel::new(
        "(b) forward gait started from rest (Xd0 = 0)",
        "t (s)",
        "v_x = dX/dt (mm/s)",
        rest,
    )
    .legend(SeriesLabelPosition::UpperLeft);
    Ok(Figure {
        name: "paper_law",
        title: "Where the paper's fin law (eqs. 6-10 as printed) fails, beside the default quasi-steady law".into(),
        notes: vec![
            "(a) Forward: f = 1 Hz, K_T = 20 deg; turning: f = 1.2 Hz, X_T = 20 deg. Under the paper's law nothing damps the yaw and the solver's step collapses.".into(),
            "(b) From rest the paper's law gives no net thrust (AoA 90 deg at zero speed): the robot creeps backwards. The default law starts slowly.".into(),
        ],
        grid: (1, 2),
        size: (1700, 720),
        panels: vec![a, b],
    })
}

/// Frequencies of the multi-link fish's speed curve, Hz.
pub const CARANGIFORM_FREQUENCIES: [f64; 6] = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
/// Length of the multi-link fish's runs, s (its speed settles within ~30 s).
pub const CARANGIFORM_DURATION: f64 = 120.0;

/// The third robot, the multi-link carangiform fish (its own built-in
/// scenarios): the paths of its forward and turning waves, and its steady
/// speed against the frequency of the wave.
fn carangiform_figure(summary: &mut String) -> Result<Figure, String> {
    use std::fmt::Write;
    let run_of = |name: &str, f: Option<f64>| -> Result<(Scenario, RunData), String> {
        let mut sc = catalog::builtin("carangiform", name)?
            .ok_or_else(|| format!("the carangiform has no built-in `{name}`"))?;
        sc.set("duration", &format!("{CARANGIFORM_DURATION}"))
            .map_err(|e| e.to_string())?;
        if let Some(f) = f {
            sc.set("f", &format!("{f}")).map_err(|e| e.to_string())?;
        }
        let run = simulate_scenario(&sc);
        if let Some((t, why)) = &run.failed {
            return Err(format!(
                "the carangiform `{name}` run failed at {t} s: {why}"
            ));
        }
        Ok((sc, run))
    };
    let _ = writeln!(
        summary,
        "## The multi-link carangiform fish (model `carangiform`), {CARANGIFORM_DURATION:.0} s runs"
    );
    let mut paths = Vec::new();
    for (name, color) in [("forward", BLUE_), ("turning", ORANGE_)] {
        let (sc, run) = run_of(name, None)?;
        let m = measure::settled(&run.samples, measure::beat_frequency(&sc.gait))?;
        let _ = writeln!(
            summary,
            "{name} ({}): speed {:.4} m/s ({} BL/s), turning radius {}, yaw p2p {:.2} deg, caudal AoA [{:.1}, {:.1}] deg, steady from {}",
            sc.description,
            m.mean_speed,
            m.mean_speed_bl.map_or("-".into(), |v| format!("{v:.3}")),
            m.turning_radius
                .map_or("none".into(), |r| format!("{r:.3} m")),
            m.yaw_p2p.to_degrees(),
            m.aoa_range.0.to_degrees(),
            m.aoa_range.1.to_degrees(),
            m.steady_from
                .map_or("never".into(), |t| format!("{t:.1} s"))
        );
        let label = match m.turning_radius {
            Some(r) => format!("{name}: R = {r:.2} m"),
            None => format!("{name}: {:.3} m/s", m.mean_speed),
        };
        paths.push(Series::line(
            label,
            pts(&run.samples, 10, |x| {
                (measure::position(x)[0], measure::position(x)[1])
            }),
            color,
        ));
    }
    let mut speeds = Vec::new();
    let _ = writeln!(summary, "forward wave, steady speed against frequency:");
    for f in CARANGIFORM_FREQUENCIES {
        let (_, run) = run_of("forward", Some(f))?;
        let m = measure::settled(&run.samples, f)?;
        let _ = writeln!(
            summary,
            "  f = {f} Hz: {:.4} m/s ({} BL/s){}",
            m.mean_speed,
            m.mean_speed_bl.map_or("-".into(), |v| format!("{v:.3}")),
            if m.steady_from.is_none() {
                ", not settled"
            } else {
                ""
            }
        );
        speeds.push((f, m.mean_speed));
    }
    let mut panels = Vec::new();
    for (series, title) in paths.into_iter().zip([
        "(a) path of the head, forward wave",
        "(b) path of the head, turning wave",
    ]) {
        let mut p = Panel::new(title, "X (m)", "Y (m)", vec![series])
            .legend(SeriesLabelPosition::UpperLeft);
        p.equal_aspect = true;
        panels.push(p);
    }
    let speed_panel = Panel::new(
        "(c) steady speed of the forward wave",
        "f (Hz)",
        "speed (m/s)",
        vec![
            Series::line("K = 10/20/30 deg, lags 0/60/120 deg", speeds, BLUE_)
                .with(Line::Solid, Marker::Dot),
        ],
    )
    .legend(SeriesLabelPosition::UpperLeft);
    Ok(Figure {
        name: "carangiform",
        title: "The multi-link carangiform fish (third robot)".into(),
        notes: vec![
            "quasi-steady plate on each of the three tail links, body drag on the head; 0.1 m/s initial speed".into(),
        ],
        grid: (1, 3),
        size: (1800, 600),
        panels: panels.into_iter().chain([speed_panel]).collect(),
    })
}

/// Length of the turning runs of the sensitivity table, s.
pub const SENSITIVITY_DURATION: f64 = 200.0;

type Sets = Vec<(&'static str, String)>;

/// `names` of the default parameters times `factor`, as `--set` pairs.
fn scaled(names: &[&'static str], factor: f64) -> Sets {
    let p = boxfish_sim::robot::Robot::new("boxfish").unwrap();
    names
        .iter()
        .map(|n| {
            (
                *n,
                format!("{:?}", factor * p.parameter(n).unwrap_or(f64::NAN)),
            )
        })
        .collect()
}

const BODY_INERTIA: [&str; 3] = ["I_bx", "I_by", "I_bz"];
const ALL_INERTIA: [&str; 12] = [
    "I_bx", "I_by", "I_bz", "I_Lx", "I_Ly", "I_Lz", "I_Rx", "I_Ry", "I_Rz", "I_Tx", "I_Ty", "I_Tz",
];

/// One row of the turning-radius sensitivity table: what it changes for the
/// default law and for the paper's law.
struct SensRow {
    group: &'static str,
    label: String,
    quasi_steady: Sets,
    paper: Sets,
}

fn sensitivity_rows() -> Vec<SensRow> {
    let paper = || -> Sets { vec![("force_law", "paper".to_string())] };
    // The paper's law runs only with the body inertia read as 1e-4 kg m^2:
    // its one-at-a-time rows start from there.
    let p10 = || -> Sets {
        let mut s = paper();
        s.extend(scaled(&BODY_INERTIA, 10.0));
        s
    };
    let one = |group, name: &'static str, v: &str, note: &str| {
        let mut p = p10();
        p.push((name, v.to_string()));
        SensRow {
            group,
            label: format!("{name} = {v}{note}"),
            quasi_steady: vec![(name, v.to_string())],
            paper: p,
        }
    };
    let mut rows = vec![SensRow {
        group: "baseline",
        label: "docs/model.md defaults (paper's law: body inertia x10)".into(),
        quasi_steady: vec![],
        paper: p10(),
    }];
    for (name, vals, note) in [
        ("a", &["0", "0.06"][..], " m (default 0.03)"),
        ("b", &["0.06", "0.11"][..], " m (default 0.085)"),
        ("c", &["-0.10", "-0.16"][..], " m (default -0.13)"),
        ("l_T", &["0.05", "0.07", "0.10"][..], " m (default 0.084)"),
        ("beta_T", &["0.3", "0.9"][..], " (default 0.6)"),
        ("rho", &["997", "1025"][..], " kg/m^3 (default 1000)"),
    ] {
        for v in vals {
            rows.push(one("[choice]", name, v, note));
        }
    }
    let mut pect = vec![("beta_L", "0.3".to_string()), ("beta_R", "0.3".to_string())];
    rows.push(SensRow {
        group: "[choice]",
        label: "beta_L = beta_R = 0.3 (pectoral fins still)".into(),
        quasi_steady: pect.clone(),
        paper: {
            let mut p = p10();
            p.append(&mut pect);
            p
        },
    });
    let with = |base: Sets, extra: Sets| base.into_iter().chain(extra).collect::<Sets>();
    rows.push(SensRow {
        group: "inertia reading",
        label: "body inertia as docs/model.md reads it (1e-5 kg m^2)".into(),
        quasi_steady: vec![],
        paper: paper(),
    });
    rows.push(SensRow {
        group: "inertia reading",
        label: "body inertia x10 (1e-4 kg m^2)".into(),
        quasi_steady: scaled(&BODY_INERTIA, 10.0),
        paper: p10(),
    });
    rows.push(SensRow {
        group: "inertia reading",
        label: "all inertias x10 (body and fins)".into(),
        quasi_steady: scaled(&ALL_INERTIA, 10.0),
        paper: with(paper(), scaled(&ALL_INERTIA, 10.0)),
    });
    // Table I's pectoral fins break a triangle inequality (docs/model.md
    // 11): as thin plates in their x-y planes, I_z = I_x + I_y.
    let plates = vec![
        ("I_Lz", "8.63e-5".to_string()),
        ("I_Rz", "8.63e-5".to_string()),
    ];
    rows.push(SensRow {
        group: "inertia reading",
        label: "I_Lz = I_Rz = 8.63e-5 kg m^2 (pectoral fins as thin plates: I_z = I_x + I_y)"
            .into(),
        quasi_steady: plates.clone(),
        paper: with(p10(), plates),
    });
    let box_yaw = vec![("I_bz", "0.0223".to_string())];
    rows.push(SensRow {
        group: "inertia reading",
        label:
            "I_bz = 0.0223 kg m^2 (uniform box of Table I's mass and areas), I_bx, I_by as docs/model.md"
                .into(),
        quasi_steady: box_yaw.clone(),
        paper: with(paper(), box_yaw),
    });
    for (name, vals, note) in [
        ("C_Dxz", &["0.285", "1.14"][..], " (Table I: 0.57)"),
        ("X_T", &["30", "40", "50"][..], " deg (the gait: 20)"),
    ] {
        for v in vals {
            rows.push(one("not [choice]", name, v, note));
        }
    }
    rows
}

/// The turning radius, or why there is none.
/// A table cell's text, and `(radius, speed)` when there is a circle.
type Cell = (String, Option<(f64, f64)>);

fn radius_cell(sets: &Sets) -> Cell {
    let mut sets = sets.clone();
    sets.push(("duration", format!("{SENSITIVITY_DURATION}")));
    let sc = match scenario("turning", Variant::QuasiSteady, &sets) {
        Ok(s) => s,
        Err(e) => return (format!("invalid: {e}"), None),
    };
    let run = simulate_scenario(&sc);
    if let Some((t, _)) = run.failed {
        return (format!("diverges at {t:.2} s"), None);
    }
    match measure::settled(&run.samples, measure::beat_frequency(&sc.gait)) {
        Ok(m) => match m.turning_radius {
            Some(r) => (format!("{r:.2}"), Some((r, m.mean_speed))),
            None => (
                format!(
                    "no circle (speed {:.3} m/s{})",
                    m.mean_speed,
                    if m.steady_from.is_none() {
                        ", not settled"
                    } else {
                        ""
                    }
                ),
                None,
            ),
        },
        Err(e) => (format!("cannot measure: {e}"), None),
    }
}

/// The turning-radius sensitivity table (Markdown) and its CSV.
fn sensitivity(progress: &dyn Progress, summary: &mut String, csv: &mut String) {
    use std::fmt::Write;
    let rows = sensitivity_rows();
    let bar = progress_bar(progress, 2 * rows.len() as u64, "sensitivity runs");
    let cells: Vec<(Cell, Cell)> = rows
        .par_iter()
        .map(|r| {
            let a = radius_cell(&r.quasi_steady);
            bar.inc(1);
            let b = radius_cell(&r.paper);
            bar.inc(1);
            (a, b)
        })
        .collect();
    bar.finish_and_clear();
    let base = cells.first().map(|c| ((c.0).1, (c.1).1));
    let rel = |v: Option<(f64, f64)>, b: Option<Option<(f64, f64)>>| match (v, b.flatten()) {
        (Some((r, _)), Some((r0, _))) if (r / r0 - 1.0).abs() >= 0.005 => {
            format!(" ({:+.0} %)", 100.0 * (r / r0 - 1.0))
        }
        _ => String::new(),
    };
    let _ = writeln!(
        summary,
        "## Turning radius sensitivity (turning gait, {SENSITIVITY_DURATION:.0} s runs; the paper: about 0.6 m)\n"
    );
    let _ = writeln!(
        summary,
        "| group | change | R, quasi-steady law (m) | R, paper's law (m) |\n|---|---|---|---|"
    );
    let _ = writeln!(csv, "group,change,law,radius_m,speed_m_s,result");
    for (r, (a, b)) in rows.iter().zip(&cells) {
        let _ = writeln!(
            summary,
            "| {} | {} | {}{} | {}{} |",
            r.group,
            r.label,
            a.0,
            rel(a.1, base.map(|x| x.0)),
            b.0,
            rel(b.1, base.map(|x| x.1))
        );
        for (law, c) in [("quasi-steady", a), ("paper", b)] {
            let _ = writeln!(
                csv,
                "{},\"{}\",{law},{},{},\"{}\"",
                r.group,
                r.label.replace('"', "'"),
                c.1.map_or(String::new(), |x| format!("{:.4}", x.0)),
                c.1.map_or(String::new(), |x| format!("{:.5}", x.1)),
                c.0
            );
        }
    }
    let _ = writeln!(summary);
}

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
    figs.push(fig4(&mut summary)?);
    step.inc(1);
    figs.push(fig5(&mut summary)?);
    step.inc(1);
    figs.push(fig6(&points, &mut summary, &mut csv));
    step.inc(1);
    figs.push(fig7(&mut summary)?);
    step.inc(1);
    figs.push(paper_law_figure(&mut summary)?);
    step.inc(1);
    figs.push(carangiform_figure(&mut summary)?);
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
    sensitivity(progress, &mut summary, &mut sens);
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

// ------------------------------------------------ closed loop, optimiser

/// The heading of a closed-loop run against time with its set-point
/// (above), and the controller's output (below), as `STEM.png` and
/// `STEM.svg`.
pub fn heading_figure(
    stem: &Path,
    model: &boxfish_sim::robot::Robot,
    samples: &[Sample],
    controller: &crate::control::HeadingController,
    beat_hz: f64,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let step = (samples.len() / 4000).max(1);
    let heading = pts(samples, step, |s| (s.t, measure::heading(s).to_degrees()));
    let mean: Vec<(f64, f64)> = measure::cycle_mean_heading(samples, beat_hz)
        .into_iter()
        .step_by(step)
        .map(|(t, p)| (t, p.to_degrees()))
        .collect();
    let log = &controller.log;
    let spec = controller.spec();
    let setpoint: Vec<(f64, f64)> = log
        .iter()
        .filter(|k| k.t >= spec.start - 1e-9)
        .map(|k| (k.t, k.setpoint))
        .collect();
    let band = spec.band;
    let output: Vec<(f64, f64)> = log.iter().map(|k| (k.t, k.output)).collect();
    let short = crate::scenario::input_short_names(model);
    let input = short.get(spec.input).cloned().unwrap_or_default();
    let top = Panel::new(
        "Heading",
        "t [s]",
        "psi [deg]",
        vec![
            Series::line("psi", heading, GREY_),
            Series::line("psi, mean of the last beat cycle", mean, BLUE_),
            Series::line("set-point", setpoint.clone(), RED_).with(Line::Dashed, Marker::None),
            Series::line(
                format!("band +-{band} deg"),
                setpoint.iter().map(|&(t, p)| (t, p + band)).collect(),
                ORANGE_,
            )
            .with(Line::Dotted, Marker::None),
            Series::line(
                "",
                setpoint.iter().map(|&(t, p)| (t, p - band)).collect(),
                ORANGE_,
            )
            .with(Line::Dotted, Marker::None),
        ],
    )
    .legend(SeriesLabelPosition::LowerRight);
    let bottom = Panel::new(
        format!("Controller output (added to X_{input})"),
        "t [s]",
        "u [deg]",
        vec![Series::line("u", output, GREEN_)],
    );
    let fig = Figure {
        name: "heading",
        title: "Closed-loop heading control".into(),
        notes: vec![format!(
            "PI law on the heading error, period {} s, |u| <= {} deg, from t = {} s",
            spec.period, spec.limit, spec.start
        )],
        grid: (2, 1),
        size: (1000, 900),
        panels: vec![top, bottom],
    };
    render_at(stem, &fig)
}

/// The optimiser's convergence: every evaluation's cost and the best so far
/// against the evaluation number, as `STEM.png` and `STEM.svg`. Penalised
/// points (cost at or above `penalty`) are left out of the scatter.
pub fn convergence_figure(
    stem: &Path,
    objective: &str,
    costs: &[f64],
    penalty: f64,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let mut best = f64::INFINITY;
    let mut best_pts = Vec::new();
    let mut all = Vec::new();
    for (i, &c) in costs.iter().enumerate() {
        let x = (i + 1) as f64;
        if c < penalty {
            all.push((x, c));
        }
        if c < best {
            best = c;
        }
        if best < penalty {
            best_pts.push((x, best));
        }
    }
    let panel = Panel::new(
        format!("Objective: {objective} (lower is better)"),
        "evaluation",
        "cost",
        vec![
            Series::line("evaluation", all, GREY_).with(Line::None, Marker::Dot),
            Series::line("best so far", best_pts, BLUE_),
        ],
    )
    .legend(SeriesLabelPosition::UpperRight);
    let fig = Figure {
        name: "convergence",
        title: "boxfish optimize: convergence".into(),
        notes: vec![format!(
            "{} evaluations; penalised points (failed, unsettled or infeasible) are not drawn",
            costs.len()
        )],
        grid: (1, 1),
        size: (1000, 650),
        panels: vec![panel],
    };
    render_at(stem, &fig)
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn paper_variant_with_inertia_x10_scales_the_body_only() {
        let mut sc = catalog::default_builtin("turning").unwrap();
        let before = sc.model.clone();
        Variant::PaperInertia10.apply(&mut sc).unwrap();
        assert_eq!(
            sc.model.equations.selector_by_name("fin_law"),
            Some("paper")
        );
        for n in BODY_INERTIA {
            let r = sc.model.parameter(n).unwrap() / before.parameter(n).unwrap();
            assert!((r - 10.0).abs() < 1e-12, "{n}: x{r}");
        }
        assert_eq!(sc.model.parameter("I_Ty"), before.parameter("I_Ty"));
        let all = scaled(&ALL_INERTIA, 10.0);
        assert_eq!(all.len(), 12);
        let (name, v) = &all[10];
        assert_eq!(*name, "I_Ty");
        let v: f64 = v.parse().unwrap();
        assert!((v / before.parameter("I_Ty").unwrap() - 10.0).abs() < 1e-12);
    }
}
