"""Live AO end to end: the real `vicinity serve` bakes the vicinity shading of a session's crop in
memory while the session looks at it (docs/LIVE_AO.md). A python WebSocket client crops, looks
and waits; its frames are compared with `vicinity render --textures` of a `vicinity bake` of the
same crop, byte for byte, and the bake job the live bake becomes with the CLI's file."""
import asyncio
import re

import pytest

import rest_support as rs
import serve_support as ss

W, H = 120, 90
EYE, TARGET, UP, FOV = (1.1, -1.5, 1.6), (0.0, 0.0, 0.0), (0, 0, 1), 40.0
CUT = ((-1, -1, -1), (1, 1, 0.1))
CUT_ARG = "-1,-1,-1,1,1,0.1"
# Small live bakes, so the crop converges in seconds; the POST /bakes params that match them.
LIVE_ARGS = ("--live-ao-resolution", "8", "--live-ao-samples", "9", "--live-ao-probe", "2", "--threads", "2")
PARAMS = {"resolution": 8, "samples": 9, "hidden_probe": 2}


@pytest.fixture(scope="module")
def scene(tmp_path_factory, vicinity_bin):
    import subprocess
    path = tmp_path_factory.mktemp("live") / "live.ply"
    subprocess.run([vicinity_bin, "gen", "fireball", "-n", "4000", "-o", str(path)], check=True, capture_output=True)
    return path


def render_cli(run, scene, out, *extra):
    return ss.render_cli(run, scene, out, (W, H), EYE, TARGET, UP, FOV, *extra)


async def look_at_cut(server, ao=True):
    """A session that turns AO on, crops to the cut-away and looks at it, resting (STILL)."""
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(W, H))
    welcome = await c.recv_kind("welcome")
    await c.send(ss.quality(True))
    await c.send(ss.shading(ao=ao))
    await c.send(ss.crop(box=CUT))
    await c.send(ss.camera(1, EYE, TARGET, UP, FOV))
    return c, welcome


async def until_converged(c, timeout=120):
    """Frames until the session switched to the converged bake's textures, and the first frame after."""
    frames, textures = [], None
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout
    while True:
        m = await c.recv(max(0.01, deadline - loop.time()))
        kind = m.WhichOneof("kind")
        if kind == "textures":
            textures = m.textures
        elif kind == "frame":
            frames.append(m.frame)
            if textures is not None and m.frame.live_ao.state == "converged":
                return frames, textures


def test_live_ao_converges_to_the_cli_bake_and_becomes_a_done_job(vicinity_bin, scene, run, tmp_path):
    s = rs.RestServer(vicinity_bin, scene, tmp_path / "state", *LIVE_ARGS)
    try:
        async def go():
            c, welcome = await look_at_cut(s)
            frames, textures = await until_converged(c)
            await c.close()
            return welcome, frames, textures

        welcome, frames, textures = asyncio.run(go())
        # The Welcome says what live bakes bake, in the job key's words.
        assert welcome.live_ao.enabled
        assert welcome.live_ao.resolution == 8 and welcome.live_ao.samples == 9 and welcome.live_ao.hidden_probe == 2
        assert "resolution=8 samples=9 seed=0" in welcome.live_ao.params and "probe=2" in welcome.live_ao.params

        live = [f.live_ao for f in frames]
        assert all(f.HasField("live_ao") for f in frames), "every frame carries the live bake's state"
        assert all(l.particles in (0, live[-1].particles) for l in live)
        # Progress only goes up, to every visible particle converged; the frame of the converged
        # bake's textures says 100% and names the job.
        shown = [l.visible_converged for l in live if l.state == "baking"]
        assert shown == sorted(shown), shown
        assert live[-1].visible_converged == 1.0 and live[-1].converged == live[-1].particles
        assert live[-1].bake_id == textures.bake_id
        assert textures.available and textures.crop.startswith("box ") and re.fullmatch(r"[0-9a-f]{16}", textures.bake_id)

        # The sessions switch before the file is written: meanwhile the job is running, so
        # submitting that bake answers with it (and never queues a second bake) ...
        submit = {"scene": welcome.scene_id, "crop": {"box": {"min": list(CUT[0]), "max": list(CUT[1])}}, "params": PARAMS}
        r = s.post("bakes", submit)
        assert (r.status, r.json()["state"]) in ((202, "running"), (200, "done")), r
        assert r.json()["existing"] is True and r.json()["id"] == textures.bake_id
        # ... then it is a done job whose file is the CLI's, byte for byte ...
        expected, baked = rs.cli_bake(vicinity_bin, scene, tmp_path / "cli.exr", PARAMS, {"box": {"min": list(CUT[0]), "max": list(CUT[1])}})
        job = s.wait_bake(textures.bake_id, "done")
        assert job["particles_done"] == baked
        r = s.get(f"bakes/{textures.bake_id}/result")
        assert r.status == 200 and r.body == expected
        # ... and submitting it again answers with the done job at once.
        r = s.post("bakes", submit)
        assert r.status == 200, r
        assert r.json()["existing"] is True and r.json()["id"] == textures.bake_id and r.json()["state"] == "done"

        # The converged frame is `vicinity render --textures` of that file, byte for byte.
        cli = render_cli(run, scene, tmp_path / "ao.png", "--crop-box", CUT_ARG, "--textures", tmp_path / "cli.exr")
        assert ss.decode_frame(frames[-1]) == cli
        # And the live frames were shaded: the first differs from the unshaded view.
        plain = render_cli(run, scene, tmp_path / "plain.png", "--crop-box", CUT_ARG)
        assert ss.decode_frame(frames[-1]) != plain
    finally:
        assert s.stop() == 0


def test_two_sessions_on_one_crop_share_one_live_bake(vicinity_bin, scene, tmp_path):
    s = rs.RestServer(vicinity_bin, scene, tmp_path / "state", *LIVE_ARGS)
    try:
        async def go():
            (a, _), (b, _) = await look_at_cut(s), await look_at_cut(s)
            (_, ta), (_, tb) = await asyncio.gather(until_converged(a), until_converged(b))
            await a.close()
            await b.close()
            return ta, tb

        ta, tb = asyncio.run(go())
        assert ta.bake_id == tb.bake_id
        s.wait_bake(ta.bake_id, "done")  # its file is written after the sessions switched
        assert [j["id"] for j in s.bakes()] == [ta.bake_id]
        metrics = s.get("/metrics").body.decode()
        particles = int(re.search(r"^vicinity_live_textures_total (\d+)$", metrics, re.M).group(1))
        assert particles == s.bake(ta.bake_id)["particles_done"], "each particle baked once for both sessions"
    finally:
        assert s.stop() == 0


def test_a_crop_above_the_memory_limit_gets_a_status_and_no_ao(vicinity_bin, run, tmp_path):
    scene = tmp_path / "large.ply"  # its cut-away needs about 5 MiB of live textures and BVH
    assert run("gen", "fireball", "-n", "20000", "-o", scene).returncode == 0
    s = rs.RestServer(vicinity_bin, scene, tmp_path / "state", *LIVE_ARGS, "--live-ao-memory", "1")
    try:
        async def go():
            c, _ = await look_at_cut(s)
            status = await c.recv_kind("status", timeout=60)
            frame = await c.recv_kind("frame", predicate=lambda f: f.live_ao.state == "unavailable", timeout=60)
            await c.close()
            return status, frame

        status, frame = asyncio.run(go())
        assert "limit of 1 MiB" in status.text and "--live-ao-memory" in status.text, status.text
        assert {f.key: f.value for f in status.fields}["ao"] == "unavailable"
        assert frame.live_ao.message == status.text
        # Rendered without AO, never a crash: the unshaded view exactly.
        assert ss.decode_frame(frame) == render_cli(run, scene, tmp_path / "plain.png", "--crop-box", CUT_ARG)
        assert s.alive()
    finally:
        assert s.stop() == 0


def test_ao_off_starts_no_live_bake(vicinity_bin, scene, tmp_path):
    s = rs.RestServer(vicinity_bin, scene, tmp_path / "state", *LIVE_ARGS)
    try:
        async def go():
            c, _ = await look_at_cut(s, ao=False)
            frame = await c.recv_kind("frame")
            await asyncio.sleep(1.0)
            await c.close()
            return frame

        frame = asyncio.run(go())
        assert not frame.HasField("live_ao")
        metrics = s.get("/metrics").body.decode()
        assert re.search(r"^vicinity_live_bakes 0$", metrics, re.M), metrics
        assert re.search(r"^vicinity_live_steps_total 0$", metrics, re.M)
    finally:
        assert s.stop() == 0


def test_closing_the_session_mid_bake_stops_the_work(vicinity_bin, scene, tmp_path):
    s = rs.RestServer(vicinity_bin, scene, tmp_path / "state", "--threads", "2")  # full 16x16, 49-ray textures: minutes
    try:
        def steps():
            return int(re.search(r"^vicinity_live_steps_total (\d+)$", s.get("/metrics").body.decode(), re.M).group(1))

        async def go():
            c, _ = await look_at_cut(s)
            await c.recv_kind("frame", predicate=lambda f: f.live_ao.visible_estimated > 0, timeout=60)
            await c.close()

        asyncio.run(go())
        rs.wait_for(lambda: s.get("/metrics").status == 200, 5, "metrics")
        import time
        time.sleep(0.5)  # the close reaches the server; the running step stops within one task
        before = steps()
        time.sleep(1.5)
        assert steps() == before, "the live bake kept working for a closed session"
        assert s.bakes("done") == []
    finally:
        assert s.stop() == 0


def test_stand_ins_after_a_crop_change_are_shown_and_baked_again(vicinity_bin, scene, run, tmp_path):
    """serve --live-ao-reuse-beyond: after a crop change, the earlier crop's textures of the
    particles far from the change are shown at once as stand-ins (Frame.live_ao.provisional), and
    the bake still converges to the CLI's bake of the new crop, frame byte for byte."""
    narrower = ((-0.2, -1, -1), (1, 1, 0.1))
    s = rs.RestServer(vicinity_bin, scene, tmp_path / "state", *LIVE_ARGS, "--live-ao-reuse-beyond", "2")
    try:
        async def go():
            c, _ = await look_at_cut(s)
            await until_converged(c)
            await c.send(ss.crop(box=narrower))
            frames, textures = await until_converged(c)
            await c.close()
            return frames, textures

        frames, textures = asyncio.run(go())
        baking = [f.live_ao for f in frames if f.live_ao.state == "baking"]  # the new crop's (the old one had converged)
        particles = frames[-1].live_ao.particles
        provisional = {l.provisional for l in baking} | {frames[-1].live_ao.provisional}
        assert len(provisional) == 1 and 0 < next(iter(provisional)) < particles, (provisional, particles)
        assert all(l.reused == 0 for l in baking), "nothing is exact with unbounded rays"
        crop = {"box": {"min": list(narrower[0]), "max": list(narrower[1])}}
        rs.cli_bake(vicinity_bin, scene, tmp_path / "cli.exr", PARAMS, crop)
        cli = render_cli(run, scene, tmp_path / "ao.png", "--crop-box", "-0.2,-1,-1,1,1,0.1", "--textures", tmp_path / "cli.exr")
        assert ss.decode_frame(frames[-1]) == cli
        assert s.bake(textures.bake_id)["particles_done"] == particles
    finally:
        assert s.stop() == 0
    bad = run("serve", "--scene", scene, "--live-ao-reuse-beyond", "2", "--live-ao-max-distance", "4")
    assert bad.returncode == 2 and "--live-ao-reuse-beyond is for unbounded rays" in bad.stderr, bad.stderr
    for value, message in (("0", "must be > 0 (radii)"), ("-3", "must be > 0 (radii)"), ("nan", "must be a finite number, got 'nan'")):
        bad = run("serve", "--scene", scene, "--live-ao-reuse-beyond", value)
        assert bad.returncode == 2 and f"--live-ao-reuse-beyond {message}" in bad.stderr, (value, bad.stderr)
