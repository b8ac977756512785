"""`mpirun -np N vicinity bake --mpi`: the ranks share the bake and rank 0 writes one OpenEXR that
is byte for byte the single-process bake's (2 and 3 ranks, oversubscribed on a small machine, with
a crop, the light, the hidden-particle probe and dilation), and the refusals. Needs Open MPI
(libopenmpi-dev, openmpi-bin: `make deps` installs them) and a build with VICINITY_MPI."""
import filecmp
import os
import shutil
import subprocess

import pytest

# Open MPI in a container: root is allowed explicitly, more ranks than cores, shared-memory
# transport only (no single-copy mechanism: ptrace-based CMA is often not permitted).
MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_btl": "self,vader",
    "OMPI_MCA_btl_vader_single_copy_mechanism": "none",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}
BAKE = ["--crop-box", "-1,-1,-1,1,1,0.2", "--samples", "4", "--resolution", "8", "--seed", "11",
        "--hidden-probe", "2", "--light", "0.3,0.5,1", "--threads", "1", "--quiet"]


@pytest.fixture(scope="module")
def mpirun():
    path = shutil.which("mpirun")
    if path is None:
        pytest.fail("mpirun (Debian package openmpi-bin) is missing: make deps installs it")
    return path


def run_mpi(mpirun, vicinity_bin, ranks, *args, timeout=60):
    env = dict(os.environ, **MPI_ENV)
    return subprocess.run([mpirun, "--oversubscribe", "--allow-run-as-root", "-np", str(ranks), vicinity_bin, *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env)


@pytest.fixture(scope="module")
def fireball(vicinity_bin, tmp_path_factory):
    path = tmp_path_factory.mktemp("mpi") / "fireball.ply"
    result = subprocess.run([vicinity_bin, "gen", "fireball", "-n", "3000", "-o", str(path)], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    return path


def test_built_with_mpi_and_refused_outside_mpirun(run, tmp_path, fireball):
    result = run("bake", fireball, "--mpi", "-o", tmp_path / "x.exr")
    if "built without MPI" in result.stderr:
        pytest.fail("this vicinity was built without MPI (VICINITY_MPI off): install libopenmpi-dev (make deps) and rebuild")
    assert result.returncode == 2
    assert "--mpi needs to be started by mpirun" in result.stderr
    assert not (tmp_path / "x.exr").exists()


@pytest.mark.parametrize("ranks", [2, 3])
def test_mpi_bake_is_byte_identical_to_a_single_process_bake(run, vicinity_bin, mpirun, tmp_path, fireball, ranks):
    single = tmp_path / "single.exr"
    result = run("bake", fireball, *BAKE, "-o", single)
    assert result.returncode == 0, result.stderr
    single_count = int(next(l for l in result.stdout.splitlines() if l.startswith("baked ")).split()[1])
    out = tmp_path / "mpi.exr"
    result = run_mpi(mpirun, vicinity_bin, ranks, "bake", "--mpi", fireball, *BAKE, "-o", out)
    assert result.returncode == 0, result.stdout + result.stderr
    assert filecmp.cmp(single, out, shallow=False), "the distributed bake differs from the single-process one"
    # No temporaries left: the two files, and the texture cache each bake keeps beside its file.
    assert sorted(p.name for p in tmp_path.iterdir()) == [".mpi.exr.t1.vicinity-texset", ".single.exr.t1.vicinity-texset",
                                                          "mpi.exr", "single.exr"]
    assert "texture cache written in" in result.stdout, result.stdout
    # The cache is the file's: a render reads it (and leaves it alone) and draws what decoding draws.
    cache = tmp_path / ".mpi.exr.t1.vicinity-texset"
    written = cache.stat().st_mtime_ns
    render = ["render", fireball, "--crop-box", BAKE[1], "--textures", out, "--size", "64x48", "--ambient", "1"]
    assert run(*render, "-o", tmp_path / "cached.png").returncode == 0
    assert cache.stat().st_mtime_ns == written
    assert run(*render, "--texture-cache", "off", "-o", tmp_path / "decoded.png").returncode == 0
    assert (tmp_path / "cached.png").read_bytes() == (tmp_path / "decoded.png").read_bytes()
    for png in ("cached.png", "decoded.png"):
        (tmp_path / png).unlink()
    # Rank 0 alone reports: one summary, and every rank baked a share.
    summaries = [l for l in result.stdout.splitlines() if l.startswith("baked ") and " particles (" in l]
    assert len(summaries) == 1, result.stdout
    line = next(l for l in result.stdout.splitlines() if l.startswith("mpi:"))
    assert f"mpi: {ranks} ranks" in line
    per_rank = [int(p) for p in line.split("particles baked per rank:")[1].split()]
    assert len(per_rank) == ranks and all(p > 0 for p in per_rank), line
    assert sum(per_rank) == single_count


def test_mpi_bake_of_a_missing_scene_fails_on_every_rank(vicinity_bin, mpirun, tmp_path):
    missing = tmp_path / "missing.ply"
    out = tmp_path / "ao.exr"
    result = run_mpi(mpirun, vicinity_bin, 3, "bake", "--mpi", missing, "-o", out, "--quiet", timeout=30)
    assert result.returncode != 0
    lines = [l for l in result.stderr.splitlines() if l.startswith("vicinity bake:")]
    assert len(lines) == 3, result.stderr          # every rank says it, the same way
    assert len(set(lines)) == 1 and "missing.ply" in lines[0], lines
    assert not out.exists()


def test_mpi_bake_with_a_bad_option_fails_on_every_rank(vicinity_bin, mpirun, tmp_path, fireball):
    out = tmp_path / "ao.exr"
    result = run_mpi(mpirun, vicinity_bin, 2, "bake", "--mpi", fireball, "-o", out, "--samples", "0", timeout=30)
    assert result.returncode != 0
    lines = [l for l in result.stderr.splitlines() if l.startswith("vicinity bake:")]
    assert len(lines) == 2 and len(set(lines)) == 1 and "samples must be" in lines[0], result.stderr
    assert not out.exists()


def test_mpi_bake_into_an_unwritable_directory_fails_on_every_rank(vicinity_bin, mpirun, tmp_path, fireball):
    out = tmp_path / "no-such-dir" / "ao.exr"
    result = run_mpi(mpirun, vicinity_bin, 2, "bake", "--mpi", fireball, "-o", out, "--quiet", timeout=30)
    assert result.returncode != 0
    lines = [l for l in result.stderr.splitlines() if l.startswith("vicinity bake:")]
    assert len(lines) == 2 and len(set(lines)) == 1 and "no-such-dir" in lines[0], result.stderr
