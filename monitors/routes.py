"""Run the two lasso-verdict routes within their bounds (:mod:`monitors.bounds`).

A :class:`Job` is one lasso word and the formulas to decide on it (a joint
lasso: every query and Phi; a product lasso: the queries of one set of
robots, on their own lasso). :func:`run_own` decides them with the own
evaluator in this process, checking its deadline between subformulas;
:func:`run_spot` with Spot, in this process when the route has no time
bound, else in a child process (``python -m monitors.spot_worker``) that is
killed at the deadline. A child is started in its own session, told to die
with this process (Linux's parent-death signal), and always reaped: no
route outlives the check.

Each returns the verdicts it found (``{(job, formula index): bool}``) and a
:class:`~monitors.bounds.RouteStatus`; a route that hits a bound keeps the
verdicts it gave before.
"""

from __future__ import annotations

import json
import os
import pickle
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monitors import finite, spot_route
from monitors.bounds import Bounds, NotFinished, RouteStatus
from monitors.errors import RouteDisagreement
from monitors.lasso import Word, evaluate
from monitors.ltl import Formula, to_spot
from monitors.spec import Query

__all__ = ["Job", "OwnResult", "FiniteResult", "run_own", "run_spot", "run_finite",
           "decide_spot", "PARENT_ENV"]

#: The environment variable that tells a Spot worker its parent's pid.
PARENT_ENV = "MONITORS_PARENT_PID"

Key = tuple[int, int]


@dataclass(frozen=True)
class Job:
    """One lasso ``word`` and the ``formulas`` to decide on it; ``where`` names it in errors."""

    word: Word
    formulas: tuple[Formula, ...]
    where: str = ""


@dataclass(frozen=True)
class OwnResult:
    """The own route's verdicts, the values it computed per job, and its status."""

    verdicts: Mapping[Key, bool]
    values: Mapping[int, Mapping[Formula, NDArray[np.bool_]]]
    status: RouteStatus


def _total(jobs: list[Job]) -> int:
    return sum(len(j.formulas) for j in jobs)


def run_own(jobs: list[Job], bounds: Bounds) -> OwnResult:
    """Decide every job's formulas with the own evaluator, within the own route's bounds."""
    bound = bounds.timeout_s["own"]
    t0 = time.monotonic()
    deadline = None if bound is None else t0 + bound
    verdicts: dict[Key, bool] = {}
    values: dict[int, Mapping[Formula, NDArray[np.bool_]]] = {}
    reason = None
    for j, job in enumerate(jobs):
        subs = {g for f in job.formulas for g in f.subformulas()}
        cells = len(subs) * job.word.unrolled
        if cells > bounds.max_own_cells:
            reason = (f"the own evaluation of {len(subs)} subformulas on a lasso of "
                      f"{job.word.n} positions ({job.word.unrolled} unrolled) would hold "
                      f"{cells:,} values, over the bound of {bounds.max_own_cells:,}")
            break
        val: dict[Formula, NDArray[np.bool_]] = {}
        try:  # the largest formula first: the others are often its subformulas
            for f in sorted(job.formulas, key=lambda f: -len(str(f))):
                if f not in val:
                    val = evaluate(f, job.word, deadline=deadline, known=val)
        except NotFinished as exc:
            reason = exc.reason
            break
        values[j] = val
        for i, f in enumerate(job.formulas):
            verdicts[(j, i)] = bool(val[f][0])
    status = RouteStatus("own", "finished" if reason is None else "not finished",
                         time.monotonic() - t0, bound, len(verdicts), _total(jobs), reason)
    return OwnResult(verdicts, values, status)


def decide_spot(jobs: list[Job], max_states: int, method: str,
                emit: Callable[[int, int, bool], None]) -> None:
    """Decide every job's formulas with Spot, calling ``emit(job, index, verdict)`` for each.

    Raises :class:`~monitors.bounds.NotFinished` at the size bound.
    """
    for j, job in enumerate(jobs):
        memo: dict[Formula, bool] = {}
        for i, f in enumerate(job.formulas):
            emit(j, i, spot_route.satisfies(f, job.word, memo=memo, method=method,
                                            max_states=max_states))


def run_spot(jobs: list[Job], bounds: Bounds, method: str = "auto") -> tuple[
        dict[Key, bool], RouteStatus]:
    """Decide every job's formulas with Spot within the Spot route's bounds."""
    bound = bounds.timeout_s["spot"]
    t0 = time.monotonic()
    verdicts: dict[Key, bool] = {}
    if bound is None:
        reason = None
        try:
            decide_spot(jobs, bounds.max_product_states, method,
                        lambda j, i, v: verdicts.__setitem__((j, i), v))
        except NotFinished as exc:
            reason = exc.reason
    else:
        reason = _spot_child(jobs, bounds, method, t0 + bound, bound, verdicts)
    status = RouteStatus("spot", "finished" if reason is None else "not finished",
                         time.monotonic() - t0, bound, len(verdicts), _total(jobs), reason)
    return verdicts, status


@dataclass(frozen=True)
class FiniteResult:
    """A finite trace's verdicts (query verdicts and reasons, Phi's), status and warnings."""

    found: list[tuple[str, str | None]]
    phi: tuple[str, str | None]
    status: dict[str, RouteStatus]
    warnings: list[str]


def run_finite(queries: list[Query], routes: tuple[str, ...], bounds: Bounds,
               trace: str) -> FiniteResult:
    """Decide a finite trace's verdicts with each route apart, within its bounds.

    Each route answers the satisfiability questions of :func:`monitors.finite.decide`
    on its own (Spot in a worker when time-bounded, the own tableau here, past
    its deadline no further question); answers both gave must agree. The
    verdicts are then decided again on the answers, Spot's where it gave one:
    a question neither answered is undecided, which keeps its verdict
    inconclusive (sound either way).
    """
    answers: dict[str, dict[str, bool | None]] = {r: {} for r in routes}
    status: dict[str, RouteStatus] = {}
    warnings: list[str] = []

    def spot_side() -> None:
        bound = bounds.timeout_s["spot"]
        t0 = time.monotonic()
        got = answers["spot"]
        reason = None
        if bound is None:
            finite.decide(queries, finite.Decider(
                ("spot",), trace, on_answer=lambda f, a: got.__setitem__(to_spot(f), a)))
        else:
            def on_sat(msg: Mapping[str, Any]) -> None:
                text, a = msg["sat"]
                got[str(text)] = None if a is None else bool(a)

            reason = _child({"kind": "finite", "queries": tuple(queries), "trace": trace,
                             "memory_mb": bounds.worker_memory_mb}, bounds,
                            t0 + bound, bound, "sat", on_sat,
                            lambda: f"{len(got)} satisfiability questions answered")
        status["spot"] = RouteStatus("spot", "finished" if reason is None else "not finished",
                                     time.monotonic() - t0, bound, len(got), None, reason)

    thread = None
    if "spot" in routes:
        if bounds.timeout_s["spot"] is not None and "own" in routes:
            thread = threading.Thread(target=spot_side, daemon=True)
            thread.start()
        else:
            spot_side()
    if "own" in routes:
        bound = bounds.timeout_s["own"]
        t0 = time.monotonic()
        got = answers["own"]
        d = finite.Decider(("own",), trace, deadline=None if bound is None else t0 + bound,
                           on_answer=lambda f, a: got.__setitem__(to_spot(f), a))
        reason = None
        try:
            finite.decide(queries, d)
        except NotFinished as exc:
            reason = exc.reason
        for w in d.warnings:  # said by the own route alone; Spot may answer for it
            warnings.append(w.replace("the verdict stays inconclusive",
                                      "Spot's answer is used where it gave one")
                            if "spot" in routes else w)
        status["own"] = RouteStatus("own", "finished" if reason is None else "not finished",
                                    time.monotonic() - t0, bound, len(got), None, reason)
    if thread is not None:
        thread.join()
    merged: dict[str, bool | None] = {}
    for r in ("own", "spot"):  # Spot's answer wins where both gave one (they agree)
        for text, a in answers.get(r, {}).items():
            if a is not None or text not in merged:
                merged[text] = a
    mine, theirs = answers.get("own", {}), answers.get("spot", {})
    for text in mine.keys() & theirs.keys():
        a, b = theirs[text], mine[text]
        if a is not None and b is not None and a != b:
            raise RouteDisagreement(
                f"Spot says {text} is {'' if a else 'un'}satisfiable, the own tableau says "
                f"it is {'' if b else 'un'}satisfiable (deciding the verdict of the finite "
                f"trace {trace})", file=trace)
    found, phi = finite.decide(queries, finite.Decider(routes, trace, preset=merged))
    return FiniteResult(found, phi, status, warnings)


def _child_env() -> dict[str, str]:
    """Return the child's environment: this process's pid, and the path of ``monitors``."""
    env = dict(os.environ)
    env[PARENT_ENV] = str(os.getpid())
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH")
                                else "")
    return env


def _spot_child(jobs: list[Job], bounds: Bounds, method: str, deadline: float,
                bound: float, verdicts: dict[Key, bool]) -> str | None:
    """Run :func:`decide_spot` in a child until ``deadline``; return why it stopped, or None."""
    def on_verdict(msg: Mapping[str, Any]) -> None:
        j, i, v = msg["verdict"]
        verdicts[(int(j), int(i))] = bool(v)

    return _child({"kind": "lasso", "jobs": jobs, "max_states": bounds.max_product_states,
                   "method": method, "memory_mb": bounds.worker_memory_mb},
                  bounds, deadline, bound, "verdict", on_verdict,
                  lambda: f"{len(verdicts)} of {_total(jobs)} decisions taken")


def _child(task: dict[str, Any], bounds: Bounds, deadline: float, bound: float, key: str,
           on_message: Callable[[Mapping[str, Any]], None],
           progress: Callable[[], str]) -> str | None:
    """Run ``task`` in a Spot worker until ``deadline``; return why it stopped, or None.

    Every message with ``key`` goes to ``on_message``; ``progress`` says how
    far the worker got, for the reason of a route cut off at its bound.
    """
    payload = pickle.dumps(task, protocol=pickle.HIGHEST_PROTOCOL)
    with tempfile.TemporaryFile() as errfile:
        proc = subprocess.Popen([sys.executable, "-m", "monitors.spot_worker"],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=errfile, env=_child_env(), start_new_session=True)
        assert proc.stdin is not None and proc.stdout is not None

        def feed() -> None:
            assert proc.stdin is not None
            try:
                proc.stdin.write(payload)
                proc.stdin.close()
            except (BrokenPipeError, OSError):  # the child is gone (killed, or failed)
                pass

        writer = threading.Thread(target=feed, daemon=True)
        writer.start()
        reason: str | None = None
        done = False
        buf = b""
        fd = proc.stdout.fileno()
        try:
            while not done:
                left = deadline - time.monotonic()
                if left <= 0:
                    reason = f"did not finish within its bound of {bound:g} s ({progress()})"
                    break
                ready, _, _ = select.select([fd], [], [], left)
                if not ready:
                    continue
                chunk = os.read(fd, 1 << 16)
                if not chunk:  # the child ended without saying "done"
                    proc.wait()
                    errfile.seek(0)
                    tail = errfile.read().decode(errors="replace").strip().splitlines()[-3:]
                    reason = (f"the Spot worker ended with code {proc.returncode} "
                              f"({' / '.join(tail) or 'no message'})")
                    if "bad_alloc" in reason or "MemoryError" in reason:
                        reason += (f"; its memory is bounded to {bounds.worker_memory_mb} MiB "
                                   "(monitors.bounds.Bounds.worker_memory_mb)")
                    break
                buf += chunk
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    msg = json.loads(line)
                    if key in msg:
                        on_message(msg)
                    elif "not_finished" in msg:
                        reason, done = str(msg["not_finished"]), True
                    elif "error" in msg:
                        reason, done = f"the Spot route failed: {msg['error']}", True
                    elif "done" in msg:
                        done = True
        finally:
            _reap(proc)
            writer.join(timeout=5)
            proc.stdout.close()
    return reason


def _reap(proc: subprocess.Popen[bytes]) -> None:
    """Kill ``proc``'s session if it still runs, and wait for it."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            proc.kill()
    proc.wait()


def _worker_main() -> int:
    """Run as ``python -m monitors.spot_worker``: read the jobs, write verdicts as JSON lines."""
    _die_with_parent()
    out = sys.stdout.buffer

    def say(msg: dict[str, Any]) -> None:
        out.write(json.dumps(msg).encode() + b"\n")
        out.flush()

    try:
        task = pickle.loads(sys.stdin.buffer.read())  # noqa: S301 - from our own parent
        _limit_memory(int(task["memory_mb"]))
        if task["kind"] == "finite":
            finite.decide(task["queries"], finite.Decider(
                ("spot",), task["trace"],
                on_answer=lambda f, a: say({"sat": [to_spot(f), a]})))
        else:
            decide_spot(task["jobs"], task["max_states"], task["method"],
                        lambda j, i, v: say({"verdict": [j, i, v]}))
    except NotFinished as exc:
        say({"not_finished": exc.reason})
        return 0
    except Exception as exc:  # noqa: BLE001 - reported to the parent as the route's failure
        say({"error": f"{type(exc).__name__}: {exc}"})
        return 1
    say({"done": True})
    return 0


def _limit_memory(mb: int) -> None:
    """Bound this process's address space to ``mb`` MiB (where the platform allows it)."""
    try:
        import resource

        limit = mb * 2**20
        _, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    except (ImportError, ValueError, OSError):  # not POSIX: the time bound still holds
        pass


def _die_with_parent() -> None:
    """Ask Linux to kill this process when its parent dies; exit if it is already gone."""
    parent = os.environ.get(PARENT_ENV)
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not Linux: the parent still kills us at its deadline
        pass
    if parent is not None and str(os.getppid()) != parent:
        os._exit(1)
