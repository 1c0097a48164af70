//! `driftwood.verify()`: the analytic cases of `driftcore::verify` (the rows of
//! `driftwood verify`), run with the GIL released; Ctrl-C is checked after every level and
//! raises `KeyboardInterrupt`.
use crate::errors::CoreResultExt;
use driftcore::verify as core_verify;
use driftcore::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Runs the verification cases (all, or those named in ``cases``) at doubling resolutions
/// (``quick``: fewer and smaller levels) and returns one dict per level with the keys
/// case, scheme, level, resolution, cells_or_elements, steps, wall_s, l1, linf, order_l1,
/// order_linf (NaN on a case's first level and for round-off cases) and extra (a dict of
/// further measured quantities). An unknown case name raises ArgumentError listing the valid
/// names.
#[pyfunction]
#[pyo3(signature = (quick = false, cases = None))]
fn verify(py: Python<'_>, quick: bool, cases: Option<Vec<String>>) -> PyResult<Vec<PyObject>> {
    let selected = core_verify::select(&cases.unwrap_or_default()).py()?;
    let mut signal: Option<PyErr> = None;
    let result = py.allow_threads(|| {
        core_verify::run(&selected, quick, |_| {
            match Python::with_gil(|py| py.check_signals()) {
                Ok(()) => true,
                Err(e) => {
                    signal = Some(e);
                    false
                }
            }
        })
    });
    let rows = match (result, signal) {
        (Err(Error::Interrupted { .. }), Some(e)) => return Err(e),
        (r, _) => r.py()?,
    };
    rows.iter()
        .map(|r| {
            let d = py_dict!(py, {
                "case" => r.case,
                "scheme" => r.scheme,
                "level" => r.level,
                "resolution" => r.resolution,
                "cells_or_elements" => r.measured.cells_or_elements,
                "steps" => r.measured.steps,
                "wall_s" => r.measured.wall_s,
                "l1" => r.measured.l1,
                "linf" => r.measured.linf,
                "order_l1" => r.order_l1,
                "order_linf" => r.order_linf,
            })?;
            let extra = PyDict::new(py);
            for (k, v) in &r.measured.extra {
                extra.set_item(*k, *v)?;
            }
            d.set_item("extra", extra)?;
            Ok(d.into_any().unbind())
        })
        .collect()
}

/// The names of the verification cases, in table order.
#[pyfunction]
fn verify_cases() -> Vec<&'static str> {
    core_verify::case_names()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(verify_cases, m)?)?;
    Ok(())
}
