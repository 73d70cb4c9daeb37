//! Line chart of several named `(x, y)` series, optional log-x axis and markers (e.g. agreement
//! rate against distance to singularity, one series per family).

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::error::{ReportError, Result};
use crate::render::{self, CHART_MARGIN, DrawResult, Figure, OrDraw, Swatch, X_LABEL_AREA};
use crate::style::{self, Labels, PlotFiles, Rgb};

/// A named series of `(x, y)` points, drawn in order. Non-finite points break the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// Builds a series.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
        }
    }
}

/// Options of [`line_chart`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineChartOptions {
    /// Logarithmic x axis; points with `x <= 0` are then left out.
    pub log_x: bool,
    /// Draw a circle at every point.
    pub markers: bool,
    /// Fixed y range (e.g. `(0.0, 1.05)` for rates); `None` = the data range, padded.
    pub y_range: Option<(f64, f64)>,
}

struct LineFig<'a> {
    labels: &'a Labels,
    opts: &'a LineChartOptions,
    segments: Vec<Vec<Vec<(f64, f64)>>>,
    names: Vec<&'a str>,
    x: (f64, f64),
    y: (f64, f64),
}

/// Draws the series into `<dir>/<stem>.png` and `.svg`, legend in a side panel.
///
/// Errors if there is no series or no drawable point.
pub fn line_chart(
    dir: &Path,
    stem: &str,
    labels: &Labels,
    series: &[Series],
    opts: &LineChartOptions,
) -> Result<PlotFiles> {
    if series.is_empty() {
        return Err(ReportError::data(stem, "no series given"));
    }
    let ok = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && (!opts.log_x || x > 0.0);
    let mut segments = Vec::new();
    type Span = Option<(f64, f64)>;
    let (mut xr, mut yr): (Span, Span) = (None, None);
    let grow =
        |r: Option<(f64, f64)>, v: f64| Some(r.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
    for s in series {
        let mut segs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for p in &s.points {
            if ok(p) {
                xr = grow(xr, p.0);
                yr = grow(yr, p.1);
                segs.last_mut().expect("non-empty").push(*p);
            } else if !segs.last().expect("non-empty").is_empty() {
                segs.push(Vec::new());
            }
        }
        segs.retain(|s| !s.is_empty());
        segments.push(segs);
    }
    let (Some(xr), Some(yr)) = (xr, yr) else {
        return Err(ReportError::data(
            stem,
            if opts.log_x {
                "no finite point with x > 0 to draw on a log axis"
            } else {
                "no finite point to draw"
            },
        ));
    };
    let x = if opts.log_x {
        if xr.1 > xr.0 {
            (xr.0 / 1.2, xr.1 * 1.2)
        } else {
            (xr.0 / 10.0, xr.0 * 10.0)
        }
    } else {
        render::pad(xr.0, xr.1, 0.03)
    };
    let y = match opts.y_range {
        Some(r) => super::map::check_range(stem, r)?,
        None => render::pad(yr.0, yr.1, 0.05),
    };
    // Finite points can still span more than an axis can take (e.g. +-1e300, or padded to
    // infinity); plotters would never return from such an axis.
    let x = render::check_axis("x axis", x).map_err(|r| ReportError::data(stem, r))?;
    let y = render::check_axis("y axis", y).map_err(|r| ReportError::data(stem, r))?;
    render::render(
        dir,
        stem,
        &LineFig {
            labels,
            opts,
            segments,
            names: series.iter().map(|s| s.name.as_str()).collect(),
            x,
            y,
        },
    )
}

impl Figure for LineFig<'_> {
    fn size(&self) -> (u32, u32) {
        (960, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = render::title(root, &self.labels.title)?;
        let side_w = render::side_width(root, &self.names, 150)?;
        let (w, _) = body.dim_in_pixel();
        let (plot, side) = body.split_horizontally(w - side_w);
        if self.opts.log_x {
            let xc: LogCoord<f64> = render::axis("x axis", self.x)?.log_scale().into();
            self.draw_on(&plot, xc, render::axis("y axis", self.y)?)?;
        } else {
            let xc: RangedCoordf64 = render::axis("x axis", self.x)?.into();
            self.draw_on(&plot, xc, render::axis("y axis", self.y)?)?;
        }
        let swatch = |i| {
            if self.opts.markers {
                Swatch::LineMarker(Rgb::categorical(i))
            } else {
                Swatch::Line(Rgb::categorical(i), false)
            }
        };
        let items: Vec<_> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.to_string(), swatch(i)))
            .collect();
        render::legend(&side, (10, CHART_MARGIN as i32 + 8), None, &items)?;
        Ok(())
    }
}

/// On a log axis only ticks with mantissa 1, 2 or 5 are labelled (the others would overlap).
fn log_label(v: f64) -> bool {
    if !(v.is_finite() && v > 0.0) {
        return false;
    }
    let m = v / 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|k| (m - k).abs() < 1e-6 * k)
}

impl LineFig<'_> {
    fn draw_on<DB: DrawingBackend, X>(
        &self,
        area: &DrawingArea<DB, Shift>,
        xc: X,
        y: Range<f64>,
    ) -> DrawResult
    where
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(area)
            .margin(CHART_MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(render::Y_LABEL_AREA)
            .build_cartesian_2d(xc, y)
            .d()?;
        let log_x = self.opts.log_x;
        render::mesh(&mut chart, &self.labels.x, &self.labels.y, true)
            .x_label_formatter(&|v| {
                if log_x && !log_label(*v) {
                    String::new()
                } else {
                    style::fmt_num(*v)
                }
            })
            .draw()
            .d()?;
        for (i, segs) in self.segments.iter().enumerate() {
            let c = Rgb::categorical(i).rgb();
            for seg in segs {
                chart
                    .draw_series(LineSeries::new(seg.iter().copied(), c.stroke_width(2)))
                    .d()?;
                if self.opts.markers {
                    chart
                        .draw_series(seg.iter().map(|&p| Circle::new(p, 4, c.filled())))
                        .d()?;
                }
            }
        }
        Ok(())
    }
}
