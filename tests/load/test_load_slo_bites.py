"""The SLO check is known to bite: the smoke profile against a server throttled to one render
thread, with an objective it cannot meet, must exit 1 and name the missed objective, while the
objectives it can meet (no failures, every malformed message answered) still pass. Runs the real
server and Locust (about 25 s)."""
import os
import pathlib
import subprocess

import pytest

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]


@pytest.fixture(scope="module")
def vicinity_bin():
    path = os.environ.get("VICINITY_BIN", str(ROOT / "build" / "release" / "bin" / "vicinity"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"vicinity binary not found at {path}: run `make build` (or `make test`)")
    return path


def test_a_throttled_server_misses_a_tight_slo(tmp_path, vicinity_bin):
    slo = tmp_path / "slo.toml"
    slo.write_text("[smoke]\nfailures_outside_malformed = 0\nerrors_only_malformed = true\nviewer_p95_ms = 2\n")
    out = tmp_path / "report"
    r = subprocess.run(["/usr/bin/python3", str(HERE / "run_profile.py"), "--profile", "smoke", "--duration", "12",
                        "--threads", "1", "--slo", str(slo), "--out", str(out), "--bin", vicinity_bin],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "1 objective(s) missed: viewer_p95_ms" in r.stderr
    summary = (out / "summary.md").read_text()
    lines = {line.split("|")[1].strip(): line for line in summary.splitlines() if line.startswith("| ")}
    assert lines["viewer_p95_ms"].endswith("| **MISSED** |")
    assert lines["failures_outside_malformed"].endswith("| yes |")
    assert lines["errors_only_malformed"].endswith("| yes |")
    assert "serve --threads 1" in summary
    for name in ("locust_stats.csv", "locust_stats_history.csv", "locust.html", "timeline.csv", "summary.json"):
        assert (out / name).exists(), name
