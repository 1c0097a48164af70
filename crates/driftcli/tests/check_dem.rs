//! `driftwood check` lists the DEM's savings (local time steps, sleeping islands, kept
//! samples) and whether
//! each is on, as the scene sets them.
use std::process::Command;

fn check(extra: &[&str]) -> String {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/tests/pier_pair_small.toml"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_driftwood"))
        .arg("check")
        .arg(scene)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

#[test]
fn check_lists_the_dem_savings_and_their_switches() {
    let on = check(&[]);
    assert!(
        on.contains("local time steps on")
            && on.contains("sleeping islands on")
            && on.contains("samples kept on (within 0.01 cell"),
        "{on}"
    );
    let off = check(&[
        "--set",
        "dem.local_steps=false",
        "--set",
        "dem.sleep=false",
        "--set",
        "dem.resample_cells=0",
    ]);
    assert!(
        off.contains("local time steps off")
            && off.contains("sleeping islands off")
            && off.contains("samples kept off"),
        "{off}"
    );
}
