//! Phase timings (a test of what they count, not of how long anything takes), and the speed
//! measurements (ignored tests that print rates; speed is measured in `benches/`).
use super::*;

#[test]
fn phase_timings_count_the_work_and_time_every_phase() {
    let field = Field::new([-50.0, -50.0], [50.0, 50.0], 1.0, |_, _| (1.0, 0.2, 2.0));
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    // every element in every sub-step: the uniform reference
    let params = DemParams {
        local_steps: false,
        ..DemParams::default()
    };
    let mut setup = Setup::of(class).params(params);
    for k in 0..30 {
        let (x, y) = (-20.0 + 3.0 * (k % 10) as f64, -10.0 + 5.0 * (k / 10) as f64);
        setup = setup.log(pose(x, y, 0.1 * k as f64), Twist::default());
    }
    let mut dem = setup.build();
    assert_eq!(dem.timings(), DemTimings::default());
    let n_el = dem.n_elements() as u64;
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut substeps = 0;
    for _ in 0..5 {
        substeps += dem.advance(0.01, &field, &mut reaction).unwrap().substeps as u64;
    }
    let t = dem.timings();
    assert_eq!(t.substeps, substeps);
    assert_eq!(t.element_substeps, substeps * n_el);
    for (name, s) in t.phases() {
        assert!(s >= 0.0 && s.is_finite(), "{name}: {s}");
    }
    assert!(
        t.fluid_s > 0.0 && t.bodies_s > 0.0 && t.neighbours_s > 0.0,
        "{t:?}"
    );
    let phases: f64 = t.phases().iter().map(|(_, s)| s).sum();
    assert_eq!(t.total_s(), phases, "the total is the sum of the phases");
    assert!(t.element_substeps_per_s() > 0.0);
    assert!(t.summary().contains("fluid sampling"));
    let d = dem.timings() - t;
    assert_eq!(d.substeps, 0);
    assert_eq!(d.total_s(), 0.0);
}

// ----- speed (a measurement, not a test) -------------------------------------------------------

/// User + system CPU time of this process [s] (Linux), to measure the rate per CPU second
/// on a machine shared with other work.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Element sub-steps per second, free drifting and jammed, 5 000 and 50 000 elements.
/// `cargo test --release -- --ignored --nocapture dem_speed` (set RAYON_NUM_THREADS=1 for
/// the per-core rate).
#[test]
#[ignore]
fn dem_speed() {
    for &n_logs in &[1_000usize, 10_000] {
        for jammed in [false, true] {
            if std::env::var("DEM_SPEED_CASE")
                .is_ok_and(|c| c != format!("{n_logs}{}", if jammed { "j" } else { "f" }))
            {
                continue;
            }
            let class = LogClass::stem("log", 1.0, 0.2, 0.7);
            let cols = (n_logs as f64).sqrt().ceil() as usize;
            let (width, spacing_x, spacing_y) = if jammed {
                (cols as f64 * 1.0, 0.2, 1.0)
            } else {
                (cols as f64 * 3.0, 3.0, 3.0)
            };
            let length = cols as f64 * spacing_x + 20.0;
            let walls = if jammed {
                let mut w = bank_walls(
                    &[[-50.0, width], [length, width]],
                    &[[-50.0, 0.0], [length, 0.0]],
                );
                w.push(Wall::one_sided(
                    [length - 5.0, 0.0],
                    [length - 5.0, width],
                    WallSide::Left,
                ));
                w
            } else {
                vec![]
            };
            let mut setup = Setup::of(class).k_n(1e6).walls(walls);
            let field = Field::new(
                [-50.0, -10.0],
                [length + 10.0, width + 10.0],
                2.0,
                |_, _| (1.0, 0.0, 2.0),
            );
            for k in 0..n_logs {
                let (i, j) = (k / cols, k % cols);
                // jammed: broadside logs in touching rows, packed against the downstream wall
                let x = if jammed {
                    length - 5.0 - 0.1 - i as f64 * spacing_x
                } else {
                    5.0 + i as f64 * spacing_x
                };
                let y = 0.5 + j as f64 * spacing_y;
                let theta = if jammed {
                    std::f64::consts::FRAC_PI_2
                } else {
                    0.3 * (k % 7) as f64
                };
                setup = setup.log(pose(x, y, theta), moving(1.0, 0.0, 0.0));
            }
            let mut dem = setup.build();
            let mut reaction = vec![[0.0; 2]; field.n_cells()];
            dem.advance(200.0 * dem.dt_dem(), &field, &mut reaction)
                .unwrap(); // warm up
            let start = std::time::Instant::now();
            let cpu0 = process_cpu_seconds();
            let mut steps = 0;
            let fixed: Option<usize> = crate::test_util::env_number("DEM_SPEED_STEPS");
            while fixed.map_or(start.elapsed().as_secs_f64() < 3.0, |n| steps < n) {
                steps += dem
                    .advance(100.0 * dem.dt_dem(), &field, &mut reaction)
                    .unwrap()
                    .substeps;
            }
            let wall = start.elapsed().as_secs_f64();
            let cpu = process_cpu_seconds().map(|c| c - cpu0.unwrap_or(0.0));
            let work = (steps * dem.n_elements()) as f64;
            eprintln!(
                "{} elements, {}: {:.3e} element sub-steps/s of wall time on {} threads, {} per CPU second ({} contacts)",
                dem.n_elements(),
                if jammed { "jammed" } else { "free drifting" },
                work / wall,
                rayon::current_num_threads(),
                cpu.map_or("?".to_string(), |c| format!("{:.3e}", work / c)),
                dem.contact_count().0
            );
        }
    }
}

/// Where the time of the paper's scene goes (Fig. 3: 100 logs of 50 elements, four piers,
/// 280 × 20 cells): wall time of the DEM sub-steps (`Driftwood::advance`, which includes
/// sampling the flow at every element every sub-step) against the flow step, per simulated
/// second, from t = 0 without spin-up, as [`crate::Model::step`] measures them
/// ([`crate::model::StepTiming`]), and the CPU time of the whole. A measurement, not a test:
/// `cargo test --release -p driftcore --lib -- --ignored --nocapture paper_scene_time_split`
/// (PAPER_SCENE_SECONDS sets the simulated time, default 5; RAYON_NUM_THREADS the threads).
#[test]
#[ignore]
fn paper_scene_time_split() {
    let t_end: f64 = crate::test_util::env_or("PAPER_SCENE_SECONDS", 5.0);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/paper/meander_piers.toml");
    let scene = crate::Scene::from_path(&path)
        .unwrap()
        .with_override("initial.spinup_s", "0")
        .unwrap();
    let mut sim = crate::Simulation::new(scene).unwrap();
    let m = &mut sim.model;
    let (before, cpu0) = (m.timing, process_cpu_seconds().unwrap_or(0.0));
    let (mut steps, mut substeps) = (0usize, 0usize);
    let t0 = m.time_s;
    while m.time_s < t0 + t_end - 1e-9 {
        let dt = m.stable_dt().min(t0 + t_end - m.time_s);
        m.step(dt).unwrap();
        let d = m.dem.as_ref().expect("the paper scene has driftwood");
        substeps += d.last_report.substeps;
        steps += 1;
    }
    let cpu = process_cpu_seconds().unwrap_or(0.0) - cpu0;
    let t = m.timing;
    let (dem_wall, flow_wall, reaction_wall) = (
        t.dem_s - before.dem_s,
        t.flow_s - before.flow_s,
        t.reaction_s - before.reaction_s,
    );
    let n_el = m.dem.as_ref().unwrap().system.n_elements();
    eprintln!(
        "paper scene, {t_end} s simulated on {} threads: {steps} flow steps, {substeps} DEM sub-steps of {n_el} elements; \
         per simulated second: DEM {:.2} s wall, flow {:.3} s wall, reaction {:.4} s wall, {:.2} s CPU in all; DEM {:.3e} element sub-steps per wall s",
        rayon::current_num_threads(),
        dem_wall / t_end,
        flow_wall / t_end,
        reaction_wall / t_end,
        cpu / t_end,
        (substeps * n_el) as f64 / dem_wall.max(1e-9)
    );
}
