//! Singularity family map: hue by nearest singularity family, lightness by log10 of the margin.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::map::{self, Cells, MAP_SIZE, Missing};
use crate::error::{ReportError, Result};
use crate::grid::Grid2;
use crate::render::{self, DrawResult, Figure, Swatch};
use crate::style::{Labels, PlotFiles, Rgb};

/// The three singularity families of a UR/TM-type arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// Wrist singularity (axes 4 and 6 aligned).
    Wrist,
    /// Elbow singularity (arm stretched or folded).
    Elbow,
    /// Shoulder singularity (wrist centre over the base axis).
    Shoulder,
}

impl Family {
    /// All families, in legend order.
    pub const ALL: [Family; 3] = [Family::Wrist, Family::Elbow, Family::Shoulder];

    /// Human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            Family::Wrist => "wrist",
            Family::Elbow => "elbow",
            Family::Shoulder => "shoulder",
        }
    }

    fn hue(self) -> f64 {
        match self {
            Family::Wrist => 0.60,
            Family::Elbow => 0.05,
            Family::Shoulder => 0.36,
        }
    }

    /// The colour of a cell of this family at normalised log-margin `t` (0 = most singular,
    /// dark and saturated; 1 = farthest, light).
    pub fn colour(self, t: f64) -> Rgb {
        let t = t.clamp(0.0, 1.0);
        Rgb::from_hsl(self.hue(), 0.95 - 0.35 * t, 0.20 + 0.58 * t)
    }
}

/// One cell of a family map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FamilyCell {
    /// No IK solution at this point (drawn grey).
    Unreachable,
    /// Reachable: the nearest singularity family and the (non-negative) margin to it. A NaN
    /// margin is drawn as a "no data" cell.
    Reachable {
        /// Nearest family.
        family: Family,
        /// Distance to that singularity, in the caller's unit (see the colour bar label).
        margin: f64,
    },
}

/// Options of [`family_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct FamilyMapOptions {
    /// Colour bar label, e.g. `"log10 margin (rad)"`.
    pub colorbar_label: String,
    /// log10-margin range of the colour scale; `None` = from the data. Margins outside clamp.
    pub log10_range: Option<(f64, f64)>,
    /// Mark cells whose margin is at most this (exact or near singularity) with a cross.
    pub near_singular: Option<f64>,
    /// One metre is the same length on both axes (default `true`).
    pub equal_aspect: bool,
    /// Legend text of unreachable cells (default `"unreachable"`).
    pub unreachable_label: String,
    /// Legend text of "no data" cells (default `"no data"`), e.g. `"no valid solution"`.
    pub no_data_label: String,
}

impl Default for FamilyMapOptions {
    fn default() -> Self {
        Self {
            colorbar_label: "log10 margin".to_string(),
            log10_range: None,
            near_singular: None,
            equal_aspect: true,
            unreachable_label: "unreachable".to_string(),
            no_data_label: "no data".to_string(),
        }
    }
}

struct FamilyFig<'a> {
    labels: &'a Labels,
    cells: Cells,
    range: (f64, f64),
    opts: &'a FamilyMapOptions,
    missing: Missing,
}

/// Draws a singularity family map of `grid` into `<dir>/<stem>.png` and `.svg`.
///
/// Hue tells the nearest family apart (wrist blue, elbow orange-red, shoulder green); lightness
/// follows log10(margin), dark = near-singular; unreachable cells are grey, NaN margins white. The
/// side panel holds a three-column colour bar (one per family) and the legend. Zero (or negative)
/// margins clamp to the low end of the scale.
pub fn family_map(
    dir: &Path,
    stem: &str,
    labels: &Labels,
    grid: &Grid2<FamilyCell>,
    opts: &FamilyMapOptions,
) -> Result<PlotFiles> {
    let geom = grid.validate(stem)?;
    let logs = grid.values.iter().filter_map(|c| match c {
        FamilyCell::Reachable { margin, .. } if *margin > 0.0 => Some(margin.log10()),
        _ => None,
    });
    let range = map::colour_range(stem, opts.log10_range, logs, (-3.0, 0.0))?;
    if let Some(th) = opts.near_singular
        && !(th.is_finite() && th >= 0.0)
    {
        return Err(ReportError::data(
            stem,
            format!("near-singular threshold must be finite and >= 0, got {th}"),
        ));
    }
    let nx = grid.xs.len();
    let mut colours = Vec::with_capacity(grid.values.len());
    let mut marks = Vec::new();
    let mut missing = Missing::default();
    for (k, cell) in grid.values.iter().enumerate() {
        colours.push(Some(match *cell {
            FamilyCell::Unreachable => missing.unreachable(),
            FamilyCell::Reachable { margin, .. } if margin.is_nan() => missing.no_data(),
            FamilyCell::Reachable { family, margin } => {
                if opts.near_singular.is_some_and(|th| margin <= th) {
                    marks.push((grid.xs[k % nx], grid.ys[k / nx]));
                }
                let l = if margin > 0.0 {
                    margin.log10()
                } else {
                    f64::NEG_INFINITY
                };
                family.colour(map::normalise(l, range))
            }
        }));
    }
    render::render(
        dir,
        stem,
        &FamilyFig {
            labels,
            cells: Cells {
                geom,
                colours,
                marks,
                equal_aspect: opts.equal_aspect,
            },
            range,
            opts,
            missing,
        },
    )
}

impl Figure for FamilyFig<'_> {
    fn size(&self) -> (u32, u32) {
        MAP_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let mut items: Vec<(String, Swatch)> = Family::ALL
            .iter()
            .map(|f| (f.name().to_string(), Swatch::Fill(f.colour(0.45))))
            .collect();
        items.extend(
            self.missing
                .legend(&self.opts.unreachable_label, &self.opts.no_data_label),
        );
        if let Some(th) = self.opts.near_singular {
            items.push((
                format!("margin <= {}", crate::style::fmt_num(th)),
                Swatch::Cross(Rgb(0, 0, 0)),
            ));
        }
        let texts: Vec<&str> = items.iter().map(|(t, _)| t.as_str()).collect();
        let side = map::draw_map(root, self.labels, &self.cells, &texts, 190)?;
        let columns: [(&str, &dyn Fn(f64) -> Rgb); 3] = [
            ("W", &|t| Family::Wrist.colour(t)),
            ("E", &|t| Family::Elbow.colour(t)),
            ("S", &|t| Family::Shoulder.colour(t)),
        ];
        map::bar_and_legend(
            &side,
            self.range,
            &self.opts.colorbar_label,
            &columns,
            Some("nearest family"),
            &items,
        )
    }
}
