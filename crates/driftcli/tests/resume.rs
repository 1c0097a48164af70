//! `driftwood run --resume`: a run killed at random moments (and killed again while it
//! resumes) and then resumed writes bitwise the same datasets, CSV and sidecar as the run
//! that was never stopped; a run extends its end time; a torn checkpoint falls back to the
//! one before it; bad use is exit 2 with the file named and left as it was.
use ::hdf5 as h5;
use h5::types::{TypeDescriptor, VarLenUnicode};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/tests/resume_small.toml")
}

fn driftwood(out: &Path, extra: &[&str]) -> Command {
    let mut c = loud(out, extra);
    c.arg("-q");
    c
}

/// With the progress lines on stderr.
fn loud(out: &Path, extra: &[&str]) -> Command {
    let mut c = common::driftwood();
    c.arg("run").arg(scene()).arg("-o").arg(out).args(extra);
    c
}

fn run(out: &Path, extra: &[&str]) -> Output {
    output(&mut driftwood(out, extra))
}

/// HDF5 opens files without close-on-exec, so a child forked while this process holds an
/// HDF5 file open inherits the descriptor, and with it the file's lock (`flock`): a run told
/// to write that file later says it "is open in another program" for as long as the child
/// lives. The tests run in threads of one process, so children are started holding this lock
/// for writing and files are opened holding it for reading ([`h5_open`]).
static FORK: std::sync::RwLock<()> = std::sync::RwLock::new(());

/// Starts `cmd` (no stdin, stdout and stderr captured) with no HDF5 file of this process
/// open, and waits for it.
fn output(cmd: &mut Command) -> Output {
    spawn(cmd.stdout(Stdio::piped()).stderr(Stdio::piped()))
        .wait_with_output()
        .unwrap()
}

fn spawn(cmd: &mut Command) -> std::process::Child {
    let _no_file_open = FORK.write().unwrap_or_else(|e| e.into_inner());
    cmd.stdin(Stdio::null()).spawn().unwrap()
}

/// Runs `f` on the HDF5 file at `path` (read-only, or read-write with `rw`), closed again
/// before any child can be started.
fn h5_open<T>(path: &Path, rw: bool, f: impl FnOnce(&h5::File) -> T) -> T {
    let _no_fork = FORK.read().unwrap_or_else(|e| e.into_inner());
    let file = if rw {
        h5::File::open_rw(path)
    } else {
        h5::File::open(path)
    }
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let r = f(&file);
    file.close().unwrap();
    r
}

/// Every dataset of the file but those of `/checkpoint`, as (shape, bytes): f64 by their bit
/// patterns, strings joined with NUL; and the root attributes but `run_summary` (it holds
/// wall times).
fn contents(path: &Path) -> BTreeMap<String, (Vec<usize>, Vec<u8>)> {
    fn walk(g: &h5::Group, at: &str, out: &mut BTreeMap<String, (Vec<usize>, Vec<u8>)>) {
        for name in g.member_names().unwrap() {
            let full = format!("{at}/{name}");
            if full == "/checkpoint" {
                continue;
            }
            if let Ok(sub) = g.group(&name) {
                walk(&sub, &full, out);
                continue;
            }
            let ds = g.dataset(&name).unwrap();
            let bytes: Vec<u8> = match ds.dtype().unwrap().to_descriptor().unwrap() {
                TypeDescriptor::Float(_) => ds
                    .read_raw::<f64>()
                    .unwrap()
                    .iter()
                    .flat_map(|v| v.to_bits().to_le_bytes())
                    .collect(),
                TypeDescriptor::Unsigned(h5::types::IntSize::U1) => ds.read_raw::<u8>().unwrap(),
                TypeDescriptor::Unsigned(_) | TypeDescriptor::Integer(_) => ds
                    .read_raw::<u64>()
                    .unwrap()
                    .iter()
                    .flat_map(|v| v.to_le_bytes())
                    .collect(),
                TypeDescriptor::VarLenUnicode => ds
                    .read_raw::<VarLenUnicode>()
                    .unwrap()
                    .iter()
                    .flat_map(|s| s.as_str().bytes().chain([0]))
                    .collect(),
                other => panic!("{full}: a dataset of type {other:?} the test does not read"),
            };
            out.insert(full, (ds.shape(), bytes));
        }
    }
    h5_open(path, false, |f| {
        let mut out = BTreeMap::new();
        walk(f, "", &mut out);
        for name in f.attr_names().unwrap() {
            if name == "run_summary" {
                continue;
            }
            let a = f.attr(&name).unwrap();
            let text = match a.read_scalar::<VarLenUnicode>() {
                Ok(s) => s.as_str().to_string(),
                Err(_) => a.read_scalar::<u32>().unwrap().to_string(),
            };
            out.insert(format!("@{name}"), (vec![], text.into_bytes()));
        }
        out
    })
}

/// The file, its CSV and its sidecar against the reference run's, naming what differs.
fn assert_same_run(reference: &Path, other: &Path, what: &str) {
    let (a, b) = (contents(reference), contents(other));
    let names: Vec<&String> = a.keys().chain(b.keys()).collect();
    let differ: Vec<&&String> = names.iter().filter(|k| a.get(**k) != b.get(**k)).collect();
    assert!(differ.is_empty(), "{what}: {differ:?} differ");
    assert!(a.len() > 40, "{what}: only {} datasets", a.len());
    let text = |p: &Path, ext: &str| {
        std::fs::read_to_string(p.with_extension(ext))
            .unwrap()
            .replace(p.file_name().unwrap().to_str().unwrap(), "RUN.h5")
    };
    for ext in ["csv", "xmf"] {
        assert_eq!(
            text(reference, ext),
            text(other, ext),
            "{what}: the .{ext} differs"
        );
    }
}

/// xorshift, for the kill moments (seeded: the same moments every time the test runs).
fn uniform(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Starts `cmd` and kills it (SIGKILL) after `after`, unless it finished first.
fn kill_after(cmd: &mut Command, after: Duration) {
    let mut child = spawn(cmd.stdout(Stdio::null()).stderr(Stdio::null()));
    let started = Instant::now();
    while started.elapsed() < after {
        if child.try_wait().unwrap().is_some() {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill();
    child.wait().unwrap();
}

/// What `--resume` says of a run killed before its first checkpoint was complete.
const NO_CHECKPOINT_YET: [&str; 5] = [
    "does not exist",
    "not an HDF5 file",
    "not a driftwood output",
    "has no /checkpoint",
    "no complete checkpoint",
];

#[test]
fn a_killed_run_resumed_writes_the_same_file_as_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.h5");
    let started = Instant::now();
    let r = run(&reference, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let full_wall = started.elapsed().as_secs_f64();

    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let (mut resumed, mut too_early, mut killed_twice) = (0, 0, 0);
    let kills = 8;
    for k in 0..kills {
        let out = dir.path().join(format!("killed_{k}.h5"));
        let at = Duration::from_secs_f64(full_wall * (0.1 + 0.9 * uniform(&mut seed)));
        kill_after(&mut driftwood(&out, &[]), at);
        if k % 2 == 1 && out.exists() {
            // kill the resumed run too, then resume the resumption
            let at = Duration::from_secs_f64(full_wall * 0.6 * uniform(&mut seed));
            kill_after(&mut driftwood(&out, &["--resume"]), at);
            killed_twice += 1;
        }
        let before = std::fs::read(&out).ok();
        let r = run(&out, &["--resume"]);
        let stderr = String::from_utf8_lossy(&r.stderr);
        if r.status.success() {
            assert_same_run(&reference, &out, &format!("kill {k} at {at:?}"));
            resumed += 1;
        } else {
            // killed before its first checkpoint was complete: a clear error, file as it was
            assert_eq!(r.status.code(), Some(2), "kill {k}: {stderr}");
            assert!(
                NO_CHECKPOINT_YET.iter().any(|m| stderr.contains(m)),
                "kill {k}: {stderr}"
            );
            assert_eq!(
                std::fs::read(&out).ok(),
                before,
                "kill {k}: the file changed"
            );
            too_early += 1;
        }
    }
    eprintln!("{kills} kills: {resumed} resumed, {too_early} before the first checkpoint, {killed_twice} resumptions killed too");
    assert!(
        resumed >= kills / 2,
        "{resumed} of {kills} killed runs had a checkpoint to resume from"
    );

    // A finished run resumed: nothing to do, the same file.
    let r = run(&reference, &["--resume"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let again = dir.path().join("again.h5");
    std::fs::copy(&reference, &again).unwrap();
    std::fs::copy(reference.with_extension("csv"), again.with_extension("csv")).unwrap();
    std::fs::copy(reference.with_extension("xmf"), again.with_extension("xmf")).unwrap();
    let r = run(&again, &["--resume"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_same_run(&reference, &again, "a finished run resumed");
}

/// Writes bytes into a dataset of an existing file.
fn poke(path: &Path, f: impl FnOnce(&h5::File)) {
    h5_open(path, true, f)
}

#[test]
fn a_run_extends_its_end_time_and_a_torn_checkpoint_falls_back_to_the_one_before() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.h5");
    assert!(run(&reference, &[]).status.success());

    // 6 s, a time the output is saved at, then on to the scene's 12 s
    let short = dir.path().join("short.h5");
    assert!(run(&short, &["--set", "time.end_s=6.0"]).status.success());
    let t = h5_open(&short, false, |f| {
        f.dataset("flow/time").unwrap().read_raw::<f64>().unwrap()
    });
    assert_eq!(t.last(), Some(&6.0));
    let r = run(&short, &["--resume", "--set", "time.end_s=12.0"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_same_run(&reference, &short, "6 s extended to 12 s");

    // The newest slot torn (a byte of its payload changed): the older slot is taken and the
    // run is the same. With checkpoints 10 min apart, the run's two are t = 0 (when the output
    // was opened) and its end.
    let sparse = ["--set", "output.checkpoint_interval_min=10.0"];
    let made = dir.path().join("made.h5");
    assert!(run(&made, &sparse).status.success());
    let torn = dir.path().join("torn.h5");
    for ext in ["h5", "csv", "xmf"] {
        std::fs::copy(made.with_extension(ext), torn.with_extension(ext)).unwrap();
    }
    poke(&torn, |f| {
        let slots: Vec<(u64, h5::Dataset)> = ["slot_0", "slot_1"]
            .iter()
            .map(|n| {
                let ds = f.dataset(&format!("checkpoint/{n}")).unwrap();
                let b = ds.read_raw::<u8>().unwrap();
                (u64::from_le_bytes(b[8..16].try_into().unwrap()), ds)
            })
            .collect();
        let newest = &slots.iter().max_by_key(|s| s.0).unwrap().1;
        let mut b = newest.read_raw::<u8>().unwrap();
        let k = b.len() / 2;
        b[k] ^= 0x40;
        newest.write_raw(&b).unwrap();
    });
    let mut args = vec!["--resume"];
    args.extend(sparse);
    let r = output(&mut loud(&torn, &args));
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    let at: f64 = stderr
        .split("at t = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no resume time in {stderr}"));
    assert_eq!(at, 0.0, "resumed at {at} s");
    assert_same_run(&made, &torn, "the newest checkpoint torn");
}

#[test]
fn bad_use_of_resume_is_exit_2_naming_the_file_and_leaves_it_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.h5");
    assert!(run(&good, &["--set", "time.end_s=4.0"]).status.success());

    let check = |out: &Path, extra: &[&str], expect: &[&str]| {
        let before = std::fs::read(out).ok();
        let r = run(out, extra);
        let stderr = String::from_utf8_lossy(&r.stderr).to_string();
        assert_eq!(r.status.code(), Some(2), "{extra:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        for e in expect {
            assert!(stderr.contains(e), "{extra:?}: expected {e:?} in {stderr}");
        }
        assert_eq!(
            std::fs::read(out).ok(),
            before,
            "{extra:?}: the file changed"
        );
        stderr
    };
    let missing = dir.path().join("missing.h5");
    check(&missing, &["--resume"], &["missing.h5", "does not exist"]);
    assert!(!missing.exists() && !missing.with_extension("csv").exists());

    let text = dir.path().join("text.h5");
    std::fs::write(&text, b"precious").unwrap();
    check(&text, &["--resume"], &["text.h5", "not an HDF5 file"]);

    let other = dir.path().join("other.h5");
    {
        let _no_fork = FORK.read().unwrap_or_else(|e| e.into_inner());
        let f = h5::File::create(&other).unwrap();
        f.new_dataset_builder()
            .with_data(&[1.0f64, 2.0][..])
            .create("x")
            .unwrap();
        f.close().unwrap();
    }
    check(
        &other,
        &["--resume"],
        &["other.h5", "not a driftwood output"],
    );

    let older = dir.path().join("older.h5");
    std::fs::copy(&good, &older).unwrap();
    poke(&older, |f| {
        f.attr("layout_version")
            .unwrap()
            .write_scalar(&0u32)
            .unwrap()
    });
    check(&older, &["--resume"], &["older.h5", "layout 0"]);

    let without = dir.path().join("without.h5");
    std::fs::copy(&good, &without).unwrap();
    poke(&without, |f| f.unlink("checkpoint").unwrap());
    check(
        &without,
        &["--resume"],
        &["without.h5", "has no /checkpoint"],
    );

    // the scene it was made with, but for one key
    let m = check(
        &good,
        &["--resume", "--set", "grid.cells_along=41"],
        &["`grid.cells_along` = 41", "40", "good.h5"],
    );
    assert!(m.contains("only time.end_s"), "{m}");
    check(
        &good,
        &["--resume", "--set", "driftwood.supply[1].rate_per_s=2.0"],
        &["`driftwood.supply[1].rate_per_s` = 2.0"],
    );
    // an end time before the checkpoint
    check(
        &good,
        &["--resume", "--set", "time.end_s=2.0"],
        &["`time.end_s` = 2", "at or after 4 s"],
    );
    // the good file still resumes
    let r = run(&good, &["--resume", "--set", "time.end_s=4.0"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
}
