//! Many runs of one scene: the same scene over several seeds of the driftwood supply, and
//! over parameter points of a sweep (any scene keys, [`sweep`]), run in parallel, each
//! reduced to the numbers the paper reports — final accumulation rate, logs trapped and
//! passed, backwater rise — and summarised per point as a trapping probability with its
//! confidence interval ([`stats`]). Trapping is random (the paper: "the fundamental aspect of
//! the motion of driftwood is probabilistic"), so a single run says little.
//!
//! A run's result depends only on its scene, overrides and seed: the DEM and the flow are
//! bitwise independent of the number of threads, and runs whose scenes differ only in
//! `[driftwood]` and `[dem]` start from one shared spin-up ([`FlowStart`]) that is bitwise the one each
//! would make alone. So running runs side by side, one after the other, or on other machines
//! gives exactly the same rows.
pub(crate) mod stats;
pub(crate) mod sweep;
pub(crate) mod table;

pub use stats::{
    probability_curves, ratio_of_means, summarise, wilson, Curve, PointSummary, Spread,
};
pub use sweep::Sweep;
pub use table::{csv_columns, write_csv, write_summary_csv};

use crate::error::{Error, Result};
use crate::scene::{OverrideFrom, Scene};
use crate::simulation::{FlowStart, Simulation};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// One run: the seed (`driftwood.seed`) and scene keys to set before it (`--set` syntax:
/// dotted key, TOML value).
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    pub seed: u64,
    pub overrides: Vec<(String, String)>,
    /// Where the overrides were given, for the messages of their errors.
    pub from: OverrideFrom,
}

/// What one run ended with. `error` is set (and the numbers NaN) when the run failed; a
/// failed run does not stop the others.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    pub seed: u64,
    pub overrides: Vec<(String, String)>,
    /// Trapped / supplied at the end (DESIGN §4: a log is trapped when its contact cluster
    /// touches a pier or tree and it moves slower than `driftwood.trapped_speed_ms`).
    pub accumulation_rate: f64,
    pub logs_supplied: f64,
    pub logs_trapped: f64,
    pub logs_passed: f64,
    /// Largest rise of the centreline level over the run without logs at the end [m] (NaN
    /// when the scene sets `output.backwater_reference = false`).
    pub backwater_rise_m: f64,
    /// Where along the centreline that rise is [m].
    pub backwater_rise_s_m: f64,
    /// Logs in the largest contact cluster that touches a pier or tree at the end (the
    /// `largest_jam` diagnostic).
    pub largest_jam: f64,
    pub simulated_s: f64,
    /// Wall time of the run after its spin-up [s].
    pub wall_s: f64,
    /// Wall time of the spin-up it started from [s] (shared by the runs of a point).
    pub spinup_wall_s: f64,
    pub error: Option<String>,
}

/// Names of the numbers of a [`RunOutcome`] ([`RunOutcome::numbers`]), in their order.
pub(crate) const OUTCOME_NUMBERS: [&str; 10] = [
    "accumulation_rate",
    "logs_supplied",
    "logs_trapped",
    "logs_passed",
    "backwater_rise_m",
    "backwater_rise_s_m",
    "largest_jam",
    "simulated_s",
    "wall_s",
    "spinup_wall_s",
];

impl RunOutcome {
    /// The numbers of the outcome, named by [`OUTCOME_NUMBERS`] (the columns of the runs CSV
    /// between `overrides` and `error`, and the keys of the Python records).
    pub fn numbers(&self) -> impl Iterator<Item = (&'static str, f64)> {
        let values = [
            self.accumulation_rate,
            self.logs_supplied,
            self.logs_trapped,
            self.logs_passed,
            self.backwater_rise_m,
            self.backwater_rise_s_m,
            self.largest_jam,
            self.simulated_s,
            self.wall_s,
            self.spinup_wall_s,
        ];
        OUTCOME_NUMBERS.into_iter().zip(values)
    }

    fn failed(spec: &RunSpec, wall_s: f64, e: &Error) -> RunOutcome {
        RunOutcome {
            seed: spec.seed,
            overrides: spec.overrides.clone(),
            accumulation_rate: f64::NAN,
            logs_supplied: f64::NAN,
            logs_trapped: f64::NAN,
            logs_passed: f64::NAN,
            backwater_rise_m: f64::NAN,
            backwater_rise_s_m: f64::NAN,
            largest_jam: f64::NAN,
            simulated_s: f64::NAN,
            wall_s,
            spinup_wall_s: f64::NAN,
            error: Some(e.to_string()),
        }
    }
}

/// The scene of one run: `scene` with the spec's overrides and seed.
pub(crate) fn scene_of(scene: &Scene, spec: &RunSpec) -> Result<Scene> {
    let mut s = scene.clone();
    for (k, v) in &spec.overrides {
        s = s.with_override_from(k, v, spec.from)?;
    }
    if s.file.driftwood.is_none() {
        return Err(Error::arg(
            "driftwood",
            "(missing)",
            "a scene with a [driftwood] table: runs over seeds vary the log supply",
        ));
    }
    s.with_override("driftwood.seed", &spec.seed.to_string())
}

/// Checks that a spec gives a valid scene ([`Scene::validate`]: keys and values, grid and
/// logs built; no spin-up, nothing run), so that a batch can refuse a bad value before its
/// first long run.
pub fn check(scene: &Scene, spec: &RunSpec) -> Result<()> {
    scene_of(scene, spec)?.validate()
}

/// Runs one spec to the scene's end time, with its own spin-up, without output.
#[cfg(test)]
pub(crate) fn run_one(scene: &Scene, spec: &RunSpec) -> RunOutcome {
    let started = Instant::now();
    match scene_of(scene, spec).and_then(|s| run_scene(s, spec, None, &AtomicBool::new(false))) {
        Ok(o) => o,
        Err(e) => RunOutcome::failed(spec, started.elapsed().as_secs_f64(), &e),
    }
}

fn run_scene(
    scene: Scene,
    spec: &RunSpec,
    start: Option<&FlowStart>,
    stop: &AtomicBool,
) -> Result<RunOutcome> {
    let started = Instant::now();
    let mut sim = match start {
        Some(st) => Simulation::from_flow_start(scene, st)?,
        None => Simulation::new_until(scene, stop)?,
    };
    let spinup_wall_s = sim.spinup.map_or(0.0, |s| s.wall_s);
    let own_spinup = if start.is_some() { 0.0 } else { spinup_wall_s };
    sim.run(|_| !stop.load(Ordering::Relaxed))?;
    let now = sim.diagnostics_now();
    let get = |name: &str| {
        now.iter()
            .find(|d| d.name == name)
            .map_or(f64::NAN, |d| d.value)
    };
    Ok(RunOutcome {
        seed: spec.seed,
        overrides: spec.overrides.clone(),
        accumulation_rate: get("accumulation_rate"),
        logs_supplied: get("logs_supplied"),
        logs_trapped: get("logs_trapped"),
        logs_passed: get("logs_passed"),
        backwater_rise_m: get("backwater_rise"),
        backwater_rise_s_m: get("backwater_rise_s"),
        largest_jam: get("largest_jam"),
        simulated_s: sim.model.time_s,
        wall_s: started.elapsed().as_secs_f64() - own_spinup,
        spinup_wall_s,
        error: None,
    })
}

/// Runs every (scene, spec) job, in parallel, and returns the outcomes in the order of
/// `jobs`. Jobs whose scenes differ only in `[driftwood]` and `[dem]` share one spin-up (made first, in
/// parallel over the distinct flows). `done(k, outcome)` is called as job k finishes (from
/// the worker thread).
pub fn run_many(
    jobs: &[(&Scene, RunSpec)],
    done: impl Fn(usize, &RunOutcome) + Sync,
) -> Vec<RunOutcome> {
    run_many_until(jobs, done, &AtomicBool::new(false))
}

/// [`run_many`] that stops when `stop` is set (e.g. on Ctrl-C, from another thread): the
/// running spin-ups and runs end after their current step and the rest do not start; their
/// rows carry an "interrupted" error.
pub fn run_many_until(
    jobs: &[(&Scene, RunSpec)],
    done: impl Fn(usize, &RunOutcome) + Sync,
    stop: &AtomicBool,
) -> Vec<RunOutcome> {
    let scenes: Vec<Result<Scene>> = jobs.par_iter().map(|(s, spec)| scene_of(s, spec)).collect();
    // One spin-up per distinct flow.
    let mut keys: Vec<String> = Vec::new();
    let mut first: Vec<usize> = Vec::new();
    let flow_of: Vec<Option<usize>> = scenes
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let key = FlowStart::key(s.as_ref().ok()?);
            Some(keys.iter().position(|x| *x == key).unwrap_or_else(|| {
                keys.push(key);
                first.push(k);
                keys.len() - 1
            }))
        })
        .collect();
    let starts: Vec<Result<FlowStart>> = first
        .par_iter()
        .map(|&k| FlowStart::of_until(scenes[k].as_ref().expect("keyed scenes built"), stop))
        .collect();
    jobs.par_iter()
        .enumerate()
        .map(|(k, (_, spec))| {
            let started = Instant::now();
            let failed = |e: &Error| RunOutcome::failed(spec, started.elapsed().as_secs_f64(), e);
            let o = match (&scenes[k], flow_of[k]) {
                _ if stop.load(Ordering::Relaxed) => failed(&Error::Interrupted { time_s: 0.0 }),
                (Ok(scene), Some(f)) => match &starts[f] {
                    Ok(start) => run_scene(scene.clone(), spec, Some(start), stop)
                        .unwrap_or_else(|e| failed(&e)),
                    Err(e) => failed(e),
                },
                (Err(e), _) => failed(e),
                (Ok(_), None) => unreachable!("every built scene has a flow key"),
            };
            done(k, &o);
            o
        })
        .collect()
}

/// Specs for seeds `first .. first + n`, each with the same overrides.
pub fn seed_specs(first: u64, n: usize, overrides: &[(String, String)]) -> Vec<RunSpec> {
    (0..n as u64)
        .map(|k| RunSpec {
            seed: first + k,
            overrides: overrides.to_vec(),
            from: OverrideFrom::CommandLine,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scene(name: &str) -> Scene {
        Scene::from_path(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../scenes")
                .join(name),
        )
        .unwrap()
    }

    #[test]
    fn a_scene_without_driftwood_is_refused_with_the_key() {
        let o = run_one(&scene("straight_channel.toml"), &seed_specs(1, 1, &[])[0]);
        let e = o.error.expect("an error");
        assert!(e.contains("driftwood"), "{e}");
        assert!(o.accumulation_rate.is_nan());
    }

    /// The pier-pair scene, short: a shared spin-up gives bitwise the rows of each run
    /// spinning up alone, and a bad value fails its own rows only.
    #[test]
    fn shared_spinup_gives_the_rows_of_separate_runs_and_failures_stay_in_their_rows() {
        let base = scene("ensemble/pier_pair.toml")
            .with_override("time.end_s", "4.0")
            .and_then(|s| s.with_override("initial.spinup_s", "20.0"))
            .unwrap();
        let sweep = Sweep::from_pairs(&[(
            "driftwood.classes[0].length_m".to_string(),
            "3.0,-1.0,6.0".to_string(),
        )])
        .unwrap();
        let specs = sweep.specs(1, 2);
        let jobs: Vec<(&Scene, RunSpec)> = specs.iter().map(|s| (&base, s.clone())).collect();
        let together = run_many(&jobs, |_, _| {});
        assert_eq!(together.len(), 6);
        for (k, o) in together.iter().enumerate() {
            let bad = o.overrides[0].1 == "-1.0";
            assert_eq!(o.error.is_some(), bad, "row {k}: {:?}", o.error);
            if bad {
                assert!(
                    o.error.as_ref().unwrap().contains("length_m"),
                    "{:?}",
                    o.error
                );
                continue;
            }
            let alone = run_one(&base, &specs[k]);
            assert!(alone.error.is_none(), "{:?}", alone.error);
            assert_eq!(o.seed, alone.seed);
            assert_eq!(o.simulated_s.to_bits(), alone.simulated_s.to_bits());
            assert_eq!(o.logs_supplied, 1.0);
            // Every diagnostic the row keeps, bitwise.
            for (a, b) in [
                (o.accumulation_rate, alone.accumulation_rate),
                (o.logs_trapped, alone.logs_trapped),
                (o.logs_passed, alone.logs_passed),
            ] {
                assert_eq!(a.to_bits(), b.to_bits(), "row {k}");
            }
            assert!(o.spinup_wall_s > 0.0 && o.spinup_wall_s.is_finite());
        }
        // The whole state behind a row: every diagnostic (volume, log momentum, drag impulse,
        // ...) and the depth field, bitwise, from a shared spin-up and from its own.
        let one = scene_of(&base, &specs[0]).unwrap();
        let start = FlowStart::of(&scene_of(&base, &specs[1]).unwrap()).unwrap();
        let mut shared = Simulation::from_flow_start(one.clone(), &start).unwrap();
        let mut own = Simulation::new(one).unwrap();
        shared.run(|_| true).unwrap();
        own.run(|_| true).unwrap();
        let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
        assert_eq!(shared.diagnostics_now().len(), own.diagnostics_now().len());
        for (a, b) in shared.diagnostics_now().iter().zip(own.diagnostics_now()) {
            assert_eq!((a.name, a.value.to_bits()), (b.name, b.value.to_bits()));
        }
        assert_eq!(
            bits(shared.model.state.h.clone()),
            bits(own.model.state.h.clone())
        );
        let (a, b) = (
            &shared.model.dem.as_ref().unwrap().system,
            &own.model.dem.as_ref().unwrap().system,
        );
        assert_eq!(a.n_logs(), 1);
        assert_eq!(format!("{:?}", a.pose(0)), format!("{:?}", b.pose(0)));
        assert_eq!(format!("{:?}", a.twist(0)), format!("{:?}", b.twist(0)));
        // A start made for another flow is refused.
        let other = one_with(&base, "boundaries.upstream.discharge_m3s", "15.0");
        let e = Simulation::from_flow_start(other, &start).unwrap_err();
        assert!(e.to_string().contains("flow start"), "{e}");
    }

    fn one_with(base: &Scene, key: &str, value: &str) -> Scene {
        scene_of(
            &base.with_override(key, value).unwrap(),
            &seed_specs(1, 1, &[])[0],
        )
        .unwrap()
    }
}
