//! Jams: 500 logs against a row of piers, and the bitwise identity of a jam with rate supplies
//! on one and two threads, with the AVX2 kernels on and off.
use super::*;

#[test]
fn five_hundred_logs_jam_against_piers_without_passing_through() {
    let ch = CHANNEL;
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
    let t_end: f64 = crate::test_util::env_or("DEM_JAM_SECONDS", 60.0);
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
    bitwise_for_one_and_two_threads(DemParams {
        k_n: 1e6,
        ..DemParams::default()
    });
}

/// The same with calm logs asleep early, so that the pair pass steps over runs of held pairs
/// (both logs asleep) between pairs of awake logs pressing on them and of the supplied logs.
#[test]
fn results_with_held_pairs_beside_awake_ones_are_bitwise_identical_for_one_and_two_threads() {
    bitwise_for_one_and_two_threads(DemParams {
        k_n: 1e6,
        sleep_calm_logs: true,
        sleep_after_s: 0.2,
        sleep_speed_ms: 0.2,
        ..DemParams::default()
    });
}

/// 200 logs against the piers and a rate supply from upstream for 3 s (with
/// `sleep_calm_logs`, 8 s, in which islands of the jam fall asleep and wake while other logs
/// are awake), on one and two threads and with the AVX2 kernels on and off: the same bits.
fn bitwise_for_one_and_two_threads(params: DemParams) {
    let ch = CHANNEL;
    let sleeping = params.sleep_calm_logs;
    // listed pairs whose two logs sleep (held) and the others, after a flow step
    let held_and_awake_pairs = |dem: &DemSystem| {
        let nbr = &dem.contacts.nbr;
        let asleep = |l: u32| dem.logs.bscratch[l as usize].asleep;
        let partner = |k: usize| nbr.own[k].log & !broad_phase::TOUCHING;
        let held = (0..nbr.owner.len())
            .filter(|&k| asleep(nbr.owner[k][1]) && asleep(partner(k)))
            .count();
        (held, nbr.owner.len() - held)
    };
    let run_with = |threads: usize, simd: crate::simd::Simd| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let params = params.clone();
            let mut dem = jam_scene(&ch, params);
            dem.set_simd(simd);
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
            // the flow step with the most pairs held beside as many awake ones
            let (mut contacts, mut best) = (0, (0, 0, 0));
            while dem.time_s() < if sleeping { 8.0 } else { 3.0 } - 1e-9 {
                let r = dem.advance(0.05, &field, &mut reaction).unwrap();
                contacts = r.contacts;
                if sleeping {
                    let (held, awake) = held_and_awake_pairs(&dem);
                    if held.min(awake) > best.1.min(best.2) {
                        best = (r.asleep_logs, held, awake);
                    }
                }
            }
            if sleeping {
                // (islands fall asleep and wake again as the supplied logs arrive: at best 76
                // of the 220 logs asleep, with 419 listed pairs held and 737 not)
                let (asleep, held, awake) = best;
                let n = dem.n_logs();
                assert!(
                    asleep >= 20 && asleep + 10 <= n && held >= 200 && awake >= 200,
                    "the test needs held pairs beside awake ones: at best {asleep} of {n} \
                     logs asleep, with {held} pairs held and {awake} not"
                );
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
    let simd = crate::simd::Simd::detect();
    let (a, ca, na) = run_with(1, simd);
    let (b, cb, nb) = run_with(2, simd);
    assert_eq!(na, 220);
    assert!(ca > 100, "the test needs contacts ({ca})");
    assert_eq!((ca, na), (cb, nb));
    assert!(a == b, "poses differ between 1 and 2 threads");
    // The same with the AVX2 kernels off (on a CPU without AVX2 both runs take the baseline
    // ones, and the helper checks that the AVX2 ones are not chosen there).
    let (wide, narrow) = crate::simd::with_and_without_wide(|simd| run_with(2, simd));
    assert!(wide.1 > 100, "the test needs contacts ({})", wide.1);
    assert!(
        wide == narrow,
        "poses differ between the AVX2 and baseline kernels"
    );
}

/// Six of the paper's logs (10 m × 0.2 m, 50 elements) side by side across a 2 m/s current,
/// the first held by two piers at its ends: the logs behind press on it along their whole
/// length (dozens of element contacts each). Returns the largest speed |v| + |ω| r_max over
/// the six logs at the end of each of the last ten flow steps, after 8 s, and the system.
/// The last flow step's sub-step is in `StepReport::dt_sub` of the system's last advance: it is
/// returned too.
fn pressed_raft(contact_stability: f64, bounded_damping: bool) -> (f64, DemSystem, f64) {
    const N_RAFT: usize = 6;
    let class = LogClass::stem("stem", 10.0, 0.2, 0.7);
    // (awake: a sleeping island would stop whatever it does)
    let params = DemParams {
        contact_stability,
        bounded_damping,
        sleep: false,
        ..DemParams::default()
    };
    let mut setup = Setup::of(class).params(params).obstacles(vec![
        Obstacle::circle([0.3, -4.0], 0.5),
        Obstacle::circle([0.3, 4.0], 0.5),
    ]);
    // staggered by half an element, so that each element touches two of the next log
    for k in 0..N_RAFT {
        setup = setup.log(
            pose(
                -0.2 - 0.18 * k as f64,
                0.1 * (k % 2) as f64,
                std::f64::consts::FRAC_PI_2,
            ),
            moving(0.0, 0.0, 0.0),
        );
    }
    let mut dem = setup.build();
    let field = Field::new([-50.0, -50.0], [50.0, 50.0], 1.0, |_, _| (2.0, 0.0, 1.0));
    run(&mut dem, &field, 0.05, 7.5);
    let mut worst = 0.0f64;
    let mut reaction = vec![[0.0; 2]; field.n_cells()];
    let mut dt_sub = 0.0;
    for _ in 0..10 {
        dt_sub = dem.advance(0.05, &field, &mut reaction).unwrap().dt_sub;
        for k in 0..N_RAFT {
            let t = dem.twist(k);
            worst = worst.max(t.vx.hypot(t.vy) + t.omega.abs() * 5.0);
        }
    }
    (worst, dem, dt_sub)
}

#[test]
fn the_contact_networks_largest_eigenvalues_are_found_within_the_margin() {
    // the pressed raft at rest: hundreds of element contacts between six logs and two piers
    // (the explicit law: the limit of its dashpots)
    let (_, mut dem, _) = pressed_raft(DemParams::default().contact_stability, false);
    let limit = dem.contact_step_limit();
    let links = dem.scratch.network.links.len();
    assert!(links > 200, "the raft has only {links} contacts");
    let (c, w2) = (dem.network_eigenvalue(true), dem.network_eigenvalue(false));
    let ((cn, cs), (kn, ks)) = (
        dem.network_coefficients(true),
        dem.network_coefficients(false),
    );
    let net = &mut dem.scratch.network;
    let c_dense = net.dense_largest_eigenvalue(cn, cs, true);
    let w2_dense = net.dense_largest_eigenvalue(kn, ks, false);
    eprintln!(
        "raft: {links} contacts; c {c:.4e} (dense {c_dense:.4e}), w2 {w2:.4e} (dense {w2_dense:.4e}); limit {limit:.3e} s, dt_dem {:.3e} s",
        dem.setup.dt_dem
    );
    let margin = crate::dem::contact::step_limit::EIGEN_MARGIN;
    for (est, dense) in [(c, c_dense), (w2, w2_dense)] {
        // never below the largest eigenvalue, at most the margin above it
        assert!(
            est >= dense,
            "estimate {est} below the largest eigenvalue {dense}"
        );
        assert!(
            est <= dense / margin * (1.0 + 1e-9),
            "{est} against {dense}"
        );
    }
    // the raft's contacts bring the limit below the lone pair's sub-step
    assert!(
        limit < dem.setup.dt_dem,
        "{limit} against {}",
        dem.setup.dt_dem
    );
}

#[test]
fn logs_pressed_along_their_length_come_to_rest_within_the_contacts_stability_limit() {
    let limit = DemParams::default().contact_stability;
    let (implicit, _, dt_implicit) = pressed_raft(limit, true);
    let (kept, dem, dt_kept) = pressed_raft(limit, false);
    let (alone, _, _) = pressed_raft(0.0, false);
    let dt_dem = dem.setup.dt_dem;
    eprintln!(
        "pressed raft: largest speed {implicit:.3e} m/s with the dashpots bounded to the sub-step (sub-step {dt_implicit:.3e} s), {kept:.3e} m/s within the explicit law's limit ({dt_kept:.3e} s), {alone:.3e} m/s at dt_dem alone ({dt_dem:.3e} s)"
    );
    assert!(kept < 1e-3, "held logs still move at {kept} m/s");
    assert!(
        alone > 10.0 * kept.max(1e-4),
        "the set-up does not rattle without the limit: {alone} m/s"
    );
    // the dashpots bounded to the sub-step: at rest at the whole dt_dem, at which the law as
    // it is rattles
    assert!(implicit < 1e-3, "held logs still move at {implicit} m/s");
    // (the flow step in whole sub-steps of at most dt_dem)
    assert!(
        dt_implicit > 0.99 * dt_dem,
        "{dt_implicit} against {dt_dem}"
    );
    assert!(dt_kept < 0.5 * dt_dem, "{dt_kept} against {dt_dem}");
}
