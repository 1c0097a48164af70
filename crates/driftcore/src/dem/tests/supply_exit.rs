//! Supply and exit: placement without overlap, rate supplies on schedule, logs passing the
//! downstream boundary (and the regression of a follower hitting a passed log), and a log
//! leaving through a bank as an error.
use super::*;

#[test]
fn supply_places_without_overlap_deterministically_and_fails_cleanly() {
    let ch = CHANNEL;
    let field = jam_field(&ch, 1.0);
    let region = Region::Polygon(vec![[2.0, 1.0], [20.0, 1.0], [20.0, 9.0], [2.0, 9.0]]);
    let mut a = jam_scene(&ch, DemParams::default());
    let mut b = jam_scene(&ch, DemParams::default());
    let ra = a
        .supply_now(&Placement::new(0, region.clone()), 150, 11, &field)
        .unwrap();
    b.supply_now(&Placement::new(0, region.clone()), 150, 11, &field)
        .unwrap();
    assert_eq!(ra, 0..150);
    for k in 0..150 {
        assert_eq!(a.pose(k), b.pose(k));
        assert!(region.contains([a.pose(k).x, a.pose(k).y]));
        assert!((a.twist(k).vx - 1.0).abs() < 1e-15, "local-flow velocity");
    }
    for i in 0..a.n_elements() {
        for j in (i + 1)..a.n_elements() {
            if a.log_of_element(i) == a.log_of_element(j) {
                continue;
            }
            let p = a.element_position(i);
            let q = a.element_position(j);
            assert!(
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() >= 0.2,
                "overlap between {i} and {j}"
            );
        }
    }
    // a second supply respects the logs already there; a different seed differs
    let mut c = jam_scene(&ch, DemParams::default());
    c.supply_now(&Placement::new(0, region.clone()), 150, 12, &field)
        .unwrap();
    assert_ne!(c.pose(0), a.pose(0));
    // too many logs for a small region: error, nothing added
    let tiny = Region::Rectangle {
        centre: [30.0, 5.0],
        half_size: [1.0, 1.0],
        angle_rad: 0.0,
    };
    let mut p = Placement::new(0, tiny);
    p.max_attempts_per_log = 200;
    match a.supply_now(&p, 100, 3, &field) {
        Err(Error::Driftwood { message, .. }) => {
            assert!(message.contains("could not place"), "{message}")
        }
        other => panic!("expected a placement error, got {other:?}"),
    }
    assert_eq!(a.n_logs(), 150);
    // aligned orientation
    let mut d = jam_scene(&ch, DemParams::default());
    let angled = Field::new([0.0, 0.0], [60.0, 10.0], 1.0, |_, _| (1.0, 1.0, 2.0));
    d.supply_now(
        &Placement::new(0, region).with_orientation(Orientation::AlongFlow { jitter_rad: 0.0 }),
        20,
        5,
        &angled,
    )
    .unwrap();
    for k in 0..20 {
        assert!((d.pose(k).theta - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }
}

#[test]
fn rate_supply_delivers_on_schedule() {
    let ch = CHANNEL;
    let field = jam_field(&ch, 1.0);
    let mut dem = jam_scene(&ch, DemParams::default());
    let region = Region::Rectangle {
        centre: [3.0, 5.0],
        half_size: [2.0, 4.0],
        angle_rad: 0.0,
    };
    let s = RateSupply::new(Placement::new(0, region), 2.0, 1.0, 3.0, 1);
    assert_eq!(s.total_logs(), 4);
    dem.add_rate_supply(s).unwrap();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut seen = Vec::new();
    while dem.time_s() < 4.0 - 1e-9 {
        let r = dem.advance(0.1, &field, &mut reaction).unwrap();
        seen.push((dem.time_s(), dem.n_logs(), r.supplied));
    }
    let at = |t: f64| seen.iter().find(|s| s.0 >= t - 1e-9).unwrap().1;
    assert_eq!(at(0.9), 0);
    assert_eq!(at(1.1), 1);
    assert_eq!(at(1.6), 2);
    assert_eq!(at(3.5), 4);
    assert_eq!(seen.iter().map(|s| s.2).sum::<usize>(), 4);
    assert_eq!(dem.supply_backlog(), 0);
}

#[test]
fn logs_leaving_downstream_pass_and_leaving_through_a_bank_is_an_error() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let field = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |_, _| (2.0, 0.0, 1.0));
    let mut dem = Setup::of(class.clone())
        .exit_at(20.0)
        .log(pose(15.0, 5.0, 0.0), moving(2.0, 0.0, 0.0))
        .log(pose(5.0, 5.0, 0.0), moving(2.0, 0.0, 0.0))
        .build();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut newly = 0;
    while dem.time_s() < 4.0 {
        newly += dem
            .advance(0.05, &field, &mut reaction)
            .unwrap()
            .newly_passed;
    }
    assert_eq!(dem.state(0), LogState::Passed);
    assert_ne!(dem.state(1), LogState::Passed);
    assert_eq!(newly, 1);
    assert!(dem.pose(0).x >= 20.0 && dem.pose(0).x < 20.2);
    let x_frozen = dem.pose(0).x;
    run(&mut dem, &field, 0.05, 4.5);
    assert_eq!(
        dem.pose(0).x,
        x_frozen,
        "a passed log is no longer simulated"
    );
    // no wall on the side: a cross flow pushes a log out through the bank
    let cross = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |_, _| (0.0, 2.0, 1.0));
    let mut dem = Setup::of(class)
        .exit_at(20.0)
        .log(pose(10.0, 8.0, 0.0), moving(0.0, 2.0, 0.0))
        .build();
    fails_on_log(
        &mut dem,
        &cross,
        0.05,
        5.0,
        "the log should have left",
        0,
        "bank",
    );
}

/// Regression: a log that passes the downstream boundary freezes where it left; the log
/// following right behind it must not run into it (the neighbour list must drop it at once).
#[test]
fn a_log_following_a_passed_log_does_not_hit_it() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let field = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |_, _| (2.0, 0.0, 1.0));
    let twist = moving(2.0, 0.0, 0.0);
    // end to end, 0.1 mm apart (listed as neighbours, not in contact), drifting with the water
    let mut dem = Setup::of(class)
        .exit_at(20.0)
        .log(pose(19.0, 5.0, 0.0), twist)
        .log(pose(17.9999, 5.0, 0.0), twist)
        .build();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let dt = dem.dt_dem();
    let mut slowest_after_pass = f64::INFINITY;
    while dem.time_s() < 0.7 {
        dem.advance(dt, &field, &mut reaction).unwrap();
        if dem.state(0) == LogState::Passed {
            slowest_after_pass = slowest_after_pass.min(dem.twist(1).vx);
        }
    }
    assert_eq!(dem.state(0), LogState::Passed);
    assert!(
        slowest_after_pass > 1.9,
        "the follower was stopped by the passed log: vx = {slowest_after_pass}"
    );
}
