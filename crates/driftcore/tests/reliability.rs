//! Bad input never panics, hangs or allocates without bound (issue 16, item 2): a
//! deterministic mutation fuzzer over the shipped scenes in `scenes/`, run by the normal test
//! suite with a fixed seed, plus the reproducers it found, kept as regression tests.
//!
//! Each mutated scene goes through parse, validation and build (`build_model`, no run) on a
//! thread of its own, under a 64 MB memory budget for the scene's estimate
//! (`scene::limits::with_memory_budget`), and must give `Ok` or a scene error (syntax, value,
//! grid, a missing file): no panic (`catch_unwind`), no hang (a deadline per case), no
//! numerical or driftwood failure at build time, and a one-line message with no "line 0".
//!
//! `DRIFTWOOD_FUZZ_CASES=N` runs N cases instead of the default 1500 (5 to 10 s on two
//! cores); `DRIFTWOOD_FUZZ_SEED=S` changes the seed.
use driftcore::scene::build::build_model;
use driftcore::scene::limits::with_memory_budget;
use driftcore::{Error, Scene};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// Memory budget of one fuzz case [bytes].
const BUDGET: f64 = 64e6;
/// A case that has not finished after this long is a hang.
const DEADLINE: Duration = Duration::from_secs(60);

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

fn shipped_scenes() -> Vec<(PathBuf, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "toml") {
                out.push(p);
            }
        }
    }
    let mut paths = vec![];
    walk(&scenes_dir(), &mut paths);
    assert!(paths.len() >= 10, "the shipped scenes: {paths:?}");
    paths
        .into_iter()
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect()
}

/// splitmix64: a small seeded generator, so that the cases are the same on every machine.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// Values that broke the scene reader before (issue 16) or sit at the edges of a type.
const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "1",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "9000000000000000000",
    "9223372036854775807",
    "1e9",
    "1000000000",
    "1e15",
    "100000",
    "\"junk\"",
    "\"\"",
    "[]",
    "[1, 2, 3]",
    "[10, 9, \"junk\"]",
    "[[0, 0]]",
    "true",
    "{ a = 1 }",
];

/// Every `key = value` leaf of a TOML document as a dotted path with indices.
fn leaves(doc: &toml::Value, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    match doc {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(v, &p, out);
            }
        }
        toml::Value::Array(a) if a.iter().all(|v| v.is_table()) && !a.is_empty() => {
            for (i, v) in a.iter().enumerate() {
                leaves(v, &format!("{prefix}[{i}]"), out);
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

/// One mutated case: scene text plus overrides (key, value) applied through `with_override`.
#[derive(Clone, Debug)]
struct Case {
    origin: String,
    text: String,
    overrides: Vec<(String, String)>,
}

fn mutate(rng: &mut Rng, path: &Path, text: &str) -> Case {
    let origin = path
        .strip_prefix(scenes_dir())
        .unwrap_or(path)
        .display()
        .to_string();
    let doc: toml::Value = toml::from_str(text).unwrap();
    let mut keys = vec![];
    leaves(&doc, "", &mut keys);
    let mut case = Case {
        origin,
        text: text.to_string(),
        overrides: vec![],
    };
    // Mostly one mutation, so that most cases get past the parser into the builders.
    let n_mutations = [1, 1, 1, 2, 3][rng.below(5)];
    for _ in 0..n_mutations {
        let (key, old) = rng.pick(&keys).clone();
        match rng.below(12) {
            // An extreme value for an existing key.
            0..=4 => case.overrides.push((key, rng.pick(EXTREMES).to_string())),
            // The value scaled by a large or small factor, or negated.
            5..=8 => {
                let v = match old {
                    toml::Value::Float(f) => f,
                    toml::Value::Integer(i) => i as f64,
                    _ => 1.0,
                };
                let f = *rng.pick(&[1e6, 1e-6, -1.0, 1e3, 1e-3, 1e12, 2.0]);
                let scaled = v * f;
                let text = match old {
                    toml::Value::Integer(_) if scaled.abs() < 9e18 && f >= 1.0 => {
                        format!("{}", scaled as i64)
                    }
                    _ => format!("{scaled:e}"),
                };
                case.overrides.push((key, text));
            }
            // A key that is not in the schema, or a malformed key.
            9 => {
                let k = rng
                    .pick(&[
                        "grid.no_such_key",
                        "piers[=1",
                        "a[é",
                        "piers[99].s_m",
                        "driftwood.classes[0].branches[5].length_m",
                        "boundaries.upstream.hydrograph[7]",
                        "grid..width_m",
                        "[grid]",
                        "time.end_s.x",
                    ])
                    .to_string();
                case.overrides.push((k, rng.pick(EXTREMES).to_string()));
            }
            // A text edit: a line removed, duplicated, or a character inserted.
            _ => {
                let lines: Vec<&str> = case.text.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let at = rng.below(lines.len());
                let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                match rng.below(4) {
                    0 => {
                        out.remove(at);
                    }
                    1 => out.insert(at, lines[at].to_string()),
                    2 => {
                        let c = *rng.pick(&["[", "=", "\"", "é", "]", "\u{0}", "#", "."]);
                        let l = &mut out[at];
                        let cut = (0..=l.len())
                            .filter(|&b| l.is_char_boundary(b))
                            .nth(rng.below(l.chars().count() + 1))
                            .unwrap_or(0);
                        l.insert_str(cut, c);
                    }
                    _ => out.insert(at, format!("{} = {}", "extra_key", rng.pick(EXTREMES))),
                }
                case.text = out.join("\n");
            }
        }
    }
    case
}

/// What a case gave: Ok, or the error's class and message.
fn outcome(case: &Case, base_dir: &Path) -> std::result::Result<(), Error> {
    with_memory_budget(BUDGET, || {
        let mut scene = Scene::from_toml(&case.text, &case.origin, base_dir)?;
        for (k, v) in &case.overrides {
            scene = scene.with_override(k, v)?;
        }
        build_model(&scene).map(drop)
    })
}

/// Runs one case on its own thread with a deadline: Ok(None) built, Ok(Some(class)) a scene
/// error of that class; Err says what went wrong and gives the case.
fn run_case(case: &Case, base_dir: &Path) -> std::result::Result<Option<&'static str>, String> {
    let (tx, rx) = mpsc::channel();
    let c = case.clone();
    let dir = base_dir.to_path_buf();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| outcome(&c, &dir)));
        let _ = tx.send(r);
    });
    let r = match rx.recv_timeout(DEADLINE) {
        Ok(r) => r,
        Err(_) => return Err(format!("no answer after {DEADLINE:?} (a hang): {case:?}")),
    };
    let r = r.map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        format!("panic `{msg}`: {case:?}")
    })?;
    match r {
        Ok(()) => Ok(None),
        Err(e) => {
            let msg = e.to_string();
            if msg.contains('\n') || msg.contains("line 0") || msg.trim().is_empty() {
                return Err(format!("a bad message {msg:?}: {case:?}"));
            }
            match e {
                Error::SceneSyntax { .. } => Ok(Some("syntax")),
                Error::SceneValue { .. } => Ok(Some("value")),
                Error::Grid { .. } => Ok(Some("grid")),
                Error::Io { .. } => Ok(Some("io")),
                other => Err(format!("not a scene error: {other}: {case:?}")),
            }
        }
    }
}

#[test]
fn mutated_shipped_scenes_give_ok_or_a_scene_error() {
    let cases: usize = std::env::var("DRIFTWOOD_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500);
    let seed: u64 = std::env::var("DRIFTWOOD_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(16);
    let scenes = shipped_scenes();
    let mut rng = Rng(seed);
    let mut failures = vec![];
    let (mut ok, mut refused) = (0, std::collections::BTreeMap::<&str, usize>::new());
    for _ in 0..cases {
        let (path, text) = rng.pick(&scenes);
        let case = mutate(&mut rng, path, text);
        let base = path.parent().unwrap();
        match run_case(&case, base) {
            Ok(None) => ok += 1,
            Ok(Some(class)) => *refused.entry(class).or_default() += 1,
            Err(f) => failures.push(f),
        }
        if failures.len() >= 5 {
            break;
        }
    }
    eprintln!("fuzz: {cases} cases, {ok} built, refused: {refused:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The mutations must reach both outcomes, and value errors of the builders, or the
    // fuzzer tests little.
    assert!(
        ok > 0 && refused.get("value").copied().unwrap_or(0) > 0,
        "ok {ok}, refused {refused:?}"
    );
}

/// The shipped scenes themselves build.
#[test]
fn every_shipped_scene_builds() {
    for (path, text) in shipped_scenes() {
        let scene = Scene::from_toml(&text, &path.display().to_string(), path.parent().unwrap())
            .unwrap_or_else(|e| panic!("{e}"));
        build_model(&scene).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

/// Cases the fuzzer found, kept as regression tests: (scene, overrides, what broke).
const REPRODUCERS: &[(&str, &[(&str, &str)], &str)] = &[
    (
        "paper/meander_piers.toml",
        &[
            ("grid.wavelength_m", "5e5"),
            ("initial.spinup_tolerance_ms", "1000000000"),
        ],
        // Cells 3.6 km long against 0.2 m logs: the DEM's bank grid took minutes (a hang).
        "bank segments",
    ),
    (
        "reach/reach.toml",
        &[("grid.cluster_along.cell_m", "1e-300")],
        // ~1e303 samples of the stretching integral (a hang).
        "grid.cluster_along.cell_m",
    ),
    (
        "reach/reach.toml",
        &[("grid.smoothing_iterations", "2000000000")],
        "grid.smoothing_iterations",
    ),
];

#[test]
fn fuzz_reproducers_are_scene_errors() {
    for (rel, overrides, expect) in REPRODUCERS {
        let path = scenes_dir().join(rel);
        let case = Case {
            origin: rel.to_string(),
            text: std::fs::read_to_string(&path).unwrap(),
            overrides: overrides
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        };
        match run_case(&case, path.parent().unwrap()) {
            Ok(Some(_)) => {
                let e = outcome(&case, path.parent().unwrap()).unwrap_err();
                assert!(e.to_string().contains(expect), "{rel}: {e}");
            }
            Ok(None) => panic!("{rel} {overrides:?}: built, expected a scene error"),
            Err(f) => panic!("{f}"),
        }
    }
}
