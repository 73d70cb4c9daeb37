//! Scalar heatmap with a continuous colour bar (e.g. log10 |det J|).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::map::{self, MAP_SIZE};
use crate::error::Result;
use crate::grid::{CellGeometry, Grid2};
use crate::render::{self, DrawResult, Figure, Swatch};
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
    geom: CellGeometry,
    colours: Vec<Option<Rgb>>,
    range: (f64, f64),
    has_unreachable: bool,
    has_no_data: bool,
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
    let range = match opts.range {
        Some(r) => map::check_range(stem, r)?,
        None => match map::finite_range(grid.values.iter().filter_map(|v| *v)) {
            Some((lo, hi)) if hi > lo => (lo, hi),
            Some((lo, _)) => (lo - 0.5, lo + 0.5),
            None => (0.0, 1.0),
        },
    };
    let (mut has_unreachable, mut has_no_data) = (false, false);
    let colours = grid
        .values
        .iter()
        .map(|v| {
            Some(match v {
                None => {
                    has_unreachable = true;
                    Rgb::UNREACHABLE
                }
                Some(x) if x.is_nan() => {
                    has_no_data = true;
                    Rgb::NO_DATA
                }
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
            geom,
            colours,
            range,
            has_unreachable,
            has_no_data,
        },
    )
}

impl Figure for HeatFig<'_> {
    fn size(&self) -> (u32, u32) {
        MAP_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = render::title(root, &self.labels.title)?;
        let mut items = Vec::new();
        if self.has_unreachable {
            items.push((
                self.opts.unreachable_label.clone(),
                Swatch::Fill(Rgb::UNREACHABLE),
            ));
        }
        if self.has_no_data {
            items.push((self.opts.no_data_label.clone(), Swatch::Fill(Rgb::NO_DATA)));
        }
        let texts: Vec<&str> = items.iter().map(|(t, _)| t.as_str()).collect();
        let side_w = render::side_width(root, &texts, 150)?;
        let (plot, side) = map::split_side(&body, side_w);
        map::draw_cells(
            &plot,
            &self.geom,
            self.labels,
            &self.colours,
            self.opts.equal_aspect,
            &[],
        )?;
        let (_, h) = side.dim_in_pixel();
        let legend_h = if items.is_empty() {
            0
        } else {
            24 * items.len() as i32 + 16
        };
        let bar_bottom = (h as i32 - legend_h - 30).max(120);
        let viridis: &dyn Fn(f64) -> Rgb = &Rgb::viridis;
        render::colour_bar(
            &side,
            14,
            bar_bottom,
            self.range,
            &self.opts.colorbar_label,
            &[("", viridis)],
        )?;
        if !items.is_empty() {
            render::legend(&side, (10, bar_bottom + 20), None, &items)?;
        }
        Ok(())
    }
}
