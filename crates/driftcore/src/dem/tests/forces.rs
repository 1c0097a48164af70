//! The forces beyond eqs. 1–2 (`LogForces`, `drag` module docs): a log on a uniform water
//! slope runs faster than the water by the closed-form excess, a log in a frictionless
//! accelerating flow keeps up with it, a log in a shear layer turns towards the flow, and an
//! oblique log drifts sideways under normal/axial drag only; the reaction is the momentum
//! the logs gained.
use super::*;

const U: f64 = 1.5;
const DEPTH: f64 = 2.0;

fn class() -> LogClass {
    LogClass::stem("log", 2.0, 0.2, 0.7)
}

/// A uniform current `U` whose water level falls by `slope` along x.
fn sloping(slope: f64) -> Field<impl Fn(f64, f64) -> (f64, f64, f64) + Sync> {
    let mut f = Field::new([-20.0, -20.0], [400.0, 20.0], 1.0, |_, _| (U, 0.0, DEPTH));
    f.forcing.grad_level = [-slope, 0.0];
    f
}

/// Σ reaction, in the order the cells are summed.
fn reaction_sum(reaction: &[[f64; 2]]) -> [f64; 2] {
    reaction
        .iter()
        .fold([0.0, 0.0], |a, r| [a[0] + r[0], a[1] + r[1]])
}

/// On a slope S the pressure gradient −ρ g V_sub ∇η = σ g A₃d³ S per element is balanced by
/// the drag of the water the log outruns: c_x Δu² = σ g A₃d³ S, with c_x the drag factor
/// across (broadside log) or `axial_ratio` times it along (log aligned with the flow).
#[test]
fn log_on_a_uniform_slope_runs_faster_than_the_water_by_the_closed_form_excess() {
    let slope = 0.01;
    let shape = class().build(1000.0, 9.81).unwrap();
    let push = shape.wood_density * 9.81 * shape.element_volume * slope;
    let ratio = 0.1;
    let forces = LogForces {
        drag: DragModel::NormalAxial { axial_ratio: ratio },
        ..LogForces::PHYSICAL
    };
    for (theta, c_x, name) in [
        (0.0, ratio * shape.drag_factor, "aligned"),
        (std::f64::consts::FRAC_PI_2, shape.drag_factor, "broadside"),
    ] {
        let excess = (push / c_x).sqrt();
        let field = sloping(slope);
        let mut dem = Setup::of(class())
            .forces(forces)
            .log(pose(0.0, 0.0, theta), moving(U, 0.0, 0.0))
            .build();
        let mut reaction = vec![[0.0; 2]; field.n_cells()];
        let mut impulse = [0.0, 0.0];
        while dem.time_s() < 60.0 {
            let rep = dem.advance(0.05, &field, &mut reaction).unwrap();
            impulse[0] += rep.drag_impulse[0];
            impulse[1] += rep.drag_impulse[1];
        }
        let t = dem.twist(0);
        let got = t.vx - U;
        println!("{name}: speed excess {got:.5} m/s, closed form {excess:.5} m/s");
        assert!(
            (got - excess).abs() < 1e-3 * excess,
            "{name}: excess {got} m/s, closed form {excess} m/s"
        );
        assert!(t.vy.abs() < 1e-9 && t.omega.abs() < 1e-9, "{name}: {t:?}");
        // the water lost what the log gained (its momentum from the start, U)
        let gained = shape.body_mass * (t.vx - U);
        let sum = reaction_sum(&reaction);
        assert!(
            (sum[0] - gained).abs() < 1e-9 * shape.body_mass * U,
            "{name}: reaction {sum:?}, momentum gained {gained}"
        );
        assert!((impulse[0] - sum[0]).abs() < 1e-9 * shape.body_mass * U);
    }
    // the paper's forces: no excess
    let field = sloping(slope);
    let mut dem = Setup::of(class())
        .log(pose(0.0, 0.0, 0.0), moving(U, 0.0, 0.0))
        .build();
    run(&mut dem, &field, 0.05, 20.0);
    assert_eq!(dem.twist(0).vx, U);
}

/// A frictionless flow accelerating uniformly, `Du/Dt = a = −g ∇η`: with the surface slope
/// and the fluid acceleration the log accelerates with the water (Morison's ρV(1 + C_M) Du/Dt
/// for a body of its mass, module docs of `drag`); with the paper's forces the drag alone
/// drags it along, `m a = c w²` behind.
#[test]
fn log_in_a_frictionless_accelerating_flow_keeps_up_with_the_water() {
    let a = 0.1;
    let dt = 0.02;
    let shape = class().build(1000.0, 9.81).unwrap();
    let lag = |forces: LogForces| {
        let mut dem = Setup::of(class())
            .forces(forces)
            .log(pose(0.0, 0.0, 0.3), moving(U, 0.0, 0.0))
            .build();
        let mut reaction = vec![[0.0; 2]; 1];
        let mut worst = 0.0f64;
        while dem.time_s() < 20.0 - 1e-9 {
            let u = U + a * dem.time_s();
            let mut field = Field::new([-100.0, -50.0], [200.0, 50.0], 1000.0, move |_, _| {
                (u, 0.0, DEPTH)
            });
            field.forcing.accel = [a, 0.0];
            field.forcing.grad_level = [-a / 9.81, 0.0];
            reaction = vec![[0.0; 2]; field.n_cells()];
            dem.advance(dt, &field, &mut reaction).unwrap();
            let t = dem.twist(0);
            worst = worst.max((U + a * dem.time_s() - t.vx).abs().max(t.vy.abs()));
        }
        worst
    };
    let with = lag(LogForces {
        surface_velocity: false,
        ..LogForces::PHYSICAL
    });
    let paper = lag(LogForces::PAPER);
    let drag_lag = (shape.element_mass * a / shape.drag_factor).sqrt();
    println!("largest lag behind the water: {with:.2e} m/s with the forces, {paper:.3} m/s with the paper's (drag balance {drag_lag:.3} m/s)");
    // the water moves on by a dt per flow step, which the log sees one step late
    assert!(with <= 1.01 * a * dt, "lag {with} m/s");
    assert!(paper > 0.9 * drag_lag, "paper lag {paper} m/s");
}

/// A log across a linear shear u = U + G y turns towards the flow direction: drag in
/// equilibrium turns a straight chain at dθ/dt = −G sin²θ (only the normal components have a
/// moment; it is Jeffery's orbit of a slender rod), so cot θ = cot θ₀ + G t, and it reaches
/// 20° at t₂₀ = (cot 20° − cot 80°)/G. With quadratic drag the coefficient falls with the
/// relative velocity, so the log keeps the spin it was released with longer than that
/// equilibrium and turns faster (across a cylinder the drag vanishes with the relative
/// velocity across it, so the normal/axial log the more); near the flow direction its spin
/// carries it past, and the shear turns it on (tumbling, as a Jeffery orbit of finite aspect
/// ratio). Either way it reaches 20° by t₂₀ and stays near the flow direction most of the
/// time (a random orientation is within 25° of it 28 % of the time).
#[test]
fn log_in_a_shear_layer_turns_towards_the_flow_direction() {
    let g = 0.2;
    let field = Field::new([-50.0, -30.0], [200.0, 30.0], 1.0, move |_, y| {
        (1.0 + g * y, 0.0, DEPTH)
    });
    let theta0 = 80f64.to_radians();
    let deg20 = 20f64.to_radians();
    let t20 = (1.0 / deg20.tan() - 1.0 / theta0.tan()) / g;
    let class = LogClass::stem("log", 4.0, 0.2, 0.7);
    for (forces, name) in [
        (LogForces::PHYSICAL, "normal/axial"),
        (LogForces::PAPER, "isotropic"),
    ] {
        let mut dem = Setup::of(class.clone())
            .forces(forces)
            .log(
                pose(0.0, 0.0, theta0),
                moving(1.0, 0.0, -g * theta0.sin().powi(2)),
            )
            .build();
        let (mut reached, mut near, mut steps) = (None, 0, 0);
        while dem.time_s() < 60.0 - 1e-9 {
            let t_next = dem.time_s() + 0.25;
            run(&mut dem, &field, 0.05, t_next);
            let theta = dem.pose(0).theta;
            if reached.is_none() && theta < deg20 {
                reached = Some(dem.time_s());
            }
            steps += 1;
            near += usize::from(theta.sin().abs() < 25f64.to_radians().sin());
        }
        let reached = reached.expect("the log turns to 20°");
        let share = near as f64 / steps as f64;
        println!(
            "{name}: 20° after {reached:.2} s (Jeffery {t20:.2} s); within 25° of the flow {:.0} % of 60 s",
            100.0 * share
        );
        assert!(reached < t20 + 1.5, "{name}: 20° after {reached} s");
        assert!(share > 0.5, "{name}: near the flow direction {share}");
    }
}

/// An oblique log released at rest in a uniform current: the normal/axial drag pushes it
/// across the flow as it picks up speed (the normal force is the larger), the isotropic
/// drag along the flow only; both end at the water's velocity.
#[test]
fn oblique_log_drifts_sideways_under_normal_axial_drag_only() {
    let field = Field::new([-20.0, -60.0], [400.0, 60.0], 1.0, |_, _| (U, 0.0, DEPTH));
    let theta = std::f64::consts::FRAC_PI_4;
    let mut drift = vec![];
    for forces in [LogForces::PHYSICAL, LogForces::PAPER] {
        let mut dem = Setup::of(class())
            .forces(forces)
            .log(pose(0.0, 0.0, theta), Twist::default())
            .build();
        // the axial drag is a tenth of the normal one: the last of the relative velocity along
        // the log decays as 1/t
        run(&mut dem, &field, 0.05, 200.0);
        let t = dem.twist(0);
        assert!(
            (t.vx - U).abs() < 0.02 * U && t.vy.abs() < 0.02 * U,
            "{t:?}"
        );
        drift.push(dem.pose(0).y);
    }
    println!(
        "sideways drift: {:.3} m normal/axial, {:.2e} m isotropic",
        drift[0], drift[1]
    );
    // the normal n = (−sin θ, cos θ) component of w = (U, 0) is −U sin θ: towards −y
    assert!(drift[0] < -0.5, "normal/axial drift {} m", drift[0]);
    assert!(drift[1].abs() < 1e-9, "isotropic drift {} m", drift[1]);
}
