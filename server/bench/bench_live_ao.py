#!/usr/bin/python3
"""bench_live_ao: vicinity shading that follows the crop (docs/LIVE_AO.md), against a full re-bake
of the same crop measured in the same run. Not a test: the figures depend on the machine.

Per scene (`vicinity gen KIND -n N`, the crop keeps z <= the middle: a half-space cut):

  baseline  `vicinity bake` of the crop with the live bake's settings (16x16, S=49, probe 4), timed;
            and the re-bake the viewer offers without live AO (`serve --live-ao off`): the same
            session crops, POSTs /api/v1/bakes of the crop with those settings, and waits for the
            first frame shaded with the job's textures.
  live      `vicinity serve` (2 render threads), one WebSocket session at STILL quality, 1280x720,
            uniform particle colour, looking at the cut face. AO off and a first frame, then the
            crop and AO on in one go (t = 0): every Frame is recorded with its LiveAo until the bake
            converged and the session switched to its textures.

Reported: when the first frame with an estimate on every visible particle arrived, when the
visible particles converged (every sample of the frame read final texels only; with that
frame's RMSE against the converged one), when the whole crop converged (the first frame of the
converged textures) and when it was saved (its bake job done: the file is written after the
sessions switched), each also as a fraction of the baseline; the RMSE of the frame shown at
0.25, 0.5, 1, 2, 4, 8, ... s against the converged frame (8-bit sRGB steps over the pixels that
show particles: with one particle colour and the same light, only the ambient term differs);
the bytes per particle the live bake held (/metrics vicinity_live_bytes); and interactive frame
times of a second session orbiting while the live bake runs against the same orbit idle (the
issue's target: within 1.2x).

Usage: bench_live_ao.py VICINITY_BIN DATA_DIR [--scene KIND:N ...] [--orbit N] [--repeat K] [--plot PNG] [--json J]
       bench_live_ao.py VICINITY_BIN DATA_DIR --side-by-side K [--scene KIND:N ...]

--side-by-side runs the live bake and `vicinity bake` of the crop at the same time (both nice 19), K
times, and reports the ratio of their CPU seconds: a measure of work that a drifting machine speed
affects alike.
"""
import argparse
import asyncio
import json
import math
import os
import resource
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import zstandard

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tests" / "integration"))
import rest_support as rs  # noqa: E402
import serve_support as ss  # noqa: E402

W, H = 1280, 720
TIMES = (0.25, 0.5, 1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024)


def rgb(frame):
    """The frame's pixels (H x W x 3 uint8); the server's default row filter is 'up'."""
    residual = np.frombuffer(zstandard.ZstdDecompressor().decompress(frame.payload), dtype=np.uint8)
    residual = residual.reshape(frame.height, frame.width * 3)
    assert frame.filter == 2, f"row filter {frame.filter}: only 'up' is decoded here"
    return (np.cumsum(residual, axis=0, dtype=np.uint64) % 256).astype(np.uint8).reshape(frame.height, frame.width, 3)


def views(welcome):
    """The crop (z <= middle) and a camera that looks at its cut face from above and aside."""
    b = welcome.bounds
    lo, hi = (b.min.x, b.min.y, b.min.z), (b.max.x, b.max.y, b.max.z)
    centre = tuple((l + h) / 2 for l, h in zip(lo, hi))
    size = max(h - l for l, h in zip(lo, hi))
    crop = (lo, (hi[0], hi[1], centre[2]))
    eye = (centre[0] + 0.9 * size, centre[1] - 1.2 * size, centre[2] + 1.3 * size)
    return crop, eye, centre


def metric(server, name):
    m = re.search(rf"^{name} ([0-9.eE+-]+)$", server.get("/metrics").body.decode(), re.M)
    return float(m.group(1)) if m else 0.0


async def crop_with_ao(server):
    """A session at STILL quality looking at the cut face with AO off (its first frame in), then
    the crop and AO on in one go: t = 0. Returns the client, its Welcome, the crop, the server's
    CPU seconds and the clock at t = 0."""
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(W, H))
    welcome = await c.recv_kind("welcome")
    crop, eye, target = views(welcome)
    await c.send(ss.quality(True))
    await c.send(ss.shading(ao=False))
    await c.send(ss.camera(1, eye, target))
    await c.recv_kind("frame", predicate=lambda f: f.camera_seq == 1, timeout=120)
    cpu0 = metric(server, "process_cpu_seconds_total")
    t0 = time.perf_counter()
    await c.send(ss.crop(box=crop))
    await c.send(ss.shading(ao=True))
    return c, welcome, crop, cpu0, t0


async def live_session(server, timeout, on_start=None):
    c, welcome, crop, cpu0, t0 = await crop_with_ao(server)
    if on_start:
        on_start(crop)
    frames, peak_bytes, cpu_visible = [], 0, None
    while True:
        m = await c.recv(timeout)
        if m.WhichOneof("kind") != "frame":
            continue
        f = m.frame
        frames.append((time.perf_counter() - t0, f.live_ao, rgb(f), (f.timings.trace_ms, f.timings.shade_ms)))
        peak_bytes = max(peak_bytes, metric(server, "vicinity_live_bytes"))
        if cpu_visible is None and f.live_ao.visible_converged >= 1.0:
            cpu_visible = metric(server, "process_cpu_seconds_total") - cpu0
        if f.live_ao.state == "converged":
            break
        if f.live_ao.state == "unavailable":
            raise RuntimeError(f"live AO unavailable: {f.live_ao.message}")
    cpu = metric(server, "process_cpu_seconds_total") - cpu0
    # The file is written after the sessions switched: when its job is done, the bake is saved.
    bake_id = frames[-1][1].bake_id
    server.wait_bake(bake_id, {"done"}, timeout=600)
    saved = time.perf_counter() - t0
    await c.close()
    return welcome, crop, frames, peak_bytes, (cpu_visible, cpu), saved


def use_textures(bake_id):
    m = ss.pb().ClientMessage()
    m.use_textures.bake_id = bake_id
    return m.SerializeToString()


async def viewer_rebake(server):
    """The re-bake a viewer offers without live AO: the same session and crop, a POST /api/v1/bakes
    of the crop with the live bake's settings, and the first frame shaded with its textures.
    Returns (seconds from the crop message to that frame, server CPU seconds meanwhile)."""
    c, welcome, crop, cpu0, t0 = await crop_with_ao(server)
    body = {"scene": welcome.scene_id, "crop": {"box": {"min": list(crop[0]), "max": list(crop[1])}}, "params": {"hidden_probe": 4}}
    job = (await asyncio.to_thread(server.post, "bakes", body)).json()
    # The session's own BakeProgress messages say when it is done (reading them also keeps the
    # connection's pings answered).
    done = await c.recv_kind("bake_progress", timeout=7200, predicate=lambda m: m.id == job["id"] and m.state in ("done", "failed"))
    assert done.state == "done", done
    c.seen.clear()
    await c.send(use_textures(job["id"]))
    await c.recv_kind("textures", timeout=600)
    await c.recv_kind("frame", timeout=600)
    seconds = time.perf_counter() - t0
    cpu = metric(server, "process_cpu_seconds_total") - cpu0
    await c.close()
    return seconds, cpu


async def orbit_times(server, welcome, count):
    """render_ms of `count` STILL frames of a second session orbiting the crop (closed loop)."""
    crop, _, centre = views(welcome)
    c = await ss.Client.connect(server.ws)
    await c.send(ss.hello(W, H))
    await c.recv_kind("welcome")
    await c.send(ss.quality(True))
    await c.send(ss.shading(ao=False))  # its own frames start no bake
    await c.send(ss.crop(box=crop))
    size = max(welcome.bounds.max.x - welcome.bounds.min.x, welcome.bounds.max.z - welcome.bounds.min.z)
    times = []
    for i in range(count + 2):
        a = 2 * math.pi * i / 40
        eye = (centre[0] + 2 * size * math.cos(a), centre[1] + 2 * size * math.sin(a), centre[2] + size)
        await c.send(ss.camera(i + 1, eye, centre))
        f = await c.recv_kind("frame", predicate=lambda f, s=i + 1: f.camera_seq == s, timeout=120)
        if i >= 2:
            times.append(f.timings.render_ms)
    await c.close()
    return times


def rmse_against_converged(frames, image):
    """RMSE in 8-bit steps of `image` against the converged frame, over the pixels showing particles."""
    converged = frames[-1][2]
    covered = np.any(converged != converged[0, 0], axis=2)  # the corner shows the background
    diff = image.astype(np.float64) - converged.astype(np.float64)
    return math.sqrt(float(np.mean(diff[covered] ** 2)))


def rmse_table(frames):
    rows = []
    for t in TIMES:
        shown = [f for f in frames if f[0] <= t]
        if not shown:
            rows.append((t, None))
            continue
        rows.append((t, rmse_against_converged(frames, shown[-1][2])))
        if shown[-1] is frames[-1]:
            break
    return rows


def bench_scene(binary, data, kind, n, orbit_frames):
    scene = data / f"live-{kind}-{n}.ply"
    if not scene.exists():
        subprocess.run([binary, "gen", kind, "-n", str(n), "-o", str(scene)], check=True, capture_output=True)
    with tempfile.TemporaryDirectory(prefix="bench-live-") as tmp:
        tmp = pathlib.Path(tmp)
        server = rs.RestServer(binary, scene, tmp / "state", "--threads", "2")
        try:
            welcome, crop, frames, peak_bytes, cpu, saved = asyncio.run(live_session(server, timeout=7200))
            idle = asyncio.run(orbit_times(server, welcome, orbit_frames)) if orbit_frames else []
        finally:
            server.stop()
        # The baseline after the live run, on the same quiet machine: the CLI's bake of the crop.
        t = time.perf_counter()
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run(cli_bake_args(binary, scene, crop, tmp / "cli.exr"), check=True, capture_output=True, text=True).stdout
        full = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        full_cpu = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime)
        particles = int(re.search(r"baked (\d+) particles", out).group(1))
        # The other baseline: the re-bake the viewer offers (a bake job, then its textures).
        server = rs.RestServer(binary, scene, tmp / "state-rebake", "--threads", "2", "--live-ao", "off")
        try:
            rebake, rebake_cpu = asyncio.run(viewer_rebake(server))
        finally:
            server.stop()
        # Frame priority: the orbit again while a live bake of another crop (the other half) runs.
        baking = []
        if orbit_frames:
            server = rs.RestServer(binary, scene, tmp / "state2", "--threads", "2")
            try:
                async def during():
                    c = await ss.Client.connect(server.ws)
                    await c.send(ss.hello(W, H))
                    w = await c.recv_kind("welcome")
                    b = w.bounds
                    await c.send(ss.crop(box=((b.min.x, b.min.y, (b.min.z + b.max.z) / 2), (b.max.x, b.max.y, b.max.z))))
                    await c.send(ss.shading(ao=True))
                    await c.send(ss.camera(1, *views(w)[1:]))
                    await c.recv_kind("frame", timeout=120)  # the live bake of that crop starts
                    times = await orbit_times(server, w, orbit_frames)
                    state = metric(server, "vicinity_live_steps_total")
                    await c.close()
                    return times, state
                baking, steps = asyncio.run(during())
                assert steps > 0, "no live bake ran during the orbit"
            finally:
                server.stop()
    first_all = next((f[0] for f in frames if f[1].visible_estimated >= 1.0), None)
    visible_frame = next((f for f in frames if f[1].visible_converged >= 1.0), None)
    visible = visible_frame[0] if visible_frame else None
    converged = frames[-1][0]  # the first frame of the converged textures, after the crop message
    return {
        "scene": f"{kind} {n}", "particles": particles, "full_s": full, "first_all_visible_s": first_all,
        "visible_converged_s": visible, "crop_converged_s": converged, "crop_saved_s": saved, "frames": len(frames),
        # The frame that said every sample reads final texels, against the converged frame: 0
        # unless the gain (the brightest texel baked so far) still moved after it.
        "visible_rmse": rmse_against_converged(frames, visible_frame[2]) if visible_frame else None,
        "bytes_per_particle": peak_bytes / max(particles, 1), "rmse": rmse_table(frames),
        "full_cpu_s": full_cpu, "visible_cpu_s": cpu[0], "crop_cpu_s": cpu[1], "rebake_s": rebake, "rebake_cpu_s": rebake_cpu,
        # The refreshes of the resting view (every frame after the first): what each costs, traced
        # (the first) and shaded again (the rest: SERVER.md, a frame whose shading alone changed).
        "first_frame_ms": frames[0][3], "refresh_ms": (statistics.median(f[3][0] for f in frames[1:]),
                                                        statistics.median(f[3][1] for f in frames[1:])) if len(frames) > 1 else None,
        "idle_ms": statistics.median(idle) if idle else None, "baking_ms": statistics.median(baking) if baking else None,
    }


def cli_bake_args(binary, scene, crop, out):
    box = ",".join(repr(float(v)) for v in (*crop[0], *crop[1]))
    return [binary, "bake", str(scene), "--crop-box", box, "--hidden-probe", "4", "-o", str(out), "--threads", "2", "--quiet"]


def side_by_side(binary, data, kind, n, runs):
    """The live bake and `vicinity bake` of the same crop at the same time, both at nice 19 with 2
    threads: they share whatever speed the machine has at that moment, so the ratio of their CPU
    seconds is the ratio of their work even where the machine's speed drifts by tens of percent
    over minutes (a 2-vCPU VM without hardware counters). Returns one dict per run."""
    scene = data / f"live-{kind}-{n}.ply"
    if not scene.exists():
        subprocess.run([binary, "gen", kind, "-n", str(n), "-o", str(scene)], check=True, capture_output=True)
    out = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory(prefix="bench-live-") as tmp:
            tmp = pathlib.Path(tmp)
            server = rs.RestServer(binary, scene, tmp / "state", "--threads", "2")
            cli = {}

            def start(crop):
                cli["t0"] = time.perf_counter()
                cli["proc"] = subprocess.Popen(["nice", "-n", "19", *cli_bake_args(binary, scene, crop, tmp / "cli.exr")],
                                               stdout=subprocess.PIPE, text=True)
            try:
                _, _, frames, _, cpu, _ = asyncio.run(live_session(server, timeout=7200, on_start=start))
                live_s = frames[-1][0]
            finally:
                server.stop()
            proc = cli["proc"]
            _, status, usage = os.wait4(proc.pid, 0)
            cli_s = time.perf_counter() - cli["t0"]
            assert os.waitstatus_to_exitcode(status) == 0, "the CLI bake failed"
            stdout = proc.stdout.read()
            out.append({"live_cpu_s": cpu[1], "cli_cpu_s": usage.ru_utime + usage.ru_stime, "live_s": live_s, "cli_s": cli_s,
                        "particles": int(re.search(r"baked (\d+) particles", stdout).group(1))})
    return out


def print_side_by_side(scene, runs):
    print(f"{scene}: the live bake and `vicinity bake` of the crop side by side (both nice 19, 2 threads each)")
    print()
    print("| run | live: whole crop converged (CPU s) | `vicinity bake` (CPU s) | CPU ratio | wall, live / CLI (s) |")
    print("|---|---|---|---|---|")
    for k, r in enumerate(runs):
        print(f"| {k + 1} | {r['live_cpu_s']:.1f} | {r['cli_cpu_s']:.1f} | {r['live_cpu_s'] / r['cli_cpu_s']:.3f}x | "
              f"{r['live_s']:.1f} / {r['cli_s']:.1f} |")
    ratios = [r["live_cpu_s"] / r["cli_cpu_s"] for r in runs]
    print(f"| median | | | **{statistics.median(ratios):.3f}x** | |")
    print()


def print_results(results):
    print("| scene | particles in crop | full re-bake | first frame, every visible particle estimated | visible converged "
          "(every sample final) | its RMSE against the converged frame | whole crop converged | saved as a done job | "
          "viewer re-bake (job, then its textures) | whole crop converged / viewer re-bake | live bake memory |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        f = r["full_s"]
        cell = lambda t: "-" if t is None else f"{t:.2f} s ({t / f:.3f}x)"
        rmse = "-" if r["visible_rmse"] is None else f"{r['visible_rmse']:.2f}"
        print(f"| {r['scene']} | {r['particles']} | {f:.1f} s | {cell(r['first_all_visible_s'])} | {cell(r['visible_converged_s'])} | "
              f"{rmse} | {cell(r['crop_converged_s'])} | {cell(r['crop_saved_s'])} | {cell(r['rebake_s'])} | "
              f"{r['crop_converged_s'] / r['rebake_s']:.3f}x | {r['bytes_per_particle']:.0f} B/particle |")
    print()
    print("CPU seconds (all threads; the server's from /metrics process_cpu_seconds_total, renders included): "
          "robust where other load shares the machine")
    print()
    print("| scene | full re-bake | live: visible converged | live: whole crop converged | viewer re-bake (server) |")
    print("|---|---|---|---|---|")
    for r in results:
        f = r["full_cpu_s"]
        cell = lambda t: "-" if t is None else f"{t:.1f} s ({t / f:.3f}x)"
        print(f"| {r['scene']} | {f:.1f} s | {cell(r['visible_cpu_s'])} | {cell(r['crop_cpu_s'])} | {cell(r['rebake_cpu_s'])} |")
    print()
    print("RMSE of the frame shown at time t against the converged frame (8-bit sRGB steps, particle pixels):")
    print()
    print("| t (s) | " + " | ".join(r["scene"] for r in results) + " |")
    print("|---|" + "---|" * len(results))
    for i, t in enumerate(TIMES):
        cells = []
        for r in results:
            row = r["rmse"][i] if i < len(r["rmse"]) else None
            cells.append("-" if row is None or row[1] is None else f"{row[1]:.2f}")
        if all(c == "-" for c in cells):
            if any(len(r["rmse"]) > i + 1 for r in results):
                continue  # before the first frame arrived
            break
        print(f"| {t:g} | " + " | ".join(cells) + " |")
    print()
    for r in results:
        if r["refresh_ms"] is not None:
            print(f"{r['scene']}: {r['frames']} frames until converged; the first traced {r['first_frame_ms'][0]:.1f} ms and shaded "
                  f"{r['first_frame_ms'][1]:.1f} ms, the refreshes after it traced {r['refresh_ms'][0]:.1f} ms and shaded "
                  f"{r['refresh_ms'][1]:.1f} ms (medians)")
    for r in results:
        if r["idle_ms"] is not None:
            print(f"{r['scene']}: interactive 1280x720 frames (render_ms p50) idle {r['idle_ms']:.1f} ms, during a live bake "
                  f"{r['baking_ms']:.1f} ms ({r['baking_ms'] / r['idle_ms']:.2f}x)")


def print_pairs(runs):
    """Each live run against the baseline right after it, and the median of those ratios."""
    keys = (("visible converged / `vicinity bake`", "visible_converged_s", "full_s"),
            ("whole crop converged / `vicinity bake`", "crop_converged_s", "full_s"),
            ("whole crop converged / `vicinity bake`, CPU", "crop_cpu_s", "full_cpu_s"),
            ("saved / `vicinity bake`", "crop_saved_s", "full_s"),
            ("whole crop converged / viewer re-bake", "crop_converged_s", "rebake_s"),
            ("whole crop converged / viewer re-bake, CPU", "crop_cpu_s", "rebake_cpu_s"))
    print(f"{runs[0]['scene']}: {len(runs)} live runs, each against the baselines run after it")
    print()
    print("| ratio to the baseline | " + " | ".join(f"run {k + 1}" for k in range(len(runs))) + " | median |")
    print("|---|" + "---|" * (len(runs) + 1))
    for label, key, base in keys:
        ratios = [r[key] / r[base] for r in runs if r[key] is not None]
        cells = " | ".join(f"{x:.3f}x" for x in ratios)
        print(f"| {label} | {cells} | **{statistics.median(ratios):.3f}x** |")
    print("| `vicinity bake` (s) | " + " | ".join(f"{r['full_s']:.1f}" for r in runs) + " | |")
    print("| viewer re-bake (s) | " + " | ".join(f"{r['rebake_s']:.1f}" for r in runs) + " | |")
    print()


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in results:
        pts = [(t, e) for t, e in r["rmse"] if e is not None]
        ax.plot([p[0] for p in pts], [max(p[1], 1e-3) for p in pts], marker="o", label=f"{r['scene']} (full re-bake {r['full_s']:.0f} s)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("seconds after the crop")
    ax.set_ylabel("RMSE vs converged frame (8-bit steps)")
    ax.set_title("Live AO: error against time (2 cores)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("binary")
    parser.add_argument("data", type=pathlib.Path)
    parser.add_argument("--scene", action="append", help="KIND:N (default: fireball:200000 cylinder:100000 random:50000)")
    parser.add_argument("--orbit", type=int, default=20, help="frames per orbit for the frame-priority check (0: skip)")
    parser.add_argument("--plot", type=pathlib.Path)
    parser.add_argument("--json", type=pathlib.Path)
    parser.add_argument("--repeat", type=int, default=1,
                        help="live run and baseline K times per scene: the ratio of each pair, and their median "
                             "(a shared VM's speed drifts by tens of percent over minutes)")
    parser.add_argument("--side-by-side", type=int, default=0, metavar="K",
                        help="instead: K runs of the live bake and `vicinity bake` at the same time (their CPU ratio)")
    args = parser.parse_args()
    args.data.mkdir(parents=True, exist_ok=True)
    scenes = args.scene or ["fireball:200000", "cylinder:100000", "random:50000"]
    if args.side_by_side:
        for spec in scenes:
            kind, n = spec.split(":")
            print_side_by_side(f"{kind} {n}", side_by_side(args.binary, args.data, kind, int(n), args.side_by_side))
        return
    results = []
    for i, spec in enumerate(scenes):
        kind, n = spec.split(":")
        runs = [bench_scene(args.binary, args.data, kind, int(n), args.orbit if i == 0 and k == 0 else 0) for k in range(args.repeat)]
        results.append(runs[0])
        if args.repeat > 1:
            print_pairs(runs)
    print_results(results)  # the first run of each scene; the others are in their pairs table
    if args.plot:
        plot(results, args.plot)
        print(f"plot: {args.plot}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
