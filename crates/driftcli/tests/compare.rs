//! `driftwood compare`: one summary per scene (even when two scenes share a file name), one
//! CSV row per run, failed runs reported in their rows.
use std::path::Path;

mod common;

fn scene_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/tests")
}

#[test]
fn two_scenes_with_the_same_file_name_get_their_own_rows_and_summaries() {
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(scene_dir().join("closed_basin_logs.toml")).unwrap();
    for sub in ["a", "b"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap();
        // b has half the logs: the two scenes differ.
        let text = if sub == "a" {
            src.clone()
        } else {
            src.replace("count = 6", "count = 3")
        };
        std::fs::write(dir.path().join(sub).join("basin.toml"), text).unwrap();
    }
    let csv = dir.path().join("runs.csv");
    let out = common::driftwood()
        .args([
            "compare",
            "a/basin.toml",
            "b/basin.toml",
            "--seeds",
            "2",
            "-q",
        ])
        .args(["--set", "time.end_s=0.2", "-o"])
        .arg(&csv)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = common::success_stdout(&out);
    // One summary per scene, each over its own 2 runs.
    assert_eq!(stdout.matches("basin (").count(), 2, "{stdout}");
    assert_eq!(stdout.matches("n = 2)").count(), 12, "{stdout}");
    assert!(stdout.contains("largest jam"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4, "{text}");
    assert_eq!(
        rows.iter().map(|r| r[1]).collect::<Vec<_>>(),
        ["1", "2", "1", "2"]
    );
    // logs_supplied: 6 for scene a, 3 for scene b.
    let supplied: Vec<f64> = rows.iter().map(|r| r[4].parse().unwrap()).collect();
    assert_eq!(supplied, [6.0, 6.0, 3.0, 3.0], "{text}");
}

#[test]
fn a_bad_override_value_fails_before_any_run_and_names_the_key() {
    let out = common::driftwood()
        .args(["compare", "closed_basin_logs.toml", "--seeds", "2"])
        .args(["--set", "grid.width_m=-3.0"])
        .current_dir(scene_dir())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("grid.width_m"), "{err}");
    assert!(!scene_dir().join("compare.csv").exists());
}
