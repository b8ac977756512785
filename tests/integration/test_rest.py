"""The REST API (proto/openapi.yaml, issue 6) end to end: the real `vicinity serve` with a state
directory and a data directory on a free port, http.client as the client. Every result file is
compared with a `vicinity bake` of the same parameters byte for byte, and every frame with a
`vicinity render` of the same view (lossless codec).

Scenes: `small` (a ~2000-particle fireball, the startup scene; its bakes take well under a
second) and, in the data directory, `big` (a ~20,000-particle fireball, loaded by POST /scenes;
`LONG` bakes of it run for minutes on 2 cores and are always cancelled, `MEDIUM` ones for a few
seconds)."""
import asyncio
import json
import pathlib
import re
import sqlite3
import subprocess
import time

import pytest
from PIL import Image

import rest_support as rs
import serve_support as ss
from rest_support import MISSING, assert_problem

SMALL_N, BIG_N = 2000, 20000
FAST = {"resolution": 8, "samples": 9}                  # small: ~0.3 s
MEDIUM = {"resolution": 8, "samples": 36}               # big: a few seconds on one thread
LONG = {"resolution": 16, "samples": 1024}              # big: many minutes; always cancelled
KILLED = {"resolution": 8, "samples": 16}               # big: about 1.5 s on one thread; killed while it runs
BOX = {"min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 0.1]}
W, H = 160, 120
EYE, TARGET = (0.3, -2.6, 0.9), (0.0, 0.05, 0.0)
# Render workers, and one bake thread: LONG bakes stay long, MEDIUM ones take seconds and push progress.
THREADS = ("--threads", "2", "--bake-threads", "1")


# ---- fixtures ----

def gen(binary, kind, n, path, *extra):
    r = subprocess.run([binary, "gen", kind, *(["-n", str(n)] if n else []), "-o", str(path), *extra],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory, vicinity_bin):
    """The startup scene, and a data directory with loadable, unloadable and escaping entries."""
    root = tmp_path_factory.mktemp("rest")
    data, outside = root / "data", root / "outside"
    for d in (data / "sub", data / "sub2", data / "deep" / "er", outside):
        d.mkdir(parents=True)
    small = gen(vicinity_bin, "fireball", SMALL_N, root / "small.ply")
    gen(vicinity_bin, "fireball", BIG_N, data / "big.ply")
    gen(vicinity_bin, "random", 500, data / "sub" / "other.csv")
    gen(vicinity_bin, "pair", 0, data / "sub2" / "other.ply")          # the same stem: id "other-2"
    gen(vicinity_bin, "random", 50, data / "deep" / "er" / "odd name+1.csv")
    (data / "bad.csv").write_text("x,y,z,radius\n0,0,0,1\n1,2,oops,1\n")
    (data / "notes.md").write_text("not a scene\n")           # .txt would be a CSV: .md is not loadable
    gen(vicinity_bin, "sphere", 0, outside / "secret.ply")
    (data / "link-out.ply").symlink_to(outside / "secret.ply")
    (data / "escape").symlink_to(outside, target_is_directory=True)
    return {"root": root, "small": small, "data": data, "outside": outside, "big": data / "big.ply"}


@pytest.fixture(scope="module")
def server(vicinity_bin, files):
    # Without live AO: the WebSocket test's frames show exactly the textures it chose (test_live_ao.py has live AO).
    s = rs.RestServer(vicinity_bin, files["small"], files["root"] / "state", *THREADS, "--live-ao", "off", data=files["data"])
    yield s
    assert s.stop() == 0, "SIGTERM must shut the server down cleanly (exit 0), bakes or not\n" + s.log()


@pytest.fixture(scope="module")
def big(server):
    """The 20k scene, loaded from the data directory."""
    r = server.post("scenes", {"path": "big.ply"})
    assert r.status in (200, 201), r
    return r.json()


def info(run, path):
    r = run("info", path, "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def g(v):
    return float(f"{v:.9g}")  # info --json prints %.9g


def assert_scene_matches_info(scene, info_json, path):
    assert scene["count"] == info_json["count"]
    assert scene["source"] == str(pathlib.Path(path).resolve())
    assert [g(v) for v in scene["bounds"]["min"]] == info_json["bounds"]["lo"]
    assert [g(v) for v in scene["bounds"]["max"]] == info_json["bounds"]["hi"]
    assert [a["name"] for a in scene["attributes"]] == [a["name"] for a in info_json["attributes"]]
    for a, b in zip(scene["attributes"], info_json["attributes"]):
        assert (g(a["min"]), g(a["max"])) == (b["stats"]["min"], b["stats"]["max"]), a["name"]
    assert re.fullmatch(r"[0-9a-f]{16}", scene["hash"]), scene["hash"]
    assert scene["radius_warning"] == info_json["overlaps"]["radius_warning"]


def exr_attr(path, name):
    """A header attribute as `exrheader` (a stock OpenEXR reader) prints it."""
    from test_bake_cli import exr_header
    m = re.search(rf'^{re.escape(name)} \(type \w+\): "?([^"\n]*)"?$', exr_header(path), re.M)
    assert m, f"{name} not in the header of {path}"
    return m.group(1)


def submit(server, scene, params=None, crop=None, expect=202):
    body = {"scene": scene}
    if crop is not None:
        body["crop"] = crop
    if params is not None:
        body["params"] = params
    r = server.post("bakes", body)
    assert r.status == expect, r
    assert r.content_type.split(";")[0] == "application/json", r
    return r, r.json()


def results_dir(server):
    return server.state_dir / "results"


def temporaries(server):
    d = results_dir(server)
    return sorted(p.name for p in d.iterdir() if ".tmp-" in p.name) if d.exists() else []


def cancel_quietly(server, bake_id):
    r = server.delete(f"bakes/{bake_id}")
    assert r.status in (200, 202, 409), r
    server.wait_bake(bake_id, {"cancelled", "done", "failed"}, timeout=10)


# ---- health and scenes ----

def test_health(server):
    r = server.get("health")
    assert r.status == 200 and r.content_type.split(";")[0] == "application/json", r
    assert r.header("cache-control") == "no-store"
    h = r.json()
    assert h["status"] == "ok" and h["server"].startswith("vicinity ")
    assert isinstance(h["uptime_s"], (int, float)) and h["uptime_s"] >= 0
    assert h["scenes"] == len(server.ok_json("scenes")["scenes"])
    assert set(h["bakes"]) >= {"queued", "running"} and all(isinstance(v, int) for v in h["bakes"].values())
    later = server.ok_json("health")["uptime_s"]
    assert later >= h["uptime_s"]


def test_unknown_endpoint_is_a_404_problem(server):
    assert_problem(server.get("nope"), 404)
    assert_problem(server.get("scenes/small/extra"), 404)
    assert_problem(server.get("/api/v2/health"), 404)


def test_startup_scene_equals_info(server, files, run):
    scenes = server.ok_json("scenes")["scenes"]
    s = scenes[0]
    assert s["id"] == "small"
    assert_scene_matches_info(s, info(run, files["small"]), files["small"])
    assert s["textures"] == {"available": False, "crop": "", "resolution": 0}
    assert server.ok_json("scenes/small") == s
    assert_problem(server.get("scenes/nope"), 404)


def test_post_scene_from_data_dir(server, files, run):
    path = files["data"] / "sub" / "other.csv"
    r = server.post("scenes", {"path": "sub/other.csv"})
    assert r.status == 201, r
    s = r.json()
    assert s["id"] == "other"
    assert r.header("location") == "/api/v1/scenes/other"
    assert_scene_matches_info(s, info(run, path), path)
    assert server.ok_json("scenes/other") == s
    # The same file again, as given, normalised, or absolute inside --data: the same scene.
    for again in ("sub/other.csv", "./sub//other.csv", "sub2/../sub/other.csv", str(path)):
        r = server.post("scenes", {"path": again})
        assert r.status == 200, (again, r)
        assert r.json() == s, again
    # A file with the same stem gets "-2"; characters outside [A-Za-z0-9._-] become '_'.
    r = server.post("scenes", {"path": "sub2/other.ply"})
    assert r.status == 201, r
    assert r.json()["id"] == "other-2" and r.json()["count"] == 2
    r = server.post("scenes", {"path": "deep/er/odd name+1.csv"})
    assert r.status == 201, r
    assert r.json()["id"] == "odd_name_1" and r.json()["count"] == 50
    ids = [x["id"] for x in server.ok_json("scenes")["scenes"]]
    assert ids[0] == "small" and ids.index("other") < ids.index("other-2") < ids.index("odd_name_1")
    assert len(ids) == len(set(ids))
    assert server.ok_json("health")["scenes"] == len(ids)


@pytest.mark.parametrize("path,status", [
    ("../outside/secret.ply", 403),
    ("sub/../../outside/secret.ply", 403),
    ("link-out.ply", 403),                 # a symlink out of --data
    ("escape/secret.ply", 403),            # through a symlinked directory
    ("OUTSIDE_ABSOLUTE", 403),             # absolute, outside
    ("/etc/passwd", 403),
    ("missing.ply", 404),
    ("sub/missing.csv", 404),
])
def test_post_scene_path_refusals(server, files, path, status):
    if path == "OUTSIDE_ABSOLUTE":
        path = str(files["outside"] / "secret.ply")
    before = server.ok_json("scenes")["scenes"]
    assert_problem(server.post("scenes", {"path": path}), status, field="path")
    assert server.ok_json("scenes")["scenes"] == before


def test_post_scene_unparseable_file_names_file_and_line(server):
    before = server.ok_json("scenes")["scenes"]
    p = assert_problem(server.post("scenes", {"path": "bad.csv"}), 400, field="path")
    assert re.search(r"bad\.csv:3\b", p["detail"]) and "'z'" in p["detail"], p  # the loader's FILE:LINE: field 'z': ...
    assert server.ok_json("scenes")["scenes"] == before


def test_data_listing(server, files):
    # after test_post_scene_from_data_dir (module order): sub/other.csv and sub2/other.ply are loaded
    server.post("scenes", {"path": "sub/other.csv"})
    listing = server.ok_json("data")["files"]
    paths = [f["path"] for f in listing]
    assert paths == sorted(paths)
    expected = {"bad.csv", "big.ply", "sub/other.csv", "sub2/other.ply", "deep/er/odd name+1.csv"}
    assert set(paths) == expected, "every loadable regular file, nothing else (no .md, no symlink out of --data)"
    for f in listing:
        assert f["bytes"] == (files["data"] / f["path"]).stat().st_size, f
    by_path = {f["path"]: f for f in listing}
    assert by_path["sub/other.csv"]["scene"] == "other"
    assert by_path["bad.csv"]["scene"] is None


# ---- bakes: parity with the CLI ----

CASES = {
    "plain": (None, dict(FAST, seed=5)),
    "crop-box": ({"box": BOX}, dict(FAST, seed=1)),
    "light": (None, dict(FAST, light={"direction": [1.0, 0.0, 1.0], "intensity": 0.8})),
    "sky-max-distance-adaptive-probe": (None, {"resolution": 4, "samples": 25, "seed": 9,
                                               "background": {"kind": "sky", "up": [0.0, 1.0, 0.0], "top": 0.9, "bottom": 0.1},
                                               "max_distance": 3.5, "adaptive": {"tolerance": 0.05, "min_samples": 8},
                                               "hidden_probe": 4, "gamma": 1.5}),
    "attribute-back-faces": ({"attribute": {"name": "temperature", "min": 0.1, "max": 0.5}},
                             {"resolution": 4, "samples": 16, "inside": "back-faces", "back_face_fraction": 0.25,
                              "background": {"kind": "uniform", "value": 0.75}}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bake_result_equals_cli_bake(server, files, vicinity_bin, tmp_path, case):
    crop, params = CASES[case]
    r, b = submit(server, "small", params, crop)
    assert b["existing"] is False
    assert r.header("location") == f"/api/v1/bakes/{b['id']}" == b["url"]
    assert re.fullmatch(r"[0-9a-f]{16}", b["id"])
    assert b["state"] in ("queued", "running") and b["scene"] == "small" and "result_url" not in b
    rs.iso(b["created"])
    done = server.wait_bake(b["id"], {"done", "failed", "cancelled"}, timeout=60)
    assert done["state"] == "done", done
    assert done["progress"] == 1 and done["error"] == "" and done["cancel_requested"] is False
    assert done["result_url"] == f"/api/v1/bakes/{b['id']}/result"
    assert rs.iso(done["created"]) <= rs.iso(done["started"]) <= rs.iso(done["finished"])
    assert "existing" not in done
    assert done["rays"] > 0

    got = server.get(done["result_url"])
    assert got.status == 200, got
    assert got.content_type == "image/x-exr"
    assert got.header("content-disposition") == f'attachment; filename="{b["id"]}.exr"'
    expected, baked = rs.cli_bake(vicinity_bin, files["small"], tmp_path / "cli.exr", params, crop)
    assert done["particles_done"] == baked
    assert len(got.body) == len(expected) and got.body == expected, \
        f"the job's file differs from `vicinity bake {' '.join(rs.bake_cli_args(params, crop))}`"
    assert (results_dir(server) / f"{b['id']}.exr").read_bytes() == expected
    assert temporaries(server) == []
    # The canonical crop is the one the file records; the key is hash|crop|params.
    assert done["crop"] == exr_attr(tmp_path / "cli.exr", "vicinity.crop")
    scene_hash = server.ok_json("scenes/small")["hash"]
    assert done["key"].startswith(f"{scene_hash}|{done['crop']}|")
    assert exr_attr(tmp_path / "cli.exr", "vicinity.scene_hash") == scene_hash
    if crop is None:
        assert done["crop"] == "all"
    elif "box" in crop:
        assert done["crop"].startswith("box ")


def test_bake_params_are_normalised(server):
    r = server.post("bakes", {"scene": "small", "params": dict(FAST, seed=5)})  # as "plain" above: maybe done already
    assert r.status in (200, 202), r
    b = r.json()
    p = b["params"]
    assert p == {"resolution": 8, "samples": 9, "seed": 5, "background": {"kind": "uniform", "value": 1},
                 "gamma": 2, "max_distance": None, "adaptive": None, "hidden_probe": 0, "inside": "exact",
                 "back_face_fraction": 0.5, "light": None}, p
    assert b["key"].endswith("|all|resolution=8 samples=9 seed=5 background=uniform:1 gamma=2 max_distance=none "
                             "adaptive=off probe=0 inside=exact light=none"), b["key"]
    _, sky = submit(server, "small", {"resolution": 2, "samples": 4, "seed": 77,
                                      "background": {"kind": "sky"}, "light": {"direction": [0, 0, 2]},
                                      "adaptive": {"tolerance": 0.5, "min_samples": 2}}, expect=202)
    q = sky["params"]
    assert q["background"] == {"kind": "sky", "up": [0, 0, 1], "top": 1, "bottom": pytest.approx(0.2)}, q
    assert q["light"] == {"direction": [0, 0, 2], "intensity": 1}, q     # kept as given, not normalised
    assert q["adaptive"] == {"tolerance": 0.5, "min_samples": 2}, q
    server.wait_bake(sky["id"], "done", timeout=60)


# ---- dedup ----

def test_identical_request_returns_the_done_job(server):
    params = dict(FAST, seed=11)
    _, first = submit(server, "small", params)
    server.wait_bake(first["id"], "done")
    r, again = submit(server, "small", params, expect=200)
    assert again["id"] == first["id"] and again["existing"] is True and again["state"] == "done"
    # Written differently (member order, defaults spelled out, crop {}): the same content address.
    r = server.post("bakes", {"params": {"seed": 11, "gamma": 2.0, "light": None, "samples": 9, "resolution": 8,
                                         "inside": "exact", "background": {"kind": "uniform", "value": 1.0}},
                              "crop": {}, "scene": "small"})
    assert r.status == 200, r
    assert r.json()["id"] == first["id"] and r.json()["existing"] is True
    # A different seed is a different bake.
    _, other = submit(server, "small", dict(FAST, seed=12))
    assert other["id"] != first["id"] and other["existing"] is False
    server.wait_bake(other["id"], "done")
    assert len([b for b in server.bakes() if b["id"] == first["id"]]) == 1


def test_identical_request_joins_the_queued_or_running_job(server, big):
    _, long = submit(server, big["id"], dict(LONG, seed=21))
    try:
        r, again = submit(server, big["id"], dict(LONG, seed=21), expect=202)
        assert again["id"] == long["id"] and again["existing"] is True
        assert again["state"] in ("queued", "running")
        assert r.header("location") == f"/api/v1/bakes/{long['id']}"
        assert [b["id"] for b in server.bakes() if b["key"] == long["key"]] == [long["id"]]
    finally:
        cancel_quietly(server, long["id"])
    # Cancelled: the same request is baked afresh.
    _, fresh = submit(server, big["id"], dict(LONG, seed=21))
    assert fresh["id"] != long["id"] and fresh["existing"] is False
    cancel_quietly(server, fresh["id"])


def test_concurrent_identical_requests_make_one_job(server, big):
    """Eight clients at once with the same request: one job, the others join it (the queue's
    unique index on active keys, not luck)."""
    from concurrent.futures import ThreadPoolExecutor
    body = {"scene": big["id"], "params": dict(LONG, seed=25)}
    with ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(lambda _: server.post("bakes", body), range(8)))
    try:
        assert all(r.status == 202 for r in answers), answers
        ids = {r.json()["id"] for r in answers}
        assert len(ids) == 1, ids
        assert sorted(r.json()["existing"] for r in answers) == [False] + [True] * 7
        assert [b["id"] for b in server.bakes() if b["key"] == answers[0].json()["key"]] == list(ids)
    finally:
        for i in {r.json()["id"] for r in answers if r.status == 202}:
            cancel_quietly(server, i)


def test_one_keep_alive_connection_gets_every_answer(server):
    """A browser reuses its connection: errors with bodies must not leave bytes behind that
    confuse the next request on it."""
    import http.client
    c = http.client.HTTPConnection(server.host, server.port, timeout=10)
    try:
        sequence = [("POST", "bakes", b'{"scene": "nope"}', 404), ("POST", "bakes", b'{"scene": ', 400),
                    ("PUT", "bakes", b'{"x": 1}', 405), ("GET", "health", None, 200),
                    ("POST", "scenes", b'{"path": "../x"}', 403), ("DELETE", "bakes/0123456789abcdef", None, 404),
                    ("GET", "scenes/small", None, 200)]
        for method, path, body, status in sequence:
            c.request(method, f"/api/v1/{path}", body=body, headers={"Content-Type": "application/json"} if body else {})
            r = c.getresponse()
            data = r.read()
            assert r.status == status, (method, path, r.status, data[:200])
            json.loads(data)
    finally:
        c.close()


# ---- cancel ----

def test_cancel_running_job(server, big):
    _, b = submit(server, big["id"], dict(LONG, seed=31))
    running = server.wait_bake(b["id"], "running", timeout=30, predicate=lambda x: x["particles_done"] > 0)
    assert 0 < running["progress"] < 1 and running["rays"] > 0 and running["started"] is not None
    assert running["rays_per_second"] > 0
    assert running["eta_s"] is None or running["eta_s"] > 0
    assert running["finished"] is None and "result_url" not in running
    assert server.ok_json("health")["bakes"]["running"] == 1
    assert_problem(server.get(f"bakes/{b['id']}/result"), 409)   # not done yet
    assert b["id"] in [x["id"] for x in server.bakes("running")]

    t0 = time.monotonic()
    r = server.delete(f"bakes/{b['id']}")
    assert r.status == 202, r
    assert r.json()["cancel_requested"] is True and r.json()["state"] in ("running", "cancelled")
    cancelled = server.wait_bake(b["id"], {"cancelled", "done", "failed"}, timeout=5)
    latency = time.monotonic() - t0
    assert cancelled["state"] == "cancelled", cancelled
    assert latency < 2.0, f"a running bake must stop within about a second, took {latency:.2f} s"
    print(f"cancel latency {latency:.3f} s")
    assert cancelled["error"] and cancelled["finished"] is not None and "result_url" not in cancelled
    assert cancelled["particles_done"] < BIG_N
    assert not (results_dir(server) / f"{b['id']}.exr").exists()
    assert temporaries(server) == []
    assert_problem(server.get(f"bakes/{b['id']}/result"), 409, detail="cancelled")
    assert_problem(server.delete(f"bakes/{b['id']}"), 409, detail="cancelled")
    assert server.bake(b["id"])["state"] == "cancelled"


def test_cancel_queued_job(server, big):
    _, running = submit(server, big["id"], dict(LONG, seed=41))
    try:
        server.wait_bake(running["id"], "running", timeout=30)
        _, queued = submit(server, big["id"], dict(LONG, seed=42))
        assert server.bake(queued["id"])["state"] == "queued"       # one job runs at a time
        assert server.ok_json("health")["bakes"]["queued"] >= 1
        assert queued["id"] in [x["id"] for x in server.bakes("queued")]
        r = server.delete(f"bakes/{queued['id']}")
        assert r.status == 200, r
        assert r.json()["state"] == "cancelled" and r.json()["started"] is None
        assert server.bake(queued["id"])["state"] == "cancelled"
        assert server.bake(running["id"])["state"] == "running"     # the other job is untouched
    finally:
        cancel_quietly(server, running["id"])


def test_cancel_done_or_unknown_job(server):
    _, b = submit(server, "small", dict(FAST, seed=51))
    done = server.wait_bake(b["id"], "done")
    assert_problem(server.delete(f"bakes/{b['id']}"), 409, detail="done")
    assert server.bake(b["id"]) == done
    assert server.get(done["result_url"]).status == 200
    assert_problem(server.delete("bakes/0123456789abcdef"), 404)
    assert_problem(server.get("bakes/0123456789abcdef"), 404)
    assert_problem(server.get("bakes/0123456789abcdef/result"), 404)
    assert_problem(server.get("bakes/not-an-id"), 404)


def test_list_bakes_oldest_first_and_by_state(server):
    _, b = submit(server, "small", dict(FAST, seed=55))
    server.wait_bake(b["id"], "done")
    everything = server.bakes()
    assert everything[-1]["id"] == b["id"]
    created = [rs.iso(b["created"]) for b in everything]
    assert created == sorted(created)
    for state in ("queued", "running", "done", "failed", "cancelled"):
        subset = server.bakes(state)
        assert all(b["state"] == state for b in subset)
        assert [b["id"] for b in subset] == [b["id"] for b in everything if b["state"] == state]
    assert_problem(server.get("bakes?state=bogus"), 400, field="state")


# ---- bad input ----

def padded(body, size):
    raw = json.dumps(body).encode()
    return raw[:-1] + b" " * (size - len(raw)) + b"}"


BAD = [
    # (name, body bytes or JSON, content type, status, field or None (no field) or MISSING)
    ("unknown scene", {"scene": "nope"}, None, 404, "scene"),
    ("resolution 0", {"scene": "small", "params": {"resolution": 0}}, None, 400, "params.resolution"),
    ("resolution 4096", {"scene": "small", "params": {"resolution": 4096}}, None, 400, "params.resolution"),
    ("resolution 65", {"scene": "small", "params": {"resolution": 65}}, None, 400, "params.resolution"),
    ("resolution 16.5", {"scene": "small", "params": {"resolution": 16.5}}, None, 400, "params.resolution"),
    ("resolution null", {"scene": "small", "params": {"resolution": None}}, None, 400, "params.resolution"),
    ("samples 0", {"scene": "small", "params": {"samples": 0}}, None, 400, "params.samples"),
    ("samples 65537", {"scene": "small", "params": {"samples": 65537}}, None, 400, "params.samples"),
    ("samples string", {"scene": "small", "params": {"samples": "16"}}, None, 400, "params.samples"),
    ("seed -1", {"scene": "small", "params": {"seed": -1}}, None, 400, "params.seed"),
    ("seed 2^53+1", {"scene": "small", "params": {"seed": 2 ** 53 + 1}}, None, 400, "params.seed"),
    ("negative gamma", {"scene": "small", "params": {"gamma": -1}}, None, 400, "params.gamma"),
    ("gamma 0", {"scene": "small", "params": {"gamma": 0}}, None, 400, "params.gamma"),
    ("gamma 1e999", b'{"scene": "small", "params": {"gamma": 1e999}}', None, 400, MISSING),  # the JSON parser's error
    ("gamma beyond float", {"scene": "small", "params": {"gamma": 1e39}}, None, 400, "params.gamma"),
    ("gamma string", {"scene": "small", "params": {"gamma": "2"}}, None, 400, "params.gamma"),
    ("NaN literal", b'{"scene": "small", "params": {"gamma": NaN}}', None, 400, MISSING),
    ("max_distance 0", {"scene": "small", "params": {"max_distance": 0}}, None, 400, "params.max_distance"),
    ("hidden_probe 65", {"scene": "small", "params": {"hidden_probe": 65}}, None, 400, "params.hidden_probe"),
    ("inside guess", {"scene": "small", "params": {"inside": "guess"}}, None, 400, "params.inside"),
    ("back_face_fraction 0", {"scene": "small", "params": {"inside": "back-faces", "back_face_fraction": 0}}, None, 400,
     "params.back_face_fraction"),
    ("background kind", {"scene": "small", "params": {"background": {"kind": "plaid"}}}, None, 400,
     "params.background.kind"),
    ("background negative", {"scene": "small", "params": {"background": {"kind": "uniform", "value": -1}}}, None, 400,
     "params.background.value"),
    ("light zero", {"scene": "small", "params": {"light": {"direction": [0, 0, 0]}}}, None, 400, "params.light.direction"),
    ("light intensity", {"scene": "small", "params": {"light": {"direction": [0, 0, 1], "intensity": -1}}}, None, 400,
     "params.light.intensity"),
    ("light vector of 2", {"scene": "small", "params": {"light": {"direction": [0, 1]}}}, None, 400,
     "params.light.direction"),
    ("adaptive min > samples", {"scene": "small", "params": {"samples": 9, "adaptive": {"tolerance": 0.1, "min_samples": 10}}},
     None, 400, "params.adaptive.min_samples"),
    ("adaptive tolerance 0", {"scene": "small", "params": {"adaptive": {"tolerance": 0}}}, None, 400,
     "params.adaptive.tolerance"),
    ("unknown member", {"scene": "small", "colour": "red"}, None, 400, "colour"),
    ("unknown param", {"scene": "small", "params": {"sampels": 4}}, None, 400, "params.sampels"),
    ("unknown crop member", {"scene": "small", "crop": {"box": {"min": [0, 0, 0], "max": [1, 1, 1], "centre": 1}}}, None,
     400, "crop.box.centre"),
    ("inverted crop box", {"scene": "small", "crop": {"box": {"min": [1, 1, 1], "max": [0, 0, 0]}}}, None, 400, "crop.box"),
    ("crop box of 2", {"scene": "small", "crop": {"box": {"min": [0, 0], "max": [1, 1, 1]}}}, None, 400, "crop.box.min"),
    ("crop attribute unknown", {"scene": "small", "crop": {"attribute": {"name": "nope", "min": 0, "max": 1}}}, None, 400,
     "crop.attribute.name"),
    ("scene missing", {"params": {}}, None, 400, "scene"),
    ("scene given twice", b'{"scene": "small", "scene": "nope"}', None, 400, "scene"),
    ("params null", {"scene": "small", "params": None}, None, 400, "params"),
    ("scene not a string", {"scene": 7}, None, 400, "scene"),
    ("params not an object", {"scene": "small", "params": [1]}, None, 400, "params"),
    ("body an array", b'[{"scene": "small"}]', None, 400, MISSING),
    ("malformed JSON", b'{"scene": "small", ', None, 400, MISSING),
    ("trailing garbage", b'{"scene": "small"} x', None, 400, MISSING),
    ("empty body", b"", None, 400, MISSING),
    ("invalid UTF-8", b'{"scene": "sm\xffall"}', None, 400, MISSING),
    ("body over 64 KiB", padded({"scene": "small"}, 65537), None, 413, MISSING),
    ("body of exactly 64 KiB is read", padded({"scene": "nope"}, 65536), None, 404, "scene"),
    ("text/plain", {"scene": "small"}, "text/plain", 415, MISSING),
    ("form", {"scene": "small"}, "application/x-www-form-urlencoded", 415, MISSING),
    ("no content type", {"scene": "small"}, "", 415, MISSING),
    ("charset is fine", {"scene": "nope"}, "application/json; charset=utf-8", 404, "scene"),
]


@pytest.mark.parametrize("name,body,content_type,status,field", BAD, ids=[b[0] for b in BAD])
def test_bad_bake_requests_are_problems_and_create_nothing(server, name, body, content_type, status, field):
    before = len(server.bakes())
    raw = body if isinstance(body, bytes) else json.dumps(body).encode()
    headers = {} if content_type == "" else {"Content-Type": content_type or "application/json"}
    r = server.request("POST", "bakes", raw, headers=headers)
    p = assert_problem(r, status, field)
    if name == "malformed JSON":
        assert re.search(r"(byte|offset|position|column)\D{0,12}\d+", p["detail"], re.I), p
    if name in ("resolution 0", "resolution 4096"):
        assert "1..64" in p["detail"] and re.search(r"\b(0|4096)\b", p["detail"]), p
    assert server.ok_json("health")["status"] == "ok"
    assert len(server.bakes()) == before, f"{name}: a refused request must not create a job"


@pytest.mark.parametrize("name,body,content_type,status,field", [
    ("no path", {}, None, 400, "path"),
    ("path not a string", {"path": 3}, None, 400, "path"),
    ("unknown member", {"path": "big.ply", "radius": 2}, None, 400, "radius"),
    ("malformed", b'{"path": ', None, 400, MISSING),
    ("text/plain", {"path": "big.ply"}, "text/plain", 415, MISSING),
    ("over 64 KiB", padded({"path": "big.ply"}, 70000), None, 413, MISSING),
], ids=lambda v: v if isinstance(v, str) else None)
def test_bad_scene_requests(server, name, body, content_type, status, field):
    before = server.ok_json("scenes")["scenes"]
    raw = body if isinstance(body, bytes) else json.dumps(body).encode()
    r = server.request("POST", "scenes", raw, headers={"Content-Type": content_type or "application/json"})
    assert_problem(r, status, field)
    assert server.ok_json("scenes")["scenes"] == before


@pytest.mark.parametrize("method,path,allowed", [
    ("PUT", "bakes", {"GET", "POST"}),
    ("DELETE", "bakes", {"GET", "POST"}),
    ("PATCH", "bakes/0123456789abcdef", {"GET", "DELETE"}),
    ("POST", "bakes/0123456789abcdef/result", {"GET"}),
    ("POST", "health", {"GET"}),
    ("DELETE", "scenes", {"GET", "POST"}),
    ("PUT", "scenes/small", {"GET"}),
    ("POST", "data", {"GET"}),
])
def test_wrong_method_is_405_with_allow(server, method, path, allowed):
    before = len(server.bakes())
    body = b"{}" if method in ("PUT", "PATCH", "POST") else None
    r = server.request(method, path, body, headers={"Content-Type": "application/json"} if body else {})
    assert_problem(r, 405)
    allow = {m.strip() for m in (r.header("allow") or "").split(",") if m.strip()}
    assert allowed <= allow and method not in allow, r.headers
    assert len(server.bakes()) == before


def test_nul_in_the_request_line_does_not_disturb_the_server(server):
    """libwebsockets closes a connection whose URL holds %00 without an answer (before any route
    sees it); whatever the answer, the server must go on serving everyone else."""
    import socket
    for target in ("/api/v1/bakes?a%00b=1", "/api/v1/scenes/a%00b", "/api/v1/health?state=%00"):
        with socket.create_connection((server.host, server.port), timeout=10) as c:
            c.sendall(f"GET {target} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n".encode())
            reply = b""
            while chunk := c.recv(65536):
                reply += chunk
        assert reply == b"" or re.match(rb"HTTP/1\.[01] 4\d\d ", reply), (target, reply[:100])
        assert server.ok_json("health")["status"] == "ok"
    assert server.alive()


# ---- token ----

def test_token_guards_the_api(vicinity_bin, files, tmp_path):
    s = rs.RestServer(vicinity_bin, files["small"], tmp_path / "state", "--token", "t0ken", *THREADS)
    try:
        assert_problem(s.get("health"), 401)
        assert_problem(s.post("bakes", {"scene": "small"}), 401)
        assert s.get("health", headers={"Authorization": "Bearer t0ken"}).status == 200
        assert s.get("health?token=t0ken").status == 200
        assert s.get("bakes", headers={"Authorization": "Bearer t0ken"}).json() == {"bakes": []}
    finally:
        assert s.stop() == 0


# ---- limits, no --data ----

def test_queue_limit_is_429_with_retry_after(vicinity_bin, files, tmp_path):
    s = rs.RestServer(vicinity_bin, files["big"], tmp_path / "state", "--max-queued", "1", *THREADS)
    try:
        _, running = submit(s, "big", dict(LONG, seed=61))
        s.wait_bake(running["id"], "running", timeout=30)
        _, queued = submit(s, "big", dict(LONG, seed=62))
        assert s.bake(queued["id"])["state"] == "queued"
        before = s.bakes()
        r = s.post("bakes", {"scene": "big", "params": dict(LONG, seed=63)})
        p = assert_problem(r, 429)
        assert r.header("retry-after") == "5", r.headers
        assert "queue" in p["detail"] and "full" in p["detail"], p
        assert [b["id"] for b in s.bakes()] == [b["id"] for b in before], "a refused request adds no job"
        # A duplicate of a queued job adds nothing: still accepted.
        r, dup = submit(s, "big", dict(LONG, seed=62), expect=202)
        assert dup["id"] == queued["id"] and dup["existing"] is True
        # Room again once the queued one is cancelled.
        assert s.delete(f"bakes/{queued['id']}").status == 200
        _, third = submit(s, "big", dict(LONG, seed=63))
        assert third["existing"] is False
        # No --data: nothing to list, nothing to load.
        assert s.ok_json("data") == {"files": []}
        assert_problem(s.post("scenes", {"path": "x.ply"}), 403, field="path")
    finally:
        assert s.stop() == 0, s.log()


# ---- crash recovery ----

def test_kill_9_during_a_bake_then_restart_recovers(vicinity_bin, files, tmp_path):
    state = tmp_path / "state"
    scene = files["big"]
    a = rs.RestServer(vicinity_bin, scene, state, *THREADS, data=files["data"])
    try:
        other = a.post("scenes", {"path": "sub/other.csv"}).json()   # restored with its id after the restart
        _, early = submit(a, "big", {"resolution": 2, "samples": 4, "seed": 71})
        a.wait_bake(early["id"], "done", timeout=60)
        early_bytes = (state / "results" / f"{early['id']}.exr").read_bytes()
        _, victim = submit(a, "big", dict(KILLED, seed=72))
        running = a.wait_bake(victim["id"], "running", timeout=30, predicate=lambda b: b["particles_done"] > 0)
        assert running["progress"] < 1, "the bake finished before it could be killed: make MEDIUM longer"
        _, queued = submit(a, other["id"], {"resolution": 2, "samples": 4, "seed": 73})
        assert a.bake(queued["id"])["state"] == "queued"
    finally:
        a.kill()
    assert a.proc.returncode == -9

    b = rs.RestServer(vicinity_bin, scene, state, *THREADS, data=files["data"])
    try:
        assert b.ok_json(f"scenes/{other['id']}") == other, "a scene loaded over REST is there again, with its id"
        ids = [x["id"] for x in b.bakes()]
        assert ids == [early["id"], victim["id"], queued["id"]], "every job is found after the crash, none added"
        after = b.bake(victim["id"])
        assert after["state"] in ("queued", "running", "done", "failed"), after
        assert b.bake(early["id"])["state"] == "done"
        final = b.wait_bake(victim["id"], {"done", "failed", "cancelled"}, timeout=120)
        assert final["state"] in ("done", "failed"), final
        last = b.wait_bake(queued["id"], {"done", "failed", "cancelled"}, timeout=60)
        assert last["state"] == "done", last
        assert final["state"] == "done", f"the killed job was failed instead of re-run: {final['error']!r}"
        got = b.get(final["result_url"])
        assert got.status == 200
        expected, _ = rs.cli_bake(vicinity_bin, scene, tmp_path / "cli.exr", dict(KILLED, seed=72))
        assert got.body == expected, "the re-run result differs from a CLI bake"
        assert b.get(f"bakes/{early['id']}/result").body == early_bytes, "a finished result survives the crash intact"
        assert temporaries(b) == []
    finally:
        assert b.stop() == 0, b.log()
    db = sqlite3.connect(f"file:{state / 'jobs.sqlite'}?mode=ro", uri=True)
    try:
        assert db.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        rows = dict(db.execute("SELECT id, state FROM jobs").fetchall())
    finally:
        db.close()
    assert rows == {early["id"]: "done", victim["id"]: "done", queued["id"]: "done"}
    # Every job's file and the texture cache its bake keeps beside it; no temporary is left.
    left = sorted(p.name for p in (state / "results").iterdir())
    assert left == sorted([f"{i}.exr" for i in rows] + [f".{i}.exr.t1.vicinity-texset" for i in rows]), left


def test_sigterm_and_cancel_stop_a_bake_within_a_particle(vicinity_bin, files, tmp_path):
    # At the largest settings one particle is 64 x 64 texels of 65536 rays, about a minute on a
    # core: a shutdown or a cancel that waited for the particle in hand stalled that long.
    state = tmp_path / "state"
    largest = {"resolution": 64, "samples": 65536, "seed": 81}
    a = rs.RestServer(vicinity_bin, files["small"], state, *THREADS)
    try:
        _, job = submit(a, "small", largest)
        a.wait_bake(job["id"], "running", timeout=30)
        time.sleep(0.3)  # into the first particle
    finally:
        t0 = time.monotonic()
        assert a.stop(timeout=5) == 0, a.log()  # 13 s when the particle in hand ran to its end
    print(f"serve exited {time.monotonic() - t0:.2f} s after SIGTERM")
    db = sqlite3.connect(f"file:{state / 'jobs.sqlite'}?mode=ro", uri=True)
    try:
        assert db.execute("SELECT state FROM jobs WHERE id = ?", (job["id"],)).fetchall() == [("queued",)]
    finally:
        db.close()

    b = rs.RestServer(vicinity_bin, files["small"], state, *THREADS)
    try:
        b.wait_bake(job["id"], "running", timeout=30)
        assert b.delete(f"bakes/{job['id']}").status == 202  # running: it stops soon
        final = b.wait_bake(job["id"], {"cancelled", "done", "failed"}, timeout=5)
        assert final["state"] == "cancelled", final
        assert final["particles_done"] == 0, final
        assert temporaries(b) == []
    finally:
        assert b.stop() == 0, b.log()


# ---- WebSocket ----

def render_cli(run, scene, out, *extra):
    args = ["render", scene, "-o", out, "--size", f"{W}x{H}", "--eye", rs.vec(EYE), "--look-at", rs.vec(TARGET),
            "--up", "0,0,1", "--fov", "38", *extra]
    r = run(*args)
    assert r.returncode == 0, r.stderr
    return Image.open(out).convert("RGB").tobytes()


def use_textures(bake_id):
    m = ss.pb().ClientMessage()
    m.use_textures.bake_id = bake_id
    return m.SerializeToString()


def test_websocket_progress_textures_and_scene_switch(server, big, files, run, tmp_path):
    _, small_done = submit(server, "small", dict(FAST, seed=81))
    server.wait_bake(small_done["id"], "done")
    other = server.post("scenes", {"path": "sub/other.csv"}).json()
    crop_box = (tuple(BOX["min"]), tuple(BOX["max"]))

    async def go():
        c = await ss.Client.connect(server.ws)
        await c.send(ss.hello(W, H))
        w0 = await c.recv_kind("welcome")
        await c.send(ss.quality(True))
        # Another scene: a new Welcome for it.
        await c.send(ss.select_scene(other["id"]))
        w1 = await c.recv_kind("welcome")
        await c.send(ss.select_scene("nope"))
        e0 = await c.recv_kind("error")
        await c.send(ss.select_scene(big["id"]))
        w2 = await c.recv_kind("welcome")
        # A bake of big's cut-away; progress arrives until done.
        _, b = await asyncio.to_thread(submit, server, big["id"], dict(MEDIUM, seed=82), {"box": BOX})
        progress = []
        while not progress or progress[-1].state not in ("done", "failed", "cancelled"):
            progress.append(await c.recv_kind("bake_progress", timeout=120, predicate=lambda m: m.id == b["id"]))
        # Before: AO on and the cut-away, but no textures for it.
        await c.send(ss.crop(box=crop_box))
        await c.send(ss.shading(ao=True))
        await c.send(ss.camera(1, EYE, TARGET, fov=38))
        before = await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 1)
        await c.send(use_textures(small_done["id"]))           # another scene's bake
        e1 = await c.recv_kind("error")
        await c.send(use_textures("0123456789abcdef"))          # no such bake
        e2 = await c.recv_kind("error")
        await c.send(use_textures(b["id"]))
        summary = await c.recv_kind("textures")
        after = await c.recv_kind("frame", predicate=lambda f: f.frame_id > before.frame_id)
        await c.send(use_textures(""))                          # back to the scene's own (none)
        own = await c.recv_kind("textures")
        await c.close()
        return w0, w1, e0, w2, b, progress, before, e1, e2, summary, after, own

    w0, w1, e0, w2, b, progress, before, e1, e2, summary, after, own = asyncio.run(go())
    pbm = ss.pb()
    small = server.ok_json("scenes/small")
    assert (w0.scene_id, w0.scene_source, w0.count) == ("small", small["source"], small["count"])
    assert (w1.scene_id, w1.count, w1.scene_source) == (other["id"], other["count"], other["source"])
    assert (e0.code, e0.field) == (pbm.INVALID_VALUE, "select_scene.scene_id")
    assert (w2.scene_id, w2.count) == (big["id"], big["count"])

    states = [m.state for m in progress]
    assert states[-1] == "done", states
    assert "running" in states, states
    fractions = [m.progress for m in progress]
    assert fractions == sorted(fractions) and fractions[-1] == 1, fractions
    assert any(0 < m.progress < 1 and m.rays > 0 for m in progress), "no progress pushed while running"
    final = progress[-1]
    done = server.bake(b["id"])
    assert (final.scene, final.crop, final.particles_done) == (big["id"], done["crop"], done["particles_done"])
    assert final.rays == done["rays"] and final.error == ""

    for e in (e1, e2):
        assert (e.code, e.field) == (pbm.INVALID_VALUE, "use_textures.bake_id"), e
    assert summary.available and summary.bake_id == b["id"]
    assert summary.crop == done["crop"] and summary.resolution == MEDIUM["resolution"]
    assert not own.available and own.bake_id == ""

    exr = tmp_path / "job.exr"
    exr.write_bytes(server.get(done["result_url"]).body)
    box_arg = rs.vec([*BOX["min"], *BOX["max"]])
    plain = render_cli(run, files["big"], tmp_path / "plain.png", "--crop-box", box_arg)
    shaded = render_cli(run, files["big"], tmp_path / "shaded.png", "--crop-box", box_arg, "--textures", exr)
    assert ss.decode_frame(before) == plain
    assert ss.decode_frame(after) != ss.decode_frame(before), "the job's textures must change the frame"
    assert ss.decode_frame(after) == shaded
