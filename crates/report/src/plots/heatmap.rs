//! Scalar heatmap with a continuous colour bar (e.g. log10 |det J|).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::map::{self, Cells, MAP_SIZE, Missing};
use crate::error::Result;
use crate::grid::Grid2;
use crate::render::{self, DrawResult, Figure};
use crate::style::{Labels, PlotFiles, Rgb};

/// Options of [`scalar_heatmap`].
#[derive(Debug, Clone, PartialEq)]
pub struct HeatmapOptions {
    /// Colour bar label with unit, e.g. `"log10 |det J| (m^3)"`.
    pub colorbar_label: String,
    /// Colour range; `None` = the finite data range. Values outside (and infinities) clamp.
    pub range: Option<(f64, f64)>,
    /// One metre is the same length on both axes (default `true`).
    pub equal_aspect: bool,
    /// Legend text of unreachable cells (default `"unreachable"`).
    pub unreachable_label: String,
    /// Legend text of "no data" cells (default `"no data"`), e.g. `"no valid solution"`.
    pub no_data_label: String,
}

impl Default for HeatmapOptions {
    fn default() -> Self {
        Self {
            colorbar_label: "value".to_string(),
            range: None,
            equal_aspect: true,
            unreachable_label: "unreachable".to_string(),
            no_data_label: "no data".to_string(),
        }
    }
}

struct HeatFig<'a> {
    labels: &'a Labels,
    opts: &'a HeatmapOptions,
    cells: Cells,
    range: (f64, f64),
    missing: Missing,
}

/// Draws a viridis heatmap of `grid` into `<dir>/<stem>.png` and `.svg`: `None` cells are
/// unreachable (grey), NaN cells "no data" (white), `+-inf` clamp to the ends of the scale.
pub fn scalar_heatmap(
    dir: &Path,
    stem: &str,
    labels: &Labels,
    grid: &Grid2<Option<f64>>,
    opts: &HeatmapOptions,
) -> Result<PlotFiles> {
    let geom = grid.validate(stem)?;
    let range = map::colour_range(
        stem,
        opts.range,
        grid.values.iter().filter_map(|v| *v),
        (0.0, 1.0),
    )?;
    let mut missing = Missing::default();
    let colours = grid
        .values
        .iter()
        .map(|v| {
            Some(match v {
                None => missing.unreachable(),
                Some(x) if x.is_nan() => missing.no_data(),
                Some(x) => Rgb::viridis(map::normalise(*x, range)),
            })
        })
        .collect();
    render::render(
        dir,
        stem,
        &HeatFig {
            labels,
            opts,
            cells: Cells {
                geom,
                colours,
                marks: Vec::new(),
                equal_aspect: opts.equal_aspect,
            },
            range,
            missing,
        },
    )
}

impl Figure for HeatFig<'_> {
    fn size(&self) -> (u32, u32) {
        MAP_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let items = self
            .missing
            .legend(&self.opts.unreachable_label, &self.opts.no_data_label);
        let texts: Vec<&str> = items.iter().map(|(t, _)| t.as_str()).collect();
        let side = map::draw_map(root, self.labels, &self.cells, &texts, 150)?;
        let viridis: &dyn Fn(f64) -> Rgb = &Rgb::viridis;
        map::bar_and_legend(
            &side,
            self.range,
            &self.opts.colorbar_label,
            &[("", viridis)],
            None,
            &items,
        )
    }
}
