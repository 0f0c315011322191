"""report.tex compiles on its own; the campaign report; the CLI's figure flags (issue 17).

The compile test runs ``latexmk -pdf`` or ``pdflatex`` when one is installed
(scripts/setup.sh installs a minimal TeX from Debian's packages) and is
skipped, saying so, otherwise.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from ltlreact.cli.main import main
from ltlreact.report import build_report

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
MEET = ROOT / "tests" / "acceptance" / "data" / "meet.yaml"


def _compile(d: Path) -> subprocess.CompletedProcess[str]:
    if shutil.which("latexmk"):
        cmd = ["latexmk", "-pdf", "-interaction=nonstopmode", "-halt-on-error", "report.tex"]
    elif shutil.which("pdflatex"):
        cmd = ["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "report.tex"]
    else:
        pytest.skip("no pdflatex or latexmk: install texlive-latex-base, "
                    "texlive-latex-recommended, texlive-latex-extra (scripts/setup.sh)")
    return subprocess.run(cmd, cwd=d, capture_output=True, text=True, timeout=300)


def test_report_tex_is_a_standalone_document_with_snippets(tmp_path: Path) -> None:
    res = build_report([RESULTS], tmp_path, formats=("tex", "pdf"))
    tex = (tmp_path / "report.tex").read_text()
    assert tex.count(r"\documentclass") == 1 and r"\end{document}" in tex
    body = (tmp_path / "report-body.tex").read_text()
    assert r"\documentclass" not in body and r"\input{tables/table3-closed-loop.tex}" in body
    for snippet in (tmp_path / "figures").glob("*.tex"):
        text = snippet.read_text()
        assert r"\includegraphics{figures/" in text and r"\caption{" in text
    for t in (tmp_path / "tables").glob("*.tex"):
        text = t.read_text()
        assert r"\toprule" in text and r"\bottomrule" in text
    assert res.file("report.tex")


def test_report_tex_compiles(tmp_path: Path) -> None:
    build_report([RESULTS], tmp_path, formats=("tex", "pdf"), figure_width="column")
    r = _compile(tmp_path)
    assert r.returncode == 0, r.stdout[-3000:]
    assert (tmp_path / "report.pdf").read_bytes().startswith(b"%PDF")
    log = (tmp_path / "report.log").read_text(errors="replace")
    assert "Overfull \\hbox" not in log and "LaTeX Warning: Float too large" not in log


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("camp") / "meet-campaign"
    code = main(["fuzz", str(MEET), "--examples", "4", "--keep-going", "--no-progress",
                 "--out", str(out)])
    assert code == 1
    return out


def test_campaign_report_counts_outcomes_and_explains_counterexamples(
        campaign: Path, tmp_path: Path) -> None:
    res = build_report([campaign], tmp_path / "out", formats=("md", "png"))
    md = (tmp_path / "out" / "report.md").read_text()
    recs = [json.loads(p.read_text()) for p in (campaign / "results").glob("*.json")]
    violated = sum(1 for r in recs if r["verdict"] == "violated" and r["phase"] == "generate")
    assert f"| generate | violated | {violated} |" in md
    assert "*Counterexamples of meet-campaign" in md
    assert "meet violated" in md and "counterexamples/r1-w0-g" in md
    assert (tmp_path / "out" / "figures" / "counterexample-timeline.png").is_file()
    assert res.data["campaigns"][str(campaign)]["generate:violated"] == violated


def test_cli_figure_width_and_window(tmp_path: Path, campaign: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "col"
    assert main(["report", str(campaign / "counterexample"), "--out", str(out), "--formats",
                 "md,png", "--figure-width", "column", "--window", "0:5"]) == 1
    from PIL import Image
    with Image.open(out / "figures" / "counterexample-timeline.png") as im:
        assert im.size[0] == 525                     # 3.5 in at 150 dpi
    md = (out / "report.md").read_text()
    assert "--figure-width column --window 0:5" in md
    assert main(["report", str(campaign / "counterexample"), "--out", str(tmp_path / "bad"),
                 "--window", "9:3"]) == 2
    assert "START:END" in capsys.readouterr().err
