//! Scene text through parse, validation and build (no run), under a 256 MB budget for the
//! scene's memory estimate: Ok or a scene error, never a panic, a numerical failure at build
//! time, or an allocation beyond the estimate.
#![no_main]
use driftcore::scene::build::build_model;
use driftcore::scene::limits::with_memory_budget;
use driftcore::{Error, Scene};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let result = with_memory_budget(256e6, || {
        let scene = Scene::from_toml(text, "fuzz.toml", Path::new("."))?;
        build_model(&scene).map(drop)
    });
    if let Err(e) = result {
        assert!(!e.to_string().contains('\n'));
        assert!(
            matches!(
                e,
                Error::SceneSyntax { .. }
                    | Error::SceneValue { .. }
                    | Error::Grid { .. }
                    | Error::Io { .. }
            ),
            "not a scene error: {e}"
        );
    }
});
