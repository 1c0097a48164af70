//! `driftwood plot` end to end: a tiny run with logs and a pier, then each figure; bad
//! input gives exit code 2 and one line naming the file or option, and never replaces an
//! existing figure.
use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

mod common;

/// 100 m × 20 m, 20 × 4 cells, a pier, two logs, 4 s saved every second, and the same
/// run without logs for the backwater (`centreline_level_reference`).
fn scene_text() -> String {
    format!(
        "\ntitle = \"plot test channel\"\n{}backwater_reference = true\n{PIER_AND_LOGS}",
        common::channel(100.0, 4.0)
    )
}

const PIER_AND_LOGS: &str = r#"
[[piers]]
s_m = 70.0
n_m = 0.0
width_m = 2.0
length_m = 3.0

[driftwood]
seed = 3

[[driftwood.classes]]
name = "stem"
length_m = 4.0
diameter_m = 0.2
density_ratio = 0.7

[[driftwood.supply]]
class = "stem"
count = 2
s_from_m = 10.0
s_to_m = 30.0
n_from_m = -5.0
n_to_m = 5.0
"#;

/// The run file, made once for all tests (kept in a directory that lives for the process).
fn run_file() -> &'static Path {
    static RUN: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, path) = RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let scene = dir.path().join("scene.toml");
        std::fs::write(&scene, scene_text()).unwrap();
        let out = dir.path().join("run.h5");
        let o = driftwood(&[
            "run".as_ref(),
            scene.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "-q".as_ref(),
        ]);
        assert!(
            o.status.success(),
            "run failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        (dir, out)
    });
    path
}

/// The run file (as text), a fresh temporary directory and the figure path `name` in it.
fn figure(name: &str) -> (&'static str, tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let fig = dir.path().join(name);
    (run_file().to_str().unwrap(), dir, fig)
}

fn driftwood<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    common::driftwood().args(args).output().unwrap()
}

fn plot(args: &[&str]) -> Output {
    common::driftwood().arg("plot").args(args).output().unwrap()
}

/// `driftwood plot` with `args` and `-o figure`, which must succeed; its stdout.
fn plotted(figure: &Path, args: &[&str]) -> String {
    let mut args = args.to_vec();
    args.extend(["-o", figure.to_str().unwrap()]);
    common::success_stdout(&plot(&args))
}

/// (width, height, rgb) of a PNG file.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::fs::File::open(path).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn count(rgb: &[u8], c: (u8, u8, u8)) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| (p[0], p[1], p[2]) == c)
        .count()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 2, one line on stderr containing every `needle`.
fn fails_with(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code; stderr: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e:?}");
    for n in needles {
        assert!(e.contains(n), "{e:?} must contain {n:?}");
    }
}

#[test]
fn plan_view_of_two_times_with_logs_and_pier() {
    let (run, dir, fig) = figure("plan.png");
    let out = plotted(&fig, &["plan", run, "--time", "1.2", "--time", "4"]);
    assert!(
        out.contains("--time 1.2 s: saved step 1 at t = 1 s, 2 logs in the channel"),
        "{out}"
    );
    assert!(
        out.contains("--time 4 s: saved step 4 at t = 4 s, 2 logs in the channel"),
        "{out}"
    );
    let (w, h, rgb) = decode(&fig);
    assert_eq!(w, 1400);
    assert!(h > 300, "two panels and a key: {h}");
    // Both ends of the colour bar are drawn (checked below), and the pier.
    // The pier: 3 m × 2 m at about 11.7 px/m in each of the two panels, plus its key swatch
    // (about 460 px).
    let pier = count(&rgb, driftplot::plan::PIER_COLOUR);
    assert!(pier > 1500, "pier drawn in both panels: {pier} px");
    let [lo, hi] = driftplot::Colormap::default().extremes();
    assert!(count(&rgb, lo) >= 20 && count(&rgb, hi) >= 20);

    let speed = dir.path().join("speed.png");
    plotted(&speed, &["plan", run, "--field", "speed", "--width", "900"]);
    assert_eq!(decode(&speed).0, 900);
}

#[test]
fn accumulation_and_profile_figures() {
    let (run, dir, fig) = figure("acc.png");
    plotted(
        &fig,
        &["accumulation", run, run, "--label", "A", "--label", "B"],
    );
    assert_eq!(decode(&fig).0, 1000);
    // Any diagnostic series by name.
    plotted(
        &fig,
        &["accumulation", run, "--diagnostic", "logs_floating"],
    );

    let prof = dir.path().join("profile.png");
    let out = plotted(&prof, &["profile", run, "--bed"]);
    assert!(out.contains("with and without driftwood"), "{out}");
    let (w, h, rgb) = decode(&prof);
    assert_eq!((w, h), (1000, 650));
    assert!(count(&rgb, (120, 80, 40)) > 100, "bed line drawn");

    let out = plotted(&prof, &["profile", run, "--rise"]);
    assert!(out.contains("largest rise"), "{out}");
    assert_eq!(decode(&prof).0, 1000);
}

#[test]
fn bad_inputs_exit_2_and_name_the_problem() {
    let (run, dir, fig) = figure("fig.png");
    let fig_s = fig.to_str().unwrap();
    let missing = dir.path().join("absent.h5");
    let missing_s = missing.to_str().unwrap();

    fails_with(
        &plot(&["plan", missing_s, "-o", fig_s]),
        &["absent.h5", "cannot read"],
    );
    fails_with(
        &plot(&["profile", run, missing_s, "-o", fig_s]),
        &["absent.h5"],
    );
    fails_with(
        &plot(&["plan", run, "--time", "99", "-o", fig_s]),
        &["--time", "99", "0 to 4 s", "run.h5"],
    );
    fails_with(
        &plot(&["plan", run, "--time", "nan", "-o", fig_s]),
        &["--time"],
    );
    fails_with(
        &plot(&["plan", run, "--time", "-3", "-o", fig_s]),
        &["--time", "-3", "0 to 4 s"],
    );
    fails_with(
        &plot(&["accumulation", run, "--diagnostic", "nothing", "-o", fig_s]),
        &["/diagnostics/nothing", "accumulation_rate", "run.h5"],
    );
    fails_with(
        &plot(&["accumulation", run, run, "--label", "only one", "-o", fig_s]),
        &["--label", "one --label per run file (2 files)"],
    );
    fails_with(
        &plot(&["plan", run, "-o", "fig.jpg"]),
        &["--output", "fig.jpg", ".png"],
    );
    fails_with(
        &plot(&["plan", run, "--min", "1", "-o", fig_s]),
        &["--min/--max"],
    );
    // Not an HDF5 file.
    let text = dir.path().join("notes.h5");
    std::fs::write(&text, "hello").unwrap();
    fails_with(
        &plot(&["plan", text.to_str().unwrap(), "-o", fig_s]),
        &["notes.h5", "not an HDF5 file"],
    );
    fails_with(
        &plot(&["plan", run, "--field", "vorticity", "-o", fig_s]),
        &["--field", "vorticity", "depth, speed or level"],
    );
    assert!(!fig.exists(), "no figure from a failed command");
}

#[test]
fn a_failure_keeps_the_existing_figure() {
    let (run, dir, fig) = figure("keep.png");
    std::fs::write(&fig, b"previous figure").unwrap();
    let o = plot(&["plan", run, "--time", "-50", "-o", fig.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&fig).unwrap(), b"previous figure");
    // A successful plot replaces it, and leaves no temporary file behind.
    plotted(&fig, &["plan", run]);
    assert_eq!(decode(&fig).0, 1400);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

/// A scene that reads files beside it (the reach: bank lines and cross-sections) run into
/// another folder: the plan view rebuilds its piers from the scene's own folder, recorded in
/// the output (`scene_dir`), not from the output's.
#[test]
fn plan_view_of_a_run_written_away_from_its_scene_draws_its_piers() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/reach/reach.toml");
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("reach.h5");
    let o = common::driftwood()
        .arg("run")
        .arg(&scene)
        .args([
            "-q",
            "--set",
            "initial.spinup_s=0",
            "--set",
            "time.end_s=1.0",
        ])
        .arg("-o")
        .arg(&run)
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let fig = dir.path().join("plan.png");
    let o = plot(&["plan", run.to_str().unwrap(), "-o", fig.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("not drawn"), "{}", stderr(&o));
    let (_, _, rgb) = decode(&fig);
    let pier = count(&rgb, driftplot::plan::PIER_COLOUR);
    assert!(pier > 100, "the bridge's piers drawn: {pier} px");
}
