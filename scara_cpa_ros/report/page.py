"""The page every report is: one self-contained HTML file, its tables, and its figures embedded as PNG."""

from __future__ import annotations

import base64
from collections.abc import Sequence
from html import escape

STYLE = """
body { font-family: sans-serif; max-width: 1250px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.2em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
table.iso th { text-align: center; font-weight: normal; }
table.iso th[colspan] { font-weight: bold; }
img { max-width: 100%; }
figcaption, .note { color: #555; font-size: 0.9em; }
"""
Z_95 = 1.959964
"""The 97.5 % quantile of the normal distribution: a 95 % interval is the value +/- Z_95 std."""


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    head = "".join(f"<th>{escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def image(png: bytes, caption: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return (f'<figure><img alt="{escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{escape(caption)}</figcaption></figure>")  # fmt: skip


def fixed(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def page(title: str, made_by: str, sections: Sequence[str]) -> str:
    """The whole page: `made_by` says what made it from what, in its first note."""
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{escape(title)}</title>'
        f"<style>{STYLE}</style></head><body><h1>{escape(title)}</h1>"
        f'<p class="note">{escape(made_by)}; lengths in mm where a person reads them, every other unit where its '
        "table or figure gives it (a joint's angle in degrees, a model angle such as dtheta in rad).</p>"
        + "".join(sections)
        + "</body></html>\n"
    )
