//! numpy arrays from the core's flat vectors. Cell fields are flattened `i * nj + j` and node
//! fields `i * (nj+1) + j` in the core, which is exactly C order for shapes (ni, nj) and
//! (ni+1, nj+1): one copy of the vector, no reordering.
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Marks an array read-only (numpy `setflags(write=False)`).
pub fn freeze<'py, A>(a: Bound<'py, A>) -> PyResult<Bound<'py, A>> {
    let kwargs = PyDict::new(a.py());
    kwargs.set_item("write", false)?;
    a.as_any().call_method("setflags", (), Some(&kwargs))?;
    Ok(a)
}

/// A read-only, C-ordered (rows, cols) copy of `data`.
pub fn readonly_2d<'py>(
    py: Python<'py>,
    data: &[f64],
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = numpy::ndarray::Array2::from_shape_vec((rows, cols), data.to_vec()).map_err(|e| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "array of {} values as ({rows}, {cols}): {e}",
            data.len()
        ))
    })?;
    freeze(PyArray2::from_owned_array(py, a))
}

/// A read-only 1-D copy of `data`.
pub fn readonly_1d<'py>(py: Python<'py>, data: &[f64]) -> PyResult<Bound<'py, PyArray1<f64>>> {
    freeze(PyArray1::from_slice(py, data))
}
