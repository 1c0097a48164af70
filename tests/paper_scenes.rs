//! Reduced versions of the paper's scenes (`scenes/paper/`): the same files with a shorter
//! channel, a coarser grid, fewer logs and a shorter time, asserting the qualitative results
//! of Shimizu & Osada (2008) §3 — logs are trapped at piers and trees, branched logs are
//! trapped more than plain stems over a fixed set of seeds (ignored by default: long), the
//! water upstream of a jam stands higher than without logs, and no log is dragged onto a dry
//! cell or ends up inside a pier, a tree or another log.
mod common;

use driftcore::diagnostics::{dem_log_statuses, slot_statuses};
use driftcore::ensemble::{self, RunSpec};
use driftcore::LogStatus;
use driftcore::{Scene, Simulation};

/// The straight channel of Figs. 5–8, 300 m long, piers at s = 150 m, `logs` logs supplied
/// over s = `supply.0` … `supply.1`, run for `end_s`.
fn straight(rel: &str, logs: usize, end_s: f64, supply: (f64, f64)) -> Scene {
    common::scene(rel, &common::reduced_straight(logs, end_s, supply))
}

/// The meander of Figs. 3 and 4 reduced to one wavelength of 400 m (two bends) between
/// straight reaches of 60 m, 520 m in all; piers at s = 330 m, in the second bend; `logs`
/// logs supplied over s = `supply.0` … `supply.1`.
fn meander(
    rel: &str,
    logs: usize,
    end_s: f64,
    supply: (f64, f64),
    extra: &[(&str, String)],
) -> Scene {
    let mut o = common::reduced_meander();
    o.extend(common::supply_until(logs, supply, end_s));
    o.extend(common::piers_at(330.0));
    o.extend(extra.iter().cloned());
    common::scene(rel, &o)
}

fn run(scene: Scene) -> Simulation {
    let mut sim = Simulation::new(scene).unwrap_or_else(|e| panic!("{e}"));
    sim.run(|_| true).unwrap_or_else(|e| panic!("{e}"));
    sim
}

#[test]
fn straight_channel_piers_trap_logs_and_the_water_rises_upstream_of_the_jam() {
    let sim = run(straight(
        "paper/straight_piers_no_branches.toml",
        20,
        60.0,
        (10.0, 100.0),
    ));
    let trapped = common::diagnostic(&sim, "logs_trapped");
    let rise = common::diagnostic(&sim, "backwater_rise");
    let at = common::diagnostic(&sim, "backwater_rise_s");
    eprintln!(
        "straight, 20 stems, 60 s: trapped {trapped}, backwater rise {rise:.4} m at s = {at} m"
    );
    assert!(trapped >= 2.0, "only {trapped} logs trapped at the piers");
    assert!(rise > 0.01, "backwater rise {rise} m");
    assert!(
        (100.0..150.0).contains(&at),
        "largest rise at s = {at} m, not upstream of the piers at 150 m"
    );
    // The reference run is the same flow without logs: its level at the rise is lower.
    let (_, with) = driftcore::diagnostics::centreline_profile(&sim.model);
    let (_, without) = driftcore::diagnostics::centreline_profile(sim.reference.as_ref().unwrap());
    let upstream: f64 = (20..28).map(|i| with[i] - without[i]).sum::<f64>() / 8.0;
    assert!(
        upstream > 0.0,
        "mean rise over s = 100 … 140 m is {upstream}"
    );
    common::assert_physical(&sim);
}

#[test]
#[ignore = "long (six coupled runs of 40 logs, ~240 CPU-s, three quarters of this file): cargo test --release --test paper_scenes -- --ignored"]
fn branched_logs_are_trapped_more_than_plain_stems_over_fixed_seeds() {
    // A lump of 40 logs 30–110 m upstream of the piers, seeds 1–3 of each kind (the paper:
    // branched logs "easily form lumps and are trapped by obstacles"). With 20 logs spread
    // over 90 m the two kinds were trapped alike (0.60 vs 0.50, then 0.50 vs 0.50 after a
    // round-off-level change): too few meet each other.
    let seeds: Vec<RunSpec> = ensemble::seed_specs(1, 3, &[]);
    let branched = straight(
        "paper/straight_piers_branches.toml",
        40,
        50.0,
        (40.0, 120.0),
    );
    let plain = straight(
        "paper/straight_piers_no_branches.toml",
        40,
        50.0,
        (40.0, 120.0),
    );
    let jobs: Vec<(&Scene, RunSpec)> = seeds
        .iter()
        .map(|s| (&branched, s.clone()))
        .chain(seeds.iter().map(|s| (&plain, s.clone())))
        .collect();
    let out = ensemble::run_many(&jobs, |_, _| {});
    for o in &out {
        assert!(o.error.is_none(), "{:?}", o.error);
    }
    let mean = |r: &[ensemble::RunOutcome], f: fn(&ensemble::RunOutcome) -> f64| {
        r.iter().map(f).sum::<f64>() / r.len() as f64
    };
    let acc = |o: &ensemble::RunOutcome| o.accumulation_rate;
    let rise = |o: &ensemble::RunOutcome| o.backwater_rise_m;
    let (b, p) = (mean(&out[..3], acc), mean(&out[3..], acc));
    let (rb, rp) = (mean(&out[..3], rise), mean(&out[3..], rise));
    eprintln!(
        "seeds 1-3, 40 logs, 50 s: accumulation rate branched {:?} (mean {b:.3}), plain {:?} (mean {p:.3}); backwater rise branched {rb:.3} m, plain {rp:.3} m",
        out[..3].iter().map(acc).collect::<Vec<_>>(),
        out[3..].iter().map(acc).collect::<Vec<_>>()
    );
    assert!(b > p, "accumulation rate: branched {b} not above plain {p}");
    assert!(
        rb > rp,
        "backwater rise: branched {rb} m not above plain {rp} m"
    );
}

#[test]
fn meander_piers_trap_logs() {
    // A lump of 40 logs supplied in the first bend, 80–160 m upstream of the piers (3 m/s:
    // there from ~30 s). Fewer logs, spread out, mostly pass one by one: the paper's jam is
    // a lump of logs caught together.
    let sim = run(meander(
        "paper/meander_piers.toml",
        40,
        60.0,
        (170.0, 250.0),
        &[],
    ));
    let states = slot_statuses(sim.model.dem.as_ref().unwrap());
    let trapped = states.iter().filter(|&&s| s == LogStatus::Trapped).count();
    eprintln!(
        "meander, 40 stems, 60 s: trapped {trapped}, passed {}",
        common::diagnostic(&sim, "logs_passed")
    );
    assert!(trapped >= 3, "only {trapped} logs trapped");
    common::assert_physical(&sim);
}

#[test]
fn riparian_trees_on_the_bar_trap_logs() {
    // The tree zone of the scene (s = 350 … 550 m) moved onto the first bend's inner bank,
    // upstream of the piers, so that trapping there is by the trees alone.
    let extra: Vec<(&str, String)> = vec![
        ("trees[0].s_from_m", "120.0".into()),
        ("trees[0].s_to_m", "260.0".into()),
        ("trees[0].n_from_m", "-25.0".into()),
        ("trees[0].n_to_m", "-5.0".into()),
    ];
    let sim = run(meander(
        "paper/meander_bar_trees.toml",
        20,
        80.0,
        (10.0, 70.0),
        &extra,
    ));
    let d = sim.model.dem.as_ref().unwrap();
    let states = dem_log_statuses(d);
    // Trapped logs upstream of the piers (s < 320 m) can only be held by trees.
    let by_trees = (0..d.system.n_logs())
        .filter(|&k| states[k] == LogStatus::Trapped)
        .filter(|&k| {
            let p = d.system.pose(k);
            let g = &sim.model.grid;
            g.locate(p.x, p.y, 0)
                .is_some_and(|(c, _, _)| g.cell_sn(c).0 < 320.0)
        })
        .count();
    eprintln!("bar with trees, 20 stems, 80 s: {by_trees} logs trapped by the trees");
    assert!(by_trees >= 1, "no log trapped by the trees");
    common::assert_physical(&sim);
}
