"""Safety monitors, exact on finite traces: motion, collisions, environment model.

Each check returns :class:`Violation` records (step, robots or sensor, what
happened). Transitions are the steps ``t -> t+1`` and, on a lasso, the
closing edge ``n-1 -> k``, checked like any other.

On a product lasso (``Trace.periods``: from ``k`` on robot ``r`` repeats its
cycle ``c_r`` of ``P_r`` steps, the sensors and locations stay those of
``k``) the infinite future is checked on the cycles: motion on every
recorded step and on each cycle's wrap ``c_r[P_r - 1] -> c_r[0]`` (at step
``k + P_r`` of the infinite word); collisions of two robots ``r, s`` of one
layer by the Chinese remainder theorem: phases ``i`` of ``c_r`` and ``a`` of
``c_s`` occur at a common step iff ``i = a (mod gcd(P_r, P_s))``, and then
at exactly one step ``k + x``, ``0 <= x < lcm(P_r, P_s)``, in each period of
the pair (:func:`cycle_conflicts`). A loop collision is reported at its
first step ``k + x`` (steps of the infinite word, possibly past the recorded
ones; it recurs every ``lcm`` steps); the recorded steps before ``k`` are
checked as on any trace. The environment model needs nothing more: on the
loop the sensors and locations are constant, so no sensor returns there.

On a parts lasso (``Trace.parts``: part ``p``'s robots, sensors and
locations repeat with period ``Q_p`` from its own ``j_p``) the same holds
per robot and per pair: each robot's motion on the recorded steps and on
the wrap of its part's loop; two robots ``r, s`` (of one part or of two) on
the recorded steps before ``K = max(j_r, j_s)`` and from ``K`` on on their
cycles by the Chinese remainder theorem (:func:`cycle_conflicts`), so
collisions between robots of different parts are looked for over the whole
infinite word. The environment model of a sensor is checked on the lasso of
the sensor and the robots of its response (prefix ``K``, loop the lcm ``L``
of their periods, unrolled by one lap as on a joint lasso); when ``L`` is
over :data:`~monitors.labels.MAX_LOOP` the sensor is checked on the recorded
steps only, and :func:`unchecked` says so.

- motion: every robot starts at its spec start, occupies a free cell of the
  workspace at every step, and moves by one allowed action (stay, or a move of
  its neighbourhood / a graph edge);
- collisions (per layer): no two robots on one cell at one step, no two robots
  swapping cells across one edge;
- environment (docs/spec-format.md ``environment``): a sensor away from
  ``normal`` returns to ``normal`` at step ``j`` only if its ``response``
  steps were completed, in order, within the steps ``a .. j-1`` where ``a``
  is the first step of the change (each response step: at each of ``stay``
  consecutive steps some robot of its ``robots`` makes ``prop`` true; the next
  response step starts after it); a location moves only to itself or a
  cell of ``location.moves``, appears (null -> cell) only at an entry.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from monitors.labels import MAX_LOOP, cycle_steps, robot_prop, robot_prop_at
from monitors.lasso import next_true
from monitors.spec import Cell, Spec
from monitors.trace import Trace

__all__ = ["Violation", "check_safety", "check_motion", "check_collisions",
           "check_environment", "cycle_conflicts", "crt_step", "unchecked", "ENVIRONMENT_KINDS",
           "ROBOT_KINDS"]

#: Kinds of the robots' faults: :attr:`monitors.check.Report.safety`, exit code 1.
ROBOT_KINDS = frozenset({"start", "cell", "move", "collision", "swap"})
#: Kinds of the events' breaks of the environment's own assumption (docs/monitor.md):
#: :attr:`monitors.check.Report.environment`, not a robot fault, no effect on the exit code.
ENVIRONMENT_KINDS = frozenset({"environment", "location"})
#: On a product lasso, the loop collisions (or swaps) listed per pair of robots.
MAX_CYCLE_CONFLICTS = 50


@dataclass(frozen=True)
class Violation:
    """One safety violation at ``step`` (the step reached by the faulty transition)."""

    kind: str
    step: int
    message: str
    robots: tuple[str, ...] = ()
    sensor: str | None = None

    def as_dict(self) -> dict[str, object]:
        """Return the violation as JSON-ready data."""
        return {"kind": self.kind, "step": self.step, "robots": list(self.robots),
                "sensor": self.sensor, "message": self.message}


def _transitions(trace: Trace) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Return ``(src, dst)`` step indices of every transition of the trace.

    On a product lasso: the recorded transitions only (each robot's wrap is
    its own, see :func:`check_motion`).
    """
    src = np.arange(trace.n - 1, dtype=np.int64)
    dst = src + 1
    if trace.lasso_kind == "joint" and trace.loop_start is not None:
        src = np.append(src, trace.n - 1)
        dst = np.append(dst, trace.loop_start)
    return src, dst


def _cycles(trace: Trace) -> bool:
    """Return whether the trace is a product or a parts lasso (each robot on its own cycle)."""
    return trace.loop_start is not None and (trace.periods is not None
                                             or trace.parts is not None)


def _robot_cycle(trace: Trace, r: str) -> tuple[int, int]:
    cyc = trace.cycle(robot=r)
    assert cyc is not None
    return cyc


def _show(cell: Cell) -> str:
    return cell if isinstance(cell, str) else "[" + ", ".join(map(str, cell)) + "]"


def check_motion(spec: Spec, trace: Trace) -> list[Violation]:
    """Return start, cell and move violations.

    On a product lasso each robot's wrap ``k + P_r - 1 -> k + P_r`` (its cell
    of step ``k + P_r`` is that of step ``k``) is checked too, when the
    recorded steps do not hold it.
    """
    out: list[Violation] = []
    free = [spec.is_free(c) for c in trace.cells]
    for j, r in enumerate(trace.robots):
        src, dst = _transitions(trace)
        dst_cell = dst  # the recorded step holding the cell of step ``dst``
        if _cycles(trace):
            start, period = _robot_cycle(trace, r)
            wrap = start + period
            if wrap >= trace.n:  # not recorded: step ``wrap`` is step ``start`` again
                src = np.append(src, wrap - 1)
                dst = np.append(dst, wrap)
                dst_cell = np.append(dst_cell, start)
        robot = spec.robots[r]
        col = trace.robot_cells[:, j]
        c0 = trace.cells[int(col[0])]
        if c0 != robot.start:
            out.append(Violation("start", 0, f"{r} starts at {_show(c0)}, not at its start "
                                 f"{_show(robot.start)}", (r,)))
        bad = np.nonzero(~np.array(free, dtype=np.bool_)[col])[0]
        for t in bad.tolist():
            c = trace.cells[int(col[t])]
            why = "an obstacle" if spec.is_cell(c) else "outside the workspace"
            out.append(Violation("cell", t, f"{r} is at {_show(c)}, {why}", (r,)))
        a, b = col[src], col[dst_cell]
        pair = a.astype(np.int64) * len(trace.cells) + b
        uniq, first = np.unique(pair, return_index=True)
        illegal = set()
        for key in uniq.tolist():
            ca, cb = divmod(key, len(trace.cells))
            u, v = trace.cells[ca], trace.cells[cb]
            if u != v and free[ca] and free[cb] and v not in spec.neighbours(u, robot.motion):
                illegal.add(key)
        if illegal:
            for i in np.nonzero(np.isin(pair, list(illegal)))[0].tolist():
                u, v = trace.cells[int(a[i])], trace.cells[int(b[i])]
                wrapped = "" if dst[i] == dst_cell[i] else (
                    f" (the wrap of its cycle of {int(dst[i] - dst_cell[i])} steps: step "
                    f"{int(dst[i])} is step {int(dst_cell[i])} again)")
                out.append(Violation(
                    "move", int(dst[i]), f"{r} moves {_show(u)} -> {_show(v)} between steps "
                    f"{int(src[i])} and {int(dst[i])}{wrapped}, not an action of motion "
                    f"{robot.motion}", (r,)))
    return out


def check_collisions(spec: Spec, trace: Trace) -> list[Violation]:
    """Return same-cell and swap collisions of robots of one layer.

    On a product lasso: the recorded steps before ``loop_start`` and the
    transitions from them as on any trace, then the robots' cycles from
    ``loop_start`` on (:func:`cycle_conflicts`); on a parts lasso the same
    per pair from the later of the two robots' loop starts.
    """
    out: list[Violation] = []
    all_src, all_dst = _transitions(trace)
    rc = trace.robot_cells
    for (i, r1), (j, r2) in itertools.combinations(enumerate(trace.robots), 2):
        if spec.robots[r1].layer != spec.robots[r2].layer:
            continue
        vertex = trace.n  # the steps whose vertex collisions are read off the recorded cells
        src, dst = all_src, all_dst
        if _cycles(trace):
            vertex = max(_robot_cycle(trace, r1)[0], _robot_cycle(trace, r2)[0])
            src, dst = src[:vertex], dst[:vertex]
        for t in np.nonzero(rc[:vertex, i] == rc[:vertex, j])[0].tolist():
            out.append(Violation("collision", t, f"{r1} and {r2} are both on "
                                 f"{_show(trace.cells[int(rc[t, i])])}", (r1, r2)))
        swap = (rc[src, i] == rc[dst, j]) & (rc[src, j] == rc[dst, i]) & \
            (rc[src, i] != rc[src, j])
        for e in np.nonzero(swap)[0].tolist():
            s, d = int(src[e]), int(dst[e])
            out.append(Violation(
                "swap", d, f"{r1} and {r2} swap {_show(trace.cells[int(rc[s, i])])} <-> "
                f"{_show(trace.cells[int(rc[s, j])])} between steps {s} and {d}", (r1, r2)))
        if _cycles(trace):
            out += _cycle_collisions(trace, r1, r2, vertex)
    out.sort(key=lambda v: v.step)
    return out


def crt_step(i: int, p: int, a: int, q: int) -> int | None:
    """Return the least ``x >= 0`` with ``x = i (mod p)`` and ``x = a (mod q)``, or None.

    A solution exists iff ``i = a (mod gcd(p, q))``; it is unique below ``lcm(p, q)``.

    >>> crt_step(1, 2, 2, 3), crt_step(0, 2, 1, 4), crt_step(3, 4, 1, 6)
    (5, None, 7)
    """
    g = math.gcd(p, q)
    if (a - i) % g:
        return None
    m = q // g
    t = ((a - i) // g * pow(p // g, -1, m)) % m if m > 1 else 0
    return (i + p * t) % (p * m)


def cycle_conflicts(c1: Sequence[object], c2: Sequence[object]
                    ) -> Iterator[tuple[str, int]]:
    """Yield ``(kind, x)``: the conflicts of two robots on cycles ``c1``, ``c2`` forever.

    Robot 1 is at ``c1[x mod len(c1)]`` and robot 2 at ``c2[x mod len(c2)]``
    at every ``x >= 0``. ``("collision", x)``: one cell at ``x``;
    ``("swap", x)``: they swap cells across one edge between ``x`` and
    ``x + 1``. Every ``x`` yielded is below ``lcm(len(c1), len(c2))``, and the
    conflicts recur with that period; the order is not specified. Phases
    ``i``, ``a`` meet iff ``i = a (mod gcd)`` (:func:`crt_step`), so the cost
    is linear in the cycles' lengths plus the number of conflicts.

    >>> sorted(cycle_conflicts(["A", "B"], ["B", "C", "A"]))
    [('collision', 2), ('collision', 3), ('swap', 5)]
    >>> sorted(cycle_conflicts(["A", "B"], ["B", "A"]))
    [('swap', 0), ('swap', 1)]
    """
    p, q = len(c1), len(c2)
    g = math.gcd(p, q)
    at: dict[tuple[object, int], list[int]] = {}
    for a, c in enumerate(c2):
        at.setdefault((c, a % g), []).append(a)
    for i, c in enumerate(c1):
        for a in at.get((c, i % g), ()):
            x = crt_step(i, p, a, q)
            assert x is not None
            yield "collision", x
    moves: dict[tuple[object, object, int], list[int]] = {}
    for a in range(q):  # robot 2 moves c2[a] -> c2[a + 1]
        u, v = c2[a], c2[(a + 1) % q]
        if u != v:
            moves.setdefault((v, u, a % g), []).append(a)
    for i in range(p):  # robot 1 moves c1[i] -> c1[i + 1]: a swap when robot 2 moves back
        u, v = c1[i], c1[(i + 1) % p]
        if u != v:
            for a in moves.get((u, v, i % g), ()):
                x = crt_step(i, p, a, q)
                assert x is not None
                yield "swap", x


def _cycle_collisions(trace: Trace, r1: str, r2: str, k: int) -> list[Violation]:
    """Return the collisions and swaps of ``r1`` and ``r2`` on their cycles from step ``k``.

    ``k`` is at least both robots' loop starts (a product lasso: its
    ``loop_start``), so from ``k`` on robot ``r`` repeats the ``P_r`` cells of
    the infinite word's steps ``k .. k + P_r - 1``.
    """
    (j1, p), (j2, q) = _robot_cycle(trace, r1), _robot_cycle(trace, r2)
    c1 = trace.robot_cells[cycle_steps(j1, p, np.arange(k, k + p, dtype=np.int64)),
                           trace.robots.index(r1)].tolist()
    c2 = trace.robot_cells[cycle_steps(j2, q, np.arange(k, k + q, dtype=np.int64)),
                           trace.robots.index(r2)].tolist()
    period = math.lcm(p, q)
    found: dict[str, list[int]] = {"collision": [], "swap": []}
    for kind, x in cycle_conflicts(c1, c2):
        found[kind].append(x)
    out = []
    again = (f"on the cycles (periods {p} and {q}) this recurs every {period} steps")
    for kind, xs in found.items():
        xs.sort()
        shown = xs[:MAX_CYCLE_CONFLICTS]
        for n, x in enumerate(shown):
            t = k + x
            more = "" if n + 1 < len(shown) or len(xs) == len(shown) else (
                f"; {len(xs) - len(shown)} more such step(s) in each period are not listed")
            a, b = c1[x % p], c2[x % q]
            if kind == "collision":
                msg = (f"{r1} and {r2} are both on {_show(trace.cells[a])} at step {t} "
                       f"({again}{more})")
                out.append(Violation("collision", t, msg, (r1, r2)))
            else:
                msg = (f"{r1} and {r2} swap {_show(trace.cells[a])} <-> "
                       f"{_show(trace.cells[b])} between steps {t} and {t + 1} ({again}{more})")
                out.append(Violation("swap", t + 1, msg, (r1, r2)))
    return out


def _unroll(trace: Trace, arr: NDArray[np.generic]) -> NDArray[np.generic]:
    """Return ``arr`` unrolled by one loop lap (a joint lasso; else as it is).

    On a product lasso the sensors and locations are constant from
    ``loop_start`` on, so its closing transition changes nothing (and the
    robots' columns are not periodic with ``n - loop_start``).
    """
    if trace.lasso_kind != "joint":
        return arr
    return np.concatenate((arr, arr[trace.loop_start:]))


def _step(trace: Trace, pos: int) -> int:
    return pos if pos < trace.n else trace.loop_start + pos - trace.n  # type: ignore[operator]


def check_environment(spec: Spec, trace: Trace) -> list[Violation]:
    """Return violations of the spec's environment model."""
    out: list[Violation] = []
    seen: set[tuple[str, int, str]] = set()

    def add(v: Violation) -> None:
        key = (v.kind, v.step, v.sensor or "")
        if key not in seen:
            seen.add(key)
            out.append(v)

    for s, rule in spec.environment.items():
        si = trace.sensors.index(s)
        raw = trace.sensor_values[:, si]
        init = spec.sensors[s].initial
        if bool(raw[0]) != init:
            add(Violation("environment", 0, f"sensor {s} starts {str(bool(raw[0])).lower()}, "
                          f"but the spec's initial value is {str(init).lower()}", sensor=s))
        view = _EnvView(spec, trace, s)
        vals = view.sensor(raw)
        m = len(vals)
        off = vals != rule.normal
        windows = []
        for st in rule.response:
            ok = np.zeros(m, dtype=np.bool_)
            for r in st.robots:
                ok |= view.prop(st.prop, r)
            csum = np.concatenate(([0], np.cumsum(ok, dtype=np.int64)))
            win = np.zeros(m, dtype=np.bool_)
            if st.stay <= m:
                win[: m - st.stay + 1] = (csum[st.stay:] - csum[: m - st.stay + 1]) == st.stay
            windows.append((st, next_true(win)))
        starts = np.nonzero(off & ~np.concatenate(([False], off[:-1])))[0]
        ends = np.nonzero(off & ~np.concatenate((off[1:], [False])))[0]
        # an off-interval [a, b] that returns to normal at b + 1 < m
        for a, b in zip(starts.tolist(), ends.tolist(), strict=False):
            ret = b + 1
            if ret >= m:
                continue
            pos = a
            done = True
            missing = None
            for st, nxt in windows:
                w = int(nxt[pos]) if pos < m else m
                if w >= m or w + st.stay - 1 >= ret:
                    done, missing = False, st
                    break
                pos = w + st.stay
            if not done and missing is not None:
                add(Violation(
                    "environment", view.step(ret, a),
                    f"sensor {s} returns to {str(rule.normal).lower()} at step "
                    f"{view.step(ret, a)}, but its response was not completed since it "
                    f"changed at step {view.step(a, a)}: missing {missing.prop} (stay "
                    f"{missing.stay}) by {', '.join(sorted(missing.robots))}", sensor=s))
        if rule.moves is not None or rule.entries is not None:
            li = trace.located.index(s) if s in trace.located else None
            if li is None:
                continue
            loc = view.sensor(trace.locations[:, li])
            for p in (np.nonzero(loc[1:] != loc[:-1])[0] + 1).tolist():
                a_id, b_id = int(loc[p - 1]), int(loc[p])
                if a_id == b_id or b_id < 0:
                    continue
                target = trace.cells[b_id]
                if a_id < 0:
                    if rule.entries is not None and target not in rule.entries:
                        add(Violation("location", view.step(p), f"sensor {s} appears at "
                                      f"{_show(target)}, which is not an entry", sensor=s))
                    continue
                if rule.moves is not None:
                    here = trace.cells[a_id]
                    if target not in _reach(spec, here, rule.moves):
                        add(Violation("location", view.step(p), f"location of {s} jumps "
                                      f"{_show(here)} -> {_show(target)}, farther than moves "
                                      f"{rule.moves}", sensor=s))
    out.sort(key=lambda v: v.step)
    return out


def _env_components(spec: Spec, s: str) -> set[tuple[str, str]]:
    """Return what the environment model of sensor ``s`` reads: it, its response's robots."""
    comps = {("sensor", s)}
    rule = spec.environment.get(s)
    for st in rule.response if rule is not None else ():
        comps.update(("robot", r) for r in st.robots)
        near = spec.propositions[st.prop].near_sensor if st.prop in spec.propositions else None
        if near is not None:
            comps.add(("sensor", near))
    return comps


def _env_shape(spec: Spec, trace: Trace, s: str) -> tuple[int, int]:
    """Return ``(K, L)`` of the lasso the environment model of ``s`` is read on (parts)."""
    cycles = [trace.cycle(robot=n) if k == "robot" else trace.cycle(sensor=n)
              for k, n in _env_components(spec, s)]
    return (max(c[0] for c in cycles if c is not None),
            math.lcm(1, *(c[1] for c in cycles if c is not None)))


def unchecked(spec: Spec, trace: Trace) -> list[str]:
    """Return what the safety monitors checked on the recorded steps only, and why.

    On a parts lasso: the environment model of a sensor whose lasso (with its
    response's robots) would have a loop over :data:`~monitors.labels.MAX_LOOP`.
    """
    if trace.parts is None or trace.loop_start is None:
        return []
    out = []
    for s in spec.environment:
        k, length = _env_shape(spec, trace, s)
        if length > MAX_LOOP:
            out.append(f"the environment model of sensor {s} was checked on the recorded "
                       f"steps only: with its response's robots it repeats every {length:,} "
                       f"steps, more than {MAX_LOOP:,}")
    return out


class _EnvView:
    """The infinite word's values of one sensor and its response, as checked by the model.

    A joint lasso: the recorded steps unrolled by one lap; a finite or a
    product lasso: the recorded steps (on a product lasso the sensors are
    constant on the loop); a parts lasso: the lasso of the sensor and its
    response's robots (prefix ``K``, loop ``L``) unrolled by one lap, or the
    recorded steps when ``L`` is over :data:`~monitors.labels.MAX_LOOP`.
    """

    def __init__(self, spec: Spec, trace: Trace, s: str) -> None:
        self.spec, self.trace, self.s = spec, trace, s
        self.positions: NDArray[np.int64] | None = None
        if trace.parts is not None and trace.loop_start is not None:
            k, length = _env_shape(spec, trace, s)
            if length <= MAX_LOOP:
                self.k, self.length = k, length
                self.positions = np.arange(k + 2 * length, dtype=np.int64)

    def _at(self, robot: str | None = None, sensor: str | None = None) -> NDArray[np.int64]:
        assert self.positions is not None
        cyc = self.trace.cycle(robot=robot, sensor=sensor)
        assert cyc is not None
        return cycle_steps(cyc[0], cyc[1], self.positions)

    def sensor(self, col: NDArray[np.generic]) -> NDArray[np.generic]:
        """Return a column of the sensor (its value or its location) on the checked word."""
        if self.positions is None:
            return _unroll(self.trace, col)
        return col[self._at(sensor=self.s)]

    def prop(self, prop: str, robot: str) -> NDArray[np.bool_]:
        """Return whether ``robot`` makes ``prop`` true at each position of the checked word."""
        if self.positions is None:
            return np.asarray(_unroll(self.trace, robot_prop(self.spec, self.trace, prop,
                                                             robot)), dtype=np.bool_)
        p = self.spec.propositions[prop]
        rsteps = self._at(robot=robot)
        lsteps = rsteps if p.near_sensor is None else self._at(sensor=p.near_sensor)
        return robot_prop_at(self.spec, self.trace, prop, robot, rsteps, lsteps)

    def step(self, pos: int, since: int | None = None) -> int:
        """Return the step of the infinite word to report for position ``pos``.

        A joint lasso: the recorded step (past ``n`` the loop's again). A parts
        lasso: ``pos`` itself (possibly past the recorded steps), or one loop
        earlier when the finding, from position ``since`` (default ``pos``; the
        step before it is read too), lies wholly in the second lap, where it
        repeats the first.
        """
        if self.positions is None:
            return _step(self.trace, pos)
        anchor = pos if since is None else since
        return pos - self.length if anchor - self.length > self.k else pos


def _reach(spec: Spec, cell: Cell, moves: int | str) -> frozenset[Cell]:
    if spec.kind == "graph" or not isinstance(cell, tuple):
        return spec.undirected.get(cell, frozenset())
    out = set()
    for d in itertools.product((-1, 0, 1), repeat=len(cell)):
        if any(d) and (moves not in (4, 6) or sum(map(abs, d)) == 1):
            c = tuple(a + b for a, b in zip(cell, d, strict=False))
            if spec.is_cell(c):
                out.add(c)
    return frozenset(out)


def check_safety(spec: Spec, trace: Trace) -> list[Violation]:
    """Return every safety violation of ``trace``, ordered by step."""
    out = check_motion(spec, trace) + check_collisions(spec, trace) + \
        check_environment(spec, trace)
    out.sort(key=lambda v: (v.step, v.kind))
    return out
