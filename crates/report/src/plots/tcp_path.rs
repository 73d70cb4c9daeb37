//! TCP path: XY (top) and XZ (side) projections of a 3-D polyline in metres.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{ReportError, Result};
use crate::render::{self, CHART_MARGIN, DrawResult, Figure, OrDraw, Swatch, X_LABEL_AREA};
use crate::style::{self, PlotFiles, Rgb};

const PATH: Rgb = Rgb(0, 90, 170);
const START: Rgb = Rgb(0, 150, 60);
const END: Rgb = Rgb(200, 30, 30);

struct TcpFig<'a> {
    title: &'a str,
    frame: &'a str,
    points: &'a [[f64; 3]],
}

/// Draws the TCP path `points` (x, y, z in metres, in `frame`, e.g. `"base"`) as two equal-aspect
/// projections, XY and XZ, side by side, start and end marked, into `<dir>/<stem>.png` and `.svg`.
/// Axis labels read `"x in <frame> (m)"` etc.
///
/// Errors on no points or a non-finite coordinate.
pub fn tcp_path(
    dir: &Path,
    stem: &str,
    title: &str,
    frame: &str,
    points: &[[f64; 3]],
) -> Result<PlotFiles> {
    if points.is_empty() {
        return Err(ReportError::data(stem, "no TCP points"));
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(ReportError::data(
            stem,
            format!("TCP point {i} has a non-finite coordinate"),
        ));
    }
    render::render(
        dir,
        stem,
        &TcpFig {
            title,
            frame,
            points,
        },
    )
}

impl Figure for TcpFig<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = render::title(root, self.title)?;
        let (strip, panels) = body.split_vertically(34);
        let items = vec![
            ("TCP path".to_string(), Swatch::Line(PATH, false)),
            ("start".to_string(), Swatch::Dot(START)),
            ("end".to_string(), Swatch::Triangle(END)),
        ];
        let lw = render::legend_row_width(&strip, &items)?;
        let (sw, _) = strip.dim_in_pixel();
        render::legend_row(&strip, (((sw as i32) - lw) / 2, 14), &items)?;
        let halves = panels.split_evenly((1, 2));
        self.projection(&halves[0], 1, "top view (XY)")?;
        self.projection(&halves[1], 2, "side view (XZ)")?;
        Ok(())
    }
}

impl TcpFig<'_> {
    fn axis_label(&self, axis: &str) -> String {
        if self.frame.is_empty() {
            format!("{axis} (m)")
        } else {
            format!("{axis} in {} (m)", self.frame)
        }
    }

    fn projection<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        second: usize,
        caption: &str,
    ) -> DrawResult {
        let pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p[0], p[second])).collect();
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in &pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        // Pad by 8% of the larger span (at least 5 cm) so the markers are not cut off.
        let span = (x1 - x0).max(y1 - y0).max(0.05);
        let p = 0.08 * span;
        let (x0, x1, y0, y1) = (x0 - p, x1 + p, y0 - p, y1 + p);
        let caption_h = 30;
        let (w, h) = area.dim_in_pixel();
        let pw = w.saturating_sub(2 * CHART_MARGIN + render::Y_LABEL_AREA);
        let ph = h.saturating_sub(2 * CHART_MARGIN + X_LABEL_AREA + caption_h);
        let (x0, x1, y0, y1) = render::equal_aspect((x0, x1, y0, y1), pw, ph);
        let mut chart = ChartBuilder::on(area)
            .margin(CHART_MARGIN)
            .caption(caption, style::font(16.0, true))
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(render::Y_LABEL_AREA)
            .build_cartesian_2d(
                render::axis(&format!("{caption}: x axis"), (x0, x1))?,
                render::axis(&format!("{caption}: second axis"), (y0, y1))?,
            )
            .d()?;
        let yl = self.axis_label(if second == 1 { "y" } else { "z" });
        render::mesh(&mut chart, &self.axis_label("x"), &yl, true)
            .draw()
            .d()?;
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                PATH.rgb().stroke_width(2),
            ))
            .d()?;
        let first = pts[0];
        let last = pts[pts.len() - 1];
        chart
            .draw_series(std::iter::once(Circle::new(first, 6, START.rgb().filled())))
            .d()?;
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                last,
                7,
                END.rgb().filled(),
            )))
            .d()?;
        Ok(())
    }
}
