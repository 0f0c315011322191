"""Check 4, the manager protocol: Algorithm 1 model-checked with Spin.

Paper: Singh & Saha, Sec. III-A, Algorithm 1. The model is
``proofs/manager.pml`` (read its header); this module compiles it with Spin
and gcc under each configuration and reads pan's verdicts. What is claimed,
and why weak fairness, is in docs/theory.md ("Check 4").

Steps (``<policy>`` is ``wait`` or ``preempt``):

``<policy>/safety``
    no deadlock (pan's invalid end states) and the policy's own promise as an
    assertion: under ``wait`` a plan is replaced only after its robots finished
    one suffix loop; under ``preempt`` robots take no step of an outdated plan
    once the manager has seen the change.
``<policy>/fresh<g>``
    no lost update: ``[] (plan != env -> <> plan == env)`` for group ``g``.
``<policy>/settle<g>``
    ``<> [] (plan == env && !replan)``: once the environment stops, the group
    settles on a plan computed from the final sensor values.
``<policy>/unbounded-serve`` and ``<policy>/unbounded-settle``
    with never-ending events: ``wait`` still completes suffix loops of a
    constant query (holds); ``preempt`` can starve it (Spin must find the
    counterexample); neither settles (Spin must find the counterexample).
    These runs show the environment assumption is needed, and which policy
    degrades how without it.

Spin or gcc missing is a failed step, never a skip.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from proofs._result import FAIL, PASS, CheckResult, Step

__all__ = ["MODEL", "POLICIES", "MUTATIONS", "SpinRun", "SpinOutcome", "plan_runs",
           "run_spin", "check_protocol", "spin_version"]

#: The Promela model of Algorithm 1.
MODEL = Path(__file__).with_name("manager.pml")
POLICIES = ("wait", "preempt")
#: Flag updates the model can drop (its ``MUT_*`` switches), for the mutation tests.
MUTATIONS = ("NO_STATUS", "NO_REPLAN", "NO_READY", "NO_READY_RESET", "NO_FREE", "NO_STOP")

HOLDS = "holds"
VIOLATED = "violated"
_MAX_DEPTH = 2_000_000
_HASH_BITS = 22
_TIMEOUT = 300.0


@dataclass(frozen=True)
class SpinRun:
    """One verification run: a model configuration, a claim and the expected verdict."""

    name: str
    policy: str
    claim: str                      # "safety" or the name of an ``ltl`` block of the model
    expect: str = HOLDS
    events: int | None = 2          # None: the environment never has to stop
    claim_policy: str | None = None  # whose promise the safety run asserts (default: policy)
    mutations: frozenset[str] = field(default_factory=frozenset)

    def __post_init__(self) -> None:
        for p in (self.policy, self.claim_policy or self.policy):
            if p not in POLICIES:
                raise ValueError(f"run {self.name}: policy {p!r} is not one of {POLICIES}")
        if self.expect not in (HOLDS, VIOLATED):
            raise ValueError(f"run {self.name}: expect {self.expect!r} is not holds/violated")
        if self.events is not None and not 0 <= self.events <= 20:
            raise ValueError(f"run {self.name}: events={self.events} is outside 0..20")
        bad = set(self.mutations) - set(MUTATIONS)
        if bad:
            raise ValueError(f"run {self.name}: unknown mutations {sorted(bad)}; "
                             f"known: {', '.join(MUTATIONS)}")

    def defines(self) -> tuple[str, ...]:
        """Return the ``-D`` switches of the model for this run."""
        out: list[str] = []
        if self.policy == "preempt":
            out.append("-DPREEMPT")
        out.append("-DUNBOUNDED" if self.events is None else f"-DEVENTS={self.events}")
        if self.claim == "safety":
            out.append("-DCLAIM_" + (self.claim_policy or self.policy).upper())
        out.extend(f"-DMUT_{m}" for m in sorted(self.mutations))
        return tuple(out)


@dataclass(frozen=True)
class SpinOutcome:
    """What pan said: the verdict, whether the search was complete, and its statistics."""

    verdict: str          # holds | violated | error
    complete: bool
    states: int
    depth: int
    message: str


def spin_version() -> str | None:
    """Return Spin's version line, or None when ``spin`` is not on the PATH."""
    exe = shutil.which("spin")
    if exe is None:
        return None
    res = subprocess.run([exe, "-V"], capture_output=True, text=True, timeout=30, check=False)
    return res.stdout.strip() or res.stderr.strip()


def _tools() -> tuple[str, str]:
    spin = shutil.which("spin")
    cc = shutil.which("gcc") or shutil.which("cc")
    missing = [n for n, p in (("spin", spin), ("gcc", cc)) if p is None]
    if missing:
        raise RuntimeError(
            f"{' and '.join(missing)} not found on the PATH: the manager protocol cannot be "
            "model-checked (install with `apt-get install -y spin gcc`; scripts/setup.sh "
            "does it on fresh machines)")
    return spin, cc  # type: ignore[return-value]


def _compile(workdir: Path, defines: tuple[str, ...], safety: bool, optimize: bool) -> Path:
    spin, cc = _tools()
    workdir.mkdir(parents=True, exist_ok=True)
    model = workdir / "manager.pml"
    shutil.copyfile(MODEL, model)
    res = subprocess.run([spin, *defines, "-a", "manager.pml"], cwd=workdir,
                         capture_output=True, text=True, timeout=_TIMEOUT, check=False)
    if res.returncode != 0 or not (workdir / "pan.c").exists():
        raise RuntimeError(f"spin -a failed ({' '.join(defines)}): "
                           f"{(res.stdout + res.stderr).strip()[-500:]}")
    # small models (one event) verify in well under a second: compile them fast
    flags = ["-O2" if optimize else "-O0", "-w"]
    flags += ["-DNOCLAIM", "-DSAFETY"] if safety else ["-DNFAIR=4"]
    res = subprocess.run([cc, *flags, "-o", "pan", "pan.c"], cwd=workdir,
                         capture_output=True, text=True, timeout=_TIMEOUT, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"gcc failed on pan.c: {res.stderr.strip()[-500:]}")
    return workdir / "pan"


def _parse(out: str) -> SpinOutcome:
    m = re.search(r"errors:\s*(\d+)", out)
    states = re.search(r"(\d+) states, stored", out)
    depth = re.search(r"depth reached (\d+)", out)
    n_states = int(states.group(1)) if states else 0
    n_depth = int(depth.group(1)) if depth else 0
    complete = "max search depth too small" not in out and "out of memory" not in out.lower()
    if m is None:
        return SpinOutcome("error", False, n_states, n_depth, out.strip()[-500:])
    errors = int(m.group(1))
    if errors:
        what = re.search(r"pan:1: (.*)", out)
        return SpinOutcome(VIOLATED, complete, n_states, n_depth,
                           what.group(1).strip() if what else "error found")
    if not complete:
        return SpinOutcome("error", False, n_states, n_depth,
                           "the search was incomplete (depth or memory bound)")
    return SpinOutcome(HOLDS, True, n_states, n_depth, "no error")


def _large(run: SpinRun) -> bool:
    return run.events is None or run.events >= 2


def run_spin(run: SpinRun, workdir: Path, cache: dict[tuple[str, ...], Path] | None = None) \
        -> SpinOutcome:
    """Verify ``run`` (compiling pan under ``workdir``) and return pan's outcome."""
    safety = run.claim == "safety"
    key = (*run.defines(), "safety" if safety else "ltl")
    pan = cache.get(key) if cache is not None else None
    if pan is None:
        sub = workdir / f"build{len(cache) if cache is not None else 0}"
        pan = _compile(sub, run.defines(), safety, optimize=_large(run))
        if cache is not None:
            cache[key] = pan
    args = [str(pan), f"-m{_MAX_DEPTH}", f"-w{_HASH_BITS if _large(run) else 20}"]
    if not safety:
        args += ["-a", "-f", "-N", run.claim]
    res = subprocess.run(args, cwd=pan.parent, capture_output=True, text=True,
                         timeout=_TIMEOUT, check=False)
    return _parse(res.stdout + res.stderr)


def plan_runs(*, events: int = 2, policies: Iterable[str] = POLICIES, quick: bool = False,
              mutations: Iterable[str] = (), swap_claims: bool = False) -> tuple[SpinRun, ...]:
    """Return the runs of check 4 (``quick``: group 0 only, no unbounded runs)."""
    muts = frozenset(mutations)
    runs: list[SpinRun] = []
    groups = (0,) if quick else (0, 1)
    for pol in policies:
        other = "preempt" if pol == "wait" else "wait"
        runs.append(SpinRun(f"{pol}/safety", pol, "safety", events=events,
                            claim_policy=other if swap_claims else pol, mutations=muts))
        for g in groups:
            runs.append(SpinRun(f"{pol}/fresh{g}", pol, f"fresh{g}", events=events,
                                mutations=muts))
            runs.append(SpinRun(f"{pol}/settle{g}", pol, f"settle{g}", events=events,
                                mutations=muts))
        if not quick:
            serve_expect = HOLDS if (pol == "wait") != swap_claims else VIOLATED
            runs.append(SpinRun(f"{pol}/unbounded-serve", pol, "serve", expect=serve_expect,
                                events=None, mutations=muts))
            runs.append(SpinRun(f"{pol}/unbounded-settle", pol, "settle0", expect=VIOLATED,
                                events=None, mutations=muts))
    return tuple(runs)


def _step(run: SpinRun, workdir: Path, cache: dict[tuple[str, ...], Path]) -> Step:
    start = time.perf_counter()
    try:
        out = run_spin(run, workdir, cache)
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as exc:
        return Step(run.name, FAIL, str(exc), time.perf_counter() - start)
    stats = f"{out.states} states, depth {out.depth}"
    if out.verdict == run.expect:
        what = "holds" if run.expect == HOLDS else f"violated as expected ({out.message})"
        return Step(run.name, PASS, f"{run.claim}: {what}; {stats}", time.perf_counter() - start)
    if out.verdict == "error":
        detail = f"{run.claim}: no verdict: {out.message}"
    else:
        detail = (f"{run.claim}: expected {run.expect}, Spin says {out.verdict}"
                  f" ({out.message}); {stats}")
    return Step(run.name, FAIL, detail, time.perf_counter() - start)


def check_protocol(*, events: int = 2, policies: Iterable[str] = POLICIES, quick: bool = False,
                   mutations: Iterable[str] = (), swap_claims: bool = False,
                   only: Iterable[str] | None = None) -> CheckResult:
    """Model-check Algorithm 1 under both policies.

    ``quick`` uses one event and group 0 only; ``only`` keeps the runs of those
    names. The mutation tests pass ``mutations`` (flag updates to drop) and
    ``swap_claims`` (check each policy's promise against the other policy).
    """
    start = time.perf_counter()
    runs = plan_runs(events=1 if quick else events, policies=policies, quick=quick,
                     mutations=mutations, swap_claims=swap_claims)
    if only is not None:
        keep = set(only)
        unknown = keep - {r.name for r in runs}
        if unknown:
            raise ValueError(f"no runs named {sorted(unknown)}; runs: "
                             f"{', '.join(r.name for r in runs)}")
        runs = tuple(r for r in runs if r.name in keep)
    steps: list[Step] = []
    version = spin_version()
    steps.append(Step("spin", PASS if version else FAIL,
                      version or "spin is not installed (apt-get install -y spin)"))
    if version:
        with tempfile.TemporaryDirectory(prefix="ltlreact-proofs-") as tmp:
            cache: dict[tuple[str, ...], Path] = {}
            steps.extend(_step(r, Path(tmp), cache) for r in runs)
    return CheckResult.of("protocol", "Algorithm 1 (manager) model-checked with Spin",
                          steps, time.perf_counter() - start)
