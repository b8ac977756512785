#!/usr/bin/python3
"""bench_serve_series: stepping and playing through a served series on loopback, as a client sees
it (docs/BENCHMARKS.md, "Series in the viewer"). The issue's series: `vicinity gen cylinder -n
224000 --steps 50` (every particle moves between steps), 1280x720, one client, STILL quality
(full resolution, lossless), the default camera, colour by `radial`.

  re-render  the baseline: the same step rendered again for a new camera (what "the render
             allows"): send a Camera, wait for its Frame; frames per second and latency.
  step       SelectStep(k+1) once step k's frame is in and the user has paused `pause` ms (a
             key press), then wait for step k+1's frame: latency from the SelectStep to the
             frame against that frame's own server render time (target: within render + 20 ms).
  load       SelectStep after SelectStep without a camera (nothing renders): steps per second
             the server loads, prefetch included, the other bound on play.
  play       flow-controlled play as the viewer does it: the next SelectStep as soon as the
             previous step's frame arrived (no timer): steps per second (target: at least 10
             where the re-render rate allows it), and how many steps were prefetched; STILL
             (every step's final frame) and INTERACTIVE (the viewer's default: steps faster than
             the refine delay are drafts at half resolution, the last one refined when play stops).

Each is run with the server's prefetch on (the default, 2 steps ahead) and off (--prefetch 0,
every step parsed and its BVH built after it is asked for), in the same run.

Usage: bench_serve_series.py VICINITY_BIN DATA_DIR [--steps N] [--pause MS] [--particles N]
"""
import argparse
import asyncio
import pathlib
import statistics
import subprocess
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tests" / "integration"))
import serve_support as ss  # noqa: E402
import zstandard  # noqa: E402

W, H = 1280, 720


def select_step(k):
    m = ss.pb().ClientMessage()
    m.select_step.index = k
    return m.SerializeToString()


def percentile(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, int(round((len(v) - 1) * p / 100)))]


async def start(server, still=True):
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(W, H))
    welcome = await c.recv_kind("welcome")
    await c.send(ss.quality(still))
    await c.send(ss.shading("radial", "viridis"))
    cam = welcome.default_camera
    eye = (cam.eye.x, cam.eye.y, cam.eye.z)
    target = (cam.target.x, cam.target.y, cam.target.z)
    return c, welcome, eye, target


async def rerender(server, frames):
    c, _, eye, target = await start(server)
    dctx = zstandard.ZstdDecompressor()
    rows = []
    t_start = None
    for i in range(frames + 2):
        if i == 2:
            t_start = time.perf_counter()
        t0 = time.perf_counter()
        # A slightly different eye each time: a new view of the same step.
        await c.send(ss.camera(i + 1, (eye[0] * (1 + 0.002 * i), eye[1], eye[2]), target))
        f = await c.recv_kind("frame", predicate=lambda f, s=i + 1: f.camera_seq == s and f.final)
        dctx.decompress(f.payload)
        if i >= 2:
            rows.append(((time.perf_counter() - t0) * 1000, f.timings.render_ms))
    fps = frames / (time.perf_counter() - t_start)
    await c.close()
    return fps, rows


async def stepping(server, steps, pause_ms):
    c, _, eye, target = await start(server)
    dctx = zstandard.ZstdDecompressor()
    await c.send(ss.camera(1, eye, target))
    await c.recv_kind("frame", predicate=lambda f: f.final)
    rows = []
    for k in range(1, steps):
        await asyncio.sleep(pause_ms / 1000)
        t0 = time.perf_counter()
        await c.send(select_step(k))
        shown = await c.recv_kind("step_shown", predicate=lambda s, k=k: s.step.index == k)
        f = await c.recv_kind("frame", predicate=lambda f, k=k: f.step == k and f.final)
        dctx.decompress(f.payload)
        rows.append(((time.perf_counter() - t0) * 1000, f.timings.render_ms, f.timings.encode_ms, shown.prefetched,
                     shown.load_ms))
    await c.close()
    return rows


async def load_only(server, steps):
    """SelectStep after SelectStep with no camera (nothing renders): how fast the server lists
    and loads steps, prefetch included: the other bound on play."""
    c, _, _, _ = await start(server)
    t0 = time.perf_counter()
    for k in range(1, steps):
        await c.send(select_step(k))
        await c.recv_kind("step_shown", predicate=lambda s, k=k: s.step.index == k)
    rate = (steps - 1) / (time.perf_counter() - t0)
    await c.close()
    return rate


async def play(server, steps, still=True):
    """Two passes through the series: the first loads every step (prefetch racing the renders),
    the second plays them from the step cache (a looping play; the series fits its bound)."""
    c, _, eye, target = await start(server, still)
    dctx = zstandard.ZstdDecompressor()
    await c.send(ss.camera(1, eye, target))
    await c.recv_kind("frame", predicate=lambda f: f.final)
    prefetched = 0
    rates = []
    for order in (range(1, steps), range(0, steps)):
        t0 = time.perf_counter()
        for k in order:
            await c.send(select_step(k))
            shown = await c.recv_kind("step_shown", predicate=lambda s, k=k: s.step.index == k)
            # STILL: the step's final frame. INTERACTIVE (the viewer's default): any frame of the
            # step, a half-resolution draft while the steps come faster than the refine delay.
            f = await c.recv_kind("frame", predicate=lambda f, k=k: f.step == k and (f.final or not still))
            if f.codec == ss.pb().ZSTD_RGB:
                dctx.decompress(f.payload)
            if not rates:
                prefetched += shown.prefetched
        rates.append(len(order) / (time.perf_counter() - t0))
    await c.close()
    return rates[0], prefetched, rates[1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("binary")
    parser.add_argument("data")
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--pause", type=float, default=150.0, help="ms between a frame and the next step key press")
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--particles", type=int, default=224000, help="gen cylinder -n (the issue's series: 224000)")
    args = parser.parse_args()
    data = pathlib.Path(args.data)
    data.mkdir(parents=True, exist_ok=True)
    name = "series-224k-50" if args.particles == 224000 else f"series-{args.particles}-50"
    series = data / f"{name}.lammpstrj"
    if not series.exists():
        subprocess.run([args.binary, "gen", "cylinder", "-n", str(args.particles), "--seed", "1", "--steps", "50", "-o",
                        str(series)], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cat", str(series)], check=True, stdout=subprocess.DEVNULL)  # page cache warm: parsing, not the disk
    steps = args.steps
    print("| prefetch | re-render fps (same step) | re-render p50 / its render | step p50 | step p95 | step p50 - render "
          "| step p95 - render | prefetched steps | load steps/s (no render) | play steps/s | play / min(re-render, load) "
          "| play prefetched | second pass (from memory) | INTERACTIVE play | INTERACTIVE second pass |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for prefetch in ("2", "0"):
        # A fresh server for each phase: no step of the series is in memory when it starts.
        results = []
        for phase in (lambda srv: rerender(srv, args.frames), lambda srv: stepping(srv, steps, args.pause),
                      lambda srv: load_only(srv, steps), lambda srv: play(srv, steps),
                      lambda srv: play(srv, steps, still=False)):
            server = ss.ServeProcess(args.binary, "--scene", series, "--listen", "127.0.0.1:0", "--live-ao", "off",
                                     "--prefetch", prefetch)
            try:
                results.append(asyncio.run(phase(server)))
            finally:
                rc = server.stop()
            if rc != 0:
                print(f"server exited with {rc}", file=sys.stderr)
                return 1
        (fps, rr), rows, load_rate, (rate, prefetched, rate2), (draft_rate, _, draft_rate2) = results
        latency = [r[0] for r in rows]
        over = [r[0] - r[1] for r in rows]
        print(f"| {prefetch} | {fps:.1f} | {statistics.median(r[0] for r in rr):.1f} / {statistics.median(r[1] for r in rr):.1f} ms "
              f"| {percentile(latency, 50):.1f} ms | {percentile(latency, 95):.1f} ms | {percentile(over, 50):+.1f} ms "
              f"| {percentile(over, 95):+.1f} ms | {sum(r[3] for r in rows)} of {len(rows)} | {load_rate:.1f} | {rate:.1f} "
              f"| {rate / min(fps, load_rate):.2f} "
              f"| {prefetched} of {steps - 1} | {rate2:.1f} | {draft_rate:.1f} | {draft_rate2:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
