"""Print sizes of the report's figures, and the checks that they read at that size.

A paper's figure is one column wide (3.5 in) or spans both columns (7 in);
its text must stay at least 7 pt at that size (a figure is placed at its
natural size, ``\\includegraphics[width=\\linewidth]`` of a figure made at
that width scales by 1). :data:`WIDTHS` names the two sizes (``--figure-width
column|page``); :data:`RC` is the matplotlib style every figure is drawn with
(fonts of 7 and 8 pt). :func:`fit_legend` places a figure legend below the
axes with as many columns as fit the width, so nothing is clipped;
:func:`problems` reads a drawn figure back: artists outside the figure
(matplotlib's tight bounding box against the figure size) and text smaller
than :data:`MIN_FONT_PT`.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402
from matplotlib.text import Text  # noqa: E402

__all__ = ["MIN_FONT_PT", "RC", "WIDTHS", "fit_legend", "inches", "legend_height", "problems",
           "wrap"]

#: Figure widths in inches: one column of a two-column paper, or the full text width.
WIDTHS = {"column": 3.5, "page": 7.0}
#: The smallest font a figure may use, in points at its printed size.
MIN_FONT_PT = 7.0

#: The style of every figure: 8 pt text, 7 pt ticks and legends, fonts embedded as text.
RC: Any = {"font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 7,
           "xtick.labelsize": 7, "ytick.labelsize": 7, "font.family": "DejaVu Sans",
           "svg.fonttype": "none", "pdf.fonttype": 42, "svg.hashsalt": "ltlreact",
           "legend.handlelength": 1.8, "legend.columnspacing": 1.0,
           "axes.linewidth": 0.6, "lines.linewidth": 1.2}


def inches(width: str | float) -> float:
    """Return the width in inches of ``column``, ``page`` or a number.

    >>> inches("column"), inches("page"), inches(5)
    (3.5, 7.0, 5.0)
    """
    if isinstance(width, int | float):
        return float(width)
    try:
        return WIDTHS[width]
    except KeyError:
        from ltlreact.errors import ReportInputError

        raise ReportInputError(f"unknown figure width {width!r}",
                               hint="choose column (3.5 in) or page (7 in)") from None


def wrap(text: str, width_in: float, font_pt: float = 8.0) -> str:
    """Return ``text`` wrapped to lines that fit ``width_in`` inches at ``font_pt``.

    >>> print(wrap("planning time against the number of robots", 1.5, 8))
    planning time against
    the number of robots
    """
    chars = max(8, int(width_in * 72 / (0.6 * font_pt)))
    return "\n".join(textwrap.fill(part, chars) for part in text.split("\n"))


def fit_legend(fig: Figure, handles: Sequence[Any], *, max_ncol: int = 6) -> Any:
    """Add a legend below the axes with the most columns (up to ``max_ncol``) that fit.

    The figure must use constrained layout (``loc="outside lower center"``);
    a legend wider than the figure is tried again with fewer columns.
    """
    renderer = _renderer(fig)
    width = fig.bbox.width
    for ncol in range(max(1, min(max_ncol, len(handles))), 0, -1):
        leg = fig.legend(handles=list(handles), loc="outside lower center", ncol=ncol,
                         frameon=False)
        if ncol == 1 or leg.get_window_extent(renderer).width <= 0.98 * width:
            return leg
        leg.remove()
    return None     # pragma: no cover - the loop returns at ncol 1


def legend_height(fig: Figure, legend: Any) -> float:
    """Return the height of ``legend`` in inches (0 for None)."""
    if legend is None:
        return 0.0
    return float(legend.get_window_extent(_renderer(fig)).height / fig.dpi)


def _renderer(fig: Figure) -> Any:
    """Return an Agg renderer of ``fig`` (attaching an Agg canvas to a bare Figure)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    return fig.canvas.get_renderer()  # type: ignore[attr-defined]


def _texts(fig: Figure) -> list[Text]:
    return [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


def problems(fig: Figure) -> list[str]:
    """Return what makes ``fig`` unfit for print at its size (empty: nothing).

    Draws the figure, then checks that its tight bounding box (every visible
    artist, clipping honoured) lies within the figure, and that every visible
    text is at least :data:`MIN_FONT_PT` points.
    """
    renderer = _renderer(fig)
    fig.canvas.draw()
    out = []
    w, h = fig.get_size_inches()
    box = fig.get_tightbbox(renderer)
    tol = 0.5 / 72
    if box.x0 < -tol or box.y0 < -tol or box.x1 > w + tol or box.y1 > h + tol:
        out.append(f"artists reach outside the {w:.2f} x {h:.2f} in figure: tight bounding "
                   f"box ({box.x0:.2f}, {box.y0:.2f}) - ({box.x1:.2f}, {box.y1:.2f}) in")
        fb = fig.bbox
        for t in _texts(fig):
            e = t.get_window_extent(renderer)
            if e.x0 < fb.x0 - 1 or e.x1 > fb.x1 + 1 or e.y0 < fb.y0 - 1 or e.y1 > fb.y1 + 1:
                out.append(f"text outside the figure: {t.get_text()[:40]!r}")
    for t in _texts(fig):
        if float(t.get_fontsize()) < MIN_FONT_PT - 1e-9:
            out.append(f"text of {t.get_fontsize():.1f} pt (< {MIN_FONT_PT:g}): "
                       f"{t.get_text()[:40]!r}")
    return out
