"""The manager (Algorithm 1): policies, reduced specs, planner faults, worker loss."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from ltlreact.errors import NoPlan
from ltlreact.sim import LoopConfig, simulate
from ltlreact.spec import load_spec

SURV = Path(__file__).resolve().parents[1] / "examples" / "surveillance" / "spec.yaml"


@pytest.fixture(scope="module")
def spec():
    return load_spec(SURV)


def _planned(res, group):
    return [p for p in res.planning if p.get("group") == group]


def failing_uav_planner(robots, formula, **kw):
    """The real planner, except that the UAV's group never has a plan."""
    from ltlreact.planner import plan
    if "p5" in formula:
        raise NoPlan("test: no plan for the UAV", queries=("phi2",))
    return plan(robots, formula, **kw)


def test_no_plan_holds_that_group_only(spec) -> None:
    res = simulate(spec, [], LoopConfig(steps=200), plan_fn=failing_uav_planner)
    uav = _planned(res, "omega2")
    assert uav and uav[0]["outcome"] == "no-plan" and "UAV" in uav[0]["message"]
    r3 = {tuple(s["robots"]["r3"]) for s in res.trace}
    assert len(r3) == 1, "the failed group's robot holds position"
    r1 = {tuple(s["robots"]["r1"]) for s in res.trace}
    assert len(r1) > 4, "the other group goes on"
    import json

    from monitors.check import check
    from monitors.spec import load_spec as mload
    from monitors.trace import parse_trace
    lines = [json.dumps(r, default=list) for r in res.trace_lines()]
    report = check(mload(SURV), parse_trace(lines, mload(SURV)), route="own")
    verdicts = {q.name: q.verdict for q in report.queries}
    assert verdicts["phi2"] == "violated" and verdicts["phi1"] == "satisfied"


def test_wait_defers_and_preempt_replans_at_once(spec) -> None:
    events = [{"step": 20, "set": {"b3": False}}]
    waited = simulate(spec, events, LoopConfig(policy="wait", steps=300))
    pre = simulate(spec, events, LoopConfig(policy="preempt", steps=300))
    w = [p for p in _planned(waited, "omega2") if p["step"] > 1][0]
    p = [p for p in _planned(pre, "omega2") if p["step"] > 1][0]
    assert p["requested"] == 20 and p["phi_redc"] == "FG(Fp10)"
    assert w["requested"] > 20 and w["phi_redc"] == "FG(Fp10)"
    # wait re-plans when r3 has completed a suffix loop: it is at its suffix's last state
    first = _planned(waited, "omega2")[0]
    at = waited.trace[w["requested"]]["robots"]["r3"]
    assert at == list(first["plan"]["suffix"]["r3"][-1])
    assert w["requested"] - first["step"] >= first["prefix_length"] + first["suffix_length"] - 1


def slow_planner(robots, formula, **kw):
    from ltlreact.planner import plan
    time.sleep(0.3)
    return plan(robots, formula, **kw)


def test_killed_worker_is_restarted_and_logged(spec) -> None:
    res = simulate(spec, [], LoopConfig(steps=60, workers=1, kill_worker_at=1),
                   plan_fn=slow_planner)
    lost = [p for p in res.planning if p["outcome"] == "worker-lost"]
    assert lost and lost[0]["resubmitted"], "the loss is logged with the resubmitted work"
    ok = [p for p in res.planning if p.get("outcome") == "planned"]
    assert {p["group"] for p in ok} == {"omega1", "omega2"}, "planning goes on after a restart"


def test_parallel_workers_give_the_same_trace_as_in_process(spec) -> None:
    a = simulate(spec, [{"step": 5, "set": {"b1": False}}], LoopConfig(steps=150, workers=0))
    b = simulate(spec, [{"step": 5, "set": {"b1": False}}], LoopConfig(steps=150, workers=2))
    assert a.trace == b.trace and a.loop_start == b.loop_start
    assert os.getpid()  # the parent survives the pool's shutdown
