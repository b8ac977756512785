"""Series of timesteps end to end (docs/FORMATS.md, "Series"): `vicinity gen --steps` writes a
multi-step dump and its numbered-files form, `info` lists the steps (text and JSON) and keeps an
index beside the file that the next run reuses, `render --step K` of the dump is byte for byte the
render of the K-th numbered file, and `bake --step K` bakes that step (its textures fit that
step's file and no other)."""
import json

import pytest

N = 2000
STEPS = 4


@pytest.fixture
def series(run, tmp_path):
    dump = tmp_path / "run.lammpstrj"
    result = run("gen", "cylinder", "-n", N, "--steps", STEPS, "-o", dump)
    assert result.returncode == 0, result.stderr
    assert f"wrote {STEPS} steps" in result.stdout
    frames = tmp_path / "frames"
    frames.mkdir()
    result = run("gen", "cylinder", "-n", N, "--steps", STEPS, "-o", frames / "frame_*.lammpstrj")
    assert result.returncode == 0, result.stderr
    return dump, frames


def test_info_lists_the_steps_and_keeps_an_index_it_reuses(run, series):
    dump, _ = series
    first = run("info", dump, "--json")
    assert first.returncode == 0, first.stderr
    info = json.loads(first.stdout)
    count = info["count"]                      # the single-step fields stay
    assert count > 0.9 * N and info["format"].startswith("lammps dump (timestep 0)")
    assert [s["timestep"] for s in info["steps"]] == [0, 100, 200, 300]
    assert [s["count"] for s in info["steps"]] == [count] * STEPS
    assert info["step"] == 0
    assert info["series"]["index"]["from_index"] is False
    index = dump.parent / ".run.lammpstrj.vicinity-index"
    assert info["series"]["index"]["path"] == str(index)
    assert index.exists()
    assert info["series"]["problems"] == []

    second = json.loads(run("info", dump, "--json").stdout)
    assert second["series"]["index"]["from_index"] is True
    assert second["steps"] == info["steps"]

    text = run("info", dump, "--step", "2")
    assert text.returncode == 0, text.stderr
    assert "steps       4 (listed from the index" in text.stdout
    assert "shown above: step 2" in text.stdout
    rows = [line.split() for line in text.stdout.splitlines() if line.startswith("  ") and line.split()[0].isdigit()]
    assert rows[-1] == ["3", "300", str(count)]


def test_info_of_a_pattern_lists_the_files(run, series):
    _, frames = series
    result = run("info", frames / "frame_*.lammpstrj", "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert [s["file"] for s in info["steps"]] == [str(frames / f"frame_{t}.lammpstrj") for t in ("000", "100", "200", "300")]
    assert (frames / ".frame_@.lammpstrj.vicinity-index").exists()


def test_render_step_k_equals_the_render_of_the_kth_file(run, tmp_path, series):
    dump, frames = series
    common = ["--size", "96x64", "--eye", "2,-2,1.5", "--look-at", "0,0,0.5", "--attribute", "height"]
    images = {}
    for name, source, extra in [("step", dump, ["--step", "2"]), ("timestep", dump, ["--timestep", "200"]),
                                ("file", frames / "frame_200.lammpstrj", []),
                                ("pattern", frames / "frame_*.lammpstrj", ["--step", "2"]),
                                ("other", dump, ["--step", "1"])]:
        out = tmp_path / f"{name}.png"
        result = run("render", source, "-o", out, *common, *extra)
        assert result.returncode == 0, result.stderr
        images[name] = out.read_bytes()
    assert images["step"] == images["file"] == images["timestep"] == images["pattern"]
    assert images["other"] != images["step"]  # the swirl moved the particles between steps 1 and 2


def test_bake_step_k_bakes_that_step(run, tmp_path, series):
    dump, frames = series
    out = tmp_path / "step2.exr"
    result = run("bake", dump, "--step", "2", "-o", out, "--samples", "4", "--resolution", "4")
    assert result.returncode == 0, result.stderr
    # The textures carry the scene's hash: they fit step 2's own file, and not step 1's.
    ok = run("render", frames / "frame_200.lammpstrj", "-o", tmp_path / "ok.png", "--textures", out, "--size", "32x24")
    assert ok.returncode == 0, ok.stderr
    wrong = run("render", frames / "frame_100.lammpstrj", "-o", tmp_path / "no.png", "--textures", out, "--size", "32x24")
    assert wrong.returncode == 1 and "baked for another scene" in wrong.stderr


def test_bake_a_range_of_steps_writes_each_steps_own_bake(run, tmp_path, series):
    dump, _ = series
    bake = ("--samples", "4", "--resolution", "4", "--quiet")
    result = run("bake", dump, "--steps", "1:2", "-o", tmp_path / "ao_%03d.exr", *bake)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.glob("ao_*.exr")) == ["ao_001.exr", "ao_002.exr"]
    for k in (1, 2):
        one = tmp_path / f"one{k}.exr"
        assert run("bake", dump, "--step", k, "-o", one, *bake).returncode == 0
        assert (tmp_path / f"ao_{k:03d}.exr").read_bytes() == one.read_bytes(), f"step {k}: the range's file is that step's bake"
    for args, message in ((["--steps", "1:2", "-o", tmp_path / "ao.exr"], "-o needs %d (e.g. ao_%03d.exr) or '*'"),
                          (["--steps", "2:9", "-o", tmp_path / "ao_*.exr"], "the series has 4 steps (0..3)"),
                          (["--steps", "2:1", "-o", tmp_path / "ao_*.exr"], "--steps needs A:B with 0 <= A <= B"),
                          (["--steps", "0:1", "--step", "1", "-o", tmp_path / "ao_*.exr"], "give one")):
        result = run("bake", dump, *args, *bake)
        assert result.returncode == 2 and message in result.stderr, (args, result.stderr)


@pytest.mark.parametrize("args,message", [
    (["--step", "4"], "no step 4; the series has 4 (0 to 3)"),
    (["--step", "1", "--timestep", "100"], "--step K and --timestep T both choose a step"),
    (["--step", "-1"], "--step must be 0 or more"),
])
def test_bad_steps_name_the_problem(run, tmp_path, series, args, message):
    dump, _ = series
    result = run("render", dump, "-o", tmp_path / "x.png", "--size", "16x16", *args)
    assert result.returncode != 0
    assert message in result.stderr


def test_a_truncated_last_step_is_reported_and_the_rest_lists(run, tmp_path, series):
    dump, _ = series
    cut = tmp_path / "cut.lammpstrj"
    data = dump.read_bytes()
    cut.write_bytes(data[: len(data) - len(data) // 8])  # half of the last step
    result = run("info", cut)
    assert result.returncode == 0, result.stderr
    assert "steps       3 (indexed in" in result.stdout
    assert f"problem     {cut}:" in result.stdout and "the file ends inside the step that begins at line" in result.stdout


def test_a_directory_of_mixed_formats_is_refused(run, tmp_path):
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    assert run("gen", "pair", "-o", mixed / "a_1.ply").returncode == 0
    assert run("gen", "pair", "-o", mixed / "a_2.csv").returncode == 0
    result = run("info", mixed)
    assert result.returncode != 0
    assert "a_2.csv: csv, but " in result.stderr and "every file of a series must have the same format" in result.stderr
