//! Piers and banks: a log pushed against a pier comes to rest without penetrating it and
//! sleeps there while loading the flow; bank walls hold logs in a cross flow.
use super::*;

/// A 2 m log at rest across the flow (along y), 3 m upstream of a pier of radius 0.25 m at
/// (10, 5); k_n = 1e6.
fn log_across_the_flow_before_a_pier() -> DemSystem {
    Setup::of(LogClass::stem("log", 2.0, 0.2, 0.7))
        .k_n(1e6)
        .obstacles(vec![Obstacle::circle([10.0, 5.0], 0.25)])
        .log(
            pose(7.0, 5.0, std::f64::consts::FRAC_PI_2),
            Twist::default(),
        )
        .build()
}

#[test]
fn log_pushed_against_a_pier_comes_to_rest_without_penetrating() {
    let field = Field::new([-10.0, -10.0], [50.0, 20.0], 1.0, |_, _| (1.0, 0.0, 2.0));
    let mut dem = log_across_the_flow_before_a_pier();
    let rep = run(&mut dem, &field, 0.05, 30.0);
    let t = dem.twist(0);
    assert!(
        (t.vx * t.vx + t.vy * t.vy).sqrt() < 1e-3 && t.omega.abs() < 1e-3,
        "still moving: {t:?}"
    );
    assert!(
        rep.max_boundary_overlap_ratio < 0.05,
        "overlap {}",
        rep.max_boundary_overlap_ratio
    );
    assert!(rep.max_boundary_overlap_ratio > 0.0);
    for e in dem.element_range(0) {
        assert!(dem.element_position(e)[0] < 10.0 - 0.25);
    }
    assert!(dem.contact_clusters().touches_obstacle[0]);
}

#[test]
fn a_log_at_rest_against_a_pier_sleeps_keeps_loading_the_flow_and_wakes_when_the_water_speeds_up() {
    let speed = std::sync::atomic::AtomicU64::new(1.0f64.to_bits());
    let field = Field::new([-10.0, -10.0], [50.0, 20.0], 1.0, |_, _| {
        (
            f64::from_bits(speed.load(std::sync::atomic::Ordering::Relaxed)),
            0.0,
            2.0,
        )
    });
    let mut dem = log_across_the_flow_before_a_pier();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut asleep_at = None;
    let mut last = StepReport::default();
    let mut awake_overlap = 0.0;
    for k in 0..600 {
        reaction.iter_mut().for_each(|r| *r = [0.0; 2]);
        last = dem.advance(0.05, &field, &mut reaction).unwrap();
        if last.asleep_logs == 1 && asleep_at.is_none() {
            asleep_at = Some(k);
        }
        if asleep_at.is_none() {
            awake_overlap = last.max_boundary_overlap_ratio;
        }
        if asleep_at.is_some_and(|a| k > a + 20) {
            break;
        }
    }
    let a = asleep_at.expect("the log at rest against the pier never fell asleep");
    // asleep: no sub-step, the pose held, the drag of the water on a log at rest still
    // handed to the flow (and booked as held by the pier)
    assert_eq!(last.substeps, 0, "a sleeping log took sub-steps");
    assert_eq!(last.free_steps, 0);
    // its contacts with the pier are held, and counted, while no sub-step runs
    assert!(last.boundary_contacts > 0, "{last:?}");
    assert_eq!(last.contacts, 0);
    // and so is their overlap, which no sub-step measures while it sleeps
    assert!(awake_overlap > 0.0);
    assert!(
        (last.max_boundary_overlap_ratio - awake_overlap).abs() < 0.05 * awake_overlap,
        "overlap held while asleep {}, {awake_overlap} in the last step awake",
        last.max_boundary_overlap_ratio
    );
    let held = dem.pose(0);
    let shape = dem.shapes()[0].clone();
    let expected = 0.05 * shape.drag_factor * 1.0 * shape.n_elements as f64;
    let got: f64 = reaction.iter().map(|r| r[0]).sum();
    assert!(
        (got - expected).abs() < 1e-9 * expected,
        "drag on the sleeping log {got} N s, expected β u dt = {expected}"
    );
    assert!((last.boundary_impulse[0] + got).abs() < 1e-9 * expected);
    eprintln!("asleep after {:.2} s at the pier", 0.05 * a as f64);
    // the water speeds up by 20 %: the island wakes and the log moves again
    speed.store(1.2f64.to_bits(), std::sync::atomic::Ordering::Relaxed);
    let r = dem.advance(0.05, &field, &mut reaction).unwrap();
    assert_eq!(r.asleep_logs, 0, "did not wake");
    assert!(r.substeps > 0);
    assert!(dem.pose(0) != held, "woken log did not move");
    assert!(dem.contact_clusters().touches_obstacle[0]);
}

#[test]
fn bank_walls_keep_logs_in_a_cross_flow() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let cross = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |_, _| (0.5, 2.0, 1.0));
    let walls = bank_walls(&[[0.0, 10.0], [20.0, 10.0]], &[[0.0, 0.0], [20.0, 0.0]]);
    let mut dem = Setup::of(class)
        .walls(walls)
        .exit_at(20.0)
        .log(pose(5.0, 8.0, 0.2), moving(0.0, 2.0, 0.0))
        .build();
    let rep = run(&mut dem, &cross, 0.05, 5.0);
    assert!(rep.max_boundary_overlap_ratio < 0.05 && rep.max_boundary_overlap_ratio > 0.0);
    for e in dem.element_range(0) {
        assert!(dem.element_position(e)[1] < 10.0 - 0.09);
    }
    assert!(dem.contact_clusters().touches_wall[0]);
}

/// Two 2 m logs across the flow before the pier of [`log_across_the_flow_before_a_pier`]:
/// the first rests against the pier, the second against the first, which `slide` keeps
/// sliding sideways at `slide` m/s (set before every flow step). Returns the system after
/// `steps` flow steps of 0.05 s, the most logs asleep at once, and the largest departure of
/// the logs' momentum change from the impulses the step reports (drag, obstacles, bed).
fn pressed_jam(params: DemParams, slide: f64, steps: usize) -> (DemSystem, usize, f64) {
    let field = Field::new([-10.0, -10.0], [50.0, 20.0], 1.0, |_, _| (1.0, 0.0, 2.0));
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut dem = Setup::of(LogClass::stem("log", 2.0, 0.2, 0.7))
        .params(DemParams { k_n: 1e6, ..params })
        .obstacles(vec![Obstacle::circle([10.0, 5.0], 0.25)])
        .log(pose(9.2, 5.0, half_pi), Twist::default())
        .log(pose(8.7, 5.0, half_pi), Twist::default())
        .build();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let (mut most_asleep, mut worst) = (0, 0.0f64);
    for k in 0..steps {
        if k >= 40 {
            let t = dem.twist(1);
            dem.set_twist(1, Twist { vy: slide, ..t });
        }
        let p0 = dem.momentum();
        let asleep_before = dem.logs.bscratch[0].asleep;
        reaction.iter_mut().for_each(|r| *r = [0.0; 2]);
        let r = dem.advance(0.05, &field, &mut reaction).unwrap();
        let p1 = dem.momentum();
        // (the step in which a log falls asleep zeroes its velocity: below sleep_speed_ms)
        if asleep_before == dem.logs.bscratch[0].asleep {
            for c in 0..2 {
                let booked = r.drag_impulse[c] + r.boundary_impulse[c] + r.bed_impulse[c];
                worst = worst.max((p1[c] - p0[c] - booked).abs());
            }
        }
        most_asleep = most_asleep.max(r.asleep_logs);
    }
    (dem, most_asleep, worst)
}

#[test]
fn calm_logs_sleep_while_a_slow_log_keeps_pressing_on_them_and_a_fast_one_wakes_them() {
    // the second log slides at 0.05 m/s along the first: never calm (0.01 m/s), slower than
    // dem.wake_speed_ms (0.3 m/s)
    let calm = DemParams {
        sleep_calm_logs: true,
        ..Default::default()
    };
    let (dem, asleep, worst) = pressed_jam(calm.clone(), 0.05, 200);
    assert_eq!(
        asleep, 1,
        "the log at rest against the pier did not sleep alone"
    );
    assert!(dem.logs.bscratch[0].asleep && !dem.logs.bscratch[1].asleep);
    // the sleeping log's pier contacts still count beside the awake log's pair contacts
    let (ee, eb) = dem.contact_count();
    assert!(ee > 0 && eb > 0, "contacts {ee}, boundary contacts {eb}");
    // the second log still presses on it (held, not through it: overlaps < 5 % of d) and
    // was moved along it
    let gap = dem
        .element_range(0)
        .flat_map(|i| dem.element_range(1).map(move |j| (i, j)))
        .map(|(i, j)| {
            let (p, q) = (dem.element_position(i), dem.element_position(j));
            (p[0] - q[0]).hypot(p[1] - q[1])
        })
        .fold(f64::INFINITY, f64::min);
    assert!(
        gap > 0.95 * 0.2 && gap < 0.2,
        "closest elements {gap} m apart"
    );
    assert!(dem.pose(1).y > dem.pose(0).y + 0.05);
    // the push on the sleeping log is booked as held by the pier: the momentum balance of
    // each step closes
    let scale = 0.05 * dem.shapes()[0].drag_factor * dem.shapes()[0].n_elements as f64;
    assert!(
        worst < 1e-12 * scale,
        "momentum change off the impulses by {worst} N s"
    );
    // without the switch only whole clusters sleep: none here
    let whole = DemParams {
        sleep_calm_logs: false,
        ..Default::default()
    };
    let (_, asleep_whole, _) = pressed_jam(whole, 0.05, 200);
    assert_eq!(asleep_whole, 0);
    // a log faster than wake_speed_ms wakes the island it may reach
    let (dem, _, _) = pressed_jam(calm, 0.05, 200);
    let mut dem = dem;
    let field = Field::new([-10.0, -10.0], [50.0, 20.0], 1.0, |_, _| (1.0, 0.0, 2.0));
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let t = dem.twist(1);
    dem.set_twist(1, Twist { vy: 0.5, ..t });
    let r = dem.advance(0.05, &field, &mut reaction).unwrap();
    assert_eq!(r.asleep_logs, 0, "a log at 0.5 m/s did not wake the island");
}
