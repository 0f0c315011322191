"""The stretch rows (past Table III) and the ``stretch`` benchmark's smoke mode."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ltlreact.cli.main import main
from ltlreact.scenarios import ROWS, STRETCH_ROWS, row, scenario

ROOT = Path(__file__).resolve().parent.parent


def test_stretch_rows_are_kept_apart_from_table3() -> None:
    assert {r.name for r in STRETCH_ROWS} == {"ws60_16+6", "ws80_24+8"}
    assert not {r.name for r in STRETCH_ROWS} & {r.name for r in ROWS}
    big = row("ws80_24+8")
    assert (big.ws, big.ugvs_per_quadrant, big.uavs, big.uav_points, big.obstacles) == (
        80, 6, 8, 16, 160)


@pytest.mark.parametrize("r", STRETCH_ROWS, ids=lambda r: r.name)
def test_stretch_files_are_the_generators(r) -> None:  # type: ignore[no-untyped-def]
    import yaml

    text = (ROOT / "examples" / "scalability" / "stretch" / f"{r.name}.yaml").read_text()
    assert yaml.safe_load(text) == scenario(r.name)


@pytest.mark.slow
def test_stretch_quick_through_the_cli(tmp_path: Path) -> None:
    code = main(["bench", "stretch", "--quick", "--out", str(tmp_path)])
    doc = json.loads((tmp_path / "stretch.json").read_text())
    assert code == 0 and doc["status"] == "complete"
    for rec in doc["summary"]["rows"]:
        assert rec["plans_failed"] == 0
        assert rec["plans_optimal"] + rec["plans_gap"] == rec["plans"]
        assert rec["routes_agree"]
