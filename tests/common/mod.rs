//! Shared helpers of the validation tests: load a scene from `scenes/`, override keys, run;
//! the physical checks of a driftwood state.
#![allow(dead_code)]
use driftcore::simulation::FlowStart;
use driftcore::{Scene, Simulation};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

/// The number the environment variable `name` holds, or `default` when it is unset or not a
/// number (the tests' optional durations).
pub fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

pub fn scene_path(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(rel)
}

/// The scene at `scenes/<rel>` with `key = value` overrides (TOML value text).
pub fn scene(rel: &str, overrides: &[(&str, String)]) -> Scene {
    let mut s = Scene::from_path(&scene_path(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    for (k, v) in overrides {
        s = s
            .with_override(k, v)
            .unwrap_or_else(|e| panic!("{rel}: {k} = {v}: {e}"));
    }
    s
}

/// Builds (and spins up) the simulation and runs it to its end time.
pub fn run(rel: &str, overrides: &[(&str, String)]) -> Simulation {
    let mut sim = build(rel, overrides);
    sim.run(|_| true).unwrap_or_else(|e| panic!("{rel}: {e}"));
    sim
}

/// Builds the simulation of `scenes/<rel>` with `overrides`, spun up. Scenes of a test binary
/// whose flow is the same (they differ in `[driftwood]` or `[dem]` only: a reference run and
/// the run it checks, several seeds) share one spin-up, made by the first test that needs it
/// ([`FlowStart`], bitwise the spin-up each would make alone).
pub fn build(rel: &str, overrides: &[(&str, String)]) -> Simulation {
    let scene = scene(rel, overrides);
    let sim = if scene.file.initial.spinup_s > 0.0 {
        let start = flow_start(&scene);
        Simulation::from_flow_start(scene, &start)
    } else {
        Simulation::new(scene)
    };
    sim.unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The spin-up of `scene`'s flow, made once per test binary (tests run in parallel: the first
/// to ask makes it, the others wait for it).
fn flow_start(scene: &Scene) -> Arc<FlowStart> {
    static STARTS: Mutex<Vec<(String, Arc<OnceLock<Arc<FlowStart>>>)>> = Mutex::new(Vec::new());
    let key = FlowStart::key(scene);
    let cell = {
        let mut starts = STARTS.lock().unwrap_or_else(|e| e.into_inner());
        match starts.iter().find(|(k, _)| *k == key) {
            Some((_, cell)) => cell.clone(),
            None => {
                let cell = Arc::new(OnceLock::new());
                starts.push((key, cell.clone()));
                cell
            }
        }
    };
    cell.get_or_init(|| {
        Arc::new(FlowStart::of(scene).unwrap_or_else(|e| panic!("{}: {e}", scene.source)))
    })
    .clone()
}

/// The last value of the diagnostic series `name`.
pub fn diagnostic(sim: &Simulation, name: &str) -> f64 {
    sim.diagnostic(name)
        .unwrap_or_else(|| panic!("no diagnostic {name}"))
}

/// Observed orders between successive levels of a doubling refinement.
pub fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// The largest overlaps of a driftwood state, as fractions of the element diameter.
#[derive(Clone, Copy, Debug, Default)]
pub struct Overlaps {
    /// Element inside a pier or a tree (over its diameter d).
    pub obstacle: f64,
    /// Elements of two different logs (over the smaller d).
    pub pair: f64,
}

/// No supplied log on a dry cell, none inside an obstacle or another log beyond 5 % of d.
/// Returns the largest overlaps found.
pub fn assert_physical(sim: &Simulation) -> Overlaps {
    let d = sim.model.dem.as_ref().expect("driftwood");
    let sys = &d.system;
    let dry = sim.model.solver.params.dry_depth;
    let live: Vec<usize> = d.live_logs().collect();
    let mut worst_obstacle = 0.0f64;
    for &k in &live {
        for e in sys.element_range(k) {
            let c = sys.element_cell(e);
            assert!(
                sim.model.state.h[c] > dry,
                "log {k} element {e} sits on dry cell {c} (h = {:.2e} m) at t = {} s",
                sim.model.state.h[c],
                sim.model.time_s
            );
            let p = sys.element_position(e);
            let r = 0.5 * sys.element_diameter(e);
            for ob in sys.obstacles() {
                if let Some(t) = ob.contact(p, r) {
                    worst_obstacle = worst_obstacle.max(t.overlap / (2.0 * r));
                }
            }
        }
    }
    assert!(
        worst_obstacle < 0.05,
        "an element overlaps a pier or tree by {:.1} % of d",
        100.0 * worst_obstacle
    );
    let elems: Vec<(usize, [f64; 2], f64)> = live
        .iter()
        .flat_map(|&k| {
            sys.element_range(k)
                .map(move |e| (k, sys.element_position(e), sys.element_diameter(e)))
        })
        .collect();
    // Pairs through a uniform bucket grid of the largest diameter: O(n) for a jam of 10⁴ elements.
    let cell = elems.iter().map(|e| e.2).fold(0.0f64, f64::max).max(1e-9);
    let key = |p: [f64; 2]| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
    let mut buckets: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    for (a, e) in elems.iter().enumerate() {
        buckets.entry(key(e.1)).or_default().push(a);
    }
    let mut worst_pair = 0.0f64;
    for (a, &(ka, pa, da)) in elems.iter().enumerate() {
        let (ci, cj) = key(pa);
        for di in -1..=1 {
            for dj in -1..=1 {
                let Some(v) = buckets.get(&(ci + di, cj + dj)) else {
                    continue;
                };
                for &b in v {
                    let (kb, pb, db) = elems[b];
                    if b <= a || ka == kb {
                        continue;
                    }
                    let gap = (pa[0] - pb[0]).hypot(pa[1] - pb[1]) - 0.5 * (da + db);
                    worst_pair = worst_pair.max(-gap / da.min(db));
                }
            }
        }
    }
    assert!(
        worst_pair < 0.05,
        "two logs overlap by {:.1} % of d",
        100.0 * worst_pair
    );
    Overlaps {
        obstacle: worst_obstacle,
        pair: worst_pair,
    }
}

/// Overrides that reduce the straight paper scenes (Figs. 5-8) for tests: 300 m long on a
/// 60 x 10 grid, piers at s = 150 m, `logs` logs supplied over s = `supply.0` ... `supply.1`,
/// run for `end_s`, saved every 10 s.
pub fn reduced_straight(
    logs: usize,
    end_s: f64,
    supply: (f64, f64),
) -> Vec<(&'static str, String)> {
    let mut o: Vec<(&str, String)> = vec![
        ("grid.length_m", "300.0".into()),
        ("grid.cells_along", "60".into()),
        ("grid.cells_across", "10".into()),
        ("output.interval_s", "10.0".into()),
    ];
    o.extend(supply_until(logs, supply, end_s));
    o.extend(piers_at(150.0));
    o
}

/// Overrides that reduce the meander paper scenes (Figs. 3-4) for tests: one wavelength of
/// 400 m (two bends) between straight reaches of 60 m, 520 m in all, on a 110 x 10 grid.
pub fn reduced_meander() -> Vec<(&'static str, String)> {
    vec![
        ("grid.bends", "2".into()),
        ("grid.wavelength_m", "400.0".into()),
        ("grid.straight_in_m", "60.0".into()),
        ("grid.straight_out_m", "60.0".into()),
        ("grid.cells_along", "110".into()),
        ("grid.cells_across", "10".into()),
    ]
}

/// Overrides of a paper scene's first supply, `logs` logs over s = `supply.0` ...
/// `supply.1`, and of its end time, `end_s`.
pub fn supply_until(logs: usize, supply: (f64, f64), end_s: f64) -> Vec<(&'static str, String)> {
    vec![
        ("driftwood.supply[0].count", logs.to_string()),
        ("driftwood.supply[0].s_from_m", format!("{:?}", supply.0)),
        ("driftwood.supply[0].s_to_m", format!("{:?}", supply.1)),
        ("time.end_s", format!("{end_s:?}")),
    ]
}

/// Overrides that put the four piers of a paper scene at s = `s_m` (their n stays).
pub fn piers_at(s_m: f64) -> Vec<(&'static str, String)> {
    [
        "piers[0].s_m",
        "piers[1].s_m",
        "piers[2].s_m",
        "piers[3].s_m",
    ]
    .into_iter()
    .map(|k| (k, format!("{s_m:?}")))
    .collect()
}
