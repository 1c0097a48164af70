//! Two-way coupling of flow and driftwood (issue: driftwood §8, tests): momentum budget,
//! determinism over thread counts.
mod common;
use common::*;
use driftcore::dem::Twist;
use driftcore::Simulation;

fn total_momentum(sim: &Simulation) -> ([f64; 2], [f64; 2]) {
    let m = &sim.model;
    let water = m.state.momentum(&m.grid.metrics.area, m.rho);
    let logs = m.dem.as_ref().unwrap().system.momentum();
    (water, logs)
}

#[test]
fn water_plus_logs_momentum_is_conserved_in_a_closed_frictionless_basin() {
    let mut sim = Simulation::new(scene("tests/closed_basin_logs.toml", &[])).unwrap();
    {
        let d = sim.model.dem.as_mut().unwrap();
        assert_eq!(d.system.n_logs(), 6);
        for k in 0..6 {
            // Logs thrown through still water: they drag the water along.
            d.system.set_twist(
                k,
                Twist {
                    vx: 1.5,
                    vy: -0.5 + 0.2 * k as f64,
                    omega: 0.1,
                },
            );
        }
    }
    let (w0, l0) = total_momentum(&sim);
    let p0 = [w0[0] + l0[0], w0[1] + l0[1]];
    let scale = l0[0].hypot(l0[1]);
    // 5 s: the disturbance (c = 3.1 m/s) has not reached the walls (banks 47 m, ends 80 m
    // from the logs), so no wall
    // force acts on the water; the logs stay clear of each other and of the banks.
    sim.run(|_| true).unwrap();
    let (w, l) = total_momentum(&sim);
    let d = sim.model.dem.as_ref().unwrap();
    let exchanged = d.drag_impulse_total;
    println!(
        "log momentum {:?} -> {:?}, water {:?} -> {:?}, drag impulse {:?}, rejected {:?}",
        l0, l, w0, w, exchanged, d.rejected_impulse
    );
    assert!(
        l[0] < 0.5 * l0[0],
        "the logs must slow down by drag: {:?} -> {:?}",
        l0,
        l
    );
    assert!(w[0] > 0.3 * l0[0], "the water must take up momentum: {w:?}");
    for k in 0..2 {
        let drift = (w[k] + l[k] - p0[k]).abs() / scale;
        println!("component {k}: relative drift of water + logs momentum {drift:.2e}");
        assert!(
            drift < 1e-10,
            "momentum not conserved: component {k} drift {drift:e}"
        );
    }
    assert_eq!(d.rejected_impulse, [0.0, 0.0]);
}

#[test]
fn coupled_run_is_bitwise_identical_on_one_and_two_threads() {
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(scene(
                "paper/meander_piers.toml",
                &[
                    ("initial.spinup_s", "0.0".into()),
                    ("time.end_s", "1.0".into()),
                    ("driftwood.supply[0].count", "30".into()),
                ],
            ))
            .unwrap();
            sim.run(|_| true).unwrap();
            let d = sim.model.dem.as_ref().unwrap();
            let poses: Vec<[u64; 3]> = d
                .system
                .poses()
                .map(|p| [p.x.to_bits(), p.y.to_bits(), p.theta.to_bits()])
                .collect();
            (
                sim.model
                    .state
                    .h
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>(),
                sim.model
                    .state
                    .hu
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>(),
                poses,
            )
        })
    };
    let a = run_on(1);
    let b = run_on(2);
    assert!(
        a.0 == b.0 && a.1 == b.1,
        "flow differs between 1 and 2 threads"
    );
    assert!(a.2 == b.2, "log poses differ between 1 and 2 threads");
}

/// Sampling without searching (`dem.cell_forms`) against the interpolation from the cell
/// centres, in the same test: the coupled pier-pair run with cached cell velocity forms
/// follows the default run to round-off.
#[test]
fn cached_cell_forms_follow_the_interpolated_run_to_round_off() {
    let run_with = |forms: bool| {
        let mut sim = Simulation::new(scene(
            "tests/pier_pair_small.toml",
            &[("dem.cell_forms", forms.to_string())],
        ))
        .unwrap();
        sim.run(|_| true).unwrap();
        let d = sim.model.dem.as_ref().unwrap();
        assert!(d.system.n_logs() > 0, "the test needs a log");
        let poses: Vec<_> = d.system.poses().collect();
        (poses, sim.model.state.h.clone())
    };
    let (a, ha) = run_with(false);
    let (b, hb) = run_with(true);
    let dp = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p.x - q.x).hypot(p.y - q.y).max((p.theta - q.theta).abs()))
        .fold(0.0, f64::max);
    let dh = ha
        .iter()
        .zip(&hb)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    println!("cached cell forms: largest log pose difference {dp:.2e} (m, rad), depth {dh:.2e} m");
    assert!(dp < 1e-9, "log poses differ by {dp:e}");
    assert!(dh < 1e-12, "depths differ by {dh:e} m");
}
