"""The type stubs of the compiled module match it: ``python -m mypy.stubtest driftwood._core``
reports no error (classes final, ``__new__`` signatures, real defaults, ``__all__``)."""

import subprocess
import sys

import pytest


def test_stubtest_finds_no_error():
    pytest.importorskip("mypy.stubtest", reason="mypy is not installed: pip install mypy")
    result = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "driftwood._core"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Success: no issues found" in result.stdout
