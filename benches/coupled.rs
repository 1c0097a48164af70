//! The coupled paper scene, `scenes/paper/meander_piers.toml` (meandering channel, four piers,
//! 100 logs of 10 m × 0.2 m, 5 000 elements), run after its spin-up for some simulated
//! seconds on 1 and 2 threads, with the DEM's savings (local time steps, sleeping islands,
//! kept samples and the sub-step of the lightest body pair, `dem.local_steps`, `dem.sleep`,
//! `dem.resample_cells` and `dem.step_mass`, the defaults)
//! and, in the same run, without
//! them (the uniform sub-step reference). Prints per run: wall and CPU seconds (user +
//! system, all threads: the honest number on a shared machine) per simulated second of the
//! coupled run (spin-up excluded), the DEM's share, element sub-steps per wall second, the
//! DEM phases (`driftcore::dem::DemTimings`), then the speed-up over the reference and the
//! final diagnostics of both. Not a criterion bench: one run per case, as the run summary of
//! the CLI would give it.
//!
//!   cargo bench --bench coupled
//!
//! Environment: `DRIFTWOOD_BENCH_COUPLED_S` simulated seconds after the spin-up (default 10;
//! `end` = the scene's own end time), `DRIFTWOOD_BENCH_THREADS` thread counts (default
//! `1,2`), `DRIFTWOOD_BENCH_SPINUP_S` overrides the scene's spin-up (e.g. a short one under
//! callgrind), `DRIFTWOOD_BENCH_SCENE` other scene files (comma-separated),
//! `DRIFTWOOD_BENCH_REFERENCE=0` skips the reference runs, `DRIFTWOOD_BENCH_SET` overrides
//! scene keys as `--set` does (`;`-separated `key=value`, e.g. the reduced scenes of
//! `tests/paper_scenes.rs`), `DRIFTWOOD_BENCH_WINDOW_S` prints where the run goes per window of
//! that many simulated seconds (wall, element sub-steps, the sub-step, logs taking the contact
//! sub-steps, free and asleep).
use driftcore::{Scene, Simulation};
use std::time::Instant;

/// (user + system) CPU seconds of this process (all threads), Linux; 0 elsewhere.
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let Some(p) = stat.rfind(')') else {
        return 0.0;
    };
    let f: Vec<&str> = stat[p + 2..].split_whitespace().collect();
    let tick = |k: usize| f.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn env_or(key: &str, default: &str) -> String {
    std::env::var(key).unwrap_or_else(|_| default.to_string())
}

fn main() {
    // `cargo bench` passes `--bench` (and maybe a filter): nothing to select here
    let root = env!("CARGO_MANIFEST_DIR");
    let paths = env_or(
        "DRIFTWOOD_BENCH_SCENE",
        &format!("{root}/scenes/paper/meander_piers.toml"),
    );
    let secs = env_or("DRIFTWOOD_BENCH_COUPLED_S", "10");
    let threads: Vec<usize> = env_or("DRIFTWOOD_BENCH_THREADS", "1,2")
        .split(',')
        .map(|t| t.trim().parse().expect("DRIFTWOOD_BENCH_THREADS: e.g. 1,2"))
        .collect();
    let spinup = std::env::var("DRIFTWOOD_BENCH_SPINUP_S").ok();
    let reference = env_or("DRIFTWOOD_BENCH_REFERENCE", "1") != "0";
    let set = env_or("DRIFTWOOD_BENCH_SET", "");
    let overrides: Vec<(&str, &str)> = set
        .split(';')
        .filter(|kv| !kv.trim().is_empty())
        .map(|kv| {
            kv.split_once('=')
                .map(|(k, v)| (k.trim(), v.trim()))
                .expect("DRIFTWOOD_BENCH_SET: key=value;key=value")
        })
        .collect();
    for path in paths.split(',').map(str::trim) {
        for &n in &threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("thread pool");
            let fast =
                pool.install(|| one_run(path, &secs, spinup.as_deref(), &overrides, n, true));
            if !reference {
                continue;
            }
            let slow =
                pool.install(|| one_run(path, &secs, spinup.as_deref(), &overrides, n, false));
            eprintln!(
                "  {path} {n} thread(s): {:.4} s wall per simulated s with the savings, {:.4} without: speed-up {:.2}x (CPU {:.4} vs {:.4}: {:.2}x)",
                fast.wall_per_s,
                slow.wall_per_s,
                slow.wall_per_s / fast.wall_per_s,
                fast.cpu_per_s,
                slow.cpu_per_s,
                slow.cpu_per_s / fast.cpu_per_s
            );
            for ((name, a), (_, b)) in fast.diagnostics.iter().zip(&slow.diagnostics) {
                eprintln!("    {name}: {a} with the savings, {b} without");
            }
        }
    }
}

/// What one run measured.
struct Measured {
    wall_per_s: f64,
    cpu_per_s: f64,
    diagnostics: Vec<(String, f64)>,
}

fn one_run(
    path: &str,
    secs: &str,
    spinup: Option<&str>,
    overrides: &[(&str, &str)],
    n: usize,
    savings: bool,
) -> Measured {
    let mut scene =
        Scene::from_path(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    for (k, v) in overrides {
        scene = scene
            .with_override(k, v)
            .unwrap_or_else(|e| panic!("DRIFTWOOD_BENCH_SET {k}={v}: {e}"));
    }
    if secs != "end" {
        scene = scene.with_override("time.end_s", secs).expect("time.end_s");
    }
    if let Some(s) = spinup {
        scene = scene
            .with_override("initial.spinup_s", s)
            .expect("initial.spinup_s");
    }
    for key in ["dem.local_steps", "dem.sleep"] {
        scene = scene
            .with_override(key, &savings.to_string())
            .expect("dem switches");
    }
    if !savings {
        scene = scene
            .with_override("dem.resample_cells", "0")
            .expect("dem.resample_cells");
        scene = scene
            .with_override("dem.step_mass", "\"element\"")
            .expect("dem.step_mass");
        scene = scene
            .with_override("dem.bounded_damping", "false")
            .expect("dem.bounded_damping");
    }
    let setup = Instant::now();
    let mut sim = Simulation::new(scene).unwrap_or_else(|e| panic!("{path}: {e}"));
    let setup_s = setup.elapsed().as_secs_f64();
    let end = sim.end_s;
    let dem0 = dem_timings(&sim);
    let flow0 = sim.model.timing.flow_s;
    let (cpu0, wall0) = (process_cpu_seconds(), Instant::now());
    let t_start = sim.model.time_s;
    // logs per flow step: live (floating or grounded), free (long steps), asleep
    let (mut live, mut free, mut asleep, mut steps) = (0usize, 0usize, 0usize, 0usize);
    let window: Option<f64> = std::env::var("DRIFTWOOD_BENCH_WINDOW_S")
        .ok()
        .map(|w| w.parse().expect("DRIFTWOOD_BENCH_WINDOW_S: seconds"));
    let mut win = Window::start(&sim, t_start);
    while sim.model.time_s < end - 1e-9 {
        sim.step().unwrap_or_else(|e| panic!("{path}: {e}"));
        if let Some(d) = sim.model.dem.as_ref() {
            let r = &d.last_report;
            live += r.floating + r.grounded;
            free += r.free_logs;
            asleep += r.asleep_logs;
            steps += 1;
            win.add(r);
        }
        if let Some(w) = window {
            if sim.model.time_s >= win.t0 + w - 1e-9 || sim.model.time_s >= end - 1e-9 {
                win.print(&sim);
                win = Window::start(&sim, sim.model.time_s);
            }
        }
    }
    let wall = wall0.elapsed().as_secs_f64();
    let cpu = process_cpu_seconds() - cpu0;
    let sim_s = sim.model.time_s - t_start;
    let dem = dem_timings(&sim) - dem0;
    let flow = sim.model.timing.flow_s - flow0;
    let n_el = sim.model.dem.as_ref().map_or(0, |d| d.system.n_elements());
    let tag = if savings { "savings" } else { "reference" };
    eprintln!(
        "coupled/{n}thread/{tag}: {path}: {sim_s:.2} s simulated, {} flow steps, {n_el} elements (setup and spin-up {setup_s:.1} s wall)",
        sim.steps
    );
    eprintln!(
        "  wall {wall:.3} s = {:.4} s per simulated s; CPU {cpu:.3} s = {:.4} per simulated s; flow {:.3} s, DEM {:.3} s ({:.1} %)",
        wall / sim_s,
        cpu / sim_s,
        flow,
        dem.total_s(),
        100.0 * dem.total_s() / wall
    );
    eprintln!(
        "  {:.3e} element sub-steps per wall s ({} sub-steps, {:.3e} element sub-steps)",
        dem.element_substeps as f64 / wall,
        dem.substeps,
        dem.element_substeps as f64
    );
    eprintln!("  {}", dem.summary());
    if steps > 0 {
        let per = |v: usize| v as f64 / steps as f64;
        eprintln!(
            "  logs per flow step: {:.1} live, {:.1} free, {:.1} asleep, {:.1} taking the contact sub-steps",
            per(live),
            per(free),
            per(asleep),
            per(live.saturating_sub(free + asleep))
        );
    }
    let diagnostics = sim
        .diagnostics_now()
        .into_iter()
        .filter(|d| {
            [
                "logs_trapped",
                "logs_passed",
                "largest_jam",
                "accumulation_rate",
                "backwater_rise",
            ]
            .contains(&d.name)
        })
        .map(|d| (d.name.to_string(), d.value))
        .collect();
    Measured {
        wall_per_s: wall / sim_s,
        cpu_per_s: cpu / sim_s,
        diagnostics,
    }
}

/// The DEM's counts so far (zero without logs).
fn dem_timings(sim: &Simulation) -> driftcore::dem::DemTimings {
    sim.model
        .dem
        .as_ref()
        .map(|d| d.timings())
        .unwrap_or_default()
}

/// What the DEM did over a window of simulated time (`DRIFTWOOD_BENCH_WINDOW_S`).
struct Window {
    t0: f64,
    wall0: Instant,
    substeps0: u64,
    free0: u64,
    steps: usize,
    contact: usize,
    free: usize,
    asleep: usize,
    dt_min: f64,
    dt_max: f64,
}

impl Window {
    fn start(sim: &Simulation, t0: f64) -> Window {
        let t = dem_timings(sim);
        Window {
            t0,
            wall0: Instant::now(),
            substeps0: t.element_substeps,
            free0: t.free_element_steps,
            steps: 0,
            contact: 0,
            free: 0,
            asleep: 0,
            dt_min: f64::INFINITY,
            dt_max: 0.0,
        }
    }

    fn add(&mut self, r: &driftcore::dem::StepReport) {
        self.steps += 1;
        let live = r.floating + r.grounded;
        self.contact += live.saturating_sub(r.free_logs + r.asleep_logs);
        self.free += r.free_logs;
        self.asleep += r.asleep_logs;
        if r.substeps > 0 {
            self.dt_min = self.dt_min.min(r.dt_sub);
            self.dt_max = self.dt_max.max(r.dt_sub);
        }
    }

    fn print(&self, sim: &Simulation) {
        let t = dem_timings(sim);
        let per = |v: usize| v as f64 / self.steps.max(1) as f64;
        eprintln!(
            "  window {:.0}-{:.0} s: wall {:.2} s, {:.3e} element sub-steps, {:.3e} long element steps, sub-step {:.3e}-{:.3e} s, logs per flow step {:.1} contact, {:.1} free, {:.1} asleep",
            self.t0,
            sim.model.time_s,
            self.wall0.elapsed().as_secs_f64(),
            (t.element_substeps - self.substeps0) as f64,
            (t.free_element_steps - self.free0) as f64,
            self.dt_min,
            self.dt_max,
            per(self.contact),
            per(self.free),
            per(self.asleep)
        );
    }
}
