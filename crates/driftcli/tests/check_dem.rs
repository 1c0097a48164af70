//! `driftwood check` lists the DEM's savings (local time steps, sleeping islands, kept
//! samples) and whether each is on, as the scene sets them.

mod common;

/// `driftwood check` of `scenes/tests/<scene>` with `extra` arguments.
fn run_check_of(scene: &str, extra: &[&str]) -> std::process::Output {
    let path = format!("{}/../../scenes/tests/{scene}", env!("CARGO_MANIFEST_DIR"));
    common::driftwood()
        .arg("check")
        .arg(path)
        .args(extra)
        .output()
        .unwrap()
}

/// Of the small pier-pair scene.
fn run_check(extra: &[&str]) -> std::process::Output {
    run_check_of("pier_pair_small.toml", extra)
}

fn check_of(scene: &str, extra: &[&str]) -> String {
    let out = run_check_of(scene, extra);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

fn check(extra: &[&str]) -> String {
    check_of("pier_pair_small.toml", extra)
}

/// Asserts that the output `out` of `driftwood check` holds each of `lines`.
fn assert_lists(out: &str, lines: &[&str]) {
    for line in lines {
        assert!(out.contains(line), "no {line:?} in {out}");
    }
}

#[test]
fn check_lists_the_dem_savings_and_their_switches() {
    assert_lists(
        &check(&[]),
        &[
            "sub-step from the lightest body pair",
            "local time steps on",
            "sleeping islands on",
            "calm logs without their whole cluster off",
            "samples kept on (within 0.01 cell",
            "bounded to the sub-step on (dem.bounded_damping)",
        ],
    );
    // the switch that is off by default, on
    let calm = check(&["--set", "dem.sleep_calm_logs=true"]);
    assert!(
        calm.contains(
            "calm logs without their whole cluster on, woken by logs faster than 0.3 m/s"
        ),
        "{calm}"
    );
    let off = check(&[
        "--set",
        "dem.local_steps=false",
        "--set",
        "dem.sleep=false",
        "--set",
        "dem.resample_cells=0",
        "--set",
        "dem.step_mass=\"element\"",
        "--set",
        "dem.bounded_damping=false",
    ]);
    assert_lists(
        &off,
        &[
            "sub-step from the lightest element pair",
            "local time steps off",
            "sleeping islands off",
            "calm logs without their whole cluster off",
            "samples kept off",
            "bounded to the sub-step off",
        ],
    );
}

/// `driftwood check` lists the forces on logs beyond eqs. 1–2 and the trapped window as the
/// scene sets them (the defaults, in a scene that sets none: all forces; the paper's choice:
/// none).
#[test]
fn check_lists_the_forces_on_logs_and_the_trapped_window() {
    let paper_choice = [
        "--set",
        "dem.surface_slope_force=false",
        "--set",
        "dem.fluid_acceleration_force=false",
        "--set",
        "dem.drag=\"isotropic\"",
        "--set",
        "dem.floating_velocity=\"depth_averaged\"",
        "--set",
        "driftwood.trapped_after_s=0",
    ];
    let cases: [(&[&str], [&str; 5]); 2] = [
        (
            &[],
            [
                "surface slope on (dem.surface_slope_force)",
                "fluid acceleration on (dem.fluid_acceleration_force)",
                "drag normal/axial (axial ratio 0.1)",
                "see the surface (secondary flow of bends) velocity",
                "below 0.05 m/s for 10 s",
            ],
        ),
        (
            &paper_choice,
            [
                "surface slope off",
                "fluid acceleration off",
                "drag isotropic",
                "see the depth-averaged velocity",
                "for 0 s",
            ],
        ),
    ];
    for (args, expect) in cases {
        assert_lists(&check_of("closed_basin_logs.toml", args), &expect);
    }
}

/// A bad value of each new key is a scene error (exit 2) that names the key, the value and
/// what is allowed.
#[test]
fn bad_force_and_trapped_keys_name_the_key_the_value_and_what_is_allowed() {
    for (set, expect) in [
        (
            "dem.drag=\"sideways\"",
            ["`dem.drag` = \"sideways\"", "\"normal_axial\""],
        ),
        (
            "dem.axial_drag_ratio=0",
            ["`dem.axial_drag_ratio` = 0", "in (0, 1]"],
        ),
        (
            "dem.axial_drag_ratio=1.5",
            ["`dem.axial_drag_ratio` = 1.5", "in (0, 1]"],
        ),
        (
            "dem.floating_velocity=\"top\"",
            ["`dem.floating_velocity` = \"top\"", "\"depth_averaged\""],
        ),
        (
            "driftwood.trapped_after_s=-1",
            ["`driftwood.trapped_after_s` = -1", "a time ≥ 0"],
        ),
        (
            "dem.surface_slope_force=\"yes\"",
            ["`dem.surface_slope_force` = \"yes\"", "true or false"],
        ),
        (
            "dem.fluid_acceleration_force=2",
            ["`dem.fluid_acceleration_force` = 2", "true or false"],
        ),
        (
            "dem.step_mass=\"log\"",
            [
                "`dem.step_mass` = \"log\"",
                "\"body\" (the lightest pair of logs) or \"element\"",
            ],
        ),
        (
            "dem.wake_speed_ms=-0.1",
            ["`dem.wake_speed_ms` = -0.1", "a speed in [0, 10] m/s"],
        ),
        (
            "dem.sleep_calm_logs=1",
            ["`dem.sleep_calm_logs` = 1", "true or false"],
        ),
    ] {
        let out = run_check(&["--set", set]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{set}: {stderr}");
        for e in expect {
            assert!(stderr.contains(e), "{set}: {stderr}");
        }
    }
}
