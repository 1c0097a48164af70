//! The worked example `scenes/reach/` (a grid between bank lines, a bed from cross-sections)
//! and bad reach input: each a scene error naming the file and the place, exit code 2.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn reach_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/reach")
}

fn driftwood(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_driftwood"))
        .args(args)
        .output()
        .unwrap()
}

/// The number after `label` in `text`.
fn number_after(text: &str, label: &str) -> f64 {
    let rest = &text[text
        .find(label)
        .unwrap_or_else(|| panic!("{label} in {text}"))
        + label.len()..];
    let n: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '-')
        .collect();
    n.parse()
        .unwrap_or_else(|_| panic!("a number after {label}: {rest}"))
}

/// What `driftwood check` prints for the scene `name` of `scenes/reach/` (no spin-up); it must
/// succeed.
fn check(name: &str) -> String {
    let scene = reach_dir().join(name);
    let out = driftwood(&[
        "check",
        scene.to_str().unwrap(),
        "--set",
        "initial.spinup_s=0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn the_example_reach_checks_with_its_grid_quality() {
    let text = check("reach.toml");
    assert!(text.contains("grid: Banks"), "{text}");
    assert!(
        text.contains("cross-sections") && text.contains("sections.csv"),
        "{text}"
    );
    let ortho = number_after(&text, "orthogonality deviation max");
    let aspect = number_after(&text, "aspect ratio max");
    let growth = number_after(&text, "growth ratio max");
    // Smoothed and orthogonal at the banks: 8.8° at worst (near the inflow); the clustering
    // at the bridge grows by about its 1.1 a cell (1.17 next to the banks).
    assert!(ortho < 12.0, "{text}");
    assert!(aspect < 5.0, "{text}");
    assert!(growth < 1.25, "{text}");
}

/// The surveyed reach `scenes/reach/white_river.toml` (the West Fork White River at Muncie,
/// from the HEC-RAS example project Muncie): a grid between the edges of the surveyed channel,
/// its bed sampled from the shipped raster in EPSG:26973.
#[test]
fn the_white_river_checks_with_its_grid_and_surveyed_bed() {
    let text = check("white_river.toml");
    // 3 m cells along the ~1 km centreline, 1.5 m at the bridge; 16 across the 41-61 m channel.
    assert!(
        text.contains("grid: Banks, 334 × 16 = 5344 cells"),
        "{text}"
    );
    let length = number_after(&text, "centreline length");
    let area = number_after(&text, "area");
    assert!((990.0..1010.0).contains(&length), "{text}");
    // The banks 46.1 m apart on average: the channel 49.1 m wide (scripts/make_white_river.py)
    // less the 1.5 m they keep inside its edges.
    assert!((area / length - 46.2).abs() < 1.0, "{text}");
    assert!(
        text.contains("bed: raster") && text.contains("white_river/bed.tif (EPSG:26973)"),
        "{text}"
    );
    // Every cell centre on a surveyed pixel, within the channel's elevations (279.91-287.14 m).
    let zmin = number_after(&text, "elevation");
    let zmax = number_after(&text, &format!("elevation {zmin:.3} .."));
    assert!(
        zmin >= 279.9 && zmax <= 287.2 && zmax - zmin > 4.0,
        "{text}"
    );
    let ortho = number_after(&text, "orthogonality deviation max");
    let mean = number_after(&text, "), mean");
    let aspect = number_after(&text, "aspect ratio max");
    let growth = number_after(&text, "growth ratio max");
    // The edges of the survey are rougher than drawn banks: 18.1° at worst where the channel
    // narrows from 60 to 41 m, 1.7° on average.
    assert!(ortho < 20.0 && mean < 2.5, "{text}");
    assert!(aspect < 2.0, "{text}");
    assert!(growth < 1.25, "{text}");
    assert!(
        text.contains("piers: 3") && text.contains("60 logs to supply"),
        "{text}"
    );
}

/// A copy of the example in a temporary directory, its scene text with `from` replaced by `to`
/// (`None`: unchanged) and the further `files` written next to it.
fn variant(dir: &Path, replace: Option<(&str, &str)>, files: &[(&str, &str)]) -> PathBuf {
    for f in ["banks.geojson", "sections.csv"] {
        std::fs::copy(reach_dir().join(f), dir.join(f)).unwrap();
    }
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let mut text = std::fs::read_to_string(reach_dir().join("reach.toml")).unwrap();
    if let Some((from, to)) = replace {
        assert!(text.contains(from), "no `{from}` in reach.toml");
        text = text.replace(from, to);
    }
    let p = dir.join("reach.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn fails_with(scene: &Path, wants: &[&str]) {
    let out = driftwood(&["check", scene.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for w in wants {
        assert!(err.contains(w), "`{w}` in {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_reach_input_is_a_scene_error_naming_the_file_and_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Banks that cross.
    let s = variant(
        d,
        Some((
            "left_bank = \"banks.geojson\"\nright_bank = \"banks.geojson\"",
            "left_bank = \"left.csv\"\nright_bank = \"right.csv\"",
        )),
        &[
            ("left.csv", "x,y\n0,10\n300,-10\n600,10\n"),
            ("right.csv", "x,y\n0,-10\n300,10\n600,-10\n"),
        ],
    );
    fails_with(&s, &["left.csv", "right.csv", "crosses", "segment 1"]);
    // A bank that crosses itself.
    std::fs::write(d.join("left.csv"), "0,10\n300,10\n300,30\n200,5\n600,10\n").unwrap();
    std::fs::write(d.join("right.csv"), "0,-10\n600,-10\n").unwrap();
    fails_with(&s, &["left.csv", "crosses itself", "segment 1"]);
    // Too few points.
    std::fs::write(d.join("left.csv"), "x,y\n0,10\n").unwrap();
    fails_with(&s, &["left.csv", "too few points"]);
    // Limits that bound the work of building the grid (the scene fuzzer found a hang).
    let edited = |from, to| variant(d, Some((from, to)), &[]);
    fails_with(
        &edited(
            "smoothing_iterations = 2000",
            "smoothing_iterations = 2000000000",
        ),
        &["grid.smoothing_iterations", "2000000000", "at most 100000"],
    );
    fails_with(
        &edited("cell_m = 1.0", "cell_m = 1e-300"),
        &["grid.cluster_along.cell_m", "at least"],
    );
    // A CRS in degrees.
    fails_with(
        &edited(
            "[bed.cross_sections]\npath = \"sections.csv\"",
            "[bed.raster]\npath = \"bed.tif\"\ncrs = \"EPSG:4326\"",
        ),
        &["bed.raster.crs", "EPSG:4326", "degrees", "line"],
    );
    // Cross-sections that stop half way down the reach.
    let half: String = std::fs::read_to_string(reach_dir().join("sections.csv"))
        .unwrap()
        .lines()
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|s| s.parse::<f64>().ok())
                .is_none_or(|s| s <= 300.0)
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let s = variant(d, None, &[("sections.csv", &half)]);
    fails_with(&s, &["sections.csv", "cover stations 0 .. 300", "cell i="]);
}
