//! driftpy — the compiled half of the Python package `driftwood` (`driftwood._core`).
//!
//! Thin bindings (STYLE §7): this crate converts types between Python and `driftcore`,
//! releases the GIL around long calls, lets Ctrl-C interrupt a run, and maps the core's
//! errors to exceptions ([`errors`], the one place that does). It contains no physics.
//!
//! - [`scene`]: `Scene` from a file, TOML text or a dict (→ `driftcore::Scene::from_toml`);
//! - [`grid`]: `Grid` from the generators, a scene, a node file or numpy node arrays;
//! - [`simulation`]: `Simulation` (run, step, output, fields as numpy arrays, diagnostics);
//! - [`analytic`]: the exact solutions of `driftcore::analytic`, vectorised over numpy arrays;
//! - [`ensemble`]: batches of seeded runs (rayon), the Wilson interval;
//! - [`threads`]: the `threads=` argument (a rayon pool of its own);
//! - [`arrays`]: numpy arrays from the core's flat vectors.
use pyo3::prelude::*;

#[macro_use]
mod getters;
#[macro_use]
mod py_dict;

mod analytic;
mod arrays;
mod ensemble;
mod errors;
mod grid;
mod interrupt;
mod scene;
mod simulation;
mod threads;
mod verify;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // Names of the values of `Simulation.log_state` (and `/logs/state`), by value.
    m.add(
        "LOG_STATES",
        pyo3::types::PyTuple::new(m.py(), driftcore::LogStatus::NAMES)?,
    )?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<grid::PyGrid>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<simulation::PyProgress>()?;
    m.add_class::<simulation::PyOutput>()?;
    m.add_class::<simulation::PyRunSummary>()?;
    errors::register(m)?;
    analytic::register(m)?;
    verify::register(m)?;
    ensemble::register(m)?;
    Ok(())
}
