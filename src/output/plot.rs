//! PNG figures: line and marker charts with an embedded font (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::error::{Error, Result};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Solid line through the points.
    Line,
    /// Dashed line through the points.
    Dashed,
    /// A filled circle at each point, no line.
    Markers,
    /// A translucent filled polygon through the points (a band: its upper edge left to
    /// right, then its lower edge right to left; see [`Series::band`]).
    Band,
}

/// One curve or point set.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry (none when empty).
    pub label: String,
    /// (x, y) in data units; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// How the series is drawn.
    pub style: Style,
    /// Palette index of its colour; `None`: its position in the chart.
    pub colour: Option<usize>,
    /// Half-lengths of vertical error bars, one per point (y ± error), drawn with the
    /// series; `None`: no error bars (see [`Series::with_errors`]).
    pub y_errors: Option<Vec<f64>>,
}

impl Series {
    /// A series from its legend label, points and style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Series {
        Series {
            label: label.into(),
            points,
            style,
            colour: None,
            y_errors: None,
        }
    }

    /// Markers at `points` with vertical error bars y ± `errors` (e.g. the standard error
    /// of a mean); a point whose error is not finite gets its marker alone.
    pub fn with_errors(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        errors: Vec<f64>,
    ) -> Series {
        Series {
            y_errors: Some(errors),
            ..Series::new(label, points, Style::Markers)
        }
    }

    /// The band between `lower` and `upper` over `x` (e.g. mean ± 1σ), where all three are
    /// finite.
    pub fn band(label: impl Into<String>, x: &[f64], lower: &[f64], upper: &[f64]) -> Series {
        let finite: Vec<usize> = (0..x.len())
            .filter(|&i| x[i].is_finite() && lower[i].is_finite() && upper[i].is_finite())
            .collect();
        let mut points: Vec<(f64, f64)> = finite.iter().map(|&i| (x[i], upper[i])).collect();
        points.extend(finite.iter().rev().map(|&i| (x[i], lower[i])));
        Series::new(label, points, Style::Band)
    }

    /// The same series drawn in palette colour `index`.
    pub fn coloured(self, index: usize) -> Series {
        Series {
            colour: Some(index),
            ..self
        }
    }
}

/// The corner of the plot that holds the legend box.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Legend {
    /// Upper right (the default).
    #[default]
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Lower left.
    LowerLeft,
}

/// A chart: axes, labels and series; ranges default to the data's extent, the legend to
/// the upper right.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Caption above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The curves and point sets, coloured in order.
    pub series: Vec<Series>,
    /// x-axis range (lo, hi); `None`: the data's extent, padded by 4 %.
    pub x_range: Option<(f64, f64)>,
    /// y-axis range (lo, hi); `None`: the data's extent, padded by 4 %.
    pub y_range: Option<(f64, f64)>,
    /// Corner of the legend box.
    pub legend: Legend,
}

static FONT: Once = Once::new();

fn register_embedded_font() {
    FONT.call_once(|| {
        // DejaVu Sans (assets/DejaVuSans-LICENSE): bundled so plots need no fontconfig.
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        let _ = register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

/// The y values a series spans: its points, and the ends of their error bars (NaN where
/// an error is not finite).
pub fn y_values(s: &Series) -> impl Iterator<Item = f64> + '_ {
    let errors = s.y_errors.as_deref().unwrap_or(&[]);
    let ends = s
        .points
        .iter()
        .zip(errors)
        .flat_map(|(p, e)| [p.1 - e, p.1 + e]);
    s.points.iter().map(|p| p.1).chain(ends)
}

/// Writes the chart as an 900×600 PNG.
pub fn write_png(path: &Path, chart: &Chart) -> Result<()> {
    register_embedded_font();
    draw(path, chart).map_err(|e| Error::Output(format!("{}: {e}", path.display())))
}

fn draw(path: &Path, chart: &Chart) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let points = || chart.series.iter().flat_map(|s| s.points.iter());
    let x_range = chart
        .x_range
        .unwrap_or_else(|| extent(points().map(|p| p.0)));
    let y_range = chart
        .y_range
        .unwrap_or_else(|| extent(chart.series.iter().flat_map(y_values)));
    let mut ctx = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    for (i, s) in chart.series.iter().enumerate() {
        let color = Palette99::pick(s.colour.unwrap_or(i)).to_rgba();
        let pts = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        if let Some(errors) = &s.y_errors {
            let bars = s
                .points
                .iter()
                .zip(errors)
                .filter(|(p, e)| p.0.is_finite() && p.1.is_finite() && e.is_finite());
            ctx.draw_series(bars.map(|(&(x, y), &e)| {
                ErrorBar::new_vertical(x, y - e, y, y + e, color.stroke_width(2), 10)
            }))?;
        }
        let drawn = match s.style {
            Style::Line => ctx.draw_series(LineSeries::new(pts, color.stroke_width(2)))?,
            Style::Dashed => {
                ctx.draw_series(DashedLineSeries::new(pts, 8, 5, color.stroke_width(2)))?
            }
            Style::Markers => ctx.draw_series(pts.map(|p| Circle::new(p, 4, color.filled())))?,
            Style::Band => ctx.draw_series(std::iter::once(Polygon::new(
                pts.collect::<Vec<_>>(),
                color.mix(0.25).filled(),
            )))?,
        };
        if !s.label.is_empty() {
            drawn.label(s.label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
        }
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(match chart.legend {
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        })
        .draw()?;
    root.present()?;
    Ok(())
}

/// A picture of discs in the plane, each filled by a value on the viridis colour map
/// (dark = low, yellow = high), drawn to scale.
#[derive(Debug, Clone, Default)]
pub struct DiscPicture {
    /// Caption above the picture.
    pub title: String,
    /// (x, y, radius, value), in data units.
    pub discs: Vec<(f64, f64, f64, f64)>,
    /// x-axis range (lo, hi), in data units.
    pub x_range: (f64, f64),
    /// y-axis range (lo, hi), in data units; with `x_range` it sets the aspect ratio.
    pub y_range: (f64, f64),
    /// Values mapped to the ends of the colour map (clamped outside).
    pub value_range: (f64, f64),
}

/// Writes the disc picture as a PNG `width` pixels wide (height from the aspect ratio).
pub fn write_discs_png(path: &Path, picture: &DiscPicture, width: u32) -> Result<()> {
    register_embedded_font();
    draw_discs(path, picture, width).map_err(|e| Error::Output(format!("{}: {e}", path.display())))
}

fn draw_discs(
    path: &Path,
    picture: &DiscPicture,
    width: u32,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let (x0, x1) = picture.x_range;
    let (y0, y1) = picture.y_range;
    let (caption, margin, label_area) = (60u32, 10u32, 40u32);
    let plot_width = width.saturating_sub(2 * margin + label_area).max(1);
    let plot_height = ((plot_width as f64) * (y1 - y0) / (x1 - x0))
        .ceil()
        .max(1.0) as u32;
    let height = plot_height + caption + 2 * margin + label_area;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ctx = ChartBuilder::on(&root)
        .caption(&picture.title, ("sans-serif", 20))
        .margin(margin)
        .x_label_area_size(label_area)
        .y_label_area_size(label_area)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    ctx.configure_mesh()
        .disable_mesh()
        .label_style(("sans-serif", 13))
        .draw()?;
    let pixels_per_unit = plot_width as f64 / (x1 - x0);
    let (v0, v1) = picture.value_range;
    ctx.draw_series(
        picture
            .discs
            .iter()
            .filter(|d| d.0.is_finite() && d.1.is_finite())
            .map(|&(x, y, r, v)| {
                let colour = viridis(((v - v0) / (v1 - v0)).clamp(0.0, 1.0));
                Circle::new(
                    (x, y),
                    (r * pixels_per_unit).round().max(1.0) as i32,
                    colour.filled(),
                )
            }),
    )?;
    root.present()?;
    Ok(())
}

/// The viridis colour map at f in [0, 1], linear between five of its anchor colours.
fn viridis(f: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let x = if f.is_finite() { f * 4.0 } else { 0.0 };
    let k = (x.floor() as usize).min(3);
    let t = x - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + t * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (ANCHORS[k], ANCHORS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}
