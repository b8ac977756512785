"""Fixtures for tests that run the real `vicinity` binary (built by `make build`)."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def vicinity_bin() -> str:
    path = os.environ.get("VICINITY_BIN", str(ROOT / "build" / "release" / "bin" / "vicinity"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"vicinity binary not found at {path}: run `make build` (or `make test`)")
    return path


@pytest.fixture
def run(vicinity_bin):
    """Runs `vicinity ARGS...` with a timeout; returns the CompletedProcess."""

    def _run(*args, timeout=60):
        return subprocess.run([vicinity_bin, *map(str, args)], capture_output=True, text=True, timeout=timeout)

    return _run
