"""The report's blocks (headings, paragraphs, tables, figures, code) and their two renderings.

A report is one list of blocks; :func:`markdown` and :func:`html_page` render
the same list, so the Markdown and the HTML never disagree (docs/report.md).
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ltlreact.report import escape as esc
from ltlreact.report import tables as tab

__all__ = ["Block", "CSS", "Code", "Figure", "Heading", "Para", "Table", "html_page", "inline",
           "markdown"]


@dataclass(frozen=True)
class Heading:
    """A heading of ``level`` (1 is the title)."""

    level: int
    text: str


@dataclass(frozen=True)
class Para:
    """A paragraph of inline Markdown (``**bold**``, ``*italic*``, ``code``); data in it is
    escaped by :mod:`ltlreact.report.escape` (:func:`~ltlreact.report.escape.markdown`,
    :func:`~ltlreact.report.escape.markdown_code`)."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table with its caption."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str


@dataclass(frozen=True)
class Figure:
    """A figure: the file stem of its images, its caption and its PNG."""

    stem: str
    caption: str
    png: bytes


@dataclass(frozen=True)
class Code:
    """A shell snippet."""

    text: str


Block = Heading | Para | Table | Figure | Code


def markdown(blocks: Iterable[Block], formats: Sequence[str]) -> str:
    """Return ``blocks`` as Markdown; figures link to ``figures/<stem>.png`` (or ``.svg``)."""
    ext = "png" if "png" in formats else "svg" if "svg" in formats else None
    out = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append("#" * b.level + " " + esc.markdown(b.text))
        elif isinstance(b, Para):
            out.append(b.text)
        elif isinstance(b, Table):
            out.append(f"*{esc.markdown(b.caption)}*\n\n" + tab.markdown_table(b.header, b.rows))
        elif isinstance(b, Figure):
            cap = esc.markdown(b.caption)
            out.append(f"![{cap}](figures/{b.stem}.{ext})\n\n*{cap}*" if ext
                       else f"*{cap}* (figure not written: add png or svg to --formats)")
        else:
            fence = "`" * max(3, 1 + max((len(r) for r in re.findall("`+", b.text)), default=0))
            out.append(f"{fence}sh\n" + b.text + f"\n{fence}")
    return "\n\n".join(out) + "\n"


#: The HTML page's style sheet.
CSS = ("body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;"
        "line-height:1.45;color:#111}table{border-collapse:collapse;margin:.5rem 0 1.2rem;"
        "font-size:.85rem}th,td{border-top:1px solid #999;border-bottom:1px solid #999;"
        "padding:.25rem .5rem;text-align:left;vertical-align:top}th{background:#f2f2f2}"
        "caption{caption-side:top;text-align:left;font-style:italic;padding:.2rem 0}"
        "img{max-width:100%;height:auto}figure{margin:1rem 0}figcaption{font-style:italic;"
        "font-size:.9rem}pre{background:#f6f6f6;padding:.6rem;overflow-x:auto;font-size:.8rem}"
        "code{font-size:.9em}")


def inline(text: str) -> str:
    """Return a paragraph's text as HTML (escaped; bold, code and italic marked up)."""
    return esc.markdown_inline_html(text)


def html_page(blocks: Iterable[Block], title: str) -> str:
    """Return ``blocks`` as one self-contained HTML page (figures embedded as PNG)."""
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           f"<title>{html.escape(title)}</title>", f"<style>{CSS}</style>", "</head>",
           "<body>"]
    for b in blocks:
        if isinstance(b, Heading):
            out.append(f"<h{b.level}>{html.escape(b.text)}</h{b.level}>")
        elif isinstance(b, Para):
            out.append(f"<p>{inline(b.text)}</p>")
        elif isinstance(b, Table):
            rows = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                           for r in b.rows)
            head = "".join(f"<th>{html.escape(h)}</th>" for h in b.header)
            out.append(f"<table><caption>{html.escape(b.caption)}</caption>"
                       f"<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif isinstance(b, Figure):
            data = base64.b64encode(b.png).decode("ascii")
            out.append(f'<figure><img alt="{html.escape(b.caption)}" '
                       f'src="data:image/png;base64,{data}">'
                       f"<figcaption>{html.escape(b.caption)}</figcaption></figure>")
        else:
            out.append(f"<pre><code>{html.escape(b.text)}</code></pre>")
    out += ["</body>", "</html>"]
    return "\n".join(out) + "\n"
