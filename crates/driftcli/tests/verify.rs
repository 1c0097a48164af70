//! `driftwood verify`: the table, one CSV row per level, a PNG of the expected size, and an
//! unknown case name is exit 2 with the valid names.
use std::path::Path;
use std::process::{Command, Output};

mod common;

fn driftwood(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_driftwood"))
        .args(args)
        .output()
        .expect("the driftwood binary runs")
}

/// `driftwood verify --quick` of the given cases, written to `out`.
fn quick_verify(cases: &[&str], out: &Path) -> Output {
    let mut args = vec!["verify", "--quick"];
    for case in cases {
        args.extend(["--case", case]);
    }
    args.extend(["-o", out.to_str().unwrap()]);
    driftwood(&args)
}

fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data that decodes");
    (info.width, info.height)
}

#[test]
fn quick_verify_writes_one_csv_row_per_level_and_a_work_precision_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let stdout = common::success_stdout(&quick_verify(&["stoker", "thacker"], &out));
    // the table: a header and one line per level (quick: 3 Stoker, 2 Thacker levels)
    assert!(
        stdout.lines().next().unwrap().starts_with("case"),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("stoker ")).count(),
        3
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("thacker ")).count(),
        2
    );
    let csv = std::fs::read_to_string(out.join("verify.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 3 + 2, "{csv}");
    assert_eq!(
        lines[0],
        "case,scheme,level,resolution,cells_or_elements,steps,wall_s,l1,linf,order_l1,order_linf,extra"
    );
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // errors fall with resolution within each case; the order is measured from level 1 on
    for case in ["stoker", "thacker"] {
        let rows: Vec<Vec<&str>> = lines[1..]
            .iter()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[0] == case)
            .collect();
        let l1: Vec<f64> = rows.iter().map(|f| f[col("l1")].parse().unwrap()).collect();
        assert!(l1.windows(2).all(|w| w[1] < w[0]), "{case}: {l1:?}");
        assert!(rows[0][col("order_l1")].is_empty());
        for f in &rows[1..] {
            let p: f64 = f[col("order_l1")].parse().unwrap();
            assert!(p > 0.5, "{case}: order {p}");
        }
    }
    assert_eq!(png_size(&out.join("work_precision.png")), (1000, 650));
    // no temporary file left behind
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn unknown_case_exits_2_naming_the_valid_cases_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = quick_verify(&["stokr"], &out);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("stokr"), "{stderr}");
    for name in [
        "lake_at_rest",
        "stoker",
        "macdonald",
        "thacker",
        "collision_restitution",
        "drag_relaxation",
        "rigid_rotation",
        "coupled_momentum",
    ] {
        assert!(stderr.contains(name), "{stderr} does not name {name}");
    }
    assert!(!out.exists(), "nothing written for a bad case name");
}

#[test]
fn quick_verify_of_the_steep_cases_gives_orders_where_smooth_and_positions_where_not() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let cases = [
        "macdonald_supercritical",
        "macdonald_near_critical",
        "macdonald_froude_one",
        "macdonald_jump",
        "bump_transcritical",
        "dam_break_step",
        "thacker_1d",
    ];
    common::success_stdout(&quick_verify(&cases, &out));
    let csv = std::fs::read_to_string(out.join("verify.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // every line has the header's fields (the scheme "order 2, bed_steps hydrostatic" is
    // quoted)
    let parsed: Vec<Vec<String>> = lines[1..].iter().map(|l| common::csv_fields(l)).collect();
    for f in &parsed {
        assert_eq!(f.len(), header.len(), "{f:?}");
    }
    assert!(
        parsed
            .iter()
            .any(|f| f[1] == "order 2, bed_steps hydrostatic"),
        "no row of the hydrostatic bed steps"
    );
    let rows = |case: &str, scheme: &str| -> Vec<Vec<String>> {
        parsed
            .iter()
            .filter(|f| f[0] == case && f[1] == scheme)
            .cloned()
            .collect()
    };
    let extra = |row: &[String], key: &str| -> f64 {
        row[col("extra")]
            .split(' ')
            .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
            .unwrap_or_else(|| panic!("no {key} in {row:?}"))
            .parse()
            .unwrap()
    };
    // Smooth: the observed order from level 1 on.
    for (case, min_order) in [
        ("macdonald_supercritical", 1.7),
        ("macdonald_near_critical", 1.9),
        ("macdonald_froude_one", 1.7),
        ("thacker_1d", 1.3),
        ("bump_transcritical", 1.7),
        ("macdonald_jump", 1.7),
    ] {
        let r = rows(case, "order 2");
        assert!(r.len() >= 2, "{case}: {r:?}");
        for f in &r[1..] {
            let p: f64 = f[col("order_l1")].parse().unwrap();
            assert!(
                p > min_order,
                "{case}: order {p} at {}",
                f[col("resolution")]
            );
        }
    }
    // Not smooth: where the jump, the shock and the shorelines are, in cells.
    for f in rows("macdonald_jump", "order 2")
        .iter()
        .chain(&rows("bump_transcritical", "order 2"))
    {
        assert!(extra(f, "jump_cells") <= 1.0, "{f:?}");
    }
    for f in &rows("bump_transcritical", "order 2")[1..] {
        assert!(extra(f, "residual_ms") <= 1e-9, "not settled: {f:?}");
    }
    for f in &rows("dam_break_step", "order 2") {
        assert!(extra(f, "shock_cells") <= 2.0, "{f:?}");
    }
    for f in &rows("thacker_1d", "order 2") {
        assert!(extra(f, "contour_cells") <= 1.0, "{f:?}");
        assert!(extra(f, "mass_error").abs() <= 1e-12, "{f:?}");
    }
}
