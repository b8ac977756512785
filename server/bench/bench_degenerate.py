#!/usr/bin/python3
"""bench_degenerate: the degenerate inputs of issue 15 against the normal 20k fireball in the same
run. Each input has 20,000 distinct rows' worth of particles:

  normal      vicinity gen fireball -n 20000 --seed 1
  twice       the same rows twice (a concatenated trajectory)
  eight       the same rows 8 times (160k rows)
  coincident  0,0,0,1 repeated 20,000 times (a missing column loaded as zeros)
  blob        vicinity gen random -n 20000 --radius 0.5 (a wrong --radius unit: every sphere
              overlaps thousands)

For each: `vicinity render` 1280x720 (the median of 3: the renderer's trace + shade, as the CLI
prints them, the process's CPU seconds, and the BVH build, which includes finding the spheres
buried in others where the radius looks wrong, with their count), and `vicinity bake` 16x16, S=49 on 2 threads (wall and CPU seconds),
each as a ratio to the normal fireball's. `--keep-duplicates` runs the repeated inputs as every
row traced (today's default before issue 15), bounded by --limit seconds. The machine may be
shared: CPU seconds are the steadier figure.

Usage: bench_degenerate.py VICINITY_BIN DATA_DIR [--limit S] [--threads N] [--no-keep] [--render-only]
"""
import argparse
import pathlib
import re
import resource
import subprocess
import time


def rows_of(csv):
    lines = csv.read_text().splitlines()
    return lines[0], lines[1:]


def make_inputs(vicinity, data):
    data.mkdir(parents=True, exist_ok=True)
    normal = data / "degenerate-normal.csv"
    if not normal.exists():
        subprocess.run([vicinity, "gen", "fireball", "-n", "20000", "--seed", "1", "-o", normal], check=True, capture_output=True)
    header, rows = rows_of(normal)
    inputs = {"normal": normal}
    for name, copies in (("twice", 2), ("eight", 8)):
        path = data / f"degenerate-{name}.csv"
        if not path.exists():
            path.write_text(header + "\n" + "\n".join(rows * copies) + "\n")
        inputs[name] = path
    coincident = data / "degenerate-coincident.csv"
    if not coincident.exists():
        coincident.write_text("x,y,z,radius\n" + "0,0,0,1\n" * 20000)
    inputs["coincident"] = coincident
    blob = data / "degenerate-blob.ply"
    if not blob.exists():
        subprocess.run([vicinity, "gen", "random", "-n", "20000", "--radius", "0.5", "--seed", "1", "-o", blob], check=True,
                       capture_output=True)
    inputs["blob"] = blob
    return inputs


def run_timed(args, limit):
    """(wall s, CPU s of the child, stdout) or (None, None, '') past `limit` seconds."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    try:
        r = subprocess.run(args, capture_output=True, text=True, timeout=limit)
    except subprocess.TimeoutExpired:
        return None, None, ""
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, args))} failed: {r.stderr}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), r.stdout


def render(vicinity, path, out, limit, extra, repeat=3):
    """The median of `repeat` renders: (trace + shade s, process CPU s, BVH build s, spheres left out)."""
    runs = []
    for _ in range(repeat):
        wall, cpu, stdout = run_timed([vicinity, "render", path, "-o", out, "--size", "1280x720", "--threads", "2", *extra],
                                      limit)
        if wall is None:
            return None, None, None, 0
        m = re.search(r"BVH ([\d.]+) ms, trace ([\d.]+) ms, shade ([\d.]+) ms", stdout)
        hidden = re.search(r"(\d+) spheres lie inside others", stdout)
        runs.append(((float(m.group(2)) + float(m.group(3))) / 1000.0, cpu, float(m.group(1)) / 1000.0,
                     int(hidden.group(1)) if hidden else 0))
    runs.sort()
    return runs[len(runs) // 2]


def bake(vicinity, path, out, limit, extra, threads):
    wall, cpu, _ = run_timed([vicinity, "bake", path, "-o", out, "--resolution", "16", "--samples", "49", "--threads",
                              str(threads), *extra], limit)
    return wall, cpu


def fmt(v, base, digits=2):
    if isinstance(v, str):
        return v
    if v is None:
        return "> limit"
    return f"{v:.{digits}f} s ({v / base:.2f}x)" if base else f"{v:.{digits}f} s"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vicinity")
    ap.add_argument("data", type=pathlib.Path)
    ap.add_argument("--limit", type=float, default=120.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-keep", action="store_true", help="skip the --keep-duplicates rows")
    ap.add_argument("--render-only", action="store_true", help="skip the bakes")
    a = ap.parse_args()
    inputs = make_inputs(a.vicinity, a.data)
    out = a.data / "degenerate-out"
    out.mkdir(exist_ok=True)
    results = []
    runs = [(name, path, []) for name, path in inputs.items()]
    if not a.no_keep:
        runs += [(f"{name} --keep-duplicates", inputs[name], ["--keep-duplicates"]) for name in ("twice", "eight", "coincident")]
    base_render = base_render_cpu = base_bvh = base_bake = base_bake_cpu = None
    for name, path, extra in runs:
        r, r_cpu, bvh, hidden = render(a.vicinity, path, out / "frame.png", a.limit, extra)
        b, b_cpu = ("not run", "not run") if a.render_only else bake(a.vicinity, path, out / "ao.exr", a.limit, extra, a.threads)
        if name == "normal":
            base_render, base_render_cpu, base_bvh, base_bake, base_bake_cpu = r, r_cpu, bvh, b, b_cpu
        results.append((name, r, r_cpu, bvh, hidden, b, b_cpu))
        print(f"  {name}: render {r} s (cpu {r_cpu}, BVH {bvh} s, {hidden} left out), bake {b} s (cpu {b_cpu})", flush=True)
    print()
    print("| input (20,000 particles) | render 1280x720 (trace + shade) | render process CPU | BVH build (spheres left out) "
          "| bake 16x16, S=49, wall | bake CPU |")
    print("|---|---|---|---|---|---|")
    for name, r, r_cpu, bvh, hidden, b, b_cpu in results:
        bvh_text = fmt(bvh, base_bvh, 3) + (f" ({hidden})" if hidden else "")
        print(f"| {name} | {fmt(r, base_render)} | {fmt(r_cpu, base_render_cpu)} | {bvh_text} | {fmt(b, base_bake)} "
              f"| {fmt(b_cpu, base_bake_cpu)} |")
    print(f"(ratios against the normal fireball in this run; '> limit': stopped after {a.limit:.0f} s)")


if __name__ == "__main__":
    main()
