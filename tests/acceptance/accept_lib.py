"""The acceptance suite's machinery: the installed command, ``cli``, the examples.

Every command is a subprocess of the installed console script (found next to
``sys.executable``, i.e. in the venv's ``bin/``) or of ``python -m monitors``,
with its default flags (no ``--workers``: the default two planner worker
processes), its output piped, and absolute spec paths, so that each rule of
docs/cli.md is checked the way a script would meet it.

The expensive commands (``run`` and ``simulate`` of every example, and the
``monitor``/``report`` of each simulated run) are done once per session by
:class:`Runner`, which starts all the ones the selected tests need in two
background threads as soon as the session starts; tests wait for the result
they read. Each command has a timeout; one that does not finish in it fails
its test (the process group is killed, planner workers included).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
EXAMPLES = REPO / "examples"
DATA = HERE / "data"
BIN = Path(sys.executable).parent
LTLREACT = BIN / "ltlreact"
POLICIES = ("wait", "preempt")

SURVEILLANCE = EXAMPLES / "surveillance" / "spec.yaml"
WAREHOUSE = EXAMPLES / "warehouse" / "spec.yaml"
REGRESSIONS = EXAMPLES / "regressions"
SCALABILITY = EXAMPLES / "scalability"

#: Seconds for a command that should take a few seconds (check, plan, errors).
QUICK = 90.0


class CommandTimeout(AssertionError):
    """A command did not finish within its timeout (its process group was killed)."""


def _exec(argv: Sequence[str], *, cwd: Path | str | None, timeout: float,
          env: Mapping[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """``subprocess.run(argv, capture_output=True, text=True, timeout=...)``, except that
    on a timeout the whole process group (the command's planner workers too) is killed."""
    argv = [str(a) for a in argv]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, text=True, cwd=cwd,
                            env=dict(env) if env is not None else None,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, err = proc.communicate()
        raise CommandTimeout(f"did not finish within {timeout:.0f} s: {' '.join(argv)}\n"
                             f"--- stdout (tail)\n{out[-2000:]}\n--- stderr (tail)\n"
                             f"{err[-2000:]}") from None
    return subprocess.CompletedProcess(argv, proc.returncode, out, err)


def cli(*args: object, cwd: Path | str | None = None,
        timeout: float = QUICK) -> subprocess.CompletedProcess[str]:
    """Run the installed ``ltlreact ARGS...`` and return the finished process."""
    return _exec([str(LTLREACT), *map(str, args)], cwd=cwd, timeout=timeout)


def monitors_cli(*args: object, cwd: Path | str | None = None,
                 timeout: float = QUICK) -> subprocess.CompletedProcess[str]:
    """Run ``python -m monitors ARGS...`` (the monitor without the planner)."""
    return _exec([sys.executable, "-m", "monitors", *map(str, args)], cwd=cwd,
                 timeout=timeout)


def bash(script: str, *, cwd: Path | str | None = None,
         timeout: float = QUICK) -> subprocess.CompletedProcess[str]:
    """Run ``bash -c SCRIPT`` (no ``pipefail``), with the venv's ``bin`` first on PATH."""
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    return _exec(["bash", "-c", script], cwd=cwd, timeout=timeout, env=env)


def show(proc: subprocess.CompletedProcess[str]) -> str:
    """A failure message: the command, its exit code, and the tails of its output."""
    cmd = " ".join(proc.args) if isinstance(proc.args, list) else str(proc.args)
    return (f"\n$ {cmd}\nexit {proc.returncode}\n--- stdout (tail)\n{proc.stdout[-3000:]}"
            f"\n--- stderr (tail)\n{proc.stderr[-3000:]}")


def no_traceback(proc: subprocess.CompletedProcess[str]) -> None:
    """Assert that neither stream carries a Python traceback."""
    for name, text in (("stderr", proc.stderr), ("stdout", proc.stdout)):
        assert "Traceback (most recent call last)" not in text, f"traceback on {name}" + show(proc)


def one_json(proc: subprocess.CompletedProcess[str]) -> Any:
    """Parse stdout as exactly one JSON value (docs/cli.md: ``--json`` prints one object)."""
    try:
        return json.loads(proc.stdout)
    except json.JSONDecodeError as exc:
        raise AssertionError(f"stdout is not one JSON value: {exc}" + show(proc)) from None


def omegas(n: int) -> list[str]:
    """``['omega1', ..., 'omegaN']``: the names of creategroup's groups (docs/cli.md)."""
    return [f"omega{i}" for i in range(1, n + 1)]


# --------------------------------------------------------------------------- the examples

BOTH_FORMATS = {"wait": ("text", "json"), "preempt": ("text", "json")}
#: A spec without events never re-plans, so ``wait`` and ``preempt`` run the same
#: closed loop; the expensive Table III rows run ``run`` once per policy, in text
#: under ``wait`` and with ``--json`` under ``preempt`` (tests/acceptance/README.md).
ONE_FORMAT = {"wait": ("text",), "preempt": ("json",)}


@dataclass(frozen=True)
class Case:
    """One example: a spec (and event file), its documented outcome per policy.

    ``outcome``: the exit code of ``run``/``monitor`` per policy (0 Phi satisfied, 1
    violated). ``route``: the monitor route passed to ``run``, ``monitor`` and ``report``
    (``both``, the default, unless Spot's route does not finish on the example's
    formulas in the suite's time: then ``own``, and the default route is still run on
    the trace, with a short timeout, by ``test_monitor_default_route_finishes``).
    ``check_plan``: whether ``check``/``plan`` are run on the spec (the regressions
    reuse the surveillance spec, checked as its own case). ``formats``: per policy,
    which of ``run``'s outputs (text, ``--json``) are run.
    """

    id: str
    spec: Path
    events: Path | None = None
    outcome: Mapping[str, int] = field(default_factory=lambda: {"wait": 0, "preempt": 0})
    route: str = "both"
    check_plan: bool = True
    formats: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: BOTH_FORMATS)
    timeout: float = 420.0

    def event_args(self) -> list[str]:
        return ["--events", str(self.events)] if self.events is not None else []

    def route_args(self) -> list[str]:
        return [] if self.route == "both" else ["--route", self.route]


CASES: tuple[Case, ...] = (
    Case("surveillance", SURVEILLANCE),
    Case("warehouse", WAREHOUSE),
    # examples/regressions/README.md: fixed, satisfied under both policies
    Case("regression-swap-deadlock", SURVEILLANCE,
         REGRESSIONS / "surveillance-swap-deadlock.yaml", check_plan=False),
    # examples/regressions/README.md: open under preempt (phi1 violated), satisfied under wait
    Case("regression-preempt-starvation", SURVEILLANCE,
         REGRESSIONS / "surveillance-preempt-periodic-starvation.yaml",
         outcome={"wait": 0, "preempt": 1}, check_plan=False),
    # the re-run preempt/periodic campaign's counterexamples (examples/regressions/README.md):
    # phi1 starved under preempt, satisfied under wait
    *(Case(f"regression-{name}", SURVEILLANCE,
           REGRESSIONS / f"surveillance-preempt-periodic-{name}.yaml",
           outcome={"wait": 0, "preempt": 1}, check_plan=False, formats=ONE_FORMAT)
      for name in ("battery-intruder", "intruder-26", "intruder-28", "moving-intruder",
                   # the fourth round's (docs/findings.md): the same starvation
                   "b3-intruder-23", "b2-intruder-26", "b2-b3-intruder-23")),
    # the fourth round's wait counterexample (examples/regressions/README.md): under wait
    # omega1 follows a stale intruder location (follow1 violated); preempt catches it
    Case("regression-ws20-wait-stale-follow", SCALABILITY / "ws20_4+1.yaml",
         REGRESSIONS / "ws20_4+1-wait-periodic-stale-follow.yaml",
         outcome={"wait": 1, "preempt": 0}, check_plan=False, formats=ONE_FORMAT),
    # the fourth round's ws40_8+2 counterexample (examples/regressions/README.md): under
    # preempt patrol1 starves (a joint lasso); under wait the run closes on its parts'
    # lassos (lasso-parts) and the monitor decides it satisfied (once inconclusive, exit 3)
    Case("regression-ws40-preempt-starvation", SCALABILITY / "ws40_8+2.yaml",
         REGRESSIONS / "ws40_8+2-preempt-periodic-starvation.yaml",
         outcome={"wait": 0, "preempt": 1}, check_plan=False, formats=ONE_FORMAT),
    # examples/scalability/*.yaml: the Table III rows, no event file (no sensor changes)
    Case("ws20_4+1", SCALABILITY / "ws20_4+1.yaml", formats=ONE_FORMAT),
    Case("ws20_8+2", SCALABILITY / "ws20_8+2.yaml", formats=ONE_FORMAT),
    # WS 40: patrol_uav has 16 F conjuncts; the default route (both) finishes on it since
    # the Spot route skips its prefix-independence shortcut on large formulas
    Case("ws40_4+1", SCALABILITY / "ws40_4+1.yaml", formats=ONE_FORMAT),
    Case("ws40_8+2", SCALABILITY / "ws40_8+2.yaml", formats=ONE_FORMAT),
    Case("ws40_12+4", SCALABILITY / "ws40_12+4.yaml", formats=ONE_FORMAT),
    # examples/scalability/stretch: past the paper (60x60 16+6, 80x80 24+8), about 10-20 s
    # per run
    Case("ws60_16+6", SCALABILITY / "stretch" / "ws60_16+6.yaml", formats=ONE_FORMAT),
    Case("ws80_24+8", SCALABILITY / "stretch" / "ws80_24+8.yaml", formats=ONE_FORMAT),
    # our own: 6x6 grid, 2 UGVs + 1 UAV, 3 queries, one formula of > 20 syntax nodes
    Case("grid6", DATA / "grid6.yaml"),
    Case("one-robot-large", REPO / "tests" / "data" / "one-robot-large.yaml"),
)
BY_ID = {c.id: c for c in CASES}

#: Seconds the default route (both) gets on a trace of a case whose route is ``own``;
#: probed on these cases' ``wait`` traces (a finite one and a lasso).
DEFAULT_ROUTE_TIMEOUT = 45.0
DEFAULT_ROUTE_PROBES = ("ws40_4+1", "ws40_12+4")


def _attempt(fn: Callable[[], subprocess.CompletedProcess[str]],
             times: list[tuple[str, float, str]] | None = None, label: str = "") -> Any:
    """The finished process, or the :class:`CommandTimeout` it raised (kept for the test);
    ``(label, wall seconds, exit code or 'timeout')`` is appended to ``times``."""
    t0 = time.perf_counter()
    try:
        out: Any = fn()
        code = str(out.returncode)
    except CommandTimeout as exc:
        out, code = exc, "timeout"
    if times is not None:
        times.append((label, time.perf_counter() - t0, code))
    return out


def result(value: Any) -> subprocess.CompletedProcess[str]:
    """A process recorded by :class:`Runner`; a recorded timeout fails the reading test."""
    if isinstance(value, BaseException):
        raise value
    return value


class Runner:
    """The session's shared, memoised runs of the examples, prefetched in two threads.

    ``run(case, policy, fmt)``: the CompletedProcess of ``ltlreact run`` (``fmt`` text or
    json). ``sim(case, policy)``: a dict with ``dir`` and the processes ``simulate``,
    ``monitor`` (route ``case.route``), for ``wait`` also ``report``, and for the cases
    of :data:`DEFAULT_ROUTE_PROBES` also ``monitor-default`` (no ``--route``, timeout
    :data:`DEFAULT_ROUTE_TIMEOUT`), run in that order on the simulated run directory.
    """

    def __init__(self, root: Path) -> None:
        self.root = root
        self.cwd = root / "cwd"  # every command runs from here, outside the repository
        self.cwd.mkdir(parents=True, exist_ok=True)
        self._pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="acceptance")
        self._jobs: dict[tuple[str, str, str], Future[Any]] = {}
        self._lock = threading.Lock()
        #: (case and command, wall seconds, exit code): printed by ``pytest -v``
        self.times: list[tuple[str, float, str]] = []

    # directories
    def run_dir(self, case: Case, policy: str, fmt: str = "text") -> Path:
        return self.root / f"{case.id}-run-{policy}-{fmt}"

    def sim_dir(self, case: Case, policy: str) -> Path:
        return self.root / f"{case.id}-sim-{policy}"

    def report_dir(self, case: Case) -> Path:
        return self.root / f"{case.id}-report"

    # the commands
    def _run(self, case: Case, policy: str, fmt: str) -> Any:
        args: list[object] = ["run", case.spec, *case.event_args(), "--policy", policy,
                              "--out", self.run_dir(case, policy, fmt), *case.route_args()]
        if fmt == "json":
            args.append("--json")
        return _attempt(lambda: cli(*args, cwd=self.cwd, timeout=case.timeout), self.times,
                        f"{case.id}: run --policy {policy}" + (" --json" if fmt == "json" else ""))

    def _sim(self, case: Case, policy: str) -> dict[str, Any]:
        out = self.sim_dir(case, policy)
        res: dict[str, Any] = {"dir": out}
        res["simulate"] = _attempt(lambda: cli(
            "simulate", case.spec, *case.event_args(), "--policy", policy, "--out", out,
            cwd=self.cwd, timeout=case.timeout),
            self.times, f"{case.id}: simulate --policy {policy}")
        trace = out / "trace.jsonl"
        if not trace.exists():
            return res
        res["monitor"] = _attempt(lambda: cli(
            "monitor", trace, "--spec", case.spec, "--route", case.route, cwd=self.cwd,
            timeout=case.timeout),
            self.times, f"{case.id}: monitor ({policy}) --route {case.route}")
        if policy == "wait":
            res["report"] = _attempt(lambda: cli(
                "report", out, "--out", self.report_dir(case), *case.route_args(),
                cwd=self.cwd, timeout=case.timeout), self.times, f"{case.id}: report (wait)")
            if case.id in DEFAULT_ROUTE_PROBES:
                res["monitor-default"] = _attempt(lambda: cli(
                    "monitor", trace, "--spec", case.spec, cwd=self.cwd,
                    timeout=DEFAULT_ROUTE_TIMEOUT), self.times,
                    f"{case.id}: monitor (wait), default route")
        return res

    def _submit(self, key: tuple[str, str, str], fn: Callable[[], Any]) -> Future[Any]:
        with self._lock:
            fut = self._jobs.get(key)
            if fut is None:
                fut = self._jobs[key] = self._pool.submit(fn)
            return fut

    def prefetch(self, case: Case) -> None:
        for policy in POLICIES:
            for fmt in case.formats[policy]:
                self._submit(("run", case.id, f"{policy}-{fmt}"),
                             lambda p=policy, f=fmt: self._run(case, p, f))
            self._submit(("sim", case.id, policy), lambda p=policy: self._sim(case, p))

    def run(self, case: Case, policy: str, fmt: str = "text") -> subprocess.CompletedProcess[str]:
        assert fmt in case.formats[policy], f"{case.id}: no {fmt} run under {policy}"
        self.prefetch(case)
        return result(self._jobs[("run", case.id, f"{policy}-{fmt}")].result())

    def sim(self, case: Case, policy: str) -> dict[str, Any]:
        self.prefetch(case)
        return self._jobs[("sim", case.id, policy)].result()

    def close(self) -> None:
        with self._lock:
            for fut in self._jobs.values():
                fut.cancel()
        self._pool.shutdown(wait=True)
