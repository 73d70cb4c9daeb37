//! Grouped histogram: several named samples (e.g. one per IK selection strategy) counted over
//! shared bins and drawn side by side in each bin.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::error::{ReportError, Result};
use crate::render::{self, CHART_MARGIN, DrawResult, Figure, OrDraw, Swatch, X_LABEL_AREA};
use crate::style::{self, Labels, PlotFiles, Rgb};

/// A named sample of values (e.g. the joint jump sizes of one strategy, in rad).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Legend text.
    pub name: String,
    /// The values; NaN and values outside the bins are counted as "outside".
    pub values: Vec<f64>,
}

impl Sample {
    /// Builds a sample.
    pub fn new(name: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            values,
        }
    }
}

/// Options of [`grouped_histogram`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HistogramOptions {
    /// Logarithmic count axis (empty bins are then not drawn).
    pub log_y: bool,
}

/// `n` equal-width bins from `lo` to `hi`: the `n + 1` edges.
pub fn uniform_bins(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let n = n.max(1);
    (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect()
}

/// Counts `values` into the bins given by `edges` (left-closed, the last bin closed on both
/// sides). Returns the counts per bin and the number of values outside (or NaN).
///
/// `edges` must be strictly increasing; with fewer than two edges everything is outside.
pub fn histogram_counts(edges: &[f64], values: &[f64]) -> (Vec<u64>, u64) {
    let nb = edges.len().saturating_sub(1);
    let mut counts = vec![0u64; nb];
    let mut outside = 0;
    for &v in values {
        if nb == 0 || !(v >= edges[0] && v <= edges[nb]) {
            outside += 1;
            continue;
        }
        // First edge greater than v, minus one; v == last edge goes into the last bin.
        let k = edges
            .partition_point(|&e| e <= v)
            .saturating_sub(1)
            .min(nb - 1);
        counts[k] += 1;
    }
    (counts, outside)
}

struct HistFig<'a> {
    labels: &'a Labels,
    edges: &'a [f64],
    counts: Vec<Vec<u64>>,
    names: Vec<String>,
    log_y: bool,
}

/// Counts every sample over the shared `edges` and draws the grouped histogram into
/// `<dir>/<stem>.png` and `.svg`. The legend gives each sample's size (and how many values fell
/// outside the bins).
///
/// Errors if there is no sample or the edges are not at least two finite, strictly increasing
/// values. All-empty samples are allowed (an empty histogram).
pub fn grouped_histogram(
    dir: &Path,
    stem: &str,
    labels: &Labels,
    edges: &[f64],
    samples: &[Sample],
    opts: &HistogramOptions,
) -> Result<PlotFiles> {
    if samples.is_empty() {
        return Err(ReportError::data(stem, "no samples given"));
    }
    if edges.len() < 2
        || edges.iter().any(|e| !e.is_finite())
        || edges.windows(2).any(|w| w[1] <= w[0])
    {
        return Err(ReportError::data(
            stem,
            "bin edges must be at least two finite, strictly increasing values",
        ));
    }
    // Finite edges can still span more than an axis can take (plotters would never return).
    render::check_axis("bin edges", (edges[0], edges[edges.len() - 1]))
        .map_err(|r| ReportError::data(stem, r))?;
    let mut counts = Vec::new();
    let mut names = Vec::new();
    for s in samples {
        let (c, outside) = histogram_counts(edges, &s.values);
        names.push(if outside > 0 {
            format!("{} (n = {}, {} outside)", s.name, s.values.len(), outside)
        } else {
            format!("{} (n = {})", s.name, s.values.len())
        });
        counts.push(c);
    }
    render::render(
        dir,
        stem,
        &HistFig {
            labels,
            edges,
            counts,
            names,
            log_y: opts.log_y,
        },
    )
}

impl Figure for HistFig<'_> {
    fn size(&self) -> (u32, u32) {
        (960, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = render::title(root, &self.labels.title)?;
        let texts: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let side_w = render::side_width(root, &texts, 150)?;
        let (w, _) = body.dim_in_pixel();
        let (plot, side) = body.split_horizontally(w - side_w);
        let max = self.counts.iter().flatten().copied().max().unwrap_or(0) as f64;
        if self.log_y {
            let yc: LogCoord<f64> = (0.5..(max * 1.8).max(2.0)).log_scale().into();
            self.draw_on(&plot, yc, 0.5)?;
        } else {
            let yc: RangedCoordf64 = (0.0..(max * 1.08).max(1.0)).into();
            self.draw_on(&plot, yc, 0.0)?;
        }
        let items: Vec<_> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), Swatch::Fill(Rgb::categorical(i))))
            .collect();
        render::legend(&side, (10, CHART_MARGIN as i32 + 8), None, &items)?;
        Ok(())
    }
}

impl HistFig<'_> {
    fn draw_on<DB: DrawingBackend, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        yc: Y,
        base: f64,
    ) -> DrawResult
    where
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let e = self.edges;
        let xc: RangedCoordf64 = render::axis("x axis", (e[0], e[e.len() - 1]))?.into();
        let mut chart = ChartBuilder::on(area)
            .margin(CHART_MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(render::Y_LABEL_AREA)
            .build_cartesian_2d(xc, yc)
            .d()?;
        render::mesh(&mut chart, &self.labels.x, &self.labels.y, true)
            .disable_x_mesh()
            .draw()
            .d()?;
        let k = self.counts.len() as f64;
        for (si, counts) in self.counts.iter().enumerate() {
            let c = Rgb::categorical(si).rgb();
            let bars = counts.iter().enumerate().filter_map(|(b, &n)| {
                if n == 0 {
                    return None;
                }
                let (l, r) = (e[b], e[b + 1]);
                let sub = (r - l) * 0.84 / k;
                let x0 = l + (r - l) * 0.08 + sub * si as f64;
                Some([(x0, base), (x0 + sub, n as f64)])
            });
            chart
                .draw_series(bars.clone().map(|r| Rectangle::new(r, c.filled())))
                .d()?;
            chart
                .draw_series(bars.map(|r| Rectangle::new(r, style::AXIS_GREY.stroke_width(1))))
                .d()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_respect_edges() {
        let e = [0.0, 1.0, 2.0];
        let (c, out) = histogram_counts(&e, &[0.0, 0.5, 1.0, 2.0, 2.5, -1.0, f64::NAN]);
        assert_eq!(c, vec![2, 2]);
        assert_eq!(out, 3);
        assert_eq!(uniform_bins(0.0, 1.0, 4), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    }
}
