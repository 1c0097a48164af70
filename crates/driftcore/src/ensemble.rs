//! Many runs of one scene: the same scene over several seeds of the driftwood supply (and
//! any scene keys set per run), run in parallel, each reduced to the numbers the paper
//! reports — final accumulation rate, logs trapped and passed, backwater rise. Trapping is
//! random (the paper: "the fundamental aspect of the motion of driftwood is probabilistic"),
//! so a single run says little; the spread over seeds says how much.
//!
//! A run's result depends only on its scene, overrides and seed: the DEM and the flow are
//! bitwise independent of the number of threads, so running runs side by side (rayon, one
//! task per run) gives exactly the rows of running them one after the other.
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::simulation::Simulation;
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// One run: the seed (`driftwood.seed`) and scene keys to set before it (`--set` syntax:
/// dotted key, TOML value).
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    pub seed: u64,
    pub overrides: Vec<(String, String)>,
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
    /// Largest rise of the centreline level over the run without logs at the end [m].
    pub backwater_rise_m: f64,
    /// Where along the centreline that rise is [m].
    pub backwater_rise_s_m: f64,
    pub simulated_s: f64,
    /// Wall time of the run, spin-up included [s].
    pub wall_s: f64,
    pub error: Option<String>,
}

impl RunOutcome {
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
            simulated_s: f64::NAN,
            wall_s,
            error: Some(e.to_string()),
        }
    }
}

/// The scene of one run: `scene` with the spec's overrides and seed.
pub fn scene_of(scene: &Scene, spec: &RunSpec) -> Result<Scene> {
    let mut s = scene.clone();
    for (k, v) in &spec.overrides {
        s = s.with_override(k, v)?;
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

/// Checks that a spec gives a scene that builds (keys and values validated, grid and logs
/// built; no spin-up, nothing run), so that a batch can refuse a bad value before its first
/// long run.
pub fn check(scene: &Scene, spec: &RunSpec) -> Result<()> {
    crate::scene::build::build_model(&scene_of(scene, spec)?).map(|_| ())
}

/// Runs one spec to the scene's end time, without output.
pub fn run_one(scene: &Scene, spec: &RunSpec) -> RunOutcome {
    let started = Instant::now();
    match run_inner(scene, spec, started) {
        Ok(o) => o,
        Err(e) => RunOutcome::failed(spec, started.elapsed().as_secs_f64(), &e),
    }
}

fn run_inner(scene: &Scene, spec: &RunSpec, started: Instant) -> Result<RunOutcome> {
    let mut sim = Simulation::new(scene_of(scene, spec)?)?;
    sim.run(|_| true)?;
    let names = sim.diagnostics_series();
    let row = sim.diagnostics_row();
    let get = |name: &str| {
        names
            .iter()
            .position(|(n, _)| *n == name)
            .map_or(f64::NAN, |k| row[k])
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
        simulated_s: sim.model.time_s,
        wall_s: started.elapsed().as_secs_f64(),
        error: None,
    })
}

/// Runs every (scene, spec) job, in parallel, and returns the outcomes in the order of
/// `jobs`. `done(k, outcome)` is called as job k finishes (from the worker thread).
pub fn run_many(
    jobs: &[(&Scene, RunSpec)],
    done: impl Fn(usize, &RunOutcome) + Sync,
) -> Vec<RunOutcome> {
    jobs.par_iter()
        .enumerate()
        .map(|(k, (scene, spec))| {
            let o = run_one(scene, spec);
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
        })
        .collect()
}

/// Mean, sample standard deviation and range of the finite values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator); NaN for n < 2.
    pub sd: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: impl IntoIterator<Item = f64>) -> Spread {
        let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = if n >= 2 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            f64::NAN
        };
        Spread {
            n,
            mean,
            sd,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = f.precision().unwrap_or(3);
        write!(
            f,
            "{:.p$} ± {:.p$} (range {:.p$} .. {:.p$}, n = {})",
            self.mean, self.sd, self.min, self.max, self.n
        )
    }
}

/// Column names of [`write_csv`], after the `label` column.
pub const CSV_COLUMNS: &[&str] = &[
    "seed",
    "overrides",
    "accumulation_rate",
    "logs_supplied",
    "logs_trapped",
    "logs_passed",
    "backwater_rise_m",
    "backwater_rise_s_m",
    "simulated_s",
    "wall_s",
    "error",
];

/// Writes one row per outcome, `label` naming the scene or group of each, to `path` (written
/// to a temporary file beside it and renamed, so a failure leaves an older file intact).
pub fn write_csv(path: &Path, rows: &[(String, RunOutcome)]) -> Result<()> {
    let err = |e: std::io::Error| Error::Output {
        path: path.to_path_buf(),
        message: format!("cannot write the runs CSV: {e}"),
    };
    let tmp = path.with_extension("csv.partial");
    let mut text = format!("label,{}\n", CSV_COLUMNS.join(","));
    for (label, o) in rows {
        let overrides: Vec<String> = o
            .overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            quote(label),
            o.seed,
            quote(&overrides.join(";")),
            o.accumulation_rate,
            o.logs_supplied,
            o.logs_trapped,
            o.logs_passed,
            o.backwater_rise_m,
            o.backwater_rise_s_m,
            o.simulated_s,
            o.wall_s,
            quote(o.error.as_deref().unwrap_or(""))
        ));
    }
    let mut f = std::fs::File::create(&tmp).map_err(err)?;
    f.write_all(text.as_bytes()).map_err(err)?;
    f.sync_all().map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// A CSV field, quoted when it holds a comma, quote or line break.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_of_known_values() {
        let s = Spread::of([1.0, 2.0, 3.0, 4.0, f64::NAN]);
        assert_eq!(s.n, 4);
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!((s.min, s.max), (1.0, 4.0));
        assert!(Spread::of([7.0]).sd.is_nan());
    }

    #[test]
    fn quoting_keeps_fields_apart() {
        assert_eq!(quote("a"), "a");
        assert_eq!(quote("a,b"), "\"a,b\"");
        assert_eq!(quote("say \"x\""), "\"say \"\"x\"\"\"");
    }

    #[test]
    fn a_scene_without_driftwood_is_refused_with_the_key() {
        let scene = Scene::from_path(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/straight_channel.toml"),
        )
        .unwrap();
        let o = run_one(&scene, &seed_specs(1, 1, &[])[0]);
        let e = o.error.expect("an error");
        assert!(e.contains("driftwood"), "{e}");
        assert!(o.accumulation_rate.is_nan());
    }
}
