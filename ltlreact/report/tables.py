"""Tables of a report in Markdown and LaTeX (booktabs), and the Table III comparison.

Table III of Singh & Saha (Sec. IV-C) lists per scalability scenario WS,
#R, #K, #AP, #Events and the planning time PT and response time RT as
mean ± sd over 10 runs. :data:`PAPER_TABLE_III` holds the paper's own
figures (quoted, for comparison); :func:`table3_rows` computes ours from run
directories, grouped by spec.

>>> print(markdown_table(["a", "b"], [["1", "x|y"]]))
| a | b |
|---|---|
| 1 | x\\|y |
>>> print(latex_table(["a", "b"], [["1", "x_y"]], caption="C", label="t"))  # doctest: +ELLIPSIS
\\begin{table}[!htbp]
...
\\toprule
a & b \\\\
\\midrule
1 & x\\_y \\\\
\\bottomrule
...
"""

from __future__ import annotations

import re
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ltlreact.report import escape as esc
from ltlreact.report.data import RunData
from ltlreact.report.metrics import run_stats

__all__ = ["PAPER_TABLE_III", "Table3Row", "bench_rows", "latex_escape", "latex_table",
           "markdown_table", "paper_rows",
           "pm", "table3_rows", "TABLE3_HEADER"]

#: Table III of the paper: (WS, #R, #K, #AP, #Events, PT (s), RT (s)), quoted verbatim.
PAPER_TABLE_III: tuple[tuple[str, str, int, int, str, str, str], ...] = (
    ("20 × 20", "4 + 1", 9, 31, "5 ± 1", "0.12 ± 0.01", "41.89 ± 17.62"),
    ("20 × 20", "8 + 2", 14, 36, "5 ± 1", "0.27 ± 0.02", "34.50 ± 11.60"),
    ("40 × 40", "4 + 1", 9, 41, "5 ± 2", "0.11 ± 0.04", "153.9 ± 45.00"),
    ("40 × 40", "8 + 2", 14, 46, "6 ± 2", "1.11 ± 0.06", "114.3 ± 25.59"),
    ("40 × 40", "12 + 4", 20, 52, "7 ± 1", "15.26 ± 4.35", "90.0 ± 50.79"),
)

TABLE3_HEADER = ("WS", "#R", "#K", "#AP", "#Events", "PT (s)", "RT (steps)", "runs")


def _md_cell(text: str) -> str:
    return esc.markdown(text)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Return a GitHub-flavoured Markdown table."""
    lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(_md_cell(str(c)) for c in row) + " |" for row in rows]
    return "\n".join(lines)


#: LaTeX replacements: the one map of :mod:`ltlreact.report.escape`.
_TEX = esc.TEX


def latex_escape(text: str) -> str:
    """Return ``text`` with LaTeX's special characters escaped.

    >>> latex_escape("a_b & 5 ± 1")
    'a\\\\_b \\\\& 5 $\\\\pm$ 1'
    """
    return esc.latex(text)


def latex_table(header: Sequence[str], rows: Sequence[Sequence[str]], *, caption: str,
                label: str, align: str | None = None) -> str:
    """Return a booktabs table (``\\toprule``, ``\\midrule``, ``\\bottomrule``).

    Numeric columns are right-aligned. A table that does not fit one column
    of a two-column paper (3.5 in, by an estimate of its width at 9 pt), or
    has more than six columns, spans both columns (``table*``). The tabular
    is scaled down only if it is still wider than the text
    (``\\resizebox``, package graphicx).
    """
    align = align or "".join("r" if rows and all(_NUMERIC.match(str(r[i])) for r in rows)
                             else "l" for i in range(len(header)))
    wide = len(header) > 6 or _width_pt(header, rows) > 245
    env = "table*" if wide else "table"
    tabular = [rf"\begin{{tabular}}{{{align}}}", r"\toprule",
               " & ".join(latex_escape(h) for h in header) + r" \\", r"\midrule"]
    tabular += [" & ".join(latex_escape(str(c)) for c in row) + r" \\" for row in rows]
    tabular += [r"\bottomrule", r"\end{tabular}"]
    tabular = [r"\resizebox{\ifdim\width>\linewidth\linewidth\else\width\fi}{!}{%",
               *tabular, "}"]
    body = [rf"\begin{{{env}}}[{'!tbp' if wide else '!htbp'}]", r"\centering", r"\small",
            rf"\caption{{{latex_escape(caption)}}}", rf"\label{{{label}}}", *tabular,
            rf"\end{{{env}}}"]
    return "\n".join(body) + "\n"


def _width_pt(header: Sequence[str], rows: Sequence[Sequence[str]]) -> float:
    """Return an estimate of a tabular's width in points at 9 pt (4.6 pt a character)."""
    cols = len(header)
    widest = [max([len(str(header[i]))] + [len(str(r[i])) for r in rows if i < len(r)])
              for i in range(cols)]
    return sum(4.6 * w + 12 for w in widest)


_NUMERIC = re.compile(r"^(-|[-+]?[0-9][0-9.]*( ?(±|/) ?[0-9.]+)*( \(.*\))?)$")


def pm(values: Sequence[float], digits: int = 2) -> str:
    """Return ``mean ± sd`` of ``values`` (sd 0 for one value; ``-`` for none).

    >>> pm([1.0, 2.0, 3.0]), pm([]), pm([5], 0)
    ('2.00 ± 1.00', '-', '5 ± 0')
    """
    if not values:
        return "-"
    mean = statistics.fmean(values)
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


@dataclass(frozen=True)
class Table3Row:
    """One row of our Table III: a spec and the runs made with it."""

    spec: str
    ws: str
    robots: str
    sensors: int
    props: int
    events: tuple[int, ...]
    pt_s: tuple[float, ...]
    rt_steps: tuple[float, ...]

    def cells(self) -> list[str]:
        """Return the row's cells in :data:`TABLE3_HEADER` order."""
        return [self.ws, self.robots, str(self.sensors), str(self.props),
                pm(self.events, 1), pm(self.pt_s, 3), pm(self.rt_steps, 1),
                str(len(self.events))]


def table3_rows(runs: Sequence[RunData]) -> tuple[Table3Row, ...]:
    """Return Table III rows from ``runs``, one per spec (runs of one spec averaged)."""
    by_spec: dict[str, list[RunData]] = {}
    for r in runs:
        by_spec.setdefault(str(r.summary.get("spec_sha256", r.path)), []).append(r)
    out = []
    for group in by_spec.values():
        st = [run_stats(r) for r in group]
        out.append(Table3Row(spec=str(group[0].summary.get("spec", group[0].name)),
                             ws=st[0].ws, robots=st[0].robots, sensors=st[0].sensors,
                             props=st[0].props, events=tuple(s.events for s in st),
                             pt_s=tuple(s.pt_s for s in st),
                             rt_steps=tuple(s.rt_steps for s in st if s.rt_steps is not None)))
    return tuple(sorted(out, key=lambda r: (_ws_key(r.ws), r.sensors)))


def _ws_key(ws: str) -> tuple[int, ...]:
    try:
        return tuple(int(v) for v in ws.split(" × "))
    except ValueError:
        return (10**9,)


def paper_rows() -> list[list[str]]:
    """Return the paper's Table III as table cells (RT there is in seconds)."""
    return [[str(c) for c in row] for row in PAPER_TABLE_III]


def _flat(row: Mapping[str, object]) -> dict[str, object]:
    out: dict[str, object] = {}
    for k, v in row.items():
        if isinstance(v, Mapping):
            for k2, v2 in v.items():
                out[f"{k}.{k2}"] = v2
        else:
            out[k] = v
    return out


def bench_rows(rows: Sequence[Mapping[str, object]]) -> tuple[list[str], list[list[str]]]:
    """Return a header and cells for a benchmark's rows (scalar fields, one level flattened).

    >>> bench_rows([{"a": 1.23456, "t": {"max": 2}, "l": [1, 2]}])
    (['a', 't.max'], [['1.235', '2']])
    """
    rows = [_flat(r) for r in rows]
    keys: list[str] = []
    for r in rows:
        for k, v in r.items():
            if k not in keys and isinstance(v, str | int | float | bool | type(None)):
                keys.append(k)
    cells = []
    for r in rows:
        line = []
        for k in keys:
            v = r.get(k)
            line.append(f"{v:.4g}" if isinstance(v, float) else "-" if v is None else str(v))
        cells.append(line)
    return keys, cells
