"""The report's parsing and the SLO checker (report.py, prometheus.py), on hand-made inputs."""
import math

import pytest

import prometheus
import report

BEFORE = """# HELP vicinity_frames_sent_total x
# TYPE vicinity_frames_sent_total counter
vicinity_frames_sent_total 100
vicinity_errors_sent_total 2
process_cpu_seconds_total 10
process_resident_memory_bytes 104857600
vicinity_motion_to_photon_seconds_bucket{le="0.1"} 10
vicinity_motion_to_photon_seconds_bucket{le="0.2"} 10
vicinity_motion_to_photon_seconds_bucket{le="+Inf"} 10
vicinity_session_fps_fairness NaN
"""
AFTER = """vicinity_frames_sent_total 1300
vicinity_errors_sent_total 14
process_cpu_seconds_total 70
process_resident_memory_bytes 125829120
vicinity_motion_to_photon_seconds_bucket{le="0.1"} 60
vicinity_motion_to_photon_seconds_bucket{le="0.2"} 110
vicinity_motion_to_photon_seconds_bucket{le="+Inf"} 110
vicinity_session_fps_fairness 0.9
"""


def test_prometheus_parse_and_histogram_quantile_of_the_increase():
    before, after = prometheus.parse(BEFORE), prometheus.parse(AFTER)
    assert prometheus.value(after, "vicinity_frames_sent_total") == 1300
    assert math.isnan(prometheus.value(before, "vicinity_session_fps_fairness"))
    assert prometheus.value(after, "vicinity_motion_to_photon_seconds_bucket", le="0.2") == 110
    # 100 observations between the scrapes: 50 in (0, 0.1], 50 in (0.1, 0.2].
    assert prometheus.histogram_quantile(0.5, before, after, "vicinity_motion_to_photon_seconds") == pytest.approx(0.1)
    assert prometheus.histogram_quantile(0.75, before, after, "vicinity_motion_to_photon_seconds") == pytest.approx(0.15)
    assert prometheus.histogram_quantile(0.5, after, after, "vicinity_motion_to_photon_seconds") is None
    with pytest.raises(ValueError, match="line 1"):
        prometheus.parse("not a sample line at all\n")


def stats(viewer_p95=150.0, viewer_failures=0, malformed=12):
    row = lambda n, count, fails, p95: {"Name": n, "Request Count": float(count), "Failure Count": float(fails),  # noqa: E731
                                        "50%": p95 / 2, "95%": p95, "99%": p95 * 1.2}
    return {"viewer frame": row("viewer frame", 1000, viewer_failures, viewer_p95),
            "viewer refine": row("viewer refine", 100, 0, 400.0),
            "inspector crop": row("inspector crop", 10, 0, 300.0),
            "malformed garbage": row("malformed garbage", malformed, 0, 5.0),
            "bake submit": row("bake submit", 5, 0, 40.0), "bake status": row("bake status", 50, 0, 20.0),
            "Aggregated": row("Aggregated", 1177, viewer_failures, 150.0)}


PROFILE = {"name": "standard", "users": {"viewer": 2, "malformed": 1}, "viewport": "640x360", "particles": 200000}
RECORDS = [{"type": "viewer", "fps": 8.0, "seconds": 60.0}, {"type": "viewer", "fps": 12.0, "seconds": 60.0},
           {"type": "idler", "fps": 0.5, "seconds": 60.0}]
TIMELINE = [{"t": 2.0, "rss_bytes": 150 * 2**20, "sessions": 3, "fairness": 0.8, "queue_depth": 2},
            {"t": 4.0, "rss_bytes": 130 * 2**20, "sessions": 3, "fairness": 0.9, "queue_depth": 4}]


def figures(**kw):
    return report.summarize(stats(**kw), RECORDS, prometheus.parse(BEFORE), prometheus.parse(AFTER), TIMELINE, 60.0, 2,
                            PROFILE)


def test_summary_joins_client_and_server_figures():
    f = figures()
    assert f["total_fps"] == 20.0            # 1200 frames in 60 s, from the server's counter
    assert f["client_fps"] == pytest.approx(18.3, abs=0.05)  # 1100 viewer frames and refinements (no records)
    assert f["fairness"] == pytest.approx(0.8)  # 8 / mean(8, 12); the idler is not a viewer
    assert f["server_fairness_gauge"] == pytest.approx(0.85)
    assert f["server_cpu_cores"] == 1.0 and f["server_cpu_utilisation"] == 0.5
    assert f["rss_mib"] == {"start": 100.0, "peak": 150.0, "end": 120.0}
    assert f["rest_p95_ms"] == {"submit": 40.0, "status": 20.0}
    assert f["server_motion_to_photon"]["p50_ms"] == 100.0
    assert f["render_queue_depth"] == {"mean": 3, "max": 4}


SLO = {"failures_outside_malformed": 0, "min_malformed_replies": 10, "errors_only_malformed": True,
       "viewer_p95_ms": 200, "inspector_p95_ms": 500, "min_fairness": 0.5, "min_total_fps": 10, "rest_p95_ms": 100}


def test_client_frames_come_from_the_records_when_they_count_frames():
    records = [{"type": "viewer", "fps": 10.0, "seconds": 60.0, "frames": 600},
               {"type": "viewer", "fps": 10.0, "seconds": 60.0, "frames": 600}]
    f = report.summarize(stats(), records, prometheus.parse(BEFORE), prometheus.parse(AFTER), TIMELINE, 60.0, 2, PROFILE)
    assert f["client_fps"] == 20.0


def test_every_objective_met():
    checks = report.check(figures(), SLO)
    assert [c[0] for c in checks] == list(SLO)
    assert all(c[3] for c in checks), checks


def test_the_checker_bites_on_each_kind_of_miss():
    missed = lambda f: {c[0] for c in report.check(f, SLO) if not c[3]}  # noqa: E731
    assert missed(figures(viewer_p95=250.0)) == {"viewer_p95_ms"}
    assert missed(figures(viewer_failures=1)) == {"failures_outside_malformed"}
    # 12 Errors sent but only 5 counted by the malformed user: someone else got some.
    assert missed(figures(malformed=5)) == {"min_malformed_replies", "errors_only_malformed"}
    assert "min_fairness" in missed({**figures(), "fairness": 0.2})
    assert "min_fairness" in missed({**figures(), "fairness": None})  # unmeasured counts as missed
    with pytest.raises(ValueError, match="unknown objective 'p95'"):
        report.check(figures(), {"p95": 1})


def test_knee_and_rss_drift():
    steps = [{"users": 4, "p95_ms": 90}, {"users": 8, "p95_ms": 240}, {"users": 12, "p95_ms": 310}]
    assert report.knee(steps, 250) == 12
    assert report.knee(steps[:2], 250) is None
    timeline = [{"t": 60.0 * i, "rss_bytes": (100 + 3 * i) * 2**20} for i in range(10)]
    assert report.rss_drift_mib_per_min(timeline, warmup_s=120) == pytest.approx(3.0)


def test_markdown_names_every_objective_and_marks_misses():
    f = figures(viewer_p95=250.0)
    md = report.markdown(f, report.check(f, SLO), "make loadtest PROFILE=standard", "2-vCPU dev VM", "2026-12-16")
    assert "| viewer_p95_ms | 250 | 200 | **MISSED** |" in md
    assert "| total frames/s (server) | 20 |" in md
