"""The activation-set check: the manager can plan whatever the environment makes active.

Singh & Saha's manager plans, per group, ``Phi_redc``: the conjunction of
``FG phi_k`` over the queries whose ``psi_k`` hold now (Sec. III-A2;
:func:`ltlreact.problem.reduced_spec`). Theorem III.3 needs a plan for every
such conjunction the environment can produce. This module decides it
(docs/spec-format.md, "ltlreact check"):

1. **Reachable valuations.** Each sensor takes its values independently (an
   event may set any sensors at once, responses run side by side): a sensor
   with no ``environment`` rule takes both values; one with a rule whose
   initial value is ``normal`` both (an event leaves normal); one that starts
   away from ``normal`` keeps its initial value unless its response can be
   completed (a non-empty response whose every step's proposition has a cell
   one of the step's robots can reach; a ``near_sensor`` step counts as
   possible). :func:`reachable_values` returns the values of each sensor; the
   reachable valuations are their product.
2. **Activation sets.** Per group, a BDD over the group's queries (top) and
   the sensors its ``when`` s read: ``T = R & AND_k (q_k <-> psi_k)`` with
   ``R`` fixing the sensors that keep one value; the activation sets are
   ``A = exists sensors. T`` (:mod:`ltlreact.logic.bdd`), never ``2^K``
   valuations.
3. **Plannability.** Adding a conjunct removes runs, so an unplannable set
   makes every larger set unplannable and a plannable one every smaller set
   plannable: the planner is asked about the maximal elements of ``A`` only
   (``BDD.maximal``), and below an unplannable maximal set the activation
   sets by increasing size, so each reported set is a minimal unplannable
   one. A set is plannable when :func:`ltlreact.planner.feasible` finds a
   lasso of the group's robots (serving its propositions) for its
   ``Phi_redc`` from every joint configuration the manager may plan from,
   with every ``near_sensor`` sensor at each of its environment entries (or
   its spec location), as the product check does. ``Phi_redc`` is prefix
   independent (``FG``), so from a robot's start one configuration stands for
   every cell it can reach when its moves can all be undone (grids,
   undirected graphs); otherwise every bottom strongly connected component it
   can reach is tried (from any reachable cell some bottom component is
   reachable, and a lasso from inside one is a lasso from there). Answers are
   cached by reduced spec.

Bounds (:class:`ActivationLimits`): the activation sets decided per spec,
the joint configurations per reduced spec, the BDD's nodes and one time
budget for the planner's calls; past one the check stops, and a note says
how many activation sets were decided and how many were not.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ltlreact.checking.feasibility import Feasibility
from ltlreact.errors import Location, LtlreactError, NoPlan, SpecError
from ltlreact.logic import spot_adapter as sa
from ltlreact.logic.bdd import BDD, FALSE, BddLimit
from ltlreact.logic.boolexpr import condition_names
from ltlreact.logic.buchi import Buchi
from ltlreact.planner import Limits as PlanLimits
from ltlreact.planner import PlannerCache, plan
from ltlreact.planner.graphs import components, reachable_nodes
from ltlreact.problem import GroupDef, Problem, reduced_spec
from ltlreact.spec import Spec
from ltlreact.spec.collector import short
from ltlreact.ts import Node, RobotTS

__all__ = ["ActivationLimits", "ActivationError", "GroupActivation", "activation_check",
           "reachable_values"]


@dataclass(frozen=True)
class ActivationLimits:
    """The bounds of the activation-set check (``ltlreact check`` flags in brackets).

    ``max_sets`` [``--max-activation-sets``]: activation sets decided per spec
    (by a planner call or by a subset/superset already decided); ``budget_s``
    [``--activation-budget``]: seconds for all planner calls of the spec;
    ``max_configs``: joint start configurations per reduced spec (robots on
    directed graphs); ``max_bdd_nodes``: nodes of a group's BDD.
    """

    max_sets: int = 4096
    budget_s: float = 30.0
    max_configs: int = 64
    max_bdd_nodes: int = 200_000


@dataclass(frozen=True)
class GroupActivation:
    """What the check found for one group."""

    group: str
    activation_sets: int = 0
    maximal: int = 0
    planner_checks: int = 0
    decided: int = 0
    unplannable: int = 0
    concluded: bool = True

    def to_json(self) -> dict[str, Any]:
        """Return the group's entry of ``check --json``'s ``activation`` list."""
        return {"group": self.group, "activation_sets": self.activation_sets,
                "maximal": self.maximal, "planner_checks": self.planner_checks,
                "decided": self.decided, "not_checked": self.activation_sets - self.decided,
                "unplannable": self.unplannable}


class ActivationError(SpecError):
    """An activation set the environment can produce has no plan (``ltlreact check``)."""

    def __init__(self, message: str, *, hint: str, location: Location | None, group: str,
                 queries: Sequence[tuple[str, Location | None]], witness: Mapping[str, bool],
                 formula: str, reason: str) -> None:
        super().__init__(message, hint=hint, location=location)
        self.group = group
        self.queries = tuple(queries)
        self.witness = dict(witness)
        self.formula = formula
        self.reason = reason

    def extra_json(self) -> dict[str, Any]:
        """Return the fields ``check --json`` adds to this error's object."""
        return {"group": self.group,
                "queries": [{"name": n, "file": loc.file if loc else None,
                             "line": loc.line if loc else None,
                             "column": loc.column if loc else None,
                             "path": loc.path if loc else None} for n, loc in self.queries],
                "witness": dict(self.witness), "formula": self.formula, "reason": self.reason}


# ------------------------------------------------------------------ valuations


def _prop_reachable(problem: Problem, prop: str, robots: frozenset[str],
                    reach: dict[str, frozenset[Node]]) -> bool:
    pd = problem.props[prop]
    if pd.near_sensor is not None:
        return True
    for r in sorted(robots):
        if r not in reach:
            reach[r] = reachable_nodes(problem.robots[r])
        if pd.cells & reach[r]:
            return True
    return False


def reachable_values(spec: Spec, problem: Problem) -> dict[str, frozenset[bool]]:
    """Return the values each sensor can take (the reachable valuations are their product).

    >>> from ltlreact.spec import load_spec
    >>> from ltlreact.problem import problem_from_spec
    >>> spec = load_spec("examples/surveillance/spec.yaml")
    >>> sorted(reachable_values(spec, problem_from_spec(spec))["b1"])
    [False, True]
    """
    reach: dict[str, frozenset[Node]] = {}
    out: dict[str, frozenset[bool]] = {}
    for s, sensor in spec.sensors.items():
        rule = problem.environment.get(s)
        if rule is None or sensor.initial == rule.normal:
            out[s] = frozenset({False, True})
            continue
        done = bool(rule.response) and all(
            _prop_reachable(problem, step.prop, step.robots, reach) for step in rule.response)
        out[s] = frozenset({False, True}) if done else frozenset({sensor.initial})
    return out


# ------------------------------------------------------------------ robots


def _bottom_cells(ts: RobotTS) -> tuple[Node, ...]:
    """Return one cell of each bottom strongly connected component reachable from the start."""
    cells = sorted(reachable_nodes(ts), key=repr)
    index = {c: i for i, c in enumerate(cells)}
    succ = [[(index[v], c) for v, c in ts.moves[u]] for u in cells]
    comp = components(succ)
    leaves = set(comp)
    for u, out in enumerate(succ):
        if any(comp[v] != comp[u] for v, _ in out):
            leaves.discard(comp[u])
    reps: dict[int, Node] = {}
    for i, c in enumerate(cells):
        if comp[i] in leaves and comp[i] not in reps:
            reps[comp[i]] = c
    starts = [reps[k] for k in sorted(reps, key=lambda k: repr(reps[k]))]
    return tuple(starts)


def _buchi_empty(buchi: Buchi) -> bool:
    """Return whether ``buchi`` accepts no word (no reachable cycle through an accepting edge)."""
    succ = [[(e.dst, 1) for e in es] for es in buchi.edges]
    comp = components(succ)
    seen = {buchi.init}
    stack = [buchi.init]
    while stack:
        u = stack.pop()
        for v, _ in succ[u]:
            if v not in seen:
                seen.add(v)
                stack.append(v)
    return not any(e.accepting and comp[e.dst] == comp[u]
                   for u in seen for e in buchi.edges[u])


# ------------------------------------------------------------------ the check


@dataclass
class _Run:
    """The state of one spec's activation check (budget, caches, counters)."""

    spec: Spec
    problem: Problem
    where: Mapping[str, Location | None]
    limits: ActivationLimits
    feas: Feasibility
    deadline: float
    decided_total: int = 0
    answers: dict[tuple[str, str, tuple[Any, ...]], _Answer | None] = field(default_factory=dict)
    bottoms: dict[str, tuple[Node, ...]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    out_of_time: bool = False
    planner_stopped: bool = False

    def left(self) -> float:
        return self.deadline - time.monotonic()


@dataclass(frozen=True)
class _Answer:
    """Why a reduced spec has no plan: the configuration tried and the planner's reason."""

    locations: tuple[tuple[str, Node | None], ...]
    config: tuple[tuple[str, Node], ...]
    reason: str


class _Stop(Exception):
    """Internal: a bound or the budget stopped the check."""


def _locations(spec: Spec, props: set[str]) -> list[tuple[tuple[str, Node | None], ...]]:
    """Return the sensor locations to check ``near_sensor`` propositions at (at most 16)."""
    per: list[list[tuple[str, Node | None]]] = []
    done: set[str] = set()
    for p in sorted(props):
        s = spec.propositions[p].near_sensor
        if s is None or s in done:
            continue
        done.add(s)
        env = spec.environment.get(s)
        if env is not None and env.location is not None:
            per.append([(s, c) for c in env.location.entries])
        else:
            per.append([(s, spec.sensors[s].location)])
    return [tuple(c) for c in itertools.islice(itertools.product(*per), 16)]


def _configs(run: _Run, robots: Sequence[str]) -> list[tuple[tuple[str, Node], ...]]:
    per: list[list[tuple[str, Node]]] = []
    for r in robots:
        ts = run.problem.robots[r]
        if r not in run.bottoms:
            run.bottoms[r] = (ts.start,) if run.feas.is_reversible(r) else _bottom_cells(ts)
        per.append([(r, c) for c in run.bottoms[r]])
    total = 1
    for x in per:
        total *= len(x)
    if total > run.limits.max_configs:
        run.notes.append(f"robots {', '.join(robots)}: {total} joint configurations to plan "
                         f"from, over the bound of {run.limits.max_configs}: the first "
                         f"{run.limits.max_configs} were checked")
    return [tuple(c) for c in itertools.islice(itertools.product(*per), run.limits.max_configs)]


def _reason(run: _Run, robots: list[RobotTS], formula: str) -> str:
    """Return the planner's reason why ``formula`` has no lasso of ``robots``."""
    left = max(run.left(), 1.0)
    lim = PlanLimits(time_limit_s=left, translate_timeout_s=left)
    if run.feas.cache.gf_conjuncts(formula) is None:
        try:
            if _buchi_empty(run.feas.cache.translate(formula, timeout=left)):
                return ("the conjunction of their `then`s is unsatisfiable as LTL: no word "
                        "satisfies it forever, whatever the robots do")
        except LtlreactError:
            pass
    try:
        plan(robots, formula, limits=lim, cache=run.feas.cache)
    except NoPlan as exc:
        msg = exc.message
        head = f"no plan for {run.feas.cache.canonical(formula)!r}: "
        return msg[len(head):] if msg.startswith(head) else msg
    except LtlreactError as exc:
        return f"the planner found no lasso ({exc.message})"
    return "the planner found no lasso"


def _plannable(run: _Run, group: GroupDef, active: frozenset[str]) -> _Answer | None:
    """Return None if the activation set ``active`` is plannable, else why not."""
    status = tuple(q.name in active for q in group.queries)
    formula = reduced_spec(group.queries, status)
    props: set[str] = set().union(*(q.props for q in group.queries if q.name in active))
    robots = [r for r in group.robots
              if any(r in run.problem.props[p].robots for p in props)]
    locs_all = _locations(run.spec, props)
    key = (group.name, formula, tuple(robots))
    if key in run.answers:
        return run.answers[key]
    answer: _Answer | None = None
    if not robots:
        if not sa.is_satisfiable(formula):
            answer = _Answer((), (), "the conjunction of their `then`s is unsatisfiable as LTL")
        run.answers[key] = answer
        return answer
    for locs in locs_all:
        for config in _configs(run, robots):
            left = run.left()
            if left <= 0:
                run.out_of_time = True
                raise _Stop
            lim = PlanLimits(time_limit_s=left, translate_timeout_s=left)
            try:
                ok = run.feas.feasible(config, dict(locs), formula, limits=lim)
            except LtlreactError as exc:
                run.notes.append(f"{group.name} {{{', '.join(sorted(active))}}}: plannability "
                                 f"not concluded: {exc.message}")
                run.planner_stopped = True
                raise _Stop from None
            if not ok:
                answer = _Answer(locs, config,
                                 _reason(run, run.feas.systems(config, dict(locs)), formula))
                break
        if answer is not None:
            break
    run.answers[key] = answer
    return answer


def _witness(m: BDD, t: int, group: GroupDef, active: frozenset[str], sensors: Sequence[str],
             initial: Mapping[str, bool]) -> dict[str, bool]:
    exact = m.cube({f"?{q.name}": q.name in active for q in group.queries})
    got = m.pick(m.and_(t, exact), initial) or {}
    return {s: got.get(s, initial[s]) for s in sensors}


def _show_value(v: bool) -> str:
    return "true" if v else "false"


def _error(run: _Run, group: GroupDef, active: frozenset[str], witness: Mapping[str, bool],
           answer: _Answer) -> ActivationError:
    qs = [q for q in group.queries if q.name in active]
    formula = reduced_spec(group.queries, tuple(q.name in active for q in group.queries))
    named = [(q.name, run.where.get(q.name)) for q in qs]

    def at(loc: Location | None) -> str:
        if loc is None or loc.line is None:
            return ""
        return f" ({loc.file}:{loc.line}:{loc.column})" if loc.file else \
            f" (line {loc.line}, column {loc.column})"

    who = ", ".join(f"{n}{at(loc)}" for n, loc in named)
    vals = ", ".join(f"{s}={_show_value(v)}" for s, v in witness.items()) or "any valuation"
    starts = {r: run.problem.robots[r].start for r in group.robots}
    moved = [(r, c) for r, c in answer.config if c != starts[r]]
    where = "".join(f" with {s} at {short(c)}" for s, c in answer.locations)
    if moved:
        where += (" from " + ", ".join(f"{r} at {short(c)}" for r, c in moved)
                  + " (where the robots can drive to)")
    robots = ", ".join(r for r, _ in answer.config) or "no robot"
    if len(qs) == 1:
        head = (f"query {who} can be active alone (e.g. {vals}), and the manager then "
                f"plans {formula} for robots {robots}")
        hint = (f"change {qs[0].name}'s `then`, or the cells and motions of its propositions, "
                "so that it has an infinite run from every cell its robots can reach")
    else:
        a, b = qs[0], qs[1]
        head = (f"queries {who} of {group.name} can be active together (e.g. {vals}), "
                f"and the manager then plans {formula} for robots {robots}")
        if a.psi == b.psi:
            guard = (f"{a.name} and {b.name} share the `when` `{a.psi}`: add a sensor to one "
                     "of them")
        else:
            guard = f"e.g. {a.name}'s `when` as `({a.psi}) & !({b.psi})`"
        hint = (f"guard one in `when` so they are never active together ({guard}), or "
                "change a `then` so that their conjunction has a run")
    return ActivationError(f"{head}, which has no plan{where}: {answer.reason}", hint=hint,
                           location=named[0][1], group=group.name, queries=named,
                           witness=witness, formula=formula, reason=answer.reason)


def _check_group(run: _Run, group: GroupDef, values: Mapping[str, frozenset[bool]],
                 initial: Mapping[str, bool]) -> tuple[GroupActivation, list[SpecError]]:
    qvars = [f"?{q.name}" for q in group.queries]
    sensors = sorted(set().union(*(condition_names(q.psi) for q in group.queries)))
    sensors = [s for s in sensors if s in values]
    m = BDD([*qvars, *sensors], max_nodes=run.limits.max_bdd_nodes)
    fixed = {s: next(iter(values[s])) for s in sensors if len(values[s]) == 1}
    t = m.cube(fixed)
    for v, q in zip(qvars, group.queries, strict=True):
        t = m.and_(t, m.iff(m.var(v), m.condition(q.psi)))
    acts = m.exists(t, sensors)
    total = m.count(acts, qvars)
    maxi = m.maximal(acts, qvars)
    n_max = m.count(maxi, qvars)
    errors: list[SpecError] = []
    plannable: list[frozenset[str]] = []
    unplannable: list[frozenset[str]] = []
    calls = 0

    def as_set(a: Mapping[str, bool]) -> frozenset[str]:
        return frozenset(k[1:] for k, on in a.items() if on)

    def decide(s: frozenset[str]) -> _Answer | None:
        nonlocal calls
        if run.decided_total >= run.limits.max_sets:
            raise _Stop
        calls += 1
        run.decided_total += 1
        got = _plannable(run, group, s)
        (plannable if got is None else unplannable).append(s)
        return got

    stopped = False
    reported: set[frozenset[str]] = set()

    def report(s: frozenset[str], got: _Answer) -> None:
        reported.add(s)
        errors.append(_error(run, group, s, _witness(m, t, group, s, sensors, initial), got))

    try:
        bad_max: list[tuple[frozenset[str], _Answer]] = []
        for a in m.assignments(maxi, qvars):
            s = as_set(a)
            if s:
                got = decide(s)
                if got is not None:
                    bad_max.append((s, got))
        for top, top_answer in bad_max:
            inside = m.and_(acts, m.cube({f"?{q.name}": False for q in group.queries
                                          if q.name not in top}))
            if m.count(inside, qvars) > run.limits.max_sets:
                run.notes.append(f"{group.name} {{{', '.join(sorted(top))}}}: too many "
                                 "activation sets below it to find the smallest unplannable "
                                 "ones; reported as it is")
                report(top, top_answer)
                continue
            below = sorted((as_set(a) for a in m.assignments(inside, qvars)),
                           key=lambda s: (len(s), sorted(s)))
            for s in below:
                if not s or s in reported:
                    continue
                if s == top:
                    if not any(u < top for u in unplannable):
                        report(top, top_answer)
                    continue
                if any(u <= s for u in unplannable) or any(s <= p for p in plannable):
                    continue
                got = decide(s)
                if got is not None:
                    report(s, got)
    except _Stop:
        stopped = True
    # the decided sets: below a plannable one or above an unplannable one (the empty set is)
    ok = m.or_(m.cube({v: False for v in qvars}),
               *(m.cube({f"?{q.name}": q.name in s for q in group.queries}) for s in plannable))
    bad = m.or_(*(m.cube({f"?{q.name}": q.name in s for q in group.queries})
                  for s in unplannable))
    decided = m.count(m.and_(acts, m.or_(m.down(ok, qvars), m.up(bad, qvars))), qvars)
    info = GroupActivation(group=group.name, activation_sets=total, maximal=n_max,
                           planner_checks=calls, decided=decided,
                           unplannable=m.count(m.and_(acts, m.up(bad, qvars)), qvars),
                           concluded=not stopped and decided == total)
    return info, errors


def activation_check(spec: Spec, problem: Problem,
                     phi_locations: Mapping[str, Location | None] | None = None, *,
                     limits: ActivationLimits | None = None,
                     cache: PlannerCache | Feasibility | None = None
                     ) -> tuple[list[SpecError], list[str], list[GroupActivation],
                                dict[str, bool]]:
    """Check every activation set of every group of ``problem``; see the module docstring.

    Return the errors (one :class:`ActivationError` per minimal unplannable
    activation set), notes (bounds reached, checks not concluded), each
    group's counts, and which queries can be active at all.
    """
    lim = limits or ActivationLimits()
    run = _Run(spec=spec, problem=problem, where=phi_locations or {}, limits=lim,
               feas=Feasibility(problem, cache) if not isinstance(cache, Feasibility) else cache,
               deadline=time.monotonic() + lim.budget_s)
    values = reachable_values(spec, problem)
    initial = {s: v.initial for s, v in spec.sensors.items()}
    errors: list[SpecError] = []
    infos: list[GroupActivation] = []
    can_be_active: dict[str, bool] = {}
    for group in problem.groups:
        try:
            info, errs = _check_group(run, group, values, initial)
        except BddLimit as exc:
            run.notes.append(f"{group.name}: activation sets not checked: {exc.message}")
            infos.append(GroupActivation(group=group.name, concluded=False))
            continue
        errors += errs
        infos.append(info)
        if not info.concluded:
            why = (f"its {lim.budget_s:g} s were spent" if run.out_of_time else
                   "the planner did not conclude" if run.planner_stopped else
                   f"the bound of {lim.max_sets} planner checks was reached")
            run.planner_stopped = False
            run.notes.append(f"{group.name}: activation-set check stopped ({why}): "
                             f"{info.decided} of {info.activation_sets} activation sets "
                             f"decided, {info.activation_sets - info.decided} not checked")
        can_be_active.update(_active_at_all(group, values))
    return errors, run.notes, infos, can_be_active


def _active_at_all(group: GroupDef, values: Mapping[str, frozenset[bool]]) -> dict[str, bool]:
    """Return, per query of ``group``, whether some reachable valuation makes its ``when`` true."""
    out: dict[str, bool] = {}
    for q in group.queries:
        names = sorted(n for n in condition_names(q.psi) if n in values)
        m = BDD(names)
        f = m.and_(m.condition(q.psi), m.cube({s: next(iter(values[s])) for s in names
                                               if len(values[s]) == 1}))
        out[q.name] = f != FALSE
    return out
