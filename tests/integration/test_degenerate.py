"""Degenerate but real-looking inputs (issue 15): repeated particles, all particles at one point,
a radius that makes every sphere overlap thousands. Each must give the right picture in bounded
time; the timeouts are generous (a 2-core machine shared with other builds), the assertions are
on pixels and counts."""
import asyncio
import json
import time

from PIL import Image

import rest_support as rs
import serve_support as ss

SIZE = "160x120"



def write_csv(path, rows):
    path.write_text("x,y,z,radius,temperature\n" + "".join(",".join(map(repr, r)) + "\n" for r in rows))
    return path


def fireball_rows(run, tmp_path, n=3000):
    """A small fireball's rows (x, y, z, radius, temperature) through the CLI's own CSV writer."""
    ply = tmp_path / "fireball.csv"
    r = run("gen", "fireball", "-n", n, "-o", ply)
    assert r.returncode == 0, r.stderr
    lines = ply.read_text().splitlines()
    header = lines[0].split(",")
    cols = [header.index(c) for c in ("x", "y", "z", "radius", "temperature")]
    return [tuple(float(line.split(",")[c]) for c in cols) for line in lines[1:]]


def info(run, path, *extra):
    r = run("info", path, "--json", *extra)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def render(run, path, out, *extra, timeout=120, attribute="temperature"):
    colour = ["--attribute", attribute] if attribute else []
    r = run("render", path, "-o", out, "--size", SIZE, *colour, "--shadows", *extra, timeout=timeout)
    assert r.returncode == 0, r.stderr
    return Image.open(out).convert("RGB").tobytes()


def test_repeated_particles_render_and_bake_as_the_file_without_them(run, tmp_path):
    rows = fireball_rows(run, tmp_path)
    plain = write_csv(tmp_path / "plain.csv", rows)
    twice = write_csv(tmp_path / "twice.csv", rows + rows)
    eight = write_csv(tmp_path / "eight.csv", rows * 8)
    assert info(run, plain)["duplicates"] == {"count": 0, "traced": True}
    assert info(run, twice)["duplicates"] == {"count": len(rows), "traced": False}
    assert info(run, eight)["duplicates"] == {"count": 7 * len(rows), "traced": False}
    assert info(run, eight, "--keep-duplicates")["duplicates"] == {"count": 7 * len(rows), "traced": True}
    text = run("info", twice).stdout
    assert f"duplicates  {len(rows)} (the same centre and radius as an earlier particle" in text

    expected = render(run, plain, tmp_path / "plain.png")
    assert render(run, twice, tmp_path / "twice.png") == expected
    assert render(run, eight, tmp_path / "eight.png") == expected
    # Kept, they are traced again: the same spheres, so the same picture where the copies agree
    # (every copy here has the first's temperature too).
    assert render(run, eight, tmp_path / "kept.png", "--keep-duplicates") == expected

    # Baked once: the duplicated file's textures are the plain file's (the first copies have the
    # same indices, hence the same rays), and shade the same pixels.
    bake = ["--resolution", "8", "--samples", "16", "--seed", "3"]
    for name, path in (("plain", plain), ("eight", eight)):
        r = run("bake", path, "-o", tmp_path / f"{name}.exr", *bake, timeout=300)
        assert r.returncode == 0, r.stderr
        assert f"baked {len(rows)} particles" in r.stdout
    shaded = render(run, plain, tmp_path / "plain-ao.png", "--textures", tmp_path / "plain.exr")
    assert render(run, eight, tmp_path / "eight-ao.png", "--textures", tmp_path / "eight.exr") == shaded
    assert shaded != expected


def test_particles_all_at_one_point_render_and_bake_one_sphere(run, tmp_path):
    one = write_csv(tmp_path / "one.csv", [(0.0, 0.0, 0.0, 1.0, 5.0)])
    pile = write_csv(tmp_path / "pile.csv", [(0.0, 0.0, 0.0, 1.0, 5.0)] * 20000)
    assert info(run, pile)["duplicates"]["count"] == 19999
    started = time.monotonic()
    assert render(run, pile, tmp_path / "pile.png", timeout=60) == render(run, one, tmp_path / "one.png")
    for inside in ("exact", "off"):
        r = run("bake", pile, "-o", tmp_path / f"pile-{inside}.exr", "--inside", inside, "--resolution", "16",
                "--samples", "49", timeout=60)
        assert r.returncode == 0, r.stderr
        assert "baked 1 particles" in r.stdout
    # One sphere's work: seconds, where 20,000 coincident spheres took minutes.
    assert time.monotonic() - started < 60


def test_a_radius_that_overlaps_thousands_bakes_exactly_in_bounded_time(run, tmp_path):
    cube = tmp_path / "cube.ply"
    assert run("gen", "random", "-n", "3000", "--radius", "0.5", "-o", cube).returncode == 0
    bake = ["--resolution", "8", "--samples", "16", "--seed", "5"]
    started = time.monotonic()
    culled = run("bake", cube, "-o", tmp_path / "culled.exr", *bake, timeout=300)
    assert culled.returncode == 0, culled.stderr
    assert time.monotonic() - started < 120
    traced = run("bake", cube, "-o", tmp_path / "traced.exr", *bake, "--no-culling", timeout=300)
    assert traced.returncode == 0, traced.stderr
    # Neighbour culling (capped at 256 neighbours per particle here) answers rays exactly: the
    # textures shade the picture as Embree alone does, up to a grazing ray.
    a = render(run, cube, tmp_path / "culled.png", "--textures", tmp_path / "culled.exr", attribute=None)
    b = render(run, cube, tmp_path / "traced.png", "--textures", tmp_path / "traced.exr", attribute=None)
    differing = sum(1 for x, y in zip(a, b) if abs(x - y) > 2)
    assert differing <= len(a) // 1000, differing


def camera_from(welcome, seq):
    m = ss.pb().ClientMessage()
    m.camera.CopyFrom(welcome.default_camera)
    m.camera.seq = seq
    return m.SerializeToString()


def metric(server, name):
    for line in server.get("/metrics").body.decode().splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    raise AssertionError(f"no metric {name}")


async def frames_for(c, welcome, seconds, first_seq):
    """Camera after camera, each waiting for its frame, for `seconds`: how many frames came."""
    loop = asyncio.get_running_loop()
    end, seq, frames = loop.time() + seconds, first_seq, 0
    while loop.time() < end:
        await c.send(camera_from(welcome, seq))
        await c.recv_kind("frame", timeout=30, predicate=lambda f, s=seq: f.camera_seq == s)
        frames, seq = frames + 1, seq + 1
    return frames


def test_a_stalled_scene_is_cancelled_and_timed_out_while_another_session_keeps_its_frames(vicinity_bin, run, tmp_path):
    """The coincident scene kept as 20,000 spheres (--keep-duplicates) takes about 100 s per
    1280x720 frame on 2 cores. While one session renders it, another on a normal scene keeps its
    frame rate; a new crop cancels the stalled render at once; a frame past the deadline fails
    with RENDER_FAILED; and shutdown does not wait for the render."""
    data = tmp_path / "data"
    data.mkdir()
    assert run("gen", "fireball", "-n", "20000", "-o", data / "fireball.ply").returncode == 0
    pile = write_csv(tmp_path / "pile.csv", [(0.0, 0.0, 0.0, 1.0, 5.0)] * 20000)
    server = rs.RestServer(vicinity_bin, pile, tmp_path / "state", "--keep-duplicates", "--frame-deadline", "8",
                           "--threads", "2", "--live-ao", "off", data=data)
    try:
        fireball = server.post("scenes", {"path": "fireball.ply"}).json()

        async def go():
            b = await ss.Client.connect(server.ws)
            await b.send(ss.hello(160, 120))
            await b.recv_kind("welcome")
            await b.send(ss.quality(True))
            await b.send(ss.select_scene(fireball["id"]))
            b_welcome = await b.recv_kind("welcome")
            alone = await frames_for(b, b_welcome, 2.0, 1)

            a = await ss.Client.connect(server.ws)
            await a.send(ss.hello(1280, 720))
            a_welcome = await a.recv_kind("welcome")
            await a.send(ss.quality(True))
            await a.send(camera_from(a_welcome, 1))  # the stalled render starts
            await asyncio.sleep(0.5)
            busy = await frames_for(b, b_welcome, 2.0, 1000)

            # A new crop makes the render in flight useless: it stops, and the new crop's frame
            # (nothing selected: background) comes long before the deadline.
            stopped_before = metric(server, "vicinity_renders_stopped_total")
            sent = time.monotonic()
            await a.send(ss.crop(box=((5, 5, 5), (6, 6, 6))))
            empty = await a.recv_kind("frame", timeout=30)
            cancel_s = time.monotonic() - sent
            stopped_after = metric(server, "vicinity_renders_stopped_total")
            errors_before = [m for m in a.seen if m.WhichOneof("kind") == "error"]

            # Back to everything: this render runs into the deadline.
            sent = time.monotonic()
            await a.send(ss.crop())
            error = await a.recv_kind("error", timeout=60)
            deadline_s = time.monotonic() - sent
            b_after = await frames_for(b, b_welcome, 1.0, 2000)

            await a.send(camera_from(a_welcome, 2))  # stalled again, for the shutdown below
            await asyncio.sleep(0.5)
            return alone, busy, empty, cancel_s, stopped_before, stopped_after, errors_before, error, deadline_s, b_after

        alone, busy, empty, cancel_s, stopped_before, stopped_after, errors_before, error, deadline_s, b_after = asyncio.run(go())
        print(f"frames in 2 s alone {alone}, beside the stalled render {busy}; cancel {cancel_s:.2f} s, deadline error after {deadline_s:.1f} s")
        assert alone >= 4, alone
        # The other session keeps most of its rate (it shares 2 cores with the stalled render).
        assert busy >= max(2, alone // 4), (alone, busy)
        assert b_after >= 1
        assert cancel_s < 4.0, cancel_s
        assert empty.width == 1280 and empty.height == 720
        assert stopped_after >= stopped_before + 1
        assert errors_before == []  # a cancelled render says nothing
        assert error.code == ss.pb().RENDER_FAILED, error
        assert "frame exceeded the 8 s deadline" in error.message, error.message
        assert 7.0 < deadline_s < 40.0, deadline_s
        started = time.monotonic()
    finally:
        code = server.stop(timeout=30)
    assert code == 0
    assert time.monotonic() - started < 15, "shutdown waited for the stalled render"


def test_a_radius_that_looks_wrong_is_reported_by_info_welcome_and_rest(vicinity_bin, run, tmp_path):
    blob = tmp_path / "blob.ply"
    assert run("gen", "random", "-n", "5000", "--radius", "0.5", "-o", blob).returncode == 0
    normal = tmp_path / "normal.ply"
    assert run("gen", "random", "-n", "5000", "-o", normal).returncode == 0
    warning = info(run, blob)["overlaps"]["radius_warning"]
    assert warning.startswith("the radius looks wrong: the median sphere overlaps at least 1000 others (more than 12)")
    assert info(run, normal)["overlaps"]["radius_warning"] is None
    assert f"warning     {warning}" in run("info", blob).stdout
    server = rs.RestServer(vicinity_bin, blob, tmp_path / "state", "--live-ao", "off")
    try:
        assert server.ok_json("scenes/blob")["radius_warning"] == warning

        async def go():
            c = await ss.Client.connect(server.ws)
            await c.send(ss.hello(64, 48))
            welcome = await c.recv_kind("welcome")
            await c.close()
            return welcome

        assert asyncio.run(go()).radius_warning == warning
    finally:
        assert server.stop() == 0


def test_spheres_buried_by_a_wrong_radius_are_left_out_of_what_renders_trace(vicinity_bin, run, tmp_path):
    """The CLI says how many spheres it left out (trace/HiddenSpheres.h; the unit tests show the
    pixels equal tracing every sphere), and the server's frames, from outside the blob and from a
    camera inside it (which traces every sphere again), equal the CLI's byte for byte."""
    blob = tmp_path / "blob.ply"
    assert run("gen", "random", "-n", "5000", "--radius", "0.5", "--seed", "3", "-o", blob).returncode == 0
    views = [((3.0, 2.5, 2.0), (0.5, 0.5, 0.5)), ((0.5, 0.5, 0.5), (1.0, 0.0, 0.3))]
    size = (160, 120)
    expected = []
    for k, (eye, target) in enumerate(views):
        out = tmp_path / f"cli{k}.png"
        args = ["render", blob, "-o", out, "--size", f"{size[0]}x{size[1]}", "--eye", ",".join(map(repr, eye)),
                "--look-at", ",".join(map(repr, target)), "--up", "0.0,0.0,1.0", "--fov", "40.0", "--shadows"]
        r = run(*args)
        assert r.returncode == 0, r.stderr
        left_out = int(r.stdout.split(" spheres lie inside others")[0].split()[-1])
        assert 2500 < left_out < 5000, r.stdout
        expected.append(Image.open(out).convert("RGB").tobytes())

    server = ss.ServeProcess(vicinity_bin, "--scene", blob, "--listen", "127.0.0.1:0", "--threads", "2", "--live-ao", "off")
    try:
        async def go():
            c = await ss.Client.connect(server.ws)
            await c.send(ss.hello(*size))
            await c.recv_kind("welcome")
            await c.send(ss.quality(True))
            await c.send(ss.shading(shadows=True))
            frames = []
            for seq, (eye, target) in enumerate(views, start=1):
                await c.send(ss.camera(seq, eye, target, (0, 0, 1), 40.0))
                frames.append(await c.recv_kind("frame", timeout=60, predicate=lambda f, s=seq: f.camera_seq == s and f.final))
            await c.close()
            return frames

        frames = asyncio.run(go())
    finally:
        assert server.stop() == 0
    for k, f in enumerate(frames):
        got = ss.decode_frame(f)
        assert got == expected[k], f"view {k}: {sum(a != b for a, b in zip(got, expected[k]))} bytes differ"
