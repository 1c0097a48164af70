//! Collisions (eqs. 3–5): head-on impacts of elements and logs, and a log on a pier, bounce
//! with the input restitution and last the contact duration of the law.
use super::*;

/// Result of a two-body collision measured from the trajectory.
struct Collision {
    restitution: f64,
    duration: f64,
}

/// Runs one-sub-step flow steps until the bodies separate, measuring the overlap δ(t) with
/// `overlap(dem)` (positive in contact) and the approach speed with `approach(dem)`.
fn measure(
    dem: &mut DemSystem,
    overlap: impl Fn(&DemSystem) -> f64,
    approach: impl Fn(&DemSystem) -> f64,
) -> Collision {
    let field = still(5.0);
    let dt = dem.dt_dem();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let v0 = approach(dem);
    let mut prev = overlap(dem);
    assert!(prev < 0.0);
    let (mut t_on, mut t_off) = (None, None);
    for n in 0..2_000_000 {
        dem.advance(dt, &field, &mut reaction).unwrap();
        let d = overlap(dem);
        let t = (n + 1) as f64 * dt;
        // positions move linearly within a sub-step: interpolation is exact
        if t_on.is_none() && prev <= 0.0 && d > 0.0 {
            t_on = Some(t - dt * d / (d - prev));
        }
        if t_on.is_some() && prev > 0.0 && d <= 0.0 {
            t_off = Some(t - dt * d / (d - prev));
            break;
        }
        prev = d;
    }
    // a few more steps to be sure the bodies are free
    for _ in 0..10 {
        dem.advance(dt, &field, &mut reaction).unwrap();
    }
    let v1 = approach(dem);
    Collision {
        restitution: -v1 / v0,
        duration: t_off.unwrap() - t_on.unwrap(),
    }
}

/// [`measure`] for two logs 0 and 1 meeting head-on along x ([`Setup::head_on`]).
fn measure_head_on(dem: &mut DemSystem) -> Collision {
    measure(
        dem,
        |d| -min_gap(d, 0, 1),
        |d| d.twist(0).vx - d.twist(1).vx,
    )
}

fn collision_params(e: f64, mode: ContactMass, dt_fraction_of_tc: f64, m_star: f64) -> DemParams {
    let k_n = 1e6;
    let zeta = contact::damping_ratio_for_restitution(e);
    let t_c = contact::contact_duration(k_n, m_star, zeta);
    DemParams {
        k_n,
        restitution: e,
        damping_mass: mode,
        friction: 0.0,
        dt_dem: Some(t_c * dt_fraction_of_tc),
        ..DemParams::default()
    }
}

fn min_gap(dem: &DemSystem, a: usize, b: usize) -> f64 {
    let mut g = f64::INFINITY;
    for i in dem.element_range(a) {
        for j in dem.element_range(b) {
            let p = dem.element_position(i);
            let q = dem.element_position(j);
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
                - 0.5 * (dem.element_diameter(i) + dem.element_diameter(j));
            g = g.min(d);
        }
    }
    g
}

fn check_collision(c: &Collision, e: f64, t_c: f64, what: &str) {
    eprintln!(
        "{what}: restitution {:.5} (input {e}), contact duration {:.6e} s (formula {t_c:.6e} s)",
        c.restitution, c.duration
    );
    assert!(
        (c.restitution / e - 1.0).abs() < 0.01,
        "{what}: restitution {} vs {e}",
        c.restitution
    );
    assert!(
        (c.duration / t_c - 1.0).abs() < 0.01,
        "{what}: contact duration {} vs {t_c}",
        c.duration
    );
}

#[test]
fn head_on_single_elements_have_the_input_restitution_and_duration() {
    let class = LogClass::stem("ball", 0.2, 0.2, 0.7).with_drag_coefficient(0.0);
    let m = class.build(1000.0, 9.81).unwrap().element_mass;
    for &e in &[0.5, 0.9] {
        for mode in [ContactMass::Element, ContactMass::Body] {
            let p = collision_params(e, mode, 1.0 / 400.0, 0.5 * m);
            let mut dem = Setup::of(class.clone())
                .params(p)
                .head_on(0.3, [0.0, 0.0], 0.5)
                .build();
            let c = measure_head_on(&mut dem);
            let t_c = contact::contact_duration(1e6, 0.5 * m, dem.damping_ratio());
            check_collision(&c, e, t_c, &format!("single elements e={e} {mode:?}"));
        }
    }
}

#[test]
fn head_on_logs_along_their_axis_bounce_with_the_input_restitution() {
    // body-mass damping: one contact between the end elements, m* = M/2
    let class = LogClass::stem("log", 1.0, 0.2, 0.7).with_drag_coefficient(0.0);
    let shape = class.build(1000.0, 9.81).unwrap();
    assert_eq!(shape.n_elements, 5);
    for &e in &[0.5, 0.9] {
        let m_star = 0.5 * shape.body_mass;
        let p = collision_params(e, ContactMass::Body, 1.0 / 400.0, m_star);
        let mut dem = Setup::of(class.clone())
            .params(p)
            .head_on(0.6, [0.0, std::f64::consts::PI], 0.4)
            .build();
        let c = measure_head_on(&mut dem);
        let t_c = contact::contact_duration(1e6, m_star, dem.damping_ratio());
        check_collision(&c, e, t_c, &format!("axial logs e={e}"));
        assert!(dem.twist(0).omega.abs() < 1e-12 && dem.twist(0).vy.abs() < 1e-12);
    }
}

#[test]
fn head_on_logs_broadside_bounce_with_the_input_restitution_with_element_damping() {
    // five element pairs in parallel, each its own oscillator of m* = m/2
    let class = LogClass::stem("log", 1.0, 0.2, 0.7).with_drag_coefficient(0.0);
    let shape = class.build(1000.0, 9.81).unwrap();
    let half = std::f64::consts::FRAC_PI_2;
    let m_star = 0.5 * shape.element_mass;
    // The broadside impact at restitution `e`: what was measured, and the damping ratio.
    let broadside = |e: f64, damping: ContactMass| {
        let mut dem = Setup::of(class.clone())
            .params(collision_params(e, damping, 1.0 / 400.0, m_star))
            .head_on(0.15, [half, half], 0.4)
            .build();
        (measure_head_on(&mut dem), dem.damping_ratio())
    };
    for &e in &[0.5, 0.9] {
        let (c, z) = broadside(e, ContactMass::Element);
        let t_c = contact::contact_duration(1e6, m_star, z);
        check_collision(&c, e, t_c, &format!("broadside logs e={e}"));
    }
    // with body-mass damping the same broadside impact is over-damped (documented)
    let e = 0.5;
    let (c, _) = broadside(e, ContactMass::Body);
    assert!(
        c.restitution < 0.8 * e && c.restitution > 0.0,
        "broadside with body damping: e = {}",
        c.restitution
    );
}

#[test]
fn log_hitting_a_pier_end_on_bounces_with_the_input_restitution() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7).with_drag_coefficient(0.0);
    let shape = class.build(1000.0, 9.81).unwrap();
    let pier = Obstacle::circle([1.0, 0.0], 0.3);
    for &e in &[0.5, 0.9] {
        // the pier has infinite mass: m* = M (no rotation for a contact on the axis)
        let p = collision_params(e, ContactMass::Body, 1.0 / 400.0, shape.body_mass);
        let mut dem = Setup::of(class.clone())
            .params(p)
            .obstacles(vec![pier])
            .log(pose(0.0, 0.0, 0.0), moving(0.5, 0.0, 0.0))
            .build();
        let gap = |d: &DemSystem| {
            let q = d.element_position(4);
            ((q[0] - 1.0).powi(2) + q[1].powi(2)).sqrt() - 0.3 - 0.1
        };
        let c = measure(&mut dem, move |d| -gap(d), |d| d.twist(0).vx);
        let t_c = contact::contact_duration(1e6, shape.body_mass, dem.damping_ratio());
        check_collision(&c, e, t_c, &format!("log on pier e={e}"));
    }
    // a single element on a fixed element (the paper's obstacle), element damping, m* = m
    let ball = LogClass::stem("ball", 0.2, 0.2, 0.7).with_drag_coefficient(0.0);
    let m = ball.build(1000.0, 9.81).unwrap().element_mass;
    let fixed = Obstacle::circle([0.5, 0.0], 0.1);
    let p = collision_params(0.5, ContactMass::Element, 1.0 / 400.0, m);
    let mut dem = Setup::of(ball)
        .params(p)
        .obstacles(vec![fixed])
        .log(Pose::default(), moving(0.3, 0.0, 0.0))
        .build();
    let c = measure(
        &mut dem,
        |d| d.element_position(0)[0] - 0.3,
        |d| d.twist(0).vx,
    );
    check_collision(
        &c,
        0.5,
        contact::contact_duration(1e6, m, dem.damping_ratio()),
        "element on fixed element",
    );
}
