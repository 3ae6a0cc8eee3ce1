//! Figures with plotters, as PNG and SVG, text in the embedded DejaVu Sans (no system fonts).

use crate::CompareError;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

static FONT: Once = Once::new();
const DEJAVU: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    FONT.call_once(|| {
        if plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU).is_err() {
            panic!("the embedded DejaVu Sans does not parse as a font");
        }
    });
}

/// Creates the directory a figure goes in.
fn create_parent(stem: &Path) -> Result<(), CompareError> {
    match stem.parent() {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|e| CompareError::Plot {
            path: dir.display().to_string(),
            message: e.to_string(),
        }),
        None => Ok(()),
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Style {
    Line,
    Markers,
    /// Markers with vertical bars of +- this half-width.
    MarkersWithBars(f64),
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    pub color: RGBColor,
}

/// Colours that stay apart for the colour-blind (Okabe & Ito 2008).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Grey and black for reference lines (slopes) that must not look like data.
pub const GREY: RGBColor = RGBColor(150, 150, 150);
pub const BLACK_LINE: RGBColor = RGBColor(40, 40, 40);

/// Axis scales of a chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axes {
    Linear,
    LogLog,
}

/// An x-y chart written to `<stem>.png` and `<stem>.svg`, each whole or not at all.
pub fn xy_chart(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<Vec<PathBuf>, CompareError> {
    chart(stem, title, x_label, y_label, series, Axes::Linear)
}

/// As `xy_chart` with logarithmic x and y axes (points with x or y <= 0 are left out).
pub fn loglog_chart(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<Vec<PathBuf>, CompareError> {
    let positive: Vec<Series> = series
        .iter()
        .map(|s| Series {
            points: s.points.iter().copied().filter(|p| p.0 > 0.0 && p.1 > 0.0).collect(),
            ..s.clone()
        })
        .collect();
    chart(stem, title, x_label, y_label, &positive, Axes::LogLog)
}

fn chart(
    stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    axes: Axes,
) -> Result<Vec<PathBuf>, CompareError> {
    register_font();
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in s.points.iter().filter(|p| p.1.is_finite()) {
            let bar = if let Style::MarkersWithBars(b) = s.style {
                b
            } else {
                0.0
            };
            lo = (lo.0.min(x), lo.1.min(y - bar));
            hi = (hi.0.max(x), hi.1.max(y + bar));
        }
    }
    let (xr, yr) = match axes {
        Axes::Linear => {
            if !lo.0.is_finite() {
                lo = (0.0, 0.0);
                hi = (1.0, 1.0);
            }
            let pad = |a: f64, b: f64| if b > a { 0.05 * (b - a) } else { 0.5 };
            let (px, py) = (pad(lo.0, hi.0), pad(lo.1, hi.1));
            ((lo.0 - px)..(hi.0 + px), (lo.1 - py)..(hi.1 + py))
        }
        Axes::LogLog => {
            if !lo.0.is_finite() {
                lo = (1.0, 1.0);
                hi = (10.0, 10.0);
            }
            // a factor 1.3 of room on each side, and at least a decade in view
            let widen = |a: f64, b: f64| {
                let (a, b) = (a / 1.3, b * 1.3);
                if b / a < 10.0 {
                    let m = (a * b).sqrt();
                    (m / 10f64.sqrt(), m * 10f64.sqrt())
                } else {
                    (a, b)
                }
            };
            let (x0, x1) = widen(lo.0, hi.0);
            let (y0, y1) = widen(lo.1.max(1e-300), hi.1);
            (x0..x1, y0..y1)
        }
    };
    let mut written = Vec::new();
    create_parent(stem)?;
    for ext in ["png", "svg"] {
        let path = stem.with_extension(ext);
        let tmp = stem.with_extension(format!("partial.{ext}"));
        let err = |e: String| CompareError::Plot {
            path: path.display().to_string(),
            message: e,
        };
        {
            let result = if ext == "png" {
                let root = BitMapBackend::new(&tmp, (900, 600)).into_drawing_area();
                draw(root, title, x_label, y_label, series, xr.clone(), yr.clone(), axes)
            } else {
                let root = SVGBackend::new(&tmp, (900, 600)).into_drawing_area();
                draw(root, title, x_label, y_label, series, xr.clone(), yr.clone(), axes)
            };
            result.map_err(err)?;
        }
        std::fs::rename(&tmp, &path).map_err(|e| err(e.to_string()))?;
        written.push(path);
    }
    Ok(written)
}

#[allow(clippy::too_many_arguments)]
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    xr: std::ops::Range<f64>,
    yr: std::ops::Range<f64>,
    axes: Axes,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 26))
        .margin(18)
        .x_label_area_size(50)
        .y_label_area_size(64);
    match axes {
        Axes::Linear => {
            let mut chart = builder.build_cartesian_2d(xr, yr).map_err(e)?;
            body(&mut chart, x_label, y_label, series)?;
        }
        Axes::LogLog => {
            let mut chart = builder.build_cartesian_2d(xr.log_scale(), yr.log_scale()).map_err(e)?;
            body(&mut chart, x_label, y_label, series)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Mesh, series and legend of a chart of any axis scale.
fn body<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for s in series {
        let c = s.color;
        match s.style {
            // a point with a non-finite y breaks the line (a gap, such as a gate)
            Style::Line => {
                let pieces: Vec<Vec<(f64, f64)>> = s
                    .points
                    .split(|p| !p.1.is_finite())
                    .filter(|piece| !piece.is_empty())
                    .map(|piece| piece.to_vec())
                    .collect();
                chart
                    .draw_series(
                        pieces
                            .into_iter()
                            .map(|piece| PathElement::new(piece, c.stroke_width(2))),
                    )
                    .map_err(e)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
            }
            Style::Markers | Style::MarkersWithBars(_) => {
                if let Style::MarkersWithBars(b) = s.style {
                    chart
                        .draw_series(
                            s.points
                                .iter()
                                .map(|&(x, y)| PathElement::new(vec![(x, y - b), (x, y + b)], c.stroke_width(2))),
                        )
                        .map_err(e)?;
                }
                chart
                    .draw_series(s.points.iter().map(|&(x, y)| Circle::new((x, y), 5, c.filled())))
                    .map_err(e)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// A tornado chart: one horizontal bar per (label, value), the largest |value| at the top,
/// written to `<stem>.png` and `<stem>.svg`; a bar with a non-finite value is left out.
pub fn tornado_chart(
    stem: &Path,
    title: &str,
    x_label: &str,
    bars: &[(String, f64)],
) -> Result<Vec<PathBuf>, CompareError> {
    register_font();
    let mut bars: Vec<(String, f64)> = bars.iter().filter(|b| b.1.is_finite()).cloned().collect();
    bars.sort_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    let reach = bars.iter().map(|b| b.1.abs()).fold(0.0, f64::max).max(1e-3) * 1.15;
    let n = bars.len().max(1) as f64;
    create_parent(stem)?;
    let mut written = Vec::new();
    for ext in ["png", "svg"] {
        let path = stem.with_extension(ext);
        let tmp = stem.with_extension(format!("partial.{ext}"));
        let err = |e: String| CompareError::Plot {
            path: path.display().to_string(),
            message: e,
        };
        {
            let size = (900, 160 + 70 * bars.len() as u32);
            let result = if ext == "png" {
                draw_tornado(
                    BitMapBackend::new(&tmp, size).into_drawing_area(),
                    title,
                    x_label,
                    &bars,
                    reach,
                    n,
                )
            } else {
                draw_tornado(
                    SVGBackend::new(&tmp, size).into_drawing_area(),
                    title,
                    x_label,
                    &bars,
                    reach,
                    n,
                )
            };
            result.map_err(err)?;
        }
        std::fs::rename(&tmp, &path).map_err(|e| err(e.to_string()))?;
        written.push(path);
    }
    Ok(written)
}

fn draw_tornado<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    bars: &[(String, f64)],
    reach: f64,
    n: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(18)
        .x_label_area_size(50)
        .y_label_area_size(10)
        .build_cartesian_2d(-reach..reach, 0.0..n)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .disable_y_mesh()
        .disable_y_axis()
        .label_style(("sans-serif", 17))
        .axis_desc_style(("sans-serif", 19))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for (k, (label, v)) in bars.iter().enumerate() {
        let y = k as f64;
        let color = if *v < 0.0 { PALETTE[1] } else { PALETTE[0] };
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, y + 0.2), (*v, y + 0.8)],
                color.filled(),
            )))
            .map_err(e)?;
        // the label on the side the bar does not take
        let (x, anchor) = if *v < 0.0 {
            (0.02 * reach, "left")
        } else {
            (-0.02 * reach, "right")
        };
        let style = TextStyle::from(("sans-serif", 17).into_font()).pos(plotters::style::text_anchor::Pos::new(
            if anchor == "left" {
                plotters::style::text_anchor::HPos::Left
            } else {
                plotters::style::text_anchor::HPos::Right
            },
            plotters::style::text_anchor::VPos::Center,
        ));
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{label}: {v:.3}"),
                (x, y + 0.5),
                style,
            )))
            .map_err(e)?;
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (0.0, n)],
            BLACK_LINE.stroke_width(1),
        )))
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Viridis at five stops, linearly interpolated, for s in [0, 1].
fn viridis(s: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = s.clamp(0.0, 1.0) * 4.0;
    let k = (s.floor() as usize).min(3);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The chart both particle figures share: axes in metres at equal scale over `extent`, a
/// legend line under the plot, PNG written whole or not at all; `draw` adds the series.
fn equal_scale_png(
    stem: &Path,
    title: &str,
    extent: ((f64, f64), (f64, f64)),
    legend: &str,
    draw: impl FnOnce(
        &mut ChartContext<
            '_,
            BitMapBackend<'_>,
            Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
        >,
    ) -> Result<(), String>,
) -> Result<PathBuf, CompareError> {
    register_font();
    let path = stem.with_extension("png");
    let tmp = stem.with_extension("partial.png");
    create_parent(stem)?;
    let ((x0, x1), (y0, y1)) = extent;
    let width = 1200u32;
    let plot_h = ((width as f64 - 120.0) * (y1 - y0) / (x1 - x0)).max(60.0) as u32;
    let height = plot_h + 130;
    let err = |e: String| CompareError::Plot {
        path: path.display().to_string(),
        message: e,
    };
    {
        let root = BitMapBackend::new(&tmp, (width, height)).into_drawing_area();
        let result = (|| -> Result<(), String> {
            root.fill(&WHITE).map_err(|x| x.to_string())?;
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 24))
                .margin(14)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|x| x.to_string())?;
            chart
                .configure_mesh()
                .x_desc("x [m]")
                .y_desc("y [m]")
                .label_style(("sans-serif", 15))
                .disable_mesh()
                .draw()
                .map_err(|x| x.to_string())?;
            draw(&mut chart)?;
            root.draw(&Text::new(
                legend.to_string(),
                (70, (height - 22) as i32),
                ("sans-serif", 16),
            ))
            .map_err(|x| x.to_string())?;
            root.present().map_err(|x| x.to_string())
        })();
        result.map_err(err)?;
    }
    std::fs::rename(&tmp, &path).map_err(|e| err(e.to_string()))?;
    Ok(path)
}

/// Particles as dots coloured by a value (viridis from `range.0` to `range.1`), axes in metres
/// at equal scale, PNG only (a scatter of thousands of particles makes a heavy SVG).
///
/// `overlay` polylines (such as a VOF solution's isolines) are drawn over the particles in red.
pub fn particle_chart(
    stem: &Path,
    title: &str,
    particles: &[(f64, f64, f64)],
    range: (f64, f64),
    extent: ((f64, f64), (f64, f64)),
    overlay: &[Vec<(f64, f64)>],
) -> Result<PathBuf, CompareError> {
    let legend = format!("colour: {:.3e} (dark) to {:.3e} (yellow)", range.0, range.1);
    let span = (range.1 - range.0).max(1e-300);
    equal_scale_png(stem, title, extent, &legend, |chart| {
        chart
            .draw_series(
                particles
                    .iter()
                    .map(|&(x, y, v)| Circle::new((x, y), 2, viridis((v - range.0) / span).filled())),
            )
            .map_err(|x| x.to_string())?;
        chart
            .draw_series(
                overlay
                    .iter()
                    .map(|l| PathElement::new(l.clone(), RGBColor(220, 30, 30).stroke_width(2))),
            )
            .map(|_| ())
            .map_err(|x| x.to_string())
    })
}

/// Velocity vectors: an arrow per entry of `arrows` (x, y, u, v), `scale` metres of arrow per
/// m/s, coloured by speed (viridis from 0 to the largest), axes in metres at equal scale, PNG.
pub fn vector_chart(
    stem: &Path,
    title: &str,
    arrows: &[(f64, f64, f64, f64)],
    scale: f64,
    extent: ((f64, f64), (f64, f64)),
) -> Result<PathBuf, CompareError> {
    let top = arrows.iter().map(|a| a.2.hypot(a.3)).fold(0.0, f64::max).max(1e-12);
    let legend = format!("arrow: {scale:.3} m per m/s; colour: speed 0 (dark) to {top:.3} m/s (yellow)");
    equal_scale_png(stem, title, extent, &legend, |chart| {
        chart
            .draw_series(arrows.iter().flat_map(|&(x, y, u, v)| {
                let c = viridis(u.hypot(v) / top).stroke_width(1);
                let (ex, ey) = (x + u * scale, y + v * scale);
                // head: two strokes of 30 % of the arrow at +-25 degrees
                let (hx, hy) = (-0.3 * u * scale, -0.3 * v * scale);
                let (s, k) = (25f64.to_radians().sin(), 25f64.to_radians().cos());
                let l = (ex + k * hx - s * hy, ey + s * hx + k * hy);
                let r = (ex + k * hx + s * hy, ey - s * hx + k * hy);
                [
                    PathElement::new(vec![(x, y), (ex, ey)], c),
                    PathElement::new(vec![l, (ex, ey), r], c),
                ]
            }))
            .map(|_| ())
            .map_err(|x| x.to_string())
    })
}
