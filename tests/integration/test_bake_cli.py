"""`vicinity bake` end to end: the OpenEXR a stock reader (exrheader, from OpenEXR) opens, the
layout the issue fixes, rendering with the textures, and the refusals."""
import shutil
import subprocess

import pytest


@pytest.fixture
def pair(run, tmp_path):
    path = tmp_path / "overlap.ply"
    assert run("gen", "overlap", "--distance", "1.5", "-o", path).returncode == 0
    return path


def test_bake_writes_an_exr_a_stock_reader_opens(run, tmp_path, pair):
    out = tmp_path / "ao.exr"
    result = run("bake", pair, "-o", out, "--samples", "9", "--resolution", "8", "--seed", "7")
    assert result.returncode == 0, result.stderr
    assert "baked 2 particles (8x8 texels, 9 samples)" in result.stdout
    exrheader = shutil.which("exrheader")
    if exrheader is None:
        pytest.fail("exrheader (Debian package openexr) is missing: make deps installs it")
    header = subprocess.run([exrheader, str(out)], capture_output=True, text=True, timeout=30).stdout
    assert "ao, 32-bit floating-point" in header
    assert "inside, 32-bit floating-point" in header
    assert "(0 0) - (63 1)" in header                 # width res*res = 64, one row per particle
    assert 'vicinity.particles (type string): "2"' in header
    assert "vicinity.resolution (type int): 8" in header
    assert 'vicinity.crop (type string): "all"' in header
    assert "vicinity.scene_hash" in header and "vicinity.ao_max" in header


def test_bake_then_render_and_mismatches_are_refused(run, tmp_path, pair):
    out = tmp_path / "ao.exr"
    assert run("bake", pair, "-o", out, "--samples", "4", "--resolution", "4").returncode == 0
    image = tmp_path / "shaded.png"
    ok = run("render", pair, "-o", image, "--textures", out, "--size", "32x24")
    assert ok.returncode == 0, ok.stderr
    assert image.exists()
    cropped = run("render", pair, "-o", tmp_path / "x.png", "--textures", out, "--crop-attribute", "index:1:1")
    assert cropped.returncode == 1 and "crop" in cropped.stderr
    other = tmp_path / "other.ply"
    assert run("gen", "pair", "-o", other).returncode == 0
    wrong = run("render", other, "-o", tmp_path / "y.png", "--textures", out)
    assert wrong.returncode == 1 and "baked for another scene" in wrong.stderr


@pytest.mark.parametrize("args,message", [
    (["--resolution", "0"], "resolution must be 1..64"),
    (["--resolution", "4096"], "resolution must be 1..64"),
    (["--samples", "0"], "samples must be"),
    (["--gamma", "-1"], "gamma must be a positive number"),
    (["--max-distance", "0"], "max distance"),
])
def test_bake_bad_parameters_name_the_field(run, tmp_path, pair, args, message):
    out = tmp_path / "ao.exr"
    result = run("bake", pair, "-o", out, *args)
    assert result.returncode == 2
    assert message in result.stderr
    assert not out.exists()
