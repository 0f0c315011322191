"""Escape text from specs and runs for every output format: Markdown, LaTeX, mathtext, HTML.

A spec's names (its ``name``, robots, propositions, sensors, queries) and the
verdict strings built from them reach every output of ``report``, ``run``
and ``plan --plot``. None of them may be read as markup: ``name: "$\\frac{1$"``
is text, not a formula matplotlib's mathtext parser rejects, and ``*a*`` is
not emphasis. This module is the one place that knows each format's special
characters:

- :func:`markdown`: plain text to Markdown (CommonMark backslash escapes);
  :func:`markdown_code`: text as one inline code span;
- :func:`latex`: plain text to LaTeX (text mode);
- :func:`mathtext`: plain text for a matplotlib title, label, legend or
  annotation (every ``$`` escaped, so mathtext never starts);
- :func:`html`: plain text to HTML (``&<>"'``);
- :func:`markdown_inline_html`: the report's inline Markdown (bold, italic,
  code, backslash escapes) to HTML, for paragraphs rendered in both formats.

>>> markdown("*a*_b [c](d) | $x$ run_1")
'\\\\*a\\\\*\\\\_b \\\\[c\\\\](d) \\\\| \\\\$x\\\\$ run_1'
>>> mathtext("$\\\\frac{1$")
'\\\\$\\\\frac{1\\\\$'
>>> latex("a_b & 5 ± 1")
'a\\\\_b \\\\& 5 $\\\\pm$ 1'
>>> html('<b a="1">&')
'&lt;b a=&quot;1&quot;&gt;&amp;'
>>> markdown_inline_html("**Spec** " + markdown_code("a`b") + " " + markdown("*x*"))
'<strong>Spec</strong> <code>a`b</code> *x*'
"""

from __future__ import annotations

import html as _html
import re

__all__ = ["markdown", "markdown_code", "markdown_inline_html", "latex", "mathtext", "html",
           "TEX"]

#: Characters escaped in Markdown text: those that start inline markup (emphasis, code,
#: links, images, HTML, entities, math in renderers that have it) or a table cell.
_MD_SPECIAL = frozenset("\\`*_{}[]<>#|~!$&")
#: Characters a CommonMark backslash escape may precede (ASCII punctuation).
_MD_ESCAPABLE = r"!\"#$%&'()*+,\-./:;<=>?@\[\\\]^_`{|}~"

#: LaTeX text-mode replacements (``report.tex``, the tables of :mod:`ltlreact.report.tables`).
TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
       "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\^{}",
       "±": r"$\pm$", "×": r"$\times$", "→": r"$\rightarrow$", "ψ": r"$\psi$",
       "φ": r"$\varphi$", "ω": r"$\omega$", "≤": r"$\leq$", "|": r"$|$",
       "<": r"\textless{}", ">": r"\textgreater{}", "¬": r"$\neg$", "Φ": r"$\Phi$",
       "…": r"\ldots{}", "▼": r"$\blacktriangledown$"}


def markdown(text: object) -> str:
    """Return ``text`` as Markdown that renders as exactly that text (one line)."""
    s = str(text).replace("\r", " ").replace("\n", " ")
    out = "".join("\\" + ch if ch in _MD_SPECIAL and not _intraword_underscore(s, i) else ch
                  for i, ch in enumerate(s))
    # a line that starts with a list or heading marker stays text
    return re.sub(r"^([-+]|\d+[.)])(\s)", r"\\\1\2", out)


def _intraword_underscore(s: str, i: int) -> bool:
    """Return whether ``s[i]`` is an ``_`` between two alphanumerics (never emphasis)."""
    return s[i] == "_" and 0 < i < len(s) - 1 and s[i - 1].isalnum() and s[i + 1].isalnum()


def markdown_code(text: object) -> str:
    """Return ``text`` as one inline code span (a fence longer than any backtick run in it)."""
    s = str(text).replace("\r", " ").replace("\n", " ")
    runs = [len(m) for m in re.findall(r"`+", s)]
    fence = "`" * (max(runs, default=0) + 1)
    pad = " " if s.startswith("`") or s.endswith("`") or not s.strip() else ""
    return f"{fence}{pad}{s}{pad}{fence}"


def latex(text: object) -> str:
    """Return ``text`` with LaTeX's special characters escaped (text mode)."""
    return "".join(TEX.get(ch, ch) for ch in str(text))


def mathtext(text: object) -> str:
    """Return ``text`` for a matplotlib text element: every ``$`` escaped (no mathtext).

    Matplotlib parses a string with an even number of unescaped ``$`` as
    mathtext (and raises on ``$\\frac{1$``); ``\\$`` is drawn as a dollar sign.
    """
    return str(text).replace("$", "\\$")


def html(text: object, *, quote: bool = True) -> str:
    """Return ``text`` escaped for HTML text and attribute values."""
    return _html.escape(str(text), quote=quote)


def markdown_inline_html(text: str) -> str:
    """Return the report's inline Markdown ``text`` as HTML.

    Understands what the report writes: code spans (any fence), ``**bold**``,
    ``*italic*`` and backslash escapes (:func:`markdown`); everything else is
    escaped text.
    """
    keep: list[str] = []

    def hold(fragment: str) -> str:
        keep.append(fragment)
        return f"\x00{len(keep) - 1}\x00"

    def token(m: re.Match[str]) -> str:
        if m.group(1) is not None:          # a backslash escape: the character itself
            return hold(_html.escape(m.group(1)))
        body = m.group(3)
        if len(body) > 1 and body.startswith(" ") and body.endswith(" "):
            body = body[1:-1]
        return hold(f"<code>{_html.escape(body, quote=False)}</code>")

    t = str(text).replace("\x00", "")
    # left to right, as CommonMark reads: an escaped backtick opens no code span
    t = re.sub(f"\\\\([{_MD_ESCAPABLE}])|(`+)(.+?)(?<!`)\\2(?!`)", token, t)
    t = _html.escape(t, quote=False)
    t = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", t)
    t = re.sub(r"\*(.+?)\*", r"<em>\1</em>", t)
    return re.sub("\x00(\\d+)\x00", lambda m: keep[int(m.group(1))], t)
