//! Bad input through the `driftwood` command (issue 16): each case of the issue as a row of a
//! table, checked for its exit code (2 = a scene or output error), a message of one line that
//! names the key (or file), no "line 0", and no file written or changed.
use common::Outcome;
use std::path::{Path, PathBuf};

mod common;

/// The scene the cases edit: [`common::channel`], 200 m long, run for 2 s, no backwater run.
fn base() -> String {
    format!(
        "title = \"reliability base\"\n{}backwater_reference = false\n",
        common::channel(200.0, 2.0)
    )
}

const LOGS: &str = r#"
[driftwood]

[[driftwood.classes]]
name = "log"
length_m = 2.0
diameter_m = 0.2

[[driftwood.supply]]
class = "log"
count = 2
s_from_m = 20.0
s_to_m = 60.0
n_from_m = -5.0
n_to_m = 5.0
"#;

fn driftwood(args: &[&str], dir: &Path) -> Outcome {
    common::outcome(common::driftwood().args(args).current_dir(dir))
}

/// The base scene (with logs when `logs`) with `from` replaced by `to` (`from` must occur),
/// then `append` added at the end.
fn scene(logs: bool, edits: &[(&str, &str)], append: &str) -> String {
    let mut s = base();
    if logs {
        s.push_str(LOGS);
    }
    for (from, to) in edits {
        assert!(s.contains(from), "{from}");
        s = s.replacen(from, to, 1);
    }
    s.push_str(append);
    s
}

/// Runs `driftwood check` on the text (and the given `--set`s), asserts exit 2 with one line
/// naming every string of `names`; returns the message.
fn refused(text: &str, sets: &[&str], names: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.toml"), text).unwrap();
    let mut args = vec!["check", "scene.toml"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let o = driftwood(&args, dir.path());
    assert_eq!(o.code, 2, "exit 2 expected: {}", o.stderr);
    let lines: Vec<&str> = o.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {lines:?}");
    assert!(
        o.stderr.contains("scene.toml"),
        "names the file: {}",
        o.stderr
    );
    assert!(!o.stderr.contains("line 0"), "{}", o.stderr);
    for n in names {
        assert!(o.stderr.contains(n), "{:?} must name {n:?}", o.stderr);
    }
    // Only the scene in the directory: nothing was written.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    o.stderr
}

#[test]
fn the_base_scenes_are_accepted() {
    for logs in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("scene.toml"), scene(logs, &[], "")).unwrap();
        let o = driftwood(&["check", "scene.toml"], dir.path());
        assert_eq!(o.code, 0, "{}", o.stderr);
    }
}

/// (case, logs, edits, appended text, --set values, strings the message must contain)
type Row = (
    &'static str,
    bool,
    &'static [(&'static str, &'static str)],
    &'static str,
    &'static [&'static str],
    &'static [&'static str],
);

const ROWS: &[Row] = &[
    // Values that, unchecked, panic (capacity overflow, index out of bounds, string slicing).
    ("log length 1e308", true, &[("length_m = 2.0", "length_m = 1e308")], "", &[], &["`driftwood.classes[0].length_m`"]),
    ("spacing 1e-300", true, &[("diameter_m = 0.2", "diameter_m = 0.2\nspacing_m = 1e-300")], "", &[], &["`driftwood.classes[0].spacing_m`"]),
    ("root wad radius 1e308", true, &[], "\n[driftwood.classes.root_wad]\nradius_m = 1e308\n", &[], &["`driftwood.classes[0].root_wad.radius_m`"]),
    ("count 9e18", true, &[("count = 2", "count = 9000000000000000000")], "", &[], &["`driftwood.supply[0].count`"]),
    ("rate supply until inf", true, &[("count = 2", "rate_per_s = 1.0\nuntil_s = inf")], "", &[], &["`driftwood.supply[0].until_s`"]),
    ("rate 1e300", true, &[("count = 2", "rate_per_s = 1e300\nuntil_s = 1.0")], "", &[], &["`driftwood.supply[0].rate_per_s`"]),
    ("cells along 2^63-1", false, &[("cells_along = 20", "cells_along = 9223372036854775807")], "", &[], &["`grid.cells_along`"]),
    ("channel 1e15 m long", false, &[("length_m = 200.0", "length_m = 1e15")], "", &[], &["`grid.length_m`"]),
    ("channel 1e-300 m long", false, &[("length_m = 200.0", "length_m = 1e-300")], "", &[], &["`grid.length_m` = 1e-300", "a channel longer than 0.0001 m"]),
    ("--set piers[=1", false, &[], "", &["piers[=1"], &["piers["]),
    ("--set a[é=1", false, &[], "", &["a[é=1"], &["a[é"]),
    // Values that, unchecked, abort on memory.
    ("1e9 cells along", false, &[("cells_along = 20", "cells_along = 1000000000")], "", &[], &["`grid.cells_along`"]),
    ("1e9 cells across", false, &[("cells_across = 4", "cells_across = 1000000000")], "", &[], &["`grid.cells_across`"]),
    ("100k x 100k cells", false, &[("cells_along = 20", "cells_along = 100000"), ("cells_across = 4", "cells_across = 100000")], "", &[], &["`grid.cells_along`"]),
    ("count 1e9", true, &[("count = 2", "count = 1000000000")], "", &[], &["`driftwood.supply[0].count`"]),
    ("log 1e9 m long", true, &[("length_m = 2.0", "length_m = 1e9")], "", &[], &["`driftwood.classes[0].length_m`"]),
    ("branch 1e308 m long", true, &[], "\n[[driftwood.classes.branches]]\nposition = 0.5\nangle_deg = 30.0\nlength_m = 1e308\n", &[], &["`driftwood.classes[0].branches[0].length_m`"]),
    ("root wad radius 1e5", true, &[], "\n[driftwood.classes.root_wad]\nradius_m = 1e5\n", &[], &["`driftwood.classes[0].root_wad.radius_m`"]),
    ("pier 1e308 wide", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 0.0\nwidth_m = 1e308\n", &[], &["`piers[0].width_m`"]),
    ("tree density 1e40", false, &[], "\n[[trees]]\ns_from_m = 50.0\ns_to_m = 80.0\nn_from_m = 2.0\nn_to_m = 8.0\nstem_diameter_m = 0.3\ndensity_per_m2 = 1e40\n", &[], &["`trees[0].density_per_m2`"]),
    // Values that, unchecked, hang.
    ("bed slope 1e15", false, &[("slope = 0.01", "slope = 1e15")], "", &[], &["`bed.slope`"]),
    ("bends 1e9", false, &[("kind = \"straight\"\nlength_m = 200.0", "kind = \"meander\"\nbends = 1000000000")], "", &[], &["`grid.bends`"]),
    ("output interval 1e-300", false, &[("interval_s = 1.0", "interval_s = 1e-300")], "", &[], &["`output.interval_s`"]),
    ("checkpoint interval -1 min", false, &[("interval_s = 1.0", "interval_s = 1.0\ncheckpoint_interval_min = -1.0")], "", &[], &["`output.checkpoint_interval_min` = -1", "(0: a checkpoint after every flow step)"]),
    ("stiffness 1e308", true, &[], "\n[dem]\nnormal_stiffness_n_per_m = 1e308\n", &[], &["`dem.normal_stiffness_n_per_m`"]),
    ("stiffness 1e12 gives too many sub-steps", true, &[("end_s = 2.0", "end_s = 100000.0")], "\n[dem]\nnormal_stiffness_n_per_m = 1e12\n", &[], &["`dem.normal_stiffness_n_per_m`", "sub-steps"]),
    // Values that, unchecked, end in a numerical failure (exit 3).
    ("supply region outside the channel", true, &[("n_to_m = 5.0", "n_to_m = 50.0")], "", &[], &["`driftwood.supply[0].n_to_m`"]),
    ("supply on dry cells", true, &[("kind = \"depth\"\ndepth_m = 1.0", "kind = \"level\"\nlevel_m = 0.5")], "", &[], &["`driftwood.supply[0].count`", "wet"]),
    ("more logs than fit", true, &[("count = 2", "count = 5000")], "", &[], &["`driftwood.supply[0].count`", "could be placed"]),
    ("1000 m log", true, &[("length_m = 2.0", "length_m = 1000.0")], "", &[], &["`driftwood.classes[0].length_m`"]),
    ("20 m diameter", true, &[("diameter_m = 0.2", "diameter_m = 20.0")], "", &[], &["`driftwood.classes[0].diameter_m`"]),
    ("all-zero hydrograph", false, &[("discharge_m3s = 20.0", "hydrograph = [[0.0, 0.0], [10.0, 0.0]]")], "", &[], &["`boundaries.upstream.hydrograph`"]),
    ("[driftwood] without a supply", false, &[], "\n[driftwood]\n[[driftwood.classes]]\nname = \"log\"\nlength_m = 2.0\ndiameter_m = 0.2\n", &[], &["`driftwood.supply`"]),
    ("discharge 1e308", false, &[("discharge_m3s = 20.0", "discharge_m3s = 1e308")], "", &[], &["`boundaries.upstream.discharge_m3s`"]),
    ("manning 1e308", false, &[("manning_n = 0.04", "manning_n = 1e308")], "", &[], &["`flow.manning_n`"]),
    ("gravity 1e308", false, &[("manning_n = 0.04", "manning_n = 0.04\ngravity_ms2 = 1e308")], "", &[], &["`flow.gravity_ms2`"]),
    // Values that, unchecked, are silently accepted.
    ("pier outside the channel", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 100.0\n", &[], &["`piers[0].n_m`"]),
    ("velocity with 3 elements", false, &[("depth_m = 1.0", "depth_m = 1.0\nvelocity_ms = [1, 2, 3]")], "", &[], &["initial.velocity_ms", "exactly 2"]),
    ("hydrograph row with junk", false, &[("discharge_m3s = 20.0", "hydrograph = [[0, 10], [10, 9, \"junk\"]]")], "", &[], &["boundaries.upstream.hydrograph"]),
    ("hydrograph row with 3 numbers", false, &[("discharge_m3s = 20.0", "hydrograph = [[0, 10], [10, 9, 8]]")], "", &[], &["boundaries.upstream.hydrograph", "row 2"]),
    ("overlapping piers", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 0.0\n[[piers]]\ns_m = 100.5\nn_m = 0.5\n", &[], &["`piers[1].s_m`", "piers[0]"]),
    ("pier wider than the channel", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 0.0\nwidth_m = 25.0\n", &[], &["`piers[0].width_m`"]),
    ("resolved pier narrower than two cells", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 0.0\nmodel = \"resolved\"\n", &[], &["`piers[0].width_m`", "spans 0.20 cells"]),
    ("pier model misspelt", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 0.0\nmodel = \"solid\"\n", &[], &["solid", "`drag`", "`resolved`"]),
    ("round-nosed pier shorter than wide", false, &[], "\n[[piers]]\ns_m = 100.0\nn_m = 0.0\nwidth_m = 2.0\nshape = \"round_nosed\"\n", &[], &["`piers[0].length_m`", "round-nosed"]),
    ("dry depth 1e308", false, &[("manning_n = 0.04", "manning_n = 0.04\ndry_depth_m = 1e308")], "", &[], &["`flow.dry_depth_m`"]),
    (
        "an end time that needs 1e9 flow steps",
        false,
        &[
            ("end_s = 2.0", "end_s = 1e9"),
            ("interval_s = 1.0", "interval_s = 100000.0"),
        ],
        "",
        &[],
        &["`time.end_s`", "flow steps"],
    ),
    // Supplies that give no log.
    (
        "a rate supply without until_s",
        true,
        &[("count = 2", "rate_per_s = 1.0")],
        "",
        &[],
        &["`driftwood.supply[0].until_s`", "missing"],
    ),
    (
        "a count of 0",
        true,
        &[("count = 2", "count = 0")],
        "",
        &[],
        &["`driftwood.supply[0].count`"],
    ),
    // --set: the override is named.
    ("a bad --set value", false, &[], "", &["grid.cells_along=0"], &["`grid.cells_along`", "--set grid.cells_along=0"]),
    ("a --set key not in the schema", false, &[], "", &["grid.colour=1"], &["grid.colour", "--set grid.colour=1"]),
    ("a newline in a --set value", false, &[], "", &["title=\"a\nb\""], &["title"]),
];

#[test]
fn every_listed_bad_input_is_a_scene_error_naming_its_key() {
    let mut failed = vec![];
    for (name, logs, edits, append, sets, names) in ROWS {
        let text = scene(*logs, edits, append);
        let r = std::panic::catch_unwind(|| refused(&text, sets, names));
        match r {
            Ok(msg) => eprintln!("{name}: {msg}"),
            Err(_) => failed.push(*name),
        }
    }
    assert!(failed.is_empty(), "failed rows: {failed:?}");
}

#[test]
fn error_lines_refer_to_the_users_text_with_set_overrides() {
    // An error on a line of the user's text, with overrides that add and change lines above
    // it: the line is the user's.
    let text = scene(false, &[("manning_n = 0.04", "manning_n = -1.0")], "");
    let user_line = text
        .lines()
        .position(|l| l.starts_with("manning_n"))
        .unwrap()
        + 1;
    let msg = refused(
        &text,
        &[
            "grid.distortion=0.0",
            "bed.outlet_elevation_m=0.0",
            "title=\"x\"",
        ],
        &["`flow.manning_n`"],
    );
    assert!(
        msg.contains(&format!("line {user_line}:")),
        "line {user_line} expected: {msg}"
    );
    // A syntax error in the user's text after an override.
    let text = scene(false, &[("end_s = 2.0", "end_s = \"soon\"")], "");
    let user_line = text.lines().position(|l| l.starts_with("end_s")).unwrap() + 1;
    let msg = refused(&text, &["grid.distortion=0.0"], &["time.end_s"]);
    assert!(msg.contains(&format!("line {user_line}:")), "{msg}");
}

fn write_scene(dir: &Path) -> PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(&p, scene(false, &[], "")).unwrap();
    p
}

#[test]
fn output_paths_are_checked_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene_path = write_scene(d);
    let scene_text = std::fs::read(&scene_path).unwrap();
    // -o SCENE.toml must not replace the scene.
    let o = driftwood(&["run", "scene.toml", "-o", "scene.toml", "--quiet"], d);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("would replace the input"), "{}", o.stderr);
    assert_eq!(std::fs::read(&scene_path).unwrap(), scene_text);
    // -o out.csv: the HDF5 file and its CSV would be one file.
    let o = driftwood(&["run", "scene.toml", "-o", "out.csv", "--quiet"], d);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("same file"), "{}", o.stderr);
    assert!(!d.join("out.csv").exists() && !d.join("out.xmf").exists());
    // A CSV path that is a directory: the existing .h5 is left as it was, no .xmf is made.
    std::fs::write(d.join("old.h5"), b"an older run").unwrap();
    std::fs::create_dir(d.join("old.csv")).unwrap();
    let o = driftwood(&["run", "scene.toml", "-o", "old.h5", "--quiet"], d);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("old.csv"), "{}", o.stderr);
    assert_eq!(std::fs::read(d.join("old.h5")).unwrap(), b"an older run");
    assert!(!d.join("old.xmf").exists());
    // A bad scene with an existing output: the output is kept.
    std::fs::remove_dir(d.join("old.csv")).unwrap();
    std::fs::write(
        d.join("bad.toml"),
        scene(false, &[("manning_n = 0.04", "manning_n = -1.0")], ""),
    )
    .unwrap();
    let o = driftwood(&["run", "bad.toml", "-o", "old.h5", "--quiet"], d);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert_eq!(std::fs::read(d.join("old.h5")).unwrap(), b"an older run");
    // And a good run still writes its three files.
    let o = driftwood(&["run", "scene.toml", "-o", "good.h5", "--quiet"], d);
    assert_eq!(o.code, 0, "{}", o.stderr);
    for ext in ["h5", "xmf", "csv"] {
        assert!(d.join(format!("good.{ext}")).is_file(), "{ext}");
    }
}

#[test]
fn node_file_errors_name_the_file_the_node_and_the_quantity() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = "[grid]\nkind = \"file\"\npath = \"nodes.txt\"\n";
    let text = base().replacen(
        "[grid]\nkind = \"straight\"\nlength_m = 200.0\nwidth_m = 20.0\ncells_along = 20\ncells_across = 4\n",
        grid,
        1,
    );
    assert!(text.contains("nodes.txt"));
    std::fs::write(d.join("scene.toml"), &text).unwrap();
    // A header of 100000 × 100000 cells: refused from the header, naming the file.
    std::fs::write(d.join("nodes.txt"), "100000 100000\n0 0 0\n").unwrap();
    let o = driftwood(&["check", "scene.toml"], d);
    assert_eq!(o.code, 2, "{}", o.stderr);
    for s in ["nodes.txt", "line 1", "ni nj"] {
        assert!(o.stderr.contains(s), "{s}: {}", o.stderr);
    }
    // A bad value: the node (i, j) and the quantity.
    let mut nodes = String::from("2 1\n");
    for i in 0..=2 {
        for j in 0..=1 {
            let z = if (i, j) == (1, 1) {
                "nan".to_string()
            } else {
                "0".to_string()
            };
            nodes.push_str(&format!("{} {} {z}\n", 10 * i, 10 * j));
        }
    }
    std::fs::write(d.join("nodes.txt"), nodes).unwrap();
    let o = driftwood(&["check", "scene.toml"], d);
    assert_eq!(o.code, 2, "{}", o.stderr);
    for s in ["nodes.txt", "line 5", "node (i=1, j=1)", "z_b"] {
        assert!(o.stderr.contains(s), "{s}: {}", o.stderr);
    }
}
