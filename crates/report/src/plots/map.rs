//! The cell-map drawing shared by the three heatmap kinds: filled cells on metric axes, optional
//! equal aspect, optional cross marks, and a side panel for legends and colour bars.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::grid::CellGeometry;
use crate::render::{self, CHART_MARGIN, DrawResult, OrDraw, X_LABEL_AREA, Y_LABEL_AREA};
use crate::style::{self, Labels, Rgb};

/// Default size of map figures.
pub(crate) const MAP_SIZE: (u32, u32) = (960, 720);

/// Splits the area below the title into the map area and a side panel `side_w` wide.
pub(crate) fn split_side<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    side_w: u32,
) -> (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>) {
    let (w, _) = body.dim_in_pixel();
    body.split_horizontally(w.saturating_sub(side_w))
}

/// Draws the cells (`colours[j * nx + i]`, `None` = not drawn) with axes and labels, and a small
/// cross at each of `marks`.
pub(crate) fn draw_cells<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    geom: &CellGeometry,
    labels: &Labels,
    colours: &[Option<Rgb>],
    equal_aspect: bool,
    marks: &[(f64, f64)],
) -> DrawResult {
    let (w, h) = area.dim_in_pixel();
    let pw = w.saturating_sub(2 * CHART_MARGIN + Y_LABEL_AREA);
    let ph = h.saturating_sub(2 * CHART_MARGIN + X_LABEL_AREA);
    let ext = geom.extent();
    let (x0, x1, y0, y1) = if equal_aspect {
        render::equal_aspect(ext, pw, ph)
    } else {
        ext
    };
    let mut chart = ChartBuilder::on(area)
        .margin(CHART_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x0..x1, y0..y1)
        .d()?;
    chart
        .configure_mesh()
        .x_label_formatter(&|v| style::fmt_num(*v))
        .y_label_formatter(&|v| style::fmt_num(*v))
        .disable_mesh()
        .x_desc(labels.x.as_str())
        .y_desc(labels.y.as_str())
        .label_style(style::font(style::TICK_SIZE, false))
        .axis_desc_style(style::font(style::LABEL_SIZE, false))
        .axis_style(style::AXIS_GREY)
        .x_labels(8)
        .y_labels(8)
        .draw()
        .d()?;
    let nx = geom.xe.len() - 1;
    let ny = geom.ye.len() - 1;
    let mut rects = Vec::new();
    for j in 0..ny {
        let mut i = 0;
        while i < nx {
            let c = colours[j * nx + i];
            let mut k = i + 1;
            while k < nx && colours[j * nx + k] == c {
                k += 1;
            }
            if let Some(c) = c {
                rects.push(Rectangle::new(
                    [(geom.xe[i], geom.ye[j]), (geom.xe[k], geom.ye[j + 1])],
                    c.rgb().filled(),
                ));
            }
            i = k;
        }
    }
    chart.draw_series(rects).d()?;
    chart
        .draw_series(
            marks
                .iter()
                .map(|&(x, y)| Cross::new((x, y), 3, RGBColor(0, 0, 0).stroke_width(1))),
        )
        .d()?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(ext.0, ext.2), (ext.1, ext.3)],
            style::AXIS_GREY.stroke_width(1),
        )))
        .d()?;
    Ok(())
}

/// Finite min and max of `values`, or `None` when there is none.
pub(crate) fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Normalises `v` into `[0, 1]` over `range` (infinite values clamp to the ends).
pub(crate) fn normalise(v: f64, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// Checks a caller-supplied colour range.
pub(crate) fn check_range(plot: &str, r: (f64, f64)) -> crate::Result<(f64, f64)> {
    if r.0.is_finite() && r.1.is_finite() && r.1 > r.0 {
        Ok(r)
    } else {
        Err(crate::ReportError::data(
            plot,
            format!(
                "colour range must be finite and increasing, got ({}, {})",
                r.0, r.1
            ),
        ))
    }
}
