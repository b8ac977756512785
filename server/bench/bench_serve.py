#!/usr/bin/python3
"""bench_serve: the render server on loopback, as a client sees it (docs/BENCHMARKS.md,
"Render server"). For each scene it starts `vicinity serve` on a free port and measures, at
1280x720:

  latency  one client, STILL quality (full resolution, lossless): send a Camera, wait for the
           Frame answering its sequence number, fully received and zstd-decompressed; one camera
           at a time (closed loop). Reported as p50/p95 next to the server's own render and
           encode times for the same frames, so "p50 within 5 ms of render time" can be read off.
  orbit    frames per second delivered to one client whose camera orbits: closed loop (the next
           camera when a frame arrives) for STILL frames, and open loop (a camera every 1/60 s)
           for INTERACTIVE frames (half-resolution drafts while moving, then the refinement).

The row-filter undo that follows zstd in a client is not in the latency: in pure Python it takes
seconds per frame; in C++ (bench_codec) and in the browser's worker it is well under a millisecond.

Usage: bench_serve.py VICINITY_BIN DATA_DIR [--frames N] [--seconds S]: the demo scene
(`vicinity gen fireball -n 200000`, as `make run`) and random 1M (`gen random -n 1000000 --seed 1`,
as bench_load) are generated into DATA_DIR when missing.
"""
import argparse
import asyncio
import math
import pathlib
import statistics
import subprocess
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tests" / "integration"))
import serve_support as ss  # noqa: E402
import zstandard  # noqa: E402

W, H = 1280, 720


def percentile(values, p):
    v = sorted(values)
    k = (len(v) - 1) * p / 100
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def orbit(welcome, i, steps=90):
    b = welcome.bounds
    centre = ((b.min.x + b.max.x) / 2, (b.min.y + b.max.y) / 2, (b.min.z + b.max.z) / 2)
    size = max(b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z)
    a = 2 * math.pi * i / steps
    r = 1.9 * size
    eye = (centre[0] + r * math.cos(a), centre[1] + r * math.sin(a), centre[2] + 0.45 * r)
    return eye, centre


async def start(server, setup, still):
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(W, H))
    welcome = await c.recv_kind("welcome")
    for message in setup:
        await c.send(message)
    if still:
        await c.send(ss.quality(True))
    return c, welcome


async def latency(server, setup, frames, overlay):
    c, welcome = await start(server, setup, True)
    dctx = zstandard.ZstdDecompressor()
    rows = []
    for i in range(frames + 3):
        eye, target = orbit(welcome, i)
        t0 = time.perf_counter()
        await c.send(ss.camera(i + 1, eye, target))
        f = await c.recv_kind("frame", predicate=lambda f, s=i + 1: f.camera_seq == s)
        t1 = time.perf_counter()
        dctx.decompress(f.payload)
        decode = time.perf_counter() - t1
        if overlay:  # the view is complete with its edge overlay
            o = await c.recv_kind("edge_overlay", predicate=lambda o, n=f.frame_id: o.frame_id == n)
            t1 = time.perf_counter()
            dctx.decompress(o.payload)
            decode += time.perf_counter() - t1
        ms = (time.perf_counter() - t0) * 1000
        if i >= 3:  # the first frames build the BVH and size the buffers
            rows.append((ms, f.timings.render_ms, f.timings.encode_ms, len(f.payload), decode * 1000))
    await c.close()
    return rows


async def orbit_still(server, setup, seconds, overlay):
    c, welcome = await start(server, setup, True)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        eye, target = orbit(welcome, n)
        await c.send(ss.camera(n + 1, eye, target))
        f = await c.recv_kind("frame", predicate=lambda f, s=n + 1: f.camera_seq == s)
        if overlay:
            await c.recv_kind("edge_overlay", predicate=lambda o, i=f.frame_id: o.frame_id == i)
        n += 1
    fps = n / (time.perf_counter() - t0)
    await c.close()
    return fps


async def orbit_interactive(server, setup, seconds):
    c, welcome = await start(server, setup, False)
    frames, drafts, sent = 0, 0, 0
    done = asyncio.Event()

    async def reader():
        nonlocal frames, drafts
        while not done.is_set():
            try:
                m = await c.recv(timeout=0.5)
            except asyncio.TimeoutError:
                continue
            if m.WhichOneof("kind") == "frame":
                frames += 1
                drafts += m.frame.reduce > 1

    task = asyncio.create_task(reader())
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        eye, target = orbit(welcome, sent)
        await c.send(ss.camera(sent + 1, eye, target))
        sent += 1
        await asyncio.sleep(max(0.0, t0 + sent / 60 - time.perf_counter()))
    elapsed = time.perf_counter() - t0
    done.set()
    await task
    await c.close()
    return frames / elapsed, drafts, frames, sent


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("binary")
    parser.add_argument("data")
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args()
    data = pathlib.Path(args.data)
    data.mkdir(parents=True, exist_ok=True)
    # The frames of bench_codec: the demo cut-away as `make run` shows it (coolwarm log
    # temperature, shadows, edges at 4 mean radii; no textures) and the 1M cube (viridis, shadows).
    demo_crop = ((-1, -1, -1), (1, 1, 0.1))
    scenes = [
        ("fireball-200k.ply", ["fireball", "-n", "200000"], "demo cut-away, coolwarm log temperature, shadows, edges",
         [ss.crop(box=demo_crop), ss.shading("temperature", "coolwarm", shadows=True, log=True), ss.edges(True, 4.0)]),
        ("random-1m.ply", ["random", "-n", "1000000", "--seed", "1"], "random 1M, viridis, shadows",
         [ss.shading("value", "viridis", shadows=True)]),
    ]
    for name, gen, _, _ in scenes:
        if not (data / name).exists():
            subprocess.run([args.binary, "gen", *gen, "-o", str(data / name)], check=True, stdout=subprocess.DEVNULL)
    print("| scene | latency p50 | p95 | server render p50 | encode p50 | client zstd decode p50 | p50 - render "
          "| bytes/frame | STILL orbit fps | INTERACTIVE orbit fps (60 Hz cameras) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, _, label, setup in scenes:
        server = ss.ServeProcess(args.binary, "--scene", data / name, "--listen", "127.0.0.1:0")
        try:
            overlay = "edges" in label
            rows = asyncio.run(latency(server, setup, args.frames, overlay))
            still_fps = asyncio.run(orbit_still(server, setup, args.seconds, overlay))
            fps, drafts, frames, sent = asyncio.run(orbit_interactive(server, setup, args.seconds))
        finally:
            rc = server.stop()
        lat = [r[0] for r in rows]
        render = statistics.median(r[1] for r in rows)
        encode = statistics.median(r[2] for r in rows)
        p50 = percentile(lat, 50)
        decode = statistics.median(r[4] for r in rows)
        print(f"| {label} | {p50:.1f} ms | {percentile(lat, 95):.1f} ms | {render:.1f} ms | {encode:.1f} ms | {decode:.1f} ms "
              f"| {p50 - render:+.1f} ms | {statistics.median(r[3] for r in rows) / 1024:.0f} KiB "
              f"| {still_fps:.1f} | {fps:.1f} ({drafts} of {frames} drafts, {sent} cameras) |", flush=True)
        if rc != 0:
            print(f"server exited with {rc}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
