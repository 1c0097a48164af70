//! Scaling: cost per step against problem size, 1 against 2 threads, and memory per cell and
//! per element. Writes one CSV row per case (`target/scaling.csv`, or the path in
//! `DRIFTWOOD_SCALING_CSV`); `cargo run --release -p driftplot --example scaling_plot` fits
//! the exponents and draws the log–log figure (`scripts/scaling.sh` runs both).
//!
//! * **flow**: the meander channel of `scenes/meander_channel.toml` (second order, Manning
//!   friction, eddy viscosity, no spin-up: every step does the same work) at 100 cells across
//!   and 100 / 300 / 1 000 / 3 000 cells along (10⁴ … 3·10⁵ cells); one step = the CFL step
//!   and both RK stages.
//! * **dem_jam / dem_free**: the synthetic scenes of `benches/dem.rs` (paper logs, 50 elements
//!   each, in a uniform current on 5 m cells): 20 … 6 000 logs (10³ … 3·10⁵ elements); the
//!   jam settles for 0.02 s first. One step = one DEM sub-step of all elements.
//! * **lean_scene / bare_solver**: the meander channel at 1 000 × 100 cells without eddy
//!   viscosity (no trees, piers or logs: friction only), stepped through `Simulation::step`
//!   against the bare solver (`FlowSolver::stable_dt` + `FlowSolver::step` on the same grid,
//!   state and friction term, no model or simulation around it), in alternating rounds on one
//!   thread: the scene should cost what the solver costs.
//!
//! `DRIFTWOOD_BENCH_MILLION=1` adds the 10⁶ cases (10 000 × 100 cells; 20 000 logs =
//! 10⁶ elements, jammed and free; a few minutes more). A command-line filter (a plain
//! substring of the case name, e.g. `flow/` or `dem_jam/1000/`) picks cases, and so do the
//! comma-separated substrings of `DRIFTWOOD_SCALING_FILTER` (e.g. `lean,flow/1000000/`).
//!
//! Cost is measured as wall time and as CPU time of the process (user + system of all
//! threads, `getrusage`): on a shared machine the CPU time is the honest number, and with two
//! threads it includes what the idle worker spends spinning. Memory is the growth of the
//! resident set (VmRSS) from just before a case's model is built to after its first steps,
//! divided by its cells or elements: the state, the grid and metrics and every buffer the
//! solver or the DEM keeps, as the operating system sees them (cases run from small to large
//! and each is dropped before the next, so freed pages are reused and the small cases read
//! low or zero; the large ones are the numbers to quote).
use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use driftcore::dem::FluidField;
use driftcore::{Scene, Simulation};
use std::io::Write;
use std::time::{Duration, Instant};

#[path = "support/dem_scenes.rs"]
mod dem_scenes;
use dem_scenes::{free_drifting, jammed, pools, process_cpu_seconds, rss_bytes};

/// One measured case.
#[derive(Clone, Debug)]
struct Row {
    kind: &'static str,
    size: u64,
    unit: &'static str,
    threads: usize,
    steps: u64,
    wall_s: f64,
    cpu_s: f64,
    rss_delta: i64,
    contacts_per_element: f64,
}

impl Row {
    const HEADER: &'static str = "kind,size,unit,threads,steps,wall_s,cpu_s,wall_per_step_s,cpu_per_step_s,rate_wall,rate_cpu,rss_delta_bytes,bytes_per_unit,contacts_per_element";

    fn csv(&self) -> String {
        let st = self.steps.max(1) as f64;
        let work = self.size as f64 * self.steps as f64;
        format!(
            "{},{},{},{},{},{:.6},{:.6},{:.6e},{:.6e},{:.4e},{:.4e},{},{:.1},{:.3}",
            self.kind,
            self.size,
            self.unit,
            self.threads,
            self.steps,
            self.wall_s,
            self.cpu_s,
            self.wall_s / st,
            self.cpu_s / st,
            work / self.wall_s.max(1e-12),
            work / self.cpu_s.max(1e-12),
            self.rss_delta,
            self.rss_delta as f64 / self.size as f64,
            self.contacts_per_element
        )
    }

    fn print(&self) {
        let work = self.size as f64 * self.steps as f64;
        eprintln!(
            "scaling: {:<12} {:>8} {:<9} threads {}: {:.3e} s wall / {:.3e} s CPU per step; {:.3e} {}-steps per wall s, {:.3e} per CPU s ({} steps); memory {:.0} bytes per {}",
            self.kind,
            self.size,
            self.unit,
            self.threads,
            self.wall_s / self.steps.max(1) as f64,
            self.cpu_s / self.steps.max(1) as f64,
            work / self.wall_s.max(1e-12),
            self.unit,
            work / self.cpu_s.max(1e-12),
            self.steps,
            self.rss_delta as f64 / self.size as f64,
            self.unit
        );
    }
}

fn million() -> bool {
    std::env::var_os("DRIFTWOOD_BENCH_MILLION").is_some()
}

/// Whether the filters select `name`: the command-line filter (criterion's, used here as a
/// plain substring) and the comma-separated substrings of `DRIFTWOOD_SCALING_FILTER`; none =
/// all.
fn selected(name: &str) -> bool {
    let mut filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    if let Ok(v) = std::env::var("DRIFTWOOD_SCALING_FILTER") {
        filters.extend(v.split(',').filter(|f| !f.is_empty()).map(str::to_string));
    }
    filters.is_empty() || filters.iter().any(|f| name.contains(f.as_str()))
}

fn meander(along: usize, across: usize, eddy: bool) -> Simulation {
    let root = env!("CARGO_MANIFEST_DIR");
    let base = Scene::from_path(std::path::Path::new(&format!(
        "{root}/scenes/meander_channel.toml"
    )))
    .expect("scenes/meander_channel.toml");
    let mut scene = base
        .with_override("grid.cells_along", &along.to_string())
        .and_then(|s| s.with_override("grid.cells_across", &across.to_string()))
        .and_then(|s| s.with_override("flow.order", "2"))
        .and_then(|s| s.with_override("initial.spinup_s", "0.0"))
        .and_then(|s| s.with_override("time.end_s", "1e9"))
        .expect("scene overrides");
    if !eddy {
        scene.file.flow.eddy_viscosity = None;
    }
    Simulation::new(scene).expect("meander scene builds")
}

/// Accumulates wall and CPU time of the timed iterations of one case.
#[derive(Default)]
struct Tally {
    steps: u64,
    wall: f64,
    cpu: f64,
}

impl Tally {
    fn time<F: FnMut()>(&mut self, steps: u64, mut f: F) -> Duration {
        let (u0, s0) = process_cpu_seconds();
        let t0 = Instant::now();
        f();
        let el = t0.elapsed();
        let (u1, s1) = process_cpu_seconds();
        self.steps += steps;
        self.wall += el.as_secs_f64();
        self.cpu += (u1 - u0) + (s1 - s0);
        el
    }
}

/// A benchmark group of 10 flat samples over 2 s each, after `warm_up_ms` of warm-up.
fn group<'a>(
    c: &'a mut Criterion,
    name: &str,
    warm_up_ms: u64,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(warm_up_ms))
        .measurement_time(Duration::from_secs(2));
    group
}

fn flow_cases(c: &mut Criterion, rows: &mut Vec<Row>) {
    let mut sizes = vec![(100usize, 100usize), (300, 100), (1000, 100), (3000, 100)];
    if million() {
        sizes.push((10_000, 100));
    }
    let pools = pools();
    let mut group = group(c, "scaling_flow", 300);
    for (along, across) in sizes {
        let cells = (along * across) as u64;
        if !pools
            .iter()
            .any(|(t, _)| selected(&format!("flow/{cells}/{t}thread")))
        {
            continue;
        }
        let rss0 = rss_bytes();
        let mut sim = meander(along, across, true);
        for _ in 0..2 {
            let dt = sim.model.stable_dt();
            sim.model.step(dt).expect("flow step");
        }
        let rss_delta = rss_bytes() as i64 - rss0 as i64;
        group.throughput(Throughput::Elements(cells));
        for (threads, pool) in &pools {
            if !selected(&format!("flow/{cells}/{threads}thread")) {
                continue;
            }
            let mut tally = Tally::default();
            group.bench_function(
                BenchmarkId::new(format!("flow/{cells}"), format!("{threads}thread")),
                |b| {
                    b.iter_custom(|iters| {
                        pool.install(|| {
                            tally.time(iters, || {
                                for _ in 0..iters {
                                    let dt = sim.model.stable_dt();
                                    sim.model.step(dt).expect("flow step");
                                }
                            })
                        })
                    })
                },
            );
            let row = Row {
                kind: "flow",
                size: cells,
                unit: "cell",
                threads: *threads,
                steps: tally.steps,
                wall_s: tally.wall,
                cpu_s: tally.cpu,
                rss_delta,
                contacts_per_element: 0.0,
            };
            row.print();
            rows.push(row);
        }
    }
    group.finish();
}

fn dem_cases(c: &mut Criterion, rows: &mut Vec<Row>) {
    let mut logs = vec![20usize, 60, 200, 600, 2000, 6000];
    if million() {
        logs.push(20_000);
    }
    let pools = pools();
    let mut group = group(c, "scaling_dem", 200);
    for jam in [true, false] {
        let kind = if jam { "dem_jam" } else { "dem_free" };
        for &n_logs in &logs {
            let n_el = n_logs as u64 * 50;
            if !pools
                .iter()
                .any(|(t, _)| selected(&format!("{kind}/{n_el}/{t}thread")))
            {
                continue;
            }
            let rss0 = rss_bytes();
            let (mut dem, field) = if jam {
                jammed(n_logs)
            } else {
                free_drifting(n_logs)
            };
            let mut reaction = vec![[0.0; 2]; field.n_cells()];
            if jam {
                pools[1].1.install(|| {
                    while dem.time_s() < 0.02 {
                        dem.advance(0.005, &field, &mut reaction).expect("settling");
                    }
                });
            } else {
                dem.advance(dem.dt_dem(), &field, &mut reaction)
                    .expect("first step");
            }
            let rss_delta = rss_bytes() as i64 - rss0 as i64;
            // sub-steps per timed call: about 5·10⁵ element sub-steps (≥ 1)
            let per_call = (500_000 / n_el).clamp(1, 100);
            let dt_flow = per_call as f64 * dem.dt_dem();
            group.throughput(Throughput::Elements(n_el * per_call));
            for (threads, pool) in &pools {
                if !selected(&format!("{kind}/{n_el}/{threads}thread")) {
                    continue;
                }
                let (mut tally, mut contacts, mut subs_total) = (Tally::default(), 0.0, 0u64);
                group.bench_function(
                    BenchmarkId::new(format!("{kind}/{n_el}"), format!("{threads}thread")),
                    |b| {
                        b.iter_custom(|iters| {
                            pool.install(|| {
                                let mut subs = 0u64;
                                let mut con = 0.0;
                                let el = tally.time(0, || {
                                    for _ in 0..iters {
                                        let r = dem
                                            .advance(dt_flow, &field, &mut reaction)
                                            .expect("advance");
                                        subs += r.substeps as u64;
                                        con += (r.substeps * (r.contacts + r.boundary_contacts))
                                            as f64;
                                    }
                                });
                                tally.steps += subs;
                                subs_total += subs;
                                contacts += con;
                                el
                            })
                        })
                    },
                );
                let row = Row {
                    kind,
                    size: n_el,
                    unit: "element",
                    threads: *threads,
                    steps: tally.steps,
                    wall_s: tally.wall,
                    cpu_s: tally.cpu,
                    rss_delta,
                    contacts_per_element: contacts / (n_el as f64 * subs_total.max(1) as f64),
                };
                row.print();
                rows.push(row);
            }
        }
    }
    group.finish();
}

/// The flow-only scene through `Simulation::step` against the bare solver, alternating.
fn lean_case(rows: &mut Vec<Row>) {
    if !selected("lean_scene") && !selected("bare_solver") {
        return;
    }
    let (along, across) = (1000usize, 100usize);
    let cells = (along * across) as u64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    let mut scene_sim = meander(along, across, false);
    let bare = meander(along, across, false);
    assert!(
        scene_sim.model.dem.is_none() && scene_sim.model.solver.eddy.is_none(),
        "a flow-only scene"
    );
    let driftcore::model::Model {
        grid,
        mut state,
        mut solver,
        mut time_s,
        ..
    } = bare.model;
    let (mut a, mut b) = (Tally::default(), Tally::default());
    let (rounds, steps) = (8, 10u64);
    let (mut ra, mut rb) = (vec![], vec![]);
    pool.install(|| {
        for round in 0..=rounds {
            let mut one_a = Tally::default();
            one_a.time(steps, || {
                for _ in 0..steps {
                    scene_sim.step().expect("scene step");
                }
            });
            let mut one_b = Tally::default();
            one_b.time(steps, || {
                for _ in 0..steps {
                    let dt = solver.stable_dt(&grid, &state, time_s);
                    solver
                        .step(&grid, &mut state, dt, time_s)
                        .expect("solver step");
                    time_s += dt;
                }
            });
            if round == 0 {
                continue; // warm-up
            }
            for (t, one, r) in [(&mut a, &one_a, &mut ra), (&mut b, &one_b, &mut rb)] {
                t.steps += one.steps;
                t.wall += one.wall;
                t.cpu += one.cpu;
                r.push(cells as f64 * one.steps as f64 / one.cpu.max(1e-12));
            }
        }
    });
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|x, y| x.total_cmp(y));
        v[v.len() / 2]
    };
    let (ma, mb) = (median(&mut ra), median(&mut rb));
    eprintln!(
        "scaling: lean scene (Simulation::step, friction only) {ma:.3e} cell updates per CPU s, bare solver {mb:.3e} (medians of {rounds} alternating rounds of {steps} steps; ratio {:.3})",
        ma / mb
    );
    for (kind, t) in [("lean_scene", a), ("bare_solver", b)] {
        let row = Row {
            kind,
            size: cells,
            unit: "cell",
            threads: 1,
            steps: t.steps,
            wall_s: t.wall,
            cpu_s: t.cpu,
            rss_delta: 0,
            contacts_per_element: 0.0,
        };
        row.print();
        rows.push(row);
    }
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let mut rows = vec![];
    lean_case(&mut rows);
    flow_cases(&mut c, &mut rows);
    dem_cases(&mut c, &mut rows);
    c.final_summary();
    if rows.is_empty() {
        return;
    }
    let path = std::env::var("DRIFTWOOD_SCALING_CSV")
        .unwrap_or_else(|_| format!("{}/target/scaling.csv", env!("CARGO_MANIFEST_DIR")));
    let mut out = std::fs::File::create(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    writeln!(out, "{}", Row::HEADER).expect("write");
    for r in &rows {
        writeln!(out, "{}", r.csv()).expect("write");
    }
    eprintln!("scaling: wrote {} rows to {path}", rows.len());
}
