//! Local time steps: which logs the split frees (`schedule::local_steps`). Gaps between
//! logs are measured on their covers — the stem and each branch as segments of radius d/2 —
//! so two branched logs whose body-box capsules overlap are free while their elements are
//! far apart, and not free once an element of one comes within contact reach of the other.
use super::*;
use crate::dem::obstacles::polyline_walls;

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

/// One 6 m stem at rest in still water parallel to a bank wall at y = 0 and `gap` m from it
/// (between element surfaces), and a round pier 20 m away: whether it is free for one flow
/// step, with the split judging banks by distance or by box.
fn free_beside_bank(gap: f64, exact: bool) -> bool {
    let class = LogClass::stem("stem", 6.0, 0.3, 0.7);
    let d = 0.3;
    let params = DemParams {
        split_exact_static: exact,
        ..DemParams::default()
    };
    let setup = Setup::of(class)
        .params(params)
        .walls(polyline_walls(&[[-50.0, 0.0], [50.0, 0.0]], WallSide::Left))
        .obstacles(vec![Obstacle::circle([20.0, 5.0], 1.0)])
        .log(pose(0.0, gap + 0.5 * d, 0.0), moving(0.0, 0.0, 0.0));
    free_for_one_step(setup)
}

/// Whether the one log of `setup`, in still water, is free for one flow step of 0.01 s.
fn free_for_one_step(setup: Setup) -> bool {
    let mut dem = setup.build();
    let field = still(1.0);
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    dem.advance(0.01, &field, &mut reaction).unwrap().free_logs == 1
}

#[test]
fn a_log_beside_a_bank_is_free_unless_it_may_reach_it() {
    // 1 m from the bank (3.3 diameters): free by distance, not by box (the coarse blocks
    // around it list the bank)
    assert!(
        free_beside_bank(1.0, true),
        "a log 1 m from the bank was not freed"
    );
    assert!(
        !free_beside_bank(1.0, false),
        "the box test freed a log 1 m from the bank"
    );
    // within one diameter (a wall acts on element centres up to 2 radii on either side)
    // plus the reach: not free either way
    assert!(
        !free_beside_bank(0.05, true),
        "a log 0.05 m from the bank was freed"
    );
    assert!(!free_beside_bank(0.05, false));
    // far away: free either way
    assert!(free_beside_bank(6.0, true) && free_beside_bank(6.0, false));
}

/// A 6 m stem at rest `gap` m upstream of a round pier of radius 0.5 m (between the stem's
/// end and the pier), its axis through the pier's centre: whether it is free for one step.
fn free_before_pier(gap: f64) -> bool {
    free_for_one_step(
        Setup::of(LogClass::stem("stem", 6.0, 0.3, 0.7))
            .obstacles(vec![Obstacle::circle([0.0, 0.0], 0.5)])
            .log(pose(-0.5 - gap - 3.0, 0.0, 0.0), moving(0.0, 0.0, 0.0)),
    )
}

#[test]
fn a_log_before_a_pier_is_free_unless_it_may_reach_it() {
    assert!(
        free_before_pier(1.0),
        "a log 1 m before the pier was not freed"
    );
    assert!(
        !free_before_pier(0.1),
        "a log 0.1 m before the pier was freed"
    );
}
