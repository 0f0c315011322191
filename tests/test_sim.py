"""The closed loop end to end: case studies, the paper's narrative, lassos, environment."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from ltlreact.problem import problem_from_spec
from ltlreact.sim import LoopConfig, simulate
from ltlreact.spec import load_events, load_spec

ROOT = Path(__file__).resolve().parents[1]
SURV = ROOT / "examples" / "surveillance" / "spec.yaml"
WARE = ROOT / "examples" / "warehouse" / "spec.yaml"
ENV_KINDS = {"environment", "location"}


@pytest.fixture(scope="module")
def cache() -> dict:
    return {}


def monitor(res, spec_path: Path, route: str):
    from monitors.check import check
    from monitors.spec import load_spec as mload
    from monitors.trace import parse_trace
    mspec = mload(spec_path)
    lines = [json.dumps(r, default=list) for r in res.trace_lines()]
    return check(mspec, parse_trace(lines, mspec), route=route)


@pytest.mark.parametrize("policy", ["wait", "preempt"])
@pytest.mark.parametrize("path,route", [(SURV, "both"), (WARE, "own")])
def test_case_studies_satisfy_phi(path, route, policy, cache, tmp_path) -> None:
    spec = load_spec(path)
    res = simulate(spec, load_events(spec.events_path, spec), LoopConfig(policy=policy, steps=3000),
                   cache=cache)
    assert res.loop_start is not None, "the run closes with a lasso"
    out = res.write(tmp_path)
    assert {p.name for p in out.iterdir()} >= {"trace.jsonl", "planning.jsonl",
                                               "events.jsonl", "summary.json"}
    report = monitor(res, path, route)
    assert report.verdict == "satisfied"
    assert all(q.verdict == "satisfied" for q in report.queries)
    robot_side = [v for v in report.safety if v.kind not in ENV_KINDS]
    assert robot_side == [], robot_side
    # whatever the monitor blames on the environment, the simulator logged as such
    broken = [e for e in res.events if e["type"] == "assumption-broken"]
    assert len(broken) >= len(report.environment)


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_surveillance_with_admissible_events_is_clean(policy, cache) -> None:
    spec = load_spec(SURV)
    events = [{"step": 47, "set": {"intrusion": True}, "location": {"intrusion": [0, 10]}},
              {"step": 78, "set": {"b3": False}}]
    res = simulate(spec, events, LoopConfig(policy=policy, steps=3000), cache=cache)
    report = monitor(res, SURV, "both")
    assert report.verdict == "satisfied" and report.safety == () and report.environment == ()
    assert not [e for e in res.events if e["type"] == "assumption-broken"]
    # the response to the intrusion (a UGV next to the intruder for one step) completes, so
    # intrusion is back to normal and the loop no longer needs to follow: phi1 patrols again
    done = [e for e in res.events if e["type"] == "response-complete"]
    assert {e["sensor"] for e in done} == {"intrusion", "b3"}
    loop = res.trace[res.loop_start:]
    assert all(s["sensors"] == {"b1": True, "b2": True, "b3": True, "intrusion": False}
               for s in loop)
    followed = next(e for e in res.events if e["type"] == "response-step")
    near = {(1, 10), (0, 9)}
    assert followed["sensor"] == "intrusion"
    assert any(tuple(res.trace[followed["step"]]["robots"][r]) in near for r in ("r1", "r2"))


def _omega1(res):
    return [p for p in res.planning if p.get("group") == "omega1" and p["outcome"] == "planned"]


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_example_III_2_reduced_specs(policy, cache) -> None:
    spec = load_spec(SURV)
    res = simulate(spec, load_events(spec.events_path, spec), LoopConfig(policy=policy, steps=3000),
                   cache=cache)
    phi1 = "FG(Fp1 & Fp2 & Fp3 & Fp4)"
    with_follow = phi1 + " & FG(Ffollow)"
    plans = _omega1(res)
    before = [p for p in plans if p["requested"] < 47]
    during = [p for p in plans if 47 <= p["requested"] < 72]
    after = [p for p in plans if p["requested"] >= 72]
    assert before and all(p["phi_redc"] == phi1 for p in before)
    assert during and all(p["phi_redc"] == with_follow for p in during)
    assert after and after[0]["phi_redc"] == phi1
    omega2 = [p["phi_redc"] for p in res.planning if p.get("group") == "omega2"
              and p["requested"] < 78]
    assert omega2 == ["FG(Fp5 & Fp6 & Fp7)"]


def test_appendix_b_reduced_specs_on_the_papers_trace(cache) -> None:
    # The paper's trace keeps i1, i2, i3 and d1 true once set (xi_79 still has i2 true):
    # the items stay, so their sensors change only by events here.
    spec = load_spec(WARE)
    pb = problem_from_spec(spec)
    env = {s: r for s, r in pb.environment.items() if s[0] not in "id"}
    pb = dataclasses.replace(pb, environment=env)
    res = simulate(pb, load_events(spec.events_path, spec), LoopConfig(policy="wait", steps=3000),
                   cache=cache)
    plans = [p for p in res.planning if p["outcome"] != "worker-lost"]
    by = {(p["group"], p["requested"]): p for p in plans}
    assert by[("omega3", 0)]["phi_redc"] == "FG(Fp1_air & Fp2_air & Fp3_air & Fd_air)"
    r10 = [p for p in plans if p["group"] == "omega1" and 10 <= p["requested"] < 20]
    assert [p["phi_redc"] for p in r10] == [
        "FG(Fp2 & Fsd2 & G((p2 -> X(!p2 U sd2)) & (sd2 -> X(!sd2 U p2))))"]
    r20 = [p for p in plans if p["group"] == "omega2" and 20 <= p["requested"] < 79]
    assert [p["phi_redc"] for p in r20] == [
        "FG(Fsp1 & Fd & G((sp1 -> X(!sp1 U d)) & (d -> X(!d U sp1))))"]
    assert not [p for p in plans if 79 <= p["requested"] < 96], "no re-plan at 79"
    r96 = [p for p in plans if p["group"] == "omega1" and p["requested"] >= 96]
    assert r96[0]["phi_redc"] == \
        "FG(Fp1 & Fsd1 & G((p1 -> X(!p1 U sd1)) & (sd1 -> X(!sd1 U p1))))"
    assert r96[0]["active"] == ["phi1"]


def test_lasso_is_exact(cache) -> None:
    spec = load_spec(SURV)
    events = [{"step": 5, "set": {"b2": False}}]
    res = simulate(spec, events, LoopConfig(steps=3000), cache=cache)
    n, k = len(res.trace), res.loop_start
    assert k is not None and k < n
    period = n - k
    full = simulate(spec, events, LoopConfig(steps=n + 2 * period, detect_lasso=False), cache=cache)
    strip = [{x: v for x, v in s.items() if x != "t"} for s in full.trace]
    assert strip[:n] == [{x: v for x, v in s.items() if x != "t"} for s in res.trace]
    for i in range(n, n + 2 * period):
        assert strip[i] == strip[k + (i - k) % period]


def test_random_schedule_is_seeded_and_admissible(cache) -> None:
    spec = load_spec(SURV)
    a = simulate(spec, "random", LoopConfig(seed=3, steps=400, random_rate=0.02), cache=cache)
    b = simulate(spec, "random", LoopConfig(seed=3, steps=400, random_rate=0.02), cache=cache)
    c = simulate(spec, "random", LoopConfig(seed=4, steps=400, random_rate=0.02), cache=cache)
    assert a.trace == b.trace and a.events == b.events
    assert a.events != c.events
    drawn = [e for e in a.events if e.get("origin") == "random"]
    assert drawn and all(e["step"] <= 200 for e in drawn)
    assert not [e for e in a.events if e["type"] == "assumption-broken"]


def test_assumption_break_is_logged_not_raised(cache) -> None:
    spec = load_spec(SURV)
    events = [{"step": 3, "set": {"b1": False}}, {"step": 4, "set": {"b1": True}}]
    res = simulate(spec, events, LoopConfig(steps=300), cache=cache)
    broken = [e for e in res.events if e["type"] == "assumption-broken"]
    assert len(broken) == 1 and broken[0]["sensor"] == "b1" and broken[0]["step"] == 4
    assert res.trace[4]["sensors"]["b1"] is True


def test_response_restores_the_sensor(cache) -> None:
    spec = load_spec(SURV)
    res = simulate(spec, [{"step": 2, "set": {"b3": False}}], LoopConfig(steps=300), cache=cache)
    done = [e for e in res.events if e["type"] == "response-complete"]
    assert done and done[0]["sensor"] == "b3"
    t = done[0]["step"]
    assert res.trace[t - 1]["sensors"]["b3"] is False and res.trace[t]["sensors"]["b3"] is True
    # r3 stayed at p10 ([5, 3]) for the 3 steps before
    assert all(res.trace[s]["robots"]["r3"] == [5, 3] for s in range(t - 3, t))


@pytest.mark.parametrize("path", [SURV, WARE])
def test_logged_phi_redc_is_the_planners_reduced_spec(path, cache) -> None:
    from ltlreact.problem import query_status, reduced_spec
    spec = load_spec(path)
    res = simulate(spec, load_events(spec.events_path, spec), LoopConfig(steps=3000), cache=cache)
    groups = {g.name: g for g in problem_from_spec(spec).groups}
    checked = 0
    for p in res.planning:
        if p.get("group") is None:
            continue
        values = res.trace[p["requested"]]["sensors"] if p.get("requested") is not None \
            else res.trace[p["step"]]["sensors"]
        g = groups[p["group"]]
        assert p["phi_redc"] == reduced_spec(g.queries, query_status(g, values))
        checked += 1
    assert checked >= 4


@pytest.mark.parametrize("policy", ["wait", "preempt"])
def test_swap_deadlock_regression_now_satisfies_phi(policy, cache) -> None:
    # examples/regressions/surveillance-swap-deadlock.yaml (docs/findings.md): omega1's
    # joint plan makes r1 and r2 swap cells and share one; the dispatcher routes them
    # past each other, so phi1 and phi4 are answered and nothing deadlocks
    spec = load_spec(SURV)
    path = ROOT / "examples" / "regressions" / "surveillance-swap-deadlock.yaml"
    res = simulate(spec, load_events(path, spec), LoopConfig(policy=policy, steps=500), cache=cache)
    assert res.loop_start is not None
    report = monitor(res, SURV, "both")
    assert report.verdict == "satisfied", report
    assert report.safety == ()
    assert not [e for e in res.events if e["type"] == "deadlock"]
    # phi4 (F p8) is answered on the loop: r1 visits its charger p8 = (4, 0) (charging for
    # 3 steps, which would complete b1's response, is more than phi4 asks)
    loop = res.trace[res.loop_start:]
    if not loop[0]["sensors"]["b1"]:
        assert any(tuple(s["robots"]["r1"]) == (4, 0) for s in loop)


def _starvation_schedule(spec):
    from ltlreact.sim import Schedule
    from ltlreact.sim.environment import as_timed_events
    from ltlreact.spec import load_event_file
    ef = load_event_file(ROOT / "examples" / "regressions"
                         / "surveillance-preempt-periodic-starvation.yaml", spec)
    assert ef.repeat is not None
    return Schedule(as_timed_events(ef.events), repeat=(ef.repeat.start, ef.repeat.period))


def test_preempt_starves_phi1_under_a_periodic_intruder(cache) -> None:
    # examples/regressions/surveillance-preempt-periodic-starvation.yaml (docs/findings.md):
    # preempt re-plans at every toggle of intrusion and never completes a suffix (open,
    # a limitation of the policy, not of the dispatcher: no deadlock, no collision)
    spec = load_spec(SURV)
    pre = simulate(spec, _starvation_schedule(spec), LoopConfig(policy="preempt", steps=500),
                   cache=cache)
    rep = monitor(pre, SURV, "both")
    assert rep.verdict == "violated" and rep.safety == ()
    assert {q.name for q in rep.queries if q.verdict == "violated"} == {"phi1"}
    assert not [e for e in pre.events if e["type"] in ("deadlock", "assumption-broken")]


@pytest.mark.slow
def test_wait_answers_phi1_under_the_same_periodic_intruder(cache) -> None:
    # the same schedule under wait (the paper's policy): every suffix is completed before
    # it is replaced; the lasso is long (about 4000 steps)
    spec = load_spec(SURV)
    wait = simulate(spec, _starvation_schedule(spec), LoopConfig(policy="wait", steps=20000),
                    cache=cache)
    assert wait.loop_start is not None
    assert monitor(wait, SURV, "own").verdict == "satisfied"


SHARED_START = """\
workspace: {grid: {size: [4, 1]}}
robots:
  r1: {start: [0, 0]}
  r2: {start: [1, 0]}
propositions:
  p: {cells: [[3, 0]], robots: [r1]}
sensors:
  s: true
queries:
  - {name: q1, when: "s", then: "F p"}
"""


@pytest.mark.parametrize("events", ["random", []])
@pytest.mark.timeout(120)  # the unbounded dispatcher hung here: fail, not hang
def test_robots_sharing_a_start_cell_are_a_logged_fault_not_a_hang(
        events, tmp_path, monkeypatch) -> None:
    # ltlreact check rejects two ground robots on one start cell; a spec that
    # bypasses it (r2 moved onto r1's cell after checking) used to hang the dispatcher
    from ltlreact.dispatcher import Dispatcher

    p = tmp_path / "spec.yaml"
    p.write_text(SHARED_START, encoding="utf-8")
    good = load_spec(p)
    spec = dataclasses.replace(good, robots={
        "r1": good.robots["r1"], "r2": dataclasses.replace(good.robots["r2"], start=(0, 0))})
    conflict = Dispatcher._conflict
    calls = [0]

    def counted(self, want, order):
        calls[0] += 1
        if calls[0] > 10_000:
            raise AssertionError("the dispatcher's conflict resolution does not terminate")
        return conflict(self, want, order)

    monkeypatch.setattr(Dispatcher, "_conflict", counted)
    res = simulate(spec, events, LoopConfig(steps=50, workers=0))
    faults = [e for e in res.events if e["type"] == "dispatcher-fault"]
    assert [(f["step"], f["reason"], f["robots"]) for f in faults] == [
        (0, "shared-cell", ["r1", "r2"])]
    summary = res.summary()
    assert summary["dispatcher_faults"] == 1
    assert summary["event_kinds"]["dispatcher-fault"] == 1
    written = json.loads((res.write(tmp_path / "run") / "summary.json").read_text())
    assert written["dispatcher_faults"] == 1
    # once its plan arrives r1 walks off to p (3, 0); the robots never share a cell again
    shared = [s["robots"]["r1"] == s["robots"]["r2"] for s in res.trace]
    assert shared[0] and not all(shared)
    assert not any(shared[shared.index(False):])


def test_the_horizon_grows_from_the_plans_to_close_the_lasso() -> None:
    # ws20_8+2's five groups cycle with suffixes whose least common multiple is past 2,000
    # steps: a fixed horizon of 2,000 left the trace finite (Phi inconclusive)
    spec = load_spec("examples/scalability/ws20_8+2.yaml")
    fixed = simulate(spec, (), LoopConfig(steps=2000, product_lasso=False))
    grown = simulate(spec, (), LoopConfig(steps=2000, max_steps=20_000, product_lasso=False))
    assert fixed.loop_start is None
    assert grown.loop_start is not None and len(grown.trace) > 2000
    assert grown.trace[:2000] == fixed.trace
    capped = simulate(spec, (), LoopConfig(steps=500, max_steps=600, product_lasso=False))
    assert capped.loop_start is None and len(capped.trace) == 500
    assert capped.extra["horizon_needed"] > 600


@pytest.mark.parametrize("bad", [{"steps": 0}, {"steps": True}, {"steps": 10, "max_steps": 5},
                                 {"policy": "eager"}, {"plan_latency": -1}, {"engine": "slow"},
                                 {"workers": -1}, {"random_rate": 1.5}, {"deadlock_after": 0},
                                 {"seed": 1.5}, {"limits": 3}])
def test_loop_config_is_checked_when_made(bad) -> None:
    from ltlreact.errors import LtlreactError
    with pytest.raises(LtlreactError, match=f"{next(iter(bad))}=|rate="):
        LoopConfig(**bad)


def test_loop_config_is_frozen() -> None:
    config = LoopConfig(steps=10)
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.steps = 20  # type: ignore[misc]
