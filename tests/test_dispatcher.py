"""The dispatcher: collision-free execution of plans, layers, group synchrony, deadlocks."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ltlreact.dispatcher import Dispatcher
from ltlreact.ts import RobotTS


def grid(w: int, h: int) -> dict:
    cells = [(x, y) for x in range(w) for y in range(h)]
    return {c: [((c[0] + dx, c[1] + dy), 1) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if (c[0] + dx, c[1] + dy) in cells] for c in cells}


def robot(name: str, start: tuple[int, int], layer: str = "ground", w: int = 4, h: int = 1
          ) -> RobotTS:
    return RobotTS.build(name, grid(w, h), start=start, stay_cost=0, labels={}, layer=layer)


def test_swap_between_groups_is_refused() -> None:
    d = Dispatcher({"a": robot("a", (0, 0)), "b": robot("b", (1, 0))},
                   {"g1": ("a",), "g2": ("b",)})
    d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
    d.load("g2", ("b",), (), (((1, 0),), ((0, 0),)))
    before = dict(d.cells)
    after = d.step()
    assert not (after["a"] == before["b"] and after["b"] == before["a"])


def test_robots_of_different_layers_share_cells() -> None:
    d = Dispatcher({"a": robot("a", (0, 0)), "u": robot("u", (2, 0), layer="air")},
                   {"g1": ("a",), "g2": ("u",)})
    d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
    d.load("g2", ("u",), (), (((2, 0),), ((1, 0),)))
    after = d.step()
    assert after == {"a": (1, 0), "u": (1, 0)}


def test_robot_waits_for_a_robot_that_holds_in_a_corridor() -> None:
    # g1 = {a, b}: a is blocked by c (holding for a plan, never pushed) in a corridor
    d = Dispatcher({"a": robot("a", (0, 0), w=5), "b": robot("b", (4, 0), w=5),
                    "c": robot("c", (2, 0), w=5)}, {"g2": ("c",), "g1": ("a", "b")})
    d.hold("g2")  # c holds position (waiting for a plan): it never steps aside
    d.load("g1", ("a", "b"), (), (((0, 0), (4, 0)), ((1, 0), (3, 0)), ((2, 0), (3, 0))))
    assert d.step() == {"a": (1, 0), "b": (3, 0), "c": (2, 0)}
    assert d.step() == {"a": (1, 0), "b": (3, 0), "c": (2, 0)}
    assert d.position("g1") == (1, 0)


def test_swap_within_a_group_is_resolved_by_stepping_aside() -> None:
    # the planner allows a swap (2,1) <-> (3,1) in one joint step; in a 2-row strip one
    # robot steps into the other row and the group reaches the joint state
    d = Dispatcher({"a": robot("a", (2, 1), w=6, h=2), "b": robot("b", (3, 1), w=6, h=2)},
                   {"g": ("a", "b")})
    d.load("g", ("a", "b"), (), (((2, 1), (3, 1)), ((3, 1), (2, 1))))
    seen = [dict(d.cells)]
    for _ in range(4):
        seen.append(d.step())
        if d.position("g") != (0, 0):
            break
    assert d.position("g") == (1, 0), seen
    visited = {r: [s[r] for s in seen] for r in ("a", "b")}
    assert (3, 1) in visited["a"] and (2, 1) in visited["b"]
    assert not [x for x in d.log if x["type"] == "deadlock"]


def test_a_joint_state_with_a_shared_cell_is_visited_robot_by_robot() -> None:
    # both robots of one group planned onto (1, 0) at once: each visits it in turn
    d = Dispatcher({"a": robot("a", (0, 0), w=3, h=2), "b": robot("b", (2, 0), w=3, h=2)},
                   {"g": ("a", "b")})
    d.load("g", ("a", "b"), (((0, 0), (2, 0)),), (((1, 0), (1, 0)), ((0, 0), (2, 0))))
    at = {"a": [], "b": []}
    for t in range(12):
        cells = d.step()
        for r in at:
            if cells[r] == (1, 0):
                at[r].append(t)
        assert cells["a"] != cells["b"]
    assert at["a"] and at["b"]
    assert d.position("g")[1] >= 1          # the suffix loop was completed at least once


def test_crossing_robots_of_two_groups_both_get_through() -> None:
    a = robot("a", (0, 1), w=3, h=3)
    b = robot("b", (1, 0), w=3, h=3)
    d = Dispatcher({"a": a, "b": b}, {"g1": ("a",), "g2": ("b",)})
    d.load("g1", ("a",), (((0, 1),), ((1, 1),)), (((2, 1),),))
    d.load("g2", ("b",), (((1, 0),), ((1, 1),)), (((1, 2),),))
    been: dict[str, list] = {"a": [], "b": []}
    for _ in range(8):
        cells = d.step()
        assert cells["a"] != cells["b"]
        for r in been:
            been[r].append(cells[r])
    assert d.cells == {"a": (2, 1), "b": (1, 2)}
    assert (1, 1) in been["a"] and (1, 1) in been["b"]     # both waypoints visited


def test_idle_robot_steps_aside() -> None:
    d = Dispatcher({"a": robot("a", (0, 0), w=3, h=2), "c": robot("c", (1, 0), w=3, h=2)},
                   {"g1": ("a",), "g2": ("c",)})
    d.hold("g2", idle=True)
    d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
    after = d.step()
    assert after["a"] == (1, 0) and after["c"] != (1, 0)
    assert any(rec["type"] == "sidestep" for rec in d.log)


def test_swap_in_a_corridor_is_a_logged_deadlock() -> None:
    # a one-cell corridor leaves no room to pass: detected and logged, never silent
    d = Dispatcher({"a": robot("a", (0, 0), w=2), "b": robot("b", (1, 0), w=2)},
                   {"g": ("a", "b")}, deadlock_after=4)
    d.load("g", ("a", "b"), (), (((0, 0), (1, 0)), ((1, 0), (0, 0))))
    for _ in range(12):
        before = dict(d.cells)
        after = d.step()
        assert not (after["a"] == before["b"] and after["b"] == before["a"])
        assert after["a"] != after["b"]
    dead = [rec for rec in d.log if rec["type"] == "deadlock"]
    assert len(dead) == 1 and dead[0]["group"] == "g"


def test_deadlock_is_detected_and_logged() -> None:
    d = Dispatcher({"a": robot("a", (0, 0)), "c": robot("c", (1, 0))},
                   {"g1": ("a",), "g2": ("c",)}, deadlock_after=3)
    d.hold("g2")  # holds (planning), not idle: cannot step aside
    d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
    for _ in range(5):
        d.step()
    dead = [rec for rec in d.log if rec["type"] == "deadlock"]
    assert len(dead) == 1 and dead[0]["group"] == "g1" and dead[0]["blocked_by"] == ["c"]


def test_free_at_the_end_of_each_suffix_loop() -> None:
    d = Dispatcher({"a": robot("a", (0, 0))}, {"g1": ("a",)})
    d.load("g1", ("a",), (((0, 0),),), (((1, 0),), ((2, 0),)))
    frees = []
    for _ in range(6):
        frees.append(d.free("g1"))
        d.step()
    # at (0,0) prefix; (1,0); (2,0) loop end; (1,0); (2,0) loop end; (1,0)
    assert frees == [False, False, True, False, True, False]


@given(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 2)), min_size=6, max_size=6,
                unique=True),
       st.lists(st.lists(st.sampled_from(((1, 0), (-1, 0), (0, 1), (0, -1), (0, 0))),
                         min_size=1, max_size=6), min_size=3, max_size=3),
       st.booleans())
def test_random_plans_never_collide(starts, moves, shared_group) -> None:
    names = ["a", "b", "c"]
    robots = {n: robot(n, s, w=4, h=3) for n, s in zip(names, starts[:3], strict=True)}
    groups = {"g": tuple(names)} if shared_group else {n: (n,) for n in names}
    d = Dispatcher(robots, groups)
    paths = {}
    for n, ms in zip(names, moves, strict=True):
        path = [robots[n].start]
        for dx, dy in ms:
            nxt = (path[-1][0] + dx, path[-1][1] + dy)
            path.append(nxt if nxt in robots[n].moves else path[-1])
        paths[n] = path + path[-2:0:-1]  # back again: the loop closes with legal moves
    if shared_group:
        k = max(len(p) for p in paths.values())
        padded = {n: p + [p[0]] * (k - len(p)) for n, p in paths.items()}
        joint = [tuple(padded[n][i] for n in names) for i in range(k)]
        d.load("g", tuple(names), (), joint)
    else:
        for n in names:
            d.load(n, (n,), (), [(c,) for c in paths[n]])
    for _ in range(20):
        before = dict(d.cells)
        after = d.step()
        assert len(set(after.values())) == len(after), "vertex collision"
        for x in names:
            assert after[x] == before[x] or after[x] in dict(robots[x].moves[before[x]])
            for y in names:
                if x < y:
                    assert not (after[x] == before[y] and after[y] == before[x]
                                and after[x] != before[x]), "swap"


@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 3)), min_size=3, max_size=3,
                unique=True),
       st.lists(st.lists(st.sampled_from(((1, 0), (-1, 0), (0, 1), (0, -1), (0, 0))),
                         min_size=1, max_size=6), min_size=3, max_size=3))
def test_one_group_visits_its_waypoints_in_order_or_reports_a_deadlock(starts, moves) -> None:
    # plans that ignore collisions (shared cells, swaps) in an open 5x4 grid: each joint
    # state the group reaches was visited robot by robot since the previous one, and a
    # group that stops making progress is reported
    names = ["a", "b", "c"]
    robots = {n: robot(n, s, w=5, h=4) for n, s in zip(names, starts, strict=True)}
    paths = {}
    for n, ms in zip(names, moves, strict=True):
        path = [robots[n].start]
        for dx, dy in ms:
            nxt = (path[-1][0] + dx, path[-1][1] + dy)
            path.append(nxt if nxt in robots[n].moves else path[-1])
        paths[n] = path + path[-2:0:-1]
    k = max(len(p) for p in paths.values())
    padded = {n: p + [p[0]] * (k - len(p)) for n, p in paths.items()}
    joint = [tuple(padded[n][i] for n in names) for i in range(k)]
    d = Dispatcher(robots, {"g": tuple(names)}, deadlock_after=6)
    d.load("g", tuple(names), (), joint)
    visited: dict[str, set] = {n: set() for n in names}
    index = 0
    for _ in range(80):
        cells = d.step()
        assert len(set(cells.values())) == len(cells)
        for n in names:
            visited[n].add(cells[n])
        pos = d.position("g")
        assert pos is not None
        if pos[0] != index:
            assert pos[0] == (index + 1) % len(joint)
            index = pos[0]
            assert all(joint[index][i] in visited[n] for i, n in enumerate(names))
            visited = {n: set() for n in names}
    completed = d.position("g")[1] >= 1 or len(joint) == 1
    assert completed or any(rec["type"] == "deadlock" for rec in d.log)


# -- what no wait can repair is a bounded, logged fault, never a hang ---------------------


def _count_conflicts(monkeypatch, d: Dispatcher, per_step: int) -> list[int]:
    """Make ``d._conflict`` fail the test once called ``per_step`` times in one step."""
    calls = [0]
    conflict = d._conflict
    step = d.step

    def counted(want, order):
        calls[0] += 1
        if calls[0] > per_step:
            raise AssertionError(f"_conflict called {calls[0]} times in one step: unbounded")
        return conflict(want, order)

    def counted_step():
        calls[0] = 0
        return step()

    monkeypatch.setattr(d, "_conflict", counted)
    monkeypatch.setattr(d, "step", counted_step)
    return calls


def _faults(d: Dispatcher) -> list[dict]:
    return [x for x in d.log if x["type"] == "dispatcher-fault"]


@pytest.mark.parametrize("idle", [False, True])
@pytest.mark.timeout(60)  # the unbounded dispatcher hung here: fail, not hang
def test_robots_sharing_a_start_cell_step_in_bounded_time_and_log_a_fault(
        monkeypatch, idle: bool) -> None:
    # the checker rejects this spec; built directly, the dispatcher must not loop forever
    d = Dispatcher({"r1": robot("r1", (0, 0)), "r2": robot("r2", (0, 0))},
                   {"g1": ("r1",), "g2": ("r2",)})
    d.hold("g1", idle=idle)
    d.hold("g2", idle=idle)
    _count_conflicts(monkeypatch, d, per_step=2 * len(d.names) + 2)
    for _ in range(20):
        assert d.step() == {"r1": (0, 0), "r2": (0, 0)}   # they cannot be resolved: wait
    faults = _faults(d)
    assert len(faults) == 1, faults                         # one record per episode
    assert faults[0]["reason"] == "shared-cell" and faults[0]["robots"] == ["r1", "r2"]
    assert faults[0]["cell"] == (0, 0) and faults[0]["layer"] == "ground"
    assert d.stats["faults"] == 1


@pytest.mark.timeout(60)  # the unbounded dispatcher hung here: fail, not hang
def test_a_robot_leaves_a_shared_cell_and_no_one_moves_onto_it(monkeypatch) -> None:
    # r1 has a plan away from the shared cell; r3 wants to enter it and must wait
    d = Dispatcher({"r1": robot("r1", (1, 0)), "r2": robot("r2", (1, 0)),
                    "r3": robot("r3", (2, 0))}, {"g1": ("r1",), "g2": ("r2",), "g3": ("r3",)})
    d.hold("g2")
    d.load("g1", ("r1",), (), (((1, 0),), ((0, 0),)))
    d.load("g3", ("r3",), (), (((2, 0),), ((1, 0),)))
    _count_conflicts(monkeypatch, d, per_step=2 * len(d.names) + 2)
    first = d.step()
    assert first["r1"] == (0, 0) and first["r2"] == (1, 0) and first["r3"] == (2, 0)
    for _ in range(12):
        cells = d.step()
        assert len(set(cells.values())) == len(cells), cells   # separated, and stays so
        assert cells["r2"] == (1, 0)                            # holding: never pushed
    assert [f["reason"] for f in _faults(d)] == ["shared-cell"]


@pytest.mark.timeout(60)  # the unbounded dispatcher hung here: fail, not hang
def test_the_final_pass_is_bounded_even_if_a_conflict_cannot_be_resolved(monkeypatch) -> None:
    # a _conflict that keeps naming a robot that already waits (what caused the hang):
    # the pass stops at its bound, logs a fault, and every robot waits
    d = Dispatcher({"a": robot("a", (0, 0)), "b": robot("b", (2, 0))},
                   {"g1": ("a",), "g2": ("b",)})
    d.load("g1", ("a",), (), (((0, 0),), ((1, 0),)))
    monkeypatch.setattr(d, "_conflict", lambda want, order: ("b", "a"))
    assert d.step() == {"a": (0, 0), "b": (2, 0)}
    assert [f["reason"] for f in _faults(d)] == ["conflict-bound"]

