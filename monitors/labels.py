"""The labels of a trace: the value of every atom of Phi at every step.

Proposition ``p`` holds at step ``t`` iff some robot of ``p.robots`` occupies
one of ``p.cells``; for ``near_sensor: S`` the cells at ``t`` are the free
cells adjacent to ``locations[S]`` at ``t`` (none when it is null). A sensor
atom holds per the step's sensor value.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from monitors.lasso import Word
from monitors.spec import Spec
from monitors.trace import Trace

__all__ = ["robot_prop", "label_word"]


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


def label_word(spec: Spec, trace: Trace) -> Word:
    """Return the word of ``trace``: every sensor and proposition, every step."""
    values: dict[str, NDArray[np.bool_]] = {}
    for i, s in enumerate(trace.sensors):
        values[s] = np.ascontiguousarray(trace.sensor_values[:, i])
    for name, p in spec.propositions.items():
        acc = np.zeros(trace.n, dtype=np.bool_)
        for r in sorted(p.robots):
            acc |= robot_prop(spec, trace, name, r)
        values[name] = acc
    return Word(trace.n, trace.loop_start, values)
