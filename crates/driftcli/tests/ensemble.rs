//! `driftwood ensemble`: one row per run and per point, the probability of each point from
//! its runs with the Wilson interval, a PNG; bad arguments and a bad value of any point
//! refused before any run (as `driftwood.ensemble` in Python does).
use std::path::Path;
use std::process::Command;

mod common;

fn scene() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/tests/pier_pair_small.toml")
}

/// `driftwood ensemble` of [`scene`], to be given the rest of its arguments.
fn ensemble() -> Command {
    let mut c = common::driftwood();
    c.arg("ensemble").arg(scene());
    c
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    // The override column is quoted only when it holds a comma; these have none.
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (head, rows)
}

#[test]
fn a_sweep_gives_a_row_per_run_and_point() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("out/pp");
    let out = ensemble()
        .args(["--seeds", "3", "--first-seed", "5", "-q"])
        .args(["--set", "driftwood.classes[0].length_m=1.0,4.0"])
        .args(["--set", "time.end_s=6.0", "-o"])
        .arg(&prefix)
        .output()
        .unwrap();
    let stdout = common::success_stdout(&out);
    let (head, runs) = csv(&dir.path().join("out/pp_runs.csv"));
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    assert_eq!(runs.len(), 6);
    let seeds: Vec<&str> = runs.iter().map(|r| r[col("seed")].as_str()).collect();
    assert_eq!(seeds, ["5", "6", "7", "5", "6", "7"]);
    for r in &runs {
        assert!(r[col("error")].is_empty(), "{r:?}");
        assert_eq!(r[col("logs_supplied")], "1");
        assert_eq!(r[col("simulated_s")].parse::<f64>().unwrap(), 6.0);
    }
    let (shead, points) = csv(&dir.path().join("out/pp_summary.csv"));
    let scol = |name: &str| shead.iter().position(|h| h == name).unwrap();
    assert_eq!(points.len(), 2);
    for (p, rows) in [(0, &runs[0..3]), (1, &runs[3..6])] {
        let trapped: f64 = rows
            .iter()
            .map(|r| r[col("logs_trapped")].parse::<f64>().unwrap())
            .sum();
        let pt = &points[p];
        assert_eq!(pt[scol("logs_trapped")].parse::<f64>().unwrap(), trapped);
        let prob: f64 = pt[scol("trap_probability")].parse().unwrap();
        assert!((prob - trapped / 3.0).abs() < 1e-12);
        let (lo, hi): (f64, f64) = (
            pt[scol("ci_low")].parse().unwrap(),
            pt[scol("ci_high")].parse().unwrap(),
        );
        assert!(lo <= prob && prob <= hi && hi - lo > 0.3, "{pt:?}");
    }
    let png = std::fs::read(dir.path().join("out/pp.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(stdout.contains("P(trap)"), "{stdout}");
}

#[test]
fn bad_arguments_are_refused_before_any_run() {
    for (args, expect) in [
        (vec!["--seeds", "0"], "--seeds"),
        (vec!["--confidence", "1.5"], "--confidence"),
        (
            vec![
                "--set",
                "driftwood.classes[0].length_m=1,2",
                "--x",
                "time.end_s",
            ],
            "one of the swept keys",
        ),
        (vec!["--set", "a=1", "--set", "a=2"], "each key once"),
        // a value of one point that the scene refuses: no point runs
        (
            vec!["--set", "driftwood.classes[0].length_m=1.0,-2.0"],
            "`driftwood.classes[0].length_m` = -2",
        ),
        (
            vec!["--set", "driftwood.supply[0].n_to_m=1.0,50.0"],
            "`driftwood.supply[0].n_to_m` = 50",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = ensemble()
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(expect), "{args:?}: {stderr}");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{args:?}"
        );
    }
}

#[test]
fn zipped_keys_make_one_point_per_value_pair() {
    let dir = tempfile::tempdir().unwrap();
    let prefix = dir.path().join("gap");
    let out = ensemble()
        .args(["--seeds", "2", "-q", "--zip"])
        .args([
            "--set",
            "piers[0].n_m=-1.5,-3.0",
            "--set",
            "piers[1].n_m=1.5,3.0",
        ])
        .args(["--set", "time.end_s=1.0", "-o"])
        .arg(&prefix)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (head, points) = csv(&dir.path().join("gap_summary.csv"));
    let c = head.iter().position(|h| h == "overrides").unwrap();
    let sets: Vec<&str> = points.iter().map(|p| p[c].as_str()).collect();
    assert_eq!(
        sets,
        [
            "piers[0].n_m=-1.5;piers[1].n_m=1.5;time.end_s=1.0",
            "piers[0].n_m=-3.0;piers[1].n_m=3.0;time.end_s=1.0"
        ]
    );
    let bad = ensemble()
        .args([
            "--zip",
            "--set",
            "piers[0].n_m=-1,-2",
            "--set",
            "piers[1].n_m=1,2,3",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("same number of values"));
}
