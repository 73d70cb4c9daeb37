//! The `urkin` Python package: urkin's kinematics core and planner on NumPy arrays.
//!
//! Built by maturin (`pip install crates/python`); the Python side is `python/urkin`, with type
//! stubs. Every entry point checks its input and raises a Python exception with the core's
//! message; nothing here panics on bad input. The method is documented in `docs/python.md`.

mod arrays;
mod plan;
mod robot;

use pyo3::prelude::*;
use pyo3::types::PyTuple;
use urkin_kinematics::{Branch, SLOT_COUNT};

/// The branch labels of the eight slots, slot 0 first.
pub(crate) fn branch_labels(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
    PyTuple::new(py, (0..SLOT_COUNT).map(|s| Branch::of_slot(s).label()))
}

/// The preset names, as `Robot.preset` takes them.
#[pyfunction]
fn presets() -> Vec<&'static str> {
    urkin_kinematics::preset_names().collect()
}

#[pymodule]
fn _urkin(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<robot::Robot>()?;
    m.add_class::<robot::IkSolutions>()?;
    m.add_class::<robot::Selection>()?;
    m.add_class::<plan::Plan>()?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add(
        "STATUS_NAMES",
        PyTuple::new(py, robot::STATUSES.iter().map(|s| s.name()))?,
    )?;
    m.add("BRANCH_LABELS", branch_labels(py)?)?;
    m.add(
        "BRANCH_SIGNS",
        PyTuple::new(py, (0..SLOT_COUNT).map(|s| Branch::of_slot(s).signs()))?,
    )?;
    m.add("MARGIN_FAMILIES", ("wrist", "elbow", "shoulder"))?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
