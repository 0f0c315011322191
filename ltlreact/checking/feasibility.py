"""Product non-emptiness for the checks, with the robots' graph facts computed once per check.

:func:`ltlreact.planner.feasible` decides whether some lasso of the robots
satisfies a formula. A check asks it about many formulas on the same robots;
for a conjunction of ``G F`` over positive disjunctions on robots whose moves
can all be undone, the planner's own rule (``planner._gf_feasible``: every
disjunct names a proposition some robot makes true on a cell it can reach)
needs only each robot's reachable cells, which the planner recomputes per
call (with its reversibility test: 0.05 s per robot on an 80x80 grid). This
class keeps them per robot and applies that rule; every other formula goes
to :func:`ltlreact.planner.feasible`. tests/test_check_plannable.py checks
that both answer the same.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ltlreact.planner import Limits as PlanLimits
from ltlreact.planner import PlannerCache, feasible
from ltlreact.planner.graphs import reachable_nodes
from ltlreact.problem import Problem
from ltlreact.ts import Node, RobotTS

__all__ = ["Feasibility", "reversible"]


def reversible(ts: RobotTS) -> bool:
    """Return whether every move of ``ts`` can be undone (grids, undirected graphs)."""
    moves = {(u, v) for u, out in ts.moves.items() for v, _ in out}
    return all((v, u) in moves for u, v in moves)


class Feasibility:
    """``feasible`` for the robots of one problem, with per-robot facts cached."""

    def __init__(self, problem: Problem, cache: PlannerCache | None = None) -> None:
        self.problem = problem
        self.cache = PlannerCache() if cache is None else cache
        self._reversible: dict[str, bool] = {}
        self._reach: dict[tuple[str, Node], frozenset[Node]] = {}
        self._seen: dict[tuple[str, Node, tuple[tuple[str, Node | None], ...]],
                         frozenset[str]] = {}

    def is_reversible(self, robot: str) -> bool:
        """Return whether ``robot``'s moves can all be undone."""
        got = self._reversible.get(robot)
        if got is None:
            got = self._reversible[robot] = reversible(self.problem.robots[robot])
        return got

    def reach(self, robot: str, start: Node) -> frozenset[Node]:
        """Return the cells ``robot`` can reach from ``start``."""
        key = (robot, start)
        got = self._reach.get(key)
        if got is None:
            got = self._reach[key] = reachable_nodes(self.problem.robots[robot], start)
        return got

    def systems(self, config: Sequence[tuple[str, Node]],
                locations: Mapping[str, Node | None]) -> list[RobotTS]:
        """Return the robots' systems from ``config``, ``near_sensor`` labels at ``locations``."""
        return [self.problem.robot_at(r, c, dict(locations)) for r, c in config]

    def _labels(self, robot: str, start: Node,
                locations: tuple[tuple[str, Node | None], ...]) -> frozenset[str]:
        key = (robot, start, locations)
        got = self._seen.get(key)
        if got is None:
            ts = self.problem.robot_at(robot, start, dict(locations))
            out: set[str] = set()
            for n in self.reach(robot, start):
                out |= ts.label(n)
            got = self._seen[key] = frozenset(out)
        return got

    def feasible(self, config: Sequence[tuple[str, Node]],
                 locations: Mapping[str, Node | None], formula: str, *,
                 limits: PlanLimits) -> bool:
        """Return whether some lasso of the robots from ``config`` satisfies ``formula``.

        Raise the planner's :class:`~ltlreact.errors.PlannerLimit` like
        :func:`ltlreact.planner.feasible`.
        """
        locs = tuple(sorted(locations.items()))
        gf = self.cache.gf_conjuncts(formula)
        if gf is not None and all(self.is_reversible(r) for r, _ in config):
            seen: set[str] = set()
            for r, c in config:
                seen |= self._labels(r, c, locs)
            return all(d & seen for d in gf)
        return feasible(self.systems(config, locations), formula, cache=self.cache,
                        limits=limits)
