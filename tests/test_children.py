"""Worker processes can run the limited translation, and no child outlives its parent."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time
from pathlib import Path

import pytest

from ltlreact import children
from ltlreact.logic import spot_adapter
from ltlreact.manager.workers import WorkerPool
from ltlreact.problem import PlanRequest, problem_from_spec
from ltlreact.spec import load_spec

DATA = Path(__file__).parent / "data"
LARGE = "F a & F b & F c & F d & G(a -> X(!a U b))"


def test_the_formula_takes_the_limited_translation() -> None:
    # the manager plans FG(phi) of the reduced spec
    assert spot_adapter.formula_size(f"FG({LARGE})") > spot_adapter.SUBPROCESS_SIZE


def test_a_planner_worker_translates_a_large_formula() -> None:
    problem = problem_from_spec(load_spec(DATA / "one-robot-large.yaml"))
    pool = WorkerPool(problem, workers=1, groups=("omega1",))
    try:
        pool.submit(1, PlanRequest(group="omega1", robots=("r1",), starts=((0, 0),),
                                   formula=f"FG({LARGE})",
                                   locations=(), engine="fast"))
        out = pool.result(1)
    finally:
        pool.close()
    assert out.kind == "ok", out.message
    assert out.joint_suffix


def _translate_in_child(conn: object) -> None:  # pragma: no cover - runs in a child
    try:
        b = spot_adapter.translate(f"FG({LARGE})")
        conn.send(("ok", b.num_states))  # type: ignore[attr-defined]
    except BaseException as exc:  # noqa: BLE001
        conn.send(("error", repr(exc)))  # type: ignore[attr-defined]


def test_a_child_of_a_child_translates() -> None:
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = children.start(ctx, _translate_in_child, (child,))
    assert parent.poll(60)
    status, payload = parent.recv()
    proc.join(10)
    assert status == "ok", payload
    assert payload >= 1


def _sleeper_parent(conn: object) -> None:  # pragma: no cover - runs in a child
    ctx = mp.get_context("fork")
    grandchild = children.start(ctx, time.sleep, (60,))
    conn.send(grandchild.pid)  # type: ignore[attr-defined]
    time.sleep(60)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as f:  # a zombie is dead but not yet reaped
        return f.read().split(") ")[1][0] != "Z"


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="needs Linux /proc")
def test_a_grandchild_dies_with_its_killed_parent() -> None:
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = children.start(ctx, _sleeper_parent, (child,))
    assert parent.poll(30)
    grandchild = parent.recv()
    assert _alive(grandchild)
    assert proc.pid is not None
    os.kill(proc.pid, signal.SIGKILL)
    proc.join(10)
    deadline = time.monotonic() + 10
    while _alive(grandchild) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(grandchild)


def _report_pdeathsig(conn: object) -> None:  # pragma: no cover - runs in a child
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    sig = ctypes.c_int(0)
    libc.prctl(2, ctypes.byref(sig), 0, 0, 0)   # PR_GET_PDEATHSIG
    conn.send(sig.value)  # type: ignore[attr-defined]


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="needs Linux prctl")
def test_a_child_has_the_parent_death_signal_set() -> None:
    # what a fuzz worker gets (ltlreact.fuzz starts its workers through children.start)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = children.start(ctx, _report_pdeathsig, (child,), name="ltlreact-fuzz")
    assert parent.poll(30)
    assert parent.recv() == signal.SIGKILL
    proc.join(10)
