"""Helpers for the render-server tests (test_serve.py) and the benchmark: the protocol module
generated from proto/vicinity.proto with Debian's protoc at run time (never committed), a
running `vicinity serve` process, a small asyncio WebSocket client, and the frame decoders
(zstd, then the PNG-style row filter undone in plain Python)."""
import asyncio
import importlib.util
import pathlib
import re
import signal
import subprocess
import sys
import tempfile

import websockets
import zstandard

ROOT = pathlib.Path(__file__).resolve().parents[2]
_PB = None


def pb():
    """The generated vicinity_pb2 module (protoc --python_out into a temporary directory)."""
    global _PB
    if _PB is None:
        out = tempfile.mkdtemp(prefix="vicinity_proto_")
        subprocess.run(["protoc", f"--python_out={out}", "-I", str(ROOT / "proto"), str(ROOT / "proto" / "vicinity.proto")],
                       check=True)
        spec = importlib.util.spec_from_file_location("vicinity_pb2", pathlib.Path(out) / "vicinity_pb2.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules["vicinity_pb2"] = module
        spec.loader.exec_module(module)
        _PB = module
    return _PB


LISTENING = re.compile(r"^vicinity serve: listening on http://([^/]+):(\d+)/$")


class ServerAddress:
    """Where a started `vicinity serve` (self.proc) listens, from its one stdout line."""

    def take_address(self, line):
        """Sets host, port, http and ws from the listening line; False when `line` is not one."""
        match = LISTENING.match(line)
        if not match:
            return False
        self.host, self.port = match.group(1), int(match.group(2))
        self.http = f"http://{self.host}:{self.port}"
        self.ws = f"ws://{self.host}:{self.port}/ws"
        return True

    @property
    def pid(self):
        return self.proc.pid


class ServeProcess(ServerAddress):
    """`vicinity serve ... --listen 127.0.0.1:0`; the port comes from its one stdout line."""

    def __init__(self, binary, *args, timeout=60):
        self.proc = subprocess.Popen([binary, "serve", *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline().strip()
        if not self.take_address(line):
            self.proc.kill()
            raise RuntimeError(f"serve did not start: stdout {line!r}, stderr {self.proc.stderr.read()!r}")

    def rss_kib(self):
        for line in pathlib.Path(f"/proc/{self.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
        raise RuntimeError("no VmRSS")

    def stop(self, timeout=20):
        """SIGTERM, then the exit code (0 for a clean shutdown)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise


# ---- messages ----

def vec(msg, xyz):
    msg.x, msg.y, msg.z = map(float, xyz)


def hello(width, height, version=1, codec=0, jpeg_quality=0):
    m = pb().ClientMessage()
    m.hello.protocol_version = version
    m.hello.viewport_width = width
    m.hello.viewport_height = height
    m.hello.preferred_codec = codec
    m.hello.jpeg_quality = jpeg_quality
    return m.SerializeToString()


def camera(seq, eye, target, up=(0, 0, 1), fov=40.0, ortho=None):
    m = pb().ClientMessage()
    m.camera.seq = seq
    vec(m.camera.eye, eye)
    vec(m.camera.target, target)
    vec(m.camera.up, up)
    m.camera.fov_deg = fov
    if ortho is not None:
        m.camera.orthographic = True
        m.camera.ortho_height = ortho
    return m.SerializeToString()


def quality(still):
    m = pb().ClientMessage()
    m.quality.quality = pb().STILL if still else pb().INTERACTIVE
    return m.SerializeToString()


def edges(enabled=True, threshold=1.0, graded=False, kernel=3):
    m = pb().ClientMessage()
    m.edges.enabled = enabled
    m.edges.threshold = threshold
    m.edges.graded = graded
    m.edges.kernel = kernel
    return m.SerializeToString()


def shading(attribute="", colormap="", shadows=False, log=False, value_range=None, ao=False, light=None):
    m = pb().ClientMessage()
    m.shading.attribute = attribute
    m.shading.colormap = colormap
    m.shading.shadows = shadows
    m.shading.log = log
    m.shading.ao = ao
    if value_range is not None:
        m.shading.range.lo, m.shading.range.hi = value_range
    if light is not None:
        vec(m.shading.light_dir, light)
    return m.SerializeToString()


def select_scene(scene_id):
    m = pb().ClientMessage()
    m.select_scene.scene_id = scene_id
    return m.SerializeToString()


def crop(box=None, attribute=None):
    m = pb().ClientMessage()
    m.crop.SetInParent()
    if box is not None:
        vec(m.crop.box.min, box[0])
        vec(m.crop.box.max, box[1])
    if attribute is not None:
        m.crop.attribute.name = attribute[0]
        m.crop.attribute.range.lo, m.crop.attribute.range.hi = attribute[1], attribute[2]
    return m.SerializeToString()


def parse(data):
    m = pb().ServerMessage()
    m.ParseFromString(data)
    return m


def render_cli(run, scene, out, size, eye, target, up, fov, *extra):
    """RGB bytes of `vicinity render` of the same view a session shows (for byte-for-byte checks)."""
    from PIL import Image
    args = ["render", scene, "-o", out, "--size", f"{size[0]}x{size[1]}", "--eye", ",".join(map(repr, map(float, eye))),
            "--look-at", ",".join(map(repr, map(float, target))), "--up", ",".join(map(repr, map(float, up))),
            "--fov", repr(float(fov)), *extra]
    r = run(*args)
    assert r.returncode == 0, r.stderr
    return Image.open(out).convert("RGB").tobytes()


# ---- decoding ----

def _paeth(a, b, c):
    p = a + b - c
    pa, pb_, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb_ and pa <= pc:
        return a
    return b if pb_ <= pc else c


def undo_filter(residuals, width, height, filter_id):
    """The inverse of the server's row filter: 0 none, 1 left, 2 up, 3 average, 4 paeth (PNG's
    predictors on interleaved RGB, 3 bytes per pixel, 0 outside the image), mod 256."""
    stride = width * 3
    out = bytearray(len(residuals))
    if len(residuals) != stride * height:
        raise ValueError(f"{len(residuals)} bytes for {width}x{height}")
    for y in range(height):
        row = y * stride
        for i in range(stride):
            a = out[row + i - 3] if i >= 3 else 0
            b = out[row - stride + i] if y > 0 else 0
            c = out[row - stride + i - 3] if (y > 0 and i >= 3) else 0
            if filter_id == 0:
                p = 0
            elif filter_id == 1:
                p = a
            elif filter_id == 2:
                p = b
            elif filter_id == 3:
                p = (a + b) >> 1
            elif filter_id == 4:
                p = _paeth(a, b, c)
            else:
                raise ValueError(f"unknown filter {filter_id}")
            out[row + i] = (residuals[row + i] + p) & 0xFF
    return bytes(out)


def decode_frame(frame):
    """RGB bytes of a lossless Frame message."""
    assert frame.codec == pb().ZSTD_RGB
    residuals = zstandard.ZstdDecompressor().decompress(frame.payload)
    return undo_filter(residuals, frame.width, frame.height, frame.filter)


def decode_overlay(overlay):
    mask = zstandard.ZstdDecompressor().decompress(overlay.payload)
    assert len(mask) == overlay.width * overlay.height
    return mask


def composite(rgb, mask):
    """The edge overlay over the colour, exactly as `vicinity render` composites it for PNG."""
    out = bytearray(rgb)
    for p, e in enumerate(mask):
        if e:
            keep = 255 - e
            for c in range(3):
                out[3 * p + c] = (out[3 * p + c] * keep + 127) // 255
    return bytes(out)


# ---- client ----

class Client:
    """One WebSocket session. recv_kind() skips messages of other kinds (kept in `seen`)."""

    def __init__(self, ws):
        self.ws = ws
        self.seen = []

    @classmethod
    async def connect(cls, url, **kwargs):
        kwargs.setdefault("max_size", None)
        return cls(await websockets.connect(url, **kwargs))

    async def send(self, data):
        await self.ws.send(data)

    async def recv(self, timeout=30):
        return parse(await asyncio.wait_for(self.ws.recv(), timeout))

    async def recv_kind(self, kind, timeout=30, predicate=None):
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout
        while True:
            m = await self.recv(max(0.01, deadline - loop.time()))
            if m.WhichOneof("kind") == kind and (predicate is None or predicate(getattr(m, kind))):
                return getattr(m, kind)
            self.seen.append(m)

    async def close(self):
        await self.ws.close()
