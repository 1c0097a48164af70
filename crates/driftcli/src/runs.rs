//! Runs many (scene, seed) jobs in parallel with one line per finished run on stderr: what
//! `compare` and `ensemble` share.
use driftcore::ensemble::{self, RunOutcome, RunSpec};
use driftcore::Scene;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs `jobs` (see [`ensemble::run_many`]); `label(k)` names job k in its progress line.
pub fn run_jobs(
    jobs: &[(&Scene, RunSpec)],
    label: impl Fn(usize) -> String + Sync,
    quiet: bool,
) -> Vec<RunOutcome> {
    let total = jobs.len();
    let finished = AtomicUsize::new(0);
    ensemble::run_many(jobs, |k, o| {
        let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
        if quiet {
            return;
        }
        let label = label(k);
        match &o.error {
            None => eprintln!(
                "[{n}/{total}] {label} seed {}: accumulation rate {:.3}, trapped {} of {}, backwater rise {:.3} m, {:.1} s wall",
                o.seed, o.accumulation_rate, o.logs_trapped, o.logs_supplied, o.backwater_rise_m, o.wall_s
            ),
            Some(e) => eprintln!("[{n}/{total}] {label} seed {}: failed: {e}", o.seed),
        }
    })
}
