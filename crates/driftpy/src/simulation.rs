//! `driftwood.Simulation`: the core's `Simulation` with the GIL released while it steps and
//! Ctrl-C honoured between steps.
//!
//! # Long calls and Ctrl-C
//!
//! `run` and `step` advance the simulation in slices of about [`SLICE`] of wall time with the
//! GIL released (`allow_threads`), through the core's own `run_until` / `step`. Between
//! slices — that is, after the step that crosses the slice's time budget, so after at most
//! one step when steps are slower than that — they re-acquire the GIL, run Python's signal
//! handlers (`check_signals`: Ctrl-C raises `KeyboardInterrupt` there) and call the progress
//! callback. An exception from either leaves the simulation after a completed step: time,
//! step count and output are consistent, and `run` or `step` may be called again.
//! Construction runs the scene's spin-up, which Ctrl-C stops as well ([`crate::interrupt`]):
//! `KeyboardInterrupt`, and no simulation.
//!
//! # Threads
//!
//! The class is frozen: its mutable state (the core simulation and the arrays made from it)
//! sits behind a lock that `run` and `step` hold only while a slice steps, with the GIL
//! released. Any other call — the progress callback, or another Python thread reading
//! `sim.time` or `sim.h` during a run — takes the lock; while a slice holds it, the caller
//! waits with the GIL released (at most one slice), and between slices the run lets waiting
//! callers in before it takes the lock again. So a run can be watched from another thread, and
//! the values read are those of a completed step.
//!
//! # Arrays
//!
//! Grid arrays are those of [`PyGrid`]: made once, read-only. Flow fields (`h`, `u`, ...) are
//! read-only snapshots made on first access after the state changed and returned again until
//! the next step, so reading `sim.h` twice costs one copy.
use crate::arrays::readonly_2d;
use crate::errors::{extract_arg, to_py, CoreResultExt};
use crate::grid::PyGrid;
use crate::interrupt::interruptible;
use crate::scene::PyScene;
use crate::threads::{on_pool, thread_pool};
use driftcore::dem::Twist;
use driftcore::model::{DerivedFields, Pier, TreeZone};
use driftcore::output_layout::{LogFrameData, LogLayoutData};
use driftcore::{Error, Progress, RunSummary, Simulation};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyBool, PyDict};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, TryLockError};
use std::time::{Duration, Instant};

/// Wall time advanced per slice with the GIL released: short enough for Ctrl-C and a live
/// progress display to feel immediate, long enough that re-acquiring the GIL costs nothing.
const SLICE: Duration = Duration::from_millis(20);

/// The context manager ``Simulation.output(path)`` returns.
#[pyclass(module = "driftwood", name = "Output")]
pub struct PyOutput {
    sim: Py<PySimulation>,
}

#[pymethods]
impl PyOutput {
    fn __enter__(&self, py: Python<'_>) -> Py<PySimulation> {
        self.sim.clone_ref(py)
    }

    /// Finishes (when the block did not raise) and closes the output; never swallows the
    /// block's exception.
    #[pyo3(signature = (exc_type, _exc_value, _traceback))]
    fn __exit__(
        &self,
        py: Python<'_>,
        exc_type: Option<&Bound<'_, PyAny>>,
        _exc_value: Option<&Bound<'_, PyAny>>,
        _traceback: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let sim = self.sim.get();
        let finished = if exc_type.is_none_or(|t| t.is_none()) {
            sim.finish_output(py)
        } else {
            Ok(())
        };
        let closed = sim.close_output(py);
        finished.and(closed)?;
        Ok(false)
    }
}

/// What the progress callback receives.
#[pyclass(module = "driftwood", name = "Progress", frozen)]
#[derive(Clone, Copy)]
pub struct PyProgress {
    /// Simulated time now [s].
    #[pyo3(get)]
    time: f64,
    /// Time this run stops at [s].
    #[pyo3(get)]
    end_time: f64,
    /// Time when this run started [s].
    #[pyo3(get)]
    start_time: f64,
    /// Flow steps taken since the simulation was built.
    #[pyo3(get)]
    steps: u64,
    /// The last flow step [s].
    #[pyo3(get)]
    dt: f64,
    /// Wall time spent stepping since the simulation was built [s].
    #[pyo3(get)]
    wall_time: f64,
    /// Flow steps taken in this run (this call of ``run``).
    #[pyo3(get)]
    run_steps: u64,
    /// Wall time spent stepping in this run [s].
    #[pyo3(get)]
    run_wall_time: f64,
}

#[pymethods]
impl PyProgress {
    /// Fraction of this run done, in [0, 1].
    #[getter]
    fn fraction(&self) -> f64 {
        let span = self.end_time - self.start_time;
        if span > 0.0 {
            ((self.time - self.start_time) / span).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Flow steps per second of wall time in this run (NaN before the first step).
    #[getter]
    fn steps_per_s(&self) -> f64 {
        if self.run_wall_time > 0.0 {
            self.run_steps as f64 / self.run_wall_time
        } else {
            f64::NAN
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Progress(t = {:.3} / {:.3} s, {} steps, dt = {:.3e} s)",
            self.time, self.end_time, self.steps, self.dt
        )
    }
}

/// The closing numbers of a run (``Simulation.run`` and ``Simulation.summary()``).
#[pyclass(module = "driftwood", name = "RunSummary", frozen)]
pub struct PyRunSummary {
    summary: RunSummary,
    /// True when the progress callback returned False before the end.
    #[pyo3(get)]
    stopped: bool,
}

pymethods_with_getters! {
    #[pymethods]
    impl PyRunSummary {
        get(self, py, 'py) {
            /// Number of cells.
            cells -> usize = self.summary.cells;
            /// Flow steps since the simulation was built.
            steps -> u64 = self.summary.steps;
            /// Simulated time reached [s].
            simulated_time -> f64 = self.summary.simulated_s;
            /// Wall time spent stepping [s].
            wall_time -> f64 = self.summary.wall_s;
            /// Cell updates per second of wall time [1/s].
            cell_updates_per_s -> f64 = self.summary.cell_updates_per_s;
            /// Relative water-volume error (V − V₀ − in + out) / max(V₀, in) [-].
            mass_error -> f64 = self.summary.mass_error;
            /// Steps saved to the output file.
            saved_steps -> usize = self.summary.saved_steps;
            /// The spin-up report (dict) or None; see ``Simulation.spinup``.
            spinup -> PyResult<Option<Bound<'py, PyDict>>> = spinup_dict(py, self.summary.spinup);
        }

        fn __str__(&self) -> String {
            self.summary.to_string()
        }
        fn __repr__(&self) -> String {
            format!(
                "RunSummary({}{})",
                self.summary.to_string().replace('\n', "; "),
                if self.stopped { ", stopped early" } else { "" }
            )
        }
    }
}

fn spinup_dict(
    py: Python<'_>,
    s: Option<driftcore::simulation::SpinupReport>,
) -> PyResult<Option<Bound<'_, PyDict>>> {
    let Some(s) = s else { return Ok(None) };
    py_dict!(py, {
        "simulated_time" => s.simulated_s,
        "steps" => s.steps,
        "converged" => s.converged,
        "max_dhdt" => s.max_dhdt_ms,
        "discharge_imbalance" => s.discharge_imbalance,
    })
    .map(Some)
}

/// Flow fields and log arrays, each made on first access after the state changed.
#[derive(Default)]
struct FieldCache {
    derived_valid: bool,
    arrays: [Option<Py<PyArray2<f64>>>; 8],
    logs: Option<LogFrameData>,
    log_arrays: [Option<PyObject>; 4],
}

#[derive(Clone, Copy)]
enum LogField {
    Pose = 0,
    Velocity,
    State,
    Elements,
}

#[derive(Clone, Copy)]
enum Field {
    H = 0,
    Hu,
    Hv,
    U,
    V,
    Level,
    UContra,
    VContra,
}

/// A simulation of a scene: the model, its clock and its output.
///
/// ``Simulation(scene)`` takes a ``Scene``, a scene file path or a dict; building it checks
/// the whole scene (errors are ``SceneError`` with the key and line) and runs the scene's
/// spin-up, if any, with the GIL released.
///
/// Cell arrays have shape (ni, nj), node arrays (ni+1, nj+1); ``i`` runs downstream, ``j``
/// from the left bank to the right bank. All arrays are read-only.
#[pyclass(module = "driftwood", name = "Simulation", frozen)]
pub struct PySimulation {
    /// The simulation and what is made from it, behind a lock that a run holds only while a
    /// slice steps (module docs).
    state: Mutex<State>,
    /// Threads waiting for `state` while a run holds it: the run lets them in between slices.
    waiting: AtomicUsize,
    scene: Py<PyScene>,
    grid: Py<PyGrid>,
    /// The threads of its parallel loops (``threads=``); None: rayon's global pool.
    pool: Option<Arc<rayon::ThreadPool>>,
}

/// The mutable part of a `Simulation`.
struct State {
    sim: Simulation,
    fields: FieldCache,
    derived: DerivedFields,
}

impl PySimulation {
    /// The Python object of a core simulation built from `scene`.
    fn wrap(
        py: Python<'_>,
        sim: Simulation,
        scene: Bound<'_, PyScene>,
        pool: Option<Arc<rayon::ThreadPool>>,
    ) -> PyResult<Self> {
        let grid = Py::new(py, PyGrid::new(sim.grid().clone(), None))?;
        Ok(PySimulation {
            state: Mutex::new(State {
                sim,
                fields: FieldCache::default(),
                derived: DerivedFields::default(),
            }),
            waiting: AtomicUsize::new(0),
            scene: scene.unbind(),
            grid,
            pool,
        })
    }

    /// The state, waiting with the GIL released while a run's slice holds it (at most one
    /// slice, ~20 ms or one step). A lock poisoned by a panic is taken as it is: the state is
    /// that of the last completed step.
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, State> {
        fn take(m: &Mutex<State>) -> Option<MutexGuard<'_, State>> {
            match m.try_lock() {
                Ok(g) => Some(g),
                Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
                Err(TryLockError::WouldBlock) => None,
            }
        }
        if let Some(g) = take(&self.state) {
            return g;
        }
        self.waiting.fetch_add(1, Ordering::SeqCst);
        let g = loop {
            py.allow_threads(|| std::thread::sleep(Duration::from_micros(200)));
            if let Some(g) = take(&self.state) {
                break g;
            }
        };
        self.waiting.fetch_sub(1, Ordering::SeqCst);
        g
    }

    /// Between two slices of a run: lets threads waiting for the state take it first (for up
    /// to one slice), so that a reader does not wait for the whole run.
    fn let_waiting_in(&self, py: Python<'_>) {
        if self.waiting.load(Ordering::SeqCst) == 0 {
            return;
        }
        py.allow_threads(|| {
            let started = Instant::now();
            while self.waiting.load(Ordering::SeqCst) > 0 && started.elapsed() < SLICE {
                std::thread::sleep(Duration::from_micros(100));
            }
        });
    }
}

impl State {
    fn changed(&mut self) {
        self.fields = FieldCache::default();
    }

    fn field<'py>(&mut self, py: Python<'py>, which: Field) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = which as usize;
        if let Some(a) = &self.fields.arrays[k] {
            return Ok(a.bind(py).clone());
        }
        let (ni, nj) = (self.sim.grid().ni, self.sim.grid().nj);
        if !matches!(which, Field::H | Field::Hu | Field::Hv) && !self.fields.derived_valid {
            self.sim.derived_fields(&mut self.derived);
            self.fields.derived_valid = true;
        }
        let st = self.sim.flow_state();
        let d = &self.derived;
        let data: &[f64] = match which {
            Field::H => &st.h,
            Field::Hu => &st.hu,
            Field::Hv => &st.hv,
            Field::U => &d.u,
            Field::V => &d.v,
            Field::Level => &d.level,
            Field::UContra => &d.u_contra,
            Field::VContra => &d.v_contra,
        };
        let a = readonly_2d(py, data, ni, nj)?;
        self.fields.arrays[k] = Some(a.clone().unbind());
        Ok(a)
    }

    fn log_array<'py>(&mut self, py: Python<'py>, which: LogField) -> PyResult<Bound<'py, PyAny>> {
        let k = which as usize;
        if let Some(a) = &self.fields.log_arrays[k] {
            return Ok(a.bind(py).clone());
        }
        if self.fields.logs.is_none() {
            self.fields.logs = self.sim.driftwood().map(LogFrameData::new);
        }
        let empty = LogFrameData {
            x: vec![],
            y: vec![],
            theta: vec![],
            vx: vec![],
            vy: vec![],
            omega: vec![],
            state: vec![],
            element_xy: vec![],
        };
        let f = self.fields.logs.as_ref().unwrap_or(&empty);
        let n = f.x.len();
        let columns =
            |cols: [&[f64]; 3]| -> Vec<f64> { (0..n).flat_map(|l| cols.map(|c| c[l])).collect() };
        let a: Bound<'py, PyAny> = match which {
            LogField::Pose => readonly_2d(py, &columns([&f.x, &f.y, &f.theta]), n, 3)?.into_any(),
            LogField::Velocity => {
                readonly_2d(py, &columns([&f.vx, &f.vy, &f.omega]), n, 3)?.into_any()
            }
            LogField::State => {
                let codes: Vec<u8> = f.state.iter().map(|s| s.code()).collect();
                crate::arrays::freeze(PyArray1::from_vec(py, codes))?.into_any()
            }
            LogField::Elements => {
                let flat: Vec<f64> = f.element_xy.iter().flatten().copied().collect();
                readonly_2d(py, &flat, f.element_xy.len(), 2)?.into_any()
            }
        };
        self.fields.log_arrays[k] = Some(a.clone().unbind());
        Ok(a)
    }

    /// The progress of a run that started at `start` (time, steps, wall time) and ends at
    /// `end_time`.
    fn progress(&self, start: RunStart, end_time: f64) -> PyProgress {
        PyProgress {
            time: self.sim.time_s(),
            end_time,
            start_time: start.time,
            steps: self.sim.steps,
            dt: self.sim.last_dt(),
            wall_time: self.sim.wall_s,
            run_steps: self.sim.steps - start.steps,
            run_wall_time: self.sim.wall_s - start.wall,
        }
    }

    fn run_start(&self) -> RunStart {
        RunStart {
            time: self.sim.time_s(),
            steps: self.sim.steps,
            wall: self.sim.wall_s,
        }
    }
}

/// The `n` of `step(n)`: an int ≥ 0, else an ArgumentError (not pyo3's OverflowError for
/// a negative number or TypeError for a float).
struct StepCount(u64);

impl<'py> FromPyObject<'py> for StepCount {
    fn extract_bound(n: &Bound<'py, PyAny>) -> PyResult<Self> {
        extract_arg(n, "n", "a number of steps ≥ 0").map(StepCount)
    }
}

/// Where a run started: simulated time [s], steps, wall time stepping [s].
#[derive(Clone, Copy)]
struct RunStart {
    time: f64,
    steps: u64,
    wall: f64,
}

/// How one slice of a run ended.
enum Slice {
    Done(RunSummary),
    Continue,
    Failed(Error),
}

/// The progress argument of `run`: None, a callable, or True for the text bar.
fn progress_callback<'py>(
    py: Python<'py>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    match progress {
        None => Ok(None),
        Some(p) if p.is_none() => Ok(None),
        Some(p) if p.is_instance_of::<PyBool>() => {
            if p.is_truthy()? {
                Ok(Some(
                    py.import("driftwood._progress")?
                        .getattr("TextBar")?
                        .call0()?,
                ))
            } else {
                Ok(None)
            }
        }
        Some(p) if p.is_callable() => Ok(Some(p.clone())),
        Some(p) => Err(to_py(Error::arg(
            "progress",
            p.repr()?.to_string(),
            "None, True (a text progress bar) or a callable taking a Progress",
        ))),
    }
}

/// Calls the progress callback; Ok(false) when it returned False (stop).
fn report(cb: &Option<Bound<'_, PyAny>>, p: PyProgress) -> PyResult<bool> {
    let Some(cb) = cb else { return Ok(true) };
    let r = cb.call1((p,))?;
    // Only False itself stops: None (no return value) and anything else go on.
    Ok(!r.is_instance_of::<PyBool>() || r.is_truthy()?)
}

/// A Scene, a scene path or a dict as a Scene object.
fn scene_argument<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyScene>> {
    match scene.downcast::<PyScene>() {
        Ok(s) => Ok(s.clone()),
        Err(_) => Bound::new(py, PyScene::from_any(scene)?),
    }
}

pymethods_with_getters! {
    #[pymethods]
    impl PySimulation {
        get(self, py, 'py) {
            /// The scene this simulation was built from.
            scene -> Py<PyScene> = self.scene.clone_ref(py);
            /// The grid (arrays shared with the x, y, xc, ... properties).
            grid -> Py<PyGrid> = self.grid.clone_ref(py);
            /// Simulated time [s] (0 at the end of the spin-up).
            time -> f64 = self.lock(py).sim.time_s();
            /// End time of the run [s]; may be raised to run longer than the scene says.
            end_time -> f64 = self.lock(py).sim.end_s;
            /// Flow steps taken (spin-up not counted).
            steps -> u64 = self.lock(py).sim.steps;
            /// The last flow step [s] (0 before the first).
            dt -> f64 = self.lock(py).sim.last_dt();
            /// The largest stable flow step now [s] (CFL limit).
            stable_dt -> f64 = self.lock(py).sim.stable_dt();
            /// Wall time spent stepping [s].
            wall_time -> f64 = self.lock(py).sim.wall_s;
            /// Interval between saved output steps [s].
            output_interval -> f64 = self.lock(py).sim.output_interval_s;
            /// Steps saved to the output so far.
            saved_steps -> usize = self.lock(py).sim.saved_steps;
            /// Relative water-volume error (V − V₀ − in + out) / max(V₀, in) [-].
            mass_error -> f64 = self.lock(py).sim.mass_error();
            /// The spin-up report: dict with simulated_time [s], steps, converged (bool),
            /// max_dhdt [m/s], discharge_imbalance [-]; None when the scene has no spin-up.
            spinup -> PyResult<Option<Bound<'py, PyDict>>> = spinup_dict(py, self.lock(py).sim.spinup);
            /// The physics terms evaluated each step.
            active_terms -> Vec<String> = self.lock(py).sim.active_terms();
            // ---- grid arrays (made once, read-only) -------------------------------------------

            /// Node x coordinates [m], shape (ni+1, nj+1).
            x -> PyResult<Bound<'py, PyAny>> = self.grid.bind(py).getattr("x");
            /// Node y coordinates [m], shape (ni+1, nj+1).
            y -> PyResult<Bound<'py, PyAny>> = self.grid.bind(py).getattr("y");
            /// Cell centroid x [m], shape (ni, nj).
            xc -> PyResult<Bound<'py, PyAny>> = self.grid.bind(py).getattr("xc");
            /// Cell centroid y [m], shape (ni, nj).
            yc -> PyResult<Bound<'py, PyAny>> = self.grid.bind(py).getattr("yc");
            /// Bed elevation per cell [m], shape (ni, nj).
            z_b -> PyResult<Bound<'py, PyAny>> = self.grid.bind(py).getattr("z_b");
            /// Cell area [m²], shape (ni, nj).
            area -> PyResult<Bound<'py, PyAny>> = self.grid.bind(py).getattr("area");
            /// Shape of the cell arrays, (ni, nj).
            shape -> (usize, usize) = (self.grid.get().grid.ni, self.grid.get().grid.nj);

            // ---- flow fields (read-only snapshots, remade after each step) --------------------

            /// Water depth h [m], shape (ni, nj).
            h -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::H);
            /// Discharge per unit width along x, hu [m²/s], shape (ni, nj).
            hu -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::Hu);
            /// Discharge per unit width along y, hv [m²/s], shape (ni, nj).
            hv -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::Hv);
            /// Depth-averaged velocity along x [m/s] (0 in dry cells), shape (ni, nj).
            u -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::U);
            /// Depth-averaged velocity along y [m/s] (0 in dry cells), shape (ni, nj).
            v -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::V);
            /// Water-surface elevation z_b + h [m], shape (ni, nj).
            level -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::Level);
            /// Contravariant velocity U = ξ_x u + ξ_y v (eq. 14) [cells/s along i], shape (ni, nj).
            u_contra as U -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::UContra);
            /// Contravariant velocity V = η_x u + η_y v (eq. 14) [cells/s along j], shape (ni, nj).
            v_contra as V -> PyResult<Bound<'py, PyArray2<f64>>> = self.lock(py).field(py, Field::VContra);

            // ---- driftwood logs (DEM) ----------------------------------------------------------
            // Logs are numbered by output slot, as in the HDF5 file's /logs: every log the scene
            // will ever supply, in supply order; a log not supplied yet has NaN pose and velocity
            // and state 4. Without [driftwood] there are no logs and the arrays are empty.

            /// Number of driftwood logs: all that the scene will ever supply (0 without driftwood).
            n_logs -> usize = self.lock(py).sim.n_log_slots();
            /// Log poses, shape (n_logs, 3): centre of mass x [m], y [m], orientation θ [rad,
            /// counter-clockwise from x]. NaN for logs not supplied yet.
            log_pose -> PyResult<Bound<'py, PyAny>> = self.lock(py).log_array(py, LogField::Pose);
            /// Log velocities, shape (n_logs, 3): vx [m/s], vy [m/s], ω [rad/s]. NaN for logs not
            /// supplied yet.
            log_velocity -> PyResult<Bound<'py, PyAny>> = self.lock(py).log_array(py, LogField::Velocity);
            /// Log states, shape (n_logs,), uint8: 0 floating, 1 grounded, 2 trapped, 3 passed,
            /// 4 not yet supplied (names in ``LOG_STATES``).
            log_state -> PyResult<Bound<'py, PyAny>> = self.lock(py).log_array(py, LogField::State);
            /// World positions of all elements, shape (n_elements, 2) [m], log after log (the
            /// elements of log l are rows ``log_first_element[l]:log_first_element[l+1]``).
            log_elements -> PyResult<Bound<'py, PyAny>> = self.lock(py).log_array(py, LogField::Elements);
        }

        /// Simulation(scene, threads=None): ``threads`` is the number of threads of its
        /// parallel loops (None: ``RAYON_NUM_THREADS``, or one per core); results are bitwise
        /// the same for any number.
        #[new]
        #[pyo3(signature = (scene, threads = None))]
        fn new(
            py: Python<'_>,
            scene: &Bound<'_, PyAny>,
            threads: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let pool = thread_pool(threads)?;
            let scene = scene_argument(py, scene)?;
            let core_scene = scene.get().scene.clone();
            // Validation and the spin-up, which Ctrl-C stops (KeyboardInterrupt); no Python object
            // is touched meanwhile.
            let sim = interruptible(
                py,
                |stop| on_pool(&pool, || Simulation::new_until(core_scene, stop)),
                |_, _| {},
            )?
            .py()?;
            PySimulation::wrap(py, sim, scene, pool)
        }

        /// Continues the run whose output is ``path`` (written by ``open_output`` or
        /// ``driftwood run``) from its latest checkpoint, with ``scene`` (a Scene, a path or a
        /// dict, as for ``Simulation(scene)``): the scene it was made with, but for
        /// ``time.end_s`` (later, to run longer) and ``output.checkpoint_interval_min``. No
        /// spin-up is run; the output is open when it returns: call ``run()`` and
        /// ``finish_output()`` as for a new run, and the file is bitwise that of a run that was
        /// never stopped (``run(until=t)`` shortens its last step to end at ``t``: a run stopped
        /// that way continues as a run that also stopped at ``t``). A missing or foreign file,
        /// another layout, no checkpoint: OutputError; a scene that differs in another key:
        /// SceneError naming it; the file is left as it was.
        #[staticmethod]
        #[pyo3(signature = (scene, path, threads = None))]
        fn resume(
            py: Python<'_>,
            scene: &Bound<'_, PyAny>,
            path: PathBuf,
            threads: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            let pool = thread_pool(threads)?;
            let scene = scene_argument(py, scene)?;
            let core_scene = scene.get().scene.clone();
            let sim = py
                .allow_threads(|| on_pool(&pool, || Simulation::resume(core_scene, &path)))
                .py()?;
            PySimulation::wrap(py, sim, scene, pool)
        }

        /// Writes the state now into the open output's checkpoint (``open_output`` and
        /// ``finish_output`` write one, and the run one every ``output.checkpoint_interval_min``
        /// minutes of wall time), so that ``Simulation.resume`` continues from here.
        fn write_checkpoint(&self, py: Python<'_>) -> PyResult<()> {
            let mut st = self.lock(py);
            let sim = &mut st.sim;
            py.allow_threads(|| sim.write_checkpoint()).py()
        }

        /// Runs to ``until`` [s] (default: the end time, ``end_time``) and returns a RunSummary.
        ///
        /// ``progress``: None; True for a text progress bar on stderr; or a callable taking a
        /// ``Progress`` (time, end_time, steps, dt, wall_time, fraction), called about every
        /// 20 ms of wall time (after every step when steps take longer) and at the end.
        /// Returning False stops the run (the summary has ``stopped = True``); an exception it
        /// raises propagates. Ctrl-C raises KeyboardInterrupt within one step (or 20 ms) and
        /// leaves the simulation usable. Output, when open, is saved on the scene's schedule.
        #[pyo3(signature = (until = None, progress = None))]
        fn run(
            slf: &Bound<'_, Self>,
            until: Option<f64>,
            progress: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<PyRunSummary> {
            let py = slf.py();
            let cb = progress_callback(py, progress)?;
            let this = slf.get();
            let (start, end) = {
                let st = this.lock(py);
                let (now, end) = (st.sim.time_s(), st.sim.end_s);
                let target = match until {
                    None => end,
                    Some(t) if t.is_finite() && t < now => {
                        return Err(to_py(Error::arg(
                            "until",
                            t,
                            &format!("a time ≥ the current time, {now} s (it has passed)"),
                        )))
                    }
                    Some(t) if t.is_finite() && t <= end * (1.0 + 1e-12) => t,
                    Some(t) => {
                        return Err(to_py(Error::arg(
                            "until",
                            t,
                            &format!(
                                "a time ≤ end_time = {end} s (set Simulation.end_time to run longer)"
                            ),
                        )))
                    }
                };
                (st.run_start(), target)
            };
            // The steps at the last report: the end is reported once, also when the slice that
            // reached it was reported already.
            let mut reported_steps = None;
            loop {
                py.check_signals()?;
                this.let_waiting_in(py);
                let (outcome, p) = {
                    let mut guard = this.lock(py);
                    let st: &mut State = &mut guard;
                    let sim = &mut st.sim;
                    let outcome = py.allow_threads(|| {
                        on_pool(&this.pool, || {
                            let started = Instant::now();
                            match sim.run_until(end, |_: &Progress| started.elapsed() < SLICE) {
                                Ok(summary) => Slice::Done(summary),
                                Err(Error::Interrupted { .. }) => Slice::Continue,
                                Err(e) => Slice::Failed(e),
                            }
                        })
                    });
                    st.changed();
                    (outcome, st.progress(start, end))
                };
                match outcome {
                    Slice::Done(summary) => {
                        if reported_steps != Some(p.steps) {
                            report(&cb, p)?;
                        }
                        return Ok(PyRunSummary {
                            summary,
                            stopped: false,
                        });
                    }
                    Slice::Failed(e) => return Err(to_py(e)),
                    Slice::Continue => {
                        py.check_signals()?;
                        reported_steps = Some(p.steps);
                        if !report(&cb, p)? {
                            let summary = this.lock(py).sim.summary();
                            return Ok(PyRunSummary {
                                summary,
                                stopped: true,
                            });
                        }
                    }
                }
            }
        }

        /// Takes ``n`` flow steps (each clipped so output times and the end time are hit
        /// exactly; fewer if the end time comes first) and returns the last step [s]. At the end
        /// time it raises ArgumentError: raise ``end_time`` to go on. Ctrl-C stops between steps
        /// with KeyboardInterrupt, leaving the simulation usable.
        #[pyo3(signature = (n = StepCount(1)), text_signature = "($self, n=1)")]
        fn step(slf: &Bound<'_, Self>, n: StepCount) -> PyResult<f64> {
            let py = slf.py();
            let n = n.0;
            let this = slf.get();
            {
                let st = this.lock(py);
                let (t, end) = (st.sim.time_s(), st.sim.end_s);
                if n > 0 && t >= end {
                    return Err(to_py(Error::arg(
                        "step",
                        format!("at t = {t} s"),
                        &format!(
                            "a step before end_time = {end} s (set Simulation.end_time to run longer)"
                        ),
                    )));
                }
            }
            let mut done = 0u64;
            let running = |st: &State| st.sim.is_running();
            while done < n && running(&this.lock(py)) {
                py.check_signals()?;
                this.let_waiting_in(py);
                let mut guard = this.lock(py);
                let st: &mut State = &mut guard;
                let sim = &mut st.sim;
                let result = py.allow_threads(|| {
                    on_pool(&this.pool, || -> driftcore::Result<()> {
                        let started = Instant::now();
                        while done < n && sim.is_running() {
                            sim.step()?;
                            done += 1;
                            if started.elapsed() >= SLICE {
                                break;
                            }
                        }
                        Ok(())
                    })
                });
                st.changed();
                drop(guard);
                result.py()?;
            }
            let dt = this.lock(py).sim.last_dt();
            Ok(dt)
        }

        /// Opens the HDF5 output at ``path`` (and its XDMF sidecar ``.xmf``), in the CLI's layout,
        /// and saves the state now; later steps are saved every ``output_interval`` seconds.
        /// An existing file is overwritten. The file stays open (HDF5 locks it) until
        /// ``close_output()``; call ``finish_output()`` before it, and open the file meanwhile
        /// with ``h5py.File(path, "r", locking=False)``. ``with sim.output(path):`` does all
        /// three.
        fn open_output(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
            let mut st = self.lock(py);
            let sim = &mut st.sim;
            py.allow_threads(|| sim.open_output(&path)).py()
        }

        /// Closes the output file and its CSV: from then on any program (h5py, xarray, ParaView)
        /// opens it, with locking. Without an open output it does nothing. Call
        /// ``finish_output()`` first to add the run summary and the centreline profile.
        fn close_output(&self, py: Python<'_>) -> PyResult<()> {
            let mut st = self.lock(py);
            let sim = &mut st.sim;
            py.allow_threads(|| sim.close_output()).py()
        }

        /// ``with sim.output(path): sim.run()`` — opens the output at ``path`` now (as
        /// ``open_output``) and, when the block ends, writes the run summary and the centreline
        /// profile (``finish_output``) and closes the file (``close_output``), so it is complete
        /// and readable the moment the block is left. When the block raises, the file is closed
        /// with the steps and the checkpoint saved so far (``Simulation.resume`` continues it).
        /// The ``as`` target is the Simulation.
        fn output(slf: &Bound<'_, Self>, path: PathBuf) -> PyResult<PyOutput> {
            let py = slf.py();
            slf.get().open_output(py, path)?;
            Ok(PyOutput {
                sim: slf.clone().unbind(),
            })
        }

        /// Writes the run summary and the centreline profile to the output and flushes it
        /// (what the CLI does at the end of a run).
        fn finish_output(&self, py: Python<'_>) -> PyResult<()> {
            let mut st = self.lock(py);
            let sim = &mut st.sim;
            py.allow_threads(|| sim.finish_output()).py()
        }

        /// Writes the state now to a new HDF5 file at ``path`` (one saved step, the CLI's
        /// layout, sidecar ``.xmf`` beside it) and closes it, independent of ``open_output``.
        fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
            let mut st = self.lock(py);
            let sim = &mut st.sim;
            py.allow_threads(|| sim.write_snapshot(&path)).py()
        }

        #[setter]
        fn set_end_time(&self, py: Python<'_>, t: f64) -> PyResult<()> {
            let mut st = self.lock(py);
            let now = st.sim.time_s();
            if !(t.is_finite() && t >= now) {
                return Err(to_py(Error::arg(
                    "end_time",
                    t,
                    &format!("a finite time ≥ the current time, {now} s"),
                )));
            }
            st.sim.end_s = t;
            Ok(())
        }

        /// Water volume Σ h A [m³].
        #[getter]
        fn volume(&self, py: Python<'_>) -> f64 {
            let st = self.lock(py);
            st.sim.volume_m3()
        }

        /// The diagnostics saved so far, one row per output step (what ``/diagnostics`` and the
        /// CSV hold), as a pandas DataFrame indexed by ``time`` [s], one column per entry of
        /// ``diagnostics_now``; ``df.attrs["units"]`` maps each column to its units. Empty until
        /// an output is open; after ``Simulation.resume``, the rows of the file it continues.
        fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            let st = self.lock(py);
            let series = st.sim.diagnostics_series();
            let rows = st.sim.diagnostics_history();
            let column = |k: usize| -> Vec<f64> { rows.iter().map(|r| r[k]).collect() };
            let columns = PyDict::new(py);
            let units = PyDict::new(py);
            for (k, (name, unit)) in series.iter().enumerate() {
                columns.set_item(*name, PyArray1::from_vec(py, column(k + 1)))?;
                units.set_item(*name, *unit)?;
            }
            let pd = py.import("pandas")?;
            let index = pd.getattr("Index")?.call(
                (PyArray1::from_vec(py, column(0)),),
                Some(&[("name", "time")].into_py_dict(py)?),
            )?;
            let kwargs = PyDict::new(py);
            kwargs.set_item("index", index)?;
            let df = pd.getattr("DataFrame")?.call((columns,), Some(&kwargs))?;
            units.set_item("time", "s")?;
            df.getattr("attrs")?.set_item("units", units)?;
            Ok(df)
        }

        /// The diagnostics now, as written to ``/diagnostics`` every output step: dt [s],
        /// volume [m³], inflow_volume [m³], outflow_volume [m³], mass_error [-],
        /// inflow_discharge [m³/s], max_speed [m/s], wet_cells [-]; with driftwood also the log
        /// counts (logs_supplied, logs_floating, logs_grounded, logs_trapped, logs_passed),
        /// accumulation_rate [-], largest_jam, contacts, dt_dem [s], drag impulses [N s], ...
        /// (units in ``diagnostics_units``).
        #[getter]
        fn diagnostics_now<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            let st = self.lock(py);
            let d = PyDict::new(py);
            for now in st.sim.diagnostics_now() {
                d.set_item(now.name, now.value)?;
            }
            Ok(d)
        }

        /// Units of the ``diagnostics_now`` entries (UDUNITS spelling, as in the HDF5 file).
        #[getter]
        fn diagnostics_units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            let st = self.lock(py);
            let d = PyDict::new(py);
            for (name, units) in st.sim.diagnostics_series() {
                d.set_item(name, units)?;
            }
            Ok(d)
        }

        /// The bridge piers: dicts with x, y [m], angle [rad], width, length [m], s, n [m],
        /// model ("drag" or "resolved") and shape ("rectangular" or "round_nosed").
        #[getter]
        fn piers<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
            let st = self.lock(py);
            let dict = |p: &Pier| py_dict!(py, {
                "x" => p.x,
                "y" => p.y,
                "angle" => p.angle_rad,
                "width" => p.width_m,
                "length" => p.length_m,
                "s" => p.s_m,
                "n" => p.n_m,
                "model" => p.model.name(),
                "shape" => p.shape.name(),
            });
            st.sim.piers().iter().map(dict).collect()
        }

        /// The riparian tree zones: dicts with s_from, s_to, n_from, n_to [m] (channel
        /// coordinates, n + = left bank), stem_diameter [m], density [stems/m²].
        #[getter]
        fn trees<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
            let st = self.lock(py);
            let dict = |zone: &TreeZone| py_dict!(py, {
                "s_from" => zone.section.s_from_m,
                "s_to" => zone.section.s_to_m,
                "n_from" => zone.section.n_from_m,
                "n_to" => zone.section.n_to_m,
                "stem_diameter" => zone.section.stem_diameter_m,
                "density" => zone.section.density_per_m2,
            });
            st.sim.trees().iter().map(dict).collect()
        }

        /// The run summary now.
        fn summary(&self, py: Python<'_>) -> PyRunSummary {
            let st = self.lock(py);
            PyRunSummary {
                summary: st.sim.summary(),
                stopped: false,
            }
        }

        /// What ``driftwood check`` prints: the scene's contents and the active physics terms.
        fn describe(&self, py: Python<'_>) -> String {
            let st = self.lock(py);
            driftcore::simulation::describe(&st.sim)
        }

        /// Water level along the centreline: (s [m], level [m]), one value per cell row;
        /// NaN where the centre is dry. ``reference=True``: that of the reference run without
        /// driftwood (the backwater baseline; ``output.backwater_reference``), or a
        /// ``DriftwoodError`` when this run has none.
        #[pyo3(signature = (reference = false))]
        fn centreline_profile<'py>(
            &self,
            py: Python<'py>,
            reference: bool,
        ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
            let st = self.lock(py);
            let (s, level) = st
                .sim
                .centreline_profile(reference)
                .ok_or_else(|| {
                    driftcore::Error::arg(
                        "reference",
                        "True",
                        "a run with driftwood and output.backwater_reference = true",
                    )
                })
                .py()?;
            Ok((PyArray1::from_vec(py, s), PyArray1::from_vec(py, level)))
        }

        // ---- driftwood logs (DEM), numbered as the log arrays above --------------------------

        /// Index of each log's first element in ``log_elements``, shape (n_logs+1,).
        #[getter]
        fn log_first_element<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u64>>> {
            let st = self.lock(py);
            let first: Vec<u64> = match st.sim.driftwood() {
                None => vec![0],
                Some(d) => LogLayoutData::new(d)
                    .layout()
                    .first_element
                    .iter()
                    .map(|&k| k as u64)
                    .collect(),
            };
            crate::arrays::freeze(PyArray1::from_vec(py, first))
        }
        /// Class name of each log (the scene's ``[[driftwood.classes]]`` name).
        #[getter]
        fn log_classes(&self, py: Python<'_>) -> Vec<String> {
            let st = self.lock(py);
            match st.sim.driftwood() {
                None => vec![],
                Some(d) => LogLayoutData::new(d).layout().class_name.to_vec(),
            }
        }
        /// Sets the velocity of log ``log`` (an index as in ``log_pose``): vx, vy [m/s],
        /// omega [rad/s] (None: 0); its elements follow as a rigid body. The log must have been
        /// supplied.
        #[pyo3(signature = (log, vx, vy, omega = None))]
        fn set_log_velocity(
            &self,
            py: Python<'_>,
            log: &Bound<'_, PyAny>,
            vx: &Bound<'_, PyAny>,
            vy: &Bound<'_, PyAny>,
            omega: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<()> {
            let mut st = self.lock(py);
            let n = st.sim.n_log_slots();
            let log: usize = extract_arg(
                log,
                "log",
                &format!("the index of a supplied log (0 ≤ log < {n})"),
            )?;
            let velocity = |v, name| extract_arg::<f64>(v, name, "a velocity [m/s or rad/s]");
            let (vx, vy) = (velocity(vx, "vx")?, velocity(vy, "vy")?);
            let omega = omega.map_or(Ok(0.0), |w| velocity(w, "omega"))?;
            let Some(d) = st.sim.driftwood_mut() else {
                return Err(to_py(Error::arg(
                    "log",
                    log,
                    "a log index, but the scene has no driftwood",
                )));
            };
            let Some(k) = d.slots.log_in(log) else {
                return Err(to_py(Error::arg(
                    "log",
                    log,
                    &format!("the index of a supplied log (0 ≤ log < {n}, and supplied by now)"),
                )));
            };
            if !(vx.is_finite() && vy.is_finite() && omega.is_finite()) {
                return Err(to_py(Error::arg(
                    "vx, vy, omega",
                    format!("{vx}, {vy}, {omega}"),
                    "finite velocities",
                )));
            }
            d.system.set_twist(k, Twist { vx, vy, omega });
            st.changed();
            Ok(())
        }

        /// A Simulation is not pickled or copied (it holds a running model, its open output and
        /// its thread pool): pickle its ``scene`` and build a new one, or continue a run from its
        /// output with ``Simulation.resume``. Raises ArgumentError (pickle, copy, deepcopy).
        fn __reduce__(&self) -> PyResult<PyObject> {
            Err(to_py(Error::arg(
                "Simulation",
                "pickle or copy",
                "a Scene (it pickles): Simulation(sim.scene) builds a new run, Simulation.resume(scene, output) continues one from its checkpoint",
            )))
        }

        fn __repr__(&self, py: Python<'_>) -> String {
            let st = self.lock(py);
            let g = st.sim.grid();
            format!(
                "Simulation({:?}: {} × {} cells, t = {:.3} / {:.3} s, {} steps, {} logs{})",
                st.sim.scene.source,
                g.ni,
                g.nj,
                st.sim.time_s(),
                st.sim.end_s,
                st.sim.steps,
                st.sim.n_log_slots(),
                if st.sim.saved_steps > 0 {
                    format!(", {} steps saved", st.sim.saved_steps)
                } else {
                    String::new()
                }
            )
        }
    }
}
