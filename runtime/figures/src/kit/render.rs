//! A figure written as `STEM.png` and `STEM.svg`.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::figure::{Figure, draw_figure};

pub fn render(out_dir: &Path, fig: &Figure) -> Result<Vec<PathBuf>, String> {
    render_at(&out_dir.join(fig.name), fig)
}

/// Write `STEM.png` and `STEM.svg`.
pub fn render_at(stem: &Path, fig: &Figure) -> Result<Vec<PathBuf>, String> {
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
