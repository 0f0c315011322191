"""``graphs.components`` against brute force: the strong components, in Tarjan's order."""

from __future__ import annotations

import random

import pytest

from ltlreact.planner.graphs import components


def _reach(succ: list[list[tuple[int, int]]], s: int) -> set[int]:
    seen, todo = {s}, [s]
    while todo:
        for v, _ in succ[todo.pop()]:
            if v not in seen:
                seen.add(v)
                todo.append(v)
    return seen


@pytest.mark.parametrize("seed", range(60))
def test_components_are_the_mutually_reachable_sets_in_reverse_topological_order(
        seed: int) -> None:
    rng = random.Random(seed)
    n = rng.randint(1, 40)
    succ = [[(rng.randrange(n), 1) for _ in range(rng.randint(0, 3))] for _ in range(n)]
    comp = components(succ)
    reach = [_reach(succ, u) for u in range(n)]
    for u in range(n):
        for v in range(n):
            assert (comp[u] == comp[v]) == (v in reach[u] and u in reach[v])
    # Tarjan emits a component after every component it reaches: edges never go up
    assert all(comp[u] >= comp[v] for u in range(n) for v, _ in succ[u])
    assert sorted(set(comp)) == list(range(len(set(comp))))
