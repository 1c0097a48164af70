//! Two-way coupling of flow and driftwood (issue: driftwood §8, tests): momentum budget,
//! determinism over thread counts.
mod common;
use common::*;
use driftcore::diagnostics::{self, LogCounts};
use driftcore::Simulation;

fn total_momentum(sim: &Simulation) -> ([f64; 2], [f64; 2]) {
    let m = &sim.model;
    let water = m.state.momentum(&m.grid.metrics.area, m.rho);
    let logs = m.dem.as_ref().unwrap().system.momentum();
    (water, logs)
}

/// The forces on logs beyond eqs. 1–2 as scene overrides: the paper's choice, or all of them.
fn forces(paper: bool) -> Vec<(&'static str, String)> {
    if paper {
        vec![
            ("dem.surface_slope_force", "false".into()),
            ("dem.fluid_acceleration_force", "false".into()),
            ("dem.drag", "\"isotropic\"".into()),
            ("dem.floating_velocity", "\"depth_averaged\"".into()),
        ]
    } else {
        vec![
            ("dem.surface_slope_force", "true".into()),
            ("dem.fluid_acceleration_force", "true".into()),
            ("dem.drag", "\"normal_axial\"".into()),
            ("dem.floating_velocity", "\"surface\"".into()),
        ]
    }
}

/// Logs thrown through still water drag it along and make waves: with the paper's forces
/// and with all the forces beyond them (the waves' surface slope and acceleration act on the
/// logs, and the reaction gives the water what the logs lose), water + logs momentum is
/// conserved to round-off.
#[test]
fn water_plus_logs_momentum_is_conserved_in_a_closed_frictionless_basin() {
    let mut final_logs = vec![];
    for paper in [true, false] {
        let mut sim =
            Simulation::new(scene("tests/closed_basin_logs.toml", &forces(paper))).unwrap();
        assert_eq!(sim.model.dem.as_ref().unwrap().system.n_logs(), 6);
        driftcore::verify::coupled::throw_logs(&mut sim);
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
            "paper forces {paper}: log momentum {:?} -> {:?}, water {:?} -> {:?}, fluid impulse {:?}, rejected {:?}",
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
        final_logs.push(l);
    }
    // the forces beyond the paper's did act
    let (a, b) = (final_logs[0], final_logs[1]);
    let diff = (a[0] - b[0]).hypot(a[1] - b[1]) / a[0].hypot(a[1]);
    println!("log momentum with and without the forces differs by {diff:.2e} (relative)");
    assert!(diff > 1e-3, "the forces changed nothing: {a:?} vs {b:?}");
}

/// The (s, n) channel coordinates of log `k`'s centre.
fn channel_coords(sim: &Simulation, k: usize) -> (f64, f64) {
    let g = &sim.model.grid;
    let d = sim.model.dem.as_ref().unwrap();
    let p = d.system.pose(k);
    let r = d.system.element_range(k);
    let (s, _) = g.cell_sn(d.system.element_cell((r.start + r.end) / 2));
    let c = g.channel_to_world(s, 0.0);
    let t = g.tangent_at(s);
    (s, (p.x - c[0]) * -t[1] + (p.y - c[1]) * t[0])
}

/// A log carried through a bend that turns right (around s = 60 m): the helical flow sends
/// the surface water towards the outer (left, +n) bank, and a log that sees the surface
/// velocity ends further out than one that sees the depth-averaged velocity.
#[test]
fn log_in_a_bend_drifts_the_way_the_surface_current_goes() {
    let mut out = vec![];
    for surface in [false, true] {
        let mut o = forces(false);
        o.retain(|(k, _)| *k != "dem.floating_velocity");
        let v = if surface { "surface" } else { "depth_averaged" };
        o.push(("dem.floating_velocity", format!("\"{v}\"")));
        let mut sim = Simulation::new(scene("tests/bend_small.toml", &o)).unwrap();
        if surface {
            // the model's surface current at the apex of the bend points to the outer bank
            let g = &sim.model.grid;
            let p = g.channel_to_world(60.0, 0.0);
            let apex = g.locate(p[0], p[1], usize::MAX).unwrap().0;
            sim.step().unwrap();
            let d = sim.model.dem.as_ref().unwrap();
            let off = d.water.cells[apex].surface_offset;
            let t = sim.model.grid.tangent_at(60.0);
            let outward = off[0] * -t[1] + off[1] * t[0];
            let (u, v) = sim.model.state.velocity(apex, 1e-3);
            println!(
                "surface offset at the apex: {off:?} ({outward:.3} m/s outwards, speed {:.3} m/s)",
                u.hypot(v)
            );
            assert!(
                outward > 0.02 * u.hypot(v),
                "surface offset {off:?} at the apex"
            );
        }
        let mut at = None;
        while sim.model.time_s < 45.0 - 1e-9 {
            sim.step().unwrap();
            let (s, n) = channel_coords(&sim, 0);
            if s >= 75.0 {
                at = Some((sim.model.time_s, n));
                break;
            }
        }
        let (t, n) = at.expect("the log reaches s = 75 m");
        println!("{v}: at s = 75 m after {t:.1} s, n = {n:.3} m");
        out.push(n);
    }
    assert!(
        out[1] - out[0] > 0.3,
        "surface velocity: n = {:.3} m, depth-averaged: n = {:.3} m",
        out[1],
        out[0]
    );
}

/// "Trapped" over a time window: a 4 m log supplied across the flow is held across the 2 m
/// gap of the pier pair; it counts as trapped once it has been held
/// `driftwood.trapped_after_s`, never within a window longer than it has been held, and as
/// at the instant with 0.
#[test]
fn trapped_needs_the_log_held_for_the_window() {
    let trapped = |after: f64| {
        let sim = run(
            "tests/pier_pair_small.toml",
            &[
                ("driftwood.trapped_after_s", format!("{after:?}")),
                ("driftwood.supply[0].orientation", "\"90\"".into()),
                ("time.end_s", "25.0".into()),
            ],
        );
        let d = sim.model.dem.as_ref().unwrap();
        let held = d.trapping.held_s[0];
        let counts = LogCounts::of(&diagnostics::slot_statuses(d));
        (counts.trapped, held)
    };
    let (now, held) = trapped(0.0);
    println!("held for {held:.2} s at the end; trapped with window 0: {now}");
    assert_eq!(now, 1, "the 4 m log is held across the gap");
    assert!(held > 2.0, "held {held} s");
    let (within, _) = trapped(0.5 * held);
    let (beyond, _) = trapped(held + 1.0);
    assert_eq!((within, beyond), (1, 0));
}

#[test]
fn coupled_run_is_bitwise_identical_on_one_and_two_threads() {
    for paper in [true, false] {
        bitwise_on_one_and_two_threads(&forces(paper));
    }
}

fn bitwise_on_one_and_two_threads(forces: &[(&str, String)]) {
    let run_on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(scene(
                "paper/meander_piers.toml",
                &[
                    &[
                        ("initial.spinup_s", "0.0".into()),
                        ("time.end_s", "1.0".into()),
                        ("driftwood.supply[0].count", "30".into()),
                    ],
                    forces,
                ]
                .concat(),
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
