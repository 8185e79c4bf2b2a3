"""A sweep's results gathered: one tidy table, one wide table, one plot per metric and axis."""

from __future__ import annotations

import re

from ..plotting import StudyFigure
from . import metrics as mx
from .runner import finite
from .spec import Sweep


def tidy_rows(sweep: Sweep, results: list[dict]) -> list[dict]:
    """One row per case, metric and cycle: case, id, status, every axis, metric (as written), cycle, value."""
    rows = []
    cycles_of = {c.case_id: c.cycles for c in sweep.cases}
    for r in results:
        base = {"case": r["index"], "id": r["id"], "status": r["status"], **r["axes"]}
        for metric in sweep.metrics:
            for path, cycle in mx.expand(metric, cycles_of[r["id"]]):
                value = r["metrics"].get(path)
                rows.append({**base, "metric": metric, "cycle": cycle or "", "value": value if finite(value) else ""})
        if not sweep.metrics:
            rows.append(base)
    return rows


def wide_rows(results: list[dict]) -> list[dict]:
    """One row per case: axes, status, error, elapsed time and every metric path."""
    return [{"case": r["index"], "id": r["id"], "status": r["status"], **r["axes"],
             **{k: (v if finite(v) else "") for k, v in r["metrics"].items()},
             "error": r.get("error", ""), "elapsed_s": r.get("elapsed_s", "")} for r in results]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text.replace("{cycle}", "cycle")).strip("_")


#: unit suffixes of summary keys and axis names (longest first) and how a plot writes them
UNITS = (("_Wh_per_km", "Wh/km"), ("_kWh", "kWh"), ("_Wh", "Wh"), ("_pct", "%"), ("_kW", "kW"), ("_kw", "kW"),
         ("_kph", "km/h"), ("_kgm2", "kg m$^2$"), ("_mps2", "m/s$^2$"), ("_nm", "Nm"), ("_Ah", "Ah"), ("_As", "As"),
         ("_kg", "kg"), ("_A", "A"), ("_s", "s"), ("_rel", "relative"), ("_eur_per_kwh", "EUR/kWh"),
         ("_eur_per_km", "EUR/km"), ("_eur", "EUR"), ("_c", "°C"))
#: key words written in full or as usual abbreviations
WORDS = {"hv": "HV", "bev": "BEV", "em": "EM", "fw": "flywheel", "cvt": "CVT", "soe": "SOE", "soc": "SOC",
         "rt": "round-trip", "rms": "RMS", "dp": "DP", "nlp": "NLP", "c": "C", "2c": "2C", "accel": "acceleration",
         "avg": "average", "eff": "efficiency", "dke": "KE rise", "ke": "KE", "drs": "driveshaft"}
#: path segments that only locate a value (the cycle is in the legend)
LOCATORS = ("cycles", "{cycle}")


def words(key: str) -> str:
    """A summary key or axis name in words with its unit: ``energy_Wh_per_km`` -> ``energy per km [Wh/km]``,
    ``hv_vs_bev_energy_pct`` -> ``HV vs BEV energy [%]``, ``accel_0_100_s`` -> ``acceleration 0-100 km/h [s]``."""
    unit = ""
    for suffix, text in UNITS:
        if key.endswith(suffix) and len(key) > len(suffix):
            key, unit = key[: -len(suffix)], text
            break
    phrase = " ".join(WORDS.get(w, w) for w in re.split(r"[_\-.]+", key) if w)
    phrase = phrase.replace("0 100", "0-100 km/h")
    return f"{phrase} [{unit}]" if unit else phrase


def metric_words(metric: str, cycles: set[str] = frozenset()) -> str:
    """A metric path in words: its locating segments dropped, the vehicle or model it belongs to first
    (``cycles.{cycle}.hv.energy_Wh_per_km`` -> ``HV: energy per km [Wh/km]``)."""
    segs = [s for s in mx.keys_in_words(metric) if s not in LOCATORS and s not in cycles]
    if not segs:
        return metric
    context = [WORDS.get(s, s) for s in segs[:-1]]
    return (", ".join(context) + ": " if context else "") + words(segs[-1])


def _series(sweep: Sweep, mrows: list[dict], axis, names: list[str], categorical: bool) -> dict:
    """The points of one plot by series: (cycle, other axes' values) -> [(x, value)]; against a categorical
    cycles axis the cycle is the category, not a series."""
    others = [n for n in names if n != axis.name]
    series: dict[tuple, list] = {}
    for r in mrows:
        cycle = "" if categorical and str(r[axis.name]) == r["cycle"] else r["cycle"]
        key = (cycle,) + tuple(str(r[n]) if isinstance(r[n], (list, dict)) else r[n] for n in others)
        series.setdefault(key, []).append((r[axis.name], r["value"]))
    return series


def _label(key: tuple, others: list[str]) -> str | None:
    parts = [key[0]] * bool(key[0]) + [f"{n}={v}" for n, v in zip(others, key[1:]) if str(v) != key[0]]
    return ", ".join(parts) or None


def _draw_categorical(ax, series: dict, order: list[str], others: list[str]) -> None:
    """Grouped bars (up to 8 series) or dodged markers: one slot per category, no lines between categories."""
    keys = list(series)[:60]
    width = 0.8 / max(1, len(keys))
    for i, key in enumerate(keys):
        pts = [(order.index(str(x)), y) for x, y in series[key] if str(x) in order]
        xs = [x - 0.4 + width * (i + 0.5) for x, _ in pts]
        ys = [y for _, y in pts]
        if len(keys) <= 8:
            ax.bar(xs, ys, width * 0.9, color=f"C{i % 10}", label=_label(key, others))
        else:
            ax.plot(xs, ys, "o", ms=3, color=f"C{i % 10}", label=_label(key, others))
    ax.set_xticks(range(len(order)))
    ax.set_xticklabels(order, rotation=20 if max(map(len, order), default=0) > 8 else 0)
    ax.axhline(0, color="k", lw=0.6)


def _draw_numeric(ax, series: dict, others: list[str], sampled: bool) -> None:
    cycles = list(dict.fromkeys(k[0] for k in series))            # a colour per cycle,
    combos = list(dict.fromkeys(k[1:] for k in series))            # a line style per other-axes point
    styles = [("o", "-"), ("s", "--"), ("^", ":"), ("v", "-."), ("D", "-"), ("x", "--")]
    for key, pts in list(series.items())[:60]:
        pts = sorted(pts)
        marker, line = styles[combos.index(key[1:]) % len(styles)]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, ls="none" if sampled else line, ms=3, lw=1,
                color=f"C{cycles.index(key[0]) % 10}", label=_label(key, others))


def _mark_failed(ax, mrows: list[dict], axis: str, others: list[str], order: list[str] | None) -> bool:
    """A red x at the foot of the axes at each axis value whose case failed (no value to plot: results.csv says
    why), one row of them per point of the ``others`` axes, named in the legend; ``order``: the categories of a
    categorical axis. True if there was one."""
    failed = [r for r in mrows if r["status"] != "ok"]
    groups = dict.fromkeys(tuple(r.get(n) for n in others) for r in failed)
    for i, group in enumerate(groups):
        xs = list(dict.fromkeys(r[axis] for r in failed if tuple(r.get(n) for n in others) == group))
        if order is not None:
            xs = [order.index(str(x)) for x in xs if str(x) in order]
        where = ", ".join(f"{n}={v}" for n, v in zip(others, group))           # as the series are labelled
        ax.plot(xs, [0.03 + 0.05 * i] * len(xs), "x", color="red", ms=7, mew=1.5, transform=ax.get_xaxis_transform(),
                clip_on=False, label=f"case failed{': ' + where if where else ''} (results.csv)")
    return bool(groups)


def plots(sweep: Sweep, rows: list[dict]) -> dict:
    """For each metric and axis: the metric against the axis (a numeric axis: one line per cycle and combination
    of the other axes, points for sampled sweeps; a categorical axis: grouped bars or markers per category),
    titled in words with units; figures by file stem ``plot_<metric>__<axis>``."""
    written = {}
    names = [a.name for a in sweep.axes]
    all_cycles = {r["cycle"] for r in rows if r.get("cycle")}
    for metric in sweep.metrics:
        mrows = [r for r in rows if r.get("metric") == metric and r["value"] != ""]
        if not mrows:
            continue
        for axis in sweep.axes:
            others = [n for n in names if n != axis.name]
            categorical = not all(isinstance(r[axis.name], (int, float)) and not isinstance(r[axis.name], bool)
                                  for r in mrows)
            series = _series(sweep, mrows, axis, names, categorical)
            # not pyplot's (a sweep has many, none stays open); constrained: the figure keeps room for the legend
            fig = StudyFigure(figsize=(7.5, 4), layout="constrained")
            ax = fig.subplots()
            order = list(dict.fromkeys(str(v) for v in axis.values)) if categorical else None
            if categorical:
                _draw_categorical(ax, series, order, others)
            else:
                _draw_numeric(ax, series, others, sweep.combine == "sample")
            failed = _mark_failed(ax, [r for r in rows if r.get("metric") == metric], axis.name, others, order)
            title = metric_words(metric, all_cycles)
            ax.set_xlabel(words(axis.name))
            ax.set_ylabel(title.split(": ", 1)[-1])
            ax.set_title(f"{title}\nagainst {words(axis.name)}", fontsize=9)
            if len(series) > 1 or any(k[0] for k in series) or failed:      # beside the axes, not over the data
                ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
            ax.grid(alpha=0.3)
            written[f"plot_{_slug(metric)}__{_slug(axis.name)}"] = fig
    return written
