//! The fit's plot (`pivot calibrate fit --plot fit.png`): one panel per test, the trace and the
//! fitted model on the trace's clock, with the viscous-only and dry-only fits for comparison
//! (a swing test) — drawn with plotters into an RGB buffer and written as PNG atomically.

use std::path::Path;

use anyhow::{anyhow, Context, Result};
use plotters::prelude::*;

use crate::core::calibrate::fit::{Curve, ReleaseFit, SwingFit};
use crate::core::calibrate::trace::Trace;

/// One panel of the plot.
pub enum Panel<'a> {
    /// A swing test's fit and its trace.
    Swing(&'a str, &'a SwingFit, &'a Trace),
    /// A release test's fit and its trace.
    Release(&'a str, &'a ReleaseFit, &'a Trace),
}

const W: u32 = 1000;
const H: u32 = 380;

fn fonts() {
    // Registering twice is harmless (the first one stays).
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    );
}

/// Draws the panels and writes the PNG.
pub fn plot_fits(path: &Path, panels: &[Panel<'_>]) -> Result<()> {
    fonts();
    let h = H * panels.len().max(1) as u32;
    let mut buf = vec![0u8; (W * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            draw(area, panel).map_err(|e| anyhow!("drawing the plot: {e}"))?;
        }
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    let tmp = path.with_extension("png.tmp");
    {
        let file =
            std::fs::File::create(&tmp).with_context(|| format!("writing `{}`", tmp.display()))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), W, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header()?;
        w.write_image_data(&buf)?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow!("writing `{}`: {e}", path.display())
    })
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// What a panel draws: its title, the value's axis label and scale, the trace and the curves.
struct Shown<'a> {
    title: String,
    unit: &'static str,
    scale: f64,
    trace: &'a Trace,
    curves: Vec<(&'static str, &'a Curve, RGBColor)>,
}

fn shown<'a>(panel: &'a Panel<'a>) -> Shown<'a> {
    let (title, unit, scale, trace, curves) = match panel {
        Panel::Swing(name, f, t) => (
            format!(
                "{name}: b {:.3} mN m s/rad, tau_c {:.2} mN m, l {:.1} mm",
                f.damping.value * 1e3,
                f.coulomb.value * 1e3,
                f.arm.value * 1e3
            ),
            "phi (deg)",
            180.0 / std::f64::consts::PI,
            t,
            // The fitted model last, on top.
            vec![
                ("viscous only", &f.curves[1], RGBColor(230, 140, 20)),
                ("dry only", &f.curves[2], RGBColor(40, 160, 60)),
                ("model (both)", &f.curves[0], RGBColor(31, 90, 200)),
            ],
        ),
        Panel::Release(name, f, t) => (
            format!(
                "{name}: release latency {:.1} ms after the model's opening",
                f.latency.value * 1e3
            ),
            "z (mm)",
            1e3,
            t,
            vec![("model", &f.curve, RGBColor(31, 90, 200))],
        ),
    };
    Shown {
        title,
        unit,
        scale,
        trace,
        curves,
    }
}

fn draw(area: &Area<'_>, panel: &Panel<'_>) -> Result<(), Box<dyn std::error::Error>> {
    let Shown {
        title,
        unit,
        scale,
        trace,
        curves,
    } = shown(panel);
    let pts: Vec<(f64, f64)> = trace
        .t
        .iter()
        .zip(&trace.value)
        .map(|(t, v)| (*t, v * scale))
        .collect();
    let (x0, x1) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (y0, y1) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let pad = 0.05 * (y1 - y0).max(1e-9);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
    chart
        .configure_mesh()
        .x_desc("t (s, the trace's clock)")
        .y_desc(unit)
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()?;
    let grey = RGBColor(150, 150, 150);
    chart
        .draw_series(pts.iter().map(|p| Circle::new(*p, 2, grey.filled())))?
        .label("trace")
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, grey.filled()));
    for (name, curve, colour) in curves {
        chart
            .draw_series(LineSeries::new(
                curve.iter().map(|(t, v)| (*t, v * scale)),
                colour.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
