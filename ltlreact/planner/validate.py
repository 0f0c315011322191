"""Independent checks of a plan: a legal lasso with the stated costs whose word satisfies a formula.

Nothing here uses the planner's product: moves and costs are re-read from
the robots' transition systems, and the word ``L(s_0) L(s_1) ...`` of the
lasso is checked by Spot (:func:`ltlreact.logic.spot_adapter.word_satisfies`)
on fully valued letters.

>>> from ltlreact.ts import RobotTS
>>> from ltlreact.planner.model import Plan
>>> r = RobotTS.build("r", {0: [(1, 1)], 1: [(0, 1)]}, start=0, stay_cost=0, labels={1: {"a"}})
>>> p = Plan.build(robots=["r"], prefix={"r": []}, suffix={"r": [0, 1]}, cost_prefix=0,
...                cost_suffix=2, objective="suffix-then-prefix", engine="exact")
>>> check = validate(p, [r], "GF a & GF !a")
>>> check.ok, check.satisfies
(True, True)
>>> validate(p, [r], "FG a").problems
('the word of the lasso does not satisfy FG a',)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ltlreact.logic import spot_adapter
from ltlreact.planner.model import Plan
from ltlreact.ts import Node, RobotTS

__all__ = ["PlanCheck", "validate", "lasso_word"]


@dataclass(frozen=True)
class PlanCheck:
    """The outcome of :func:`validate`: recomputed costs and every problem found."""

    legal: bool
    satisfies: bool | None
    cost_prefix: int
    cost_suffix: int
    problems: tuple[str, ...]

    @property
    def ok(self) -> bool:
        """Return whether no problem was found."""
        return not self.problems


def lasso_word(plan: Plan, robots: Sequence[RobotTS]) -> tuple[list[frozenset[str]],
                                                                list[frozenset[str]]]:
    """Return the letters (true propositions) of the prefix and of the suffix of ``plan``."""
    by_name = {r.name: r for r in robots}
    pre, suf = plan.joint_prefix, plan.joint_suffix

    def letter(joint: tuple[Node, ...]) -> frozenset[str]:
        return frozenset().union(*(by_name[r].label(n)
                                   for r, n in zip(plan.robots, joint, strict=True)))
    return [letter(j) for j in pre], [letter(j) for j in suf]


def _cost(ts: RobotTS, a: Node, b: Node) -> int | None:
    if a not in ts.moves:
        return None
    costs = [c for v, c in ts.successors(a) if v == b]
    return min(costs) if costs else None


def validate(plan: Plan, robots: Sequence[RobotTS], formula: str | None = None) -> PlanCheck:
    """Return whether ``plan`` is a legal lasso of ``robots`` with its stated costs.

    Checks: one path per robot starting at its start; every step (including
    ``prefix[-1] -> suffix[0]`` and ``suffix[-1] -> suffix[0]``) a legal
    action; the costs of the non-idle robots equal to ``cost_prefix`` and
    ``cost_suffix``; and, when ``formula`` is given, that Spot accepts the word.
    """
    problems: list[str] = []
    by_name = {r.name: r for r in robots}
    if set(by_name) != set(plan.robots):
        problems.append(f"the plan is for robots {sorted(plan.robots)}, "
                        f"the check for {sorted(by_name)}")
        return PlanCheck(False, None, 0, 0, tuple(problems))
    idle = set(plan.idle)
    cost_prefix = cost_suffix = 0
    for name in plan.robots:
        ts = by_name[name]
        pre, suf = plan.path_of(name)
        states = list(pre) + list(suf)
        if states[0] != ts.start:
            problems.append(f"robot {name} starts at {states[0]!r}, not at {ts.start!r}")
        steps = list(zip(states, states[1:] + [suf[0]], strict=True))
        for i, (a, b) in enumerate(steps):
            c = _cost(ts, a, b)
            if c is None:
                problems.append(f"robot {name}: step {i} {a!r} -> {b!r} is not a legal action")
                continue
            if name in idle:
                continue
            if i < len(pre):
                cost_prefix += c
            else:
                cost_suffix += c
    legal = not problems
    if legal and cost_prefix != plan.cost_prefix:
        problems.append(f"the prefix costs {cost_prefix}, the plan says {plan.cost_prefix}")
    if legal and cost_suffix != plan.cost_suffix:
        problems.append(f"the suffix costs {cost_suffix}, the plan says {plan.cost_suffix}")
    satisfies: bool | None = None
    if formula is not None and legal:
        pre_w, suf_w = lasso_word(plan, robots)
        satisfies = spot_adapter.word_satisfies(formula, pre_w, suf_w)
        if not satisfies:
            problems.append(f"the word of the lasso does not satisfy {formula}")
    return PlanCheck(legal, satisfies, cost_prefix, cost_suffix, tuple(problems))
