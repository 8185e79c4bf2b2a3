"""Ratios a summary reports, or null with the reason: one rule for every efficiency, share and relative difference.

A ratio of energies means something only when its denominator is a positive flow that is not a near-zero share of
the gross flow it is the net of (a cycle that only decelerates, or runs downhill, leaves the battery's net energy
a small difference of two large flows, and a percentage of it measures that small net); an efficiency is also only
a number between 0 and 100 %. Where the rule fails the value is ``None`` and the reason is written beside it under
:func:`note_key` (``rt_battery_efficiency_pct`` -> ``rt_battery_efficiency_note``), so that a summary never holds
NaN, a division by zero or an efficiency of 121 %.

- :func:`ratio`: ``part / whole``; :func:`share_pct`: ``100 part / whole`` (an efficiency with ``bounded=True``);
- :func:`relative_pct`: ``100 (value / base - 1)``;
- :func:`per_unit`: ``value / amount`` (per km, per hour) when the amount is positive;
- :func:`put`: write a ``(value, reason)`` pair into a summary; :func:`shown`: a value or ``n/a`` as text.
"""

from __future__ import annotations

import math

#: a denominator below this share of its gross flow is not a meaningful base
MIN_SHARE = 0.05
#: a denominator at or below this (in its own unit: Wh, km, s) is zero
TINY = 1e-9

Ratio = tuple  # (float | None, str | None)


def _finite(*values) -> bool:
    return all(v is not None and math.isfinite(v) for v in values)


def base_problem(base: float, what: str, gross: float | None = None, min_share: float = MIN_SHARE) -> str | None:
    """Why ``base`` is not a meaningful denominator (None when it is): not finite, not positive, or (with ``gross``,
    the gross flow ``base`` is the net of) below ``min_share`` of it."""
    if not _finite(base):
        return f"{what} is not finite"
    if base <= TINY:
        return f"{what} is {base:.4g} (not positive): a ratio to it means nothing"
    if gross is not None and _finite(gross) and base < min_share * abs(gross):
        return (f"{what} ({base:.4g}) is below {100 * min_share:g} % of its gross flow ({abs(gross):.4g}): a ratio "
                "to it would measure the small net, not the flows")
    return None


def ratio(part: float, whole: float, what: str, gross: float | None = None, min_share: float = MIN_SHARE) -> Ratio:
    """``(part / whole, None)`` or ``(None, reason)`` under the rule of :func:`base_problem` (``what`` names
    ``whole``)."""
    reason = base_problem(whole, what, gross, min_share) or (None if _finite(part) else
                                                             f"the value over {what} is not finite")
    return (None, reason) if reason else (part / whole, None)


def share_pct(part: float, whole: float, what: str, gross: float | None = None, bounded: bool = False,
              min_share: float = MIN_SHARE) -> Ratio:
    """``(100 part / whole, None)`` or ``(None, reason)``; with ``bounded`` (an efficiency) a result outside
    0-100 % is null too (its flows are not an input and what came out of it)."""
    value, reason = ratio(part, whole, what, gross, min_share)
    if value is None:
        return None, reason
    if bounded and not -1e-9 <= value <= 1.0 + 1e-9:
        return None, f"{100 * value:.4g} % is outside 0-100 %: {what} ({whole:.4g}) is not the input of this output"
    return 100.0 * value, None


def relative_pct(value: float, base: float, gross: float | None = None, what: str = "the baseline",
                 min_share: float = MIN_SHARE) -> Ratio:
    """``(100 (value / base - 1), None)`` or ``(None, reason)`` under the rule of :func:`base_problem`."""
    reason = base_problem(base, what, gross, min_share) or (None if _finite(value) else "the compared value is "
                                                             "not finite")
    return (None, reason) if reason else (100.0 * (value / base - 1.0), None)


def net_or_gross_share(x: float, net: float, gross: float) -> float:
    """``x`` relative to ``|net|``, or to ``gross`` where ``|net|`` is a near-zero share of it (a residual or an
    error of a cycle energy that is the small net of large flows); 0 when both are zero."""
    scale = abs(net) if base_problem(abs(net), "", gross) is None else abs(gross)
    return x / scale if scale > 0 else 0.0


def per_unit(value: float, amount: float, what: str) -> Ratio:
    """``(value / amount, None)`` or ``(None, reason)`` when ``amount`` (``what``, e.g. "the distance") is not
    positive."""
    if not _finite(value, amount):
        return None, f"{what} or the value is not finite"
    if amount <= TINY:
        return None, f"{what} is {amount:.4g}: nothing to divide by"
    return value / amount, None


def note_key(key: str) -> str:
    """The key of the reason beside ``key``: ``x_pct`` -> ``x_note``, any other ``x`` -> ``x_note``."""
    return (key[:-4] if key.endswith("_pct") else key) + "_note"


def put(out: dict, key: str, ratio: Ratio) -> dict:
    """``out[key] = value``; when null, ``out[note_key(key)] = reason``. Returns ``out``."""
    value, reason = ratio
    out[key] = value
    if value is None:
        out[note_key(key)] = reason
    return out


def shown(value, spec: str = ".1f", unit: str = "") -> str:
    """A summary value as text: ``n/a`` for a null (``spec`` e.g. ".1f", "+.2f"; ``unit`` appended)."""
    return "n/a" if value is None else f"{value:{spec}}" + (f" {unit}" if unit else "")
