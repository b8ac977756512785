"""Vicinity's load test: Locust users for the render server (docs/LOADTEST.md).

Four behaviours, each a Locust user class speaking the real protocol (ws_session.py) or the REST
API (Locust's HttpUser): viewer, inspector, baker, idler, plus a malformed user whose bad
messages must get Error replies without disturbing the others. The mix, viewport and timings
come from the profile (profiles.toml) that run_profile.py hands over in VICINITY_LOAD_PROFILE
(JSON), and so do the stress profile's steps (StressShape, defined only for that profile).
Each Locust process writes its users' frame counts to $VICINITY_LOAD_OUT/users-<pid>.json when
the test stops, for the report's per-user fps."""
import json
import math
import os
import pathlib
import random
import sys
import time

import locust  # first: its gevent monkey patching makes the sockets below cooperative
import locust.runners
from locust import HttpUser, LoadTestShape, User, constant, events, task

# Debian's python3-locust 2.12.1-1 ships an empty version string (locust/_version.py; its
# metadata says 0.0.0), and a master refuses every worker whose client_ready carries an empty
# version as "pre 2.0". Master and workers both import this file before their runner starts,
# so both send and expect the same stand-in.
if not locust.runners.__version__:
    locust.runners.__version__ = "2.12.1"

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import gevent  # noqa: E402

import protocol as p  # noqa: E402
from ws_session import SessionError, WsSession  # noqa: E402

PROFILE = json.loads(os.environ.get("VICINITY_LOAD_PROFILE", "{}"))
OUT = pathlib.Path(os.environ.get("VICINITY_LOAD_OUT", "."))
MIX = PROFILE.get("users", {"viewer": 1})
WIDTH, HEIGHT = (int(v) for v in PROFILE.get("viewport", "640x360").split("x"))
STALL_S = float(PROFILE.get("stall_s", 10))
COLORMAPS = ["viridis", "magma", "inferno", "plasma", "cividis", "coolwarm", "grey"]


TOKEN = os.environ.get("VICINITY_LOAD_TOKEN", "")  # a server off loopback needs its --token


def ws_url(host):
    url = host.replace("https://", "wss://", 1).replace("http://", "ws://", 1).rstrip("/") + "/ws"
    return url + (f"?token={TOKEN}" if TOKEN else "")


@events.init.add_listener
def _init(environment, **_kwargs):
    environment.vicinity_records = []


@events.test_stop.add_listener
def _write_records(environment, **_kwargs):
    records = environment.vicinity_records
    if records:
        OUT.mkdir(parents=True, exist_ok=True)
        (OUT / f"users-{os.getpid()}.json").write_text(json.dumps(records, indent=1))


class SessionUser(User):
    """A WebSocket session; subclasses say what it does between Hello and close."""
    abstract = True
    wait_time = constant(0)
    user_type = "session"
    read_interval_s = 0.0
    rcvbuf = None

    def hello(self):
        return p.hello(WIDTH, HEIGHT)

    def on_start(self):
        self.session = WsSession(ws_url(self.host), self.user_type, self.environment,
                                 read_interval_s=self.read_interval_s, rcvbuf=self.rcvbuf)
        try:
            self.session.connect(self.hello())
        except Exception:  # noqa: BLE001 - reported by connect(); this user stops
            self.session = None
            self.stop()
            return
        self.seq = 0
        self.angle = random.uniform(0, 2 * math.pi)
        self.after_welcome()

    def after_welcome(self):
        pass

    def on_stop(self):
        s = getattr(self, "session", None)
        if s is None:
            return
        # With the Errors it received: a worker's Locust statistics lack its last reporting
        # interval, the records do not (report.py compares them with the server's count).
        self.environment.vicinity_records.append({**s.acc.record(self.user_type), "errors": len(s.errors)})
        s.close()
        self.session = None

    def send_camera(self, angle):
        self.seq += 1
        eye, target, up = p.orbit(self.session.welcome.default_camera, angle)
        self.session.acc.camera_sent(self.seq)
        self.session.send(p.camera(self.seq, eye, target, up, fov=self.session.welcome.default_camera.fov_deg or 40.0))

    def check_stall(self):
        """A camera or change unanswered for STALL_S is a failure (reported once; then forgotten)."""
        since = self.session.acc.waiting_since()
        if since is not None and time.monotonic() - since > STALL_S:
            self.session.report("stall", (time.monotonic() - since) * 1000.0, 0,
                                SessionError(f"nothing answered for {STALL_S} s"))
            self.session.acc.pending.clear()

    def sleep_checking(self, seconds):
        end = time.monotonic() + seconds
        while self.session is not None and time.monotonic() < end:
            gevent.sleep(min(0.25, max(0.0, end - time.monotonic())))
            self.check_stall()


class Viewer(SessionUser):
    """Orbits at 30-60 Hz, INTERACTIVE (drafts while moving), then rests so frames refine."""
    user_type = "viewer"

    @task
    def orbit_then_rest(self):
        if self.session is None:
            return
        hz = random.uniform(30, 60)
        speed = random.uniform(0.5, 1.5)  # radians per second
        for _ in range(int(hz * random.uniform(2, 4))):
            self.angle += speed / hz
            self.send_camera(self.angle)
            gevent.sleep(1.0 / hz)
            self.check_stall()
        self.sleep_checking(random.uniform(1, 2))


class Inspector(SessionUser):
    """A STILL view with edges that changes crop, edge threshold or shading every few seconds,
    each measured from the change to its first Frame (or EdgeOverlay, for a threshold)."""
    user_type = "inspector"

    def after_welcome(self):
        s = self.session
        s.send(p.quality(True))
        s.send(p.edges(True, 1.0))
        s.change("first", self._camera_bytes(), STALL_S)
        b = s.welcome.bounds
        self.bounds = ((b.min.x, b.min.y, b.min.z), (b.max.x, b.max.y, b.max.z))
        self.attributes = [a.name for a in s.welcome.attributes]

    def _camera_bytes(self):
        self.seq += 1
        eye, target, up = p.orbit(self.session.welcome.default_camera, self.angle)
        return p.camera(self.seq, eye, target, up, fov=self.session.welcome.default_camera.fov_deg or 40.0)

    @task(2)
    def change_crop(self):
        lo, hi = self.bounds
        # A handful of cut heights, so the server's crop BVH cache is exercised, not flooded.
        f = random.choice([0.35, 0.5, 0.65, 0.8, 1.0])
        top = (hi[0], hi[1], lo[2] + f * (hi[2] - lo[2]))
        self._change("crop", p.crop(box=(lo, top)))

    @task(2)
    def change_edges(self):
        self._change("edges", p.edges(True, round(random.uniform(0.5, 4.0), 3), graded=random.random() < 0.5))

    @task(1)
    def change_shading(self):
        attribute = random.choice(self.attributes + [""])
        self._change("shading", p.shading(attribute=attribute, colormap=random.choice(COLORMAPS),
                                                    shadows=random.random() < 0.3))

    def _change(self, name, data):
        if self.session is None:
            return
        self.session.change(name, data, STALL_S)
        self.sleep_checking(random.uniform(2, 4))


class Idler(SessionUser):
    """Holds a socket with a small receive buffer and reads one message every 2 s while its
    camera creeps once a second: the server must hold at most one frame for it."""
    user_type = "idler"
    read_interval_s = 2.0
    rcvbuf = 16 * 1024

    @task
    def creep(self):
        if self.session is None:
            return
        self.angle += 0.05
        self.send_camera(self.angle)
        gevent.sleep(1.0)

    def check_stall(self):
        pass  # slow by design


class Malformed(SessionUser):
    """Sends bad input every second or two (bytes that are no ClientMessage, an oversized
    viewport, a message over the size limit, an impossible camera); each must get its Error."""
    user_type = "malformed"

    def check_stall(self):
        pass

    @task
    def misbehave(self):
        if self.session is None:
            return
        s = self.session
        limit = s.welcome.limits.max_message_bytes or 65536
        kind = random.choice(["garbage", "viewport", "oversized", "camera"])
        if kind == "garbage":
            data = bytes([0xFF, 0xFF, 0xFF]) + os.urandom(8)
        elif kind == "viewport":
            data = p.hello(100000, 100000)
        elif kind == "oversized":
            data = b"\x00" * (limit + 1024)
        else:
            data = p.camera(0, (0, 0, 0), (0, 0, 0))  # eye == target
        s.expect_error(kind, data, STALL_S)
        gevent.sleep(random.uniform(1, 2))


class Baker(HttpUser):
    """Submits small REST bakes of random crops, polls them to the end and downloads the
    result; now and then submits a large one and cancels it."""
    wait_time = constant(0)

    def on_start(self):
        if TOKEN:
            self.client.headers["Authorization"] = f"Bearer {TOKEN}"
        scenes = self.client.get("/api/v1/scenes", name="bake scenes").json().get("scenes", [])
        scene = scenes[0] if scenes else {"id": "fireball", "bounds": {"min": [-1, -1, -1], "max": [1, 1, 1]}}
        self.scene = scene["id"]
        self.bounds = (scene["bounds"]["min"], scene["bounds"]["max"])

    def _submit(self, box, params):
        body = {"scene": self.scene, "crop": {"box": {"min": box[0], "max": box[1]}}, "params": params}
        with self.client.post("/api/v1/bakes", json=body, name="bake submit", catch_response=True) as r:
            if r.status_code not in (200, 202):
                r.failure(f"status {r.status_code}: {r.text[:200]}")
                return None
            return r.json()["id"]

    def _status(self, bake_id):
        with self.client.get(f"/api/v1/bakes/{bake_id}", name="bake status", catch_response=True) as r:
            if r.status_code != 200:
                r.failure(f"status {r.status_code}")
                return None
            return r.json()

    @task(3)
    def bake_and_download(self):
        # A small random box inside the scene (a few hundred particles of the demo's ball).
        lo, hi = self.bounds
        c = [a + (b - a) * random.uniform(0.3, 0.7) for a, b in zip(lo, hi)]
        h = [(b - a) * 0.08 for a, b in zip(lo, hi)]
        box = ([v - d for v, d in zip(c, h)], [v + d for v, d in zip(c, h)])
        bake_id = self._submit(box, {"resolution": 4, "samples": 8, "seed": random.randrange(1 << 30)})
        if bake_id is None:
            gevent.sleep(1)  # a failing server is not hammered
            return
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            job = self._status(bake_id)
            if job is None:
                gevent.sleep(1)
                return
            if job["state"] == "done":
                with self.client.get(f"/api/v1/bakes/{bake_id}/result", name="bake result", catch_response=True) as r:
                    if r.status_code != 200 or not r.content.startswith(b"\x76\x2f\x31\x01"):
                        r.failure(f"status {r.status_code}, {len(r.content)} bytes, not OpenEXR")
                break
            if job["state"] in ("failed", "cancelled"):
                events.request.fire(request_type="REST", name="bake finished", response_time=0, response_length=0,
                                    exception=SessionError(f"bake {bake_id} {job['state']}: {job.get('error')}"), context={})
                break
            gevent.sleep(0.5)
        gevent.sleep(random.uniform(2, 4))

    @task(1)
    def submit_and_cancel(self):
        lo, hi = self.bounds
        bake_id = self._submit((lo, hi), {"resolution": 16, "samples": 49,
                                                            "seed": random.randrange(1 << 30)})
        if bake_id is None:
            gevent.sleep(1)
            return
        gevent.sleep(0.5)
        with self.client.delete(f"/api/v1/bakes/{bake_id}", name="bake cancel", catch_response=True) as r:
            if r.status_code not in (200, 202, 409):  # 409: it finished first
                r.failure(f"status {r.status_code}: {r.text[:200]}")
        gevent.sleep(random.uniform(2, 4))


# Each class spawns exactly the profile's count of it (fixed_count); weights matter only for
# users beyond those, which the stress profile's steps add (as its `ramp` type).
_CLASSES = {"viewer": Viewer, "inspector": Inspector, "idler": Idler, "malformed": Malformed, "baker": Baker}
for _name, _cls in _CLASSES.items():
    _cls.fixed_count = int(MIX.get(_name, 0))
    _cls.weight = 1 if _name == PROFILE.get("ramp", "viewer") else 0
    if _cls.fixed_count == 0 and _cls.weight == 0:
        _cls.abstract = True  # not in this profile at all
del _name, _cls  # Locust takes every User class in this module's namespace, loop variables included

if "steps" in PROFILE:
    class StressShape(LoadTestShape):
        """Steps through PROFILE["steps"] users, step_s each, and stops after the first step whose
        viewer p95 (Locust's window of the last 10 s) passes PROFILE["knee_p95_ms"]; each step's
        users and p95 go to $VICINITY_LOAD_OUT/stress-steps.json."""
        steps = [int(n) for n in PROFILE["steps"]]
        step_s = float(PROFILE["step_s"])
        knee_ms = float(PROFILE["knee_p95_ms"])

        def __init__(self):
            super().__init__()
            self.measured = []

        def tick(self):
            step = int(self.get_run_time() // self.step_s)
            while len(self.measured) < min(step, len(self.steps)):
                users = self.steps[len(self.measured)]
                entry = self.runner.stats.get("viewer frame", "WS")
                p95 = entry.get_current_response_time_percentile(0.95) if entry.num_requests else None
                self.measured.append({"users": users, "p95_ms": p95})
                OUT.mkdir(parents=True, exist_ok=True)
                (OUT / "stress-steps.json").write_text(json.dumps(self.measured, indent=1))
                if p95 is not None and p95 > self.knee_ms:
                    return None
            if step >= len(self.steps):
                return None
            return self.steps[step], float(PROFILE.get("spawn_rate", 4))
