//! DEM throughput in element sub-steps per second: one element advanced by one DEM sub-step
//! (contacts, rigid-body update with implicit drag, element rebuild and fluid sample, and the
//! cell and neighbour lists when they are rebuilt), i.e. elements × sub-steps / time;
//! criterion reports it as elements/s. Each case also prints a one-line summary on stderr for
//! docs/performance.md: the rate per wall second, the rate per CPU second of the process (user +
//! system, all threads: the honest number on a shared machine, and the one that shows
//! spinning workers, with the system share), contacts per second (element–element pairs +
//! element–pier/wall contacts in contact, × sub-steps) and how often the neighbour list was
//! rebuilt. A `jam/5000/1thread` filter (no regex metacharacters needed) runs one case; `/5000/`
//! all the 5 000-element ones.
//!
//! Logs are the paper's: 10 m × 0.2 m stems of σ/ρ = 0.7, 50 elements each, default contact
//! parameters (k_n = 10⁷ N/m, so dt_dem ≈ 7.9·10⁻⁵ s). Fluid: a synthetic uniform current
//! on 5 m cells (the bench measures the DEM, not the flow grid's point location).
//!
//! * **free**: logs spread on a lattice (12 m × 1 m apart, angles and velocities jittered) in a
//!   2 m/s current; a few contacts as neighbours drift together.
//! * **jam**: logs broadside in staggered (hexagonal) rows, touching, packed against a row of
//!   circular piers (0.5 m, 1 m apart) between bank walls, in a 1.5 m/s current, after a
//!   settling phase (0.2 s; 0.05 s for 500 000 elements); two contact pairs per element.
//!
//! 5 000 elements (the paper's 100 logs), 50 000 and 500 000, on 1 and 2 threads.
//!
//!   cargo bench --bench dem                   # all cases
//!   cargo bench --bench dem -- jam/5000       # a subset (criterion filter)
//!
//! `DRIFTWOOD_BENCH_NO_500K=1` leaves out the 500 000-element cases (~2 min of setup and
//! measurement on a 2-core machine); `DRIFTWOOD_BENCH_SETTLE_S` sets the settling time of the
//! jams [s].
use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use driftcore::dem::FluidField;
use std::time::{Duration, Instant};

#[path = "support/dem_scenes.rs"]
mod dem_scenes;
use dem_scenes::{free_drifting, jammed};

use dem_scenes::process_cpu_seconds;

/// Whether a criterion filter on the command line (a regex) may select benchmarks named
/// `prefix…`: each literal piece of the filter (between regex metacharacters) must occur in
/// the name, thread suffix included; no filter selects everything.
fn filter_may_select(prefix: &str) -> bool {
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    if filters.is_empty() {
        return true;
    }
    let names = [format!("{prefix}1thread"), format!("{prefix}2thread")];
    filters.iter().any(|f| {
        let pieces: Vec<&str> = f
            .split(|c: char| "^$.*+?()[]{}|\\".contains(c))
            .filter(|p| !p.is_empty())
            .collect();
        names.iter().any(|n| pieces.iter().all(|p| n.contains(p)))
    })
}

fn dem_substep(c: &mut Criterion) {
    let mut sizes = vec![100usize, 1_000];
    if std::env::var_os("DRIFTWOOD_BENCH_NO_500K").is_none() {
        sizes.push(10_000);
    }
    let pools = dem_scenes::pools();
    let mut group = c.benchmark_group("dem_substep");
    for &n_logs in &sizes {
        for jam in [false, true] {
            let kind = if jam { "jam" } else { "free" };
            let n_elements = n_logs * 50;
            let label = format!("{kind}/{n_elements}");
            // Build only the cases the filter can select (the 500 000-element jam takes a while).
            if !filter_may_select(&format!("dem_substep/{label}/")) {
                continue;
            }
            let (mut dem, field) = if jam {
                jammed(n_logs)
            } else {
                free_drifting(n_logs)
            };
            let mut reaction = vec![[0.0; 2]; field.n_cells()];
            let substeps_per_iter: usize = match n_elements {
                n if n <= 5_000 => 100,
                n if n <= 50_000 => 20,
                _ => 5,
            };
            let dt_flow = substeps_per_iter as f64 * dem.dt_dem();
            let n_sub = (dt_flow / dem.dt_dem()).ceil().max(1.0) as usize;
            if jam {
                let settle_s = if n_elements > 50_000 { 0.05 } else { 0.2 };
                let settle_s: f64 = std::env::var("DRIFTWOOD_BENCH_SETTLE_S")
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(settle_s);
                let t0 = Instant::now();
                let mut settle_subs = 0;
                pools[1].1.install(|| {
                    while dem.time_s() < settle_s {
                        settle_subs += dem
                            .advance(0.01, &field, &mut reaction)
                            .expect("settling")
                            .substeps;
                    }
                });
                let (ee, eb) = dem.contact_count();
                eprintln!(
                    "dem bench: {label}: settled {settle_s} s ({settle_subs} sub-steps) in {:.1} s, {ee} element pairs + {eb} pier/wall contacts",
                    t0.elapsed().as_secs_f64()
                );
            }
            group.throughput(Throughput::Elements((n_elements * n_sub) as u64));
            if n_elements > 50_000 {
                group
                    .sample_size(10)
                    .sampling_mode(SamplingMode::Flat)
                    .warm_up_time(Duration::from_millis(200))
                    .measurement_time(Duration::from_secs(5));
            } else {
                group
                    .sample_size(10)
                    .sampling_mode(SamplingMode::Auto)
                    .warm_up_time(Duration::from_millis(500))
                    .measurement_time(Duration::from_secs(3));
            }
            for (threads, pool) in &pools {
                let (mut subs, mut contacts, mut rebuilds, mut wall, mut user, mut sys) =
                    (0usize, 0usize, 0usize, 0.0f64, 0.0f64, 0.0f64);
                group.bench_function(BenchmarkId::new(&label, format!("{threads}thread")), |b| {
                    b.iter_custom(|iters| {
                        pool.install(|| {
                            let cpu0 = process_cpu_seconds();
                            let start = Instant::now();
                            for _ in 0..iters {
                                let r = dem
                                    .advance(dt_flow, &field, &mut reaction)
                                    .expect("advance");
                                rebuilds += r.neighbour_rebuilds;
                                subs += r.substeps;
                                contacts += r.substeps * (r.contacts + r.boundary_contacts);
                            }
                            let elapsed = start.elapsed();
                            wall += elapsed.as_secs_f64();
                            let cpu1 = process_cpu_seconds();
                            user += cpu1.0 - cpu0.0;
                            sys += cpu1.1 - cpu0.1;
                            elapsed
                        })
                    })
                });
                if subs == 0 {
                    continue;
                }
                let work = (n_elements * subs) as f64;
                let cpu = (user + sys).max(1e-9);
                eprintln!(
                    "dem bench: {n_elements:>7} elements {kind:<4} threads {threads}: {:.3e} element sub-steps/s wall, {:.3e} per CPU s ({:.0} % system); {:.3e} contacts/s wall, {:.3e} per CPU s ({:.2} per element; {subs} sub-steps, {rebuilds} list rebuilds)",
                    work / wall,
                    work / cpu,
                    100.0 * sys / cpu,
                    contacts as f64 / wall,
                    contacts as f64 / cpu,
                    contacts as f64 / work
                );
            }
        }
    }
    group.finish();
}

criterion_group!(benches, dem_substep);
criterion_main!(benches);
