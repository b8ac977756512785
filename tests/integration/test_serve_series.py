"""Serving a series of timesteps end to end (issue 16): the real `vicinity serve` on a generated
multi-step LAMMPS dump. Welcome lists the steps as `vicinity info` does; SelectStep shows a step
whose frame equals `vicinity render --step K` byte for byte; the next steps are prefetched; REST
lists the steps and bakes one step or a range, and a baked step is shaded with its textures;
--follow picks up an appended step; bad input gets one clear error and the session goes on."""
import asyncio
import json
import pathlib
import re
import shutil
import subprocess
import time
import urllib.request

import pytest

import serve_support as ss

W, H = 96, 72
EYE, TARGET, UP, FOV = (0.4, -2.4, 1.6), (0.0, 0.0, 0.45), (0, 0, 1), 40.0
COUNT = 3072  # gen cylinder -n 3000 fills whole rings
STEPS = 5


@pytest.fixture(scope="module")
def series(tmp_path_factory, vicinity_bin):
    path = tmp_path_factory.mktemp("series") / "run.lammpstrj"
    subprocess.run([vicinity_bin, "gen", "cylinder", "-n", "3000", "--steps", str(STEPS), "-o", str(path)], check=True,
                   capture_output=True)
    return path


@pytest.fixture(scope="module")
def server(vicinity_bin, series):
    s = ss.ServeProcess(vicinity_bin, "--scene", series, "--listen", "127.0.0.1:0", "--threads", "2", "--live-ao", "off")
    yield s
    assert s.stop() == 0


def get_json(server, path):
    with urllib.request.urlopen(server.http + path, timeout=30) as r:
        return r.status, json.loads(r.read())


def post_json(server, path, body):
    request = urllib.request.Request(server.http + path, data=json.dumps(body).encode(), method="POST",
                                     headers={"content-type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=60) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def select_step(k):
    m = ss.pb().ClientMessage()
    m.select_step.index = k
    return m.SerializeToString()


async def session(server):
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(W, H))
    welcome = await c.recv_kind("welcome")
    await c.send(ss.quality(True))
    return c, welcome


async def show(c, k, seq):
    """Selects step k; returns its StepShown and the first final frame of it."""
    await c.send(select_step(k))
    shown = await c.recv_kind("step_shown", predicate=lambda s: s.step.index == k)
    await c.send(ss.camera(seq, EYE, TARGET, UP, FOV))
    frame = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == seq and f.step == k and f.final)
    return shown, frame


def render_step(run, series, tmp_path, k, *extra):
    return ss.render_cli(run, series, tmp_path / f"step{k}.png", (W, H), EYE, TARGET, UP, FOV, "--step", k, *extra)


def test_welcome_lists_the_steps_as_info_does(server, series, run):
    info = json.loads(run("info", series, "--json").stdout)

    async def go():
        c, w = await session(server)
        await c.close()
        return w

    w = asyncio.run(go())
    assert w.HasField("series")
    assert w.series.series_id == "run" and w.scene_id == "run@0"
    assert w.series.step == 0 and not w.series.follow
    assert w.series.step_cache_bytes == 1024 << 20
    assert [(s.index, s.timestep, s.count) for s in w.series.steps] == \
        [(s["index"], s["timestep"], s["count"]) for s in info["steps"]]
    assert [s.timestep for s in w.series.steps] == [100 * k for k in range(STEPS)]


def test_a_selected_step_renders_as_the_cli_renders_that_step(server, series, run, tmp_path):
    async def go():
        c, _ = await session(server)
        out = [await show(c, 3, 1), await show(c, 1, 2)]
        await c.close()
        return out

    (shown3, f3), (shown1, f1) = asyncio.run(go())
    assert shown3.scene_id == "run@3" and shown3.step.timestep == 300 and shown3.step.count == COUNT
    assert not shown3.textures.available
    got3, got1 = ss.decode_frame(f3), ss.decode_frame(f1)
    assert got3 == render_step(run, series, tmp_path, 3)
    assert got1 == render_step(run, series, tmp_path, 1)
    assert got3 != got1, "every particle moves between steps: the frames differ"


def test_the_next_steps_are_prefetched_and_shared_between_sessions(server):
    async def go():
        a, _ = await session(server)
        shown, _ = await show(a, 2, 1)
        # Stepping forward: step 3 and 4 were loaded while step 2 was shown.
        for _ in range(100):
            _, metrics = None, urllib.request.urlopen(server.http + "/metrics", timeout=10).read().decode()
            if re.search(r'vicinity_step_cache_steps\{series="run"\} ([3-9]|\d\d)', metrics):
                break
            await asyncio.sleep(0.05)
        ahead, _ = await show(a, 3, 2)
        b, _ = await session(server)
        shared, _ = await show(b, 3, 1)
        await a.close()
        await b.close()
        return shown, ahead, shared, metrics

    shown, ahead, shared, metrics = asyncio.run(go())
    assert ahead.prefetched and ahead.load_ms == 0
    assert shared.prefetched, "a step another session shows is in memory"
    assert "vicinity_step_cache_limit_bytes" in metrics


def test_bad_step_indices_get_a_clear_error_and_the_session_goes_on(server):
    async def go():
        c, _ = await session(server)
        await c.send(select_step(STEPS))
        err = await c.recv_kind("error")
        shown, frame = await show(c, 1, 5)
        await c.close()
        return err, shown, frame

    err, shown, frame = asyncio.run(go())
    assert err.code == ss.pb().INVALID_VALUE and err.field == "select_step.index"
    assert f"no step {STEPS}: the series has {STEPS} steps (0..{STEPS - 1})" in err.message
    assert shown.step.index == 1 and frame.step == 1


def test_rest_lists_the_series_and_its_steps(server, series):
    status, scenes = get_json(server, "/api/v1/scenes")
    assert status == 200
    entry = next(s for s in scenes["scenes"] if s["id"] == "run")
    assert entry["series"] == {"id": "run", "step": 0, "steps": STEPS, "follow": False}
    assert entry["count"] == COUNT
    status, steps = get_json(server, "/api/v1/scenes/run/steps")
    assert status == 200 and steps["series"] == "run" and not steps["problems"]
    assert [(s["index"], s["scene"], s["timestep"], s["count"]) for s in steps["steps"]] == \
        [(k, f"run@{k}", 100 * k, COUNT) for k in range(STEPS)]
    status, step = get_json(server, "/api/v1/scenes/run@4")
    assert status == 200 and step["id"] == "run@4" and step["series"]["step"] == 4
    with pytest.raises(urllib.error.HTTPError) as missing:
        urllib.request.urlopen(server.http + "/api/v1/scenes/run@99", timeout=10)
    assert missing.value.code == 404


def wait_done(server, job_id, timeout=120):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        _, job = get_json(server, f"/api/v1/bakes/{job_id}")
        if job["state"] in ("done", "failed", "cancelled"):
            return job
        time.sleep(0.2)
    raise AssertionError(f"bake {job_id} did not finish")


def test_a_baked_step_is_shaded_with_its_textures_and_others_say_they_have_none(server, series, run, tmp_path):
    params = {"samples": 9, "resolution": 8}
    status, job = post_json(server, "/api/v1/bakes", {"scene": "run@2", "params": params})
    assert status == 202 and job["scene"] == "run@2"
    job = wait_done(server, job["id"])
    assert job["state"] == "done", job

    async def go():
        c, _ = await session(server)
        await c.send(ss.shading(ao=True))
        out = [await show(c, 2, 1), await show(c, 3, 2)]
        await c.close()
        return out

    (baked, f2), (plain, _) = asyncio.run(go())
    assert baked.textures.available and baked.textures.bake_id == job["id"] and baked.textures.resolution == 8
    assert not plain.textures.available
    exr = tmp_path / "step2.exr"
    with urllib.request.urlopen(server.http + f"/api/v1/bakes/{job['id']}/result", timeout=30) as r:
        exr.write_bytes(r.read())
    assert ss.decode_frame(f2) == render_step(run, series, tmp_path, 2, "--textures", exr)


def test_a_range_of_steps_is_one_bake_each_and_a_bad_range_queues_nothing(server):
    status, body = post_json(server, "/api/v1/bakes", {"scene": "run", "steps": {"first": 0, "last": 1},
                                                       "params": {"samples": 4, "resolution": 4}})
    assert status == 202, body
    assert [j["scene"] for j in body["bakes"]] == ["run@0", "run@1"]
    assert len({j["key"] for j in body["bakes"]}) == 2
    status, problem = post_json(server, "/api/v1/bakes", {"scene": "run", "steps": {"first": 3, "last": STEPS}})
    assert status == 400 and problem["field"] == "steps.last"
    status, problem = post_json(server, "/api/v1/bakes", {"scene": "run", "steps": {"first": 2, "last": 1}})
    assert status == 400 and problem["field"] == "steps.last"


def test_follow_picks_up_an_appended_step(vicinity_bin, series, tmp_path):
    growing = tmp_path / "growing.lammpstrj"
    text = series.read_text()
    blocks = text.split("ITEM: TIMESTEP\n")[1:]
    growing.write_text("ITEM: TIMESTEP\n" + "ITEM: TIMESTEP\n".join(blocks[:3]))
    s = ss.ServeProcess(vicinity_bin, "--scene", growing, "--follow", "--listen", "127.0.0.1:0", "--threads", "2",
                        "--live-ao", "off")
    try:
        async def go():
            c, w = await session(s)
            assert w.series.follow and len(w.series.steps) == 3
            with growing.open("a") as f:
                f.write("ITEM: TIMESTEP\n" + blocks[3])
            update = await c.recv_kind("series_steps", timeout=20)
            shown, frame = await show(c, 3, 1)
            late, w2 = await session(s)
            await c.close()
            await late.close()
            return update, shown, frame, w2

        update, shown, frame, w2 = asyncio.run(go())
        assert update.series_id == "growing" and not update.message
        assert [st.timestep for st in update.steps] == [0, 100, 200, 300]
        assert shown.step.timestep == 300 and frame.step == 3
        assert len(w2.series.steps) == 4

        # The simulation restarts: the file is replaced by a shorter one. The sessions are told
        # why the list changed, and keep being served.
        async def replaced():
            c, _ = await session(s)
            shorter = tmp_path / "shorter.lammpstrj"
            shorter.write_text("ITEM: TIMESTEP\n" + "ITEM: TIMESTEP\n".join(blocks[:2]))
            shorter.replace(growing)
            update = await c.recv_kind("series_steps", timeout=20)
            shown, frame = await show(c, 1, 7)
            await c.close()
            return update, shown, frame

        update, shown, frame = asyncio.run(replaced())
        assert [st.timestep for st in update.steps] == [0, 100]
        assert "growing.lammpstrj" in update.message and "replaced" in update.message, update.message
        assert shown.step.timestep == 100 and frame.step == 1
    finally:
        assert s.stop() == 0


def test_a_step_that_does_not_load_is_named_and_the_session_stays_on_its_step(vicinity_bin, series, tmp_path):
    broken = tmp_path / "broken.lammpstrj"
    text = series.read_text()
    blocks = text.split("ITEM: TIMESTEP\n")[1:]
    # Step 1's first atom line is damaged; the header scan still lists it.
    lines = blocks[1].split("\n")
    lines[8] = "1 x 0 0 0.1"
    blocks[1] = "\n".join(lines)
    broken.write_text("ITEM: TIMESTEP\n" + "ITEM: TIMESTEP\n".join(blocks))
    s = ss.ServeProcess(vicinity_bin, "--scene", broken, "--listen", "127.0.0.1:0", "--threads", "2", "--live-ao", "off",
                        "--prefetch", "0")
    try:
        async def go():
            c, _ = await session(s)
            await c.send(select_step(1))
            err = await c.recv_kind("error")
            shown, frame = await show(c, 2, 1)
            await c.close()
            return err, shown, frame

        err, shown, frame = asyncio.run(go())
        assert err.code == ss.pb().UNAVAILABLE and err.field == "select_step.index"
        assert "step 1 does not load" in err.message and "broken.lammpstrj:" in err.message, err.message
        assert shown.step.index == 2 and frame.step == 2
    finally:
        assert s.stop() == 0
