//! Validation of the shallow-water solver against analytic solutions (issue: foundation §4).
//! Each test asserts an error bound and, where the solution is smooth, an observed order of
//! convergence from at least three resolutions. The numbers are printed (`--nocapture`) and
//! reported in docs/validation.md.
//!
//! The runs and their measurements are the case set-ups of `driftcore::verify::flow` (the
//! cases of `driftwood verify`); this file holds the bounds.
mod common;
use common::*;
use driftcore::verify::{flow, LevelOutcome};
use driftcore::Simulation;

#[test]
fn lake_at_rest_with_emerged_island_on_distorted_meander_stays_at_rest() {
    let r = flow::lake_at_rest(80).unwrap();
    let dry_cells = r.get("dry_cells");
    assert!(
        dry_cells > 10.0,
        "the island must emerge: {dry_cells} dry cells"
    );
    let umax = r.get("max_speed_ms");
    let dlevel = r.linf;
    println!("lake at rest: {} steps, max |u| = {umax:.3e} m/s, max |Δlevel| = {dlevel:.3e} m, {dry_cells} dry cells", r.steps);
    assert_eq!(r.steps, flow::LAKE_STEPS as u64);
    assert!(umax <= 1e-12, "max |u| = {umax:e}");
    assert!(dlevel <= 1e-12, "max level change {dlevel:e}");
}

/// The dam break at 100, 200, 400 and 800 cells (the `stoker` / `ritter` cases of
/// `driftwood verify`): (n, L1 h, front error in cells, wall s).
fn dam_break_errors(h_right: f64) -> Vec<(usize, f64, f64, f64)> {
    let mut out = vec![];
    for n in [100usize, 200, 400, 800] {
        let r = flow::dam_break(n, h_right).unwrap();
        let front_cells = r.get("front_cells");
        println!("dam break h_r = {h_right}: n = {n:4} steps = {:6} wall = {:.4} s L1(h) = {:.3e} m front error = {front_cells:.2} cells", r.steps, r.wall_s, r.l1);
        out.push((n, r.l1, front_cells, r.wall_s));
    }
    out
}

/// Asserts that the L1 error of each level of `e` is below `fall` times the one before, and
/// that the `front` is within 2 cells of the analytic one at every level.
fn assert_dam_break_converges(e: &[(usize, f64, f64, f64)], fall: f64, front: &str) {
    for w in e.windows(2) {
        assert!(
            w[1].1 < fall * w[0].1,
            "L1 must fall with resolution: {:?}",
            e
        );
    }
    for &(n, _, f, _) in e {
        assert!(
            f <= 2.0,
            "{front} {f:.2} cells from the analytic one at n = {n}"
        );
    }
}

#[test]
fn stoker_dam_break_converges_and_places_the_shock() {
    let e = dam_break_errors(flow::STOKER_H_RIGHT);
    assert_dam_break_converges(&e, 0.75, "shock");
    assert!(e[3].1 < 2e-5, "L1 at 800 cells {:.3e}", e[3].1);
}

#[test]
fn ritter_dam_break_converges_and_places_the_dry_front() {
    // The 1 %-depth front (measured 1.69, 1.19, 0.65, 0.66 cells behind with superbee).
    assert_dam_break_converges(&dam_break_errors(0.0), 0.85, "wet/dry front");
}

/// Runs a steady case at doubling resolutions (a `driftwood verify` case set-up); returns
/// (n, L1 h, L1 q, L∞ h, wall s).
fn steady_errors(
    what: &str,
    levels: &[usize],
    level: fn(usize) -> driftcore::Result<driftcore::verify::LevelOutcome>,
) -> Vec<(usize, f64, f64, f64, f64)> {
    let mut out = vec![];
    for &n in levels {
        let r = level(n).unwrap();
        println!(
            "{what}: n = {n:4} steps {} (converged {}) wall {:.3} s  L1(h) = {:.3e}  Linf(h) = {:.3e}  L1(q) = {:.3e}",
            r.steps, r.get("converged") == 1.0, r.wall_s, r.l1, r.linf, r.get("l1_q"),
        );
        out.push((n, r.l1, r.get("l1_q"), r.linf, r.wall_s));
    }
    out
}

#[test]
fn subcritical_bump_steady_state() {
    let e = steady_errors("subcritical bump", &[50, 100, 200], flow::subcritical_bump);
    let o = orders(&e.iter().map(|r| r.1).collect::<Vec<_>>());
    println!("subcritical bump observed L1(h) orders {o:?}");
    assert!(e[2].1 < 1e-3, "L1(h) {:.3e}", e[2].1);
    assert!(e[2].2 < 1e-3 * flow::SUBCRITICAL_Q, "L1(q) {:.3e}", e[2].2);
    assert!(o.iter().all(|&p| p > 1.5), "orders {o:?}");
}

#[test]
fn transcritical_bump_with_shock_steady_state() {
    // With a shock the error concentrates in the one cell that straddles it: assert the L1
    // error away from the jump falls at second order, the jump is within one cell, and the run
    // settles under the default limiter (van Leer; a limit cycle of 1.0e-2 m/s before the
    // reconstruction went first order across the standing jump, flow::reconstruction).
    let mut away = vec![];
    for n in levels(&[50, 100, 200], &[50, 100, 200, 400]) {
        let r = flow::transcritical_bump(n).unwrap();
        let (l1_away, l1q, jump_cells) = (r.l1, r.get("l1_q_away"), r.get("jump_cells"));
        let residual = r.get("residual_ms");
        println!("transcritical bump: n = {n:4} wall {:.3} s  L1(h) = {:.3e}  L1(h) away from the jump = {l1_away:.3e}  L1(q) away = {l1q:.3e}  jump {jump_cells:.2} cells off  residual {residual:.2e} m/s", r.wall_s, r.get("l1_all"));
        assert!(
            jump_cells <= 1.0,
            "jump {jump_cells:.2} cells off at n = {n}"
        );
        assert!(
            l1q < 5e-3 * flow::TRANSCRITICAL_Q,
            "L1(q) away from the jump {l1q:.3e} at n = {n}"
        );
        // 50 cells reach 3.4e-9 m/s in the 1500 s spin-up, still falling.
        let floor = if n >= 100 { 1e-9 } else { 1e-8 };
        assert!(
            residual <= floor,
            "max |dh/dt| {residual:.2e} m/s at n = {n}: not settled"
        );
        away.push(l1_away);
    }
    let o = orders(&away);
    println!("transcritical bump: observed L1(h) orders away from the jump {o:?}");
    assert!(
        o.iter().all(|&p| p > 1.7),
        "orders away from the jump {o:?}"
    );
}

#[test]
fn macdonald_manning_subcritical_second_order() {
    let levels = levels(&[25, 50, 100], &[25, 50, 100, 200]);
    let e2 = steady_errors("MacDonald order 2", &levels, flow::macdonald_2);
    let e1 = steady_errors("MacDonald order 1", &levels, flow::macdonald_1);
    let o2 = orders(&e2.iter().map(|r| r.1).collect::<Vec<_>>());
    let o1 = orders(&e1.iter().map(|r| r.1).collect::<Vec<_>>());
    println!("MacDonald observed L1(h) orders: second order {o2:?}, first order {o1:?}");
    assert!(
        o2.last().copied().unwrap() >= 1.8,
        "second-order scheme: orders {o2:?}"
    );
    assert!(
        o1.last().copied().unwrap() > 0.8,
        "first-order scheme: orders {o1:?}"
    );
    assert!(
        e2.last().unwrap().1 < e1.last().unwrap().1 / 5.0,
        "second order must beat first order clearly"
    );
}

/// The L1 depth errors of a Thacker bowl case (`run`, printed as `what`) at its levels, each
/// level's closed-basin volume asserted to round-off.
fn thacker_errors(what: &str, run: fn(usize) -> driftcore::Result<LevelOutcome>) -> Vec<f64> {
    let mut errs = vec![];
    for n in levels(&[25, 50], &[25, 50, 100]) {
        let r = run(n).unwrap();
        let rel_mass = r.get("mass_error");
        println!("{what} n = {n}x{n}: steps {} wall {:.3} s L1(h) = {:.3e} Linf(h) = {:.3e} mass error {rel_mass:.1e}", r.steps, r.wall_s, r.l1, r.linf);
        assert!(
            rel_mass.abs() < 1e-12,
            "closed basin volume error {rel_mass:e}"
        );
        errs.push(r.l1);
    }
    errs
}

#[test]
fn thacker_planar_bowl_after_one_period() {
    let errs = thacker_errors("thacker", flow::thacker);
    assert!(
        errs.windows(2).all(|w| w[1] < 0.5 * w[0]),
        "L1 must fall by half a level at least: {errs:?}"
    );
    // h0 = 0.1 m; the mean depth over the domain is ~0.01 m (3.7e-4 at 50x50, 1.3e-4 at
    // 100x100).
    let last = errs.last().unwrap();
    assert!(*last < 5e-4, "L1 at the finest level: {last:.3e}");
}

/// Mean depth of the wet cells of rows in the middle 60 % of the channel, against the
/// wide-channel Manning normal depth, at the scene's resolution.
fn uniform_flow(file: &str, along: usize, across: usize) {
    let r = flow::uniform_flow(file, along, across).unwrap();
    let (worst, mass_error) = (r.linf, r.get("mass_error"));
    println!("{file}: normal depth {:.4} m, worst section-mean depth deviation {:.3} % over the middle 60 %, mass error {mass_error:.2e}", flow::uniform_normal_depth(), 100.0 * worst);
    assert!(
        worst < 0.01,
        "{file}: section-mean depth {:.3} % off the normal depth",
        100.0 * worst
    );
    assert!(mass_error.abs() < 1e-10, "mass error {mass_error}");
}

#[test]
fn uniform_flow_at_normal_depth_straight() {
    uniform_flow("uniform_straight.toml", 100, 10);
}

#[test]
fn uniform_flow_at_normal_depth_meander() {
    uniform_flow("uniform_meander.toml", 200, 10);
}

/// The lake-at-rest scene (the distorted meander, walls all round) with `overrides`, built
/// and stepped `steps` times.
fn lake_after_steps(overrides: &[(&str, String)], steps: usize) -> Simulation {
    let mut sim = Simulation::new(scene("verification/lake_at_rest.toml", overrides)).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

#[test]
fn uniform_state_on_distorted_grid_stays_uniform_to_round_off() {
    // Flat frictionless bed, walls far away in time: a uniform state has zero flux divergence
    // in every cell however distorted the grid (metric identity). A cell's update depends on
    // cells up to 2 away per RK stage: after 3 steps the walls have influenced 12 cells; look
    // at the cells further in.
    let sim = lake_after_steps(
        &[
            ("bed.slope", "0.0".into()),
            ("bed.features", "[]".into()),
            ("flow.manning_n", "0.0".into()),
            ("initial.kind", "\"depth\"".into()),
            ("initial.depth_m", "2.0".into()),
            ("initial.velocity_ms", "[1.0, 0.5]".into()),
            ("grid.cells_along", "160".into()),
            ("grid.cells_across", "48".into()),
        ],
        3,
    );
    let m = &sim.model;
    let (ni, nj) = (m.grid.ni, m.grid.nj);
    let mut dev: f64 = 0.0;
    for i in 14..ni - 14 {
        for j in 14..nj - 14 {
            let c = i * nj + j;
            dev = dev
                .max((m.state.h[c] - 2.0).abs())
                .max((m.state.hu[c] - 2.0).abs())
                .max((m.state.hv[c] - 1.0).abs());
        }
    }
    println!("uniform state on distorted meander grid after 3 steps: max deviation {dev:.2e}");
    assert!(dev < 1e-12, "deviation {dev:e}");
}

#[test]
fn closed_basin_conserves_volume() {
    // The dam break in a closed, sloping, frictional meander: volume to 1e-12 relative.
    let sim = lake_after_steps(
        &[
            ("initial.kind", "\"dam_break\"".into()),
            ("initial.dam_s_m", "150.0".into()),
            ("initial.level_left_m", "4.0".into()),
            ("initial.level_right_m", "1.0".into()),
        ],
        500,
    );
    let err = sim.model.mass_error();
    println!("closed basin: 500 steps, relative volume error {err:.2e}");
    assert!(err.abs() <= 1e-12, "{err:e}");
}

/// Levels of a convergence case: the default test keeps its wall time small;
/// DRIFTWOOD_LONG=1 adds the finer levels (`driftwood verify` reports every level with its
/// run time).
fn levels(short: &[usize], long: &[usize]) -> Vec<usize> {
    if std::env::var("DRIFTWOOD_LONG").is_ok_and(|v| v == "1") {
        long.to_vec()
    } else {
        short.to_vec()
    }
}

#[test]
fn macdonald_supercritical_converges_at_second_order() {
    // Discharge and depth given at the inflow (Froude 1.00004 there), free outflow.
    let e = steady_errors(
        "MacDonald supercritical",
        &levels(&[50, 100, 200], &[50, 100, 200, 400, 800]),
        flow::macdonald_supercritical,
    );
    let o = orders(&e.iter().map(|r| r.1).collect::<Vec<_>>());
    println!("MacDonald supercritical observed L1(h) orders {o:?}");
    assert!(o.iter().all(|&p| p > 1.7), "orders {o:?}");
    assert!(
        e.last().unwrap().1 < 1e-4,
        "L1(h) {:.3e}",
        e.last().unwrap().1
    );
}

/// Asserts that a steady case (a `driftwood verify` case set-up) settles at every one of
/// `levels` to its scene's spin-up tolerance of 1e-11 m/s, that every observed L1(h) order
/// between them exceeds `min_order`, and that L1(h) at `levels[at]` is below `l1_max` [m].
fn assert_settles_and_converges(
    what: &str,
    levels: &[usize],
    level: fn(usize) -> driftcore::Result<LevelOutcome>,
    min_order: f64,
    (at, l1_max): (usize, f64),
) {
    let mut l1 = vec![];
    for &n in levels {
        let r = level(n).unwrap();
        let residual = r.get("residual_ms");
        println!(
            "{what}: n = {n:4} steps {} wall {:.3} s  L1(h) = {:.3e}  Linf(h) = {:.3e}  L1(q) = {:.3e}  residual {residual:.2e} m/s",
            r.steps, r.wall_s, r.l1, r.linf, r.get("l1_q")
        );
        assert!(
            residual < 1e-11,
            "{what}, n = {n}: max |dh/dt| {residual:e} m/s, not settled"
        );
        l1.push(r.l1);
    }
    let o = orders(&l1);
    println!("{what}: observed L1(h) orders {o:?}");
    assert!(o.iter().all(|&p| p > min_order), "{what}: orders {o:?}");
    assert!(
        l1[at] < l1_max,
        "{what}: L1(h) at {} cells {:.3e}",
        levels[at],
        l1[at]
    );
}

#[test]
fn macdonald_near_critical_ends_settle_and_converge_at_second_order() {
    // The SWASHES depth itself: both ends at Froude 0.987, a stage outlet. Where the depth
    // varies little against the bed its slope is the surface's minus the bed's
    // (flow::reconstruction); limited on its own, the last tenth before the outlet (Froude
    // 0.95-0.98) kept a limit cycle of 4.7e-5 m/s from 200 cells on and the order fell to 0.47.
    assert_settles_and_converges(
        "MacDonald Froude 0.987 at both ends",
        &levels(&[50, 100, 200], &[50, 100, 200, 400]),
        flow::macdonald_near_critical,
        1.9,
        (2, 2.5e-5),
    );
}

#[test]
fn swashes_supercritical_profile_spun_up_from_its_inflow_state_converges_at_second_order() {
    // The SWASHES depth itself (Froude 1.00004 at both ends), spun up for 600 s from the inflow
    // state everywhere. With `flow.surface_slope_depth_change = 0` a weak bore of the start
    // froze into two cells 1.3 and 1.5 cm too deep (L1 7.6e-4 / 5.4e-4 m at 200 / 400 cells,
    // order 0.5; at 100 cells no steady state).
    assert_settles_and_converges(
        "SWASHES supercritical from its inflow state",
        &levels(&[100, 200, 400], &[100, 200, 400, 800]),
        flow::macdonald_steep,
        1.8,
        (2, 1e-5),
    );
}

#[test]
fn macdonald_jump_settles_with_the_jump_in_place() {
    let mut away = vec![];
    for n in levels(&[100, 200], &[100, 200, 400, 800]) {
        let r = flow::macdonald_jump(n).unwrap();
        let (jump, residual) = (r.get("jump_cells"), r.get("residual_ms"));
        println!("MacDonald jump: n = {n:4} steps {} wall {:.3} s  L1(h) = {:.3e}  L1(h) away = {:.3e}  L1(q) away = {:.3e}  jump {jump:.2} cells off  residual {residual:.2e} m/s (converged {})", r.steps, r.wall_s, r.get("l1_all"), r.l1, r.get("l1_q_away"), r.get("converged") == 1.0);
        assert!(jump <= 1.0, "jump {jump:.2} cells off at n = {n}");
        assert!(
            r.get("converged") == 1.0,
            "no steady state at n = {n}: residual {residual:e}"
        );
        away.push(r.l1);
    }
    for w in away.windows(2) {
        assert!(
            w[1] < 0.7 * w[0],
            "L1(h) away from the jump must fall: {away:?}"
        );
    }
}

/// The builder's error for the scene `rel` with `overrides`.
fn scene_error(rel: &str, overrides: &[(&str, String)]) -> String {
    match Simulation::new(scene(rel, overrides)) {
        Ok(_) => panic!("{rel} {overrides:?}: accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn boundaries_that_give_the_wrong_number_of_conditions_are_refused() {
    // A depth at a subcritical inflow: one condition too many.
    let e = scene_error(
        "verification/macdonald_jump.toml",
        &[("boundaries.upstream.depth_m", "1.0".into())],
    );
    assert!(
        e.contains("boundaries.upstream.depth_m") && e.contains("subcritical"),
        "{e}"
    );
    // A supercritical inflow on a bed without a normal depth and without a depth: one too few.
    let e = scene_error(
        "verification/macdonald_supercritical.toml",
        &[("boundaries.upstream.depth_m", "nan".into())],
    );
    assert!(e.contains("boundaries.upstream.depth_m"), "{e}");
    let mut s = scene("verification/macdonald_supercritical.toml", &[]);
    s.file.boundaries.upstream.depth_m = None;
    let e = Simulation::new(s).err().expect("accepted").to_string();
    assert!(
        e.contains("boundaries.upstream.depth_m") && e.contains("supercritical"),
        "{e}"
    );
    // A stage at a supercritical outflow: one too many.
    let e = scene_error(
        "verification/macdonald_supercritical.toml",
        &[
            ("boundaries.downstream.kind", "\"stage\"".into()),
            ("boundaries.downstream.level_m", "0.7".into()),
        ],
    );
    assert!(
        e.contains("boundaries.downstream.kind") && e.contains("supercritical"),
        "{e}"
    );
    // The new [flow] keys name themselves and what is allowed.
    for (key, allowed) in [
        ("flow.bed_steps", "hydrostatic"),
        ("flow.cfl_rule", "directions"),
    ] {
        let e = driftcore::Scene::from_path(&scene_path("verification/dam_break_step.toml"))
            .unwrap()
            .with_override(key, "\"magic\"")
            .and_then(|s| Simulation::new(s).map(|_| ()))
            .expect_err("accepted")
            .to_string();
        assert!(
            e.contains(key.trim_start_matches("flow."))
                && e.contains("magic")
                && e.contains(allowed),
            "{e}"
        );
    }
    // A fraction outside [0, 1] names the key, the value and what is allowed.
    let e = scene_error(
        "verification/macdonald_supercritical.toml",
        &[("flow.surface_slope_depth_change", "-0.5".into())],
    );
    assert!(
        e.contains("flow.surface_slope_depth_change") && e.contains("-0.5") && e.contains("[0, 1]"),
        "{e}"
    );
    // And `driftwood check` states both regimes.
    let sim = Simulation::new(scene(
        "verification/macdonald_supercritical.toml",
        &[("initial.spinup_s", "0.0".into())],
    ))
    .unwrap();
    let text = driftcore::simulation::describe(&sim);
    assert!(text.contains("regime upstream: supercritical"), "{text}");
    assert!(text.contains("regime downstream: supercritical"), "{text}");
}

#[test]
fn lake_at_rest_with_steps_in_the_bed_stays_at_rest() {
    // Three steps (up, down, and one that emerges above the water) and the island, on the
    // distorted meander: the hydrostatic reconstruction keeps the lake at rest exactly.
    let mut sim = Simulation::new(scene(
        "verification/lake_at_rest.toml",
        &[(
            "bed.features",
            "[{kind = \"gaussian_hill\", s_m = 200.0, n_m = 5.0, radius_m = 15.0, height_m = 4.5}, \
              {kind = \"step\", s_m = 80.0, height_m = 0.6}, \
              {kind = \"step\", s_m = 130.0, height_m = -1.1}, \
              {kind = \"step\", s_m = 300.0, height_m = 3.5}]"
                .into(),
        )],
    ))
    .unwrap();
    let m = &sim.model;
    let dry = (0..m.grid.n_cells())
        .filter(|&c| m.state.h[c] == 0.0)
        .count();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let m = &sim.model;
    let umax = (0..m.grid.n_cells())
        .map(|c| {
            let (u, v) = m.state.velocity(c, m.solver.params.dry_depth);
            u.hypot(v)
        })
        .fold(0.0, f64::max);
    println!("lake at rest with steps: 500 steps, {dry} dry cells, max |u| = {umax:.2e} m/s");
    assert!(dry > 100, "the last step must emerge: {dry} dry cells");
    assert!(umax < 1e-12, "max |u| = {umax:e}");
}

#[test]
fn dam_break_over_a_step_converges_to_the_exact_states_either_side_of_it() {
    let ex = flow::step_dam_break_solution();
    println!(
        "dam break over a step, exact: h1 = {:.5} u1 = {:.5} h2 = {:.5} u2 = {:.5} shock {:.4} m/s",
        ex.h1, ex.u1, ex.h2, ex.u2, ex.shock_speed
    );
    // Both fluxes at the step in the same run: the stationary contact that conserves energy
    // (the default) and the hydrostatic reconstruction.
    let mut by_kind = vec![];
    for kind in ["energy", "hydrostatic"] {
        let mut e = vec![];
        for n in levels(&[100, 200, 400], &[100, 200, 400, 800, 1600]) {
            let r = flow::step_dam_break(n, kind).unwrap();
            println!("dam break over a step ({kind}): n = {n:4} steps {} wall {:.3} s  L1(h) = {:.3e}  h1 error {:+.2e}  h2 error {:+.2e}  shock {:.2} cells off", r.steps, r.wall_s, r.l1, r.get("h1_error"), r.get("h2_error"), r.get("shock_cells"));
            e.push([
                r.l1,
                r.get("shock_cells"),
                r.get("h1_error"),
                r.get("h2_error"),
            ]);
        }
        for w in e.windows(2) {
            assert!(
                w[1][0] < 0.75 * w[0][0],
                "{kind}: L1 must fall with resolution: {e:?}"
            );
        }
        for &[_, s, _, _] in &e {
            assert!(s <= 2.0, "{kind}: shock {s:.2} cells off: {e:?}");
        }
        by_kind.push(e);
    }
    // The energy contact: the states either side of the step converge (measured h1 error
    // −2.9e-4 / −3.4e-5 / −1.7e-6 m at 100 / 200 / 400 cells).
    let energy = &by_kind[0];
    for w in energy.windows(2) {
        for k in [2, 3] {
            assert!(
                w[1][k].abs() < 0.5 * w[0][k].abs() || w[1][k].abs() < 1e-6,
                "state {} of the step must converge: {energy:?}",
                k - 1
            );
        }
    }
    let last = energy.last().unwrap();
    assert!(last[2].abs() < 1e-5 && last[3].abs() < 1e-5, "{energy:?}");
    // The hydrostatic reconstruction converges to a contact of the wrong strength (h1 error
    // +5.6e-4 / +6.2e-4 / +6.6e-4 m).
    let hydrostatic = by_kind[1].last().unwrap();
    assert!(
        hydrostatic[2].abs() > 10.0 * last[2].abs(),
        "hydrostatic {hydrostatic:?} against energy {last:?}"
    );
}

#[test]
fn the_step_limit_per_direction_takes_half_the_steps_for_the_same_error() {
    // `flow.cfl_rule`: per grid direction the faster face (the default) against the sum over
    // the four faces, at the same cfl = 0.45, in the same run.
    let cases: [(
        &str,
        fn(&[(&str, String)]) -> driftcore::Result<driftcore::verify::LevelOutcome>,
    ); 5] = [
        ("Stoker, 400 cells", |o| {
            flow::dam_break_with(400, flow::STOKER_H_RIGHT, o)
        }),
        ("Ritter, 400 cells", |o| flow::dam_break_with(400, 0.0, o)),
        ("Thacker, 25 x 25", |o| flow::thacker_with(25, o)),
        ("dam break over a step, 200 cells", |o| {
            flow::step_dam_break_with(200, "energy", o)
        }),
        ("MacDonald supercritical, 100 cells (spin-up)", |o| {
            let mac = flow::macdonald_supercritical_solution();
            flow::steady_with(
                "macdonald_supercritical.toml",
                100,
                2,
                |x| mac.depth(x),
                flow::MACDONALD_Q,
                o,
            )
        }),
    ];
    for (what, run) in cases {
        let rule = |r: &str| run(&[("flow.cfl_rule", format!("\"{r}\""))]).unwrap();
        let (dir, faces) = (rule("directions"), rule("faces"));
        println!(
            "{what}: directions {} steps {:.3} s L1 {:.4e}; faces {} steps {:.3} s L1 {:.4e}",
            dir.steps, dir.wall_s, dir.l1, faces.steps, faces.wall_s, faces.l1
        );
        assert!(
            (dir.steps as f64) < 0.6 * faces.steps as f64,
            "{what}: {} against {} steps",
            dir.steps,
            faces.steps
        );
        assert!(
            dir.l1 < 1.1 * faces.l1,
            "{what}: L1 {:.4e} against {:.4e}",
            dir.l1,
            faces.l1
        );
    }
}

#[test]
fn thacker_radial_bowl_from_a_curved_surface_after_one_period() {
    let errs = thacker_errors("thacker radial", flow::thacker_radial);
    let o = orders(&errs);
    println!("thacker radial observed L1(h) orders {o:?}");
    assert!(o.iter().all(|&p| p > 1.0), "orders {o:?}: {errs:?}");
}

#[test]
fn initial_state_from_a_file_is_taken_cell_by_cell_and_bad_files_are_refused() {
    let dir = std::env::temp_dir().join(format!("driftwood_initial_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    // The dam break over a step at 4 cells: the state of each cell as given.
    let rows = [
        "0.9 0.1 0.0",
        "0.8 0.2 0.0",
        "# a comment\n0.5 0.3 0.0",
        "0.4 0.0 0.0",
    ];
    let good = write("good.txt", &format!("4 1\n{}\n", rows.join("\n")));
    let with = |path: &str| {
        scene(
            "verification/dam_break_step.toml",
            &[
                ("grid.cells_along", "4".into()),
                ("initial.kind", "\"file\"".into()),
                ("initial.path", format!("{path:?}")),
            ],
        )
    };
    let sim = Simulation::new(with(&good)).unwrap();
    assert_eq!(sim.model.state.h, vec![0.9, 0.8, 0.5, 0.4]);
    assert!((sim.model.state.hu[1] - 0.16).abs() < 1e-15);
    for (text, says) in [
        ("5 1\n", "4 × 1 cells"),
        ("4 1\n0.9 0 0\n0.8 0 0\n", "it has 2"),
        (
            "4 1\n0.9 0 0\n0.8 0 0\n0.5 0\n0.4 0 0\n",
            "2 values where 3",
        ),
        ("4 1\n-1 0 0\n0.8 0 0\n0.5 0 0\n0.4 0 0\n", "depth -1"),
    ] {
        let p = write("bad.txt", text);
        let e = Simulation::new(with(&p))
            .err()
            .expect("accepted")
            .to_string();
        assert!(
            e.contains("initial.path") && e.contains(says),
            "{text:?}: {e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Thacker's 1-D parabola (`thacker_1d.toml`) at `n` cells along after one period, with
/// `extra` overrides, against `analytic::ThackerParabola`.
struct Parabola1d {
    steps: u64,
    /// Area-weighted mean |h − h_exact| over the channel [m].
    l1: f64,
    /// Relative volume error of the closed basin.
    mass_error: f64,
    /// Largest |z_bed − z_exact| at the cell centres [m].
    bed_error: f64,
    /// Signed distance of the left and right 1 %-of-h0 contours from the exact ones, in cells.
    contour_cells: (f64, f64),
}

fn thacker_1d(n: usize, extra: &[(&str, String)]) -> Parabola1d {
    let mut overrides = vec![("grid.cells_along", n.to_string())];
    overrides.extend(extra.iter().cloned());
    let sim = run("verification/thacker_1d.toml", &overrides);
    let th = driftcore::analytic::ThackerParabola::default_swashes(9.81);
    let m = &sim.model;
    let (t, xc) = (m.time_s, &m.grid.metrics.xc);
    let exact: Vec<f64> = xc.iter().map(|&x| th.state(x, t).0).collect();
    let (l1, _) = driftcore::analytic::norms(&m.state.h, &exact, &m.grid.metrics.area);
    let bed_error = (0..m.grid.n_cells())
        .map(|c| (m.grid.z_bed[c] - th.bed(xc[c])).abs())
        .fold(0.0, f64::max);
    // The contour h = δ along the first row, interpolated between cell centres.
    let depth = 0.01 * th.h0;
    let (left, right) = flow::depth_contours(&m.grid, &m.state.h, depth);
    let (left_exact, right_exact) = th.depth_contour(depth, t);
    let dx = th.l / n as f64;
    Parabola1d {
        steps: sim.steps,
        l1,
        mass_error: m.mass_error(),
        bed_error,
        contour_cells: ((left - left_exact) / dx, (right - right_exact) / dx),
    }
}

#[test]
fn thacker_1d_parabola_after_one_period() {
    let mut errs = vec![];
    for n in levels(&[100, 200, 400, 800], &[50, 100, 200, 400, 800, 1600]) {
        let r = thacker_1d(n, &[]);
        println!(
            "thacker 1-D n = {n}: steps {} L1(h) = {:.3e} m volume error {:.1e} bed error {:.1e} m \
             1 % contours off by {:.2} / {:.2} cells",
            r.steps, r.l1, r.mass_error, r.bed_error, r.contour_cells.0, r.contour_cells.1
        );
        assert!(
            r.bed_error < 1e-11,
            "bed {:e} m off the parabola",
            r.bed_error
        );
        assert!(
            r.mass_error.abs() < 1e-12,
            "closed basin volume error {:e}",
            r.mass_error
        );
        let (left, right) = r.contour_cells;
        assert!(
            left.abs() < 1.0 && right.abs() < 1.0,
            "the 1 % contours {left:.2} / {right:.2} cells from the exact ones at n = {n}"
        );
        errs.push(r.l1);
    }
    let o = orders(&errs);
    println!("thacker 1-D observed L1(h) orders {o:?}");
    // Measured 1.59, 1.50, 1.65 from 100 to 800 cells (dry depth 1e-9 m, film depth 1e-7 m;
    // docs/validation.md).
    assert!(o.iter().all(|&p| p > 1.3), "orders {o:?}: {errs:?}");
    let last = *errs.last().unwrap();
    assert!(last < 7e-5, "L1 at the finest level: {last:.3e} m");
}

#[test]
fn a_supercritical_inflow_drowned_by_the_jump_takes_the_discharge_alone() {
    // The stability suite's standing jump (q = 2 m²/s onto a dry 1/500 slope, n = 0.005, the
    // outlet held at level 1.8 m) with the normal depth given at the inlet: the backwater
    // reaches the inlet after some 140 s and drowns it before the jump settles downstream.
    // Imposing depth and discharge there regardless piled 15.3 m of water at 11.2 m/s against
    // the inflow into the inlet cell; drowned, the inlet takes the discharge alone.
    let (q, w, slope, n) = (2.0, 5.0, 0.002, 0.005);
    let h_n = driftcore::analytic::normal_depth_rectangular(q * w, w, slope, n, true);
    let text = format!(
        "[grid]\nkind = \"straight\"\nlength_m = 400.0\nwidth_m = {w:?}\ncells_along = 400\n\
         cells_across = 2\n[bed]\nslope = {slope:?}\n[flow]\nmanning_n = {n:?}\n[initial]\n\
         kind = \"dam_break\"\ndam_s_m = 100.0\nlevel_left_m = -100.0\nlevel_right_m = 1.8\n\
         [boundaries.upstream]\nkind = \"discharge\"\ndischarge_m3s = {:?}\ndepth_m = {h_n:?}\n\
         [boundaries.downstream]\nkind = \"stage\"\nlevel_m = 1.8\n[time]\nend_s = 1200.0\n",
        q * w
    );
    let scene = driftcore::Scene::from_toml(&text, "drowned_inlet.toml", std::path::Path::new("."))
        .unwrap();
    let mut sim = Simulation::new(scene).unwrap();
    let mut max_h: f64 = 0.0;
    while sim.is_running() {
        sim.step().unwrap();
        max_h = sim.flow_state().h.iter().fold(max_h, |a, &h| a.max(h));
    }
    let (ni, nj) = (sim.grid().ni, sim.grid().nj);
    let st = sim.flow_state();
    let rows: Vec<(f64, f64)> = (0..ni)
        .map(|i| {
            let c = i * nj..(i + 1) * nj;
            let k = nj as f64;
            (
                st.h[c.clone()].iter().sum::<f64>() / k,
                st.hu[c].iter().sum::<f64>() / k,
            )
        })
        .collect();
    let jump = (1..ni)
        .max_by(|&a, &b| (rows[a].0 - rows[a - 1].0).total_cmp(&(rows[b].0 - rows[b - 1].0)))
        .unwrap();
    let ((h1, q1), (h2, _)) = (rows[jump - 4], rows[jump + 3]);
    let fr1 = q1 / (h1 * (9.81 * h1).sqrt());
    let belanger = 0.5 * ((1.0 + 8.0 * fr1 * fr1).sqrt() - 1.0);
    println!(
        "drowned inlet: max depth {max_h:.3} m; inlet depth {:.4} m (normal {h_n:.4}); jump at row \
         {jump}: h2/h1 = {:.4}, Bélanger {belanger:.4}",
        rows[0].0,
        h2 / h1
    );
    // The deepest water is the outlet pool (2.36 m, in the surge at t ≈ 105 s).
    assert!(max_h < 3.0, "the water piled up to {max_h} m");
    assert!(
        (rows[0].0 / h_n - 1.0).abs() < 1e-3,
        "inlet depth {} m",
        rows[0].0
    );
    assert!(
        (jump > 10) && (jump + 10 < ni),
        "the jump sits at row {jump}"
    );
    assert!(
        (h2 / h1 / belanger - 1.0).abs() < 0.02,
        "h2/h1 = {} against Bélanger {belanger}",
        h2 / h1
    );
}
