"""The public planner API: models frozen and validated, dispatcher, idle robots, the CLI."""

from __future__ import annotations

import dataclasses
import json

import pytest

from ltlreact.cli.main import main
from ltlreact.errors import LtlreactError, NoPlan
from ltlreact.planner import Limits, Objective, Plan, engine_available, feasible, plan
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

LINE = {x: [(x + d, 1) for d in (-1, 1) if 0 <= x + d < 5] for x in range(5)}


def robot(name, start, labels, stay_cost=0):
    return RobotTS.build(name, LINE, start=start, stay_cost=stay_cost,
                         labels={k: {v} for k, v in labels.items()})


def test_models_are_frozen_and_validated():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Limits().max_states = 3  # type: ignore[misc]
    for bad in (dict(kind="cheapest"), dict(beta=0.0), dict(beta=float("nan"))):
        with pytest.raises(LtlreactError):
            Objective(**bad)
    for bad in (dict(max_states=0), dict(time_limit_s=-1.0), dict(translate_timeout_s=0)):
        with pytest.raises(LtlreactError):
            Limits(**bad)
    with pytest.raises(LtlreactError, match="suffix"):
        Plan.build(robots=["r"], prefix={"r": []}, suffix={"r": []}, cost_prefix=0,
                   cost_suffix=0, objective="suffix-then-prefix", engine="exact")
    with pytest.raises(LtlreactError, match="gap"):
        Plan.build(robots=["r"], prefix={"r": []}, suffix={"r": [0]}, cost_prefix=0,
                   cost_suffix=0, objective="suffix-then-prefix", engine="exact", gap=1.0)


@pytest.mark.parametrize("engine", ["exact", "fast"])
def test_both_engines_behind_one_interface(engine):
    assert engine_available(engine)
    r1, r2 = robot("r1", 0, {1: "a", 3: "b"}), robot("r2", 4, {2: "z"}, stay_cost=1)
    p = plan([r1, r2], "FG(F a & F b)", engine=engine, cache=PlannerCache())
    assert p.engine == engine and p.robots == ("r1", "r2") and p.idle == ("r2",)
    assert (p.cost_suffix, p.cost_prefix) == (4, 1)
    assert validate(p, [r1, r2], "FG(F a & F b)").ok
    d = p.to_dict()
    assert d["cost"] == {"prefix": 1, "suffix": 4} and d["suffix"]["r2"] == [4]


def test_unknown_engine_and_bad_robots():
    r = robot("r", 0, {1: "a"})
    with pytest.raises(LtlreactError, match="unknown"):
        plan([r], "GF a", engine="magic")
    with pytest.raises(LtlreactError, match="more than once"):
        plan([r, r], "GF a")
    with pytest.raises(LtlreactError, match="not a RobotTS"):
        plan(["r"], "GF a")  # type: ignore[list-item]


def test_feasible_and_noplan_agree():
    r = robot("r", 0, {1: "a", 3: "b"})
    assert feasible([r], "GF a & GF b")
    assert not feasible([r], "GF(a & b)")
    with pytest.raises(NoPlan):
        plan([r], "GF(a & b)")


def test_cli_plan_json_and_plot(tmp_path, capsys):
    out = tmp_path / "plan.png"
    code = main(["plan", "examples/surveillance/spec.yaml", "--json", "--plot", str(out)])
    assert code == 0
    groups = json.loads(capsys.readouterr().out)
    assert [g["group"] for g in groups] == ["omega1", "omega2"]
    assert [g["queries"] for g in groups] == [["phi1", "phi3", "phi4", "phi5"], ["phi2", "phi6"]]
    assert groups[0]["active"] == ["phi1"] and groups[1]["active"] == ["phi2"]
    for g in groups:
        assert g["optimal"] and g["gap"] == 0.0 and set(g["cost"]) == {"prefix", "suffix"}
        assert set(g["prefix"]) == set(g["robots"]) == set(g["suffix"])
    assert out.stat().st_size > 10_000


def test_cli_plan_sensors_and_bad_values(capsys):
    assert main(["plan", "examples/surveillance/spec.yaml", "--sensors", "b3=0", "--json"]) == 0
    groups = json.loads(capsys.readouterr().out)
    assert groups[1]["active"] == ["phi6"] and groups[1]["cost"]["suffix"] == 1  # UAV charges
    assert main(["plan", "examples/surveillance/spec.yaml", "--sensors", "b3=maybe"]) == 2
    assert "NAME=1" in capsys.readouterr().err


def test_cli_plan_locations_give_follow_its_cells(capsys):
    args = ["plan", "examples/surveillance/spec.yaml", "--sensors", "intrusion=1", "--json"]
    assert main(args) == 1  # no location known: follow has no cell
    assert "--locations" in capsys.readouterr().out
    assert main(args + ["--locations", "intrusion=0,9"]) == 0
    groups = json.loads(capsys.readouterr().out)
    g1 = next(g for g in groups if "phi3" in g["active"])
    # the suffix passes next to the intruder at (0, 9): follow is served
    cells = {tuple(c) for path in g1["suffix"].values() for c in path}
    assert cells & {(1, 9), (0, 8), (0, 10)}
    assert main(["plan", "examples/surveillance/spec.yaml", "--locations", "nope=1,2"]) == 2
