//! The rigid body (eqs. 6–10): a spinning log with branches and a root wad keeps its shape.
use super::*;

#[test]
fn rotating_log_keeps_its_shape_exactly() {
    let class = LogClass::stem("tree", 4.0, 0.2, 0.7)
        .with_branch(BranchPosition::Fraction(0.8), 35.0, 1.2)
        .with_branch(BranchPosition::Fraction(0.6), -50.0, 0.8)
        .with_root_wad(0.5, RootWadShape::Disc);
    let shape = class.build(1000.0, 9.81).unwrap();
    let mut dem = Setup::of(class)
        .log(pose(1.0, -2.0, 0.3), moving(0.2, -0.1, 3.0))
        .build();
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
