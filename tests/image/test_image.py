"""The container image for real (make test-image, after make image): its entrypoint serves in a
buildah container (chroot isolation, the host's loopback), and what it serves must equal what
this machine's build makes of the same scene: a STILL frame pixel for pixel against `vicinity
render`, a REST bake byte for byte against `vicinity bake`. The healthcheck passes with the
token and fails without; the mpi target's 2-rank bake is the single-process file; the image
runs as uid 10001, carries no toolchain and stays small."""
import asyncio
import hashlib
import json
import subprocess

import pytest

import rest_support as rs
import serve_support as ss
from image_support import ImageServer, buildah

TOKEN = "image-t0ken"
W, H = 160, 120
EYE, TARGET, UP, FOV = (0.3, -2.6, 0.9), (0.0, 0.05, 0.0), (0, 0, 1), 38.0
BAKE = {"resolution": 8, "samples": 9, "seed": 5}
MPI_BAKE = ["--crop-box", "-1,-1,-1,1,1,0.2", "--samples", "4", "--resolution", "8", "--seed", "11", "--threads", "1", "--quiet"]
# The runtime image today: 224 MB (docs/BENCHMARKS.md); this bound catches a toolchain or a
# build tree slipping in (the build stage is over 1 GB).
MAX_RUNTIME_MB = 300


@pytest.fixture(scope="module")
def server(runtime, scene):
    s = ImageServer(runtime, TOKEN, scene, "--threads", "2")
    yield s
    assert s.stop() == 0, f"SIGTERM must stop the image's server cleanly (exit 0)\n{s.log()}"


def inspect(image):
    return json.loads(buildah("inspect", "--type", "image", image))


def image_bytes(image):
    """The image's size: the sum of its layers (uncompressed tars, as buildah stores them)."""
    return sum(layer["size"] for layer in json.loads(inspect(image)["Manifest"])["layers"])


def test_runs_as_non_root_without_a_toolchain(runtime):
    config = inspect(runtime.image)["Docker"]["config"]  # Docker's format: OCI's has no healthcheck
    assert config["User"] == "10001:10001"
    assert config["Entrypoint"] == ["/usr/local/bin/vicinity-entrypoint"] and config["Cmd"] == ["serve"]
    assert config["Healthcheck"]["Test"] == ["CMD", "/usr/local/bin/vicinity-healthcheck"]
    assert sorted(config["Volumes"]) == ["/data", "/state"] and "8080/tcp" in config["ExposedPorts"]
    who = runtime.run("id")
    assert who.returncode == 0 and who.stdout.startswith("uid=10001(vicinity) gid=10001(vicinity)"), who
    tools = runtime.run("bash", "-c", "command -v g++ cc cmake node npm curl wget apt-get")
    assert tools.stdout.split() == ["/usr/bin/apt-get"], f"the runtime image has build tools: {tools.stdout}"
    assert runtime.run("vicinity", "--help").returncode == 0
    # The build base's copy of the build host's CA bundle (docker/debootstrap-base.sh) stays in the build stage.
    leftovers = runtime.run("ls", "/etc/ssl/build-host-ca.crt", "/etc/npmrc")
    assert leftovers.returncode != 0 and leftovers.stdout == "", leftovers


def test_image_is_small(runtime):
    size = image_bytes(runtime.image)
    print(f"{runtime.image}: {size / 1e6:.0f} MB")
    assert 50e6 < size < MAX_RUNTIME_MB * 1e6, f"{size / 1e6:.0f} MB"


def test_healthcheck_passes_with_the_token_and_fails_without(server, runtime):
    check = "/usr/local/bin/vicinity-healthcheck"
    ok = runtime.run(check, env={"VICINITY_PORT": server.port, "VICINITY_TOKEN": TOKEN}, timeout=30)
    assert ok.returncode == 0, ok.stderr
    for token in ("", "wrong"):
        bad = runtime.run(check, env={"VICINITY_PORT": server.port, "VICINITY_TOKEN": token}, timeout=30)
        assert bad.returncode == 1 and "401" in bad.stderr, bad


def test_still_frame_equals_host_render(server, scene, vicinity_bin, tmp_path):
    async def go():
        c = await ss.Client.connect(f"{server.ws}?token={TOKEN}")
        await c.send(ss.hello(W, H))
        await c.recv_kind("welcome")
        await c.send(ss.quality(True))
        await c.send(ss.shading(attribute="temperature", colormap="magma", shadows=True))
        await c.send(ss.camera(3, EYE, TARGET, UP, FOV))
        frame = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 3 and f.final, timeout=60)
        await c.close()
        return frame

    frame = asyncio.run(go())
    assert (frame.width, frame.height, frame.codec) == (W, H, ss.pb().ZSTD_RGB)
    run = lambda *args: subprocess.run([vicinity_bin, *map(str, args)], capture_output=True, text=True, timeout=60)
    expected = ss.render_cli(run, scene, tmp_path / "host.png", (W, H), EYE, TARGET, UP, FOV,
                             "--attribute", "temperature", "--colormap", "magma", "--shadows")
    got = ss.decode_frame(frame)
    assert len(set(got)) > 10, "a blank frame"
    assert got == expected, f"{sum(a != b for a, b in zip(got, expected))} of {len(got)} bytes differ from the host's render"


def test_rest_bake_completes_and_downloads_the_cli_bake(server, runtime, scene, vicinity_bin, tmp_path):
    r = server.post("bakes", {"scene": "small", "params": BAKE})
    assert r.status == 202, r
    done = server.wait_bake(r.json()["id"], {"done", "failed", "cancelled"}, timeout=120)
    assert done["state"] == "done", done
    got = server.get(done["result_url"])
    assert got.status == 200 and got.content_type == "image/x-exr", got
    expected, baked = rs.cli_bake(vicinity_bin, scene, tmp_path / "host.exr", BAKE)
    assert done["particles_done"] == baked > 0
    assert got.body[:4] == b"\x76\x2f\x31\x01", "not an OpenEXR file"
    (tmp_path / "image.exr").write_bytes(got.body)  # beside host.exr, for exrheader when they differ
    assert got.body == expected, f"the image's bake differs from the host's `vicinity bake`: {tmp_path}"
    # ... and the result lies in the container's /state volume, owned by the image's user.
    stored = runtime.run("stat", "-c", "%u %s", f"/state/results/{done['id']}.exr")
    assert stored.stdout.split() == ["10001", str(len(expected))], stored
    assert runtime.run("sha256sum", f"/state/results/{done['id']}.exr").stdout.split()[0] == hashlib.sha256(expected).hexdigest()


def test_mpi_target_bakes_on_two_ranks_as_one_process(mpi, scene):
    one = mpi.run("vicinity", "bake", scene, *MPI_BAKE, "-o", "/tmp/single.exr", timeout=300)
    assert one.returncode == 0, one.stderr
    # Shared memory between the ranks; no ptrace-based single copy (not permitted in containers).
    env = {"OMPI_MCA_btl": "self,vader", "OMPI_MCA_btl_vader_single_copy_mechanism": "none"}
    two = mpi.run("mpirun", "--oversubscribe", "-np", "2", "vicinity", "bake", "--mpi", scene, *MPI_BAKE,
                  "-o", "/tmp/mpi.exr", env=env, timeout=300)
    assert two.returncode == 0, two.stdout + two.stderr
    assert "mpi: 2 ranks" in two.stdout, two.stdout
    single, distributed = (mpi.host_path(f"/tmp/{n}.exr").read_bytes() for n in ("single", "mpi"))
    assert single[:4] == b"\x76\x2f\x31\x01" and len(single) > 1000
    assert distributed == single, "the 2-rank bake differs from the single-process one"
