//! The `driftwood` command on bad input: one clear line naming the key or file, a non-zero
//! exit, and no output file (issue: foundation §8). Plus a run that writes a readable file.
use std::path::{Path, PathBuf};

mod common;

/// The scene the cases edit: [`common::channel`], 200 m long, run for 5 s.
fn base() -> String {
    common::channel(200.0, 5.0)
}

/// A `driftwood run` of `dir/scene.toml` to `output`, `dir/out.h5`.
struct Run {
    code: i32,
    stderr: String,
    output: PathBuf,
}

fn driftwood(dir: &Path, scene_text: Option<&str>, extra: &[&str]) -> Run {
    let scene = dir.join("scene.toml");
    if let Some(text) = scene_text {
        std::fs::write(&scene, text).unwrap();
    }
    let output = dir.join("out.h5");
    let common::Outcome { code, stderr } = common::outcome(
        common::driftwood()
            .arg("run")
            .arg(&scene)
            .arg("-o")
            .arg(&output)
            .arg("--quiet")
            .args(extra),
    );
    Run {
        code,
        stderr,
        output,
    }
}

/// Runs a bad scene and checks the contract; returns the message.
fn rejects(text: &str, must_contain: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let o = driftwood(dir.path(), Some(text), &[]);
    assert_ne!(o.code, 0, "must fail: {}", o.stderr);
    let lines: Vec<&str> = o.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line, got: {:?}", lines);
    for m in must_contain {
        assert!(
            o.stderr.contains(m),
            "message {:?} must contain {m:?}",
            o.stderr
        );
    }
    assert!(!o.output.exists(), "no output file for a rejected scene");
    assert!(!o.output.with_extension("xmf").exists());
    o.stderr
}

fn with(key_line: &str, replacement: &str) -> String {
    let base = base();
    assert!(base.contains(key_line), "{key_line}");
    base.replace(key_line, replacement)
}

#[test]
fn good_scene_runs_and_writes_hdf5_and_xdmf() {
    let dir = tempfile::tempdir().unwrap();
    let o = driftwood(dir.path(), Some(&base()), &[]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.output.exists() && o.output.with_extension("xmf").exists());
    let xmf = std::fs::read_to_string(o.output.with_extension("xmf")).unwrap();
    assert_eq!(xmf.matches("<Time ").count(), 6, "t = 0..5 s every 1 s");
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let o = driftwood(dir.path(), None, &[]);
    assert_ne!(o.code, 0);
    assert!(
        o.stderr.contains("scene.toml") && o.stderr.contains("cannot read"),
        "{}",
        o.stderr
    );
    assert!(!o.output.exists());
}

#[test]
fn toml_syntax_error_names_the_line() {
    rejects(
        &with("width_m = 20.0", "width_m = = 20.0"),
        &["scene.toml", "line 5"],
    );
}

#[test]
fn unknown_key_is_rejected_with_its_line() {
    rejects(
        &with("width_m = 20.0", "width_m = 20.0\nwidht_m = 3.0"),
        &["line 6", "widht_m"],
    );
}

/// Values that keys reject: (the line of [`base`] to edit, its replacement with `{v}` for
/// the value, the values, what the one-line message must name).
#[rustfmt::skip]
const BAD_VALUES: &[(&str, &str, &[&str], &[&str])] = &[
    ("width_m = 20.0", "width_m = {v}", &["0.0", "-5.0", "nan"], &["grid.width_m", "line 5", "> 0"]),
    ("depth_m = 1.0", "depth_m = {v}", &["-1.0", "nan"], &["initial.depth_m", "line 17"]),
    ("manning_n = 0.04", "manning_n = {v}", &["-0.01", "nan"], &["flow.manning_n", "line 13"]),
    // Zero friction with a normal-depth outflow: the outflow needs n.
    ("manning_n = 0.04", "manning_n = {v}", &["0.0"], &["flow.manning_n", "normal-depth"]),
    ("manning_n = 0.04", "manning_n = 0.04\ncfl = {v}", &["1.5"], &["flow.cfl", "(0, 1]"]),
    ("discharge_m3s = 20.0", "discharge_m3s = {v}", &["0.0", "-20.0", "nan"], &["boundaries.upstream.discharge_m3s", "line 21"]),
    ("end_s = 5.0", "end_s = 5.0\nfixed_dt_s = {v}", &["0.0", "-1.0", "nan"], &["time.fixed_dt_s", "line 28"]),
    ("end_s = 5.0", "end_s = {v}", &["0.0", "-1.0", "nan"], &["time.end_s", "line 27"]),
];

#[test]
fn bad_values_are_rejected_naming_the_key() {
    for (line, edit, values, names) in BAD_VALUES {
        for v in *values {
            rejects(&with(line, &edit.replace("{v}", v)), names);
        }
    }
}

#[test]
fn fixed_dt_above_the_cfl_limit_is_an_error_that_gives_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let o = driftwood(
        dir.path(),
        Some(&with("end_s = 5.0", "end_s = 5.0\nfixed_dt_s = 10.0")),
        &[],
    );
    assert_ne!(o.code, 0);
    assert!(
        o.stderr.contains("time.fixed_dt_s") && o.stderr.contains("CFL limit"),
        "{}",
        o.stderr
    );
}

#[test]
fn folded_grid() {
    let text = with(
        "kind = \"straight\"\nlength_m = 200.0",
        "kind = \"meander\"\ntheta0_deg = 110.0\nwavelength_m = 60.0\nbends = 2",
    )
    .replace("width_m = 20.0", "width_m = 50.0");
    rejects(&text, &["grid", "folds"]);
}

#[test]
fn a_failed_run_keeps_an_existing_output_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.h5");
    std::fs::write(&out, b"previous results").unwrap();
    rejects_keeping(dir.path(), &with("width_m = 20.0", "width_m = -1.0"));
    assert_eq!(std::fs::read(&out).unwrap(), b"previous results");
}

fn rejects_keeping(dir: &Path, text: &str) {
    let o = driftwood(dir, Some(text), &[]);
    assert_ne!(o.code, 0);
}

#[test]
fn a_run_that_goes_wrong_stops_with_cell_and_time_and_keeps_the_saved_steps() {
    // A dam break with a velocity limit far below what it produces: the run must stop with
    // an error naming the cell and the time, exit 3, and leave the steps saved so far readable.
    let text = with(
        "kind = \"depth\"\ndepth_m = 1.0",
        "kind = \"dam_break\"\ndam_s_m = 100.0\nlevel_left_m = 3.0\nlevel_right_m = 2.0",
    )
    .replace("manning_n = 0.04", "manning_n = 0.04\nmax_speed_ms = 1.0")
    .replace("interval_s = 1.0", "interval_s = 0.05");
    let dir = tempfile::tempdir().unwrap();
    let o = driftwood(dir.path(), Some(&text), &[]);
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(
        o.stderr.contains("numerical failure at t = ")
            && o.stderr.contains("cell (i=")
            && o.stderr.contains("max_speed_ms"),
        "{}",
        o.stderr
    );
    let f = hdf5::File::open(&o.output).expect("the output stays readable");
    let times: Vec<f64> = f.dataset("flow/time").unwrap().read_raw().unwrap();
    assert!(
        times.len() >= 2,
        "steps saved before the failure: {times:?}"
    );
    let h = f.dataset("flow/h").unwrap();
    assert_eq!(h.shape()[0], times.len());
}

/// Regression: a supply region that the spin-up leaves dry (a hill above a lake at rest) was
/// a driftwood failure at run time (exit 3); it is a scene error naming the supply's key,
/// for logs supplied at once and at a rate.
#[test]
fn a_supply_region_dry_after_the_spin_up_is_a_scene_error() {
    let lake = with(
        "[initial]\nkind = \"depth\"\ndepth_m = 1.0\n",
        "[initial]\nkind = \"level\"\nlevel_m = 3.0\nspinup_s = 5.0\n",
    )
    .replace(
        "[boundaries.upstream]\nkind = \"discharge\"\ndischarge_m3s = 20.0\n",
        "[boundaries.upstream]\nkind = \"wall\"\n",
    )
    .replace(
        "[boundaries.downstream]\nkind = \"normal_depth\"\n",
        "[boundaries.downstream]\nkind = \"wall\"\n",
    )
    .replace(
        "[flow]\n",
        "[[bed.features]]\nkind = \"gaussian_hill\"\ns_m = 100.0\nn_m = 0.0\nradius_m = 30.0\nheight_m = 6.0\n\n[flow]\n",
    );
    assert!(lake.contains("kind = \"wall\"\n\n[boundaries.downstream]\nkind = \"wall\""));
    let logs = "\n[driftwood]\n[[driftwood.classes]]\nname = \"log\"\nlength_m = 1.0\ndiameter_m = 0.2\n\n[[driftwood.supply]]\nclass = \"log\"\nSUPPLY\ns_from_m = 95.0\ns_to_m = 105.0\nn_from_m = -2.0\nn_to_m = 2.0\n";
    for supply in ["count = 2", "rate_per_s = 1.0\nuntil_s = 3.0"] {
        let text = format!("{lake}{}", logs.replace("SUPPLY", supply));
        let dir = tempfile::tempdir().unwrap();
        let o = driftwood(dir.path(), Some(&text), &[]);
        assert_eq!(o.code, 2, "{supply}: {}", o.stderr);
        for m in [
            "`driftwood.supply[0].s_from_m`",
            "after the spin-up",
            "region s 95..105 m",
        ] {
            assert!(o.stderr.contains(m), "{supply}: {m:?} in {}", o.stderr);
        }
        assert!(!o.output.exists(), "{supply}: no output for a scene error");
    }
}
