//! The public surface of `driftcore`: `pub(crate)` by default. An item of the core is `pub`
//! only when something outside the crate names it (the CLI, the Python bindings, the plots,
//! the tests and the benches) or a public signature carries it (the type of a public field,
//! argument or result, a re-exported item's module). This test reads the core's sources as
//! text and fails when a `pub` item (fn, struct, enum, mod, const, type, trait, static) is
//! named nowhere outside and is not one of [`CARRIED`], the types and modules public only
//! because a public signature or re-export carries them (the compiler's `private_interfaces`
//! lint and E0364/E0365 decided each, by making it `pub(crate)`), and when an entry of
//! [`CARRIED`] is no longer such an item (it became `pub(crate)`, is named outside, or went).
//!
//! A name counts as named outside when the identifier appears anywhere in an outside file,
//! so the test judges distinctive names only (a method called `new` or `run` always passes).
//!
//! A new `pub` item that nothing outside names: make it `pub(crate)`; one the compiler then
//! refuses (a public signature needs it): add it to [`CARRIED`].
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The core's `pub` items that nothing outside names, public because a public signature or
/// a public re-export carries them.
const CARRIED: &[&str] = &[
    "AffluxCase",
    "AffluxResult",
    "BankLines",
    "BedFeatureSection",
    "BedSection",
    "BedSpec",
    "BedSteps",
    "BedSurface",
    "BoundariesSection",
    "BoundaryVolumes",
    "Branch",
    "BranchPosition",
    "BranchSection",
    "CellCount",
    "CellForcing",
    "CflRule",
    "ClusterSection",
    "Clustering",
    "ContactMass",
    "CrossSections",
    "CrossSectionsSection",
    "Curve",
    "DemSection",
    "Diagnostic",
    "Downstream",
    "DownstreamSection",
    "DragModel",
    "DragTerm",
    "DriftwoodSection",
    "EddyViscosity",
    "EddyViscositySection",
    "FaceSide",
    "FittedSpec",
    "FlowParams",
    "FlowSection",
    "FlowState",
    "FlowStep",
    "GeneratedNodes",
    "GridNodes",
    "GridSection",
    "GridSpec",
    "Hydrograph",
    "InflowDepth",
    "InitialSection",
    "LogClassSection",
    "LogInfo",
    "LogLayout",
    "LogSlots",
    "LogState",
    "LogStep",
    "MacDonaldProfile",
    "Metrics",
    "Order",
    "Orientation",
    "OutputPaths",
    "OutputSection",
    "PierModel",
    "PierSection",
    "PierShape",
    "Placement",
    "Planform",
    "PointBarSection",
    "Polyline",
    "Raster",
    "RasterSection",
    "Region",
    "RootWad",
    "RootWadSection",
    "RootWadShape",
    "SampleHint",
    "Simd",
    "SolidCells",
    "SourceWork",
    "StepDamBreak",
    "StepFaces",
    "StepTiming",
    "StokerState",
    "SupplySection",
    "SupplyVelocity",
    "TimeSection",
    "Touch",
    "TrappedRule",
    "Trapping",
    "TreeSection",
    "UpstreamSection",
    "WallSide",
    "WaterForcing",
    "sources",
];

const KINDS: &[&str] = &[
    "fn", "struct", "enum", "mod", "const", "type", "trait", "static",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The texts of the `.rs` files under `dirs` of the workspace (recursively), but `except`;
/// at least `least` of them, or the walk went wrong.
fn rust_texts(dirs: &[&str], except: &Path, least: usize) -> Vec<String> {
    let mut stack: Vec<PathBuf> = dirs.iter().map(|d| root().join(d)).collect();
    let mut texts = vec![];
    while let Some(dir) = stack.pop() {
        for path in std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
        {
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|x| x == "rs") && path != except {
                texts.push(std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    assert!(
        texts.len() >= least,
        "read {} .rs files under {dirs:?}",
        texts.len()
    );
    texts
}

/// The names of the `pub` items declared in `text` (lines `pub KIND NAME`, any indentation).
fn pub_items(text: &str) -> Vec<String> {
    let mut out = vec![];
    for line in text.lines() {
        let Some(rest) = line.trim_start().strip_prefix("pub ") else {
            continue;
        };
        let mut words = rest.split_whitespace();
        let (Some(kind), Some(name)) = (words.next(), words.next()) else {
            continue;
        };
        if KINDS.contains(&kind) {
            let name: String = name
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

/// Every identifier of `text` (runs of alphanumerics and `_`).
fn identifiers(text: &str, out: &mut BTreeSet<String>) {
    for word in text.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
        if !word.is_empty() {
            out.insert(word.to_string());
        }
    }
}

#[test]
fn every_pub_item_of_the_core_is_named_outside_it_or_carried_by_a_public_signature() {
    let this = root().join("tests/public_surface.rs");
    let mut declared = BTreeSet::new();
    for text in rust_texts(&["crates/driftcore/src"], &this, 50) {
        declared.extend(pub_items(&text));
    }
    let outside = [
        "crates/driftcli",
        "crates/driftpy/src",
        "crates/driftplot",
        "crates/driftcore/tests",
        "tests",
        "benches",
    ];
    let mut named = BTreeSet::new();
    for text in rust_texts(&outside, &this, 20) {
        identifiers(&text, &mut named);
    }
    let unnamed: BTreeSet<&String> = declared.iter().filter(|n| !named.contains(*n)).collect();
    let carried: BTreeSet<&str> = CARRIED.iter().copied().collect();
    let new: Vec<&&String> = unnamed
        .iter()
        .filter(|n| !carried.contains(n.as_str()))
        .collect();
    assert!(
        new.is_empty(),
        "pub items of crates/driftcore/src that nothing outside the crate names: {new:?}; \
         make them pub(crate), or, where a public signature needs one, add it to CARRIED in \
         tests/public_surface.rs"
    );
    let stale: Vec<&&str> = carried
        .iter()
        .filter(|n| !unnamed.iter().any(|u| u.as_str() == **n))
        .collect();
    assert!(
        stale.is_empty(),
        "entries of CARRIED in tests/public_surface.rs that are no longer pub items named \
         nowhere outside the core (now pub(crate), named outside, or gone): {stale:?}"
    );
}

#[test]
fn the_reader_finds_pub_items_and_skips_restricted_ones() {
    let text =
        "pub fn a() {}\n    pub(crate) fn b() {}\npub struct C<T>;\npub use d::E;\n  pub mod f;\n";
    assert_eq!(pub_items(text), vec!["a", "C", "f"]);
    let mut ids = BTreeSet::new();
    identifiers("x::y(z_1)", &mut ids);
    assert_eq!(ids.into_iter().collect::<Vec<_>>(), vec!["x", "y", "z_1"]);
}
