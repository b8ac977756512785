"""Helpers for the REST API tests (test_rest.py, test_openapi_schemathesis.py) and the
bake-vs-frames benchmark (server/bench/bench_serve_bake.py): a `vicinity serve` with a state
directory (stdout and stderr drained to a log file, so a chatty server never blocks on a full
pipe; kill -9 for the crash test), a small HTTP client on http.client, problem+json checks,
polling with a deadline, and the `vicinity bake` command line equivalent to a JSON bake request."""
import http.client
import json
import pathlib
import re
import signal
import subprocess
import threading
import time
from datetime import datetime

from serve_support import ServerAddress

API = "/api/v1"


class Response:
    def __init__(self, status, headers, body):
        self.status = status
        self.headers = {k.lower(): v for k, v in headers}
        self.body = body

    def header(self, name):
        return self.headers.get(name.lower())

    @property
    def content_type(self):
        return self.header("content-type") or ""

    def json(self):
        try:
            return json.loads(self.body)
        except ValueError as e:
            raise AssertionError(f"HTTP {self.status}: body is not JSON ({e}): {self.body[:300]!r}") from None

    def __repr__(self):
        return f"<HTTP {self.status} {self.content_type} {self.body[:400]!r}>"


class RestClient(ServerAddress):
    """HTTP requests to a server's REST API (host, port from ServerAddress)."""

    headers = {}  # sent with every request (tests/image: the token)

    def request(self, method, path, body=None, headers=None, timeout=30):
        """path below /api/v1 unless it starts with '/'; body: bytes as is, anything else as JSON."""
        headers = {**self.headers, **(headers or {})}
        if body is not None and not isinstance(body, (bytes, bytearray)):
            body = json.dumps(body).encode()
            headers.setdefault("Content-Type", "application/json")
        url = path if path.startswith("/") else f"{API}/{path}"
        conn = http.client.HTTPConnection(self.host, self.port, timeout=timeout)
        try:
            conn.request(method, url, body=body, headers=headers)
            r = conn.getresponse()
            return Response(r.status, r.getheaders(), r.read())
        finally:
            conn.close()

    def get(self, path, **kw):
        return self.request("GET", path, **kw)

    def post(self, path, body, **kw):
        return self.request("POST", path, body, **kw)

    def delete(self, path, **kw):
        return self.request("DELETE", path, **kw)

    def ok_json(self, path, status=200):
        r = self.get(path)
        assert r.status == status, r
        assert r.content_type.split(";")[0].strip() == "application/json", r
        return r.json()

    def bake(self, bake_id):
        return self.ok_json(f"bakes/{bake_id}")

    def bakes(self, state=None):
        return self.ok_json("bakes" + (f"?state={state}" if state else ""))["bakes"]

    def wait_bake(self, bake_id, states, timeout=60, predicate=None):
        """Polls GET /bakes/{id} until its state is one of `states` (and `predicate(bake)`)."""
        states = {states} if isinstance(states, str) else set(states)
        return wait_for(lambda: (lambda b: b if b["state"] in states and (predicate is None or predicate(b)) else None)(
            self.bake(bake_id)), timeout, f"bake {bake_id} to reach {sorted(states)}")


class RestServer(RestClient):
    """`vicinity serve --scene SCENE --listen 127.0.0.1:0 --state-dir STATE [--data DATA] ARGS...`."""

    def __init__(self, binary, scene, state_dir, *args, data=None, log=None, timeout=60):
        self.binary = str(binary)
        self.state_dir = pathlib.Path(state_dir)
        self.args = [self.binary, "serve", "--scene", str(scene), "--listen", "127.0.0.1:0",
                     "--state-dir", str(state_dir), *([] if data is None else ["--data", str(data)]), *map(str, args)]
        self.log_path = pathlib.Path(log) if log else self.state_dir.parent / f"{self.state_dir.name}-serve.log"
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(self.log_path, "ab")
        self._log.write(("\n$ " + " ".join(self.args) + "\n").encode())
        self._log.flush()
        self.proc = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=self._log)
        first = []
        got_line = threading.Event()

        def drain():  # the first stdout line gives the port; the rest (if any) goes to the log
            for i, line in enumerate(iter(self.proc.stdout.readline, b"")):
                if i == 0:
                    first.append(line.decode(errors="replace").strip())
                    got_line.set()
                else:
                    self._log.write(line)
            got_line.set()

        threading.Thread(target=drain, daemon=True).start()
        got_line.wait(timeout)
        if not (first and self.take_address(first[0])):
            self.kill()
            raise RuntimeError(f"serve did not start: stdout {first!r}; {self.args}\n{self.log()}")

    def log(self):
        self._log.flush()
        return self.log_path.read_text(errors="replace")[-4000:]

    def alive(self):
        return self.proc.poll() is None

    def stop(self, timeout=20):
        """SIGTERM, then the exit code (0 for a clean shutdown)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"serve did not exit within {timeout} s of SIGTERM\n{self.log()}")
        finally:
            self._log.close()

    def kill(self):
        """kill -9: no shutdown code runs (the crash test)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()
        if not self._log.closed:
            self._log.close()


def wait_for(probe, timeout, what, interval=0.05):
    """probe() until it returns something truthy; fails naming `what` after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    last = None
    while True:
        last = probe()
        if last:
            return last
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


MISSING = object()


def assert_problem(r, status, field=MISSING, detail=None):
    """An RFC 9457 problem: the status, application/problem+json, the members, and `field`
    (a string, None for 'no field member', or MISSING for 'not checked')."""
    assert r.status == status, f"expected HTTP {status}, got {r!r}"
    assert r.content_type.split(";")[0].strip() == "application/problem+json", r
    assert r.header("cache-control") == "no-store", r.headers
    p = r.json()
    assert p.get("status") == status, p
    assert isinstance(p.get("title"), str) and p["title"], p
    assert isinstance(p.get("type"), str), p
    assert isinstance(p.get("detail"), str) and p["detail"], p
    if field is None:
        assert "field" not in p, p
    elif field is not MISSING:
        assert p.get("field") == field, f"expected field {field!r}: {p}"
    if detail is not None:
        assert re.search(detail, p["detail"]), f"detail should match {detail!r}: {p}"
    return p


def iso(text):
    assert isinstance(text, str) and re.match(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?(Z|[+-]\d\d:\d\d)$", text), text
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


# ---- the CLI equivalent of a bake request ----

def num(v):
    return repr(float(v)) if isinstance(v, float) else str(v)


def vec(v):
    return ",".join(num(x) for x in v)


def bake_cli_args(params=None, crop=None):
    """`vicinity bake` options for the JSON `params` and `crop` of POST /bakes."""
    p = params or {}
    out = []
    for key, flag in (("resolution", "--resolution"), ("samples", "--samples"), ("seed", "--seed"), ("gamma", "--gamma"),
                      ("hidden_probe", "--hidden-probe"), ("inside", "--inside"),
                      ("back_face_fraction", "--back-face-fraction")):
        if key in p:
            out += [flag, num(p[key])]
    bg = p.get("background")
    if bg and bg["kind"] == "uniform" and "value" in bg:
        out += ["--background", num(bg["value"])]
    elif bg and bg["kind"] == "sky":
        out += ["--sky", vec(bg.get("up", (0, 0, 1)))]
        if "top" in bg:
            out += ["--sky-top", num(bg["top"])]
        if "bottom" in bg:
            out += ["--sky-bottom", num(bg["bottom"])]
    if p.get("max_distance") is not None:
        out += ["--max-distance", num(p["max_distance"])]
    if p.get("adaptive") is not None:
        out += ["--adaptive", num(p["adaptive"]["tolerance"])]
        if "min_samples" in p["adaptive"]:
            out += ["--adaptive-min", num(p["adaptive"]["min_samples"])]
    if p.get("light") is not None:
        out += ["--light", vec(p["light"]["direction"])]
        if "intensity" in p["light"]:
            out += ["--light-intensity", num(p["light"]["intensity"])]
    c = crop or {}
    if "box" in c:
        out += ["--crop-box", vec([*c["box"]["min"], *c["box"]["max"]])]
    if "attribute" in c:
        a = c["attribute"]
        out += ["--crop-attribute", f"{a['name']}:{num(a['min'])}:{num(a['max'])}"]
    return out


def cli_bake(binary, scene, out, params=None, crop=None, threads=2, timeout=300):
    """Runs `vicinity bake` for the request; returns (file bytes, particles baked)."""
    args = [str(binary), "bake", str(scene), "-o", str(out), "--quiet", "--threads", str(threads),
            *bake_cli_args(params, crop)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{args}: {r.stderr}"
    baked = int(re.search(r"baked (\d+) particles", r.stdout).group(1))
    return pathlib.Path(out).read_bytes(), baked
