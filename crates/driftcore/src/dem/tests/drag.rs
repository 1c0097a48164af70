//! Drag (eqs. 1–2): a log released in a uniform current follows the drag ODE, and the
//! reaction handed to the flow is the momentum the log gained.
use super::*;

#[test]
fn log_released_in_uniform_flow_follows_the_drag_ode() {
    let u0 = 1.5;
    let field = Field::new([-10.0, -10.0], [50.0, 10.0], 1.0, move |_, _| {
        (u0, 0.0, 2.0)
    });
    let class = LogClass::stem("log", 2.0, 0.2, 0.7);
    let shape = class.build(1000.0, 9.81).unwrap();
    let mut dem = Setup::of(class)
        .log(pose(0.0, 0.0, 0.5), Twist::default())
        .build();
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
