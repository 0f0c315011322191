"""``fuzz --jobs 2`` on both case studies, and ``plan --plot`` on a grid and a graph spec."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from acceptance.accept_lib import DATA, SURVEILLANCE, WAREHOUSE, cli, no_traceback, one_json, show

#: Small campaigns whose examples conclude: the horizon grows from the plans up to
#: --steps' bound (docs/fuzzing.md), 2000 steps is plenty for both case studies.
FUZZ = ("--jobs", "2", "--examples", "6", "--steps", "2000", "--seed", "0")
STUDIES = {"surveillance": SURVEILLANCE, "warehouse": WAREHOUSE}


@pytest.fixture(scope="module", params=sorted(STUDIES))
def campaign(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    """The same campaign twice, printed as text and as --json, in two directories."""
    root = tmp_path_factory.mktemp(f"fuzz-{request.param}")
    spec = STUDIES[request.param]
    text = cli("fuzz", spec, *FUZZ, "--out", root / "text", cwd=root, timeout=120)
    js = cli("fuzz", spec, *FUZZ, "--out", root / "json", "--json", cwd=root, timeout=120)
    return request.param, root, text, js


def test_fuzz_exit_code_per_contract(campaign) -> None:
    _, _, text, js = campaign
    for proc in (text, js):
        no_traceback(proc)
        assert "fuzz worker failed" not in proc.stdout + proc.stderr, show(proc)
        assert proc.returncode != 4, "internal error" + show(proc)
        # docs/cli.md: 0 no counterexample, 3 some examples did not conclude; the case
        # studies satisfy Phi under every admissible environment (Theorem III.3), so 1
        # (a counterexample) would be a bug as well.
        assert proc.returncode in (0, 3), show(proc)


def _printed(text: str) -> dict:
    m = re.search(r"^(\d+) examples \((\d+) shrink runs\), (\d+) events", text, flags=re.M)
    assert m, f"no summary line in\n{text}"
    v = re.search(r"^verdicts: (.*)$", text, flags=re.M)
    assert v, f"no verdicts line in\n{text}"
    verdicts = {k: int(n) for k, n in re.findall(r"([a-z-]+) (\d+)", v.group(1))}
    return {"examples": int(m.group(1)), "shrink_runs": int(m.group(2)),
            "events": int(m.group(3)), "verdicts": verdicts}


def test_fuzz_text_and_json_agree(campaign) -> None:
    _, root, text, js = campaign
    printed = _printed(text.stdout)
    doc = one_json(js)
    assert isinstance(doc, dict), show(js)
    saved_text = json.loads((root / "text" / "summary.json").read_text())
    saved_json = json.loads((root / "json" / "summary.json").read_text())
    for key in ("examples", "shrink_runs", "events", "verdicts"):
        assert printed[key] == saved_text[key], f"{key}: printed vs text/summary.json"
        assert doc[key] == saved_json[key], f"{key}: --json vs json/summary.json"
        # the same seed and budget: the same campaign
        assert printed[key] == doc[key], f"{key}: text {printed[key]} vs --json {doc[key]}"
    assert sum(doc["verdicts"].values()) == doc["examples"], doc["verdicts"]
    assert doc["examples"] == 6, doc
    concluded = "inconclusive" not in doc["verdicts"]
    assert (js.returncode == 0) == (concluded and doc["counterexample"] is None), show(js)
    assert ("every example concluded" in text.stdout) == concluded, show(text)


# ------------------------------------------------------------------------------ --plot


@pytest.mark.parametrize("spec", [SURVEILLANCE, DATA / "grid6.yaml", DATA / "graph.yaml"],
                         ids=["surveillance", "grid6", "graph"])
def test_plan_plot_writes_a_png(spec: Path, tmp_path: Path, elsewhere: Path) -> None:
    png = tmp_path / "plans.png"
    proc = cli("plan", spec, "--plot", png, cwd=elsewhere, timeout=120)
    assert proc.returncode == 0, show(proc)
    no_traceback(proc)
    assert png.is_file() and png.stat().st_size > 1000, show(proc)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG file"
    assert "omega1" in proc.stdout, show(proc)


def test_plan_plot_relative_path_from_another_directory(elsewhere: Path) -> None:
    proc = cli("plan", DATA / "graph.yaml", "--sensors", "busy=1", "--plot", "g.svg",
               cwd=elsewhere, timeout=120)
    assert proc.returncode == 0, show(proc)
    svg = elsewhere / "g.svg"
    assert svg.is_file() and b"<svg" in svg.read_bytes()[:2000], show(proc)
