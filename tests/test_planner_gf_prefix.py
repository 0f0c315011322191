"""gf-cover's proven prefix against a brute-force lasso-level optimum.

The exact engine minimises the prefix over *product* entries into an optimal
cycle, which can exceed the best lasso (docs/planning.md), so it cannot
confirm a prefix that gf-cover claims optimal. This reference can: for a
conjunction of ``GF`` over disjunctions, a lasso ``prefix . cycle^omega``
satisfies the formula iff the joint states of its cycle cover every
conjunct, so the optimum is the lexicographic least ``(cyc(v), d0(v))`` over
joint states ``v``, where ``d0(v)`` is the cheapest joint path from the start
to ``v`` and ``cyc(v)`` the cheapest joint cycle through ``v`` covering every
conjunct (Dijkstra over joint state x covered conjuncts). Nothing here uses
the planner's code.
"""

from __future__ import annotations

import heapq
import itertools
import random

import pytest

from ltlreact.planner import fast
from ltlreact.planner.cache import PlannerCache
from ltlreact.planner.validate import validate
from ltlreact.ts import RobotTS

CACHE = PlannerCache()


def _grid(w: int, h: int, obs: set[tuple[int, int]], diag: bool) -> dict:
    cells = {(x, y) for x in range(w) for y in range(h)} - obs
    steps = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if diag:
        steps += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in steps
                if (c[0] + dx, c[1] + dy) in cells] for c in sorted(cells)}


def _connected(mv: dict) -> bool:
    start = next(iter(mv))
    seen = {start}
    todo = [start]
    while todo:
        u = todo.pop()
        for v, _ in mv[u]:
            if v not in seen:
                seen.add(v)
                todo.append(v)
    return len(seen) == len(mv)


def _instance(seed: int, paid: bool = False, tsp: bool = False
              ) -> tuple[list[RobotTS], list[frozenset[str]]] | None:
    """A random instance.

    ``paid``: several robots paying for stays (where slack matters); ``tsp``:
    one robot and one distinct cell per conjunct (gf-cover's tour method).
    """
    rng = random.Random(seed)
    if tsp:
        return _tsp_instance(rng)
    n_robots = rng.choice([2, 2, 3]) if paid else rng.choice([1, 2, 2, 3])
    side = {1: (2, 6), 2: (2, 4), 3: (2, 3)}[n_robots]
    w, h = rng.randint(*side), rng.randint(*side)
    mv = _grid(w, h, {(rng.randrange(w), rng.randrange(h)) for _ in range(rng.randint(0, 2))},
               diag=rng.random() < 0.3)
    if len(mv) < 2 or not _connected(mv):
        return None
    cells = list(mv)
    stay = 1 if paid else rng.choice([0, 1])
    k = rng.randint(2, 5) if paid else rng.randint(1, 4)
    aps = [f"p{j}" for j in range(k)]
    robots = []
    for i in range(n_robots):
        labels: dict = {}
        for p in aps:
            if rng.random() < 0.85:
                for _ in range(rng.randint(1, 2)):
                    labels.setdefault(rng.choice(cells), set()).add(p)
        robots.append(RobotTS.build(f"r{i}", mv, start=rng.choice(cells), stay_cost=stay,
                                    labels=labels, propositions=aps))
    conj = []
    for p in aps:
        other = rng.choice(aps)
        conj.append(frozenset({p, other}) if rng.random() < 0.3 else frozenset({p}))
    return robots, conj


def _tsp_instance(rng: random.Random) -> tuple[list[RobotTS], list[frozenset[str]]] | None:
    w, h = rng.randint(2, 6), rng.randint(2, 6)
    mv = _grid(w, h, {(rng.randrange(w), rng.randrange(h)) for _ in range(rng.randint(0, 3))},
               diag=rng.random() < 0.3)
    if len(mv) < 3 or not _connected(mv):
        return None
    k = rng.randint(2, min(6, len(mv)))
    spots = rng.sample(list(mv), k)
    labels = {c: {f"p{j}"} for j, c in enumerate(spots)}
    robot = RobotTS.build("r0", mv, start=rng.choice(list(mv)), stay_cost=rng.choice([0, 1]),
                          labels=labels)
    return [robot], [frozenset({f"p{j}"}) for j in range(k)]


def _mask(robots: list[RobotTS], joint: tuple, conj: list[frozenset[str]]) -> int:
    lab: set[str] = set()
    for r, c in zip(robots, joint, strict=True):
        lab |= r.label(c)
    return sum(1 << j for j, d in enumerate(conj) if lab & d)


def _succ(robots: list[RobotTS], joint: tuple) -> list[tuple[tuple, int]]:
    out = []
    for combo in itertools.product(*(r.successors(c) for r, c in zip(robots, joint,
                                                                       strict=True))):
        out.append((tuple(v for v, _ in combo), sum(c for _, c in combo)))
    return out


def _d0(robots: list[RobotTS]) -> dict[tuple, int]:
    s0 = tuple(r.start for r in robots)
    dist = {s0: 0}
    pq = [(0, s0)]
    while pq:
        d, u = heapq.heappop(pq)
        if d > dist[u]:
            continue
        for v, c in _succ(robots, u):
            if d + c < dist.get(v, 1 << 60):
                dist[v] = d + c
                heapq.heappush(pq, (d + c, v))
    return dist


def _cycle(robots: list[RobotTS], v: tuple, conj: list[frozenset[str]], bound: int) -> int:
    """Cheapest joint cycle through ``v`` covering every conjunct, or > bound."""
    full = (1 << len(conj)) - 1
    s = (v, _mask(robots, v, conj))
    dist = {s: 0}
    pq = [(0, s)]
    best = bound + 1
    while pq:
        d, (u, m) = heapq.heappop(pq)
        if d > dist[(u, m)] or d >= best:
            continue
        for w, c in _succ(robots, u):
            nd = d + c
            if nd > bound:
                continue
            nm = m | _mask(robots, w, conj)
            if w == v and nm == full:
                best = min(best, nd)
                continue
            if nd < dist.get((w, nm), 1 << 60):
                dist[(w, nm)] = nd
                heapq.heappush(pq, (nd, (w, nm)))
    return best


@pytest.mark.parametrize("kind", ["any", "paid", "tsp"])
@pytest.mark.parametrize("seed", [*range(25), *(pytest.param(s, marks=pytest.mark.slow)
                                               for s in range(25, 150))])
def test_proven_prefix_is_the_lasso_optimum(seed: int, kind: str) -> None:
    got = _instance(seed, paid=kind == "paid", tsp=kind == "tsp")
    if got is None:
        pytest.skip("degenerate grid")
    robots, conj = got
    formula = " & ".join("GF(" + " | ".join(sorted(d)) + ")" for d in conj)
    if any(not any(r.label(c) & d for r in robots for c in r.nodes) for d in conj):
        pytest.skip("a conjunct no robot can serve")
    p = fast.solve(robots, CACHE.translate(formula), methods=("gf-cover",))
    assert validate(p, robots, formula).ok
    d0 = _d0(robots)
    # the suffix: no joint state has a covering cycle cheaper than the plan's
    for v in d0:
        assert _cycle(robots, v, conj, p.cost_suffix - 1) >= p.cost_suffix
    # the prefix: no state reached more cheaply than the plan's prefix starts such a cycle
    cheaper = [v for v, d in d0.items() if d < p.cost_prefix]
    for v in cheaper:
        assert _cycle(robots, v, conj, p.cost_suffix) > p.cost_suffix, (v, d0[v])
    assert p.optimal, p.stats


@pytest.mark.parametrize("seed", [*range(10), *(pytest.param(s, marks=pytest.mark.slow)
                                               for s in range(10, 80))])
def test_replans_from_other_starts_stay_optimal(seed: int) -> None:
    """Re-plans of one robot reuse its tour tables (only the entry depends on the start)."""
    got = _instance(seed, tsp=True)
    if got is None:
        pytest.skip("degenerate grid")
    (robot,), conj = got
    formula = " & ".join("GF(" + " | ".join(sorted(d)) + ")" for d in conj)
    buchi = CACHE.translate(formula)
    rng = random.Random(seed)
    starts = [robot.start, *rng.sample(list(robot.moves), min(4, len(robot.moves)))]
    for start in starts:
        r = robot.with_start(start)
        p = fast.solve([r], buchi, methods=("gf-cover",))
        assert p.optimal and validate(p, [r], formula).ok
        for v, d in _d0([r]).items():
            best = _cycle([r], v, conj, p.cost_suffix)
            assert best >= p.cost_suffix
            if d < p.cost_prefix:
                assert best > p.cost_suffix, (start, v, d)


@pytest.mark.parametrize("kind", ["any", "paid", "tsp"])
@pytest.mark.parametrize("seed", range(8))
def test_plans_do_not_depend_on_kept_tables(seed: int, kind: str) -> None:
    """The same question gives the same lasso whatever earlier calls left in the cache."""
    got = _instance(seed, paid=kind == "paid", tsp=kind == "tsp")
    if got is None:
        pytest.skip("degenerate grid")
    robots, conj = got
    if any(not any(r.label(c) & d for r in robots for c in r.nodes) for d in conj):
        pytest.skip("a conjunct no robot can serve")
    buchi = CACHE.translate(" & ".join("GF(" + " | ".join(sorted(d)) + ")" for d in conj))
    cache = PlannerCache()
    first = fast.solve(robots, buchi, methods=("gf-cover",), cache=cache)
    other = [r.with_start(list(r.moves)[-1]) for r in robots]
    fast.solve(other, buchi, methods=("gf-cover",), cache=cache)  # leaves tables for other starts
    again = fast.solve(robots, buchi, methods=("gf-cover",), cache=cache)
    assert (dict(again.prefix), dict(again.suffix)) == (dict(first.prefix), dict(first.suffix))
