//! What the command tests share: the command itself, the small straight channel they edit
//! line by line, and the checks of how a command ended.
#![allow(dead_code)]
use std::process::{Command, Output};

/// The `driftwood` command under test, to be given its arguments.
pub fn driftwood() -> Command {
    Command::new(env!("CARGO_BIN_EXE_driftwood"))
}

/// How a command ended: its exit code (-1 when a signal ended it) and what it wrote to stderr.
pub struct Outcome {
    pub code: i32,
    pub stderr: String,
}

/// Runs `command` to its end.
pub fn outcome(command: &mut Command) -> Outcome {
    let out = command.output().expect("the command starts");
    Outcome {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A straight channel 20 m wide and `length_m` long on 20 × 4 cells, bed slope 0.01, Manning
/// n = 0.04, 1 m deep at the start, 20 m³/s in and normal depth out, run for `end_s` and saved
/// every second. The text ends in the `[output]` table, so that a caller can add its keys;
/// tests edit it by replacing whole lines (`length_m = 200.0`, `end_s = 5.0`).
pub fn channel(length_m: f64, end_s: f64) -> String {
    format!(
        r#"
[grid]
kind = "straight"
length_m = {length_m:.1}
width_m = 20.0
cells_along = 20
cells_across = 4

[bed]
slope = 0.01

[flow]
manning_n = 0.04

[initial]
kind = "depth"
depth_m = 1.0

[boundaries.upstream]
kind = "discharge"
discharge_m3s = 20.0

[boundaries.downstream]
kind = "normal_depth"

[time]
end_s = {end_s:.1}

[output]
interval_s = 1.0
"#
    )
}

/// Asserts that the command succeeded (showing its stdout and stderr if not) and returns its
/// stdout.
pub fn success_stdout(out: &Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The fields of one CSV line, RFC 4180 quotes undone (`"a, b"` is one field).
pub fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut cur, mut quoted) = (vec![], String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    fields.push(cur);
    fields
}
