"""The counterexamples of the issue-16 campaigns (examples/regressions/, docs/findings.md).

Each is an admissible periodic schedule under which ``preempt`` starves phi1
(omega1 never completes its patrol suffix, p2 is never visited); the same
schedule satisfies Phi under ``wait``. Every run closes (joint lasso).
"""

from __future__ import annotations

from pathlib import Path

import pytest

import monitors
from ltlreact.fuzz import judge
from ltlreact.sim import LoopConfig, simulate
from ltlreact.sim.schedule import load_schedule
from ltlreact.spec import load_spec

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "examples" / "surveillance" / "spec.yaml"
FILES = ["surveillance-preempt-periodic-battery-intruder.yaml",
         "surveillance-preempt-periodic-moving-intruder.yaml",
         "surveillance-preempt-periodic-intruder-28.yaml",
         "surveillance-preempt-periodic-intruder-26.yaml",
         # the fourth round (read-set coupling, runs closed on their parts)
         "surveillance-preempt-periodic-b3-intruder-23.yaml",
         "surveillance-preempt-periodic-b2-intruder-26.yaml",
         "surveillance-preempt-periodic-b2-b3-intruder-23.yaml"]


def _run(name: str, policy: str):  # noqa: ANN202 - a Judgement and the run
    spec = load_spec(SPEC)
    sch = load_schedule(ROOT / "examples" / "regressions" / name, spec)
    res = simulate(spec, sch, LoopConfig(policy=policy, steps=500, max_steps=20000))
    return judge(monitors.load_spec(SPEC), res), res


@pytest.mark.parametrize("name", FILES)
def test_preempt_starves_phi1(name: str) -> None:
    j, res = _run(name, "preempt")
    assert res.loop_start is not None
    assert j.verdict == "violated"
    assert [q for q, v in j.queries.items() if v == "violated"] == ["phi1"]
    assert all("p2 is never visited" in f for f in j.failures)


@pytest.mark.parametrize("name", FILES)
def test_wait_satisfies_the_same_schedule(name: str) -> None:
    j, res = _run(name, "wait")
    assert res.loop_start is not None and j.verdict == "satisfied", j.failures


WS40 = ROOT / "examples" / "scalability" / "ws40_8+2.yaml"
WS40_CEX = ROOT / "examples" / "regressions" / "ws40_8+2-preempt-periodic-starvation.yaml"


def _ws40(policy: str):  # noqa: ANN202 - a Judgement and the run
    spec = load_spec(WS40)
    res = simulate(spec, load_schedule(WS40_CEX, spec),
                   LoopConfig(policy=policy, steps=500, max_steps=20000, workers=0),
                   prefer_parts=True)
    return judge(monitors.load_spec(WS40), res), res


@pytest.mark.slow      # a Table III row: about 8 s with its planning
def test_ws40_preempt_starves_patrol1() -> None:
    """The fourth round's Table III counterexample, judged on its parts as the fuzzer does."""
    j, res = _ws40("preempt")
    assert res.closed_on_parts and j.verdict == "violated"
    assert [q for q, v in j.queries.items() if v == "violated"] == ["patrol1"]
    assert all("a1_3 is never visited" in f for f in j.failures)


@pytest.mark.slow
def test_ws40_wait_satisfies_the_same_schedule() -> None:
    j, res = _ws40("wait")
    assert res.closed_on_parts and j.verdict == "satisfied", j.failures


@pytest.mark.slow
def test_ws40_preempt_violation_is_the_joint_lassos() -> None:
    """Closed jointly instead (a composed 30,726-step lasso), the monitor finds the same."""
    spec = load_spec(WS40)
    res = simulate(spec, load_schedule(WS40_CEX, spec),
                   LoopConfig(policy="preempt", steps=500, max_steps=20000, workers=0))
    j = judge(monitors.load_spec(WS40), res)
    assert res.loop_start is not None and j.verdict == "violated"
    assert [q for q, v in j.queries.items() if v == "violated"] == ["patrol1"]


WS20 = ROOT / "examples" / "scalability" / "ws20_4+1.yaml"
WS20_CEX = ROOT / "examples" / "regressions" / "ws20_4+1-wait-periodic-stale-follow.yaml"


@pytest.mark.parametrize("prefer_parts", [True, pytest.param(False, marks=pytest.mark.slow)])
def test_ws20_wait_follows_a_stale_intruder_location(prefer_parts: bool) -> None:
    """The fourth round's wait counterexample: each plan follows where the intruder was when
    it was made; judged on the parts and on the composed joint lasso alike."""
    spec, mspec = load_spec(WS20), monitors.load_spec(WS20)
    sch = load_schedule(WS20_CEX, spec)
    cfg = LoopConfig(policy="wait", steps=500, max_steps=20000, workers=0)
    res = simulate(spec, sch, cfg, prefer_parts=prefer_parts)
    j = judge(mspec, res)
    assert res.closed_on_parts == prefer_parts and j.verdict == "violated"
    assert [q for q, v in j.queries.items() if v == "violated"] == ["follow1"]
    assert all("follow1 is never visited" in f for f in j.failures)


def test_ws20_preempt_catches_the_same_intruder() -> None:
    spec, mspec = load_spec(WS20), monitors.load_spec(WS20)
    res = simulate(spec, load_schedule(WS20_CEX, spec),
                   LoopConfig(policy="preempt", steps=500, max_steps=20000, workers=0),
                   prefer_parts=True)
    j = judge(mspec, res)
    assert j.verdict == "satisfied", j.failures
