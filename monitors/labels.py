"""The labels of a trace: the value of every atom of Phi at every step.

Proposition ``p`` holds at step ``t`` iff some robot of ``p.robots`` occupies
one of ``p.cells``; for ``near_sensor: S`` the cells at ``t`` are the free
cells adjacent to ``locations[S]`` at ``t`` (none when it is null). A sensor
atom holds per the step's sensor value.

On a product lasso (docs/trace-format.md, ``lasso-product``) the recorded
steps are not the infinite word's loop: :func:`product_word` builds the
exact lasso of some atoms (the prefix as recorded, then a loop of the lcm of
their robots' periods), and :func:`label_word` that of every atom, refusing
a loop longer than ``max_loop`` (the monitor itself decides each query on
its own, shorter, lasso: :mod:`monitors.check`). A parts lasso
(``lasso-parts``) is read the same way, each atom through the cycles of its
components (:func:`word_shape`): a sensor's value, a proposition's robots'
cells and its ``near_sensor``'s location, each repeating on its own part's
loop; the atoms' lasso has the prefix ``0 .. K-1``, ``K`` the largest loop
start of those components, and a loop of the lcm of their periods.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from monitors.errors import MonitorError
from monitors.lasso import Word
from monitors.spec import Spec
from monitors.trace import Trace

__all__ = ["robot_prop", "label_word", "recorded_word", "product_word", "atom_robots",
           "atom_components", "word_shape", "cycle_steps", "robot_prop_at", "MAX_LOOP"]

#: :func:`label_word`'s longest loop on a product lasso (positions).
MAX_LOOP = 10**6


def robot_prop(spec: Spec, trace: Trace, prop: str, robot: str) -> NDArray[np.bool_]:
    """Return, per step, whether ``robot`` makes ``prop`` true."""
    p = spec.propositions[prop]
    col = trace.robot_cells[:, trace.robots.index(robot)]
    if p.near_sensor is None:
        table = np.array([c in p.cells for c in trace.cells] or [False], dtype=np.bool_)
        return table[col]
    loc = trace.locations[:, trace.located.index(p.near_sensor)]
    ncell = max(len(trace.cells), 1)
    pair = loc.astype(np.int64) * ncell + col
    uniq, inverse = np.unique(pair, return_inverse=True)
    ok = np.zeros(len(uniq), dtype=np.bool_)
    for i, key in enumerate(uniq.tolist()):
        li, ci = divmod(key, ncell)
        if li >= 0:
            ok[i] = trace.cells[ci] in spec.near(trace.cells[li])
    return ok[np.asarray(inverse).reshape(-1)]


def atom_robots(spec: Spec, atoms: Iterable[str]) -> frozenset[str]:
    """Return the robots whose cells decide ``atoms``: the ``robots`` of their propositions."""
    return frozenset(r for a in atoms if a in spec.propositions
                     for r in spec.propositions[a].robots)


def atom_components(spec: Spec, atoms: Iterable[str]) -> frozenset[tuple[str, str]]:
    """Return what decides ``atoms``: ``("robot", r)`` and ``("sensor", s)`` pairs.

    A sensor atom reads its sensor; a proposition the cells of its robots and,
    with ``near_sensor: S``, the location of ``S``.
    """
    out: set[tuple[str, str]] = set()
    for a in atoms:
        if a in spec.propositions:
            p = spec.propositions[a]
            out.update(("robot", r) for r in p.robots)
            if p.near_sensor is not None:
                out.add(("sensor", p.near_sensor))
        elif a in spec.sensors:
            out.add(("sensor", a))
    return frozenset(out)


def _cycle(trace: Trace, comp: tuple[str, str]) -> tuple[int, int]:
    kind, name = comp
    cyc = trace.cycle(robot=name) if kind == "robot" else trace.cycle(sensor=name)
    if cyc is None:
        raise MonitorError(f"{trace.path}: a finite trace has no cycles")
    return cyc


def word_shape(spec: Spec, trace: Trace, atoms: Iterable[str]) -> tuple[int, int]:
    """Return ``(K, L)``: the prefix and the loop of the lasso of ``atoms`` on ``trace``.

    ``K`` is the largest loop start of the atoms' components (their sensors,
    robots and locations, :func:`atom_components`), ``L`` the lcm of their
    periods (1 when they have none). On a product lasso ``K`` is its
    ``loop_start`` and ``L`` the lcm of the atoms' robots' periods.
    """
    if trace.loop_start is None:
        raise MonitorError(f"{trace.path}: a finite trace has no cycles")
    cycles = [_cycle(trace, c) for c in atom_components(spec, atoms)]
    if trace.parts is None:  # one loop start for every component
        return trace.loop_start, math.lcm(1, *(q for _, q in cycles))
    return max((j for j, _ in cycles), default=0), math.lcm(1, *(q for _, q in cycles))


def cycle_steps(start: int, period: int, positions: NDArray[np.int64]) -> NDArray[np.int64]:
    """Return the recorded step of each position of a component cycling from ``start``."""
    out = positions.copy()
    late = positions >= start
    out[late] = start + (positions[late] - start) % period
    return out


def robot_prop_at(spec: Spec, trace: Trace, prop: str, robot: str, rsteps: NDArray[np.int64],
             lsteps: NDArray[np.int64]) -> NDArray[np.bool_]:
    """Return whether ``robot`` at its cell of step ``rsteps[i]`` makes ``prop`` true at ``i``.

    For ``near_sensor: S``, with the location of ``S`` of step ``lsteps[i]``.
    """
    p = spec.propositions[prop]
    if p.near_sensor is None:
        return robot_prop(spec, trace, prop, robot)[rsteps]
    col = trace.robot_cells[rsteps, trace.robots.index(robot)].astype(np.int64)
    loc = trace.locations[lsteps, trace.located.index(p.near_sensor)].astype(np.int64)
    ncell = max(len(trace.cells), 1)
    uniq, inverse = np.unique(loc * ncell + col, return_inverse=True)
    ok = np.zeros(len(uniq), dtype=np.bool_)
    for i, key in enumerate(uniq.tolist()):
        li, ci = divmod(key, ncell)
        if li >= 0:
            ok[i] = trace.cells[ci] in spec.near(trace.cells[li])
    return ok[np.asarray(inverse).reshape(-1)]


def product_word(spec: Spec, trace: Trace, atoms: Iterable[str], length: int,
                 columns: dict[tuple[str, str], NDArray[np.bool_]] | None = None, *,
                 prefix: int | None = None) -> Word:
    """Return the lasso of ``atoms`` on a product or parts lasso: prefix ``K``, loop ``length``.

    Position ``t`` has each component (a sensor, a robot, a location) at its
    recorded value of step ``t`` before its cycle starts at ``j``, of step
    ``j + (t - j) mod P`` after; on a product lasso the sensors are those of
    step ``k`` and robot ``r`` at its cell of step ``k + (i mod P_r)`` at loop
    position ``k + i``. ``prefix`` is ``K`` (default: the trace's
    ``loop_start``; a parts lasso needs at least the atoms' largest loop
    start, :func:`word_shape`); ``length`` must be a multiple of the periods
    of the atoms' components for this to be the infinite word's lasso.
    ``columns`` caches what robot makes which proposition true at each
    recorded step.
    """
    if (trace.periods is None and trace.parts is None) or trace.loop_start is None:
        raise MonitorError(f"{trace.path}: not a product or parts lasso")
    k = trace.loop_start if prefix is None else prefix
    cache = columns if columns is not None else {}
    positions = np.arange(k + length, dtype=np.int64)
    values: dict[str, NDArray[np.bool_]] = {}
    for a in sorted(set(atoms)):
        if a in trace.sensors:
            env = cycle_steps(*_cycle(trace, ("sensor", a)), positions)
            values[a] = np.ascontiguousarray(trace.sensor_values[env, trace.sensors.index(a)])
        elif a in spec.propositions:
            p = spec.propositions[a]
            acc = np.zeros(k + length, dtype=np.bool_)
            for r in sorted(p.robots):
                rcyc = _cycle(trace, ("robot", r))
                idx = cycle_steps(*rcyc, positions)
                if p.near_sensor is not None and trace.parts is not None and \
                        _cycle(trace, ("sensor", p.near_sensor)) != rcyc:
                    lidx = cycle_steps(*_cycle(trace, ("sensor", p.near_sensor)), positions)
                    acc |= robot_prop_at(spec, trace, a, r, idx, lidx)
                    continue
                col = cache.get((a, r))
                if col is None:
                    col = cache[(a, r)] = robot_prop(spec, trace, a, r)
                acc |= col[idx]
            values[a] = acc
    return Word(k + length, k, values)


def label_word(spec: Spec, trace: Trace, *, max_loop: int = MAX_LOOP) -> Word:
    """Return the word of ``trace``: every sensor and proposition, every step.

    On a product lasso: its exact lasso, with a loop of the lcm of the
    periods of the propositions' robots (an error past ``max_loop``); on a
    parts lasso the lcm of the parts' periods (:func:`word_shape`).
    """
    if trace.periods is not None or trace.parts is not None:
        atoms = list(trace.sensors) + list(spec.propositions)
        start, length = word_shape(spec, trace, atoms)
        if length > max_loop:
            what = "robots'" if trace.parts is None else "parts'"
            raise MonitorError(
                f"{trace.path}: the {trace.lasso_kind} lasso's joint loop is {length:,} steps "
                f"(the lcm of the {what} periods), more than {max_loop:,}",
                hint="decide each query on its own lasso (monitors.check does), or pass a "
                     "larger max_loop")
        return product_word(spec, trace, atoms, length, prefix=start)
    return recorded_word(spec, trace, trace.loop_start)


def recorded_word(spec: Spec, trace: Trace, loop_start: int | None) -> Word:
    """Return every sensor's and proposition's values on the recorded steps, as a word
    looping at ``loop_start`` (None: the finite word of the recorded steps)."""
    values: dict[str, NDArray[np.bool_]] = {}
    for i, s in enumerate(trace.sensors):
        values[s] = np.ascontiguousarray(trace.sensor_values[:, i])
    for name, p in spec.propositions.items():
        acc = np.zeros(trace.n, dtype=np.bool_)
        for r in sorted(p.robots):
            acc |= robot_prop(spec, trace, name, r)
        values[name] = acc
    return Word(trace.n, loop_start, values)
