//! Long calls that Ctrl-C can stop. Python runs its signal handlers on the main thread only,
//! and only when that thread asks (`check_signals`); a call that held it inside Rust for
//! minutes would ignore Ctrl-C until the end. So the work goes on a worker thread, with a
//! stop flag it checks every flow step, and the calling thread waits with the GIL released,
//! checking for signals every 50 ms: on one, it sets the flag, waits for the worker to stop
//! after its current step, and returns the signal's exception (KeyboardInterrupt).
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Runs `work(stop)` on a worker thread as above; `tick(py, finished)` is called on the
/// calling thread, with the GIL, at every check and once more when the work has finished.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
    mut tick: impl FnMut(Python<'_>, bool),
) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let finished = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let out = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let out = work(&stop);
            finished.store(true, Ordering::Release);
            out
        });
        loop {
            let over = finished.load(Ordering::Acquire);
            tick(py, over);
            if over {
                break;
            }
            py.allow_threads(|| std::thread::sleep(Duration::from_millis(50)));
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    signal = Some(e);
                    stop.store(true, Ordering::Relaxed);
                }
            }
        }
        py.allow_threads(|| worker.join().expect("the worker thread does not panic"))
    });
    match signal {
        Some(e) => Err(e),
        None => Ok(out),
    }
}
