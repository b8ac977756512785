"""Fixtures for tests/image (make test-image): the images `make image` built (VICINITY_IMAGE, the
server; VICINITY_IMAGE_MPI, its mpi target) and this machine's build (VICINITY_BIN) whose output
the image's must equal. The helpers of tests/integration (WebSocket client, frame decoder, REST
client, CLI bake) are reused from there."""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "integration"))

from image_support import Container  # noqa: E402  (after the path: it imports rest_support)


def _env(name):
    value = os.environ.get(name)
    if not value:
        pytest.fail(f"{name} is not set: run `make test-image`")
    return value


@pytest.fixture(scope="session")
def vicinity_bin():
    path = os.environ.get("VICINITY_BIN", str(ROOT / "build" / "release" / "bin" / "vicinity"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"vicinity binary not found at {path}: run `make build`")
    return path


@pytest.fixture(scope="session")
def scene(tmp_path_factory, vicinity_bin):
    """A small fireball made on the host. The containers get a copy at the same path: a baked file
    records its scene's path (vicinity.extra.source), so the image's and the host's bakes of it
    can be the same bytes."""
    path = tmp_path_factory.mktemp("image") / "small.ply"
    subprocess.run([vicinity_bin, "gen", "fireball", "-n", "20000", "-o", str(path)], check=True, capture_output=True)
    return path


def _container(image, scene):
    c = Container(image)
    c.copy_in(scene, scene)
    return c


@pytest.fixture(scope="module")
def runtime(scene):
    c = _container(_env("VICINITY_IMAGE"), scene)
    yield c
    c.remove()


@pytest.fixture(scope="module")
def mpi(scene):
    c = _container(_env("VICINITY_IMAGE_MPI"), scene)
    yield c
    c.remove()
