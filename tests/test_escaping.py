"""Text from specs is escaped for every output: mathtext, Markdown, LaTeX and HTML.

A spec named ``$\\frac{1$`` (a mathtext parse error), with Markdown and HTML
markup in it, passes ``check``; ``plan --plot``, ``run`` and ``report`` must draw
and write it as text (the installed ``ltlreact`` as a subprocess).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ltlreact.report import escape as esc

ROOT = Path(__file__).resolve().parent.parent
LTLREACT = str(Path(sys.executable).with_name("ltlreact"))
NAME = r"$\frac{1$ *em* <b>&amp;</b> [x](y) _u_ `c`"


@pytest.fixture(scope="module")
def spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("esc")
    text = (ROOT / "tests" / "data" / "fuzz_tiny.yaml").read_text()
    text = text.replace("name: fuzz-tiny", f"name: '{NAME}'")
    p = d / "spec.yaml"
    p.write_text(text)
    return p


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([LTLREACT, *args], capture_output=True, text=True, timeout=300)


def test_the_spec_is_valid(spec: Path) -> None:
    assert _run("check", str(spec)).returncode == 0


def test_plan_plot_draws_the_name(spec: Path, tmp_path: Path) -> None:
    for ext in ("png", "svg"):
        r = _run("plan", str(spec), "--plot", str(tmp_path / f"p.{ext}"))
        assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
    assert "frac" in (tmp_path / "p.svg").read_text()


def test_run_and_report_write_the_name_escaped(spec: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    r = _run("run", str(spec), "--out", str(out), "--workers", "0")
    assert r.returncode in (0, 3) and "Traceback" not in r.stderr, r.stderr
    rep = tmp_path / "rep"
    r = _run("report", str(out), "--out", str(rep), "--formats", "md,html,tex,png")
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
    md = (rep / "report.md").read_text()
    assert esc.markdown(NAME) in md and NAME not in md
    html = (rep / "report.html").read_text()
    assert "<b>&amp;</b>" not in html and esc.html(NAME, quote=False) in html
    assert "$\\frac{1$" not in (rep / "report.tex").read_text()


def test_escapes_round_trip() -> None:
    assert esc.markdown_inline_html(esc.markdown(NAME)) == esc.html(NAME, quote=False)
    assert esc.markdown_inline_html("**a** " + esc.markdown_code("`x`")) == \
        "<strong>a</strong> <code>`x`</code>"
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    fig = Figure()
    ax = fig.subplots()
    ax.set_title(esc.mathtext(NAME))
    ax.plot([0], [0], label=esc.mathtext(NAME))
    ax.legend()
    import io
    fig.savefig(io.BytesIO(), format="png")
    assert ax.get_title() == esc.mathtext(NAME)
