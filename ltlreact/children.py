"""Child processes that may have children of their own and never outlive their parent.

ltlreact starts processes at three levels: worker processes (the manager's
planning pool, fuzzing campaigns, limited benchmark runs), and inside any of
them Spot's translation under a time and memory limit
(:func:`ltlreact.logic.spot_adapter.translate`). :mod:`multiprocessing`
forbids a *daemonic* process to start children ("daemonic processes are not
allowed to have children"), so a daemon worker could not translate a large
formula: every plan that needed the limited translation failed. Every child
of ltlreact is therefore started here, non-daemonic, with two guards that
daemons gave for free:

- on Linux the child asks the kernel to kill it when its parent dies
  (``prctl(PR_SET_PDEATHSIG, SIGKILL)``), so no worker or translation keeps
  running after the process that started it was killed, even by SIGKILL;
- the parent kills every child still alive when it exits (an :mod:`atexit`
  hook), so an interpreter that exits without closing a pool never waits on a
  worker blocked in ``recv``.

>>> import multiprocessing as mp
>>> ctx = mp.get_context("fork")
>>> p = start(ctx, pow, (2, 10))
>>> p.join(10); p.exitcode
0
"""

from __future__ import annotations

import atexit
import ctypes
import os
import signal
import sys
import weakref
from collections.abc import Callable
from multiprocessing.context import BaseContext
from multiprocessing.process import BaseProcess
from typing import Any

__all__ = ["start", "kill_all"]

_PR_SET_PDEATHSIG = 1
_live: weakref.WeakSet[BaseProcess] = weakref.WeakSet()


def _die_with_parent(parent: int) -> None:
    """Ask the kernel to SIGKILL this process when its parent dies (Linux only)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - exotic libc
            pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


def _bootstrap(parent: int, target: Callable[..., Any], args: tuple[Any, ...]) -> None:
    _die_with_parent(parent)
    # a forked child inherits its parent's atexit hooks and children: they are not its own
    _live.clear()
    target(*args)


def start(ctx: BaseContext, target: Callable[..., Any], args: tuple[Any, ...] = (), *,
          name: str | None = None) -> BaseProcess:
    """Start ``target(*args)`` in a non-daemonic child of ``ctx`` that dies with this process."""
    proc = ctx.Process(target=_bootstrap, args=(os.getpid(), target, args),  # type: ignore[attr-defined]
                       name=name, daemon=False)
    proc.start()
    _live.add(proc)
    return proc  # type: ignore[no-any-return]


def kill_all() -> None:
    """Kill and reap every child started by :func:`start` that is still alive."""
    for proc in list(_live):
        try:
            if proc.is_alive():
                proc.kill()
            proc.join(timeout=2)
        except (AssertionError, ValueError, OSError):  # not our child, or already closed
            pass
    _live.clear()


atexit.register(kill_all)
