//! Errors that name what is wrong: parameters, the sub-step above the stability limit, a
//! non-finite fluid sample, the arguments of `advance`.
use super::*;

#[test]
fn invalid_parameters_are_errors_that_name_them() {
    let log = || Setup::of(LogClass::stem("log", 1.0, 0.2, 0.7));
    // Default parameters but for one.
    let with = |set: fn(&mut DemParams)| {
        let mut p = DemParams::default();
        set(&mut p);
        p
    };
    let cases: Vec<(DemParams, &str)> = vec![
        (with(|p| p.k_n = 0.0), "dem.k_n"),
        (with(|p| p.k_n = f64::NAN), "dem.k_n"),
        (with(|p| p.restitution = 0.0), "dem.restitution"),
        (with(|p| p.restitution = 1.2), "dem.restitution"),
        (with(|p| p.friction = -0.1), "dem.friction"),
        (with(|p| p.bed_friction = f64::INFINITY), "dem.bed_friction"),
        (with(|p| p.k_s_ratio = 2.0), "dem.k_s_ratio"),
        (with(|p| p.rho = -1000.0), "dem.rho"),
        (with(|p| p.dt_dem = Some(-1e-4)), "dem.dt_s"),
        (with(|p| p.dry_depth = 0.0), "dem.dry_depth"),
        (with(|p| p.dt_fraction = 0.5), "dem.dt_fraction"),
    ];
    for (p, name) in cases {
        match log().params(p).try_build() {
            Err(Error::InvalidArgument { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected InvalidArgument, got {other:?}"),
        }
    }
    match DemSystem::new(DemParams::default(), vec![], vec![], vec![]) {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "log_classes"),
        other => panic!("{other:?}"),
    }
    match log()
        .obstacles(vec![Obstacle::circle([0.0, 0.0], -1.0)])
        .try_build()
    {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "obstacles[0].radius"),
        other => panic!("{other:?}"),
    }
    match log()
        .walls(vec![Wall::segment([1.0, 1.0], [1.0, 1.0])])
        .try_build()
    {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "walls[0]"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn dt_above_the_stability_limit_is_an_error_that_names_the_limit() {
    let log = || Setup::of(LogClass::stem("log", 1.0, 0.2, 0.7));
    let dem = log().build();
    let limit = dem.dt_limit();
    // 2√(m*/k) with m* = m/2 reduced by the damping factor
    let m = dem.shapes()[0].element_mass;
    let z = dem.damping_ratio();
    assert!((limit - 2.0 * ((1.0 + z * z).sqrt() - z) * (0.5 * m / 1e7).sqrt()).abs() < 1e-15);
    assert!(dem.dt_dem() < limit / 4.0 + 1e-18);
    // automatic (dem.step_mass = body): 1/20 of the contact duration of the lightest pair of
    // logs struck at an end, 1/m_eff = 1/M + r_max²/I = 1/(5m) + (2d)²/(10 m d²) = 0.6/m for
    // five elements in a row, capped at a quarter of the element pair's limit
    let m_eff = dem.shapes()[0].least_effective_mass();
    assert!(
        (m_eff - m / 0.6).abs() < 1e-12 * m,
        "{m_eff} vs {}",
        m / 0.6
    );
    let body = (contact::contact_duration(1e7, 0.5 * m_eff, z) / 20.0).min(limit / 4.0);
    assert!(
        (dem.dt_dem() - body).abs() < 1e-15,
        "{} vs {body}",
        dem.dt_dem()
    );
    // the reference (element): 1/20 of the contact duration of the lightest element pair
    let element = log()
        .params(DemParams {
            step_mass: ContactMass::Element,
            ..Default::default()
        })
        .build();
    let want = contact::contact_duration(1e7, 0.5 * m, z) / 20.0;
    assert!((element.dt_dem() - want).abs() < 1e-15);
    assert!(dem.dt_dem() > 1.2 * element.dt_dem());
    let p = DemParams {
        dt_dem: Some(1.5 * limit),
        ..Default::default()
    };
    match log().params(p).try_build() {
        Err(Error::InvalidArgument { name, allowed, .. }) => {
            assert_eq!(name, "dem.dt_s");
            assert!(allowed.contains(&format!("{limit:.4e}")), "{allowed}");
        }
        other => panic!("{other:?}"),
    }
    assert!(log()
        .params(DemParams {
            dt_dem: Some(0.9 * limit),
            ..Default::default()
        })
        .try_build()
        .is_ok());
}

#[test]
fn a_non_finite_fluid_sample_is_an_error_naming_the_log() {
    let class = LogClass::stem("log", 1.0, 0.2, 0.7);
    let field = Field::new([0.0, 0.0], [20.0, 10.0], 1.0, |x, _| {
        (1.0, 0.0, if x > 6.0 { f64::NAN } else { 1.0 })
    });
    let mut dem = Setup::of(class)
        .log(pose(2.0, 5.0, 0.0), Twist::default())
        .log(pose(5.0, 5.0, 0.0), moving(1.0, 0.0, 0.0))
        .build();
    fails_on_log(
        &mut dem,
        &field,
        0.05,
        3.0,
        "the NaN should have been seen",
        1,
        "not finite",
    );
}

#[test]
fn advance_checks_its_arguments() {
    // the uniform sub-steps are what this test counts
    let mut dem = Setup::of(LogClass::stem("log", 1.0, 0.2, 0.7))
        .params(DemParams {
            local_steps: false,
            ..DemParams::default()
        })
        .build();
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
