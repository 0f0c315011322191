"""Run one function in a child process under a wall-time and a memory budget.

Benchmarks that push an algorithm until it gives out (the naive product of
``baseline``, a monolithic Spot translation in ``grouping``) must not take
the machine down with them: :func:`run_limited` forks a child, caps its
address space with ``RLIMIT_AS`` (the budget is counted on top of what the
child inherits from the parent), kills it at the time limit, and says which
limit stopped it.

>>> out = run_limited(sum, [1, 2, 3], timeout_s=30, memory_mb=256)
>>> out.status, out.value
('ok', 6)
>>> run_limited(_sleep, 5.0, timeout_s=0.2, memory_mb=64).status
'timeout'
"""

from __future__ import annotations

import multiprocessing as mp
import os
import resource
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ltlreact import children
from ltlreact.errors import LtlreactError

__all__ = ["STATUSES", "Limited", "run_limited"]

#: How a limited run can end.
STATUSES = ("ok", "timeout", "memory", "error")


@dataclass(frozen=True)
class Limited:
    """The outcome of :func:`run_limited`.

    ``status`` is one of :data:`STATUSES`; ``value`` is the function's return
    value when ``ok``; ``error`` the exception's text when ``error`` (or the
    limit hit); ``seconds`` the wall time seen by the parent; ``peak_rss_mb``
    the child's peak resident memory when it reported it.
    """

    status: str
    value: Any = None
    error: str | None = None
    seconds: float = 0.0
    peak_rss_mb: float | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise LtlreactError(f"Limited.status={self.status!r} is invalid",
                                hint=f"use one of {', '.join(STATUSES)}")

    @property
    def ok(self) -> bool:
        """Return whether the function returned normally."""
        return self.status == "ok"


def _sleep(seconds: float) -> None:
    time.sleep(seconds)


def _vm_size_bytes() -> int:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 0


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _child(conn: Any, fn: Callable[..., Any], args: tuple[Any, ...],
           memory_bytes: int) -> None:  # pragma: no cover - runs in the child
    limit = _vm_size_bytes() + memory_bytes
    try:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    except (ValueError, OSError):
        pass
    try:
        value = fn(*args)
        conn.send(("ok", value, None, _peak_rss_mb()))
    except MemoryError:
        conn.send(("memory", None, "MemoryError", _peak_rss_mb()))
    except BaseException as exc:  # noqa: BLE001 - report anything to the parent
        conn.send(("error", None, f"{type(exc).__name__}: {exc}", _peak_rss_mb()))
    finally:
        conn.close()


def run_limited(fn: Callable[..., Any], *args: Any, timeout_s: float,
                memory_mb: int) -> Limited:
    """Return the outcome of ``fn(*args)`` run in a child within ``timeout_s`` and ``memory_mb``.

    ``fn``, ``args`` and the return value must be picklable (the child is
    forked, so ``fn`` may be any module-level function). A child that dies
    without reporting (killed by the kernel on allocation failure) counts
    as ``memory``.
    """
    if not (isinstance(timeout_s, (int, float)) and timeout_s > 0):
        raise LtlreactError(f"timeout_s={timeout_s!r} is invalid", hint="pass a number > 0")
    if isinstance(memory_mb, bool) or not isinstance(memory_mb, int) or memory_mb < 1:
        raise LtlreactError(f"memory_mb={memory_mb!r} is invalid", hint="pass an integer >= 1")
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    # not a daemon, so that fn may start processes of its own (Spot's limited translation)
    t0 = time.perf_counter()
    proc = children.start(ctx, _child, (child, fn, args, memory_mb << 20),
                          name="ltlreact-limited")
    child.close()
    try:
        if not parent.poll(timeout_s):
            return Limited("timeout", error=f"did not finish within {timeout_s:g} s",
                           seconds=time.perf_counter() - t0)
        try:
            status, value, error, rss = parent.recv()
        except (EOFError, OSError):
            return Limited("memory", error=f"the child died (exit code {proc.exitcode}), "
                           f"most likely past {memory_mb} MiB",
                           seconds=time.perf_counter() - t0)
        if status == "error" and error and ("bad_alloc" in error or "MemoryError" in error):
            status = "memory"
        if status == "memory":
            error = f"ran past {memory_mb} MiB ({error})"
        return Limited(status, value=value, error=error, seconds=time.perf_counter() - t0,
                       peak_rss_mb=rss)
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()
        if proc.pid is not None and proc.exitcode is None:  # pragma: no cover
            os.waitpid(proc.pid, 0)
