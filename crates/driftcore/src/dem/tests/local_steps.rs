//! Local time steps: which logs the split frees (`schedule::local_steps`). Gaps between
//! logs are measured on their covers — the stem and each branch as segments of radius d/2 —
//! so two branched logs whose body-box capsules overlap are free while their elements are
//! far apart, and not free once an element of one comes within contact reach of the other.
use super::*;

/// The paper's branched log: 10 m × 0.2 m, branches of 3 m at 0.4 and 0.7 of the length at
/// ±35°.
fn branched() -> LogClass {
    LogClass::stem("branched", 10.0, 0.2, 0.7)
        .with_branch(BranchPosition::Fraction(0.4), 35.0, 3.0)
        .with_branch(BranchPosition::Fraction(0.7), -35.0, 3.0)
}

/// Two parallel branched logs at rest in still water, the second `dy` m to the side of the
/// first; the free logs of one flow step, and the smallest gap between their elements.
fn free_after_one_step(dy: f64) -> (usize, f64) {
    let mut dem = Setup::of(branched())
        .log(pose(0.0, 0.0, 0.0), moving(0.0, 0.0, 0.0))
        .log(pose(0.0, dy, 0.0), moving(0.0, 0.0, 0.0))
        .build();
    let shape = &dem.shapes()[0];
    let d = shape.diameter_m;
    let mut gap = f64::INFINITY;
    for a in &shape.offsets {
        for b in &shape.offsets {
            gap = gap.min((b[0] - a[0]).hypot(b[1] + dy - a[1]) - d);
        }
    }
    let field = still(1.0);
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let r = dem.advance(0.01, &field, &mut reaction).unwrap();
    (r.free_logs, gap)
}

#[test]
fn branched_logs_are_free_unless_an_element_comes_within_reach() {
    let shape = branched().build(1000.0, 9.81).unwrap();
    // the capsule of the body box: radius the largest |y| of an element plus d/2
    let r_capsule =
        shape.offsets.iter().map(|o| o[1].abs()).fold(0.0, f64::max) + 0.5 * shape.diameter_m;
    let dy = 3.0;
    assert!(
        dy < 2.0 * r_capsule,
        "the capsules ({r_capsule} m radius) must overlap at {dy} m for the test to mean anything"
    );
    let (free, gap) = free_after_one_step(dy);
    assert!(gap > 1.0, "elements {gap} m apart");
    assert_eq!(
        free, 2,
        "two branched logs {gap:.3} m apart are not both free"
    );
    // the second log moved so that its stem passes 0.01 m from the first's branch tip
    let tip = shape
        .offsets
        .iter()
        .copied()
        .fold([0.0, f64::MIN], |m, o| if o[1] > m[1] { o } else { m });
    let dy_close = tip[1] + shape.diameter_m + 0.01 - shape.stem_centre[1];
    let (free, gap) = free_after_one_step(dy_close);
    assert!(gap < 0.02, "elements {gap} m apart");
    assert_eq!(free, 0, "logs {gap:.3} m apart were freed");
}
