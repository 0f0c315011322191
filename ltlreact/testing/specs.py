"""Hypothesis strategies for random specs in the fragment over random small workspaces.

A random spec (docs/spec-format.md) is a small grid with random obstacles,
one to three robots (4- or 8-connected, some paying to stay), propositions on
free cells of the robots' connected area, Boolean sensors, and queries
``G(psi -> F(phi W !psi))`` whose ``psi`` is a Boolean formula over the sensors
and whose ``phi`` comes from a grammar with ``F G X U W`` and the Boolean
connectives over the propositions (:func:`ltl_formulas`). Drawn specs go
through the real checker (:func:`ltlreact.spec.check_text`); a spec
the checker refuses (e.g. an unsatisfiable ``phi``) is rejected with
``assume``. Everything shrinks towards smaller grids, fewer robots,
propositions and queries, and shorter formulas.

>>> from hypothesis import find
>>> find(ltl_formulas(("a", "b")), lambda f: "U" in f)
'(a U a)'
"""

from __future__ import annotations

from typing import Any

import yaml
from hypothesis import assume
from hypothesis import strategies as st

__all__ = ["ltl_formulas", "bool_formulas", "spec_texts", "random_specs"]


def ltl_formulas(atoms: tuple[str, ...], *, max_leaves: int = 6) -> st.SearchStrategy[str]:
    """Return LTL formulas over ``atoms`` with ``F G X U W & | !`` (Spot's syntax)."""
    leaf = st.sampled_from(atoms)

    def extend(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        return st.one_of(
            st.builds(lambda a: f"F({a})", inner), st.builds(lambda a: f"G({a})", inner),
            st.builds(lambda a: f"X({a})", inner), st.builds(lambda a: f"!({a})", inner),
            st.builds(lambda a, b: f"({a} U {b})", inner, inner),
            st.builds(lambda a, b: f"({a} W {b})", inner, inner),
            st.builds(lambda a, b: f"({a} & {b})", inner, inner),
            st.builds(lambda a, b: f"({a} | {b})", inner, inner))
    return st.recursive(leaf, extend, max_leaves=max_leaves)


def bool_formulas(atoms: tuple[str, ...], *, max_leaves: int = 3) -> st.SearchStrategy[str]:
    """Return Boolean formulas over ``atoms`` (``& | !``)."""
    leaf = st.sampled_from(atoms)

    def extend(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        return st.one_of(st.builds(lambda a: f"!{a}", inner),
                         st.builds(lambda a, b: f"({a} & {b})", inner, inner),
                         st.builds(lambda a, b: f"({a} | {b})", inner, inner))
    return st.recursive(leaf, extend, max_leaves=max_leaves)


def _component(free: set[tuple[int, int]], start: tuple[int, int]) -> list[tuple[int, int]]:
    seen, todo = {start}, [start]
    while todo:
        x, y = todo.pop()
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n in free and n not in seen:
                seen.add(n)
                todo.append(n)
    return sorted(seen)


@st.composite
def spec_texts(draw: Any, *, max_size: int = 5, max_robots: int = 3, max_props: int = 4,
               max_sensors: int = 2, max_queries: int = 3, max_leaves: int = 5) -> str:
    """Return the YAML text of a random spec in the fragment (not yet checked)."""
    w = draw(st.integers(2, max_size))
    h = draw(st.integers(2, max_size))
    cells = [(x, y) for x in range(w) for y in range(h)]
    obstacles = set(draw(st.lists(st.sampled_from(cells), max_size=(w * h) // 3, unique=True)))
    free = set(cells) - obstacles
    assume(free)
    area = _component(free, min(free))
    assume(len(area) >= 2)
    n_robots = draw(st.integers(1, max_robots))
    starts = draw(st.lists(st.sampled_from(area), min_size=n_robots, max_size=n_robots,
                           unique=True))
    assume(len(starts) == n_robots)
    robots = {f"r{i + 1}": {"start": list(c), "motion": draw(st.sampled_from([4, 8])),
                            "stay_cost": draw(st.integers(0, 1))}
              for i, c in enumerate(starts)}
    names = list(robots)
    n_props = draw(st.integers(1, max_props))
    props = {}
    for i in range(n_props):
        pc = draw(st.lists(st.sampled_from(area), min_size=1, max_size=2, unique=True))
        who = draw(st.lists(st.sampled_from(names), min_size=1, max_size=len(names),
                            unique=True))
        props[f"p{i + 1}"] = {"cells": [list(c) for c in pc], "robots": sorted(who)}
    n_sensors = draw(st.integers(1, max_sensors))
    sensors = {f"s{i + 1}": draw(st.booleans()) for i in range(n_sensors)}
    queries = []
    for i in range(draw(st.integers(1, max_queries))):
        queries.append({"name": f"q{i + 1}",
                        "when": draw(bool_formulas(tuple(sensors))),
                        "then": draw(ltl_formulas(tuple(props), max_leaves=max_leaves))})
    data = {"version": 1, "name": "random",
            "workspace": {"grid": {"size": [w, h],
                                   "obstacles": [list(c) for c in sorted(obstacles)]}},
            "robots": robots, "propositions": props, "sensors": sensors, "queries": queries}
    return yaml.safe_dump(data, sort_keys=False)


@st.composite
def random_specs(draw: Any, **kwargs: Any) -> Any:
    """Return a checked :class:`~ltlreact.spec.model.Spec` drawn by :func:`spec_texts`."""
    from ltlreact.spec import check_text
    text = draw(spec_texts(**kwargs))
    spec, errors, _ = check_text(text, file="<random spec>")
    assume(spec is not None and not errors)
    return spec
