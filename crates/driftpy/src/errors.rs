//! The one place where `driftcore::Error` becomes a Python exception (STYLE §6).
//!
//! Every exception derives from `driftwood.DriftwoodError`; each core variant has its own
//! subclass, and the data the variant carries is set as attributes on the exception
//! (`None` where the core has "unknown", e.g. line 0). `str(e)` is the core's one-line
//! message, the same the CLI prints.
//!
//! | core variant | exception | attributes |
//! |---|---|---|
//! | `SceneSyntax` (text that is not TOML) | `SceneError` | `file`, `line`, `key` = None, `value` = None, `allowed` = None |
//! | `SceneValue` (a bad value, an unknown or missing key, a wrong type) | `SceneError` | `file`, `line`, `key`, `value`, `allowed` (with "did you mean `…`?" for a misspelt key or kind) |
//! | `Io` | `InputError` | `path` |
//! | `Grid` | `GridError` | `cell` = (i, j) |
//! | `Numerical` | `NumericalError` | `time` [s], `cell` = (i, j) |
//! | `Driftwood` | `DriftwoodLogError` | `time` [s], `log` (index) |
//! | `Output` | `OutputError` | `path` |
//! | `InvalidArgument` | `ArgumentError` | `name`, `value`, `allowed` |
//! | `Interrupted` | `RunInterrupted` | `time` [s] |
//!
//! Every exception also has `message` (= `str(e)`).
use driftcore::Error;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

create_exception!(
    driftwood,
    DriftwoodError,
    PyException,
    "Base class of every error raised by driftwood."
);
create_exception!(
    driftwood,
    SceneError,
    DriftwoodError,
    "A scene does not parse, has an unknown key, or a value that is not allowed.\n\n\
     Attributes: file (str), line (int, 1-based, or None when the key is not in the text), \
     key (dotted key such as 'grid.width_m'; None only for text that is not TOML), value \
     (str: as written, or 'missing'), allowed (str: what would be accepted; for an unknown \
     key or kind the nearest allowed name, 'did you mean ...?', and the allowed names)."
);
create_exception!(
    driftwood,
    InputError,
    DriftwoodError,
    "A scene or node file could not be read. Attribute: path (str)."
);
create_exception!(
    driftwood,
    GridError,
    DriftwoodError,
    "The grid is not usable (folded or inverted cells, non-finite bed). Attribute: cell = (i, j)."
);
create_exception!(
    driftwood,
    NumericalError,
    DriftwoodError,
    "The run blew up (NaN or negative depth, runaway velocity). Attributes: time [s], cell = (i, j).\n\n\
     The simulation holds the state of the failed step; build a new one to go on."
);
create_exception!(
    driftwood,
    DriftwoodLogError,
    DriftwoodError,
    "The driftwood (DEM) model failed. Attributes: time [s], log (index of the log)."
);
create_exception!(
    driftwood,
    OutputError,
    DriftwoodError,
    "Writing the HDF5 output failed. Attribute: path (str)."
);
create_exception!(
    driftwood,
    ArgumentError,
    DriftwoodError,
    "An argument given through the API is not allowed. Attributes: name, value, allowed (str)."
);
create_exception!(
    driftwood,
    RunInterrupted,
    DriftwoodError,
    "A run was stopped by its caller; the simulation is consistent and usable. Attribute: time [s]."
);

/// Maps a core error to its Python exception, with the error's data as attributes.
pub fn to_py(e: Error) -> PyErr {
    Python::with_gil(|py| {
        let message = e.to_string();
        let none = || py.None();
        let (err, attrs): (PyErr, Vec<(&str, PyObject)>) = match e {
            // Both scene errors have the same attributes; a syntax error names no key.
            Error::SceneSyntax { file, line, .. } => (
                SceneError::new_err(message.clone()),
                scene_attrs(py, file, line, [none(), none(), none()]),
            ),
            Error::SceneValue {
                file,
                line,
                key,
                value,
                allowed,
            } => (
                SceneError::new_err(message.clone()),
                scene_attrs(py, file, line, [key, value, allowed].map(|v| obj(py, v))),
            ),
            Error::Io { path, .. } => (
                InputError::new_err(message.clone()),
                vec![("path", obj(py, path.display().to_string()))],
            ),
            Error::Grid { i, j, .. } => (
                GridError::new_err(message.clone()),
                vec![("cell", obj(py, (i, j)))],
            ),
            Error::Numerical { time_s, i, j, .. } => (
                NumericalError::new_err(message.clone()),
                vec![("time", obj(py, time_s)), ("cell", obj(py, (i, j)))],
            ),
            Error::Driftwood { time_s, log, .. } => (
                DriftwoodLogError::new_err(message.clone()),
                vec![("time", obj(py, time_s)), ("log", obj(py, log))],
            ),
            Error::Output { path, .. } => (
                OutputError::new_err(message.clone()),
                vec![("path", obj(py, path.display().to_string()))],
            ),
            Error::InvalidArgument {
                name,
                value,
                allowed,
            } => (
                ArgumentError::new_err(message.clone()),
                vec![
                    ("name", obj(py, name)),
                    ("value", obj(py, value)),
                    ("allowed", obj(py, allowed)),
                ],
            ),
            Error::Interrupted { time_s } => (
                RunInterrupted::new_err(message.clone()),
                vec![("time", obj(py, time_s))],
            ),
        };
        let value = err.value(py);
        let _ = value.setattr("message", &message);
        for (name, v) in attrs {
            // Setting an attribute on a fresh exception instance cannot fail.
            let _ = value.setattr(name, v);
        }
        err
    })
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> PyObject {
    v.into_py_any(py).unwrap_or_else(|_| py.None())
}

/// The attributes of a `SceneError`: file, line (None when unknown), key, value, allowed.
fn scene_attrs(
    py: Python<'_>,
    file: String,
    line: usize,
    [key, value, allowed]: [PyObject; 3],
) -> Vec<(&'static str, PyObject)> {
    vec![
        ("file", obj(py, file)),
        ("line", line_or_none(py, line)),
        ("key", key),
        ("value", value),
        ("allowed", allowed),
    ]
}

fn line_or_none(py: Python<'_>, line: usize) -> PyObject {
    if line == 0 {
        py.None()
    } else {
        obj(py, line)
    }
}

/// `result.py()?`: a core result as a Python result.
pub trait CoreResultExt<T> {
    fn py(self) -> PyResult<T>;
}

impl<T> CoreResultExt<T> for driftcore::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// Registers the exception classes in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DriftwoodError", py.get_type::<DriftwoodError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("GridError", py.get_type::<GridError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("DriftwoodLogError", py.get_type::<DriftwoodLogError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("ArgumentError", py.get_type::<ArgumentError>())?;
    m.add("RunInterrupted", py.get_type::<RunInterrupted>())?;
    Ok(())
}

/// `obj` as a `T`, or an ArgumentError naming the argument `name`, its repr and what is
/// `allowed` (instead of pyo3's bare TypeError or OverflowError).
pub fn extract_arg<'py, T: FromPyObject<'py>>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    allowed: &str,
) -> PyResult<T> {
    obj.extract().map_err(|_| {
        let value = obj
            .repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "<?>".into());
        to_py(Error::arg(name, value, allowed))
    })
}
