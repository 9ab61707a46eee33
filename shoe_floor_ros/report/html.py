"""A small, dependency-free HTML report: sections of text, PNG figures and tables.

Figures are written next to ``report.html`` and referenced relatively, so the directory can be
copied or zipped as a whole.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;margin-top:2em}
table{border-collapse:collapse;font-size:.85em;margin:.5em 0}td,th{border:1px solid #ccc;
padding:2px 6px;text-align:right}th{background:#f4f4f4}img{max-width:100%;margin:.5em 0}
.note{color:#666;font-size:.9em}.warn{color:#b00;font-weight:bold;font-size:1.1em}"""


@dataclass
class Section:
    title: str
    text: str = ""
    figures: list[str] = field(default_factory=list)          # file names relative to the report
    tables: list[tuple[str, Sequence[dict]]] = field(default_factory=list)
    warning: bool = False                                     # text shown as a warning


def _table(caption: str, rows: Sequence[dict], max_rows: int = 200) -> str:
    if not rows:
        return f"<p class='note'>{html.escape(caption)}: none</p>"
    cols = list(dict.fromkeys(k for r in rows for k in r))    # every row's columns, first-seen order
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
    body = []
    for r in rows[:max_rows]:
        cells = []
        for c in cols:
            v = r.get(c, "")
            cells.append(f"<td>{v:.4g}</td>" if isinstance(v, float) else f"<td>{html.escape(str(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = f"<p class='note'>{len(rows) - max_rows} more rows in the CSV</p>" if len(rows) > max_rows else ""
    return (f"<p><b>{html.escape(caption)}</b></p><table><tr>{head}</tr>{''.join(body)}</table>{more}")


def write_report(path: Path, title: str, intro: str, sections: Sequence[Section]) -> Path:
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>",
             f"<p>{html.escape(intro)}</p>"]
    for s in sections:
        parts.append(f"<h2>{html.escape(s.title)}</h2>")
        if s.text:
            cls = " class='warn'" if s.warning else ""
            parts.append(f"<p{cls}>{html.escape(s.text)}</p>")
        for fig in s.figures:
            parts.append(f"<img src='{html.escape(fig)}' alt='{html.escape(fig)}'>")
        for caption, rows in s.tables:
            parts.append(_table(caption, rows))
    parts.append("</body></html>")
    path.write_text("\n".join(parts))
    return path
