"""The load test's view of proto/vicinity.proto: the module protoc generates from it at run time
(tests/integration/serve_support.py's pb(), never committed) and the few client messages the
users send."""
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "integration"))
from serve_support import camera, crop, edges, hello, parse, pb, quality, shading  # noqa: E402,F401


def orbit(default_camera, angle_rad):
    """The Welcome's default camera turned by angle_rad about its up axis through its target
    (Rodrigues' rotation), as (eye, target, up) tuples."""
    e, t, u = default_camera.eye, default_camera.target, default_camera.up
    up = (u.x, u.y, u.z) if (u.x, u.y, u.z) != (0, 0, 0) else (0.0, 0.0, 1.0)
    n = math.sqrt(sum(c * c for c in up))
    k = tuple(c / n for c in up)
    v = (e.x - t.x, e.y - t.y, e.z - t.z)
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    kxv = (k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0])
    kdv = sum(a * b for a, b in zip(k, v))
    r = tuple(v[i] * c + kxv[i] * s + k[i] * kdv * (1 - c) for i in range(3))
    return (t.x + r[0], t.y + r[1], t.z + r[2]), (t.x, t.y, t.z), up
