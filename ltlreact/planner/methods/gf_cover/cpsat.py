"""``gf-cover``'s covering/routing subproblem as a CP-SAT model: the best walks and a proven bound.

Past the exact search (:mod:`.bounded`), the suffix of a lasso for
``GF(|D_1) & .. & GF(|D_k)`` is, per robot ``i``, a closed walk over key
cells joined by shortest paths (``D_i``, in moves); its cost is

* all stays free: ``sum_i mu_i t_i``, ``t_i`` the moves of robot ``i``'s
  walk (0 for one key or none);
* all stays paid: ``M * max(1, max_i t_i)`` with ``M = sum_i mu_i`` (every
  robot pays every step of the joint cycle); one robot is either case.

:func:`solve_cover` states exactly that as a CP-SAT model (OR-Tools): per
robot a circuit over its key cells (``AddCircuit`` with a self-loop literal
per key: the key is off the walk), a literal per key for the walk of that
one key (length 0; the circuit then empty: a circuit needs two nodes), a
clause per conjunct (some robot visits some of its key cells), ``t_i`` the
sum of ``D_i`` over the chosen arcs and the objective above (the longest
walk for paid stays, scaled by ``M`` after). A walk visits each key at most
once, which loses nothing: ``D_i`` is a shortest-path metric, so a repeated
key can be skipped at no cost. Robots alike (same graph, keys and move
cost) are interchangeable, so their walk lengths are ordered (symmetry
breaking; the optimum is the same). The optimum of the model is then the
least suffix cost of the exact search (:func:`~.solver.solve_gf`),
checked by tests/test_planner_cpsat.py on small random instances.

The solver runs with one worker (``interleave_search``: its subsolvers take
turns in one thread, LNS included), an explicit ``random_seed`` and a wall
time limit, hinted with the caller's walks (the local search's plan). It
returns the best walks found and CP-SAT's proven objective bound, turned
into a suffix-cost bound. Without the time limit a run is reproducible;
a run cut by the wall clock may find another plan on a loaded machine
(its bound stays a proven one). OR-Tools is imported here only, and this
module only on the bounded route (its import costs a few hundred ms).

Reference: L. Perron and F. Didier, "CP-SAT" (OR-Tools, Google, 2024),
https://developers.google.com/optimization.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ortools.sat.python import cp_model

from ltlreact.errors import NoPlan, NotApplicable
from ltlreact.planner.methods.gf_cover.graph import GfRobot

__all__ = ["CoverSolution", "solve_cover", "suffix_cost", "BUILD_S_PER_ARC"]

#: Time to state one arc of the model in Python, generously (7-9 us measured at load 1.5-2.5):
#: a model that would take more than half the time limit to build is not built.
BUILD_S_PER_ARC = 2e-5


@dataclass(frozen=True)
class CoverSolution:
    """The solver's best per-robot key walks, their suffix cost and a proven bound.

    ``walks[i]`` are indices into ``rbs[i].keys`` in walk order (empty: the
    robot stays at its start); ``lens[i]`` its moves. ``suffix_lower_bound``
    is a proven lower bound on every lasso's suffix cost; ``status`` is
    CP-SAT's (``OPTIMAL``: the bound equals ``cost``; ``FEASIBLE``; or
    ``UNKNOWN``: no walks found in time, ``walks`` empty and ``cost`` None)
    or ``TOO_LARGE`` (the model would not be built in half the time limit:
    no walks either, the caller's bound).
    """

    walks: tuple[tuple[int, ...], ...]
    lens: tuple[int, ...]
    cost: int | None
    suffix_lower_bound: float
    status: str
    wall_s: float

    def __post_init__(self) -> None:
        if self.status not in ("OPTIMAL", "FEASIBLE", "UNKNOWN", "TOO_LARGE"):
            raise ValueError(f"unknown status {self.status!r}")
        if (self.cost is None) != (self.status in ("UNKNOWN", "TOO_LARGE")):
            raise ValueError("a cost exactly when walks were found")
        if self.cost is not None and self.suffix_lower_bound > self.cost:
            raise ValueError(f"bound {self.suffix_lower_bound} above the cost {self.cost}")


def suffix_cost(rbs: Sequence[GfRobot], lens: Sequence[int], paid: bool) -> int:
    """Return the suffix cost of walks of ``lens`` moves (see the module docstring)."""
    if paid:
        return sum(int(rb.mu) for rb in rbs) * max(1, max(lens, default=0))
    return sum(int(rb.mu) * int(t) for rb, t in zip(rbs, lens, strict=True))


def _suffix_bound(rbs: Sequence[GfRobot], paid: bool, objective_bound: float) -> float:
    """Return the suffix-cost bound of a bound on the model's objective (:func:`suffix_cost`)."""
    raw = math.ceil(objective_bound - 1e-6)  # every objective value is an integer
    if paid:
        return float(sum(int(rb.mu) for rb in rbs) * max(1, raw))
    return float(max(0, raw))


def _walk_len(rb: GfRobot, w: Sequence[int]) -> int:
    if len(w) < 2:
        return 0
    return sum(int(rb.D[w[p - 1], w[p]]) for p in range(len(w)))


def _clean(w: Sequence[int], n: int) -> list[int]:
    """Return walk ``w`` with each key once (its first visit) and only keys ``0 .. n-1``."""
    out: list[int] = []
    for a in w:
        if 0 <= a < n and a not in out:
            out.append(int(a))
    return out


class _Model:
    """The CP-SAT model of the bounded problem (see the module docstring)."""

    def __init__(self, rbs: Sequence[GfRobot], k: int, paid: bool) -> None:
        self.rbs = rbs
        self.paid = paid
        m = self.m = cp_model.CpModel()
        self.loops: list[list[cp_model.IntVar]] = []
        self.single: list[list[cp_model.IntVar]] = []
        self.arcs: list[dict[tuple[int, int], cp_model.IntVar]] = []
        self.t: list[cp_model.IntVar] = []
        tops: list[int] = []
        serves: list[list[Any]] = [[] for _ in range(k)]  # literals
        for i, rb in enumerate(rbs):
            n = len(rb.keys)
            top = sum(int(rb.D[a].max()) for a in range(n)) if n else 0
            loops = [m.new_bool_var(f"off_{i}_{a}") for a in range(n)]
            single = [m.new_bool_var(f"one_{i}_{a}") for a in range(n)]
            arcs: dict[tuple[int, int], cp_model.IntVar] = {}
            circuit = [(a, a, loops[a]) for a in range(n)]
            for a in range(n):
                for b in range(n):
                    if a != b:
                        x = arcs[a, b] = m.new_bool_var(f"arc_{i}_{a}_{b}")
                        circuit.append((a, b, x))
            t = m.new_int_var(0, top, f"t_{i}")
            tops.append(top)
            if n:
                m.add_circuit(circuit)
                m.add(t == sum(int(rb.D[a, b]) * x for (a, b), x in arcs.items()))
                # a walk of one key: at most one, and then the circuit is empty
                m.add(sum(single) <= 1)
                for a in range(n):
                    m.add(loops[a] >= sum(single))
            else:
                m.add(t == 0)
            for a, mask in enumerate(rb.masks):
                for j in range(k):
                    if mask >> j & 1:
                        serves[j].extend((~loops[a], single[a]))
            self.loops.append(loops)
            self.single.append(single)
            self.arcs.append(arcs)
            self.t.append(t)
        for j, lits in enumerate(serves):
            if not lits:
                raise NoPlan(f"no robot can reach a cell of conjunct {j}")
            m.add_bool_or(lits)
        # robots alike are interchangeable: order their walk lengths
        self.groups: dict[tuple[object, ...], list[int]] = {}
        for i, rb in enumerate(rbs):
            self.groups.setdefault(rb.signature, []).append(i)
        for same in self.groups.values():
            for u, v in zip(same, same[1:], strict=False):
                m.add(self.t[u] >= self.t[v])
        if paid:
            self.longest = m.new_int_var(0, max(tops, default=0), "longest")
            for t in self.t:
                m.add(self.longest >= t)
            m.minimize(self.longest)
        else:
            self.objective = sum(int(rb.mu) * t for rb, t in zip(rbs, self.t, strict=True))
            m.minimize(self.objective)

    def at_least(self, bound: float) -> None:
        """Add ``suffix cost >= bound`` (a proven bound: no plan is lost)."""
        if self.paid:
            # cost M * max(1, longest) >= bound: longest >= ceil(bound / M) once that is >= 2
            need = math.ceil(bound / sum(int(rb.mu) for rb in self.rbs) - 1e-9)
            if need >= 2:
                self.m.add(self.longest >= need)
        elif bound > 0:
            self.m.add(self.objective >= math.ceil(bound - 1e-9))

    def hint(self, walks: Sequence[Sequence[int]]) -> None:
        """Hint the walks (one per robot), permuted so that robots alike keep the order."""
        clean = [_clean(w, len(rb.keys)) for rb, w in zip(self.rbs, walks, strict=True)]
        lens = [_walk_len(rb, w) for rb, w in zip(self.rbs, clean, strict=True)]
        for same in self.groups.values():
            order = sorted(same, key=lambda i: -lens[i])
            for dst, src in zip(same, [clean[i] for i in order], strict=True):
                clean[dst] = src
        m = self.m
        for i, w in enumerate(clean):
            on = set(w) if len(w) >= 2 else set()
            nxt = {w[p]: w[(p + 1) % len(w)] for p in range(len(w))} if len(w) >= 2 else {}
            for a, v in enumerate(self.loops[i]):
                m.add_hint(v, a not in on)
            for a, v in enumerate(self.single[i]):
                m.add_hint(v, len(w) == 1 and w[0] == a)
            for (a, b), x in self.arcs[i].items():
                m.add_hint(x, nxt.get(a) == b)
            m.add_hint(self.t[i], _walk_len(self.rbs[i], w))
        if self.paid:
            m.add_hint(self.longest, max((_walk_len(rb, w) for rb, w in
                                          zip(self.rbs, clean, strict=True)), default=0))

    def walks(self, solver: cp_model.CpSolver) -> list[list[int]]:
        """Return each robot's key walk in the solver's solution."""
        out: list[list[int]] = []
        for i in range(len(self.rbs)):
            one = [a for a, v in enumerate(self.single[i]) if solver.boolean_value(v)]
            if one:
                out.append(one[:1])
                continue
            nxt = {a: b for (a, b), x in self.arcs[i].items() if solver.boolean_value(x)}
            if not nxt:
                out.append([])
                continue
            first = min(nxt)
            w = [first]
            while nxt[w[-1]] != first:
                w.append(nxt[w[-1]])
                if len(w) > len(nxt):
                    raise NotApplicable("internal: the solver's circuit is not one cycle")
            out.append(w)
        return out


def solve_cover(rbs: Sequence[GfRobot], k: int, paid: bool, *, time_limit_s: float,
                seed: int = 0, hint: Sequence[Sequence[int]] | None = None,
                known_bound: float = 0.0) -> CoverSolution:
    """Return the best key walks CP-SAT finds within ``time_limit_s``, and its proven bound.

    ``rbs`` are the robots over the ``k`` conjuncts (as in :mod:`.bounded`),
    ``paid`` whether every stay costs the move cost (else every stay is
    free), ``seed`` CP-SAT's ``random_seed`` and ``hint`` per-robot key
    walks to start from. ``known_bound`` is a suffix-cost lower bound the
    caller has *proven* (the exact optimum of a sub-problem): it is added
    as a constraint on the objective, so that the solver can stop when a
    plan meets it, and the bound returned is at least it. Raise
    :class:`~ltlreact.errors.NoPlan` when some conjunct has no key cell,
    :class:`~ltlreact.errors.NotApplicable` on an internal inconsistency
    (the model found infeasible) and ``ValueError`` on a non-positive
    time limit.
    """
    if not time_limit_s > 0:
        raise ValueError(f"time_limit_s must be positive, not {time_limit_s!r}")
    t0 = time.monotonic()
    arcs = sum(len(rb.keys) ** 2 for rb in rbs)
    if arcs * BUILD_S_PER_ARC > time_limit_s / 2:
        return CoverSolution(walks=(), lens=(), cost=None, suffix_lower_bound=float(known_bound),
                             status="TOO_LARGE", wall_s=time.monotonic() - t0)
    model = _Model(rbs, k, paid)
    model.at_least(known_bound)
    if hint is not None:
        model.hint(hint)
    solver = cp_model.CpSolver()
    prm = solver.parameters
    prm.num_workers = 1
    prm.interleave_search = True
    prm.random_seed = int(seed)
    # presolve's probing alone takes 0.4 s on two robots with 60 key cells (7,000 arc
    # literals), the whole budget of a re-plan: the search needs the time more
    prm.cp_model_probing_level = 0
    # the model takes time to build: the limit is from the call, not from the solve
    prm.max_time_in_seconds = max(0.01, time_limit_s - (time.monotonic() - t0))
    code = solver.solve(model.m)
    status = solver.status_name(code)
    if status in ("INFEASIBLE", "MODEL_INVALID"):
        raise NotApplicable(f"internal: the covering model is {status.lower()}")
    lb = max(_suffix_bound(rbs, paid, solver.best_objective_bound), float(known_bound))
    if status not in ("OPTIMAL", "FEASIBLE"):
        return CoverSolution(walks=(), lens=(), cost=None, suffix_lower_bound=lb,
                             status="UNKNOWN", wall_s=time.monotonic() - t0)
    walks = model.walks(solver)
    lens = [_walk_len(rb, w) for rb, w in zip(rbs, walks, strict=True)]
    cost = suffix_cost(rbs, lens, paid)
    return CoverSolution(walks=tuple(tuple(w) for w in walks), lens=tuple(lens), cost=cost,
                         suffix_lower_bound=lb, status=status,
                         wall_s=time.monotonic() - t0)
