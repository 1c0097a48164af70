//! Flow-solver throughput in cell updates per second: one cell advanced by one whole time step
//! (both RK stages at second order, the CFL step, friction and eddy viscosity included), i.e.
//! cells × steps / wall time. criterion reports it as elements/s; each case also prints a
//! one-line summary on stderr for docs/performance.md.
//!
//! Cases: the meander channel of `scenes/meander_channel.toml` (Manning friction, eddy
//! viscosity) at 200 × 50 and 2000 × 100 cells, first and second order, on 1 and 2 threads,
//! and the 2000 × 100 grid at second order without eddy viscosity. The spin-up is switched off:
//! the initial normal-depth state is close to steady, so every step does the same work.
//!
//!   cargo bench --bench flow                 # all cases
//!   cargo bench --bench flow -- 2000x100     # a subset (criterion filter)
//!
//! `DRIFTWOOD_BENCH_MILLION=1` adds a 10000 × 100 (10⁶-cell) second-order case, to measure the
//! peak memory of a large grid with `/usr/bin/time -v` on the bench binary.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use driftcore::{Scene, Simulation};
use std::time::{Duration, Instant};

struct Case {
    along: usize,
    across: usize,
    order: u8,
    eddy: bool,
}

impl Case {
    fn label(&self) -> String {
        format!(
            "{}x{}/order{}{}",
            self.along,
            self.across,
            self.order,
            if self.eddy { "" } else { "/no_eddy" }
        )
    }

    fn simulation(&self) -> Simulation {
        let base = Scene::from_path(std::path::Path::new("scenes/meander_channel.toml"))
            .expect("scenes/meander_channel.toml");
        let mut scene = base
            .with_override("grid.cells_along", &self.along.to_string())
            .and_then(|s| s.with_override("grid.cells_across", &self.across.to_string()))
            .and_then(|s| s.with_override("flow.order", &self.order.to_string()))
            .and_then(|s| s.with_override("initial.spinup_s", "0.0"))
            .expect("scene overrides");
        if !self.eddy {
            scene.file.flow.eddy_viscosity = None;
        }
        Simulation::new(scene).expect("meander scene builds")
    }
}

fn flow_step(c: &mut Criterion) {
    let mut cases = vec![];
    for (along, across) in [(200, 50), (2000, 100)] {
        for order in [1, 2] {
            cases.push(Case {
                along,
                across,
                order,
                eddy: true,
            });
        }
    }
    cases.push(Case {
        along: 2000,
        across: 100,
        order: 2,
        eddy: false,
    });
    if std::env::var_os("DRIFTWOOD_BENCH_MILLION").is_some() {
        cases.push(Case {
            along: 10_000,
            across: 100,
            order: 2,
            eddy: true,
        });
    }
    let mut group = c.benchmark_group("flow_step");
    // Two cores: keep the whole run to a few minutes.
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    for case in &cases {
        let cells = (case.along * case.across) as u64;
        group.throughput(Throughput::Elements(cells));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool");
            // Built on the first call, so that cases left out by a filter cost nothing.
            let mut sim: Option<Simulation> = None;
            let (mut steps, mut wall) = (0u64, Duration::ZERO);
            group.bench_function(
                BenchmarkId::new(case.label(), format!("{threads}thread")),
                |b| {
                    let sim = sim.get_or_insert_with(|| case.simulation());
                    b.iter_custom(|iters| {
                        pool.install(|| {
                            let start = Instant::now();
                            for _ in 0..iters {
                                let dt = sim.model.stable_dt();
                                sim.model.step(dt).expect("flow step");
                            }
                            let elapsed = start.elapsed();
                            steps += iters;
                            wall += elapsed;
                            elapsed
                        })
                    })
                },
            );
            if steps > 0 {
                let rate = (cells * steps) as f64 / wall.as_secs_f64();
                eprintln!(
                    "flow bench: {:>9} cells ({}) threads {threads}: {rate:.3e} cell updates/s ({:.3e} per thread), {steps} steps",
                    cells,
                    case.label(),
                    rate / threads as f64
                );
            }
        }
    }
    group.finish();
}

criterion_group!(benches, flow_step);
criterion_main!(benches);
