#!/usr/bin/python3
"""`make loadtest PROFILE=NAME [WORKERS=N]`: starts `vicinity serve` on a generated fireball
scene, runs Locust headless on the profile (profiles.toml) with tests/load/locustfile.py (in
one process, or a master and N workers), scrapes the server's /metrics before, every 2 s during
and after the run, writes the report under OUT (Locust's CSV and HTML, metrics-*.txt,
timeline.csv, summary.json, summary.md) and exits 1 when an objective of slo.toml is missed
(2 when the run itself broke). docs/LOADTEST.md."""
import argparse
import csv
import datetime
import json
import os
import pathlib
import resource
import signal
import socket
import subprocess
import sys
import threading
import time
import tomllib
import urllib.request

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
import prometheus  # noqa: E402
import report  # noqa: E402

PYTHON = "/usr/bin/python3"  # Debian's, which has python3-locust and the other test packages


class Server:
    """`vicinity serve ... --listen 127.0.0.1:0`: the port from its first stdout line; stderr to a log."""

    def __init__(self, binary, args, log_path):
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen([binary, "serve", *map(str, args), "--listen", "127.0.0.1:0"],
                                     stdout=subprocess.PIPE, stderr=self.log, text=True)
        line = self.proc.stdout.readline().strip()
        prefix = "vicinity serve: listening on "
        if not line.startswith(prefix):
            self.proc.kill()
            raise RuntimeError(f"serve did not start: stdout {line!r}; see {log_path}")
        self.http = line[len(prefix):].rstrip("/")
        threading.Thread(target=self.proc.stdout.read, daemon=True).start()

    def metrics(self):
        with urllib.request.urlopen(self.http + "/metrics", timeout=10) as r:
            return r.read().decode()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.proc.returncode


class Scraper(threading.Thread):
    """GET /metrics every `interval` s into rows of the timeline (t from the start)."""
    FIELDS = ["t", "rss_bytes", "cpu_seconds", "queue_depth", "sessions", "frames_sent", "fairness"]

    def __init__(self, server, interval=2.0):
        super().__init__(daemon=True)
        self.server, self.interval = server, interval
        self.rows, self.stopping = [], threading.Event()
        self.t0 = time.monotonic()

    def run(self):
        while not self.stopping.wait(self.interval):
            try:
                s = prometheus.parse(self.server.metrics())
            except OSError:
                continue  # a scrape that timed out under load: the next one counts
            v = lambda n: prometheus.value(s, n)  # noqa: E731
            self.rows.append({"t": round(time.monotonic() - self.t0, 2), "rss_bytes": v("process_resident_memory_bytes"),
                              "cpu_seconds": v("process_cpu_seconds_total"), "queue_depth": v("vicinity_render_queue_depth"),
                              "sessions": v("vicinity_sessions"), "frames_sent": v("vicinity_frames_sent_total"),
                              "fairness": v("vicinity_session_fps_fairness")})

    def write(self, path):
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=self.FIELDS)
            w.writeheader()
            w.writerows(self.rows)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def scene_for(binary, particles, root):
    """build/loadtest/scene-N/fireball.ply (scene id "fireball"), generated once."""
    path = root / f"scene-{particles}" / "fireball.ply"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([binary, "gen", "fireball", "-n", str(particles), "-o", str(path)], check=True,
                       stdout=subprocess.DEVNULL)
    return path


def load_profile(name, path):
    profiles = tomllib.loads(path.read_text())
    if name not in profiles:
        raise SystemExit(f"{path}: no profile '{name}' (have: {', '.join(profiles)})")
    return {"name": name, **profiles[name]}


def run_locust(profile, server, out, workers, timeout_s):
    env = {**os.environ, "VICINITY_LOAD_PROFILE": json.dumps(profile), "VICINITY_LOAD_OUT": str(out)}
    base = [PYTHON, "-m", "locust", "-f", str(HERE / "locustfile.py"), "--loglevel", "WARNING"]
    cmd = base + ["--headless", "--host", server.http, "--csv", str(out / "locust"), "--csv-full-history",
                  "--html", str(out / "locust.html"), "--stop-timeout", "10", "--only-summary"]
    if "steps" not in profile:
        total = sum(int(n) for n in profile["users"].values())
        cmd += ["-u", str(total), "-r", str(profile.get("spawn_rate", total)), "-t", f"{int(profile['duration_s'])}s"]
    procs = []
    if workers:
        port = free_port()
        cmd += ["--master", "--master-bind-host", "127.0.0.1", "--master-bind-port", str(port),
                "--expect-workers", str(workers), "--expect-workers-max-wait", "60"]
    log = open(out / "locust.log", "w")
    master = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=HERE)
    for i in range(workers):
        procs.append(subprocess.Popen(base + ["--worker", "--master-host", "127.0.0.1", "--master-port", str(port)],
                                      env=env, stdout=open(out / f"locust-worker-{i + 1}.log", "w"),
                                      stderr=subprocess.STDOUT, cwd=HERE))
    try:
        master.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        master.kill()
        master.wait()
    for p in procs:
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
    log.close()
    return master.returncode, " ".join(cmd)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", default="smoke")
    ap.add_argument("--workers", type=int, default=0, help="Locust workers (0: one local process)")
    ap.add_argument("--bin", default=str(ROOT / "build" / "release" / "bin" / "vicinity"))
    ap.add_argument("--out", help="report folder (default build/loadtest/PROFILE)")
    ap.add_argument("--profiles", default=str(HERE / "profiles.toml"))
    ap.add_argument("--slo", default=str(HERE / "slo.toml"))
    ap.add_argument("--threads", type=int, help="the server's render threads (default: all cores)")
    ap.add_argument("--duration", type=float, help="override the profile's duration_s")
    args = ap.parse_args()

    profile = load_profile(args.profile, pathlib.Path(args.profiles))
    if args.duration:
        profile["duration_s"] = args.duration
    slo = tomllib.loads(pathlib.Path(args.slo).read_text()).get(args.profile, {})
    out = pathlib.Path(args.out) if args.out else ROOT / "build" / "loadtest" / args.profile
    if out.exists():
        for f in out.rglob("*"):
            if f.is_file():
                f.unlink()
    (out / "state").mkdir(parents=True, exist_ok=True)
    scene = scene_for(args.bin, int(profile["particles"]), ROOT / "build" / "loadtest")

    serve_args = ["--scene", scene, "--data", scene.parent, "--state-dir", out / "state", "--max-sessions", "256"]
    if args.threads:
        serve_args += ["--threads", args.threads]
    server = Server(args.bin, serve_args, out / "serve.log")
    try:
        before_text = server.metrics()
        (out / "metrics-before.txt").write_text(before_text)
        scraper = Scraper(server)
        scraper.start()
        t0 = time.monotonic()
        expected = profile.get("duration_s") or len(profile.get("steps", [])) * float(profile.get("step_s", 0))
        rc, command = run_locust(profile, server, out, args.workers, timeout_s=expected + 180)
        duration = time.monotonic() - t0
        scraper.stopping.set()
        scraper.join()
        after_text = server.metrics()
        (out / "metrics-after.txt").write_text(after_text)
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        serve_rc = server.stop()
    scraper.write(out / "timeline.csv")

    stats_path = out / "locust_stats.csv"
    if not stats_path.exists():
        print(f"loadtest: Locust wrote no statistics (exit {rc}); see {out / 'locust.log'}", file=sys.stderr)
        return 2
    records = []
    for f in sorted(out.glob("users-*.json")):
        records += json.loads(f.read_text())
    steps_path = out / "stress-steps.json"
    steps = json.loads(steps_path.read_text()) if steps_path.exists() else ([] if "steps" in profile else None)
    # Locust's -t counts from the last user spawned; the run's own span is what frames are over.
    figures = report.summarize(report.read_stats(stats_path), records, prometheus.parse(before_text),
                               prometheus.parse(after_text), scraper.rows, duration, os.cpu_count(), profile, steps)
    figures["load_generator_cpu_cores"] = round((children.ru_utime + children.ru_stime) / duration, 2)
    figures["workers"] = args.workers
    figures["server_exit"] = serve_rc
    checks = report.check(figures, slo)
    if serve_rc != 0:
        checks.append(("server exits 0 on SIGTERM", serve_rc, 0, False))
    shown = (f"make loadtest PROFILE={args.profile}" + (f" WORKERS={args.workers}" if args.workers else "")
             + (f" (serve --threads {args.threads})" if args.threads else ""))
    load = os.getloadavg()
    machine = f"{os.cpu_count()}-vCPU dev VM, load average {load[0]:.2f} at the end"
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    figures["machine"], figures["date"], figures["locust_command"] = machine, date, command
    (out / "summary.json").write_text(json.dumps(figures, indent=1))
    md = report.markdown(figures, checks, shown, machine, date)
    (out / "summary.md").write_text(md)
    print(md)
    missed = [c for c in checks if not c[3]]
    if missed:
        print(f"loadtest: {len(missed)} objective(s) missed: " + ", ".join(c[0] for c in missed), file=sys.stderr)
        return 1
    print(f"loadtest: {args.profile}: every objective met; report in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
