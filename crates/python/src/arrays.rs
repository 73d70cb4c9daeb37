//! NumPy arrays in and out: shape checks, conversion to float64, and running a computation over
//! the leading dimensions with the GIL released.

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{Element, IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

/// Batches of at least this many items are split across rayon's threads; smaller ones run on the
/// calling thread, where starting the pool would cost more than it saves.
pub const PARALLEL_MIN: usize = 2048;

/// Items per parallel task: large enough for the batched IK's SIMD lanes and to amortise the
/// task, small enough to balance two to dozens of cores.
pub const CHUNK: usize = 1024;

/// An input array read into row-major float64 values, with the leading shape kept for the output.
pub struct Rows {
    /// The dimensions before the trailing item shape.
    pub leading: Vec<usize>,
    /// All values, row-major: `count() * item_len` of them.
    pub values: Vec<f64>,
    /// Values per item (16 for a 4x4 pose, 6 for a joint vector).
    pub item_len: usize,
}

impl Rows {
    /// Number of items (the product of the leading dimensions; 1 for a single item).
    pub fn count(&self) -> usize {
        self.leading.iter().product()
    }

    /// Item `i`'s values.
    pub fn item(&self, i: usize) -> &[f64] {
        &self.values[i * self.item_len..(i + 1) * self.item_len]
    }
}

/// Reads `obj` as a float64 array whose trailing dimensions are `item_shape`.
///
/// A float64 ndarray is read as it is, through its strides (copied once, so the computation can
/// run without the GIL while Python threads go on). Anything else NumPy turns into a real array
/// (lists, float32, integer dtypes) is converted to float64 first; booleans, complex numbers,
/// strings, objects and ragged lists are refused. Values are not checked here: each computation
/// refuses non-finite ones with the core's message.
pub fn read_rows(obj: &Bound<'_, PyAny>, name: &str, item_shape: &[usize]) -> PyResult<Rows> {
    let array = float64_array(obj, name)?;
    let shape = array.shape().to_vec();
    let k = item_shape.len();
    if shape.len() < k || shape[shape.len() - k..] != *item_shape {
        return Err(PyValueError::new_err(format!(
            "{name} has shape {}; expected (..., {}), {} values per item",
            shape_text(&shape),
            item_shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            item_shape.iter().product::<usize>()
        )));
    }
    let readonly = array.readonly();
    let view = readonly.as_array();
    let values = match view.as_slice() {
        Some(slice) => slice.to_vec(),
        None => view.iter().copied().collect(),
    };
    Ok(Rows {
        leading: shape[..shape.len() - k].to_vec(),
        values,
        item_len: item_shape.iter().product(),
    })
}

fn float64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(array.clone());
    }
    let py = obj.py();
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("asarray", (obj,))
        .map_err(|e| PyValueError::new_err(format!("{name} is not an array of numbers: {e}")))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold real numbers (float or integer dtype), got dtype {}",
            dtype.str()?
        )));
    }
    let converted = array.call_method1("astype", ("float64",))?;
    Ok(converted.cast_into::<PyArrayDyn<f64>>()?)
}

/// `(2, 3)`, `(4,)` or `()`, as NumPy prints shapes.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Why item `index` of a batch was refused.
#[derive(Debug, Clone)]
pub struct Refusal {
    /// Flat index of the item.
    pub index: usize,
    /// The core's message.
    pub message: String,
}

/// The refusal as a `ValueError` naming the item by its index in the leading dimensions (no
/// index for a single item), e.g. `T[2, 0]: pose element (1, 1) is not finite (NaN)`.
pub fn refusal_error(name: &str, leading: &[usize], refusal: Refusal) -> PyErr {
    if leading.is_empty() {
        return PyValueError::new_err(refusal.message);
    }
    let mut rest = refusal.index;
    let mut index = vec![0; leading.len()];
    for (slot, dim) in index.iter_mut().zip(leading).rev() {
        *slot = rest % dim;
        rest /= dim;
    }
    let index: Vec<String> = index.iter().map(usize::to_string).collect();
    PyValueError::new_err(format!("{name}[{}]: {}", index.join(", "), refusal.message))
}

/// Runs `work(start, part)` over `parts`, the output split into consecutive chunks of [`CHUNK`]
/// items (`start` is the first item's flat index): in parallel for [`PARALLEL_MIN`] items or
/// more, else in order on this thread. Returns the refusal of the lowest-indexed item refused,
/// whichever thread found it, so errors are as deterministic as results.
pub fn run_chunks<P: Send>(
    count: usize,
    parts: Vec<P>,
    work: impl Fn(usize, P) -> Result<(), Refusal> + Sync,
) -> Result<(), Refusal> {
    let first = |a: Option<Refusal>, b: Option<Refusal>| match (a, b) {
        (Some(a), Some(b)) => Some(if a.index <= b.index { a } else { b }),
        (a, b) => a.or(b),
    };
    let refused = if count >= PARALLEL_MIN {
        parts
            .into_par_iter()
            .enumerate()
            .map(|(k, part)| work(k * CHUNK, part).err())
            .reduce(|| None, first)
    } else {
        let mut refused = None;
        for (k, part) in parts.into_iter().enumerate() {
            if let Err(e) = work(k * CHUNK, part) {
                refused = Some(e);
                break;
            }
        }
        refused
    };
    refused.map_or(Ok(()), Err)
}

/// `buffer` cut into chunks of [`CHUNK`] items of `item_len` values each.
pub fn chunks<T>(buffer: &mut [T], item_len: usize) -> Vec<&mut [T]> {
    buffer.chunks_mut(CHUNK * item_len.max(1)).collect()
}

/// A NumPy array of shape `leading + item_shape` owning `values` (no copy).
pub fn output<'py, T: Element>(
    py: Python<'py>,
    leading: &[usize],
    item_shape: &[usize],
    values: Vec<T>,
) -> PyResult<Py<PyAny>> {
    let shape: Vec<usize> = leading.iter().chain(item_shape).copied().collect();
    let array = ArrayD::from_shape_vec(IxDyn(&shape), values)
        .map_err(|e| PyValueError::new_err(format!("output of shape {shape:?}: {e}")))?;
    Ok(array.into_pyarray(py).into_any().unbind())
}

/// A new NumPy array of shape `leading + item_shape`, of zeros, for the caller to write every
/// value of through [`values_of`] before Python sees it (filling it first would cost a second
/// pass over the memory). Cheaper than handing NumPy a `Vec`, which costs a container object per
/// array.
pub fn new_array<'py, T: Element>(
    py: Python<'py>,
    leading: &[usize],
    item_shape: &[usize],
) -> Bound<'py, PyArrayDyn<T>> {
    let shape: Vec<usize> = leading.iter().chain(item_shape).copied().collect();
    PyArrayDyn::<T>::zeros(py, IxDyn(&shape), false)
}

/// The values of an array made by [`new_array`], to write the results into.
#[allow(clippy::mut_from_ref)]
pub fn values_of<'a, T: Element>(array: &'a Bound<'_, PyArrayDyn<T>>) -> PyResult<&'a mut [T]> {
    // SAFETY: only arrays this crate has just made and not yet returned come here, so no other
    // reference to their data exists; NumPy makes them contiguous and aligned.
    unsafe { array.as_slice_mut() }
        .map_err(|e| PyValueError::new_err(format!("new output array: {e}")))
}

/// Batches of at least this many items run without the GIL; for fewer, releasing and taking it
/// back would cost more than the work.
pub const RELEASE_MIN: usize = 64;

/// Runs `f` without the GIL when `count` is at least [`RELEASE_MIN`], else with it.
pub fn maybe_detach<T: Send>(py: Python<'_>, count: usize, f: impl FnOnce() -> T + Send) -> T {
    if count >= RELEASE_MIN {
        py.detach(f)
    } else {
        f()
    }
}

/// Runs `f` on every item of `rows`, each writing the values of one `out_shape` item; the
/// result has shape `leading + out_shape`.
pub fn map_items<T: Element + Send>(
    py: Python<'_>,
    name: &str,
    rows: &Rows,
    out_shape: &[usize],
    f: impl Fn(&[f64], &mut [T]) -> Result<(), String> + Sync,
) -> PyResult<Py<PyAny>> {
    let out_len: usize = out_shape.iter().product();
    let count = rows.count();
    let array = new_array(py, &rows.leading, out_shape);
    let out = values_of(&array)?;
    maybe_detach(py, count, || {
        run_chunks(count, chunks(out, out_len), |start, part| {
            for (k, values) in part.chunks_mut(out_len.max(1)).enumerate() {
                let i = start + k;
                f(rows.item(i), values).map_err(|message| Refusal { index: i, message })?;
            }
            Ok(())
        })
    })
    .map_err(|r| refusal_error(name, &rows.leading, r))?;
    Ok(array.into_any().unbind())
}
