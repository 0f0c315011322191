"""Planning backends: in-process (cached) and parallel worker processes.

Singh & Saha plan the groups "in parallel" (Algorithm 1, line 3). Here a
:class:`PlanRequest` is submitted when the manager decides to re-plan and its
:class:`PlanOutcome` is collected when it is due (the simulator's
deterministic timing model, docs/closed-loop.md). :class:`InProcessPlanner`
plans on demand in the calling process (what the fuzzer uses: no process
start-up, plans cached by formula, robot starts and ``near_sensor``
locations). :class:`WorkerPool` gives every group slot its own forked worker
process, so one group's long planning runs beside the others; a worker that
dies is restarted, its requests resubmitted, and the loss recorded in
:attr:`WorkerPool.losses`. Each backend owns the
:class:`~ltlreact.planner.PlannerCache` its planning calls share (one per
worker process), so re-plans reuse translations and distance tables.
"""

from __future__ import annotations

import multiprocessing as mp
import multiprocessing.connection as mpc
from collections.abc import Callable, Sequence
from typing import Any

from ltlreact import children
from ltlreact.errors import LtlreactError
from ltlreact.planner import PlannerCache
from ltlreact.problem import PlanFunction, PlanOutcome, PlanRequest, Problem, solve

__all__ = ["InProcessPlanner", "WorkerPool"]


class InProcessPlanner:
    """Plan in the calling process when a result is collected; cache outcomes."""

    def __init__(self, problem: Problem, plan_fn: PlanFunction | None = None, *,
                 limits: Any = None, cache: dict[tuple[Any, ...], PlanOutcome] | None = None,
                 planner_cache: PlannerCache | None = None) -> None:
        self.problem = problem
        self.plan_fn = plan_fn
        self.limits = limits
        self.cache: dict[tuple[Any, ...], PlanOutcome] = {} if cache is None else cache
        self.planner_cache = PlannerCache() if planner_cache is None else planner_cache
        self._pending: dict[int, PlanRequest] = {}
        self.losses: list[dict[str, Any]] = []

    def submit(self, rid: int, request: PlanRequest) -> None:
        """Queue ``request`` under id ``rid``."""
        self._pending[rid] = request

    def result(self, rid: int) -> PlanOutcome:
        """Return the outcome of request ``rid`` (planning it now unless cached)."""
        request = self._pending.pop(rid)
        hit = self.cache.get(request.key)
        if hit is not None:
            return PlanOutcome(**{**hit.__dict__, "cached": True})
        out = solve(self.problem, request, self.plan_fn, self.limits, self.planner_cache)
        self.cache[request.key] = out
        return out

    def close(self) -> None:
        """Release nothing (in-process); present for symmetry."""
        self._pending.clear()


def _worker_main(conn: mpc.Connection, problem: Problem, plan_fn: PlanFunction | None,
                 limits: Any) -> None:  # pragma: no cover - runs in a child process
    cache = PlannerCache()
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        rid, request = msg
        try:
            out = solve(problem, request, plan_fn, limits, cache)
        except Exception as exc:  # noqa: BLE001 - reported to the parent, not lost
            out = PlanOutcome("error", robots=request.robots, engine=request.engine,
                              message=f"{type(exc).__name__}: {exc}")
        conn.send((rid, out))


class _Slot:
    def __init__(self, index: int, start: Callable[[], tuple[Any, mpc.Connection]]) -> None:
        self.index = index
        self._start = start
        self.proc, self.conn = start()
        self.outstanding: dict[int, PlanRequest] = {}

    def restart(self) -> None:
        try:
            self.conn.close()
        except OSError:
            pass
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(timeout=5)
        self.proc, self.conn = self._start()


class WorkerPool:
    """Plan in ``workers`` forked processes; group ``i`` always uses slot ``i % workers``.

    Results are cached like :class:`InProcessPlanner`'s. ``losses`` records
    every worker that died (step unknown here: the manager adds it).
    """

    def __init__(self, problem: Problem, plan_fn: PlanFunction | None = None, *,
                 workers: int = 2, groups: Sequence[str] = (), limits: Any = None) -> None:
        if workers < 1:
            raise LtlreactError(f"workers={workers} is invalid", hint="pass workers >= 1")
        self.problem = problem
        self.plan_fn = plan_fn
        self.limits = limits
        self.cache: dict[tuple[Any, ...], PlanOutcome] = {}
        self.losses: list[dict[str, Any]] = []
        self._ctx = mp.get_context("fork")
        if plan_fn is None:
            # forked workers inherit the planner's compiled kernels instead of each loading
            # them (about 0.4 s) inside its first planning call
            from ltlreact.planner.warmup import load_kernels

            load_kernels()
        self._slot_of = {g: i % workers for i, g in enumerate(groups)}
        self._slots = [_Slot(i, self._spawn) for i in range(workers)]
        self._done: dict[int, PlanOutcome] = {}
        self._where: dict[int, _Slot] = {}
        self._keys: dict[int, tuple[Any, ...]] = {}

    def _spawn(self) -> tuple[Any, mpc.Connection]:
        parent, child = self._ctx.Pipe()
        # not a daemon: a worker must be able to start Spot's limited translation (a child)
        proc = children.start(self._ctx, _worker_main,
                              (child, self.problem, self.plan_fn, self.limits),
                              name="ltlreact-planner")
        child.close()
        return proc, parent

    @property
    def pids(self) -> list[int | None]:
        """Return the process ids of the workers (for fault injection in tests)."""
        return [s.proc.pid for s in self._slots]

    def submit(self, rid: int, request: PlanRequest) -> None:
        """Send ``request`` to its group's worker, unless its outcome is cached."""
        self._keys[rid] = request.key
        hit = self.cache.get(request.key)
        if hit is not None:
            self._done[rid] = PlanOutcome(**{**hit.__dict__, "cached": True})
            return
        slot = self._slots[self._slot_of.get(request.group, hash(request.group) % len(self._slots))]
        slot.outstanding[rid] = request
        self._where[rid] = slot
        self._send(slot, rid, request)

    def _send(self, slot: _Slot, rid: int, request: PlanRequest) -> None:
        try:
            slot.conn.send((rid, request))
        except (BrokenPipeError, OSError):
            self._lost(slot, "send failed")

    def _lost(self, slot: _Slot, why: str) -> None:
        self.losses.append({"worker": slot.index, "pid": slot.proc.pid, "why": why,
                            "exitcode": slot.proc.exitcode,
                            "resubmitted": [r.group for r in slot.outstanding.values()]})
        slot.restart()
        for rid, request in list(slot.outstanding.items()):
            slot.conn.send((rid, request))

    def _pump(self, slot: _Slot, timeout: float) -> None:
        try:
            ready = slot.conn.poll(timeout)
        except (EOFError, OSError):
            ready = True
        if ready:
            try:
                rid, out = slot.conn.recv()
            except (EOFError, OSError):
                slot.proc.join(timeout=1)
                self._lost(slot, "worker died")
                return
            slot.outstanding.pop(rid, None)
            self._done[rid] = out
        elif not slot.proc.is_alive():
            self._lost(slot, "worker died")

    def result(self, rid: int) -> PlanOutcome:
        """Wait for and return the outcome of request ``rid``."""
        while rid not in self._done:
            self._pump(self._where[rid], 0.05)
        out = self._done.pop(rid)
        key = self._keys.pop(rid)
        self._where.pop(rid, None)
        if not out.cached:
            self.cache[key] = out
        return out

    def close(self) -> None:
        """Stop every worker process."""
        for slot in self._slots:
            try:
                slot.conn.send(None)
            except OSError:
                pass
        for slot in self._slots:
            slot.proc.join(timeout=2)
            if slot.proc.is_alive():
                slot.proc.kill()
                slot.proc.join(timeout=2)
            slot.conn.close()
