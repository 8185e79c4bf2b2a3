"""Metric paths: dotted keys into a study's ``summary.json`` (``cycles.{cycle}.hv.energy_Wh_per_km``).

A study declares the paths it writes as patterns (``METRICS`` in its module): tuples of segments, each a literal
key, :data:`CYCLE` (one of the run's cycles; written ``{cycle}`` in a sweep file to mean every cycle of the case),
:data:`ANY` (any key: nested tables whose keys depend on the run; such a key may hold dots, as a basic ratio
``0.25`` does, and is written as it is) or a collection of allowed keys. A sweep's
metric is valid when some pattern matches it segment by segment; a metric that still does not resolve in a
case's summary is recorded as missing for that case.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Iterable

CYCLE = "{cycle}"
ANY = "*"


def segments(metric: str) -> list[str]:
    return metric.split(".")


def keys_in_words(metric: str) -> list[str]:
    """The keys of a metric path for a reader, a decimal number kept whole (``gear_ratios.table11.0.25.G_m`` ->
    gear_ratios, table11, 0.25, G_m)."""
    return re.findall(r"-?\d+\.\d+(?=\.|$)|[^.]+", metric)


def _segment_ok(seg: str, spec) -> bool:
    if spec == ANY:
        return True
    if spec == CYCLE:
        return True                         # {cycle} or a cycle's name
    if isinstance(spec, str):
        return seg == spec
    return seg in spec


def _matches(segs: list[str], pattern: tuple) -> bool:
    if not pattern or not segs:
        return not pattern and not segs
    head, rest = pattern[0], pattern[1:]
    if head == ANY:                        # a key may hold dots (a basic ratio "0.25"): one segment or more
        return any(_matches(segs[n:], rest) for n in range(1, len(segs) - len(rest) + 1))
    return _segment_ok(segs[0], head) and _matches(segs[1:], rest)


def matches(metric: str, patterns: Iterable[tuple]) -> bool:
    segs = segments(metric)
    return any(_matches(segs, tuple(p)) for p in patterns)


def suggestions(metric: str, patterns: Iterable[tuple]) -> str:
    """The declared patterns as text, for an error message (those sharing the first segment first)."""
    texts = [".".join(q if isinstance(q, str) else "<key>" for q in p) for p in patterns]
    first = segments(metric)[0]
    texts.sort(key=lambda t: (not t.startswith(first + "."), t))
    return ", ".join(dict.fromkeys(texts))


def allowed_keys(metric: str, patterns: Iterable[tuple]) -> list[str]:
    """Keys allowed in the last segment of the patterns matching all but the last segment (for messages)."""
    segs = segments(metric)
    out: list[str] = []
    for p in patterns:
        if len(p) == len(segs) and all(_segment_ok(s, q) for s, q in zip(segs[:-1], p[:-1])):
            last = p[-1]
            if isinstance(last, Collection) and not isinstance(last, str):
                out.extend(sorted(last))
    return out


def expand(metric: str, cycles: list[str]) -> list[tuple[str, str | None]]:
    """(path, cycle) for each cycle of the case when the metric has ``{cycle}``, else [(metric, None)]."""
    if CYCLE not in segments(metric):
        return [(metric, None)]
    return [(metric.replace(CYCLE, c), c) for c in cycles]


def resolve(summary: dict, path: str):
    """The value at a dotted path of a summary (KeyError naming the first missing segment). A key that holds dots
    is written as it is (``gear_ratios.table11.0.25.G_m``): at each level the longest run of segments that is a key."""
    node, segs = summary, segments(path)
    while segs:
        n = next((n for n in range(len(segs), 0, -1) if isinstance(node, dict) and ".".join(segs[:n]) in node), 0)
        if n == 0:
            raise KeyError(f"{path}: no key {segs[0]!r}")
        node, segs = node[".".join(segs[:n])], segs[n:]
    return node
