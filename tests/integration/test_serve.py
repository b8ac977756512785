"""The render server end to end: the real `vicinity serve` on a free port, python websockets as
the client. Frames are compared with `vicinity render` of the same camera and settings,
byte for byte (lossless codec)."""
import asyncio
import gzip
import http.client
import json
import math
import os
import re
import socket
import subprocess
import time
import urllib.error
import urllib.request

import pytest
import websockets
from PIL import Image

import rest_support as rs
import serve_support as ss

W, H = 160, 120
EYE, TARGET, UP, FOV = (0.3, -2.6, 0.9), (0.0, 0.05, 0.0), (0, 0, 1), 38.0


@pytest.fixture(scope="module")
def scene(tmp_path_factory, vicinity_bin):
    import subprocess
    path = tmp_path_factory.mktemp("serve") / "small.ply"
    subprocess.run([vicinity_bin, "gen", "fireball", "-n", "20000", "-o", str(path)], check=True, capture_output=True)
    return path


@pytest.fixture(scope="module")
def serve_bin(vicinity_bin):
    """The binary to run `serve` with: VICINITY_SERVE_BIN (e.g. a sanitizer build) or the CLI's."""
    return os.environ.get("VICINITY_SERVE_BIN", vicinity_bin)


@pytest.fixture(scope="module")
def server(serve_bin, scene):
    s = ss.ServeProcess(serve_bin, "--scene", scene, "--listen", "127.0.0.1:0", "--threads", "2")
    yield s
    assert s.stop() == 0, "SIGTERM must shut the server down cleanly (exit 0)"


def run(coro):
    return asyncio.run(coro)


def render_cli(run_cli, scene, tmp_path, *extra, name="cli.png"):
    return ss.render_cli(run_cli, scene, tmp_path / name, (W, H), EYE, TARGET, UP, FOV, *extra)


async def ao_frame(c):
    """AO on and the test camera: the frame of that camera."""
    await c.send(ss.shading(ao=True))
    await c.send(ss.camera(1, EYE, TARGET, UP, FOV))
    return await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 1)


async def session(server, still=True, width=W, height=H):
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(width, height))
    welcome = await c.recv_kind("welcome")
    if still:
        await c.send(ss.quality(True))
    return c, welcome


# ---- handshake ----

def test_welcome_matches_info(server, scene, run):
    info = json.loads(run("info", scene, "--json").stdout)

    async def go():
        c, w = await session(server)
        m = ss.pb().ClientMessage()
        m.ping.client_time = 12.5
        await c.send(m.SerializeToString())
        pong = await c.recv_kind("pong")
        await c.close()
        return w, pong

    w, pong = asyncio.run(go())
    assert pong.client_time == 12.5 and pong.server_time > 0
    g = lambda v: float(f"{v:.9g}")  # info --json prints %.9g
    assert w.protocol_version == 1
    assert w.count == info["count"]
    assert [g(w.bounds.min.x), g(w.bounds.min.y), g(w.bounds.min.z)] == info["bounds"]["lo"]
    assert [g(w.bounds.max.x), g(w.bounds.max.y), g(w.bounds.max.z)] == info["bounds"]["hi"]
    assert [a.name for a in w.attributes] == [a["name"] for a in info["attributes"]]
    for a, b in zip(w.attributes, info["attributes"]):
        assert g(a.min) == b["stats"]["min"] and g(a.max) == b["stats"]["max"]
    assert not w.textures.available
    assert w.limits.max_viewport_width == 3840 and w.limits.max_viewport_height == 2160
    assert w.limits.max_message_bytes == 65536


def test_protocol_version_mismatch_is_refused_clearly(server):
    async def go():
        c = await ss.Client.connect(server.ws)
        await c.send(ss.hello(W, H, version=99))
        err = await c.recv_kind("error")
        with pytest.raises(websockets.ConnectionClosed) as closed:
            await c.recv(timeout=10)
        return err, closed.value

    err, closed = asyncio.run(go())
    assert err.code == ss.pb().PROTOCOL_VERSION
    assert err.field == "hello.protocol_version"
    assert "protocol version 99 is not supported" in err.message and "version 1" in err.message
    assert closed.code == 1008


# ---- frames ----

def test_still_frame_equals_render_cli(server, scene, run, tmp_path):
    async def go():
        c, _ = await session(server)
        await c.send(ss.shading(attribute="temperature", colormap="magma", shadows=True))
        await c.send(ss.camera(7, EYE, TARGET, UP, FOV))
        f = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 7)
        await c.close()
        return f

    f = asyncio.run(go())
    assert (f.width, f.height, f.reduce, f.codec) == (W, H, 1, ss.pb().ZSTD_RGB)
    assert f.final
    assert f.timings.render_ms > 0
    expected = render_cli(run, scene, tmp_path, "--attribute", "temperature", "--colormap", "magma", "--shadows")
    got = ss.decode_frame(f)
    assert got == expected, f"{sum(a != b for a, b in zip(got, expected))} bytes differ"


def test_threshold_only_change_sends_only_an_overlay(server, scene, run, tmp_path):
    async def go():
        c, _ = await session(server)
        await c.send(ss.edges(True, 1.0))
        await c.send(ss.camera(1, EYE, TARGET, UP, FOV))
        frame = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 1)
        first = await c.recv_kind("edge_overlay")
        await c.send(ss.edges(True, 3.0))
        overlay = await c.recv_kind("edge_overlay")
        # Nothing else follows: no new Frame for a threshold-only change.
        extra = []
        try:
            while True:
                extra.append(await c.recv(timeout=0.7))
        except asyncio.TimeoutError:
            pass
        await c.close()
        return frame, first, overlay, extra

    frame, first, overlay, extra = asyncio.run(go())
    assert not [m for m in extra if m.WhichOneof("kind") == "frame"]
    assert overlay.frame_id == frame.frame_id and (overlay.width, overlay.height) == (W, H)
    rgb = ss.decode_frame(frame)
    for threshold, message in (("1", first), ("3", overlay)):
        expected = render_cli(run, scene, tmp_path, "--edges", "--edge-threshold", threshold, name=f"edges{threshold}.png")
        assert ss.composite(rgb, ss.decode_overlay(message)) == expected, f"threshold {threshold}"
    assert ss.decode_overlay(first) != ss.decode_overlay(overlay)


def test_crop_box_leaves_excluded_half_background(server, scene, run, tmp_path):
    box = ((-10, -10, -10), (0, 10, 10))  # keeps x <= 0: the left half of this view

    async def go():
        c, _ = await session(server)
        await c.send(ss.camera(1, (0, -3, 0), (0, 0, 0), (0, 0, 1), 40))
        full = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 1)
        await c.send(ss.crop(box=box))
        cropped = await c.recv_kind("frame", predicate=lambda f: f.frame_id > full.frame_id)
        await c.close()
        return full, cropped

    full, cropped = asyncio.run(go())
    a, b = ss.decode_frame(full), ss.decode_frame(cropped)
    assert a != b
    # Right of the centre (plus a particle's width) only particles with x > 0 can be seen.
    right = [b[3 * (y * W + x) + c] for y in range(H) for x in range(W // 2 + 4, W) for c in range(3)]
    assert set(right) == {255}
    right_full = [a[3 * (y * W + x) + c] for y in range(H) for x in range(W // 2 + 4, W) for c in range(3)]
    assert set(right_full) != {255}  # the full frame has particles there
    out = tmp_path / "crop.png"
    r = run("render", scene, "-o", out, "--size", f"{W}x{H}", "--eye", "0,-3,0", "--look-at", "0,0,0", "--up", "0,0,1",
            "--fov", "40", "--crop-box", "-10,-10,-10,0,10,10")
    assert r.returncode == 0, r.stderr
    assert b == Image.open(out).convert("RGB").tobytes()


def test_interactive_draft_then_lossless_refinement(server):
    async def go():
        c = await ss.Client.connect(server.ws)
        await c.send(ss.hello(W, H, codec=1, jpeg_quality=70))  # prefers JPEG while moving
        await c.recv_kind("welcome")
        await c.send(ss.camera(1, EYE, TARGET, UP, FOV))
        draft = await c.recv_kind("frame")
        final = await c.recv_kind("frame", predicate=lambda f: f.final, timeout=10)
        await c.close()
        return draft, final

    draft, final = asyncio.run(go())
    assert (draft.reduce, draft.width, draft.codec, draft.final) == (2, W // 2, ss.pb().JPEG, False)
    assert draft.payload[:2] == b"\xff\xd8"
    assert (final.reduce, final.width, final.codec, final.camera_seq) == (1, W, ss.pb().ZSTD_RGB, 1)


# ---- bad input ----

def test_bad_messages_get_errors_while_another_session_is_served(server):
    pbm = ss.pb()

    def raw(build):
        m = pbm.ClientMessage()
        build(m)
        return m.SerializeToString()

    bad = [
        (b"\xff\xff\xff\xff garbage", pbm.MALFORMED, ""),
        (b"\x0a" * (70 * 1024), pbm.TOO_LARGE, ""),
        (b"", pbm.UNKNOWN_MESSAGE, "kind"),
        (ss.camera(1, (math.nan, 0, 0), (0, 0, 0)), pbm.INVALID_VALUE, "camera.eye"),
        (ss.camera(1, (0, -3, 0), (0, math.inf, 0)), pbm.INVALID_VALUE, "camera.target"),
        (ss.camera(1, (0, -3, 0), (0, 0, 0), fov=0), pbm.INVALID_VALUE, "camera.fov_deg"),
        (ss.camera(1, (0, -3, 0), (0, 0, 0), fov=180), pbm.INVALID_VALUE, "camera.fov_deg"),
        (ss.camera(1, (0, -3, 0), (0, 0, 0), up=(0, 1, 0)), pbm.INVALID_VALUE, "camera.up"),
        (ss.hello(0, 100), pbm.INVALID_VALUE, "hello.viewport"),
        (ss.hello(100000, 100), pbm.INVALID_VALUE, "hello.viewport"),
        (ss.crop(box=((1, 1, 1), (0, 0, 0))), pbm.INVALID_VALUE, "crop.box"),
        (ss.crop(attribute=("nope", 0, 1)), pbm.INVALID_VALUE, "crop.attribute.name"),
        (ss.shading(attribute="nope"), pbm.INVALID_VALUE, "shading.attribute"),
        (ss.shading(colormap="rainbow"), pbm.INVALID_VALUE, "shading.colormap"),
        (ss.edges(True, -1), pbm.INVALID_VALUE, "edges.threshold"),
        (ss.edges(True, 1, kernel=4), pbm.INVALID_VALUE, "edges.kernel"),
        (raw(lambda m: m.ParseFromString(b"\xfa\x01\x00")), pbm.UNKNOWN_MESSAGE, "kind"),  # unknown oneof field 31
    ]

    async def go():
        a, _ = await session(server)
        b, _ = await session(server)
        await b.send(ss.camera(100, EYE, TARGET))
        await b.recv_kind("frame", predicate=lambda f: f.camera_seq == 100)
        results = []
        for i, (data, code, field) in enumerate(bad):
            await a.send(data)
            err = await a.recv_kind("error", timeout=10)
            results.append((err.code, err.field, code, field, err.message))
            await b.send(ss.camera(101 + i, EYE, (0, 0, 0.001 * i)))
            await b.recv_kind("frame", predicate=lambda f, s=101 + i: f.camera_seq == s, timeout=10)
        # The session that sent garbage still works.
        await a.send(ss.camera(5, EYE, TARGET))
        f = await a.recv_kind("frame", predicate=lambda f: f.camera_seq == 5)
        await a.close()
        await b.close()
        return results, f

    results, f = asyncio.run(go())
    for got_code, got_field, code, field, message in results:
        assert (got_code, got_field) == (code, field), message
        assert message
    assert f.width == W


def test_client_closing_mid_render_does_not_disturb_others(server):
    async def go():
        for i in range(5):
            gone = await ss.Client.connect(server.ws)
            await gone.send(ss.hello(1280, 720))
            await gone.send(ss.quality(True))
            await gone.send(ss.camera(1, EYE, TARGET))
            await asyncio.sleep(0.01 * i)
            gone.ws.transport.abort()  # no close handshake, a render in flight
        c, _ = await session(server)
        await c.send(ss.camera(9, EYE, TARGET))
        f = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 9)
        await c.close()
        return f

    assert asyncio.run(go()).width == W
    assert server.proc.poll() is None


def test_slow_client_does_not_grow_server_memory(server):
    """A client that sends camera after camera but never reads: coalescing and the one-output
    rule keep the server's RSS within 48 MiB of where it was, and a second client keeps
    getting frames meanwhile."""
    big_w, big_h = 640, 480

    async def go():
        slow = await ss.Client.connect(server.ws, max_queue=1, read_limit=2 ** 12, write_limit=2 ** 12)
        await slow.send(ss.hello(big_w, big_h))
        await slow.recv_kind("welcome")
        await slow.send(ss.quality(True))
        fast, _ = await session(server)
        await fast.send(ss.camera(1, EYE, TARGET))
        await fast.recv_kind("frame")
        # Warm up: the slow session renders once and its socket fills.
        for i in range(20):
            await slow.send(ss.camera(i, EYE, (0, 0, 0.01 * i)))
        await asyncio.sleep(1.0)
        before = server.rss_kib()
        received = 0
        t0 = time.monotonic()
        i = 0
        while time.monotonic() - t0 < 4.0:
            for _ in range(20):
                i += 1
                await slow.send(ss.camera(1000 + i, (0.3 + 0.001 * (i % 100), -2.6, 0.9), TARGET))
            await fast.send(ss.camera(2000 + i, (0.3, -2.6, 0.9 + 0.001 * (i % 50)), TARGET))
            await fast.recv_kind("frame", predicate=lambda f, s=2000 + i: f.camera_seq == s, timeout=10)
            received += 1
        after = server.rss_kib()
        slow.ws.transport.abort()
        await fast.close()
        return before, after, received, i

    before, after, received, sent = asyncio.run(go())
    assert sent > 200
    assert received >= 5, "the other client must keep getting frames"
    metrics = get(server.http + "/metrics")[2].decode()
    coalesced = float(re.search(r"^vicinity_requests_coalesced_total (\S+)$", metrics, re.M).group(1))
    assert coalesced > sent / 2, "the unread client's cameras must coalesce, not render"
    print(f"RSS before {before} KiB, after {after} KiB, {sent} camera messages unread, {received} frames to the other client")
    assert after - before < 48 * 1024, f"RSS grew from {before} to {after} KiB"


# ---- HTTP ----

def get(url, headers=None):
    req = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def raw_get(server, path):
    """A request line sent as is (clients normalise '..' away)."""
    with socket.create_connection((server.host, server.port), timeout=10) as s:
        s.sendall(f"GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
        data = b""
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            data += chunk
    return int(data.split(b" ", 2)[1])


@pytest.fixture(scope="module")
def web_server(serve_bin, scene, tmp_path_factory):
    root = tmp_path_factory.mktemp("site")
    web = root / "web"
    (web / "assets").mkdir(parents=True)
    (web / "index.html").write_text("<!doctype html><title>t</title>")
    (web / "assets" / "app.js").write_text("console.log('plain')")
    (web / "assets" / "app.js.gz").write_bytes(gzip.compress(b"console.log('gz')"))
    (web / "style.css").write_text("body{}")
    (web / "mod.mjs").write_text("export {}")
    (web / "data.json").write_text("{}")
    (root / "secret.txt").write_text("secret")
    (web / "link.txt").symlink_to(root / "secret.txt")
    s = ss.ServeProcess(serve_bin, "--scene", scene, "--listen", "127.0.0.1:0", "--web", web)
    yield s
    assert s.stop() == 0


def test_static_files_mime_and_gzip(web_server):
    base = web_server.http
    status, headers, body = get(base + "/")
    assert status == 200 and headers["content-type"].startswith("text/html") and b"<title>t" in body
    assert get(base + "/style.css")[1]["content-type"].startswith("text/css")
    assert get(base + "/mod.mjs")[1]["content-type"].startswith("text/javascript")
    assert get(base + "/data.json")[1]["content-type"] == "application/json"
    status, headers, body = get(base + "/assets/app.js")
    assert status == 200 and body == b"console.log('plain')" and "content-encoding" not in {k.lower() for k in headers}
    status, headers, body = get(base + "/assets/app.js", {"Accept-Encoding": "gzip"})
    assert status == 200 and headers.get("content-encoding") == "gzip" and gzip.decompress(body) == b"console.log('gz')"
    assert headers["content-type"].startswith("text/javascript")
    assert get(base + "/missing.js")[0] == 404


def test_static_files_on_one_keep_alive_connection(web_server):
    """Browsers fetch a page's assets over reused connections: each response must be its own."""
    conn = http.client.HTTPConnection(web_server.host, web_server.port, timeout=10)
    try:
        for path, body, mime in [("/", b"<!doctype html><title>t</title>", "text/html"), ("/style.css", b"body{}", "text/css"),
                                 ("/assets/app.js", b"console.log('plain')", "text/javascript"),
                                 ("/missing.js", None, "application/problem+json"), ("/style.css", b"body{}", "text/css")]:
            conn.request("GET", path)
            r = conn.getresponse()
            data = r.read()
            assert r.getheader("content-type").startswith(mime), (path, r.getheader("content-type"))
            if body is not None:
                assert r.status == 200 and data == body, (path, r.status, data)
    finally:
        conn.close()


def test_static_traversal_is_refused(web_server):
    for path in ["/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt", "/%2e%2e%2fsecret.txt",
                 "/assets/%2e%2e/%2e%2e/secret.txt", "/..%5csecret.txt", "/link.txt", "/%252e%252e/secret.txt"]:
        assert raw_get(web_server, path) in (403, 404), path
    assert get(web_server.http + "/link.txt")[0] == 403  # a symlink out of --web


def test_api_placeholder_and_metrics(server):
    status, headers, body = get(server.http + "/api/v1/jobs")
    assert status == 404 and headers["content-type"] == "application/problem+json"
    assert json.loads(body)["status"] == 404

    async def go():
        c, _ = await session(server)
        await c.send(ss.camera(1, EYE, TARGET))
        await c.recv_kind("frame")
        await c.close()

    asyncio.run(go())
    status, headers, body = get(server.http + "/metrics")
    assert status == 200 and headers["content-type"].startswith("text/plain; version=0.0.4")
    values = {}
    for line in body.decode().splitlines():
        if line.startswith("#"):
            assert re.match(r"^# (HELP|TYPE) (vicinity|process)_\w+ ", line), line
            continue
        m = re.match(r'^((?:vicinity|process)_\w+)(\{(le|quantile)="([^"]+)"\})? (\S+)$', line)
        assert m, line
        values[m.group(1) + (m.group(2) or "")] = float(m.group(5))
    assert values["vicinity_frames_sent_total"] >= 1
    assert values["vicinity_bytes_sent_total"] > 0
    buckets = [v for k, v in values.items() if k.startswith("vicinity_render_seconds_bucket")]
    assert buckets == sorted(buckets) and buckets[-1] == values["vicinity_render_seconds_count"] >= 1
    assert "vicinity_encode_seconds_count" in values and "vicinity_sessions" in values
    # What a load test reads (tests/load): the session's camera-to-frame latency, the scrape-time
    # gauges and the process' own CPU and memory.
    assert values["vicinity_motion_to_photon_seconds_count"] >= 1
    assert values["vicinity_render_queue_depth"] >= 0 and values["vicinity_render_threads"] >= 1
    assert "vicinity_session_frames_count" in values and "vicinity_session_fps_fairness" in values
    assert values["process_cpu_seconds_total"] > 0
    assert values["process_resident_memory_bytes"] >= 10 * 2**20  # the scene and its BVH at least
    assert values["vicinity_peak_resident_memory_bytes"] >= values["process_resident_memory_bytes"]


def test_token_is_enforced(serve_bin, scene):
    s = ss.ServeProcess(serve_bin, "--scene", scene, "--listen", "127.0.0.1:0", "--token", "t0ken")
    try:
        assert get(s.http + "/")[0] == 401
        assert get(s.http + "/metrics")[0] == 401
        assert get(s.http + "/", {"Authorization": "Bearer wrong"})[0] == 401
        assert get(s.http + "/", {"Authorization": "Bearer t0ken"})[0] == 200
        assert get(s.http + "/metrics?token=t0ken")[0] == 200

        async def ws(url, **kw):
            c = await ss.Client.connect(url, **kw)
            await c.send(ss.hello(W, H))
            w = await c.recv_kind("welcome")
            await c.close()
            return w

        with pytest.raises(websockets.InvalidStatusCode) as refused:
            asyncio.run(ws(s.ws))
        assert refused.value.status_code == 401
        assert asyncio.run(ws(s.ws + "?token=t0ken")).count > 0
        assert asyncio.run(ws(s.ws, extra_headers={"Authorization": "Bearer t0ken"})).count > 0
    finally:
        assert s.stop() == 0


def test_non_loopback_address_needs_a_token(run, scene):
    r = run("serve", "--scene", scene, "--listen", "0.0.0.0:0", timeout=30)
    assert r.returncode != 0 and "--token" in r.stderr


def test_textures_apply_only_to_their_crop(serve_bin, run, tmp_path):
    scene = tmp_path / "tiny.ply"
    textures = tmp_path / "tiny-ao.exr"
    crop_arg = "-1,-1,-1,1,1,0.1"
    assert run("gen", "fireball", "-n", "3000", "-o", scene).returncode == 0
    r = run("bake", scene, "--crop-box", crop_arg, "-o", textures, "--resolution", "4", "--samples", "9")
    assert r.returncode == 0, r.stderr
    # Without live AO (test_live_ao.py has it): the other crop then has no AO at all.
    s = ss.ServeProcess(serve_bin, "--scene", scene, "--crop-box", crop_arg, "--textures", textures, "--listen", "127.0.0.1:0",
                        "--live-ao", "off")
    try:
        async def go():
            c, welcome = await session(s)
            with_ao = await ao_frame(c)
            await c.send(ss.crop())  # every particle: the textures do not apply
            status = await c.recv_kind("status")
            plain = await c.recv_kind("frame", predicate=lambda f: f.frame_id > with_ao.frame_id)
            await c.close()
            return welcome, with_ao, status, plain

        welcome, with_ao, status, plain = asyncio.run(go())
    finally:
        assert s.stop() == 0
    assert welcome.textures.available and welcome.textures.crop.startswith("box ")
    assert "ao unavailable" in status.text
    fields = {f.key: f.value for f in status.fields}
    assert fields["ao"] == "unavailable" and fields["crop"] == "all" and fields["textures_crop"] == welcome.textures.crop
    expected = render_cli(run, scene, tmp_path, "--crop-box", crop_arg, "--textures", textures, name="ao.png")
    assert ss.decode_frame(with_ao) == expected
    assert ss.decode_frame(plain) == render_cli(run, scene, tmp_path, name="plain.png")


def served_ao_frame(serve_bin, scene, textures, *extra):
    """The AO frame of the test camera from a `serve --scene SCENE --textures TEXTURES EXTRA...`."""
    s = ss.ServeProcess(serve_bin, "--scene", scene, "--textures", textures, *extra, "--listen", "127.0.0.1:0", "--live-ao", "off")
    try:
        async def go():
            c, _ = await session(s)
            frame = await ao_frame(c)
            await c.close()
            return frame

        return asyncio.run(go())
    finally:
        assert s.stop() == 0


def baked_scene(run, tmp_path, kind):
    """A 3000-particle `gen KIND` scene and its textures (9 samples, no cache): (scene, textures)."""
    scene = tmp_path / f"{kind}.ply"
    textures = tmp_path / "ao.exr"
    assert run("gen", kind, "-n", "3000", "-o", scene).returncode == 0
    r = run("bake", scene, "-o", textures, "--samples", "9", "--texture-cache", "off")
    assert r.returncode == 0, r.stderr
    return scene, textures


def test_compact_texture_storage_draws_what_the_cli_draws(serve_bin, run, tmp_path):
    """serve --texture-storage compact keeps the scene's textures at 8x8 (textures/TextureSet.h):
    its frame is `render --texture-storage compact`'s byte for byte, and not the full storage's."""
    scene, textures = baked_scene(run, tmp_path, "fireball")
    frame = served_ao_frame(serve_bin, scene, textures, "--texture-storage", "compact")
    compact = render_cli(run, scene, tmp_path, "--textures", textures, "--texture-storage", "compact", name="compact.png")
    full = render_cli(run, scene, tmp_path, "--textures", textures, name="full.png")
    assert ss.decode_frame(frame) == compact
    assert compact != full
    assert (tmp_path / ".ao.exr.t1.c.vicinity-texset").exists() and (tmp_path / ".ao.exr.t1.vicinity-texset").exists()
    for command in (["render", scene, "--textures", textures, "-o", tmp_path / "x.png"], ["serve", "--scene", scene]):
        bad = run(*command, "--texture-storage", "8x8")
        assert bad.returncode == 2 and "--texture-storage must be full, compact or codebook, got '8x8'" in bad.stderr, (command, bad.stderr)


def test_codebook_texture_storage_draws_what_the_cli_draws_and_from_its_cache_too(serve_bin, run, tmp_path):
    """serve --texture-storage codebook (textures/TextureCodebook.h) on a lattice, whose particles
    share neighbourhoods: its frame is `render --texture-storage codebook`'s byte for byte, differs
    from the compact storage's (some particles are codewords), and the set kept in its own cache
    (.t1.cb) draws the same frame when read back."""
    scene, textures = baked_scene(run, tmp_path, "cylinder")
    frame = served_ao_frame(serve_bin, scene, textures, "--texture-storage", "codebook")
    cache = tmp_path / ".ao.exr.t1.cb.vicinity-texset"
    assert cache.exists()  # written by the server's load
    from_cache = render_cli(run, scene, tmp_path, "--textures", textures, "--texture-storage", "codebook", name="cached.png")
    decoded = render_cli(run, scene, tmp_path, "--textures", textures, "--texture-storage", "codebook", "--texture-cache", "off",
                         name="decoded.png")
    compact = render_cli(run, scene, tmp_path, "--textures", textures, "--texture-storage", "compact", "--texture-cache", "off",
                         name="compact.png")
    assert ss.decode_frame(frame) == decoded == from_cache
    assert decoded != compact


def test_a_compact_server_keeps_its_bake_results_cache_at_its_storage(vicinity_bin, tmp_path):
    """A bake job of a `serve --texture-storage compact` keeps the cache its sessions will read:
    the compact one (.t1.c.), not the full one."""
    scene = tmp_path / "fireball.ply"
    assert subprocess.run([vicinity_bin, "gen", "fireball", "-n", "2000", "-o", scene], capture_output=True).returncode == 0
    server = rs.RestServer(vicinity_bin, scene, tmp_path / "state", "--texture-storage", "compact", "--live-ao", "off")
    try:
        job = server.post("bakes", {"scene": "fireball", "params": {"samples": 4, "resolution": 8}}).json()
        server.wait_bake(job["id"], "done", timeout=60)
    finally:
        server.stop()
    names = sorted(p.name for p in (tmp_path / "state" / "results").iterdir())
    assert names == [f".{job['id']}.exr.t1.c.vicinity-texset", f"{job['id']}.exr"], names


def test_session_limit(serve_bin, scene):
    s = ss.ServeProcess(serve_bin, "--scene", scene, "--listen", "127.0.0.1:0", "--max-sessions", "1")
    try:
        async def go():
            first = await ss.Client.connect(s.ws)
            with pytest.raises(websockets.InvalidStatusCode) as refused:
                await ss.Client.connect(s.ws)
            await first.send(ss.hello(W, H))
            await first.recv_kind("welcome")
            await first.close()
            return refused.value.status_code

        assert asyncio.run(go()) == 503
    finally:
        assert s.stop() == 0
