"""`vicinity render` end to end: a generated scene in, a PNG / OpenEXR file out, read back with
independent decoders (a small PNG reader here, the OpenEXR magic and header), values checked."""
import struct
import zlib

import pytest


def read_png(path):
    """Minimal PNG decoder for 8-bit RGB non-interlaced images (what vicinity writes)."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 2, 0)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = 3 * width
    rows, previous = [], bytearray(stride)
    for y in range(height):
        filter_type = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b = previous[i]
            c = previous[i - 3] if i >= 3 else 0
            if filter_type == 1:
                line[i] = (line[i] + a) & 255
            elif filter_type == 2:
                line[i] = (line[i] + b) & 255
            elif filter_type == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif filter_type == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        previous = line
    return width, height, rows


def pixel(rows, x, y):
    return tuple(rows[y][3 * x:3 * x + 3])


@pytest.fixture
def sphere_file(run, tmp_path):
    path = tmp_path / "sphere.ply"
    assert run("gen", "sphere", "-o", path).returncode == 0
    return path


def test_render_png_shows_the_sphere_on_the_background(run, tmp_path, sphere_file):
    out = tmp_path / "sphere.png"
    result = run("render", sphere_file, "-o", out, "--size", "64x48", "--eye", "0,0,6", "--look-at", "0,0,0",
                 "--up", "0,1,0", "--background", "0,0,1", "--colour", "1,0,0", "--ambient", "1", "--light", "0,0,1")
    assert result.returncode == 0, result.stderr
    assert "64x48, 1 of 1 particles" in result.stdout
    width, height, rows = read_png(out)
    assert (width, height) == (64, 48)
    assert pixel(rows, 0, 0) == (0, 0, 255)                # background
    r, g, b = pixel(rows, 32, 24)                          # the sphere, lit head-on: red, saturated
    assert r == 255 and g == 0 and b == 0


def test_render_edges_darken_the_silhouette_only_when_on(run, tmp_path, sphere_file):
    plain, edged = tmp_path / "plain.png", tmp_path / "edges.png"
    common = ["--size", "64x48", "--eye", "0,0,6", "--look-at", "0,0,0", "--up", "0,1,0"]
    assert run("render", sphere_file, "-o", plain, *common).returncode == 0
    assert run("render", sphere_file, "-o", edged, "--edges", *common).returncode == 0
    _, _, a = read_png(plain)
    _, _, b = read_png(edged)
    changed = [(x, y) for y in range(48) for x in range(64) if pixel(a, x, y) != pixel(b, x, y)]
    assert len(changed) > 40                     # a ring around the silhouette
    assert all(pixel(b, x, y) == (0, 0, 0) for x, y in changed)
    assert pixel(a, 32, 24) == pixel(b, 32, 24)  # the sphere's face is untouched


def test_render_exr_is_an_openexr_file_with_depth(run, tmp_path, sphere_file):
    out = tmp_path / "sphere.exr"
    result = run("render", sphere_file, "-o", out, "--size", "32x32")
    assert result.returncode == 0, result.stderr
    data = out.read_bytes()
    assert data[:4] == b"\x76\x2f\x31\x01"       # OpenEXR magic number
    for channel in (b"R\x00", b"G\x00", b"B\x00", b"Z\x00"):
        assert channel in data[:400]             # the channel list in the header


def test_render_crop_and_colouring(run, tmp_path):
    scene = tmp_path / "pair.ply"
    assert run("gen", "pair", "-o", scene).returncode == 0
    out = tmp_path / "crop.png"
    result = run("render", scene, "-o", out, "--size", "40x20", "--crop-attribute", "index:1:1",
                 "--attribute", "index", "--colormap", "magma", "--shadows", "--supersample", "2")
    assert result.returncode == 0, result.stderr
    assert "1 of 2 particles" in result.stdout


def test_render_shadows_of_a_cut_away_ball_do_not_abort(run, tmp_path):
    """Found by the load test (tests/load): shadow rays of a cut-away 200k fireball aborted in
    Debian's Embree on garbage in a partial packet's unused lanes (assertion in occluded)."""
    scene = tmp_path / "fireball.ply"
    assert run("gen", "fireball", "-n", "200000", "-o", scene).returncode == 0
    for top in ("0.1517", "0.3034"):
        out = tmp_path / f"cut-{top}.png"
        result = run("render", scene, "-o", out, "--size", "640x360", "--shadows",
                     "--crop-box", f"-0.5054,-0.5064,-0.5058,0.5061,0.5061,{top}")
        assert result.returncode == 0, result.stderr
        assert out.stat().st_size > 0


def test_render_frames_the_crop_by_default(run, tmp_path):
    """The peptide's ALA atoms sit near (1, 1, 1) nm, its GLY N at (-12, -1, 100): framed, the crop
    fills the image; with --frame scene the far atom shrinks it to a few pixels."""
    import pathlib
    gro = pathlib.Path(__file__).resolve().parents[2] / "server" / "src" / "scene" / "testdata" / "gro_peptide_triclinic.gro"
    covered = {}
    for frame in ("crop", "scene"):
        out = tmp_path / f"{frame}.png"
        result = run("render", gro, "-o", out, "--size", "64x48", "--crop-attribute", "resname:ALA", "--frame", frame,
                     "--up-axis", "y")
        assert result.returncode == 0, result.stderr
        assert "5 of 6 particles" in result.stdout
        _, _, rows = read_png(out)
        covered[frame] = sum(pixel(rows, x, y) != (255, 255, 255) for y in range(48) for x in range(64))
    assert covered["crop"] > 250  # of 3072 pixels (376 when written)
    assert covered["scene"] < 20  # sub-pixel atoms (0 when written)
    bad = run("render", gro, "-o", tmp_path / "x.png", "--up-axis", "w")
    assert bad.returncode == 2 and "--up-axis must be x, y, z, -x, -y or -z, got 'w'" in bad.stderr


@pytest.mark.parametrize("args,message", [
    (["--size", "0x10"], "image size"),
    (["--size", "big"], "--size needs WxH"),
    (["--colormap", "rainbow"], "unknown --colormap 'rainbow'"),
    (["--attribute", "speed"], "no attribute 'speed'"),
    (["--crop-attribute", "index:2"], "--crop-attribute needs NAME:LO:HI"),
    (["--crop-attribute", "index:a,b"], "crop: attribute 'index' is numeric, not categorical"),
    (["--frame", "all"], "--frame must be crop or scene, got 'all'"),
    (["--crop-attribute", "speed:0:1"], "no attribute 'speed'"),
    (["--edges", "--edge-kernel", "4"], "edge kernel must be 3 or 5"),
    (["--eye", "0,0,0", "--look-at", "0,0,0"], "eye and the look-at point coincide"),
    (["--reduce", "3"], "reduced resolution must be 1, 2 or 4"),
])
def test_render_bad_options_name_the_problem(run, tmp_path, args, message):
    scene = tmp_path / "pair.ply"
    assert run("gen", "pair", "-o", scene).returncode == 0
    result = run("render", scene, "-o", tmp_path / "x.png", *args)
    assert result.returncode in (1, 2)
    assert message in result.stderr
    assert not (tmp_path / "x.png").exists()
