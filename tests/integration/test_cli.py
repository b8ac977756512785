"""The `vicinity` command line end to end: generators -> files -> loaders -> info.

These cross the app, scene and base modules through the real binary and real files, and check
what a user sees: exit codes, the one-line error naming file, line and field, and the values.
"""
import json
import math
import pathlib
import struct

import pytest


def info(run, path, *extra):
    result = run("info", path, "--json", *extra)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


@pytest.mark.parametrize("kind,count", [("random", 3000), ("fireball", 3000), ("cylinder", 3000)])
@pytest.mark.parametrize("ext", ["ply", "csv"])
def test_generated_files_load_back(run, tmp_path, kind, count, ext):
    out = tmp_path / f"{kind}.{ext}"
    gen = run("gen", kind, "-n", count, "-o", out, "--seed", 4)
    assert gen.returncode == 0, gen.stderr
    written = int(gen.stdout.split()[1])
    described = info(run, out)
    assert described["count"] == written
    assert abs(written - count) <= 0.06 * count
    lo, hi = described["bounds"]["lo"], described["bounds"]["hi"]
    r = described["radius"]["stats"]["max"]
    assert all(-0.5 - r - 1e-6 <= v <= 1.0 + r + 1e-6 for v in lo + hi)  # every generator fits [-0.5, 1]
    assert not described["radius"]["per_particle"]
    assert described["radius"]["stats"]["min"] > 0
    assert described["attributes"], "generators attach attributes for colour maps"
    assert described["memory_bytes"] == written * 4 * (3 + len(described["attributes"]))


def test_generated_ply_is_a_standard_binary_ply(run, tmp_path):
    """Read the file with a hand-written PLY reader, not ours: the header and records must match."""
    out = tmp_path / "pair.ply"
    assert run("gen", "pair", "--distance", 2.5, "--radius", 0.5, "-o", out).returncode == 0
    data = out.read_bytes()
    header, body = data.split(b"end_header\n", 1)
    lines = header.decode().splitlines()
    assert lines[:2] == ["ply", "format binary_little_endian 1.0"]
    assert "element vertex 2" in lines
    props = [l.split()[2] for l in lines if l.startswith("property")]
    assert props == ["x", "y", "z", "radius", "index"]
    records = [struct.unpack_from("<5f", body, 20 * i) for i in range(2)]
    assert records[0] == (-1.25, 0.0, 0.0, 0.5, 0.0)
    assert records[1] == (1.25, 0.0, 0.0, 0.5, 1.0)
    assert len(body) == 40


def test_lammps_dump_timesteps(run, tmp_path):
    dump = tmp_path / "water.lammpstrj"
    blocks = []
    for step, n in ((0, 3), (50, 2)):
        rows = "".join(f"{i + 1} {1 + i % 2} {0.1 * i} 0.5 0.5 {0.25 + step}\n" for i in range(n))
        blocks.append(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n"
                      f"ITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ATOMS id type xs ys zs q\n{rows}")
    dump.write_text("".join(blocks))
    first = info(run, dump)
    assert first["count"] == 3
    assert first["format"] == "lammps dump (timestep 0)"
    assert [a["name"] for a in first["attributes"]] == ["id", "type", "q"]
    assert math.isclose(first["bounds"]["lo"][0] + first["radius"]["stats"]["min"], 0.0, abs_tol=1e-6)
    second = info(run, dump, "--timestep", 50)
    assert second["count"] == 2
    missing = run("info", dump, "--timestep", 7)
    assert missing.returncode == 1
    assert "no timestep 7; the file has timesteps 0, 50" in missing.stderr


TESTDATA = pathlib.Path(__file__).resolve().parents[2] / "server" / "src" / "scene" / "testdata"


def test_lammps_data_file_box_unwrap_and_atom_style(run, tmp_path):
    data = TESTDATA / "lammps_data_full_triclinic.data"
    described = info(run, data)
    assert described["format"] == "lammps data (atom style full)"
    assert described["count"] == 6
    assert described["box"] == {"origin": [0, -1, 0], "a": [12.5, 0, 0], "b": [2.5, 12, 0], "c": [0, -1, 10]}
    assert [a["name"] for a in described["attributes"]] == ["id", "mol", "type", "q", "ix", "iy", "iz"]
    assert described["radius"]["per_particle"] and math.isclose(described["radius"]["stats"]["max"], 1.52, rel_tol=1e-6)
    unwrapped = info(run, data, "--unwrap")
    assert math.isclose(unwrapped["bounds"]["hi"][2], 15.0 + 1.20, rel_tol=1e-6)  # atom 5 moved up by c
    ambiguous = tmp_path / "six.data"
    ambiguous.write_text("title\n\n2 atoms\n1 atom types\n\nAtoms\n\n1 1 1 0 0 0\n2 1 1 3 0 0\n")
    refused = run("info", ambiguous)
    assert refused.returncode == 1
    assert f"{ambiguous}:8: field 'Atoms': 6 columns and no 'Atoms # style' comment" in refused.stderr
    assert info(run, ambiguous, "--atom-style", "charge")["count"] == 2
    bad_style = run("info", ambiguous, "--atom-style", "hybrid")
    assert bad_style.returncode == 1 and "--atom-style 'hybrid' is not one of atomic" in bad_style.stderr


def test_gro_labels_frames_and_label_crop(run, tmp_path):
    gro = TESTDATA / "gro_water_ions_two_frames.gro"
    described = info(run, gro)
    labels = {a["name"]: a.get("labels") for a in described["attributes"]}
    assert labels["element"] == ["O", "H", "Na", "Cl"]
    assert labels["resname"] == ["SOL", "NA", "CL"]
    assert labels["vx"] is None
    assert "positions in nm, as in the file" in described["notes"]
    assert info(run, gro, "--model", "2")["format"] == "gro (frame 2)"
    missing = run("info", gro, "--model", "3")
    assert missing.returncode == 1 and f"{gro}: no model 3; the file has 2 frame(s)" in missing.stderr
    out = tmp_path / "water.png"
    rendered = run("render", gro, "-o", out, "--size", "40x30", "--attribute", "element", "--crop-attribute", "element:O,H")
    assert rendered.returncode == 0, rendered.stderr
    assert "3 of 5 particles" in rendered.stdout
    unknown = run("render", gro, "-o", out, "--crop-attribute", "element:Zz")
    assert unknown.returncode == 1
    assert "crop: attribute 'element' has no label 'Zz' (its labels: O, H, Na, Cl)" in unknown.stderr


@pytest.mark.parametrize(
    "name,content,expected",
    [
        ("bad.csv", "x,y,z\n1,2,3\n4,oops,6\n", "bad.csv:3: field 'y': not a number: 'oops'"),
        ("nan.csv", "x,y,z,radius\n1,2,3,1\n4,5,nan,1\n", "nan.csv:3: field 'z': position is nan"),
        ("neg.csv", "x,y,z,radius\n1,2,3,-2\n", "neg.csv:2: field 'radius': radius must be positive, got -2"),
        ("nohdr.csv", "1,2,3\n", "nohdr.csv:1: field 'x': missing column"),
        ("empty.xyz", "", "empty.xyz: empty file"),
        ("trunc.ply", "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                      "end_header\n1 2 3\n", "file ends after 1 of the 5 vertices"),
    ],
)
def test_bad_input_gives_one_line_naming_file_line_and_field(run, tmp_path, name, content, expected):
    path = tmp_path / name
    path.write_text(content)
    result = run("info", path)
    assert result.returncode == 1
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert expected in lines[0]


def test_drop_invalid_counts_what_it_dropped(run, tmp_path):
    path = tmp_path / "mixed.csv"
    path.write_text("x,y,z,radius\n0,0,0,1\ninf,0,0,1\n2,0,0,0\n3,0,0,1\n")
    assert run("info", path).returncode == 1
    described = info(run, path, "--drop-invalid")
    assert described["count"] == 2
    assert any("dropped 2 invalid particle(s) of 4" in n for n in described["notes"])


def test_usage_errors_exit_2_and_list_options(run, tmp_path):
    result = run("gen", "random", "-n", 10, "-o", tmp_path / "x.ply", "--radios", 1)
    assert result.returncode == 2
    assert "unknown option '--radios'" in result.stderr and "--radius" in result.stderr
    assert run("gen", "teapot", "-o", tmp_path / "x.ply").returncode == 2
    assert run("frobnicate").returncode == 2
    assert run("info", tmp_path / "x.ply", "--format", "obj").returncode == 2
    help_text = run("info", "--help")
    assert help_text.returncode == 0 and "--timestep" in help_text.stdout


def test_missing_file_and_unwritable_output(run, tmp_path):
    missing = run("info", tmp_path / "nope.ply")
    assert missing.returncode == 1 and "nope.ply: no such file" in missing.stderr
    unwritable = run("gen", "sphere", "-o", tmp_path / "no-such-dir" / "s.ply")
    assert unwritable.returncode == 1 and "no-such-dir/s.ply" in unwritable.stderr
