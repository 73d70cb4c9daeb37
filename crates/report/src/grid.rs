//! [`Grid2`]: values on a rectangular grid of cell centres (a slice through the workspace).

use crate::error::{ReportError, Result};

/// One value per cell of a rectangular grid, e.g. a horizontal or vertical slice of the
/// workspace.
///
/// `xs` and `ys` are the cell centres (metres for workspace slices), each strictly increasing
/// and finite, at least two per axis; the spacing may be non-uniform (cell edges sit half-way
/// between centres). `values` is row-major: the value at `(xs[i], ys[j])` is
/// `values[j * xs.len() + i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid2<T> {
    /// Cell centres along the horizontal axis, strictly increasing.
    pub xs: Vec<f64>,
    /// Cell centres along the vertical axis, strictly increasing.
    pub ys: Vec<f64>,
    /// `xs.len() * ys.len()` values, row-major (x varies fastest).
    pub values: Vec<T>,
}

impl<T> Grid2<T> {
    /// Builds a grid by evaluating `f(x, y)` at every cell centre.
    pub fn from_fn(xs: Vec<f64>, ys: Vec<f64>, mut f: impl FnMut(f64, f64) -> T) -> Self {
        let mut values = Vec::with_capacity(xs.len() * ys.len());
        for &y in &ys {
            for &x in &xs {
                values.push(f(x, y));
            }
        }
        Self { xs, ys, values }
    }

    /// The value at column `i` (x) and row `j` (y).
    pub fn get(&self, i: usize, j: usize) -> Option<&T> {
        if i < self.xs.len() && j < self.ys.len() {
            self.values.get(j * self.xs.len() + i)
        } else {
            None
        }
    }

    /// Whether the grid can be drawn: the check every plot of it makes first, for callers that
    /// want to refuse a grid before computing its values. `plot` names the plot in the error.
    pub fn check(&self, plot: &str) -> Result<()> {
        self.validate(plot).map(|_| ())
    }

    /// Checks the shape; `plot` names the plot in the error.
    pub(crate) fn validate(&self, plot: &str) -> Result<CellGeometry> {
        let xe = edges(&self.xs).map_err(|r| ReportError::data(plot, format!("x centres: {r}")))?;
        let ye = edges(&self.ys).map_err(|r| ReportError::data(plot, format!("y centres: {r}")))?;
        // Finite centres can still give edges (or a span) too large to draw as an axis.
        for (what, e) in [("x", &xe), ("y", &ye)] {
            crate::render::check_axis(&format!("{what} cell edges"), (e[0], e[e.len() - 1]))
                .map_err(|r| ReportError::data(plot, r))?;
        }
        let n = self.xs.len() * self.ys.len();
        if self.values.len() != n {
            return Err(ReportError::data(
                plot,
                format!(
                    "grid has {} values, expected {} x {} = {n}",
                    self.values.len(),
                    self.xs.len(),
                    self.ys.len()
                ),
            ));
        }
        Ok(CellGeometry { xe, ye })
    }
}

/// Cell edges of a validated grid.
#[derive(Debug, Clone)]
pub(crate) struct CellGeometry {
    /// `xs.len() + 1` edges.
    pub xe: Vec<f64>,
    /// `ys.len() + 1` edges.
    pub ye: Vec<f64>,
}

impl CellGeometry {
    /// The data extent `(x0, x1, y0, y1)`.
    pub fn extent(&self) -> (f64, f64, f64, f64) {
        (
            self.xe[0],
            self.xe[self.xe.len() - 1],
            self.ye[0],
            self.ye[self.ye.len() - 1],
        )
    }
}

/// Cell edges from centres: half-way between neighbours, half a spacing beyond the ends.
fn edges(c: &[f64]) -> std::result::Result<Vec<f64>, String> {
    if c.len() < 2 {
        return Err(format!("need at least 2 cell centres, got {}", c.len()));
    }
    if let Some(v) = c.iter().find(|v| !v.is_finite()) {
        return Err(format!("non-finite centre {v}"));
    }
    if let Some(w) = c.windows(2).find(|w| w[1] <= w[0]) {
        return Err(format!(
            "centres must be strictly increasing ({} then {})",
            w[0], w[1]
        ));
    }
    let n = c.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_midpoints() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]).unwrap(), vec![-0.5, 0.5, 2.0, 4.0]);
        assert!(edges(&[0.0]).is_err());
        assert!(edges(&[0.0, 0.0]).is_err());
        assert!(edges(&[0.0, f64::NAN]).is_err());
    }

    #[test]
    fn shape_is_checked() {
        let g = Grid2 {
            xs: vec![0.0, 1.0],
            ys: vec![0.0, 1.0],
            values: vec![1.0; 3],
        };
        assert!(g.validate("t").is_err());
        let g = Grid2::from_fn(vec![0.0, 1.0], vec![0.0, 1.0, 2.0], |x, y| x + 10.0 * y);
        assert_eq!(g.get(1, 2), Some(&21.0));
        assert!(g.validate("t").is_ok());
    }
}
