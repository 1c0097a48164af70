//! Scenario tests of the whole DEM: collisions, drag relaxation, piers, rotation, jams,
//! grounding, dry cells, supply and exit, thread-count determinism, parameter errors.
use super::contact;
use super::*;
use crate::error::Error;

/// A synthetic flow field on the box `lo..hi` (None outside) with square cells of `cell` m
/// for the reaction; `f(x, y)` gives (u, v, depth).
pub(crate) struct Field<F: Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    pub f: F,
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub cell: f64,
    pub nx: usize,
    pub ny: usize,
}

impl<F: Fn(f64, f64) -> (f64, f64, f64) + Sync> Field<F> {
    pub fn new(lo: [f64; 2], hi: [f64; 2], cell: f64, f: F) -> Self {
        let nx = ((hi[0] - lo[0]) / cell).ceil() as usize;
        let ny = ((hi[1] - lo[1]) / cell).ceil() as usize;
        Field {
            f,
            lo,
            hi,
            cell,
            nx,
            ny,
        }
    }
}

impl<F: Fn(f64, f64) -> (f64, f64, f64) + Sync> FluidField for Field<F> {
    fn sample(&self, x: f64, y: f64, _hint: usize) -> Option<FluidSample> {
        if !(x >= self.lo[0] && x < self.hi[0] && y >= self.lo[1] && y < self.hi[1]) {
            return None;
        }
        let i = (((x - self.lo[0]) / self.cell) as usize).min(self.nx - 1);
        let j = (((y - self.lo[1]) / self.cell) as usize).min(self.ny - 1);
        let (u, v, depth) = (self.f)(x, y);
        Some(FluidSample {
            u,
            v,
            depth,
            bed: -depth,
            cell: i * self.ny + j,
        })
    }
    fn n_cells(&self) -> usize {
        self.nx * self.ny
    }
}

fn still(depth: f64) -> Field<impl Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    Field::new([-100.0, -100.0], [100.0, 100.0], 1.0, move |_, _| {
        (0.0, 0.0, depth)
    })
}

fn run(dem: &mut DemSystem, field: &impl FluidField, dt_flow: f64, t_end: f64) -> StepReport {
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut worst = StepReport::default();
    while dem.time_s() < t_end - 1e-12 {
        let r = dem.advance(dt_flow, field, &mut reaction).unwrap();
        worst.max_overlap_ratio = worst.max_overlap_ratio.max(r.max_overlap_ratio);
        worst.max_boundary_overlap_ratio = worst
            .max_boundary_overlap_ratio
            .max(r.max_boundary_overlap_ratio);
        worst.contacts = r.contacts;
        worst.boundary_contacts = r.boundary_contacts;
        worst.passed = r.passed;
        worst.history_overflow += r.history_overflow;
    }
    worst
}

// ----- collisions --------------------------------------------------------------------------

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

fn collision_params(e: f64, mode: DampingMass, dt_fraction_of_tc: f64, m_star: f64) -> DemParams {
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
        for mode in [DampingMass::Element, DampingMass::Body] {
            let p = collision_params(e, mode, 1.0 / 400.0, 0.5 * m);
            let mut dem = DemSystem::new(p, vec![class.clone()], vec![], vec![]).unwrap();
            dem.add_log(
                0,
                Pose {
                    x: -0.3,
                    y: 0.0,
                    theta: 0.0,
                },
                Twist {
                    vx: 0.5,
                    ..Default::default()
                },
            )
            .unwrap();
            dem.add_log(
                0,
                Pose {
                    x: 0.3,
                    y: 0.0,
                    theta: 0.0,
                },
                Twist {
                    vx: -0.5,
                    ..Default::default()
                },
            )
            .unwrap();
            let c = measure(
                &mut dem,
                |d| -min_gap(d, 0, 1),
                |d| d.twist(0).vx - d.twist(1).vx,
            );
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
        let p = collision_params(e, DampingMass::Body, 1.0 / 400.0, m_star);
        let mut dem = DemSystem::new(p, vec![class.clone()], vec![], vec![]).unwrap();
        dem.add_log(
            0,
            Pose {
                x: -0.6,
                y: 0.0,
                theta: 0.0,
            },
            Twist {
                vx: 0.4,
                ..Default::default()
            },
        )
        .unwrap();
        dem.add_log(
            0,
            Pose {
                x: 0.6,
                y: 0.0,
                theta: std::f64::consts::PI,
            },
            Twist {
                vx: -0.4,
                ..Default::default()
            },
        )
        .unwrap();
        let c = measure(
            &mut dem,
            |d| -min_gap(d, 0, 1),
            |d| d.twist(0).vx - d.twist(1).vx,
        );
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
    for &e in &[0.5, 0.9] {
        let m_star = 0.5 * shape.element_mass;
        let p = collision_params(e, DampingMass::Element, 1.0 / 400.0, m_star);
        let mut dem = DemSystem::new(p, vec![class.clone()], vec![], vec![]).unwrap();
        dem.add_log(
            0,
            Pose {
                x: -0.15,
                y: 0.0,
                theta: half,
            },
            Twist {
                vx: 0.4,
                ..Default::default()
            },
        )
        .unwrap();
        dem.add_log(
            0,
            Pose {
                x: 0.15,
                y: 0.0,
                theta: half,
            },
            Twist {
                vx: -0.4,
                ..Default::default()
            },
        )
        .unwrap();
        let c = measure(
            &mut dem,
            |d| -min_gap(d, 0, 1),
            |d| d.twist(0).vx - d.twist(1).vx,
        );
        let t_c = contact::contact_duration(1e6, m_star, dem.damping_ratio());
        check_collision(&c, e, t_c, &format!("broadside logs e={e}"));
    }
    // with body-mass damping the same broadside impact is over-damped (documented)
    let e = 0.5;
    let m_star = 0.5 * shape.element_mass;
    let p = collision_params(e, DampingMass::Body, 1.0 / 400.0, m_star);
    let mut dem = DemSystem::new(p, vec![class.clone()], vec![], vec![]).unwrap();
    dem.add_log(
        0,
        Pose {
            x: -0.15,
            y: 0.0,
            theta: half,
        },
        Twist {
            vx: 0.4,
            ..Default::default()
        },
    )
    .unwrap();
    dem.add_log(
        0,
        Pose {
            x: 0.15,
            y: 0.0,
            theta: half,
        },
        Twist {
            vx: -0.4,
            ..Default::default()
        },
    )
    .unwrap();
    let c = measure(
        &mut dem,
        |d| -min_gap(d, 0, 1),
        |d| d.twist(0).vx - d.twist(1).vx,
    );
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
        let p = collision_params(e, DampingMass::Body, 1.0 / 400.0, shape.body_mass);
        let mut dem = DemSystem::new(p, vec![class.clone()], vec![pier], vec![]).unwrap();
        dem.add_log(
            0,
            Pose {
                x: 0.0,
                y: 0.0,
                theta: 0.0,
            },
            Twist {
                vx: 0.5,
                ..Default::default()
            },
        )
        .unwrap();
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
    let p = collision_params(0.5, DampingMass::Element, 1.0 / 400.0, m);
    let mut dem = DemSystem::new(p, vec![ball], vec![fixed], vec![]).unwrap();
    dem.add_log(
        0,
        Pose::default(),
        Twist {
            vx: 0.3,
            ..Default::default()
        },
    )
    .unwrap();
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

// ----- drag ---------------------------------------------------------------------------------

#[test]
fn log_released_in_uniform_flow_follows_the_drag_ode() {
    let u0 = 1.5;
    let field = Field::new([-10.0, -10.0], [50.0, 10.0], 1.0, move |_, _| {
        (u0, 0.0, 2.0)
    });
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    let shape = class.build(1000.0, 9.81).unwrap();
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], vec![]).unwrap();
    dem.add_log(
        0,
        Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.5,
        },
        Twist::default(),
    )
    .unwrap();
    // m dv/dt = c N (U − v)² with M = N m  →  v = U − U / (1 + U c t / m)
    let k = shape.drag_factor / shape.element_mass;
    let tau = 1.0 / (k * u0);
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut drag_sum = [0.0; 2];
    while dem.time_s() < 10.0 * tau {
        let rep = dem.advance(0.02, &field, &mut reaction).unwrap();
        drag_sum[0] += rep.drag_impulse[0];
        drag_sum[1] += rep.drag_impulse[1];
        let t = dem.time_s();
        let v = dem.twist(0).vx;
        let va = u0 - u0 / (1.0 + u0 * k * t);
        assert!(
            (v - va).abs() <= 0.01 * va,
            "t = {t}: v = {v}, analytic {va}"
        );
        assert!(dem.twist(0).vy.abs() < 1e-9 && dem.twist(0).omega.abs() < 1e-9);
    }
    // the reaction is the momentum the log gained, cell by cell summed
    let p = dem.momentum();
    let sum: [f64; 2] = reaction
        .iter()
        .fold([0.0, 0.0], |a, r| [a[0] + r[0], a[1] + r[1]]);
    assert!((sum[0] - p[0]).abs() < 1e-9 * p[0], "{sum:?} vs {p:?}");
    assert!((drag_sum[0] - p[0]).abs() < 1e-9 * p[0]);
    assert!(sum[1].abs() < 1e-9 * p[0]);
    // the log travelled through several cells and each got a share
    assert!(reaction.iter().filter(|r| r[0] > 0.0).count() >= 3);
}

// ----- pier and rotation ----------------------------------------------------------------

/// A 2 m log at rest across the flow (along y), 3 m upstream of a pier of radius 0.25 m at
/// (10, 5); k_n = 1e6.
fn log_across_the_flow_before_a_pier() -> DemSystem {
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    let params = DemParams {
        k_n: 1e6,
        ..DemParams::default()
    };
    let pier = Obstacle::circle([10.0, 5.0], 0.25);
    let mut dem = DemSystem::new(params, vec![class], vec![pier], vec![]).unwrap();
    let pose = Pose {
        x: 7.0,
        y: 5.0,
        theta: std::f64::consts::FRAC_PI_2,
    };
    dem.add_log(0, pose, Twist::default()).unwrap();
    dem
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
    for k in 0..600 {
        reaction.iter_mut().for_each(|r| *r = [0.0; 2]);
        last = dem.advance(0.05, &field, &mut reaction).unwrap();
        if last.asleep_logs == 1 && asleep_at.is_none() {
            asleep_at = Some(k);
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
fn rotating_log_keeps_its_shape_exactly() {
    let class = LogClass::stem("tree", 4.0, 0.2, 0.7)
        .with_branch(BranchPosition::Fraction(0.8), 35.0, 1.2)
        .with_branch(BranchPosition::Fraction(0.6), -50.0, 0.8)
        .with_root_wad(0.5, RootWadShape::Disc);
    let shape = class.build(1000.0, 9.81).unwrap();
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], vec![]).unwrap();
    dem.add_log(
        0,
        Pose {
            x: 1.0,
            y: -2.0,
            theta: 0.3,
        },
        Twist {
            vx: 0.2,
            vy: -0.1,
            omega: 3.0,
        },
    )
    .unwrap();
    let field = still(3.0);
    let n = shape.n_elements;
    let body_dist = |i: usize, j: usize| {
        ((shape.offsets[i][0] - shape.offsets[j][0]).powi(2)
            + (shape.offsets[i][1] - shape.offsets[j][1]).powi(2))
        .sqrt()
    };
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut turned = 0.0;
    for _ in 0..200 {
        dem.advance(100.0 * dem.dt_dem(), &field, &mut reaction)
            .unwrap();
        let mut worst: f64 = 0.0;
        for i in (0..n).step_by(3) {
            for j in (i + 1)..n {
                let p = dem.element_position(i);
                let q = dem.element_position(j);
                let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                worst = worst.max((d / body_dist(i, j) - 1.0).abs());
            }
        }
        assert!(worst < 1e-12, "shape drift {worst}");
        turned = dem.pose(0).theta - 0.3;
    }
    assert!(turned > 0.3, "the log should have turned, {turned}");
    assert!(
        dem.twist(0).omega > 0.0 && dem.twist(0).omega < 3.0,
        "drag slows the rotation without reversing it"
    );
}

// ----- jams -----------------------------------------------------------------------------

struct Channel {
    length: f64,
    width: f64,
    pier_x: f64,
}

fn jam_scene(ch: &Channel, params: DemParams) -> DemSystem {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    // 11 piers of width 0.8 across a 10 m channel leave gaps of 0.1 m = d/2 (and at the walls)
    let n_piers = 11;
    let w = 0.8;
    let gap = (ch.width - n_piers as f64 * w) / (n_piers as f64 + 1.0);
    let mut piers = Vec::new();
    for k in 0..n_piers {
        let y = gap + 0.5 * w + k as f64 * (w + gap);
        if k % 2 == 0 {
            piers.push(Obstacle::circle([ch.pier_x, y], 0.5 * w));
        } else {
            piers.push(Obstacle::rectangle([ch.pier_x, y], 1.0, w, 0.0));
        }
    }
    let walls = bank_walls(
        &[[0.0, ch.width], [ch.length, ch.width]],
        &[[0.0, 0.0], [ch.length, 0.0]],
    );
    let mut dem = DemSystem::new(params, vec![class], piers, walls).unwrap();
    let len = ch.length;
    dem.set_downstream_exit(move |x, _| x >= len);
    dem
}

fn jam_field(ch: &Channel, u: f64) -> Field<impl Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    Field::new([0.0, 0.0], [ch.length, ch.width], 1.0, move |_, _| {
        (u, 0.0, 2.0)
    })
}

#[test]
fn five_hundred_logs_jam_against_piers_without_passing_through() {
    let ch = Channel {
        length: 60.0,
        width: 10.0,
        pier_x: 55.0,
    };
    let params = DemParams {
        k_n: 1e6,
        ..DemParams::default()
    };
    let mut dem = jam_scene(&ch, params);
    let field = jam_field(&ch, 1.0);
    // 500 logs at random in the 26 m upstream of the piers (41 % of the area covered)
    let region = Region::Rectangle {
        centre: [41.0, 5.0],
        half_size: [13.0, 4.7],
        angle_rad: 0.0,
    };
    dem.supply_now(&Placement::new(0, region), 500, 2008, &field)
        .unwrap();
    assert_eq!(dem.n_logs(), 500);
    // The full minute the issue asks for (61 s of wall time on one thread of a loaded 2-core
    // box: 234,000 sub-steps, max overlap 0.032 d between elements, 0.023 d at piers and
    // walls); DEM_JAM_SECONDS sets another duration.
    let t_end: f64 = std::env::var("DEM_JAM_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let start = std::time::Instant::now();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let (mut max_ee, mut max_eb) = (0.0f64, 0.0f64);
    let mut steps = 0usize;
    while dem.time_s() < t_end - 1e-9 {
        let r = dem.advance(0.05, &field, &mut reaction).unwrap();
        steps += r.substeps;
        max_ee = max_ee.max(r.max_overlap_ratio);
        max_eb = max_eb.max(r.max_boundary_overlap_ratio);
        assert_eq!(r.passed, 0);
    }
    let wall = start.elapsed().as_secs_f64();
    eprintln!(
        "jam: {} elements, {t_end} s simulated in {wall:.1} s ({steps} sub-steps, {:.2e} element sub-steps/s); max overlap {:.4} d (elements), {:.4} d (piers/walls); {} contacts",
        dem.n_elements(),
        (steps * dem.n_elements()) as f64 / wall,
        max_ee,
        max_eb,
        dem.contact_count().0
    );
    assert!(max_ee < 0.10, "element overlap {max_ee}");
    assert!(max_eb < 0.10, "pier/wall overlap {max_eb}");
    for e in 0..dem.n_elements() {
        let p = dem.element_position(e);
        assert!(p.iter().all(|v| v.is_finite()));
        assert!(p[0] < ch.pier_x, "element {e} passed the pier row: {p:?}");
        assert!(
            p[1] > 0.1 - 0.02 && p[1] < ch.width - 0.1 + 0.02,
            "element {e} outside the walls: {p:?}"
        );
    }
    let cl = dem.contact_clusters();
    let jammed: usize = cl
        .size
        .iter()
        .zip(&cl.touches_obstacle)
        .filter(|(_, &t)| t)
        .map(|(s, _)| *s)
        .sum();
    assert!(
        jammed >= 250,
        "only {jammed} logs in clusters touching the piers"
    );
    if t_end >= 20.0 {
        // every log has reached the jam and it is nearly at rest
        let slow = (0..dem.n_logs())
            .filter(|&k| dem.twist(k).vx.abs() < 0.05)
            .count();
        assert!(slow >= 450, "only {slow} of 500 logs are slow");
    }
}

#[test]
fn results_are_bitwise_identical_for_one_and_two_threads() {
    let ch = Channel {
        length: 60.0,
        width: 10.0,
        pier_x: 55.0,
    };
    let run_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let params = DemParams {
                k_n: 1e6,
                ..DemParams::default()
            };
            let mut dem = jam_scene(&ch, params);
            let field = jam_field(&ch, 1.2);
            let region = Region::Rectangle {
                centre: [47.0, 5.0],
                half_size: [7.0, 4.7],
                angle_rad: 0.0,
            };
            dem.supply_now(&Placement::new(0, region.clone()), 200, 7, &field)
                .unwrap();
            let upstream = Region::Rectangle {
                centre: [3.0, 5.0],
                half_size: [2.0, 4.0],
                angle_rad: 0.0,
            };
            dem.add_rate_supply(RateSupply::new(
                Placement::new(0, upstream)
                    .with_orientation(Orientation::AlongFlow { jitter_rad: 0.3 }),
                10.0,
                0.0,
                2.0,
                99,
            ))
            .unwrap();
            let mut reaction = vec![[0.0; 2]; field.n_cells()];
            let mut contacts = 0;
            while dem.time_s() < 3.0 - 1e-9 {
                contacts = dem.advance(0.05, &field, &mut reaction).unwrap().contacts;
            }
            let mut bits: Vec<u64> = Vec::new();
            for k in 0..dem.n_logs() {
                let p = dem.pose(k);
                let t = dem.twist(k);
                bits.extend(
                    [p.x, p.y, p.theta, t.vx, t.vy, t.omega]
                        .iter()
                        .map(|v| v.to_bits()),
                );
            }
            bits.extend(
                reaction
                    .iter()
                    .flat_map(|r| [r[0].to_bits(), r[1].to_bits()]),
            );
            (bits, contacts, dem.n_logs())
        })
    };
    let (a, ca, na) = run_with(1);
    let (b, cb, nb) = run_with(2);
    assert_eq!(na, 220);
    assert!(ca > 100, "the test needs contacts ({ca})");
    assert_eq!((ca, na), (cb, nb));
    assert!(a == b, "poses differ between 1 and 2 threads");
    // The same with the AVX2 kernels off (on a CPU without AVX2 both runs take the baseline
    // ones, and the helper checks that the AVX2 ones are not chosen there).
    let (wide, narrow) = crate::simd::with_and_without_wide(|| run_with(2));
    assert!(wide.1 > 100, "the test needs contacts ({})", wide.1);
    assert!(
        wide == narrow,
        "poses differ between the AVX2 and baseline kernels"
    );
}

// ----- grounding and dry cells ---------------------------------------------------------------

#[test]
fn grounded_log_stays_put_then_floats_off_when_the_water_rises() {
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    let shape = class.build(1000.0, 9.81).unwrap();
    assert!((shape.draft_m - 0.1274).abs() < 1e-3);
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], vec![]).unwrap();
    dem.add_log(
        0,
        Pose {
            x: 6.0,
            y: 0.0,
            theta: 0.4,
        },
        Twist::default(),
    )
    .unwrap();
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
        let params = DemParams::default();
        let dry = params.dry_depth;
        let mut dem = DemSystem::new(params, vec![class], vec![], vec![]).unwrap();
        dem.add_log(
            0,
            Pose {
                x: 5.0,
                y: 0.0,
                theta: 0.3,
            },
            Twist {
                vx: u,
                vy: v,
                omega: 0.0,
            },
        )
        .unwrap();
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

// ----- supply and exit --------------------------------------------------------------------

#[test]
fn supply_places_without_overlap_deterministically_and_fails_cleanly() {
    let ch = Channel {
        length: 60.0,
        width: 10.0,
        pier_x: 55.0,
    };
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
    let ch = Channel {
        length: 60.0,
        width: 10.0,
        pier_x: 55.0,
    };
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
    let mut dem =
        DemSystem::new(DemParams::default(), vec![class.clone()], vec![], vec![]).unwrap();
    dem.set_downstream_exit(|x, _| x >= 20.0);
    dem.add_log(
        0,
        Pose {
            x: 15.0,
            y: 5.0,
            theta: 0.0,
        },
        Twist {
            vx: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
    dem.add_log(
        0,
        Pose {
            x: 5.0,
            y: 5.0,
            theta: 0.0,
        },
        Twist {
            vx: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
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
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], vec![]).unwrap();
    dem.set_downstream_exit(|x, _| x >= 20.0);
    dem.add_log(
        0,
        Pose {
            x: 10.0,
            y: 8.0,
            theta: 0.0,
        },
        Twist {
            vy: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
    let mut reaction = vec![[0.0; 2]; cross.n_cells()];
    let err = loop {
        match dem.advance(0.05, &cross, &mut reaction) {
            Ok(_) => assert!(dem.time_s() < 5.0, "the log should have left"),
            Err(e) => break e,
        }
    };
    match err {
        Error::Driftwood {
            log: 0, message, ..
        } => assert!(message.contains("bank"), "{message}"),
        other => panic!("unexpected error {other:?}"),
    }
}

#[test]
fn bank_walls_keep_logs_in_a_cross_flow() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let cross = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |_, _| (0.5, 2.0, 1.0));
    let walls = bank_walls(&[[0.0, 10.0], [20.0, 10.0]], &[[0.0, 0.0], [20.0, 0.0]]);
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], walls).unwrap();
    dem.set_downstream_exit(|x, _| x >= 20.0);
    dem.add_log(
        0,
        Pose {
            x: 5.0,
            y: 8.0,
            theta: 0.2,
        },
        Twist {
            vy: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
    let rep = run(&mut dem, &cross, 0.05, 5.0);
    assert!(rep.max_boundary_overlap_ratio < 0.05 && rep.max_boundary_overlap_ratio > 0.0);
    for e in dem.element_range(0) {
        assert!(dem.element_position(e)[1] < 10.0 - 0.09);
    }
    assert!(dem.contact_clusters().touches_wall[0]);
}

// ----- parameters ---------------------------------------------------------------------------

#[test]
fn invalid_parameters_are_errors_that_name_them() {
    let class = || vec![LogClass::stem("log", 1.0, 0.2, 0.7)];
    let cases: Vec<(DemParams, &str)> = vec![
        (
            DemParams {
                k_n: 0.0,
                ..Default::default()
            },
            "dem.k_n",
        ),
        (
            DemParams {
                k_n: f64::NAN,
                ..Default::default()
            },
            "dem.k_n",
        ),
        (
            DemParams {
                restitution: 0.0,
                ..Default::default()
            },
            "dem.restitution",
        ),
        (
            DemParams {
                restitution: 1.2,
                ..Default::default()
            },
            "dem.restitution",
        ),
        (
            DemParams {
                friction: -0.1,
                ..Default::default()
            },
            "dem.friction",
        ),
        (
            DemParams {
                bed_friction: f64::INFINITY,
                ..Default::default()
            },
            "dem.bed_friction",
        ),
        (
            DemParams {
                k_s_ratio: 2.0,
                ..Default::default()
            },
            "dem.k_s_ratio",
        ),
        (
            DemParams {
                rho: -1000.0,
                ..Default::default()
            },
            "dem.rho",
        ),
        (
            DemParams {
                dt_dem: Some(-1e-4),
                ..Default::default()
            },
            "dem.dt_s",
        ),
        (
            DemParams {
                dry_depth: 0.0,
                ..Default::default()
            },
            "dem.dry_depth",
        ),
        (
            DemParams {
                dt_fraction: 0.5,
                ..Default::default()
            },
            "dem.dt_fraction",
        ),
    ];
    for (p, name) in cases {
        match DemSystem::new(p, class(), vec![], vec![]) {
            Err(Error::InvalidArgument { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected InvalidArgument, got {other:?}"),
        }
    }
    match DemSystem::new(DemParams::default(), vec![], vec![], vec![]) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "log_classes"),
        other => panic!("{other:?}"),
    }
    match DemSystem::new(
        DemParams::default(),
        class(),
        vec![Obstacle::circle([0.0, 0.0], -1.0)],
        vec![],
    ) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "obstacles[0].radius"),
        other => panic!("{other:?}"),
    }
    match DemSystem::new(
        DemParams::default(),
        class(),
        vec![],
        vec![Wall::segment([1.0, 1.0], [1.0, 1.0])],
    ) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "walls[0]"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn dt_above_the_stability_limit_is_an_error_that_names_the_limit() {
    let class = vec![LogClass::stem("log", 1.0, 0.2, 0.7)];
    let dem = DemSystem::new(DemParams::default(), class.clone(), vec![], vec![]).unwrap();
    let limit = dem.dt_limit();
    // 2√(m*/k) with m* = m/2 reduced by the damping factor
    let m = dem.shapes()[0].element_mass;
    let z = dem.damping_ratio();
    assert!((limit - 2.0 * ((1.0 + z * z).sqrt() - z) * (0.5 * m / 1e7).sqrt()).abs() < 1e-15);
    assert!(dem.dt_dem() < limit / 4.0 + 1e-18);
    // automatic: 1/20 of the contact duration of the lightest pair
    assert!((dem.dt_dem() - contact::contact_duration(1e7, 0.5 * m, z) / 20.0).abs() < 1e-15);
    let p = DemParams {
        dt_dem: Some(1.5 * limit),
        ..Default::default()
    };
    match DemSystem::new(p, class.clone(), vec![], vec![]) {
        Err(Error::InvalidArgument { name, allowed, .. }) => {
            assert_eq!(name, "dem.dt_s");
            assert!(allowed.contains(&format!("{limit:.4e}")), "{allowed}");
        }
        other => panic!("{other:?}"),
    }
    assert!(DemSystem::new(
        DemParams {
            dt_dem: Some(0.9 * limit),
            ..Default::default()
        },
        class,
        vec![],
        vec![]
    )
    .is_ok());
}

#[test]
fn a_non_finite_fluid_sample_is_an_error_naming_the_log() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let field = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |x, _| {
        (1.0, 0.0, if x > 6.0 { f64::NAN } else { 1.0 })
    });
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], vec![]).unwrap();
    dem.add_log(
        0,
        Pose {
            x: 2.0,
            y: 5.0,
            theta: 0.0,
        },
        Twist::default(),
    )
    .unwrap();
    dem.add_log(
        0,
        Pose {
            x: 5.0,
            y: 5.0,
            theta: 0.0,
        },
        Twist {
            vx: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let err = loop {
        match dem.advance(0.05, &field, &mut reaction) {
            Ok(_) => assert!(dem.time_s() < 3.0, "the NaN should have been seen"),
            Err(e) => break e,
        }
    };
    match err {
        Error::Driftwood {
            log: 1, message, ..
        } => assert!(message.contains("not finite"), "{message}"),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn advance_checks_its_arguments() {
    let mut dem = DemSystem::new(
        // the uniform sub-steps are what this test counts
        DemParams {
            local_steps: false,
            ..DemParams::default()
        },
        vec![LogClass::stem("log", 1.0, 0.2, 0.7)],
        vec![],
        vec![],
    )
    .unwrap();
    let field = still(1.0);
    let mut short = vec![[0.0; 2]; 3];
    assert!(matches!(
        dem.advance(0.1, &field, &mut short),
        Err(Error::InvalidArgument { .. })
    ));
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    assert!(matches!(
        dem.advance(-0.1, &field, &mut reaction),
        Err(Error::InvalidArgument { .. })
    ));
    // no log: nothing to do, and the clock still advances
    let r = dem.advance(0.1, &field, &mut reaction).unwrap();
    assert_eq!(r.substeps, 0);
    assert!((dem.time_s() - 0.1).abs() < 1e-15);
    dem.add_log(0, Pose::default(), Twist::default()).unwrap();
    let r = dem.advance(0.1, &field, &mut reaction).unwrap();
    assert_eq!(r.substeps, (0.1 / dem.dt_dem()).ceil() as usize);
    assert!((r.dt_sub * r.substeps as f64 - 0.1).abs() < 1e-15);
    assert!(r.dt_sub <= dem.dt_dem());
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
            let params = DemParams {
                k_n: 1e6,
                ..DemParams::default()
            };
            let mut dem = DemSystem::new(params, vec![class], vec![], walls).unwrap();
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
                dem.add_log(
                    0,
                    Pose { x, y, theta },
                    Twist {
                        vx: 1.0,
                        ..Default::default()
                    },
                )
                .unwrap();
            }
            let mut reaction = vec![[0.0; 2]; field.n_cells()];
            dem.advance(200.0 * dem.dt_dem(), &field, &mut reaction)
                .unwrap(); // warm up
            let start = std::time::Instant::now();
            let cpu0 = process_cpu_seconds();
            let mut steps = 0;
            let fixed: Option<usize> = std::env::var("DEM_SPEED_STEPS")
                .ok()
                .and_then(|s| s.parse().ok());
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
/// 280 × 20 cells): wall and CPU time of the DEM sub-steps (`Driftwood::advance`, which
/// includes sampling the flow at every element every sub-step) against the flow step,
/// per simulated second, from t = 0 without spin-up. A measurement, not a test:
/// `cargo test --release -p driftcore --lib -- --ignored --nocapture paper_scene_time_split`
/// (PAPER_SCENE_SECONDS sets the simulated time, default 5; RAYON_NUM_THREADS the threads).
#[test]
#[ignore]
fn paper_scene_time_split() {
    let t_end: f64 = std::env::var("PAPER_SCENE_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5.0);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes/paper/meander_piers.toml");
    let scene = crate::Scene::from_path(&path)
        .unwrap()
        .with_override("initial.spinup_s", "0")
        .unwrap();
    let mut sim = crate::Simulation::new(scene).unwrap();
    let m = &mut sim.model;
    let dry = m.solver.params.dry_depth;
    let (mut dem_wall, mut flow_wall, mut dem_cpu, mut flow_cpu) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut steps, mut substeps) = (0usize, 0usize);
    let t0 = m.time_s;
    while m.time_s < t0 + t_end - 1e-9 {
        let dt = m.stable_dt().min(t0 + t_end - m.time_s);
        let (w, c) = (
            std::time::Instant::now(),
            process_cpu_seconds().unwrap_or(0.0),
        );
        let d = m.dem.as_mut().expect("the paper scene has driftwood");
        d.advance(&m.grid, &m.state, dt, dry).unwrap();
        substeps += d.last_report.substeps;
        let (w1, c1) = (
            std::time::Instant::now(),
            process_cpu_seconds().unwrap_or(0.0),
        );
        m.solver.step(&m.grid, &mut m.state, dt, m.time_s).unwrap();
        d_apply(m, dry);
        m.time_s += dt;
        dem_wall += (w1 - w).as_secs_f64();
        dem_cpu += c1 - c;
        flow_wall += w1.elapsed().as_secs_f64();
        flow_cpu += process_cpu_seconds().unwrap_or(0.0) - c1;
        steps += 1;
    }
    fn d_apply(m: &mut crate::Model, dry: f64) {
        let rho = m.rho;
        m.dem
            .as_mut()
            .unwrap()
            .apply_reaction(&m.grid, &mut m.state, rho, dry);
    }
    let n_el = m.dem.as_ref().unwrap().system.n_elements();
    eprintln!(
        "paper scene, {t_end} s simulated on {} threads: {steps} flow steps, {substeps} DEM sub-steps of {n_el} elements; \
         per simulated second: DEM {:.2} s wall ({:.2} s CPU), flow {:.3} s wall ({:.3} s CPU); DEM {:.3e} element sub-steps per CPU s",
        rayon::current_num_threads(),
        dem_wall / t_end,
        dem_cpu / t_end,
        flow_wall / t_end,
        flow_cpu / t_end,
        (substeps * n_el) as f64 / dem_cpu.max(1e-9)
    );
}

/// The neighbour list serves many sub-steps; however fast the logs move it must never miss
/// a contact: every sub-step's element–element contact count equals a brute-force count at
/// the positions the sub-step started from.
#[test]
fn neighbour_list_never_misses_a_contact() {
    let class = LogClass::stem("short", 1.0, 0.2, 0.7);
    let walls = bank_walls(&[[-1.0, 6.0], [7.0, 6.0]], &[[-1.0, 0.0], [7.0, 0.0]]);
    let params = DemParams {
        k_n: 1e5,
        ..DemParams::default()
    };
    let mut dem = DemSystem::new(params, vec![class], vec![], walls).unwrap();
    let field = still(2.0);
    let mut s = 77u64;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    // 40 logs of 5 elements on a loose lattice, shooting about at up to 3 m/s and spinning
    for k in 0..40 {
        let (i, j) = (k % 8, k / 8);
        let pose = Pose {
            x: 0.4 + 0.8 * i as f64,
            y: 0.8 + 1.1 * j as f64,
            theta: 0.4 * rnd(),
        };
        let twist = Twist {
            vx: 6.0 * rnd(),
            vy: 6.0 * rnd(),
            omega: 8.0 * rnd(),
        };
        dem.add_log(0, pose, twist).unwrap();
    }
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let dt = dem.dt_dem();
    let mut touching_steps = 0;
    for _ in 0..4000 {
        let pos: Vec<[f64; 2]> = dem.element_positions().collect();
        let mut want = 0;
        for a in 0..pos.len() {
            for b in a + 1..pos.len() {
                let d2 = (pos[a][0] - pos[b][0]).powi(2) + (pos[a][1] - pos[b][1]).powi(2);
                if dem.log_of_element(a) != dem.log_of_element(b) && d2 < 0.2 * 0.2 {
                    want += 1;
                }
            }
        }
        let r = dem.advance(dt, &field, &mut reaction).unwrap();
        assert_eq!(r.substeps, 1);
        assert_eq!(r.contacts, want, "at t = {}", dem.time_s());
        touching_steps += (want > 0) as usize;
    }
    assert!(
        touching_steps > 500,
        "the test needs contacts ({touching_steps} sub-steps with any)"
    );
}

/// Regression: a log that passes the downstream boundary freezes where it left; the log
/// following right behind it must not run into it (the neighbour list must drop it at once).
#[test]
fn a_log_following_a_passed_log_does_not_hit_it() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let field = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |_, _| (2.0, 0.0, 1.0));
    let mut dem = DemSystem::new(DemParams::default(), vec![class], vec![], vec![]).unwrap();
    dem.set_downstream_exit(|x, _| x >= 20.0);
    let twist = Twist {
        vx: 2.0,
        ..Default::default()
    };
    // end to end, 0.1 mm apart (listed as neighbours, not in contact), drifting with the water
    dem.add_log(
        0,
        Pose {
            x: 19.0,
            y: 5.0,
            theta: 0.0,
        },
        twist,
    )
    .unwrap();
    dem.add_log(
        0,
        Pose {
            x: 17.9999,
            y: 5.0,
            theta: 0.0,
        },
        twist,
    )
    .unwrap();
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

// ----- phase timings -----------------------------------------------------------------------

#[test]
fn phase_timings_count_the_work_and_add_up_to_the_wall_time() {
    let field = Field::new([-50.0, -50.0], [50.0, 50.0], 1.0, |_, _| (1.0, 0.2, 2.0));
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    // every element in every sub-step: the uniform reference
    let params = DemParams {
        local_steps: false,
        ..DemParams::default()
    };
    let mut dem = DemSystem::new(params, vec![class], vec![], vec![]).unwrap();
    for k in 0..30 {
        let pose = Pose {
            x: -20.0 + 3.0 * (k % 10) as f64,
            y: -10.0 + 5.0 * (k / 10) as f64,
            theta: 0.1 * k as f64,
        };
        dem.add_log(0, pose, Twist::default()).unwrap();
    }
    assert_eq!(dem.timings(), DemTimings::default());
    let n_el = dem.n_elements() as u64;
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let started = std::time::Instant::now();
    let mut substeps = 0;
    for _ in 0..5 {
        substeps += dem.advance(0.01, &field, &mut reaction).unwrap().substeps as u64;
    }
    let wall = started.elapsed().as_secs_f64();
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
    // the phases are measured inside advance and cover all of it
    assert!(
        t.total_s() <= wall * (1.0 + 1e-9),
        "{} > {wall}",
        t.total_s()
    );
    assert!(t.total_s() > 0.5 * wall, "{} of {wall}", t.total_s());
    assert!(t.element_substeps_per_s() > 0.0);
    assert!(t.summary().contains("fluid sampling"));
    let d = dem.timings() - t;
    assert_eq!(d.substeps, 0);
    assert_eq!(d.total_s(), 0.0);
}
