//! The cell-map drawing shared by the three heatmap kinds: filled cells on metric axes, optional
//! equal aspect, optional cross marks, and a side panel for legends and colour bars.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::grid::CellGeometry;
use crate::render::{self, CHART_MARGIN, DrawResult, OrDraw, Swatch, X_LABEL_AREA, Y_LABEL_AREA};
use crate::style::{self, Labels, Rgb};

/// Default size of map figures.
pub(crate) const MAP_SIZE: (u32, u32) = (960, 720);

/// The cells of a map, ready to draw.
pub(crate) struct Cells {
    pub geom: CellGeometry,
    /// `colours[j * nx + i]`, `None` = not drawn.
    pub colours: Vec<Option<Rgb>>,
    /// Points marked with a small cross.
    pub marks: Vec<(f64, f64)>,
    pub equal_aspect: bool,
}

/// Which kinds of missing cells a map holds, so that its legend lists only those.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Missing {
    unreachable: bool,
    no_data: bool,
}

impl Missing {
    /// Notes an unreachable cell; returns its colour.
    pub fn unreachable(&mut self) -> Rgb {
        self.unreachable = true;
        Rgb::UNREACHABLE
    }

    /// Notes a "no data" cell; returns its colour.
    pub fn no_data(&mut self) -> Rgb {
        self.no_data = true;
        Rgb::NO_DATA
    }

    /// Legend entries of the kinds noted, unreachable first.
    pub fn legend(&self, unreachable_label: &str, no_data_label: &str) -> Vec<(String, Swatch)> {
        let mut items = Vec::new();
        if self.unreachable {
            items.push((
                unreachable_label.to_string(),
                Swatch::Fill(Rgb::UNREACHABLE),
            ));
        }
        if self.no_data {
            items.push((no_data_label.to_string(), Swatch::Fill(Rgb::NO_DATA)));
        }
        items
    }
}

/// Draws the title and the cells, leaving a side panel on the right wide enough for
/// `side_texts` (at least `min_side_w`); returns that panel.
pub(crate) fn draw_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    labels: &Labels,
    cells: &Cells,
    side_texts: &[&str],
    min_side_w: u32,
) -> DrawResult<DrawingArea<DB, Shift>> {
    let body = render::title(root, &labels.title)?;
    let side_w = render::side_width(root, side_texts, min_side_w)?;
    let (w, _) = body.dim_in_pixel();
    let (plot, side) = body.split_horizontally(w.saturating_sub(side_w));
    draw_cells(&plot, labels, cells)?;
    Ok(side)
}

/// Draws a colour bar at the top of the side panel and the legend (`heading`, `items`) below
/// it; the bar takes the height the legend leaves.
pub(crate) fn bar_and_legend<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    range: (f64, f64),
    bar_label: &str,
    columns: &[(&str, &dyn Fn(f64) -> Rgb)],
    heading: Option<&str>,
    items: &[(String, Swatch)],
) -> DrawResult {
    let (_, h) = side.dim_in_pixel();
    let rows = items.len() + usize::from(heading.is_some());
    let legend_h = if rows == 0 { 0 } else { 24 * rows as i32 + 16 };
    let bar_bottom = (h as i32 - legend_h - 30).max(120);
    render::colour_bar(side, 14, bar_bottom, range, bar_label, columns)?;
    if rows > 0 {
        render::legend(side, (10, bar_bottom + 20), heading, items)?;
    }
    Ok(())
}

/// Draws the cells with axes and labels, and the cross marks.
fn draw_cells<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: &Labels,
    cells: &Cells,
) -> DrawResult {
    let Cells {
        geom,
        colours,
        marks,
        equal_aspect,
    } = cells;
    let (w, h) = area.dim_in_pixel();
    let pw = w.saturating_sub(2 * CHART_MARGIN + Y_LABEL_AREA);
    let ph = h.saturating_sub(2 * CHART_MARGIN + X_LABEL_AREA);
    let ext = geom.extent();
    let (x0, x1, y0, y1) = if *equal_aspect {
        render::equal_aspect(ext, pw, ph)
    } else {
        ext
    };
    let mut chart = ChartBuilder::on(area)
        .margin(CHART_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(
            render::axis("x axis", (x0, x1))?,
            render::axis("y axis", (y0, y1))?,
        )
        .d()?;
    render::mesh(&mut chart, &labels.x, &labels.y, false)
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

/// The colour range of a map: `given` (checked), else the finite range of `values` (widened to
/// a unit span when they are all equal), else `empty`.
pub(crate) fn colour_range(
    plot: &str,
    given: Option<(f64, f64)>,
    values: impl Iterator<Item = f64>,
    empty: (f64, f64),
) -> crate::Result<(f64, f64)> {
    match given {
        Some(r) => check_range(plot, r),
        None => {
            let r = match finite_range(values) {
                Some((lo, hi)) if hi > lo => (lo, hi),
                Some((lo, _)) => (lo - 0.5, lo + 0.5),
                None => empty,
            };
            // Finite values can still span more than a colour bar axis can take (e.g. +-1e300).
            render::check_axis("colour range of the values", r)
                .map_err(|reason| crate::ReportError::data(plot, reason))
        }
    }
}

/// Finite min and max of `values`, or `None` when there is none.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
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

/// Checks a caller-supplied value range (a colour scale or a chart's y range): finite,
/// increasing and drawable as an axis (see [`render::check_axis`]).
pub(crate) fn check_range(plot: &str, r: (f64, f64)) -> crate::Result<(f64, f64)> {
    render::check_axis("range", r).map_err(|reason| {
        crate::ReportError::data(
            plot,
            format!(
                "range must be finite and increasing, got ({}, {}): {reason}",
                r.0, r.1
            ),
        )
    })
}
