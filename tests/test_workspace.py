"""Transition systems and labels from specs (Sec. II-A2)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from spec_helpers import BASE, check_text_file

from ltlreact.spec import Spec, load_spec
from ltlreact.spec.geometry import free_cells, obstacles
from ltlreact.workspace import Labeling, labels_at, proposition_cells, transition_systems


@pytest.fixture(scope="module")
def surveillance() -> Spec:
    return load_spec("examples/surveillance/spec.yaml")


def test_surveillance_transition_systems(surveillance: Spec) -> None:
    ts = transition_systems(surveillance)
    assert list(ts) == ["r1", "r2", "r3"]
    blocked = obstacles(surveillance.workspace)
    assert len(blocked) == 25 and (1, 9) in blocked
    for t in ts.values():
        assert set(t.nodes) == set(free_cells(surveillance.workspace))
        assert not blocked & set(t.nodes)
    r1, r3 = ts["r1"], ts["r3"]
    assert r1.start == (4, 0) and ts["r2"].start == (6, 0) and r3.start == (5, 3)
    assert r1.successors((4, 0))[0] == ((4, 0), 0)
    assert r3.successors((5, 3))[0] == ((5, 3), 1)
    # 4-neighbour: (0, 0) -> (1, 0), (0, 1); 8-neighbour adds (1, 1)
    assert {n for n, _ in r1.successors((0, 0))} == {(0, 0), (1, 0), (0, 1)}
    assert {n for n, _ in r3.successors((0, 0))} == {(0, 0), (1, 0), (0, 1), (1, 1)}
    assert all(c == 1 for _, c in r1.successors((0, 0))[1:])
    assert r1.propositions == {"p1", "p2", "p3", "p4", "p8", "follow"}
    assert r3.propositions == {"p5", "p6", "p7", "p10"}
    assert r1.label((4, 0)) == {"p8"} and r2_label(ts) == frozenset()


def r2_label(ts: dict) -> frozenset[str]:
    return ts["r2"].label((4, 0))  # r2 does not own p8


def test_follow_cells_move_with_the_sensor(surveillance: Spec) -> None:
    assert proposition_cells(surveillance)["follow"] == frozenset()
    cells = proposition_cells(surveillance, {"intrusion": (5, 7)})["follow"]
    assert cells == {(4, 7), (6, 7), (5, 8)}  # (5, 6) is an obstacle
    ts = transition_systems(surveillance, {"intrusion": [5, 7]})
    assert ts["r1"].label((4, 7)) == {"follow"} and ts["r3"].label((4, 7)) == frozenset()
    assert proposition_cells(surveillance, {"intrusion": None})["follow"] == frozenset()
    with pytest.raises(KeyError):
        proposition_cells(surveillance, {"nosuch": (1, 1)})


def test_labels_at_joint_state(surveillance: Spec) -> None:
    starts = {"r1": (4, 0), "r2": (6, 0), "r3": (5, 3)}
    assert labels_at(surveillance, starts) == {"p8", "p9", "p10"}
    # r3 over p1's cell does not make p1 true (p1 belongs to r1, r2)
    assert labels_at(surveillance, {"r3": (3, 9)}) == frozenset()
    assert labels_at(surveillance, {"r2": (3, 9), "r1": (0, 10)},
                     {"intrusion": (0, 9)}) == {"p1", "follow"}
    lab = Labeling.of(surveillance)
    with pytest.raises(KeyError):
        lab({"r9": (0, 0)})


def test_graph_workspace_and_costs(tmp_path: Path) -> None:
    text = """\
workspace:
  graph:
    nodes: [dock, a, b]
    edges: [[dock, a, 2], [a, b, 3]]
robots:
  r1: {start: a, move_cost: 2}
  r2: {start: d0, stay_cost: 1}
propositions:
  d0: {cells: [dock], robots: [r2]}
  pb: {cells: [b], robots: [r1, r2]}
sensors: {s: true}
queries:
  - {name: q1, when: s, then: "GF pb & GF d0"}
"""
    r = check_text_file(tmp_path, text)
    assert r.valid, [str(e) for e in r.errors]
    assert r.spec is not None
    ts = transition_systems(r.spec)
    assert ts["r1"].successors("a") == (("a", 0), ("dock", 4), ("b", 6))
    assert ts["r2"].start == "dock" and ts["r2"].label("dock") == {"d0"}


def test_3d_grid_motions(tmp_path: Path) -> None:
    text = BASE.replace("size: [5, 4]", "size: [5, 4, 3]").replace(
        "obstacles: [[2, 2]]", "obstacles: [[2, 2, 0]]").replace(
        "[0, 0], motion: 4", "[0, 0, 0], motion: 4").replace("motion: 8", "motion: 26")
    for c in ("[4, 3]", "[0, 3]", "[4, 0]"):
        text = text.replace(f"[{c}]", f"[{c[:-1]}, 0]]")
    r = check_text_file(tmp_path, text)
    assert r.valid, [str(e) for e in r.errors]
    assert r.spec is not None
    ts = transition_systems(r.spec)
    # motion 4 in 3-D stays in its z plane; 26 moves in 3-D
    assert {n for n, _ in ts["r1"].successors((0, 0, 0))} == {(0, 0, 0), (1, 0, 0), (0, 1, 0)}
    assert len(ts["r2"].successors((1, 1, 1))) == 26  # 27 - the obstacle (2, 2, 0)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 6), st.integers(1, 6), st.sets(st.tuples(st.integers(0, 5),
                                                              st.integers(0, 5)), max_size=14),
       st.sampled_from([4, 8]))
def test_grid_reachability_and_shared_moves_match_a_plain_search(
        w: int, h: int, blocked: set[tuple[int, int]], motion: int) -> None:
    from collections import deque

    from ltlreact.spec.geometry import neighbours, reachable
    from ltlreact.spec.model import Workspace, from_data

    inside = sorted(c for c in blocked if c[0] < w and c[1] < h)
    ws = from_data(Workspace, {"grid": {"size": [w, h], "obstacles": [list(c) for c in inside]}})
    for start in free_cells(ws):
        seen, todo = {start}, deque([start])
        while todo:
            for n in neighbours(ws, todo.popleft(), motion):
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
        assert reachable(ws, start, motion) == seen   # the component, found once per motion
    free = free_cells(ws)
    if len(free) < 2:
        return
    spec = load_spec_text(ws, free, motion)
    ts = transition_systems(spec)
    assert ts["a"].moves is ts["b"].moves             # equal moves are shared ...
    for r in ("a", "b"):                               # ... and are each robot's own moves
        for c in free:
            assert {n for n, _ in ts[r].moves[c]} == set(neighbours(ws, c, motion))
    assert (ts["a"].start, ts["b"].start) == (free[0], free[-1])
    assert ts["b"].label(free[-1]) == {"p"} and ts["a"].label(free[-1]) == frozenset()


def load_spec_text(ws: Any, free: tuple[Any, ...], motion: int) -> Spec:
    """Return a two-robot spec on ``ws`` whose robots share motion and costs."""
    from ltlreact.spec.load import validate_text

    size = list(ws.grid.size)
    obst = [list(c) for c in sorted(obstacles(ws))]
    a, b = list(free[0]), list(free[-1])
    text = (f"workspace: {{grid: {{size: {size}, obstacles: {obst}}}}}\n"
            f"robots: {{a: {{start: {a}, motion: {motion}}}, "
            f"b: {{start: {b}, motion: {motion}}}}}\n"
            f"propositions: {{p: {{cells: [{b}], robots: [b]}}}}\n"
            "sensors: {s: true}\nqueries: [{name: q, when: s, then: F p}]\n")
    got = validate_text(text, file="generated.yaml")
    assert got.spec is not None, [str(e) for e in got.errors]
    return got.spec
