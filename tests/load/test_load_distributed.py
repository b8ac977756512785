"""Locust's distributed mode on one machine: the smoke profile from a master and 2 workers must
meet its objectives, with the workers' users recorded (users-PID.json per worker).
Guards the stand-in version the locustfile gives Debian's Locust, whose empty version string
makes a master refuse every worker as "pre 2.0". Runs the real server and Locust (about 20 s)."""
import json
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


def test_a_master_and_two_workers_meet_the_smoke_objectives(tmp_path, vicinity_bin):
    out = tmp_path / "report"
    r = subprocess.run(["/usr/bin/python3", str(HERE / "run_profile.py"), "--profile", "smoke", "--duration", "10",
                        "--workers", "2", "--out", str(out), "--bin", vicinity_bin],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr + (out / "locust.log").read_text()
    assert "pre 2.0" not in (out / "locust.log").read_text()
    records = {f.name: json.loads(f.read_text()) for f in out.glob("users-*.json")}
    # One file per worker process with session users (the master has none): the 5 users are
    # spread over the 2 workers, the baker (an HttpUser) keeps no record.
    assert 1 <= len(records) <= 2, sorted(records)
    types = sorted(u["type"] for users in records.values() for u in users)
    assert types == ["idler", "inspector", "malformed", "viewer"]  # the baker is an HttpUser: no record
    summary = json.loads((out / "summary.json").read_text())
    assert summary["workers"] == 2
    assert summary["latency"]["viewer frame"]["count"] > 0
    assert summary["failures_outside_malformed"] == 0
