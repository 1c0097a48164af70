//! Tests of the verification cases that can fail: orders of the smooth cases, round-off of the
//! exact ones, the selection of cases by name, the CSV.
use super::*;

fn quick(name: &str) -> Vec<Row> {
    run(&select(&[name]).unwrap(), true, |r| {
        println!("{}", table_line(r));
        true
    })
    .unwrap()
}

#[test]
fn quick_macdonald_second_order_has_observed_order_of_at_least_1_8() {
    let rows = quick("macdonald");
    let o2: Vec<f64> = rows
        .iter()
        .filter(|r| r.scheme == "order 2" && r.level > 0)
        .map(|r| r.order_l1)
        .collect();
    let o1: Vec<f64> = rows
        .iter()
        .filter(|r| r.scheme == "order 1" && r.level > 0)
        .map(|r| r.order_l1)
        .collect();
    assert_eq!(o2.len(), 2, "{rows:?}");
    assert!(o2.iter().all(|&p| p >= 1.8), "second order: {o2:?}");
    assert!(
        o1.iter().all(|&p| p > 0.8 && p < 1.5),
        "first order: {o1:?}"
    );
    for r in &rows {
        assert!(
            r.measured.steps > 0
                && r.measured.wall_s > 0.0
                && r.measured.cells_or_elements == r.resolution
        );
        assert_eq!(r.measured.get("converged"), 1.0, "{r:?}");
    }
}

#[test]
fn collision_errors_fall_when_the_time_step_halves() {
    // The duration error falls at every halving (measured orders 0.9, 0.7, 0.5: slower than
    // first order); the restitution error oscillates with the phase of the contact start in a
    // sub-step, so only coarse against fine is asserted.
    let duration = quick("collision_duration");
    assert_eq!(duration.len(), 4);
    for w in duration.windows(2) {
        assert!(
            w[1].measured.l1 < 0.9 * w[0].measured.l1,
            "duration error must fall: {duration:?}"
        );
    }
    let restitution = quick("collision_restitution");
    for rows in [&duration, &restitution] {
        let (first, last) = (&rows[0], rows.last().unwrap());
        assert!(last.measured.l1 < 0.25 * first.measured.l1, "{rows:?}");
    }
    // At the default dt_dem = t_c/20: restitution within 1 %, duration within 5 %.
    let at_20 = |rows: &[Row]| {
        rows.iter()
            .find(|r| r.resolution == 20)
            .unwrap()
            .measured
            .l1
    };
    assert!(at_20(&restitution) < 1e-2, "{restitution:?}");
    assert!(at_20(&duration) < 5e-2, "{duration:?}");
}

#[test]
fn exact_cases_are_exact_to_round_off() {
    for (name, bound) in [
        ("rigid_rotation", 1e-12),
        ("coupled_momentum", 1e-10),
        ("drag_relaxation", 1e-14),
    ] {
        let rows = quick(name);
        assert!(!rows.is_empty());
        for r in &rows {
            assert!(r.measured.linf < bound, "{name}: {r:?}");
            assert!(r.order_l1.is_nan(), "no order for a round-off case");
        }
    }
    let r = &quick("rigid_rotation")[0];
    assert!(
        r.measured.get("turned_rad") > 0.3,
        "the tree must turn: {r:?}"
    );
    let r = &quick("coupled_momentum")[0];
    assert!(
        r.measured.get("log_momentum_ratio") < 0.5 && r.measured.get("water_uptake") > 0.3,
        "{r:?}"
    );
}

#[test]
fn unknown_case_is_an_error_naming_the_valid_ones() {
    let e = select(&["stoker", "no_such_case"]).unwrap_err().to_string();
    assert!(e.contains("no_such_case"), "{e}");
    for name in case_names() {
        assert!(e.contains(name), "{e} does not name {name}");
    }
    // every scheme of a name is selected, in table order
    let mac = select(&["macdonald"]).unwrap();
    assert_eq!(
        mac.iter().map(|c| c.scheme).collect::<Vec<_>>(),
        ["order 1", "order 2"]
    );
    assert_eq!(select(&[] as &[&str]).unwrap().len(), cases().len());
}

#[test]
fn every_case_has_doubling_levels_and_a_shorter_quick_run() {
    for c in cases() {
        for l in [c.levels, c.quick_levels] {
            assert!(!l.is_empty(), "{c:?}");
            for w in l.windows(2) {
                assert_eq!(w[1], 2 * w[0], "{c:?}: levels {l:?}");
            }
        }
        assert!(c.quick_levels.len() <= c.levels.len(), "{c:?}");
        if c.has_order {
            assert!(
                c.quick_levels.len() >= 2,
                "{c:?}: an order needs two levels"
            );
        }
    }
}

#[test]
fn csv_has_a_header_and_one_row_per_level() {
    let rows = quick("stoker");
    assert_eq!(rows.len(), 3);
    let text = csv(&rows);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + rows.len());
    assert_eq!(lines[0], CSV_HEADER);
    let n_cols = CSV_HEADER.split(',').count();
    for (k, l) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), n_cols, "{l}");
        assert_eq!(f[0], "stoker");
        assert_eq!(f[2], k.to_string());
        assert_eq!(
            f[9].is_empty(),
            k == 0,
            "order empty only on the first level: {l}"
        );
        assert!(f[11].starts_with("front_cells="), "{l}");
    }
    // the dam break converges
    assert!(
        rows[2].measured.l1 < 0.75 * rows[1].measured.l1
            && rows[1].measured.l1 < 0.75 * rows[0].measured.l1
    );
}
