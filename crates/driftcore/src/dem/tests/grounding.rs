//! Grounding and the dry-cell rule: a grounded log stays put until the water rises; no log is
//! dragged onto a dry cell.
use super::*;

#[test]
fn grounded_log_stays_put_then_floats_off_when_the_water_rises() {
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    let shape = class.build(1000.0, 9.81).unwrap();
    assert!((shape.draft_m - 0.1274).abs() < 1e-3);
    let mut dem = Setup::of(class)
        .log(pose(6.0, 0.0, 0.4), Twist::default())
        .build();
    let bar = |h_bar: f64| {
        Field::new([-10.0, -10.0], [100.0, 10.0], 0.5, move |x, _| {
            (1.0, 0.0, if (3.0..9.0).contains(&x) { h_bar } else { 1.0 })
        })
    };
    let low = bar(0.05);
    run(&mut dem, &low, 0.05, 10.0);
    let p = dem.pose(0);
    let moved = ((p.x - 6.0).powi(2) + p.y.powi(2)).sqrt();
    assert!(moved < 0.01, "grounded log moved {moved} m");
    assert!((p.theta - 0.4).abs() < 1e-3);
    assert_eq!(dem.state(0), LogState::Grounded);
    assert_eq!(dem.counts(), (0, 1, 0));
    // the water rises above the draft: it floats and goes with the flow
    let high = bar(0.5);
    run(&mut dem, &high, 0.05, 15.0);
    assert_eq!(dem.state(0), LogState::Floating);
    assert!(
        dem.pose(0).x > 8.0,
        "log did not float off: {:?}",
        dem.pose(0)
    );
    assert!(dem.twist(0).vx > 0.5);
}

#[test]
fn log_is_never_dragged_onto_a_dry_cell() {
    // straight shoreline across the flow, and an oblique one the log should slide along
    for (u, v, oblique) in [(1.0, 0.0, false), (1.0, 1.5, true)] {
        let shore = move |x: f64, y: f64| if oblique { x + 0.5 * y } else { x };
        let field = Field::new([-10.0, -20.0], [40.0, 40.0], 0.5, move |x, y| {
            if shore(x, y) < 10.0 {
                (u, v, 1.0)
            } else {
                (0.0, 0.0, 0.0)
            }
        });
        let class = LogClass::stem("log", 2.0, 0.2, 0.7);
        let dry = DemParams::default().dry_depth;
        let mut dem = Setup::of(class)
            .log(pose(5.0, 0.0, 0.3), moving(u, v, 0.0))
            .build();
        let mut reaction = vec![[0.0; 2]; field.n_cells()];
        let dt_flow = 5.0 * dem.dt_dem();
        let mut touched = false;
        while dem.time_s() < 20.0 {
            dem.advance(dt_flow, &field, &mut reaction).unwrap();
            for e in dem.element_range(0) {
                let h = dem.element_depth(e).unwrap();
                assert!(
                    h >= dry,
                    "element {e} on a dry cell at t = {}",
                    dem.time_s()
                );
                let p = dem.element_position(e);
                touched |= shore(p[0], p[1]) > 9.9;
            }
        }
        assert!(touched, "the log never reached the shore");
        if oblique {
            assert!(
                dem.pose(0).y > 2.0,
                "the log should slide along the shore: {:?}",
                dem.pose(0)
            );
        }
    }
}
