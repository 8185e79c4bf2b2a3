"""``report.html``: one self-contained page per run (figures referenced relatively, beside it in the folder).

The page shows the study's title, the command that reproduces the run, its printed lines and warnings, the key
table, every figure (captioned by its title) and the settings, in plain HTML with a little inline CSS (no scripts,
nothing fetched from elsewhere).
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import pandas as pd

from ..io import atomic_write_text
from .base import safe_name

CSS = """body{font-family:sans-serif;margin:1.5em auto;max-width:1100px;color:#222}
h1{font-size:1.4em}h2{font-size:1.1em;margin-top:1.5em}code,pre{background:#f4f4f4;padding:.2em .4em}
pre{white-space:pre-wrap;padding:.6em}table{border-collapse:collapse;font-size:.85em}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}th{background:#eee}
td:first-child,th:first-child{text-align:left}figure{margin:1em 0}img{max-width:100%;border:1px solid #ddd}
.lines{font-size:.9em}.warnings{color:#8a4b00}"""


def _table_html(frame: pd.DataFrame, max_rows: int = 60) -> str:
    shown = frame.head(max_rows)
    text = shown.to_html(index=False, border=0, na_rep="", float_format=lambda x: f"{x:.6g}", classes="key-table")
    if len(frame) > max_rows:
        text += f"<p>(first {max_rows} of {len(frame)} rows; the whole table is in the CSV file)</p>"
    return text


def caption(fig) -> str:
    """A figure's caption for the page: its suptitle, else its axes' titles (the file name when it has none)."""
    suptitle = fig.get_suptitle()
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    return " ".join((suptitle or "; ".join(dict.fromkeys(titles))).split())


def render(result, figures: list[str], captions: dict | None = None) -> str:
    """The page's HTML for ``result`` with the figure files ``figures`` (names relative to the page), each
    captioned by ``captions[name]`` and its file name."""
    esc = html.escape
    title = result.title or result.study
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{esc(title)}</title>",
             f"<style>{CSS}</style></head><body>", f"<h1>{esc(title)}</h1>",
             "<h2>Reproduce</h2>", f"<pre id='command'>{esc(result.command)}</pre>"]
    if result.lines:
        parts.append("<div class='lines'>" + "".join(f"<p>{esc(line)}</p>" for line in result.lines) + "</div>")
    warnings = result.summary.get("warnings") if isinstance(result.summary, dict) else None
    if warnings:
        parts += ["<h2>Warnings</h2>", "<ul class='warnings'>" + "".join(f"<li>{esc(w)}</li>" for w in warnings)
                  + "</ul>"]
    if result.key_table and result.key_table in result.tables:
        parts += [f"<h2>Table: {esc(result.key_table)}.csv</h2>", _table_html(result.tables[result.key_table])]
    if figures:
        parts.append("<h2>Figures</h2>")
        for name in figures:
            words = (captions or {}).get(name, "")
            text = f"{esc(words)} (<a href='{esc(name)}'>{esc(name)}</a>)" if words else esc(name)
            parts.append(f"<figure><img src='{esc(name)}' alt='{esc(words or name)}'><figcaption>{text}"
                         "</figcaption></figure>")
    others = [n for n in result.tables if n != result.key_table]
    files = [f"{n}.csv" for n in others] + [f"trajectory_{safe_name(c)}.csv" for c in result.trajectories]
    if files:
        parts.append("<h2>Other tables</h2><p>" + ", ".join(f"<a href='{esc(f)}'>{esc(f)}</a>" for f in files)
                     + ", and <a href='summary.json'>summary.json</a></p>")
    parts += ["<h2>Settings</h2>", f"<pre id='settings'>{esc(json.dumps(result.settings, indent=1))}</pre>",
              "</body></html>"]
    return "\n".join(parts) + "\n"


def write_report(folder: Path, result, figures: list[str], captions: dict | None = None) -> Path:
    return atomic_write_text(Path(folder) / "report.html", render(result, figures, captions))
