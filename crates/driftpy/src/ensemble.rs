//! The compiled half of `driftwood.ensemble`: runs a batch of (seed, overrides) of one scene
//! through `driftcore::ensemble::run_many` (rayon, shared spin-ups, GIL released), the
//! Wilson interval. Building the table, the sweep, the Dask submission and the plot are in
//! `python/driftwood/ensemble.py`.
use crate::errors::{to_py, CoreResultExt};
use crate::interrupt::interruptible;
use crate::scene::{to_toml, PyScene};
use crate::threads::{on_pool, thread_pool};
use driftcore::ensemble::{self, RunSpec};
use driftcore::scene::OverrideFrom;
use driftcore::Error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Runs ``runs`` — a list of ``(seed, [(key, value), ...])`` — of ``scene`` in parallel on
/// all cores and returns one dict per run, in order: seed, accumulation_rate, logs_supplied,
/// logs_trapped, logs_passed, backwater_rise_m, backwater_rise_s_m, largest_jam, simulated_s, wall_s,
/// spinup_wall_s, error (None, or the message of the run that failed: a failed run does
/// not stop the others). Runs that differ only in ``[driftwood]`` share one spin-up.
/// Ctrl-C stops the runs (and spin-ups) after their current step and raises
/// ``KeyboardInterrupt``.
/// With ``progress``, a line "ensemble: k / n runs done, ... s" goes to ``sys.stderr`` as
/// runs finish (at most every 2 s, and at the end). ``threads``: the number of threads the
/// runs share (None: ``RAYON_NUM_THREADS``, or one per core).
#[pyfunction]
#[pyo3(signature = (scene, runs, progress = false, threads = None))]
fn run_ensemble(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    runs: &Bound<'_, PyList>,
    progress: bool,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<PyObject>> {
    let pool = thread_pool(threads)?;
    let specs = run_specs(runs)?;
    let base = &scene.get().scene;
    let jobs: Vec<_> = specs.iter().map(|s| (base, s.clone())).collect();
    // The runs go on worker threads; Ctrl-C stops them after their current step (spin-ups
    // included) and raises KeyboardInterrupt (see `crate::interrupt`).
    let done = AtomicUsize::new(0);
    let started = Instant::now();
    let (mut shown, mut shown_at) = (0, Instant::now());
    let outcomes = interruptible(
        py,
        |stop| {
            on_pool(&pool, || {
                ensemble::run_many_until(
                    &jobs,
                    |_, _| {
                        done.fetch_add(1, Ordering::Relaxed);
                    },
                    stop,
                )
            })
        },
        |py, over| {
            let n = done.load(Ordering::Relaxed);
            if progress && n != shown && (over || shown_at.elapsed().as_secs_f64() >= 2.0) {
                let line = format!(
                    "ensemble: {n} / {} runs done, {:.0} s\n",
                    jobs.len(),
                    started.elapsed().as_secs_f64()
                );
                let _ = py
                    .import("sys")
                    .and_then(|sys| sys.getattr("stderr"))
                    .and_then(|err| err.call_method1("write", (line,)));
                (shown, shown_at) = (n, Instant::now());
            }
        },
    )?;
    outcomes
        .iter()
        .map(|o| {
            let d = PyDict::new(py);
            d.set_item("seed", o.seed)?;
            for (name, value) in o.numbers() {
                d.set_item(name, value)?;
            }
            d.set_item("error", o.error.as_deref())?;
            Ok(d.into_any().unbind())
        })
        .collect()
}

/// The runs of ``runs``: a list of (seed, [(key, value), ...]).
fn run_specs(runs: &Bound<'_, PyList>) -> PyResult<Vec<RunSpec>> {
    let mut specs = Vec::with_capacity(runs.len());
    for run in runs.iter() {
        let (seed, overrides): (u64, Vec<(String, Bound<'_, PyAny>)>) =
            run.extract().map_err(|_| {
                to_py(Error::arg(
                    "runs",
                    run.repr().map(|r| r.to_string()).unwrap_or_default(),
                    "a list of (seed, [(key, value), ...]) with seed an int >= 0",
                ))
            })?;
        let overrides = overrides
            .iter()
            .map(|(k, v)| Ok((k.clone(), to_toml(v, k)?.to_string())))
            .collect::<PyResult<Vec<_>>>()?;
        specs.push(RunSpec {
            seed,
            overrides,
            from: OverrideFrom::Python,
        });
    }
    Ok(specs)
}

/// Checks the scene of every run of ``runs`` (as for ``run_ensemble``) with
/// ``Scene.validate``, in order, and raises the first error (a SceneError naming the key, or
/// an ArgumentError for a scene without ``[driftwood]``): what ``ensemble`` calls before its
/// first run.
#[pyfunction]
fn check_ensemble(
    py: Python<'_>,
    scene: &Bound<'_, PyScene>,
    runs: &Bound<'_, PyList>,
) -> PyResult<()> {
    let specs = run_specs(runs)?;
    let base = &scene.get().scene;
    py.allow_threads(|| specs.iter().try_for_each(|s| ensemble::check(base, s)))
        .map_err(to_py)
}

/// The Wilson score interval ``(low, high)`` of ``k`` successes in ``n`` trials at
/// ``confidence`` (two-sided).
#[pyfunction]
#[pyo3(signature = (k, n, confidence = 0.95))]
fn wilson_interval(k: f64, n: f64, confidence: f64) -> PyResult<(f64, f64)> {
    ensemble::wilson(k, n, confidence).py()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The keys of run_ensemble's dicts: the columns of the runs CSV but the overrides (which
    // the Python table spreads over one column per key).
    let mut columns = ensemble::csv_columns();
    columns.retain(|c| *c != "overrides");
    m.add(
        "ENSEMBLE_COLUMNS",
        pyo3::types::PyTuple::new(m.py(), columns)?,
    )?;
    m.add_function(wrap_pyfunction!(run_ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(check_ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(wilson_interval, m)?)?;
    Ok(())
}
