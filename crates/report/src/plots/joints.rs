//! Joint-trajectory panel figure: one sub-plot per joint of a time series against its limits.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{ReportError, Result};
use crate::render::{self, DrawResult, Figure, OrDraw, Swatch};
use crate::style::{self, Labels, PlotFiles, Rgb};

/// One joint's time series with its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSeries {
    /// Sub-plot caption, e.g. `"joint 1 (base)"`.
    pub name: String,
    /// One value per time stamp; NaN breaks the line.
    pub values: Vec<f64>,
    /// `(lower, upper)` limit, drawn as dashed horizontal lines; e.g. `(-v_max, v_max)`.
    pub limits: Option<(f64, f64)>,
}

impl JointSeries {
    /// Builds a joint series with symmetric limits `+-limit` (if given).
    pub fn symmetric(name: impl Into<String>, values: Vec<f64>, limit: Option<f64>) -> Self {
        Self {
            name: name.into(),
            values,
            limits: limit.map(|l| (-l.abs(), l.abs())),
        }
    }
}

const VALUE: Rgb = Rgb(0, 90, 170);
const LIMIT: Rgb = Rgb(200, 30, 30);

struct JointFig<'a> {
    labels: &'a Labels,
    times: &'a [f64],
    joints: &'a [JointSeries],
    any_violation: bool,
}

/// Draws one sub-plot per joint (two columns) of `joints` over `times` into `<dir>/<stem>.png`
/// and `.svg`. `labels.x` is the time axis label (e.g. `"time (s)"`), `labels.y` the quantity
/// with unit (e.g. `"velocity (rad/s)"`), used on every sub-plot. Samples outside their limits
/// are marked with red dots.
///
/// Errors on no joints, more than 12 joints, no samples, a length mismatch, non-finite or
/// decreasing times, or limits that are not finite with lower < upper.
pub fn joint_panels(
    dir: &Path,
    stem: &str,
    labels: &Labels,
    times: &[f64],
    joints: &[JointSeries],
) -> Result<PlotFiles> {
    if joints.is_empty() || joints.len() > 12 {
        return Err(ReportError::data(
            stem,
            format!("need 1 to 12 joints, got {}", joints.len()),
        ));
    }
    if times.is_empty() {
        return Err(ReportError::data(stem, "no time samples"));
    }
    if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) {
        return Err(ReportError::data(
            stem,
            "times must be finite and non-decreasing",
        ));
    }
    let mut any_violation = false;
    for j in joints {
        if j.values.len() != times.len() {
            return Err(ReportError::data(
                stem,
                format!(
                    "{}: {} values for {} time stamps",
                    j.name,
                    j.values.len(),
                    times.len()
                ),
            ));
        }
        if let Some((lo, hi)) = j.limits {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ReportError::data(
                    stem,
                    format!(
                        "{}: limits ({lo}, {hi}) must be finite with lower < upper",
                        j.name
                    ),
                ));
            }
            any_violation |= j.values.iter().any(|&v| v < lo || v > hi);
        }
    }
    render::render(
        dir,
        stem,
        &JointFig {
            labels,
            times,
            joints,
            any_violation,
        },
    )
}

impl Figure for JointFig<'_> {
    fn size(&self) -> (u32, u32) {
        let rows = self.joints.len().div_ceil(2) as u32;
        (1200, render::TITLE_H + 34 + rows * 270)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = render::title(root, &self.labels.title)?;
        let (strip, grid) = body.split_vertically(34);
        let mut items = vec![
            ("value".to_string(), Swatch::Line(VALUE, false)),
            ("limit".to_string(), Swatch::Line(LIMIT, true)),
        ];
        if self.any_violation {
            items.push(("outside limit".to_string(), Swatch::Dot(LIMIT)));
        }
        let lw = render::legend_row_width(&strip, &items)?;
        let (sw, _) = strip.dim_in_pixel();
        render::legend_row(&strip, (((sw as i32) - lw) / 2, 14), &items)?;
        let rows = self.joints.len().div_ceil(2);
        let cells = grid.split_evenly((rows, 2));
        for (j, cell) in self.joints.iter().zip(cells.iter()) {
            self.draw_joint(cell, j)?;
        }
        Ok(())
    }
}

impl JointFig<'_> {
    fn draw_joint<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        j: &JointSeries,
    ) -> DrawResult {
        let t0 = self.times[0];
        let t1 = self.times[self.times.len() - 1];
        let (t0, t1) = if t1 > t0 {
            (t0, t1)
        } else {
            (t0 - 0.5, t0 + 0.5)
        };
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for &v in j.values.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if let Some((a, b)) = j.limits {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let (lo, hi) = if lo.is_finite() {
            // A (nearly) constant joint gets a span of 1 % of its magnitude (at least 0.01), so
            // the ticks do not all print the same rounded number.
            let min_span = 0.01 * lo.abs().max(hi.abs()).max(1.0);
            let (lo, hi) = if hi - lo < min_span {
                let mid = 0.5 * (lo + hi);
                (mid - 0.5 * min_span, mid + 0.5 * min_span)
            } else {
                (lo, hi)
            };
            render::pad(lo, hi, 0.08)
        } else {
            (-1.0, 1.0)
        };
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .margin_right(22)
            .caption(j.name.as_str(), style::font(16.0, true))
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(
                render::axis("time axis", (t0, t1))?,
                render::axis(&format!("value axis of {}", j.name), (lo, hi))?,
            )
            .d()?;
        chart
            .configure_mesh()
            .x_label_formatter(&|v| style::fmt_num(*v))
            .y_label_formatter(&|v| style::fmt_num(*v))
            .x_desc(self.labels.x.as_str())
            .y_desc(self.labels.y.as_str())
            .x_labels(8)
            .y_labels(6)
            .label_style(style::font(13.0, false))
            .axis_desc_style(style::font(14.0, false))
            .axis_style(style::AXIS_GREY)
            .light_line_style(style::GRID_GREY.mix(0.4))
            .bold_line_style(style::GRID_GREY)
            .draw()
            .d()?;
        if let Some((a, b)) = j.limits {
            for l in [a, b] {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(t0, l), (t1, l)],
                        8,
                        6,
                        LIMIT.rgb().stroke_width(2),
                    ))
                    .d()?;
            }
        }
        let mut seg = Vec::new();
        let mut segs = Vec::new();
        for (&t, &v) in self.times.iter().zip(&j.values) {
            if v.is_finite() {
                seg.push((t, v));
            } else if !seg.is_empty() {
                segs.push(std::mem::take(&mut seg));
            }
        }
        segs.push(seg);
        for s in segs.into_iter().filter(|s| !s.is_empty()) {
            chart
                .draw_series(LineSeries::new(s, VALUE.rgb().stroke_width(2)))
                .d()?;
        }
        if let Some((a, b)) = j.limits {
            chart
                .draw_series(
                    self.times
                        .iter()
                        .zip(&j.values)
                        .filter(|&(_, &v)| v < a || v > b)
                        .map(|(&t, &v)| Circle::new((t, v.clamp(lo, hi)), 3, LIMIT.rgb().filled())),
                )
                .d()?;
        }
        Ok(())
    }
}
