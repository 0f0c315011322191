"""The planner's data model: objectives, limits, plans and their statistics.

A :class:`Plan` is a lasso ``prefix . suffix^omega`` of a group's joint
transition system (Singh & Saha, Sec. III-A3; Baier & Katoen, Sec. 4.4):
per robot, ``prefix`` holds the states ``s_0 .. s_{k-1}`` (possibly none)
and ``suffix`` the states ``s_k .. s_{k+L-1}`` (at least one), and
``suffix[-1] -> suffix[0]`` closes the cycle. Every model is frozen and
validated when built.

>>> p = Plan.build(robots=("r1",), prefix={"r1": [(0, 0)]}, suffix={"r1": [(1, 0), (2, 0)]},
...                cost_prefix=1, cost_suffix=2, objective="suffix-then-prefix",
...                engine="exact")
>>> p.joint_suffix
(((1, 0),), ((2, 0),))
>>> p.value, p.optimal
(2.0, True)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, field
from types import MappingProxyType
from typing import Any

from ltlreact.errors import LtlreactError
from ltlreact.ts import Node

__all__ = ["OBJECTIVES", "ENGINES", "Objective", "Limits", "PlanStats", "Plan",
           "DEFAULT_OBJECTIVE", "DEFAULT_LIMITS"]

#: The objectives :func:`ltlreact.planner.plan` knows.
OBJECTIVES = ("suffix-then-prefix", "weighted")
#: The engines :func:`ltlreact.planner.plan` knows.
ENGINES = ("exact", "fast")


def _bad(name: str, value: object, want: str) -> LtlreactError:
    return LtlreactError(f"{name}={value!r} is invalid: {want}", hint=f"pass {want}")


@dataclass(frozen=True)
class Objective:
    """What a plan minimises.

    ``suffix-then-prefix`` (the paper's): minimum suffix cost, ties broken by
    minimum prefix cost. ``weighted``: minimum ``prefix + beta * suffix``.

    >>> Objective().value(3, 5), Objective("weighted", beta=2.0).value(3, 5)
    (5.0, 13.0)
    """

    kind: str = "suffix-then-prefix"
    beta: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in OBJECTIVES:
            raise _bad("Objective.kind", self.kind, f"one of {', '.join(OBJECTIVES)}")
        if not (isinstance(self.beta, (int, float)) and math.isfinite(self.beta)
                and self.beta > 0):
            raise _bad("Objective.beta", self.beta, "a finite number > 0")

    def key(self, cost_prefix: float, cost_suffix: float) -> tuple[float, float]:
        """Return the sort key of a lasso with these costs (smaller is better)."""
        if self.kind == "weighted":
            return (cost_prefix + self.beta * cost_suffix, cost_suffix)
        return (float(cost_suffix), float(cost_prefix))

    def value(self, cost_prefix: float, cost_suffix: float) -> float:
        """Return the primary value minimised (the suffix cost, or the weighted sum)."""
        return float(self.key(cost_prefix, cost_suffix)[0])


@dataclass(frozen=True)
class Limits:
    """Bounds on one planning call.

    ``max_states``: product states an engine may store; ``time_limit_s``: wall
    time of the search (None: unbounded); ``translate_timeout_s``: Spot's
    translation time.
    """

    max_states: int = 2_000_000
    time_limit_s: float | None = 60.0
    translate_timeout_s: float = 60.0

    def __post_init__(self) -> None:
        if isinstance(self.max_states, bool) or not isinstance(self.max_states, int) \
                or self.max_states < 1:
            raise _bad("Limits.max_states", self.max_states, "an integer >= 1")
        if self.time_limit_s is not None and not (
                isinstance(self.time_limit_s, (int, float)) and self.time_limit_s > 0):
            raise _bad("Limits.time_limit_s", self.time_limit_s, "a number > 0 or None")
        if not (isinstance(self.translate_timeout_s, (int, float))
                and self.translate_timeout_s > 0):
            raise _bad("Limits.translate_timeout_s", self.translate_timeout_s, "a number > 0")


#: The default objective and limits (module-level so signatures can share them).
DEFAULT_OBJECTIVE = Objective()
DEFAULT_LIMITS = Limits()


@dataclass(frozen=True)
class PlanStats:
    """Counters of one planning call (what ``Plan.stats`` holds, as a mapping).

    >>> PlanStats(product_states=10).as_mapping()["product_states"]
    10
    """

    product_states: int = 0
    product_edges: int = 0
    buchi_states: int = 0
    buchi_edges: int = 0
    buchi_edges_pruned: int = 0
    dijkstra_runs: int = 0
    translate_s: float = 0.0
    search_s: float = 0.0
    lower_bound: float = 0.0
    note: str = ""

    def as_mapping(self) -> Mapping[str, int | float | str]:
        """Return the counters as a read-only mapping."""
        return MappingProxyType(asdict(self))


def _path(robot: str, what: str, nodes: Iterable[Node]) -> tuple[Node, ...]:
    out = tuple(nodes)
    for n in out:
        try:
            hash(n)
        except TypeError:
            raise LtlreactError(f"plan of robot {robot}: {what} holds an unhashable node {n!r}",
                                hint="nodes are int tuples or strings") from None
    return out


@dataclass(frozen=True)
class Plan:
    """A lasso plan of a group of robots; see the module docstring for its shape.

    Robots in ``idle`` (those the formula does not need) only stay where they
    are: prefix ``()``, suffix ``(start,)``, and their stays are not counted in
    the costs. The other robots share one prefix length and one suffix length.

    ``gap`` is the plan's objective value minus a proven lower bound on the
    optimum (0.0 when ``optimal``). ``stats`` maps counter names to values
    (those of :class:`PlanStats`, and engine-specific ones).
    """

    robots: tuple[str, ...]
    prefix: Mapping[str, tuple[Node, ...]]
    suffix: Mapping[str, tuple[Node, ...]]
    cost_prefix: int
    cost_suffix: int
    objective: str
    engine: str
    optimal: bool = True
    gap: float = 0.0
    time_s: float = 0.0
    stats: Mapping[str, int | float | str] = field(default_factory=lambda: MappingProxyType({}))
    beta: float = 1.0
    idle: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        robots = tuple(self.robots)
        if len(set(robots)) != len(robots):
            raise _bad("Plan.robots", robots, "distinct robot names")
        if set(self.prefix) != set(robots) or set(self.suffix) != set(robots):
            raise LtlreactError(
                f"plan: prefix/suffix name robots {sorted(self.prefix)}/{sorted(self.suffix)}, "
                f"not {sorted(robots)}", hint="give one prefix and one suffix per robot")
        pre = {r: _path(r, "prefix", self.prefix[r]) for r in robots}
        suf = {r: _path(r, "suffix", self.suffix[r]) for r in robots}
        idle = tuple(self.idle)
        if not set(idle) <= set(robots):
            raise _bad("Plan.idle", idle, "names of robots of the plan")
        busy = [r for r in robots if r not in idle]
        k = max((len(pre[r]) for r in busy), default=0)
        n = max((len(suf[r]) for r in busy), default=1)
        for r in robots:
            if not suf[r]:
                raise LtlreactError(f"plan: the suffix of robot {r} is empty",
                                    hint="a suffix holds at least one state")
            if r in idle and (pre[r] or len(suf[r]) != 1):
                raise LtlreactError(f"plan: idle robot {r} does not just stay",
                                    hint="an idle robot has prefix () and suffix (start,)")
            if r not in idle and (len(pre[r]) != k or len(suf[r]) != n):
                raise LtlreactError(
                    f"plan: robot {r} has a prefix of {len(pre[r])} and a suffix of "
                    f"{len(suf[r])} states, the others {k} and {n}",
                    hint="all robots take one action per time step; a robot that only "
                         "stays is idle: prefix (), suffix (start,)")
        for name in ("cost_prefix", "cost_suffix"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise _bad(f"Plan.{name}", v, "an integer >= 0")
        if self.objective not in OBJECTIVES:
            raise _bad("Plan.objective", self.objective, f"one of {', '.join(OBJECTIVES)}")
        if not isinstance(self.engine, str) or not self.engine:
            raise _bad("Plan.engine", self.engine, "an engine name")
        if not (isinstance(self.gap, (int, float)) and self.gap >= 0):
            raise _bad("Plan.gap", self.gap, "a number >= 0")
        if self.optimal and self.gap > 0:
            raise LtlreactError(f"plan: optimal with a gap of {self.gap}",
                                hint="an optimal plan has gap 0")
        object.__setattr__(self, "robots", robots)
        object.__setattr__(self, "idle", idle)
        object.__setattr__(self, "prefix", MappingProxyType(pre))
        object.__setattr__(self, "suffix", MappingProxyType(suf))
        object.__setattr__(self, "gap", float(self.gap))
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))

    @classmethod
    def build(cls, *, robots: Iterable[str], prefix: Mapping[str, Iterable[Node]],
              suffix: Mapping[str, Iterable[Node]], cost_prefix: int, cost_suffix: int,
              objective: str, engine: str, optimal: bool = True, gap: float = 0.0,
              time_s: float = 0.0, stats: Mapping[str, Any] | PlanStats | None = None,
              beta: float = 1.0, idle: Iterable[str] = ()) -> Plan:
        """Return a validated plan from plain iterables."""
        st = stats.as_mapping() if isinstance(stats, PlanStats) else (stats or {})
        return cls(robots=tuple(robots), prefix={r: tuple(p) for r, p in prefix.items()},
                   suffix={r: tuple(s) for r, s in suffix.items()}, cost_prefix=int(cost_prefix),
                   cost_suffix=int(cost_suffix), objective=objective, engine=engine,
                   optimal=optimal, gap=gap, time_s=float(time_s), stats=st, beta=float(beta),
                   idle=tuple(idle))

    @property
    def prefix_length(self) -> int:
        """Return the number of joint states of the prefix (k)."""
        return max((len(self.prefix[r]) for r in self.robots if r not in self.idle), default=0)

    @property
    def suffix_length(self) -> int:
        """Return the number of joint states of the suffix cycle (L)."""
        return max((len(self.suffix[r]) for r in self.robots if r not in self.idle), default=1)

    def path_of(self, robot: str) -> tuple[tuple[Node, ...], tuple[Node, ...]]:
        """Return ``(prefix, suffix)`` of ``robot`` padded to the joint lengths."""
        if robot in self.idle:
            s = self.suffix[robot][0]
            return (s,) * self.prefix_length, (s,) * self.suffix_length
        return self.prefix[robot], self.suffix[robot]

    @property
    def joint_prefix(self) -> tuple[tuple[Node, ...], ...]:
        """Return the prefix as joint states (tuples in the order of ``robots``)."""
        paths = [self.path_of(r)[0] for r in self.robots]
        return tuple(tuple(p[i] for p in paths) for i in range(self.prefix_length))

    @property
    def joint_suffix(self) -> tuple[tuple[Node, ...], ...]:
        """Return the suffix as joint states (tuples in the order of ``robots``)."""
        paths = [self.path_of(r)[1] for r in self.robots]
        return tuple(tuple(p[i] for p in paths) for i in range(self.suffix_length))

    @property
    def value(self) -> float:
        """Return the objective value this plan reaches."""
        return Objective(self.objective, self.beta).value(self.cost_prefix, self.cost_suffix)

    def to_dict(self) -> dict[str, Any]:
        """Return the plan as JSON-ready data (cells as lists)."""
        def cells(path: tuple[Node, ...]) -> list[Any]:
            return [list(n) if isinstance(n, tuple) else n for n in path]
        return {
            "robots": list(self.robots),
            "cost": {"prefix": self.cost_prefix, "suffix": self.cost_suffix},
            "prefix": {r: cells(self.prefix[r]) for r in self.robots},
            "suffix": {r: cells(self.suffix[r]) for r in self.robots},
            "objective": self.objective,
            "engine": self.engine,
            "optimal": self.optimal,
            "gap": self.gap,
            "time_s": self.time_s,
            "idle": list(self.idle),
            "stats": dict(self.stats),
        }
