//! [`py_dict!`]: a Python dict written as its `"key" => value` entries.

/// `py_dict!(py, { "key" => value, ... })`: a new `dict` holding each value (converted with
/// pyo3's `IntoPyObject`) under its key, in the order written. Evaluates to
/// `PyResult<Bound<'py, PyDict>>`: the error of the first entry that cannot be converted.
macro_rules! py_dict {
    ($py:expr, { $($key:literal => $value:expr),* $(,)? }) => {
        (|| -> pyo3::PyResult<_> {
            let d = pyo3::types::PyDict::new($py);
            $(d.set_item($key, $value)?;)*
            Ok(d)
        })()
    };
}
