"""`vicinity serve --bake-launcher "mpirun -np 2 ..."`: the REST queue runs each bake job as
`mpirun ... vicinity bake --mpi`, with the same result (byte for byte what the CLI writes for the
job's scene, crop and params), progress from rank 0's --progress-lines, and a cancel that stops
every rank and leaves no file. Needs Open MPI (openmpi-bin: `make deps` installs it)."""
import os
import shutil

import pytest

import rest_support as rs
from test_bake_mpi import MPI_ENV

PARAMS = {"resolution": 8, "samples": 9, "seed": 5, "hidden_probe": 2, "light": {"direction": [1, 2, 3]}}
CROP = {"box": {"min": [-0.3, -1, -1], "max": [1, 1, 1]}}


@pytest.fixture()
def launcher_server(vicinity_bin, tmp_path, monkeypatch):
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.fail("mpirun (Debian package openmpi-bin) is missing: make deps installs it")
    for key, value in MPI_ENV.items():
        monkeypatch.setenv(key, value)  # the server's children inherit them
    scene = tmp_path / "ball.ply"
    r = rs.subprocess.run([vicinity_bin, "gen", "fireball", "-n", "3000", "-o", str(scene)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    server = rs.RestServer(vicinity_bin, scene, tmp_path / "state", "--threads", "1",
                           "--bake-launcher", f"{mpirun} --oversubscribe --allow-run-as-root -np 2 --bind-to none")
    yield server, scene
    assert server.stop() == 0, server.log()


def test_a_launched_job_equals_the_cli_bake_and_reports_progress(vicinity_bin, launcher_server, tmp_path):
    server, scene = launcher_server
    r = server.post("bakes", {"scene": "ball", "params": PARAMS, "crop": CROP})
    assert r.status == 202, r
    job = server.wait_bake(r.json()["id"], {"done", "failed"}, timeout=120)
    assert job["state"] == "done", (job, server.log())
    assert job["progress"] == 1.0 and job["particles_done"] > 0, job
    got = server.get(f"bakes/{job['id']}/result").body
    want, baked = rs.cli_bake(vicinity_bin, scene, tmp_path / "cli.exr", PARAMS, CROP)
    assert baked == job["particles_done"]
    assert got == want, "the launched bake's file differs from the CLI's"


def test_a_launched_bake_of_a_series_step_bakes_that_step(vicinity_bin, tmp_path, monkeypatch):
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.fail("mpirun (Debian package openmpi-bin) is missing: make deps installs it")
    for key, value in MPI_ENV.items():
        monkeypatch.setenv(key, value)
    series = tmp_path / "run.lammpstrj"
    r = rs.subprocess.run([vicinity_bin, "gen", "cylinder", "-n", "1500", "--steps", "3", "-o", str(series)],
                          capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    server = rs.RestServer(vicinity_bin, series, tmp_path / "state", "--threads", "1", "--timestep", "100",
                           "--bake-launcher", f"{mpirun} --oversubscribe --allow-run-as-root -np 2 --bind-to none")
    try:
        params = {"resolution": 4, "samples": 4, "seed": 2}
        r = server.post("bakes", {"scene": "run@2", "params": params})
        assert r.status == 202, r
        job = server.wait_bake(r.json()["id"], {"done", "failed"}, timeout=120)
        assert job["state"] == "done", (job, server.log())
        got = server.get(f"bakes/{job['id']}/result").body
    finally:
        assert server.stop() == 0, server.log()
    cli = tmp_path / "cli.exr"
    r = rs.subprocess.run([vicinity_bin, "bake", str(series), "--step", "2", "--resolution", "4", "--samples", "4",
                           "--seed", "2", "-o", str(cli), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert got == cli.read_bytes(), "the launched bake of run@2 is step 2's bake (not the first step's, nor --timestep's)"


def test_a_launched_job_is_cancelled_on_every_rank(vicinity_bin, launcher_server):
    server, _ = launcher_server
    r = server.post("bakes", {"scene": "ball", "params": {"resolution": 32, "samples": 400}})
    job_id = r.json()["id"]
    # Progress arrives from rank 0 while it runs.
    server.wait_bake(job_id, "running", timeout=60, predicate=lambda b: b["particles_done"] > 0)
    assert server.delete(f"bakes/{job_id}").status == 202
    job = server.wait_bake(job_id, {"cancelled", "done", "failed"}, timeout=20)
    assert job["state"] == "cancelled", job
    assert not any(p.name.startswith(job_id) for p in (server.state_dir / "results").iterdir())
    assert server.get(f"bakes/{job_id}/result").status == 409
    # No rank is left behind (their command lines name the job's result file).
    rs.wait_for(lambda: not ranks_of(job_id) or None, 10, "every rank of the cancelled job to exit")


def ranks_of(job_id):
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmd = open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if "bake --mpi" in cmd and job_id in cmd:
            found.append(cmd)
    return found


def test_a_launcher_that_fails_fails_the_job_with_its_message(vicinity_bin, tmp_path):
    scene = tmp_path / "ball.ply"
    r = rs.subprocess.run([vicinity_bin, "gen", "fireball", "-n", "500", "-o", str(scene)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    server = rs.RestServer(vicinity_bin, scene, tmp_path / "state", "--bake-launcher", "/nonexistent/mpirun -np 2")
    try:
        job_id = server.post("bakes", {"scene": "ball", "params": {"samples": 1}}).json()["id"]
        job = server.wait_bake(job_id, {"failed", "done"}, timeout=30)
        assert job["state"] == "failed"
        assert "cannot start the bake launcher '/nonexistent/mpirun'" in job["error"], job
        assert server.ok_json("health")["status"] == "ok"
    finally:
        assert server.stop() == 0, server.log()
