//! The DEM's savings — local time steps (`dem.local_steps`, `driftcore::dem` `schedule`),
//! sleeping islands (`dem.sleep`) and kept fluid samples (`dem.resample_cells`) — against
//! the uniform sub-step reference they replace (all three off): the same scene run both
//! ways in the same test, with the bounds of the coupled-speed issue.
mod common;

use driftcore::Simulation;

/// The scene with every saving on (the defaults) or off (the reference).
fn run(rel: &str, overrides: &[(&str, String)], savings: bool) -> Simulation {
    let mut o = overrides.to_vec();
    if !savings {
        o.push(("dem.local_steps", "false".into()));
        o.push(("dem.sleep", "false".into()));
        o.push(("dem.resample_cells", "0".into()));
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
    let mut o: Vec<(&str, String)> = vec![
        ("initial.spinup_s", "200.0".into()),
        ("time.end_s", "60.0".into()),
        ("piers", "[]".into()),
        ("driftwood.supply[0].count", "1".into()),
        ("driftwood.supply[0].s_from_m", "100.0".into()),
        ("driftwood.supply[0].s_to_m", "100.5".into()),
        ("driftwood.supply[0].n_from_m", "-0.5".into()),
        ("driftwood.supply[0].n_to_m", "0.5".into()),
        ("driftwood.supply[0].orientation", "\"along_flow\"".into()),
    ];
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
    // The reduced straight paper scene of `paper_scenes.rs`: stems caught by the piers at
    // s = 150 m. Default: 12 stems supplied 40–90 m upstream, 40 s; DRIFTWOOD_LONG=1: 20
    // stems over 10–100 m, 60 s (a jam of 8).
    let long = std::env::var_os("DRIFTWOOD_LONG").is_some();
    let (count, from, to, end) = if long {
        (20, 10.0, 100.0, 60.0)
    } else {
        (12, 60.0, 110.0, 40.0)
    };
    let mut o: Vec<(&str, String)> = vec![
        ("grid.length_m", "300.0".into()),
        ("grid.cells_along", "60".into()),
        ("grid.cells_across", "10".into()),
        ("driftwood.supply[0].count", count.to_string()),
        ("driftwood.supply[0].s_from_m", format!("{from:?}")),
        ("driftwood.supply[0].s_to_m", format!("{to:?}")),
        ("time.end_s", format!("{end:?}")),
        ("output.interval_s", "10.0".into()),
    ];
    for k in [
        "piers[0].s_m",
        "piers[1].s_m",
        "piers[2].s_m",
        "piers[3].s_m",
    ] {
        o.push((k, "150.0".into()));
    }
    let rel = "paper/straight_piers_no_branches.toml";
    let with = |local: bool, sleep: bool, resample: f64| {
        let mut o = o.clone();
        o.push(("dem.local_steps", local.to_string()));
        o.push(("dem.sleep", sleep.to_string()));
        o.push(("dem.resample_cells", format!("{resample:?}")));
        common::run(rel, &o)
    };
    let names = [
        "logs_trapped",
        "largest_jam",
        "backwater_rise",
        "logs_passed",
    ];
    let reference = with(false, false, 0.0);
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
    for (local, sleep, resample) in [(true, false, 0.0), (true, true, 0.01)] {
        let sim = with(local, sleep, resample);
        let l: Vec<f64> = names.iter().map(|n| common::diagnostic(&sim, n)).collect();
        let t = sim.model.dem.as_ref().unwrap().timings();
        eprintln!(
            "  local steps {local}, sleep {sleep}, resample_cells {resample}: {l:?} ({} element sub-steps + {} long steps, {} element samples)",
            t.element_substeps, t.free_element_steps, t.element_samples
        );
        for k in 0..3 {
            assert!(
                (l[k] - r[k]).abs() <= 0.02 * r[k].abs(),
                "{}: {} with local steps {local}, sleep {sleep}, resample_cells {resample}; {} in the reference (bound 2 %)",
                names[k],
                l[k],
                r[k]
            );
        }
        assert!(t.free_steps > 0, "no log took long steps");
        assert!(t.element_substeps < tr.element_substeps, "no saving");
        common::assert_physical(&sim);
    }
}
