"""Shared fixtures of the Python tests: paths, a short scene, and the CLI binary."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

# A process a shell starts in the background (`cmd &`) begins with SIGINT ignored, and Python
# then installs no handler of its own: `_thread.interrupt_main`, which the Ctrl-C tests use,
# would do nothing and their endless runs would never stop. Python's handler, always.
signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes"
UNIFORM = SCENES / "verification" / "uniform_straight.toml"

# A short version of the uniform-flow scene: 2 simulated minutes, saved every 30 s.
SHORT_OVERRIDES = {"time.end_s": 120.0, "output.interval_s": 30.0}


@pytest.fixture
def short_scene():
    import driftwood as dw

    return dw.Scene(UNIFORM).with_overrides(SHORT_OVERRIDES)


def _toml_value(v) -> str:
    return repr(v) if not isinstance(v, str) else f'"{v}"'


@pytest.fixture(scope="session")
def cli():
    """Runs the `driftwood` CLI, built from the same sources by cargo (so never stale).

    `--workspace --bins`, not `-p driftcli`: with the whole workspace selected the dependencies
    get the features `cargo test --workspace` gave them, so after the Rust tests this build is
    fresh (with `-p driftcli` it compiled a second copy of a third of them, ~1 min)."""
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo is not on PATH: cannot build the CLI to compare against")
    build = subprocess.run(
        [cargo, "build", "--release", "-q", "--workspace", "--bins"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if build.returncode != 0:
        pytest.fail(f"cargo build --workspace --bins failed:\n{build.stderr}")
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    binary = target / "release" / "driftwood"

    def run(*args: str, overrides: dict | None = None, check: bool = True) -> subprocess.CompletedProcess:
        cmd = [str(binary), *args]
        for k, v in (overrides or {}).items():
            cmd += ["--set", f"{k}={_toml_value(v)}"]
        result = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if check and result.returncode != 0:
            pytest.fail(f"{' '.join(cmd)} failed ({result.returncode}):\n{result.stderr}")
        return result

    return run
