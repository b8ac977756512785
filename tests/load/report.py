"""The load test's report: Locust's CSV statistics, the users' own records and the server's
/metrics scrapes joined into one set of figures (summary.json), checked against slo.toml and
written as summary.md. Pure functions of files and dicts; run_profile.py calls them."""
import csv
import json
import math
import statistics

import prometheus

SESSION_TYPES = ("viewer", "inspector", "idler", "malformed")
FRAME_KINDS = ("frame", "refine")


def read_stats(path):
    """Locust's <prefix>_stats.csv as {name: row}, numbers as floats (None for N/A)."""
    rows = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            parsed = {}
            for k, v in row.items():
                try:
                    parsed[k] = float(v)
                except (TypeError, ValueError):
                    parsed[k] = None if v in ("N/A", "", None) else v
            rows[row["Name"]] = parsed
    return rows


def read_history(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _pct(row, key):
    return None if row is None else row.get(key)


def fairness(records, user_type="viewer", min_seconds=5.0):
    """Lowest fps over the mean of the users of one type that ran at least min_seconds."""
    fps = [r["fps"] for r in records if r["type"] == user_type and r["seconds"] >= min_seconds]
    if not fps or statistics.mean(fps) == 0:
        return None
    return min(fps) / statistics.mean(fps)


def rss_drift_mib_per_min(timeline, warmup_s):
    """Least-squares slope of the server's RSS after the warm-up, MiB per minute."""
    points = [(row["t"], row["rss_bytes"] / 2**20) for row in timeline
              if row["t"] >= warmup_s and row.get("rss_bytes") is not None]
    if len(points) < 3:
        return None
    mt = statistics.mean(t for t, _ in points)
    mr = statistics.mean(r for _, r in points)
    den = sum((t - mt) ** 2 for t, _ in points)
    return None if den == 0 else 60.0 * sum((t - mt) * (r - mr) for t, r in points) / den


def knee(steps, threshold_ms):
    """The users of the first stress step whose p95 passed the threshold; None if none did."""
    for s in steps:
        if s.get("p95_ms") is not None and s["p95_ms"] > threshold_ms:
            return s["users"]
    return None


def summarize(stats, records, before, after, timeline, duration_s, cores, profile, stress_steps=None):
    """Every figure of the report, as a JSON-able dict."""
    def count(name, key="Request Count"):
        row = stats.get(name)
        return int(row[key]) if row and row.get(key) is not None else 0

    names = [n for n in stats if n != "Aggregated"]
    latency = {}
    for n in names:
        row = stats[n]
        latency[n] = {"count": int(row["Request Count"]), "failures": int(row["Failure Count"]),
                      "p50_ms": _pct(row, "50%"), "p95_ms": _pct(row, "95%"), "p99_ms": _pct(row, "99%")}
    # The users' own counts when there are records: with workers, Locust's statistics lack each
    # worker's last reporting interval (up to 3 s), the records do not.
    client_frames = (sum(r.get("frames", 0) for r in records) if any("frames" in r for r in records)
                     else sum(count(f"{t} {k}") for t in SESSION_TYPES for k in FRAME_KINDS))
    failures = {n: v["failures"] for n, v in latency.items() if v["failures"]}
    malformed_names = [n for n in names if n.startswith("malformed ")]
    malformed_records = [r for r in records if r["type"] == "malformed" and "errors" in r]
    malformed_replies = (sum(r["errors"] for r in malformed_records) if malformed_records
                         else sum(latency[n]["count"] - latency[n]["failures"] for n in malformed_names if n != "malformed connect"))
    m = lambda samples, name: prometheus.value(samples, name)  # noqa: E731

    def delta(name):  # None when the server does not export it
        a, b = m(after, name), m(before, name)
        return None if a is None or b is None else a - b

    frames_delta = delta("vicinity_frames_sent_total")
    errors_delta = delta("vicinity_errors_sent_total")
    cpu_delta = delta("process_cpu_seconds_total")
    rss = [row["rss_bytes"] for row in timeline if row.get("rss_bytes") is not None]
    rss += [v for v in (m(before, "process_resident_memory_bytes"), m(after, "process_resident_memory_bytes")) if v is not None]
    per_s = lambda v: None if v is None or duration_s <= 0 else v / duration_s  # noqa: E731
    server_m2p = {f"p{int(q * 100)}_ms": (None if v is None else round(v * 1000, 1)) for q in (0.5, 0.95, 0.99)
                  for v in [prometheus.histogram_quantile(q, before, after, "vicinity_motion_to_photon_seconds")]}
    during = [row for row in timeline if row.get("sessions")]
    fair_gauges = [row["fairness"] for row in during if row.get("fairness") is not None and not math.isnan(row["fairness"])]
    depths = [row["queue_depth"] for row in during if row.get("queue_depth") is not None]
    figures = {
        "profile": profile["name"],
        "duration_s": round(duration_s, 1),
        "users": profile.get("users") or {profile.get("ramp", "viewer"): "steps"},
        "viewport": profile.get("viewport"),
        "particles": profile.get("particles"),
        "total_fps": _round(per_s(frames_delta)),
        "client_fps": round(client_frames / duration_s, 1) if duration_s > 0 else None,
        "viewer_fps_mean": _round(statistics.mean([r["fps"] for r in records if r["type"] == "viewer"] or [0])),
        "fairness": _round(fairness(records), 3),
        "server_fairness_gauge": _round(statistics.median(fair_gauges), 3) if fair_gauges else None,
        "latency": latency,
        "server_motion_to_photon": server_m2p,
        "failures": failures,
        "failures_outside_malformed": sum(v for n, v in failures.items() if not n.startswith("malformed ")),
        "malformed_replies": malformed_replies,
        "malformed_users": int((profile.get("users") or {}).get("malformed", 0)),
        "server_errors_sent": None if errors_delta is None else int(errors_delta),
        "rss_mib": {"start": _mib(m(before, "process_resident_memory_bytes")), "peak": _mib(max(rss, default=None)),
                    "end": _mib(m(after, "process_resident_memory_bytes"))},
        "server_cpu_cores": _round(per_s(cpu_delta), 2),
        "server_cpu_utilisation": _round(per_s(cpu_delta) and per_s(cpu_delta) / cores, 3),
        "cores": cores,
        "render_queue_depth": {"mean": _round(statistics.mean(depths)) if depths else None,
                               "max": max(depths) if depths else None},
        "rest_p95_ms": {"submit": _pct(stats.get("bake submit"), "95%"), "status": _pct(stats.get("bake status"), "95%")},
        "users_records": len(records),
    }
    if "rss_warmup_s" in profile:
        figures["rss_drift_mib_per_min"] = _round(rss_drift_mib_per_min(timeline, profile["rss_warmup_s"]), 3)
    if stress_steps is not None:
        figures["stress_steps"] = stress_steps
        figures["knee_users"] = knee(stress_steps, profile["knee_p95_ms"])
        figures["knee_p95_ms"] = profile["knee_p95_ms"]
    return figures


def _round(v, digits=1):
    return None if v is None else round(v, digits)


def _mib(b):
    return None if b is None else round(b / 2**20, 1)


def _max_p95(figures, prefix):
    values = [v["p95_ms"] for n, v in figures["latency"].items()
              if n.startswith(prefix) and not n.endswith(" connect") and v["p95_ms"] is not None]
    return max(values) if values else None


def check(figures, slo):
    """[(objective, measured, threshold, met)] for every objective in `slo` (one profile's table).
    A figure that could not be measured misses its objective."""
    def at_most(v, limit):
        return v is not None and v <= limit

    def at_least(v, limit):
        return v is not None and v >= limit

    measures = {
        "failures_outside_malformed": (lambda: figures["failures_outside_malformed"], at_most),
        "min_malformed_replies": (lambda: figures["malformed_replies"], at_least),
        "viewer_p95_ms": (lambda: (figures["latency"].get("viewer frame") or {}).get("p95_ms"), at_most),
        "inspector_p95_ms": (lambda: _max_p95(figures, "inspector "), at_most),
        "min_fairness": (lambda: figures["fairness"], at_least),
        "min_total_fps": (lambda: figures["total_fps"], at_least),
        "rest_p95_ms": (lambda: max([v for v in figures["rest_p95_ms"].values() if v is not None], default=None), at_most),
        "max_rss_drift_mib_per_min": (lambda: figures.get("rss_drift_mib_per_min"), at_most),
    }
    results = []
    for objective, threshold in slo.items():
        if objective == "errors_only_malformed":
            # Every Error the server sent was a reply a malformed user counted (give or take one
            # per malformed user for a reply in flight when the test stopped), and no other user
            # reported an Error.
            others = sum(v for n, v in figures["failures"].items() if n.endswith(" error") and not n.startswith("malformed "))
            sent = figures["server_errors_sent"]
            extra = None if sent is None else sent - figures["malformed_replies"]
            ok = others == 0 and extra is not None and 0 <= extra <= figures["malformed_users"]
            results.append((objective, f"{figures['server_errors_sent']} sent, {figures['malformed_replies']} "
                                       f"counted, {others} elsewhere", threshold, ok or not threshold))
            continue
        if objective not in measures:
            raise ValueError(f"slo: unknown objective '{objective}' (known: {', '.join(sorted(measures))}, errors_only_malformed)")
        get, test = measures[objective]
        v = get()
        results.append((objective, v, threshold, test(v, threshold)))
    return results


def _fmt(v):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def markdown(figures, checks, command, machine, date):
    f = figures
    lines = [f"# Load test: {f['profile']}", "",
             f"- command: `{command}`", f"- machine: {machine}", f"- date: {date}",
             f"- scene: {f['particles']} particles, viewport {f['viewport']}, users {json.dumps(f['users'])}, "
             f"{f['duration_s']} s", "",
             "| figure | value |", "|---|---|",
             f"| total frames/s (server) | {_fmt(f['total_fps'])} |",
             f"| frames/s received by the users | {_fmt(f['client_fps'])} |",
             f"| viewer fps, mean | {_fmt(f['viewer_fps_mean'])} |",
             f"| fairness (viewer fps, min / mean) | {_fmt(f['fairness'])} |",
             f"| server fairness gauge (median during the run) | {_fmt(f['server_fairness_gauge'])} |",
             f"| server motion-to-photon p50 / p95 / p99 ms | {_fmt(f['server_motion_to_photon']['p50_ms'])} / "
             f"{_fmt(f['server_motion_to_photon']['p95_ms'])} / {_fmt(f['server_motion_to_photon']['p99_ms'])} |",
             f"| failures (outside the malformed user) | {_fmt(f['failures_outside_malformed'])} |",
             f"| malformed user: Error replies counted / server Errors sent | {f['malformed_replies']} / {f['server_errors_sent']} |",
             f"| server RSS start / peak / end MiB | {_fmt(f['rss_mib']['start'])} / {_fmt(f['rss_mib']['peak'])} / "
             f"{_fmt(f['rss_mib']['end'])} |",
             f"| server CPU (cores busy, of {f['cores']}) | {_fmt(f['server_cpu_cores'])} "
             f"({_fmt(round(100 * f['server_cpu_utilisation'], 1) if f['server_cpu_utilisation'] is not None else None)} %) |",
             f"| load generator CPU (cores busy: Locust processes) | {_fmt(f.get('load_generator_cpu_cores'))} |",
             f"| render queue depth mean / max | {_fmt(f['render_queue_depth']['mean'])} / {_fmt(f['render_queue_depth']['max'])} |",
             f"| REST p95 submit / status ms | {_fmt(f['rest_p95_ms']['submit'])} / {_fmt(f['rest_p95_ms']['status'])} |"]
    if "rss_drift_mib_per_min" in f:
        lines.append(f"| server RSS drift MiB/min (after warm-up) | {_fmt(f['rss_drift_mib_per_min'])} |")
    if "knee_users" in f:
        steps = ", ".join(f"{s['users']}: {_fmt(s['p95_ms'])}" for s in f["stress_steps"])
        lines.append(f"| knee: users at which viewer p95 passes {_fmt(f['knee_p95_ms'])} ms | "
                     f"{_fmt(f['knee_users']) if f['knee_users'] is not None else 'not reached'} |")
        lines.append(f"| stress steps (users: p95 ms) | {steps} |")
    lines += ["", "Latency by request (Locust; ms):", "",
              "| request | count | failures | p50 | p95 | p99 |", "|---|---|---|---|---|---|"]
    for n, v in sorted(f["latency"].items()):
        lines.append(f"| {n} | {v['count']} | {v['failures']} | {_fmt(v['p50_ms'])} | {_fmt(v['p95_ms'])} | {_fmt(v['p99_ms'])} |")
    lines += ["", "SLO (slo.toml):", "", "| objective | measured | threshold | met |", "|---|---|---|---|"]
    for objective, measured, threshold, ok in checks:
        lines.append(f"| {objective} | {_fmt(measured)} | {_fmt(threshold)} | {'yes' if ok else '**MISSED**'} |")
    return "\n".join(lines) + "\n"
