//! Contact detection: the neighbour list never misses a contact.
use super::*;

/// Advances `dem` by `steps` single sub-steps, each with as many element–element contacts
/// as a brute-force count of elements of 0.2 m closer than a diameter at the positions it
/// started from; returns the sub-steps with any contact and the rebuilds of the list.
fn every_contact_found(
    dem: &mut DemSystem,
    field: &impl FluidField,
    steps: usize,
) -> (usize, usize) {
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let dt = dem.dt_dem();
    let (mut touching_steps, mut rebuilds) = (0, 0);
    for _ in 0..steps {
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
        let r = dem.advance(dt, field, &mut reaction).unwrap();
        assert_eq!(r.substeps, 1);
        assert_eq!(r.contacts, want, "at t = {}", dem.time_s());
        touching_steps += (want > 0) as usize;
        rebuilds += r.neighbour_rebuilds;
    }
    (touching_steps, rebuilds)
}

/// The neighbour list serves many sub-steps; however fast the logs move it must never miss
/// a contact: every sub-step's element–element contact count equals a brute-force count at
/// the positions the sub-step started from. Every log takes every sub-step (local steps
/// off: a free log is out of the list by design, `schedule::local_steps` has its own tests).
#[test]
fn neighbour_list_never_misses_a_contact() {
    let class = LogClass::stem("short", 1.0, 0.2, 0.7);
    let walls = bank_walls(&[[-1.0, 6.0], [7.0, 6.0]], &[[-1.0, 0.0], [7.0, 0.0]]);
    let params = DemParams {
        k_n: 1e5,
        local_steps: false,
        ..DemParams::default()
    };
    let mut dem = Setup::of(class).params(params).walls(walls).build();
    let field = still(2.0);
    let mut next = crate::test_util::xorshift(77);
    let mut rnd = || next() - 0.5;
    // 40 logs of 5 elements on a loose lattice, shooting about at up to 3 m/s and spinning
    for k in 0..40 {
        let (i, j) = (k % 8, k / 8);
        let pose = pose(0.4 + 0.8 * i as f64, 0.8 + 1.1 * j as f64, 0.4 * rnd());
        let twist = moving(6.0 * rnd(), 6.0 * rnd(), 8.0 * rnd());
        dem.add_log(0, pose, twist).unwrap();
    }
    let (touching_steps, _) = every_contact_found(&mut dem, &field, 4000);
    assert!(
        touching_steps > 500,
        "the test needs contacts ({touching_steps} sub-steps with any)"
    );
}

/// A raft drifting down a current ages the list only by how its logs move against one
/// another (`pipeline::list_spread`): 40 logs on a loose lattice carried at (3, 1) m/s, each
/// jostling at up to 0.5 m/s and spinning, never miss a contact (every sub-step's count is
/// the brute-force one), and the list is rebuilt far less often than the drift alone would
/// need if every element's own move counted (the skin is `LIST_SKIN` diameters).
#[test]
fn a_drifting_raft_ages_the_list_by_its_logs_moving_against_one_another() {
    let class = LogClass::stem("short", 1.0, 0.2, 0.7);
    let params = DemParams {
        k_n: 1e5,
        local_steps: false,
        sleep: false,
        ..DemParams::default()
    };
    let mut dem = Setup::of(class).params(params).build();
    let (u, v) = (3.0, 1.0);
    let field = Field::new([-100.0, -100.0], [100.0, 100.0], 1.0, move |_, _| {
        (u, v, 2.0)
    });
    let mut next = crate::test_util::xorshift(78);
    let mut rnd = || next() - 0.5;
    for k in 0..40 {
        let (i, j) = (k % 8, k / 8);
        let pose = pose(0.4 + 0.8 * i as f64, 0.8 + 1.1 * j as f64, 0.4 * rnd());
        let twist = moving(u + rnd(), v + rnd(), 2.0 * rnd());
        dem.add_log(0, pose, twist).unwrap();
    }
    let steps = 4000;
    let (touching_steps, rebuilds) = every_contact_found(&mut dem, &field, steps);
    let dt = dem.dt_dem();
    assert!(
        touching_steps > 500,
        "the test needs contacts ({touching_steps} sub-steps with any)"
    );
    // the drift alone moves every element (u² + v²)^½ dt a sub-step
    let skin = crate::dem::system::LIST_SKIN * 0.2;
    let by_drift = (steps as f64 * dt * (u * u + v * v).sqrt() / (0.5 * skin)) as usize;
    assert!(
        3 * rebuilds < by_drift,
        "{rebuilds} rebuilds, the drift alone {by_drift}"
    );
}
