//! Scene text (and an override split from its first line) through the parser: any input
//! gives Ok or an error, never a panic, and every message is one line.
#![no_main]
use driftcore::Scene;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // A first line `KEY=VALUE` is also applied as an override (the --set path).
    let (first, rest) = text.split_once('\n').unwrap_or((text, ""));
    match Scene::from_toml(rest, "fuzz.toml", Path::new(".")) {
        Ok(scene) => {
            if let Some((k, v)) = first.split_once('=') {
                if let Err(e) = scene.with_override(k, v) {
                    assert!(!e.to_string().contains('\n'));
                }
            }
        }
        Err(e) => assert!(!e.to_string().contains('\n')),
    }
});
