"""The Table III scenario generator: counts of the paper, determinism, connectivity, validity."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ltlreact.checking import check_file
from ltlreact.scenarios import DEFAULT_SEED, ROWS, _connected, row, scenario, write_scenarios

PAPER = {"ws20_4+1": (9, 31), "ws20_8+2": (14, 36), "ws40_4+1": (9, 41),
         "ws40_8+2": (14, 46), "ws40_12+4": (20, 52)}


@pytest.mark.parametrize("r", ROWS, ids=lambda r: r.name)
def test_counts_match_table_iii(r):
    spec = scenario(r.name, seed=3)
    assert (len(spec["sensors"]), len(spec["propositions"])) == PAPER[r.name]
    k, m = r.ugvs_per_quadrant, r.uavs
    assert len(spec["robots"]) == 4 * k + m
    assert len(spec["queries"]) == 4 * (2 + k) + 1 + m


@pytest.mark.parametrize("r", ROWS, ids=lambda r: r.name)
def test_free_cells_connected_and_special_cells_free(r):
    spec = scenario(r.name, seed=7)
    ws = r.ws
    blocked = {tuple(c) for c in spec["workspace"]["grid"]["obstacles"]}
    assert len(blocked) == r.obstacles
    free = {(x, y) for x in range(ws) for y in range(ws)} - blocked
    assert _connected(free)
    special = [tuple(rb["start"]) for rb in spec["robots"].values()]
    special += [tuple(c) for p in spec["propositions"].values() for c in p.get("cells", [])]
    special += [tuple(s["location"]) for s in spec["sensors"].values() if isinstance(s, dict)]
    assert not set(special) & blocked


def test_ugvs_stay_in_their_quadrant():
    spec = scenario("ws40_12+4", seed=1)
    h = 20
    for name, rb in spec["robots"].items():
        if name.startswith("ugv"):
            q = int(name[3])
            x, y = rb["start"]
            assert (x >= h) == (q in (2, 4)) and (y >= h) == (q in (1, 2))


def test_seeded_and_deterministic(tmp_path):
    assert scenario("ws20_8+2", seed=5) == scenario("ws20_8+2", seed=5)
    assert scenario("ws20_8+2", seed=5) != scenario("ws20_8+2", seed=6)
    paths = write_scenarios(tmp_path, seed=DEFAULT_SEED)
    for p in paths:
        text = p.read_text(encoding="utf-8")
        shipped = (Path("examples/scalability") / p.name).read_text(encoding="utf-8")
        assert text == shipped, f"examples/scalability/{p.name} is stale: regenerate it"
        assert yaml.safe_load(text)["name"].endswith(f"seed{DEFAULT_SEED}")


@pytest.mark.parametrize("name", ["ws20_4+1", "ws20_8+2"])
def test_ws20_files_are_valid_specs(name):
    result = check_file(f"examples/scalability/{name}.yaml")
    assert result.valid, result.errors
    # one group per quadrant and one for the UAVs
    assert len(result.groups) == 5


def test_unknown_row_is_an_error():
    with pytest.raises(Exception, match="unknown scenario row"):
        row("ws99_1+1")
