"""`vicinity bake` end to end: the OpenEXR a stock reader (exrheader, from OpenEXR) opens, the
layout the issue fixes, rendering with the textures, and the refusals."""
import shutil
import subprocess

import pytest


def exr_header(path):
    """What a stock reader (exrheader, Debian package openexr) prints about an OpenEXR file."""
    exrheader = shutil.which("exrheader")
    if exrheader is None:
        pytest.fail("exrheader (Debian package openexr) is missing: make deps installs it")
    return subprocess.run([exrheader, str(path)], capture_output=True, text=True, timeout=30).stdout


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
    header = exr_header(out)
    # Layout version 2 (docs/BAKING.md): one HALF channel, the inside flag its sign bit.
    assert 'vicinity.format (type string): "vicinity-textures 2"' in header
    assert "ao, 16-bit floating-point" in header
    assert "inside," not in header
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


def test_bake_keeps_the_render_ready_textures_beside_the_file_and_render_reads_them(run, tmp_path):
    """The bake decodes its file once and keeps the 8-bit set beside it (textures/TextureCache.h);
    a render reads that and draws the pixels a render decoding the file draws; a rebake replaces
    it; --texture-cache off (bake or render) touches no cache."""
    scene = tmp_path / "fireball.ply"
    assert run("gen", "fireball", "-n", "3000", "-o", scene).returncode == 0
    out = tmp_path / "ao.exr"
    baked = run("bake", scene, "-o", out, "--samples", "9", "--resolution", "16", "--seed", "3")
    assert baked.returncode == 0 and "texture cache written in" in baked.stdout, baked.stdout
    cache = tmp_path / ".ao.exr.t1.vicinity-texset"
    assert cache.exists()
    written = cache.stat().st_mtime_ns
    render = ["render", scene, "--textures", out, "--size", "96x64", "--ambient", "1"]
    assert run(*render, "-o", tmp_path / "first.png").returncode == 0
    assert cache.stat().st_mtime_ns == written  # read, not rewritten
    assert run(*render, "--texture-cache", "off", "-o", tmp_path / "decoded.png").returncode == 0
    assert (tmp_path / "first.png").read_bytes() == (tmp_path / "decoded.png").read_bytes()

    assert run("bake", scene, "-o", out, "--samples", "9", "--resolution", "16", "--seed", "4").returncode == 0
    assert cache.stat().st_mtime_ns != written
    assert run(*render, "-o", tmp_path / "rebaked.png").returncode == 0
    assert (tmp_path / "rebaked.png").read_bytes() != (tmp_path / "first.png").read_bytes()
    assert run(*render, "--texture-tolerance", "-1", "--texture-cache", "off", "-o", tmp_path / "off.png").returncode == 0
    assert not (tmp_path / ".ao.exr.t-1.vicinity-texset").exists()
    plain = tmp_path / "plain.exr"
    assert run("bake", scene, "-o", plain, "--samples", "4", "--texture-cache", "off").returncode == 0
    assert not (tmp_path / ".plain.exr.t1.vicinity-texset").exists()
    bad = run(*render, "--texture-cache", "maybe", "-o", tmp_path / "bad.png")
    assert bad.returncode != 0 and "--texture-cache must be on or off" in bad.stderr


@pytest.mark.parametrize("args,message", [
    (["--resolution", "0"], "resolution must be 1..64"),
    (["--resolution", "4096"], "resolution must be 1..64"),
    (["--samples", "0"], "samples must be"),
    (["--gamma", "-1"], "gamma must be a positive number"),
    (["--max-distance", "0"], "max distance"),
    (["--inside", "guess"], "--inside must be exact, back-faces or off"),
    (["--inside", "back-faces", "--back-face-fraction", "0"], "back-face fraction must be in (0, 1]"),
    (["--inside", "back-faces", "--adaptive", "0.05"], "adaptive sampling needs the exact inside test"),
])
def test_bake_bad_parameters_name_the_field(run, tmp_path, pair, args, message):
    out = tmp_path / "ao.exr"
    result = run("bake", pair, "-o", out, *args)
    assert result.returncode == 2
    assert message in result.stderr
    assert not out.exists()


def test_inside_tests_are_recorded_and_back_faces_find_the_overlap(run, tmp_path, pair):
    """The two spheres 1.5 apart overlap: the exact and the back-face tests both find inside
    texels (the counts differ only along the intersection circle), off finds none, and the file
    records which test made it."""
    counts = {}
    for mode in ("exact", "back-faces", "off"):
        out = tmp_path / f"{mode}.exr"
        result = run("bake", pair, "-o", out, "--samples", "16", "--inside", mode)
        assert result.returncode == 0, result.stderr
        counts[mode] = int(result.stdout.split(" inside texels")[0].rsplit(" ", 1)[1])
        header = exr_header(out)
        expected = {"exact": "exact (sphere grid)", "back-faces": "back faces >= 0.5", "off": "off"}[mode]
        assert f'vicinity.extra.inside (type string): "{expected}' in header
    assert counts["off"] == 0
    assert counts["exact"] > 0 and counts["back-faces"] > 0
    assert abs(counts["exact"] - counts["back-faces"]) <= counts["exact"] // 2


def test_bake_with_light_then_render_with_baked_light(run, tmp_path):
    from test_render_cli import pixel, read_png
    sphere = tmp_path / "sphere.ply"
    assert run("gen", "sphere", "-o", sphere).returncode == 0
    out = tmp_path / "lit.exr"
    result = run("bake", sphere, "-o", out, "--samples", "16", "--resolution", "16", "--light", "1,0,0",
                 "--light-intensity", "1")
    assert result.returncode == 0, result.stderr
    assert "baked direct light:" in result.stdout
    header = exr_header(out)
    assert "light, 16-bit floating-point" in header
    assert "ao, 16-bit floating-point" in header
    assert "vicinity.light_direction" in header and "vicinity.light_intensity" in header

    # Camera on +z looking at the sphere, +x to the right: the light comes from the right.
    view = ["--size", "64x48", "--eye", "0,0,6", "--look-at", "0,0,0", "--up", "0,1,0", "--colour", "1,1,1",
            "--ambient", "0", "--background", "0,0,1"]
    baked_png, lambert_png = tmp_path / "baked.png", tmp_path / "lambert.png"
    ok = run("render", sphere, "-o", baked_png, "--textures", out, "--baked-light", "--light", "1,0,0", *view)
    assert ok.returncode == 0, ok.stderr
    assert run("render", sphere, "-o", lambert_png, "--light", "1,0,0", "--shadows", *view).returncode == 0
    _, _, baked = read_png(baked_png)
    _, _, lambert = read_png(lambert_png)
    y = 24
    on_sphere = [x for x in range(64) if pixel(lambert, x, y) != (0, 0, 255)]
    assert len(on_sphere) >= 8
    lit = [pixel(baked, x, y)[0] for x in on_sphere if x >= 34]
    unlit = [pixel(baked, x, y)[0] for x in on_sphere if x <= 29]
    assert lit and unlit
    assert min(lit) > 60, lit           # the right (lit) half is bright
    assert max(unlit) == 0, unlit       # the left half faces away: no direct light, no ambient
    for x in on_sphere:                 # and matches render-time Lambert within a few sRGB steps
        if x >= 34 and x < on_sphere[-1]:
            assert abs(pixel(baked, x, y)[0] - pixel(lambert, x, y)[0]) <= 12, (x, pixel(baked, x, y), pixel(lambert, x, y))

    plain = tmp_path / "plain.exr"
    assert run("bake", sphere, "-o", plain, "--samples", "4", "--resolution", "4").returncode == 0
    refused = run("render", sphere, "-o", tmp_path / "x.png", "--textures", plain, "--baked-light")
    assert refused.returncode == 1 and "light channel" in refused.stderr
    usage = run("render", sphere, "-o", tmp_path / "y.png", "--baked-light")
    assert usage.returncode == 2 and "--textures" in usage.stderr


@pytest.mark.parametrize("args,message", [
    (["--light", "0,0,0"], "light direction"),
    (["--light", "0,0,1", "--light-intensity", "-1"], "light intensity"),
    (["--light-intensity", "2"], "--light-intensity needs --light"),
])
def test_bake_bad_light_parameters_name_the_field(run, tmp_path, pair, args, message):
    result = run("bake", pair, "-o", tmp_path / "ao.exr", *args)
    assert result.returncode == 2
    assert message in result.stderr
