"""Just enough of the Prometheus text format (0.0.4) to read the server's GET /metrics: samples
by name and labels, and quantiles of a histogram's increase between two scrapes (linear within
a bucket, as PromQL's histogram_quantile)."""
import math
import re

_SAMPLE = re.compile(r'^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{[^}]*\})?\s+(\S+)$')
_LABEL = re.compile(r'([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)"')


def parse(text):
    """{(name, ((label, value), ...)): float} of every sample line; comments are skipped."""
    samples = {}
    for number, line in enumerate(text.splitlines(), 1):
        if not line or line.startswith("#"):
            continue
        m = _SAMPLE.match(line)
        if not m:
            raise ValueError(f"/metrics line {number}: not 'name{{labels}} value': {line!r}")
        labels = tuple(sorted(_LABEL.findall(m.group(2) or "")))
        value = m.group(3)
        samples[(m.group(1), labels)] = float("nan") if value == "NaN" else float(value)
    return samples


def value(samples, name, default=None, **labels):
    return samples.get((name, tuple(sorted(labels.items()))), default)


def buckets(samples, name):
    """[(upper bound, cumulative count)] of histogram `name`, ascending, +Inf last."""
    out = []
    for (n, labels), v in samples.items():
        if n == name + "_bucket":
            le = dict(labels)["le"]
            out.append((math.inf if le == "+Inf" else float(le), v))
    return sorted(out)


def histogram_quantile(q, before, after, name):
    """The q-quantile (seconds) of what histogram `name` observed between two scrapes; None
    when it observed nothing. Inside a bucket the value is interpolated linearly; in +Inf it is
    the highest finite bound."""
    b0 = dict(buckets(before, name)) if before else {}
    counts = [(le, c - b0.get(le, 0.0)) for le, c in buckets(after, name)]
    if not counts or counts[-1][1] <= 0:
        return None
    rank = q * counts[-1][1]
    lower, below = 0.0, 0.0
    for le, cumulative in counts:
        if cumulative >= rank:
            if math.isinf(le):
                return lower
            inside = cumulative - below
            return lower + (le - lower) * ((rank - below) / inside if inside > 0 else 0.0)
        lower, below = le, cumulative
    return lower
