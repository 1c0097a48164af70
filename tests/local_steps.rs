//! The DEM's savings — local time steps (`dem.local_steps`, `driftcore::dem` `schedule`),
//! sleeping islands (`dem.sleep`), kept fluid samples (`dem.resample_cells`), the
//! sub-step from the lightest body pair (`dem.step_mass`) and the dashpots bounded to the
//! sub-step (`dem.bounded_damping`) — against the uniform sub-step reference they replace
//! (all off, the element pair's sub-step): the same scene run both ways in the same test,
//! with the bounds of the coupled-speed issue.
mod common;

use driftcore::Simulation;

/// The scene with every saving on (the defaults) or off (the reference).
fn run(rel: &str, overrides: &[(&str, String)], savings: bool) -> Simulation {
    let off = reference_overrides();
    let mut o = overrides.to_vec();
    if !savings {
        o.extend(off.iter().map(|(k, v)| (k.as_str(), v.clone())));
    }
    common::run(rel, &o)
}

#[test]
fn a_lone_log_drifting_through_the_meander_stays_within_a_thousandth_of_its_length() {
    lone_log_in_the_meander(&[]);
}

/// The same with the forces beyond eqs. 1–2 on (the paper scene has them off): surface
/// slope, fluid acceleration, normal/axial drag and the surface current of the bend.
#[test]
fn with_the_forces_beyond_the_paper_a_lone_log_stays_within_a_thousandth_of_its_length() {
    lone_log_in_the_meander(&[
        ("dem.surface_slope_force", "true".into()),
        ("dem.fluid_acceleration_force", "true".into()),
        ("dem.drag", "\"normal_axial\"".into()),
        ("dem.floating_velocity", "\"surface\"".into()),
    ]);
}

fn lone_log_in_the_meander(forces: &[(&str, String)]) {
    // One 10 m stem released along the flow on the centreline of the paper's meander, no
    // piers: 60 s of drift through the first bend.
    let mut o = common::supply_until(1, (100.0, 100.5), 60.0);
    o.extend([
        ("initial.spinup_s", "200.0".into()),
        ("piers", "[]".into()),
        ("driftwood.supply[0].n_from_m", "-0.5".into()),
        ("driftwood.supply[0].n_to_m", "0.5".into()),
        ("driftwood.supply[0].orientation", "\"along_flow\"".into()),
    ]);
    o.extend_from_slice(forces);
    let reference = run("paper/meander_piers.toml", &o, false);
    let local = run("paper/meander_piers.toml", &o, true);
    let (dr, dl) = (
        reference.model.dem.as_ref().unwrap(),
        local.model.dem.as_ref().unwrap(),
    );
    let (pr, pl) = (dr.system.pose(0), dl.system.pose(0));
    let (p0x, p0y) = (dr.system.pose(0).x, dr.system.pose(0).y);
    let err = (pr.x - pl.x).hypot(pr.y - pl.y);
    let (tr, tl) = (dr.timings(), dl.timings());
    eprintln!(
        "lone log after 60 s: reference ({:.4}, {:.4}) θ {:.5}, local steps ({:.4}, {:.4}) θ {:.5}: \
         {err:.3e} m apart ({:.2e} of its length); element sub-steps {} vs {} (+ {} long steps)",
        pr.x, pr.y, pr.theta, pl.x, pl.y, pl.theta, err / 10.0, tr.element_substeps,
        tl.element_substeps, tl.free_element_steps
    );
    assert!(
        (p0x, p0y) != (0.0, 0.0) && tl.free_steps > 0,
        "the log never took long steps"
    );
    assert!(
        tl.element_substeps * 20 < tr.element_substeps,
        "local steps saved too little: {} vs {} element sub-steps",
        tl.element_substeps,
        tr.element_substeps
    );
    assert!(
        err < 1e-3 * 10.0,
        "positions {err} m apart after 60 s (bound 1e-3 of the 10 m length)"
    );
    assert!(
        (pr.theta - pl.theta).abs() < 1e-3,
        "angles {} vs {}",
        pr.theta,
        pl.theta
    );
}

#[test]
fn logs_caught_at_the_piers_trap_and_back_up_the_water_as_in_the_reference() {
    // The reduced straight paper scene of `paper_scenes.rs`: 20 stems supplied over 10–100 m,
    // caught by the piers at s = 150 m within 60 s in a jam of 8. (12 stems over 60–110 m in
    // 40 s trap two lone logs, whose count one log more or less moves by 50 %: a one-seed
    // comparison of that says nothing within 2 %.)
    let (count, from, to, end) = (20, 10.0, 100.0, 60.0);
    let o = common::reduced_straight(count, end, (from, to));
    let rel = "paper/straight_piers_no_branches.toml";
    let with = |local: bool, sleep: bool, resample: f64, step: &str, bounded: bool| {
        let mut o = o.clone();
        o.push(("dem.local_steps", local.to_string()));
        o.push(("dem.sleep", sleep.to_string()));
        o.push(("dem.resample_cells", format!("{resample:?}")));
        o.push(("dem.step_mass", format!("{step:?}")));
        o.push(("dem.bounded_damping", bounded.to_string()));
        common::run(rel, &o)
    };
    let names = [
        "logs_trapped",
        "largest_jam",
        "backwater_rise",
        "logs_passed",
    ];
    let reference = with(false, false, 0.0, "element", false);
    let r: Vec<f64> = names
        .iter()
        .map(|n| common::diagnostic(&reference, n))
        .collect();
    let tr = reference.model.dem.as_ref().unwrap().timings();
    eprintln!(
        "{count} stems, {end} s: {names:?} reference {r:?} ({} element sub-steps)",
        tr.element_substeps
    );
    assert!(r[0] >= 2.0, "the reference traps only {} logs", r[0]);
    for (local, sleep, resample, step, bounded) in [
        (true, false, 0.0, "element", false),
        (false, false, 0.0, "body", false),
        (false, false, 0.0, "body", true),
        (true, true, 0.01, "body", true),
    ] {
        let sim = with(local, sleep, resample, step, bounded);
        let l: Vec<f64> = names.iter().map(|n| common::diagnostic(&sim, n)).collect();
        let t = sim.model.dem.as_ref().unwrap().timings();
        eprintln!(
            "  local steps {local}, sleep {sleep}, resample_cells {resample}, step_mass {step}, bounded_damping {bounded}: {l:?} ({} element sub-steps + {} long steps, {} element samples)",
            t.element_substeps, t.free_element_steps, t.element_samples
        );
        within_two_percent(
            &names[..3],
            &l,
            &r,
            &format!("local steps {local}, sleep {sleep}, resample_cells {resample}, step_mass {step}, bounded_damping {bounded}"),
        );
        assert!(!local || t.free_steps > 0, "no log took long steps");
        assert!(t.element_substeps < tr.element_substeps, "no saving");
        common::assert_physical(&sim);
    }
}

/// Asserts that each diagnostic `names[k]` of a run `with` something, `got[k]`, is within 2 %
/// of the reference's `reference[k]`.
fn within_two_percent(names: &[&str], got: &[f64], reference: &[f64], with: &str) {
    for (k, name) in names.iter().enumerate() {
        let (g, r) = (got[k], reference[k]);
        assert!(
            (g - r).abs() <= 0.02 * r.abs(),
            "{name}: {g} with {with}; {r} in the reference (bound 2 %)"
        );
    }
}

/// The overrides that turn every saving off: the uniform sub-step reference.
fn reference_overrides() -> Vec<(String, String)> {
    [
        ("dem.local_steps", "false"),
        ("dem.sleep", "false"),
        ("dem.resample_cells", "0"),
        ("dem.cell_forms", "false"),
        ("dem.step_mass", "\"element\""),
        ("dem.bounded_damping", "false"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect()
}

/// Mean and standard error of the mean.
fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
#[ignore = "long: cargo test --release --test local_steps -- --ignored"]
fn reduced_paper_scenes_over_eight_seeds_agree_with_the_reference_within_a_standard_error() {
    // Long (ignored by default): the reduced straight paper scenes of
    // `paper_scenes.rs` (300 m, piers at 150 m, a lump of 40 logs 40-120 m upstream, 50 s),
    // both log kinds, seeds 1-8, every saving on against the uniform sub-step reference.
    let o = common::reduced_straight(40, 50.0, (40.0, 120.0));
    for rel in [
        "paper/straight_piers_no_branches.toml",
        "paper/straight_piers_branches.toml",
    ] {
        let scene = common::scene(rel, &o);
        let saving = driftcore::ensemble::seed_specs(1, 8, &[]);
        let reference = driftcore::ensemble::seed_specs(1, 8, &reference_overrides());
        let jobs: Vec<_> = saving
            .iter()
            .chain(reference.iter())
            .map(|s| (&scene, s.clone()))
            .collect();
        let out = driftcore::ensemble::run_many(&jobs, |_, _| {});
        for r in &out {
            assert!(r.error.is_none(), "seed {}: {:?}", r.seed, r.error);
        }
        let (s, r) = out.split_at(8);
        let wall = |x: &[driftcore::ensemble::RunOutcome]| x.iter().map(|o| o.wall_s).sum::<f64>();
        eprintln!(
            "{rel}: wall of the 8 runs {:.1} s with the savings, {:.1} s reference",
            wall(s),
            wall(r)
        );
        for (name, f) in [
            (
                "accumulation rate",
                (|o: &driftcore::ensemble::RunOutcome| o.accumulation_rate)
                    as fn(&driftcore::ensemble::RunOutcome) -> f64,
            ),
            ("backwater rise [m]", |o| o.backwater_rise_m),
        ] {
            let xs: Vec<f64> = s.iter().map(f).collect();
            let xr: Vec<f64> = r.iter().map(f).collect();
            let ((ms, ses), (mr, ser)) = (mean_se(&xs), mean_se(&xr));
            eprintln!(
                "  {name}: savings {ms:.4} ± {ses:.4} {xs:.3?}; reference {mr:.4} ± {ser:.4} {xr:.3?}"
            );
            assert!(
                (ms - mr).abs() <= ser,
                "{rel}: mean {name} {ms} with the savings, {mr} ± {ser} (one standard error) in the reference"
            );
        }
    }
}

#[test]
#[ignore = "long: cargo test --release --test local_steps -- --ignored"]
fn a_jam_of_hundreds_of_logs_agrees_with_the_reference_within_two_percent() {
    // Long (ignored by default): the paper's straight channel (600 m x
    // 50 m, four piers at s = 400 m) with 500 stems supplied over s = 10-350 m, 150 s.
    let mut o = common::supply_until(500, (10.0, 350.0), 150.0);
    o.push(("output.interval_s", "30.0".into()));
    // At the paper's k_n = 1e7 N/m the jam of 500 pushes 10-12 % of an element's
    // diameter into a pier; 4e7 holds it near 4 % (dt_dem halves with it).
    o.push(("dem.normal_stiffness_n_per_m", "4e7".into()));
    let names = ["logs_trapped", "largest_jam", "backwater_rise"];
    let mut results = vec![];
    let mut sims = vec![];
    for savings in [true, false] {
        let started = std::time::Instant::now();
        let sim = run("paper/straight_piers_no_branches.toml", &o, savings);
        let v: Vec<f64> = names.iter().map(|n| common::diagnostic(&sim, n)).collect();
        let t = sim.model.dem.as_ref().unwrap().timings();
        eprintln!(
            "500 stems, 150 s, savings {savings}: {names:?} = {v:?}; {:.1} s wall, {} element sub-steps + {} long steps",
            started.elapsed().as_secs_f64(),
            t.element_substeps,
            t.free_element_steps
        );
        results.push(v);
        sims.push(sim);
    }
    // both runs reported (the panic message names what is wrong) before either is judged
    let unphysical: Vec<bool> = sims
        .iter()
        .map(|sim| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                common::assert_physical(sim)
            }))
            .is_err()
        })
        .collect();
    assert!(
        !unphysical.iter().any(|u| *u),
        "unphysical state (savings, reference): {unphysical:?}"
    );
    let (s, r) = (&results[0], &results[1]);
    assert!(
        r[1] >= 20.0,
        "the reference's largest jam is only {} logs",
        r[1]
    );
    within_two_percent(&names, s, r, "the savings");
}
