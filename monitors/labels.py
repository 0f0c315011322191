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
its own, shorter, lasso: :mod:`monitors.check`).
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

__all__ = ["robot_prop", "label_word", "product_word", "atom_robots", "MAX_LOOP"]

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


def product_word(spec: Spec, trace: Trace, atoms: Iterable[str], length: int,
                 columns: dict[tuple[str, str], NDArray[np.bool_]] | None = None) -> Word:
    """Return the lasso of ``atoms`` on a product lasso: prefix ``0..k-1``, a loop of ``length``.

    Loop position ``k + i`` has the sensors of step ``k`` and robot ``r`` at
    its cell of step ``k + (i mod P_r)``; ``length`` must be a multiple of the
    periods of the atoms' robots for this to be the infinite word's lasso.
    ``columns`` caches what robot makes which proposition true at each
    recorded step.
    """
    if trace.periods is None or trace.loop_start is None:
        raise MonitorError(f"{trace.path}: not a product lasso")
    k = trace.loop_start
    cache = columns if columns is not None else {}
    prefix = np.arange(k, dtype=np.int64)
    loop = np.arange(length, dtype=np.int64)
    env = np.concatenate((prefix, np.full(length, k, dtype=np.int64)))
    values: dict[str, NDArray[np.bool_]] = {}
    for a in sorted(set(atoms)):
        if a in trace.sensors:
            values[a] = np.ascontiguousarray(trace.sensor_values[env, trace.sensors.index(a)])
        elif a in spec.propositions:
            acc = np.zeros(k + length, dtype=np.bool_)
            for r in sorted(spec.propositions[a].robots):
                col = cache.get((a, r))
                if col is None:
                    col = cache[(a, r)] = robot_prop(spec, trace, a, r)
                idx = np.concatenate((prefix, k + loop % trace.periods[r]))
                acc |= col[idx]
            values[a] = acc
    return Word(k + length, k, values)


def label_word(spec: Spec, trace: Trace, *, max_loop: int = MAX_LOOP) -> Word:
    """Return the word of ``trace``: every sensor and proposition, every step.

    On a product lasso: its exact lasso, with a loop of the lcm of the
    periods of the propositions' robots (an error past ``max_loop``).
    """
    if trace.periods is not None:
        atoms = list(trace.sensors) + list(spec.propositions)
        robots = atom_robots(spec, atoms)
        length = math.lcm(1, *(trace.periods[r] for r in robots))
        if length > max_loop:
            raise MonitorError(
                f"{trace.path}: the product lasso's joint loop is {length:,} steps (the lcm "
                f"of the robots' periods), more than {max_loop:,}",
                hint="decide each query on its own lasso (monitors.check does), or pass a "
                     "larger max_loop")
        return product_word(spec, trace, atoms, length)
    values: dict[str, NDArray[np.bool_]] = {}
    for i, s in enumerate(trace.sensors):
        values[s] = np.ascontiguousarray(trace.sensor_values[:, i])
    for name, p in spec.propositions.items():
        acc = np.zeros(trace.n, dtype=np.bool_)
        for r in sorted(p.robots):
            acc |= robot_prop(spec, trace, name, r)
        values[name] = acc
    return Word(trace.n, trace.loop_start, values)
