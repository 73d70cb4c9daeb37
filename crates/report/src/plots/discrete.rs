//! Discrete (categorical) heatmap: e.g. the number of valid IK solutions, or agreement of two
//! algorithms.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::map::{self, Cells, MAP_SIZE, Missing};
use crate::error::{ReportError, Result};
use crate::grid::Grid2;
use crate::render::{self, DrawResult, Figure, Swatch};
use crate::style::{Labels, PlotFiles, Rgb};

/// One category of a [`discrete_heatmap`]: its legend text and colour.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Category {
    /// Legend text, e.g. `"8 solutions"` or `"unreachable"`.
    pub label: String,
    /// Fill colour.
    pub colour: Rgb,
}

impl Category {
    /// A category with an explicit colour.
    pub fn new(label: impl Into<String>, colour: Rgb) -> Self {
        Self {
            label: label.into(),
            colour,
        }
    }

    /// Categories for these labels coloured with [`Rgb::categorical`] in order.
    pub fn palette<S: Into<String>>(labels: impl IntoIterator<Item = S>) -> Vec<Self> {
        labels
            .into_iter()
            .enumerate()
            .map(|(i, l)| Self::new(l, Rgb::categorical(i)))
            .collect()
    }
}

struct DiscreteFig<'a> {
    labels: &'a Labels,
    categories: &'a [Category],
    legend_title: &'a str,
    cells: Cells,
    missing: Missing,
}

/// Draws `grid` (each cell an index into `categories`, `None` = no data, drawn white) into
/// `<dir>/<stem>.png` and `.svg`, with a categorical legend headed `legend_title` (may be empty).
/// Give unreachable cells their own category coloured [`Rgb::UNREACHABLE`].
pub fn discrete_heatmap(
    dir: &Path,
    stem: &str,
    labels: &Labels,
    grid: &Grid2<Option<usize>>,
    categories: &[Category],
    legend_title: &str,
    equal_aspect: bool,
) -> Result<PlotFiles> {
    let geom = grid.validate(stem)?;
    if categories.is_empty() {
        return Err(ReportError::data(stem, "no categories given"));
    }
    let mut missing = Missing::default();
    let mut colours = Vec::with_capacity(grid.values.len());
    for v in &grid.values {
        colours.push(Some(match *v {
            None => missing.no_data(),
            Some(i) => {
                categories
                    .get(i)
                    .ok_or_else(|| {
                        ReportError::data(
                            stem,
                            format!(
                                "cell category {i} out of range ({} categories)",
                                categories.len()
                            ),
                        )
                    })?
                    .colour
            }
        }));
    }
    render::render(
        dir,
        stem,
        &DiscreteFig {
            labels,
            categories,
            legend_title,
            cells: Cells {
                geom,
                colours,
                marks: Vec::new(),
                equal_aspect,
            },
            missing,
        },
    )
}

impl Figure for DiscreteFig<'_> {
    fn size(&self) -> (u32, u32) {
        MAP_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        let mut items: Vec<(String, Swatch)> = self
            .categories
            .iter()
            .map(|c| (c.label.clone(), Swatch::Fill(c.colour)))
            .collect();
        // Unreachable cells are one of the caller's categories here, never noted as missing.
        items.extend(self.missing.legend("", "no data"));
        let mut texts: Vec<&str> = items.iter().map(|(t, _)| t.as_str()).collect();
        texts.push(self.legend_title);
        let side = map::draw_map(root, self.labels, &self.cells, &texts, 170)?;
        let heading = (!self.legend_title.is_empty()).then_some(self.legend_title);
        render::legend(&side, (10, 24), heading, &items)?;
        Ok(())
    }
}
