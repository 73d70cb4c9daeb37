//! The drawing machinery shared by every plot: one figure description drawn on both the PNG and
//! the SVG backend, the title strip, side-panel legends and colour bars, equal-aspect ranges.

use std::path::Path;

use plotters::chart::{ChartContext, MeshStyle};
use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::error::{ReportError, Result};
use crate::fonts::ensure_fonts;
use crate::style::{self, PlotFiles, Rgb};

/// A drawing failure inside a figure, as text (plotters' error types are backend-specific).
pub(crate) type DrawResult<T = ()> = std::result::Result<T, String>;

/// Converts plotters' errors into [`DrawResult`]'s text.
pub(crate) trait OrDraw<T> {
    /// Maps the error to its message.
    fn d(self) -> DrawResult<T>;
}

impl<T, E: std::error::Error + Send + Sync> OrDraw<T>
    for std::result::Result<T, DrawingAreaErrorKind<E>>
{
    fn d(self) -> DrawResult<T> {
        self.map_err(|e| e.to_string())
    }
}

/// A figure: validated data that knows how to draw itself on any backend.
pub(crate) trait Figure {
    /// Figure size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on a white root area.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Checks that a file stem is a plain, link-safe file name.
pub(crate) fn check_stem(stem: &str) -> Result<()> {
    let ok = !stem.is_empty()
        && !stem.starts_with('.')
        && stem
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(ReportError::data(
            stem,
            "file stem must be non-empty, not start with '.', and use only ASCII letters, digits, '-', '_' and '.'",
        ))
    }
}

/// Draws `fig` into `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
///
/// On failure neither file is left behind.
pub(crate) fn render<F: Figure>(dir: &Path, stem: &str, fig: &F) -> Result<PlotFiles> {
    ensure_fonts()?;
    check_stem(stem)?;
    let (w, h) = fig.size();
    let png = format!("{stem}.png");
    let svg = format!("{stem}.svg");
    let png_path = dir.join(&png);
    let svg_path = dir.join(&svg);
    let draw_err = |file: &str, reason: String| ReportError::Draw {
        plot: stem.to_string(),
        file: file.to_string(),
        reason,
    };

    let png_result = paint(
        BitMapBackend::new(&png_path, (w, h)).into_drawing_area(),
        fig,
    );
    if let Err(reason) = png_result {
        let _ = std::fs::remove_file(&png_path);
        return Err(draw_err(&png, reason));
    }

    let mut text = String::new();
    let svg_result = paint(
        SVGBackend::with_string(&mut text, (w, h)).into_drawing_area(),
        fig,
    );
    if let Err(reason) = svg_result {
        let _ = std::fs::remove_file(&png_path);
        return Err(draw_err(&svg, reason));
    }
    if let Err(e) = std::fs::write(&svg_path, text) {
        let _ = std::fs::remove_file(&png_path);
        let _ = std::fs::remove_file(&svg_path);
        return Err(ReportError::io(svg_path, e));
    }
    Ok(PlotFiles { png, svg })
}

/// Draws `fig` on a white `root` and flushes it. Takes the area by value so that the backend, and
/// with it the SVG backend's borrow of the output string, ends here.
fn paint<DB: DrawingBackend, F: Figure>(root: DrawingArea<DB, Shift>, fig: &F) -> DrawResult {
    root.fill(&WHITE).d()?;
    fig.draw(&root)?;
    root.present().d()
}

/// Height of the title strip.
pub(crate) const TITLE_H: u32 = 48;

/// Draws the title centred in a strip across the top and returns the area below it. Long titles
/// are shrunk to fit.
pub(crate) fn title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
) -> DrawResult<DrawingArea<DB, Shift>> {
    let (top, body) = root.split_vertically(TITLE_H);
    let (w, _) = top.dim_in_pixel();
    let mut size = style::TITLE_SIZE;
    while size > 11.0 {
        let (tw, _) = top.estimate_text_size(text, &style::font(size, true)).d()?;
        if tw + 20 <= w {
            break;
        }
        size -= 1.0;
    }
    top.draw(&Text::new(
        text.to_string(),
        ((w / 2) as i32, (TITLE_H / 2) as i32),
        style::anchored(size, true, HPos::Center, VPos::Center),
    ))
    .d()?;
    Ok(body)
}

/// One entry of a side-panel legend.
#[derive(Debug, Clone)]
pub(crate) enum Swatch {
    /// A filled box.
    Fill(Rgb),
    /// A line, solid or dashed.
    Line(Rgb, bool),
    /// A line with a circle marker.
    LineMarker(Rgb),
    /// A small cross on a fill.
    Cross(Rgb),
    /// A filled circle.
    Dot(Rgb),
    /// A filled triangle.
    Triangle(Rgb),
}

/// Width a side panel needs for these legend texts (and at least `min`).
pub(crate) fn side_width<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    texts: &[&str],
    min: u32,
) -> DrawResult<u32> {
    let mut w = min;
    for t in texts {
        let (tw, _) = root
            .estimate_text_size(t, &style::font(style::LEGEND_SIZE, false))
            .d()?;
        w = w.max(tw + 52);
    }
    Ok(w.min(root.dim_in_pixel().0 / 2))
}

/// Draws legend entries downwards from `(x, y)` in `area`'s pixel coordinates; returns the `y`
/// below the last entry.
pub(crate) fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, mut y): (i32, i32),
    heading: Option<&str>,
    items: &[(String, Swatch)],
) -> DrawResult<i32> {
    let row = 24;
    if let Some(hd) = heading {
        area.draw(&Text::new(
            hd.to_string(),
            (x, y + row / 2),
            style::anchored(style::LEGEND_SIZE, true, HPos::Left, VPos::Center),
        ))
        .d()?;
        y += row;
    }
    for (text, swatch) in items {
        let cy = y + row / 2;
        legend_entry(area, (x, cy), text, swatch)?;
        y += row;
    }
    Ok(y)
}

/// Draws one legend entry: its swatch at `x` and its text to the right, centred on `cy`.
fn legend_entry<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, cy): (i32, i32),
    text: &str,
    swatch: &Swatch,
) -> DrawResult {
    draw_swatch(area, (x, cy), swatch)?;
    area.draw(&Text::new(
        text.to_string(),
        (x + 30, cy),
        style::anchored(style::LEGEND_SIZE, false, HPos::Left, VPos::Center),
    ))
    .d()
}

/// Draws one swatch, 22 px wide, vertically centred on `cy`.
pub(crate) fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, cy): (i32, i32),
    swatch: &Swatch,
) -> DrawResult {
    let boxed = |c: Rgb| -> DrawResult {
        area.draw(&Rectangle::new(
            [(x, cy - 7), (x + 22, cy + 7)],
            c.rgb().filled(),
        ))
        .d()?;
        area.draw(&Rectangle::new(
            [(x, cy - 7), (x + 22, cy + 7)],
            style::AXIS_GREY.stroke_width(1),
        ))
        .d()
    };
    match *swatch {
        Swatch::Fill(c) => boxed(c)?,
        Swatch::Line(c, dashed) => {
            let st = c.rgb().stroke_width(2);
            if dashed {
                for (a, b) in [(0, 6), (9, 14), (17, 22)] {
                    area.draw(&PathElement::new(vec![(x + a, cy), (x + b, cy)], st))
                        .d()?;
                }
            } else {
                area.draw(&PathElement::new(vec![(x, cy), (x + 22, cy)], st))
                    .d()?;
            }
        }
        Swatch::LineMarker(c) => {
            area.draw(&PathElement::new(
                vec![(x, cy), (x + 22, cy)],
                c.rgb().stroke_width(2),
            ))
            .d()?;
            area.draw(&Circle::new((x + 11, cy), 4, c.rgb().filled()))
                .d()?;
        }
        Swatch::Cross(c) => {
            boxed(Rgb::NO_DATA)?;
            area.draw(&Cross::new((x + 11, cy), 4, c.rgb().stroke_width(2)))
                .d()?;
        }
        Swatch::Dot(c) => area
            .draw(&Circle::new((x + 11, cy), 6, c.rgb().filled()))
            .d()?,
        Swatch::Triangle(c) => area
            .draw(&TriangleMarker::new((x + 11, cy), 7, c.rgb().filled()))
            .d()?,
    }
    Ok(())
}

/// A vertical colour bar: one or more columns sharing a value axis `range`, each coloured by its
/// function of the normalised value `t` in `[0, 1]`. Column names are written above the bar, the
/// value axis (ticks and `label`) on its right. Occupies `area` from `top` to `bottom` pixels.
pub(crate) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    top: i32,
    bottom: i32,
    range: (f64, f64),
    label: &str,
    columns: &[(&str, &dyn Fn(f64) -> Rgb)],
) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let cols = columns.len().max(1) as u32;
    let bar_w = 22 * cols;
    let right_area = 74u32;
    let named = columns.iter().any(|(n, _)| !n.is_empty());
    let head = if named { 22 } else { 0 };
    let left = 10i32;
    let sub = area.margin(
        (top + head).max(0) as u32,
        (h as i32 - bottom).max(0) as u32,
        left as u32,
        w.saturating_sub(left as u32 + bar_w + right_area),
    );
    let (lo, hi) = if range.1 > range.0 {
        range
    } else {
        (range.0 - 0.5, range.0 + 0.5)
    };
    let values = axis("colour bar", (lo, hi))?;
    let mut chart = ChartBuilder::on(&sub)
        .right_y_label_area_size(right_area)
        .build_cartesian_2d(0.0..cols as f64, values)
        .d()?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v| style::fmt_num(*v))
        .y_desc(label)
        .y_label_style(style::font(style::TICK_SIZE, false))
        .axis_desc_style(style::font(style::TICK_SIZE, false))
        .axis_style(style::AXIS_GREY)
        .draw()
        .d()?;
    let steps = 96;
    for (ci, (_, f)) in columns.iter().enumerate() {
        chart
            .draw_series((0..steps).map(|k| {
                let t0 = k as f64 / steps as f64;
                let t1 = (k + 1) as f64 / steps as f64;
                let c = f((t0 + t1) * 0.5).rgb();
                Rectangle::new(
                    [
                        (ci as f64, lo + t0 * (hi - lo)),
                        (ci as f64 + 1.0, lo + t1 * (hi - lo)),
                    ],
                    c.filled(),
                )
            }))
            .d()?;
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (cols as f64, hi)],
            style::AXIS_GREY.stroke_width(1),
        )))
        .d()?;
    if named {
        let base = area.get_base_pixel();
        for (ci, (name, _)) in columns.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(ci as f64 + 0.5, hi));
            area.draw(&Text::new(
                name.to_string(),
                (px - base.0, py - base.1 - 4),
                style::anchored(style::TICK_SIZE, true, HPos::Center, VPos::Bottom),
            ))
            .d()?;
        }
    }
    Ok(())
}

/// Largest magnitude an axis end may have. Far beyond any length, angle, time or count a report
/// draws, and small enough that every span between such ends is finite: plotters' tick
/// computation never returns on an axis whose span overflows to infinity (and panics on NaN),
/// so every axis range is checked against this before a chart is built.
pub const MAX_AXIS_ABS: f64 = 1e15;

/// Checks that `(lo, hi)` can be an axis: both finite, `lo < hi`, both within
/// [`MAX_AXIS_ABS`]. The error says which axis (`what`) and why.
pub(crate) fn check_axis(
    what: &str,
    (lo, hi): (f64, f64),
) -> std::result::Result<(f64, f64), String> {
    let why = if !(lo.is_finite() && hi.is_finite()) {
        "both ends must be finite"
    } else if lo >= hi {
        "the low end must be below the high end"
    } else if lo.abs().max(hi.abs()) > MAX_AXIS_ABS {
        "it cannot be drawn: values must be within +-1e15"
    } else {
        return Ok((lo, hi));
    };
    Err(format!("{what} from {lo:e} to {hi:e}: {why}"))
}

/// [`check_axis`] as a range for plotters, inside a figure's drawing code (the last line of
/// defence: the plot functions check their ranges before drawing).
pub(crate) fn axis(what: &str, r: (f64, f64)) -> DrawResult<std::ops::Range<f64>> {
    check_axis(what, r).map(|(lo, hi)| lo..hi)
}

/// Widens `(x0, x1, y0, y1)` about its centre so that one metre is the same number of pixels on
/// both axes in a plotting area of `pw` x `ph` pixels.
pub(crate) fn equal_aspect(ext: (f64, f64, f64, f64), pw: u32, ph: u32) -> (f64, f64, f64, f64) {
    let (x0, x1, y0, y1) = ext;
    let (pw, ph) = (pw.max(1) as f64, ph.max(1) as f64);
    let s = ((x1 - x0) / pw).max((y1 - y0) / ph);
    if !(s.is_finite() && s > 0.0) {
        return ext;
    }
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hw, hh) = (0.5 * s * pw, 0.5 * s * ph);
    (cx - hw, cx + hw, cy - hh, cy + hh)
}

/// Pads a value range by `frac` of its span on both sides (or by 1 if it is empty).
pub(crate) fn pad(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if hi > lo {
        let d = (hi - lo) * frac;
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, hi + d)
    }
}

/// Margins and label-area sizes of every Cartesian chart.
pub(crate) const CHART_MARGIN: u32 = 12;
/// Height of the x label area (ticks plus axis description).
pub(crate) const X_LABEL_AREA: u32 = 56;
/// Width of the y label area (ticks plus axis description).
pub(crate) const Y_LABEL_AREA: u32 = 78;

fn fmt_tick(v: &f64) -> String {
    style::fmt_num(*v)
}

/// The mesh of a metric chart: axis descriptions, ticks formatted by [`style::fmt_num`] (a caller
/// may set its own formatter afterwards), the shared fonts and axis colour, and either the light
/// grey grid of the line charts (`grid`) or no grid lines at all.
pub(crate) fn mesh<'a, 'b, X, Y, DB>(
    chart: &'b mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    x_desc: &str,
    y_desc: &str,
    grid: bool,
) -> MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    DB: DrawingBackend,
{
    let mut m = chart.configure_mesh();
    m.x_label_formatter(&fmt_tick)
        .y_label_formatter(&fmt_tick)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(style::font(style::TICK_SIZE, false))
        .axis_desc_style(style::font(style::LABEL_SIZE, false))
        .axis_style(style::AXIS_GREY);
    if grid {
        m.light_line_style(style::GRID_GREY.mix(0.5))
            .bold_line_style(style::GRID_GREY);
    } else {
        m.disable_mesh();
    }
    m
}

/// Draws legend entries left to right starting at `(x, cy)` (vertical centre `cy`), wrapping
/// nothing; returns the x after the last entry.
pub(crate) fn legend_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (mut x, cy): (i32, i32),
    items: &[(String, Swatch)],
) -> DrawResult<i32> {
    let st = style::font(style::LEGEND_SIZE, false);
    for (text, swatch) in items {
        legend_entry(area, (x, cy), text, swatch)?;
        let (tw, _) = area.estimate_text_size(text, &st).d()?;
        x += 30 + tw as i32 + 28;
    }
    Ok(x)
}

/// Total width [`legend_row`] needs for these items.
pub(crate) fn legend_row_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(String, Swatch)],
) -> DrawResult<i32> {
    let st = style::font(style::LEGEND_SIZE, false);
    let mut w = 0;
    for (text, _) in items {
        let (tw, _) = area.estimate_text_size(text, &st).d()?;
        w += 30 + tw as i32 + 28;
    }
    Ok(w - 28)
}
