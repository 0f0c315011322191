"""What a report shows about one run: per-query figures, robot phases, plan epochs.

Definitions (docs/report.md):

- an *activation* of query ``i`` is a step ``t`` where ``psi_i`` holds and
  did not hold at ``t - 1`` (or ``t = 0``);
- the *plan response time* of an activation is the paper's RT (Singh & Saha,
  Sec. IV-C): the steps from the activation to the step at which a plan of
  the query's group that serves the query (the query is active in it) is
  ready for dispatch; it includes waiting for the previous suffix loop to end;
- the *monitor response time* is the independent monitor's: the least
  ``j - t`` with ``phi_i W !psi_i`` holding at ``j`` (docs/monitor.md);
- a robot's *phase* at a step is ``prefix`` or ``suffix`` of its group's
  current plan (replayed against the trace), ``planning`` (held while a plan
  is computed), ``idle`` (no active query), ``no plan`` (the planner failed)
  or ``start`` (before the first plan);
- a *plan epoch* starts at each step where some group's new plan is
  dispatched; it shows every group's current plan.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ltlreact.logic.boolexpr import compile_condition
from ltlreact.report.data import RunData

__all__ = [
    "PHASES",
    "Window",
    "Epoch",
    "GroupInfo",
    "QueryRow",
    "RunStats",
    "activations",
    "epochs",
    "event_responses",
    "group_key",
    "groups_of",
    "monitor_result",
    "query_rows",
    "robot_phases",
    "run_stats",
    "stats",
    "suffix_restarts",
    "parse_window",
    "timeline_window",
]

#: The phases a robot can be in, in the order the timeline's legend lists them.
PHASES = ("prefix", "suffix", "planning", "idle", "no plan", "start")


@dataclass(frozen=True)
class GroupInfo:
    """One group ``omega_p`` of *creategroup*: its name, queries and robots."""

    name: str
    queries: tuple[str, ...]
    robots: tuple[str, ...]


def group_key(name: str) -> tuple[int, str]:
    """Return the sort key of a group name: ``omega2`` before ``omega10``.

    >>> sorted(["omega10", "omega2", "omega1"], key=group_key)
    ['omega1', 'omega2', 'omega10']
    """
    digits = name[len(name.rstrip("0123456789")):]
    return (int(digits) if digits else 0, name)


def groups_of(run: RunData) -> tuple[GroupInfo, ...]:
    """Return the groups of the run's spec, named ``omega1``, ``omega2``, ... as the manager.

    The order and the numbers are those of :func:`ltlreact.grouping.create_groups`
    (``omega{index + 1}``), the order ``ltlreact check`` lists them in.
    """
    if run.spec is None:
        seen: dict[str, GroupInfo] = {}
        for p in run.planning:
            if "group" in p and p["group"] not in seen:
                seen[p["group"]] = GroupInfo(p["group"], tuple(p.get("active", ())),
                                             tuple(p.get("robots", ())))
        return tuple(sorted(seen.values(), key=lambda g: group_key(g.name)))
    from ltlreact.grouping import create_groups

    return tuple(GroupInfo(f"omega{g.index + 1}", tuple(g.queries), tuple(g.robots))
                 for g in create_groups(run.spec))


def stats(values: Sequence[float]) -> dict[str, float | None]:
    """Return ``min``, ``median``, ``max``, ``mean`` and ``sd`` of ``values`` (None if empty).

    >>> stats([3, 1, 2])["median"], stats([])["mean"]
    (2, None)
    """
    if not values:
        return {"min": None, "median": None, "max": None, "mean": None, "sd": None, "n": 0}
    return {"min": min(values), "median": statistics.median(values), "max": max(values),
            "mean": statistics.fmean(values),
            "sd": statistics.stdev(values) if len(values) > 1 else 0.0, "n": len(values)}


def activations(run: RunData, psi: str) -> tuple[int, ...]:
    """Return the steps where ``psi`` becomes true (step 0 counts if it holds there)."""
    cond = compile_condition(psi)
    out, before = [], False
    for s in run.steps:
        now = bool(cond(s["sensors"]))
        if now and not before:
            out.append(int(s["t"]))
        before = now
    return tuple(out)


def _planned(run: RunData, group: str) -> list[Mapping[str, Any]]:
    return [p for p in run.planning if p.get("group") == group and p.get("outcome") == "planned"]


@dataclass(frozen=True)
class QueryRow:
    """One line of the per-query table."""

    name: str
    group: str
    psi: str
    phi: str
    activations: int
    verdict: str
    monitor_response: Mapping[str, Any]
    plan_response: Mapping[str, float | None]
    unanswered: int
    replans: int
    planning_s: Mapping[str, float | None]


def monitor_result(run: RunData, route: str = "both") -> dict[str, Any]:
    """Return the independent monitor's report of the run (``monitor.json`` if present).

    The monitor (``monitors``, which never imports ltlreact) is run on the
    trace and the spec with ``route`` when the run directory has no
    ``monitor.json`` of its own.
    """
    if run.monitor is not None:
        return _thaw(run.monitor)
    if run.spec_path is None:
        return {"verdict": "unknown", "routes": [], "queries": {}, "safety": [], "environment": [],
                "warnings": ["the spec was not found; the monitor did not run"]}
    import monitors
    from ltlreact.errors import ReportInputError

    try:
        rep = monitors.check_files(run.path / "trace.jsonl", run.spec_path, route=route,
                                   hash_check=not run.spec_mismatch)
    except monitors.MonitorError as exc:
        raise ReportInputError(f"the independent monitor rejects the run: {exc}",
                               hint="regenerate the run, or check it with "
                                    "`python -m monitors TRACE --spec SPEC`") from exc
    return rep.as_dict()


def _thaw(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [_thaw(v) for v in value]
    return value


def query_rows(run: RunData, monitor: Mapping[str, Any]) -> tuple[QueryRow, ...]:
    """Return the per-query table of ``run`` (with the monitor's verdicts)."""
    if run.spec is None:
        return ()
    group_of = {q: g.name for g in groups_of(run) for q in g.queries}
    rows = []
    for q in run.spec.queries:
        acts = activations(run, q.psi)
        served = [p for p in _planned(run, group_of.get(q.name, "")) if q.name in p["active"]]
        rts = []
        for a in acts:
            nxt = next((p for p in served if int(p["step"]) >= a), None)
            if nxt is not None:
                rts.append(int(nxt["step"]) - a)
        times = [float(p["planning_s"]) for p in served if not p.get("cached")]
        mq = monitor.get("queries", {}).get(q.name, {})
        rows.append(QueryRow(name=q.name, group=group_of.get(q.name, "?"), psi=q.psi, phi=q.phi,
                             activations=len(acts), verdict=str(mq.get("verdict", "unknown")),
                             monitor_response=dict(mq.get("response", {})),
                             plan_response=stats(rts), unanswered=len(acts) - len(rts),
                             replans=len(served), planning_s=stats(times)))
    return tuple(rows)


def _replay(seq: Sequence[Sequence[Any]], k: int, cells: Sequence[Any],
            restarts: list[int] | None = None) -> list[str]:
    """Return each step's phase of one robot following ``seq`` (prefix length ``k``).

    The robot advances when it is in the plan's next cell (waits keep it in
    place); the offsets where the suffix loop starts again go to ``restarts``.
    """
    idx, wrapped, out = 0, False, []
    n = len(seq)
    for t, c in enumerate(cells):
        if t > 0:
            nxt = idx + 1 if idx + 1 < n else k
            if seq[nxt] == c:
                if nxt <= idx and n - k > 1 and restarts is not None:
                    restarts.append(t)
                wrapped = wrapped or nxt <= idx
                idx = nxt
        out.append("prefix" if idx < k and not wrapped else "suffix")
    return out


def _as_cell(c: Any) -> Any:
    return tuple(c) if isinstance(c, list) else c


def robot_phases(run: RunData) -> dict[str, list[str]]:
    """Return every robot's phase at every step (see the module docstring)."""
    return _phases(run)[0]


def suffix_restarts(run: RunData) -> dict[str, list[int]]:
    """Return, per robot, the steps where it starts its suffix loop again."""
    return _phases(run)[1]


def _phases(run: RunData) -> tuple[dict[str, list[str]], dict[str, list[int]]]:
    n = len(run.steps)
    restarts: dict[str, list[int]] = {r: [] for r in run.robots}
    phases = {r: ["start"] * n for r in run.robots}
    cells = {r: run.cells(r) for r in run.robots}
    for g in groups_of(run):
        recs = sorted((p for p in run.planning if p.get("group") == g.name),
                      key=lambda p: int(p["step"]))
        for i, p in enumerate(recs):
            start = int(p["step"])
            end = int(recs[i + 1]["requested"]) if i + 1 < len(recs) and \
                "requested" in recs[i + 1] else (int(recs[i + 1]["step"]) if i + 1 < len(recs)
                                                 else n)
            if "requested" in p:
                for t in range(max(int(p["requested"]), 0), min(start, n)):
                    for r in g.robots:
                        phases[r][t] = "planning"
            outcome = p.get("outcome")
            for r in g.robots:
                span = range(start, min(end, n))
                if outcome == "idle":
                    labels = ["idle"] * len(span)
                elif outcome != "planned":
                    labels = ["no plan"] * len(span)
                elif "prefix" in p and "suffix" in p and r in p.get("robots", ()):
                    k = list(p["robots"]).index(r)
                    seq = [_as_cell(js[k]) for js in (*p["prefix"], *p["suffix"])]
                    wraps: list[int] = []
                    labels = _replay(seq, len(p["prefix"]), cells[r][span.start:span.stop],
                                     wraps)
                    restarts[r].extend(span.start + w for w in wraps)
                else:
                    labels = ["suffix"] * len(span)
                for t, lab in zip(span, labels, strict=True):
                    phases[r][t] = lab
    return phases, restarts


@dataclass(frozen=True)
class Epoch:
    """The plans in force from ``step`` on: per group, its latest planning record."""

    step: int
    changed: tuple[str, ...]
    plans: Mapping[str, Mapping[str, Any]]


def epochs(run: RunData) -> tuple[Epoch, ...]:
    """Return the plan epochs of the run, in time order."""
    current: dict[str, Mapping[str, Any]] = {}
    by_step: dict[int, list[Mapping[str, Any]]] = {}
    for p in run.planning:
        if "group" in p and p.get("outcome") != "worker-lost":
            by_step.setdefault(int(p["step"]), []).append(p)
    out = []
    for step in sorted(by_step):
        for p in by_step[step]:
            current[p["group"]] = p
        out.append(Epoch(step=step, changed=tuple(sorted((p["group"] for p in by_step[step]),
                                                         key=group_key)),
                         plans=dict(current)))
    return tuple(out)


def _groups_touched(run: RunData, before: Mapping[str, bool], after: Mapping[str, bool]
                    ) -> set[str]:
    if run.spec is None:
        return set()
    group_of = {q: g.name for g in groups_of(run) for q in g.queries}
    out = set()
    for q in run.spec.queries:
        cond = compile_condition(q.psi)
        if cond(before) != cond(after):
            out.add(group_of[q.name])
    return out


def event_responses(run: RunData, *, responses: bool = False) -> list[dict[str, Any]]:
    """Return per sensor event: its step, the groups whose queries it switched, the paper's RT.

    RT is the steps from the event to the first plan of an affected group
    computed for the new sensor values (None if no such plan follows). Each
    change is judged on its own: the sensors the event sets, from their values
    at the step before. With ``responses``, the sensors that the environment
    model set back to normal (``response-complete`` records) are included
    too, ``"by": "response"`` (events are ``"by": "event"``).
    """
    out = []
    for e in run.events:
        if e.get("type") == "event" and e.get("set"):
            change, by = dict(e["set"]), "event"
        elif responses and e.get("type") == "response-complete" and "sensor" in e:
            change, by = {str(e["sensor"]): bool(e.get("value"))}, "response"
        else:
            continue
        t = int(e["step"])
        if t >= len(run.steps):
            continue
        if t > 0:
            before = dict(run.steps[t - 1]["sensors"])
        elif run.spec is not None:
            before = {k: bool(v.initial) for k, v in run.spec.sensors.items()}
        else:
            before = dict(run.steps[0]["sensors"])
        touched = _groups_touched(run, before, {**before, **change})
        rt = None
        for g in sorted(touched, key=group_key):
            nxt = next((int(p["step"]) for p in run.planning if p.get("group") == g
                        and p.get("outcome") in ("planned", "idle")
                        and int(p.get("requested", p["step"])) >= t), None)
            if nxt is not None:
                rt = max(rt or 0, nxt - t)
        out.append({"step": t, "set": change, "by": by,
                    "groups": sorted(touched, key=group_key), "rt": rt})
    return out


@dataclass(frozen=True)
class RunStats:
    """The Table III figures of one run."""

    ws: str
    robots: str
    sensors: int
    props: int
    events: int
    pt_s: float
    rt_steps: float | None


def run_stats(run: RunData) -> RunStats:
    """Return the Table III figures of ``run``: WS, #R, #K, #AP, #Events, PT, mean RT."""
    spec = run.spec
    ws, robots = "?", str(len(run.robots))
    if spec is not None:
        grid = spec.workspace.grid
        ws = " × ".join(str(v) for v in grid.size) if grid is not None else \
            f"graph ({len(spec.workspace.graph.nodes)} nodes)"
        layers: dict[str, int] = {}
        for r in spec.robots.values():
            layers[r.layer] = layers.get(r.layer, 0) + 1
        ground = layers.pop("ground", 0)
        robots = " + ".join(str(v) for v in [ground, *layers.values()] if v) or "0"
    resp = [e["rt"] for e in event_responses(run) if e["rt"] is not None]
    return RunStats(ws=ws, robots=robots, sensors=len(run.sensors),
                    props=len(spec.propositions) if spec is not None else 0,
                    events=sum(1 for e in run.events if e.get("type") == "event"
                               and e.get("set")),
                    pt_s=float(run.summary.get("planning_s", {}).get("total", 0.0)),
                    rt_steps=statistics.fmean(resp) if resp else None)


@dataclass(frozen=True)
class Window:
    """The steps a timeline draws: ``start`` to ``end`` (exclusive) of ``n`` steps.

    ``why`` says how the window was chosen; ``skipped`` is true when steps
    after ``end`` only repeat the robots' suffix loops (the automatic window).
    """

    start: int
    end: int
    n: int
    skipped: bool = False
    why: str = ""


def parse_window(text: str) -> tuple[int, int | None]:
    """Return ``(start, end)`` of a ``--window START:END`` value (END may be empty).

    >>> parse_window("0:210"), parse_window("50:")
    ((0, 210), (50, None))
    """
    from ltlreact.errors import ReportInputError

    a, sep, b = text.partition(":")
    try:
        start = int(a) if a.strip() else 0
        end = int(b) if b.strip() else None
    except ValueError:
        start, end, sep = -1, None, ""
    if not sep or start < 0 or (end is not None and end <= start):
        raise ReportInputError(f"--window {text!r}: not START:END with 0 <= START < END",
                               hint="give steps, e.g. --window 0:210 (END may be left "
                                    "out: to the end of the run)")
    return start, end


def timeline_window(run: RunData, window: tuple[int, int | None] | None = None) -> Window:
    """Return the steps the timeline of ``run`` draws.

    ``window`` as given (clamped to the run). Without it, the automatic
    window: the stem and the events (every sensor change and every plan),
    then one full suffix loop of every robot after the last of them; the
    steps after that only repeat the loops and are skipped (marked in the
    figure). A run whose interesting part is most of it, or that would skip
    fewer than 40 steps, is drawn whole.
    """
    n = max(len(run.steps), 1)
    if window is not None:
        a = min(max(window[0], 0), n - 1)
        b = n if window[1] is None else min(max(window[1], a + 1), n)
        return Window(a, b, n, skipped=b < n, why="given")
    last = 0
    for e in run.events:
        if e.get("type") == "event":
            last = max(last, int(e.get("step", 0)))
    for p in run.planning:
        last = max(last, int(p.get("step", 0)))
    for s in run.sensors:
        vals = run.sensor_values(s)
        changes = [t for t in range(1, len(vals)) if vals[t] != vals[t - 1]]
        if changes:
            last = max(last, changes[-1])
    restarts = suffix_restarts(run)
    end = last + 1
    for r in run.robots:
        after = [t for t in restarts.get(r, ()) if t > last]
        if len(after) >= 2:
            end = max(end, after[1])
        elif after:
            end = max(end, after[0])
    end = min(n, end + max(2, end // 50))
    if end >= 0.85 * n or n - end < 40:      # little to skip: draw the whole run
        return Window(0, n, n, why="whole run")
    return Window(0, end, n, skipped=True, why="stem, events and one suffix loop")
