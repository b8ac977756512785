"""proto/openapi.yaml against the live server: schemathesis (PyPI; `make venv` installs the pins
of deps/python-test-requirements.txt into build/venv) generates requests for every operation from
the document, valid and invalid, and checks every response: no 5xx (or dropped connection), the
status code is one the operation documents, the content type is the documented one, and the body
validates against the documented schema.

Bounded: SCHEMATHESIS_MAX_EXAMPLES (30) cases per operation and phase and an 80 s budget
(--max-time); a fixed seed (SCHEMATHESIS_SEED, 1) so a failure reproduces. The server bakes a
tiny scene (200 particles) on one thread with a queue big enough that generated bakes never
fill it; the examples of the document (scene `fireball`, `runs/fireball.ply`) exist, so they
reach the success paths."""
import os
import pathlib
import subprocess
import time

import pytest

import rest_support as rs

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHECKS = "not_a_server_error,status_code_conformance,content_type_conformance,response_schema_conformance"


def schemathesis_bin():
    venv = pathlib.Path(os.environ.get("VICINITY_VENV", ROOT / "build" / "venv"))
    exe = venv / "bin" / "schemathesis"
    if not os.access(exe, os.X_OK):
        pytest.fail(f"schemathesis not found at {exe}: run `make venv` (or `make test-integration`)")
    return exe


def test_openapi_document_holds_for_the_live_server(vicinity_bin, tmp_path):
    exe = schemathesis_bin()
    data = tmp_path / "data"
    (data / "runs").mkdir(parents=True)
    # The startup scene is a series of three steps, so the series' routes meet real steps too.
    scene = tmp_path / "fireball.lammpstrj"
    for path, extra in ((scene, ["-n", "200", "--steps", "3"]), (data / "runs" / "fireball.ply", ["-n", "300"])):
        r = subprocess.run([vicinity_bin, "gen", "fireball", *extra, "-o", str(path)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    (data / "bad.csv").write_text("x,y,z\n1,2\n")
    server = rs.RestServer(vicinity_bin, scene, tmp_path / "state", "--threads", "1", "--bake-threads", "1",
                           "--max-queued", "100000", data=data)
    try:
        # One finished bake, so the result and cancel operations meet a done job too.
        r = server.post("bakes", {"scene": "fireball", "params": {"resolution": 2, "samples": 4}})
        assert r.status == 202, r
        server.wait_bake(r.json()["id"], "done", timeout=60)
        cmd = [str(exe), "run", str(ROOT / "proto" / "openapi.yaml"), "--url", f"{server.http}/api/v1",
               "--checks", CHECKS, "--phases", "examples,coverage,fuzzing",
               "--max-examples", os.environ.get("SCHEMATHESIS_MAX_EXAMPLES", "30"),
               "--seed", os.environ.get("SCHEMATHESIS_SEED", "1"), "--max-time", "80",
               "--request-timeout", "10", "--generation-database", "none", "--no-color",
               # One worker: with two, hypothesis parses lambdas' sources (ast.parse) in two threads, which
               # Debian 12's Python 3.11.2 can fail with "SystemError: AST constructor recursion depth
               # mismatch" (CPython gh-106905): seen twice in full `make test` runs on the loaded VM.
               "--workers", "1",
               # libwebsockets drops a connection whose request line holds %00 before the server
               # sees it (no response at all; test_rest.py checks the server keeps serving).
               "--generation-allow-x00", "false",
               "--report", "junit", "--report-dir", str(tmp_path / "report")]
        t0 = time.monotonic()
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path,
                             env={**os.environ, "HOME": str(tmp_path)})
        elapsed = time.monotonic() - t0
        summary = run.stdout[-6000:]
        print(f"schemathesis: {elapsed:.1f} s, exit {run.returncode}\n{summary}")
        assert server.alive(), f"the server died during the run\n{server.log()}"
        assert server.ok_json("health")["status"] == "ok", "the server must still answer after the run"
        assert run.returncode == 0, f"schemathesis found failures (exit {run.returncode}):\n{summary}\n{run.stderr[-2000:]}"
        assert "passed" in run.stdout
    finally:
        rc = server.stop()
    assert rc == 0, server.log()
