"""A fuzzing campaign of the closed loop: Hypothesis schedules in, monitor verdicts out.

Each example is an admissible environment schedule (:mod:`ltlreact.testing`)
run through the closed loop (:func:`ltlreact.sim.simulate`); the resulting
trace is judged by the independent monitor (:mod:`monitors`, both routes,
which must agree) and its safety monitors. An example fails when Phi is
violated, a robot-side safety monitor fires, the two routes disagree, or the
schedule turns out inadmissible (a bug of the strategy, reported as such).
This tests Theorem III.3 of Singh & Saha instead of trusting it.

Parallelism: ``jobs`` independent Hypothesis runs, one per worker process,
with seeds derived from the campaign's seed, sharing one
:class:`~hypothesis.database.DirectoryBasedExampleDatabase` in ``DIR/hypothesis``
(so a rerun replays past failures first); a worker that finds a failure shrinks
it itself. Every finished example is written atomically to
``DIR/results/``; the shrunk counterexample goes to ``DIR/counterexample.yaml``
(an event file ``ltlreact simulate SPEC --events`` replays) with its run
directory ``DIR/counterexample/`` and ``DIR/counterexample.json``.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing as mp
import os
import platform
import queue
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ltlreact import children
from ltlreact.errors import InternalError, LtlreactError
from ltlreact.fileio import write_atomic
from ltlreact.planner import PlannerCache
from ltlreact.sim import DEFAULT_ENGINE, LoopConfig, Schedule, simulate
from monitors.safety import ENVIRONMENT_KINDS as _MONITOR_ENVIRONMENT_KINDS

__all__ = ["FuzzConfig", "Judgement", "CampaignResult", "judge", "run_campaign",
           "worker_seed", "ENVIRONMENT_KINDS", "SCHEDULE_KINDS"]

#: Monitor findings about the events (not the robots): the monitor's own set.
ENVIRONMENT_KINDS = _MONITOR_ENVIRONMENT_KINDS
#: The schedule classes of ``--schedules``.
SCHEDULE_KINDS = ("finite", "periodic", "both")


@dataclass(frozen=True)
class FuzzConfig:
    """One campaign: spec, budget, seed, policy, schedule class, workers, output directory."""

    spec: str
    out: str
    examples: int = 100
    seed: int = 0
    policy: str = "wait"
    schedules: str = "both"
    jobs: int = 1
    steps: int = 500
    engine: str | None = None
    plan_latency: int = 1
    max_events: int = 8
    keep_going: bool = False
    #: How far a run's horizon may grow past ``steps`` so that its lasso closes (the
    #: simulator sizes it from the plans: docs/closed-loop.md, "Lasso detection").
    max_steps: int = 20_000

    def __post_init__(self) -> None:
        if self.examples < 1 or self.jobs < 1 or self.steps < 1:
            raise LtlreactError(f"examples={self.examples}, jobs={self.jobs}, "
                                f"steps={self.steps} must all be >= 1",
                                hint="pass positive budgets")
        if self.schedules not in SCHEDULE_KINDS:
            raise LtlreactError(f"unknown schedule class {self.schedules!r}",
                                hint=f"use one of {', '.join(SCHEDULE_KINDS)}")
        if self.policy not in ("wait", "preempt"):
            raise LtlreactError(f"unknown policy {self.policy!r}", hint="use wait or preempt")


@dataclass(frozen=True)
class Judgement:
    """The monitor's judgement of one closed-loop run."""

    verdict: str
    failures: tuple[str, ...]
    queries: dict[str, str] = field(default_factory=dict)
    steps: int = 0
    loop_start: int | None = None

    @property
    def failed(self) -> bool:
        """Return whether the run is a counterexample."""
        return bool(self.failures)


def worker_seed(seed: int, worker: int) -> int:
    """Return the Hypothesis seed of ``worker`` in a campaign seeded ``seed``.

    >>> worker_seed(0, 0) != worker_seed(0, 1)
    True
    """
    digest = hashlib.sha256(f"ltlreact-fuzz:{seed}:{worker}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def judge(mspec: Any, result: Any) -> Judgement:
    """Judge a :class:`~ltlreact.sim.RunResult` with the independent monitor (both routes)."""
    import monitors
    lines = [json.dumps(r, default=list) for r in result.trace_lines()]
    trace = monitors.parse_trace(lines, mspec, path="<fuzz trace>")
    failures: list[str] = []
    try:
        report = monitors.check(mspec, trace, route="both")
    except monitors.RouteDisagreement as exc:
        return Judgement("disagreement", (f"route disagreement: {exc}",), steps=trace.n,
                         loop_start=trace.loop_start)
    queries = {q.name: q.verdict for q in report.queries}
    if report.verdict == "violated":
        bad = [q for q in report.queries if q.verdict == "violated"]
        failures += [f"{q.name} violated: {q.explanation or q.formula}" for q in bad]
    robot = list(report.safety)             # the monitor keeps the two apart (docs/monitor.md)
    env = list(report.environment)
    failures += [f"safety ({v.kind}) at step {v.step}: {v.message}" for v in robot]
    failures += [f"inadmissible schedule (strategy bug) at step {v.step}: {v.message}"
                 for v in env]
    failures += [f"inadmissible schedule (strategy bug) at step {e['step']}: {e['why']}"
                 for e in result.events if e.get("type") == "assumption-broken"]
    return Judgement(report.verdict, tuple(failures), queries, trace.n, trace.loop_start)


@dataclass
class CampaignResult:
    """What a campaign found: counts, the slowest cases, the counterexample if any."""

    config: FuzzConfig
    examples: int
    shrink_runs: int
    events: int
    verdicts: dict[str, int]
    slowest: list[dict[str, Any]]
    counterexample: dict[str, Any] | None
    wall_s: float
    interrupted: bool = False
    workers: list[dict[str, Any]] = field(default_factory=list)

    @property
    def inconclusive(self) -> int:
        """Return how many examples ended without a verdict (no lasso within the horizon)."""
        return int(self.verdicts.get("inconclusive", 0))

    @property
    def exit_code(self) -> int:
        """Return the exit code of docs/cli.md.

        1 when a counterexample was found, 130 when interrupted, 3 when some
        example did not conclude (a campaign that cannot conclude proves
        nothing about those examples), else 0.
        """
        if self.counterexample:
            return 1
        if self.interrupted:
            return 130
        return 3 if self.inconclusive else 0

    def summary(self) -> dict[str, Any]:
        """Return the campaign summary (``DIR/summary.json``)."""
        import hypothesis
        per_min = self.examples / self.wall_s * 60 if self.wall_s > 0 else None
        return {"config": asdict(self.config), "examples": self.examples,
                "shrink_runs": self.shrink_runs, "events": self.events,
                "verdicts": self.verdicts, "slowest": self.slowest,
                "counterexample": self.counterexample, "wall_s": round(self.wall_s, 3),
                "examples_per_min": round(per_min, 1) if per_min else None,
                "interrupted": self.interrupted, "workers": self.workers,
                "python": platform.python_version(), "hypothesis": hypothesis.__version__}


# --------------------------------------------------------------------------- worker


class _Counterexample(AssertionError):
    """Raised inside the Hypothesis test when the monitor rejects a run."""


def _event_file_text(config: FuzzConfig, schedule: Schedule, why: list[str]) -> str:
    head = [f"# Counterexample found by: ltlreact fuzz {config.spec} --seed {config.seed} "
            f"--policy {config.policy} --schedules {config.schedules}",
            f"# Replay: ltlreact simulate {config.spec} --events counterexample.yaml "
            f"--policy {config.policy} --steps {config.steps} --out run",
            "# Why it fails (monitor):"]
    head += [f"#   {w}" for w in why[:10]]
    body = yaml.safe_dump(schedule.to_json(), sort_keys=False, default_flow_style=None)
    return "\n".join(head) + "\n" + body


def _run_worker(config: FuzzConfig, index: int, budget: int, report: Callable[[dict[str, Any]],
                None], plan_fn: Any = None) -> dict[str, Any]:
    """Run one Hypothesis campaign of ``budget`` examples; return the worker's outcome."""
    from hypothesis import HealthCheck, Phase, Verbosity, given, seed, settings
    from hypothesis.database import DirectoryBasedExampleDatabase

    import monitors
    from ltlreact.spec import load_spec
    from ltlreact.testing import environment_model, schedules

    out = Path(config.out)
    spec = load_spec(config.spec)
    mspec = monitors.load_spec(config.spec)
    model = environment_model(spec)
    from ltlreact.problem import problem_from_spec
    problem = problem_from_spec(spec)
    # one worker's caches, shared by its examples: plan outcomes and the planner's translations
    cache: dict[Any, Any] = {}
    planner_cache = PlannerCache()
    loop = LoopConfig(policy=config.policy, seed=config.seed, steps=config.steps,
                      max_steps=max(config.steps, config.max_steps),
                      engine=config.engine or DEFAULT_ENGINE, workers=0,
                      plan_latency=config.plan_latency)
    state: dict[str, Any] = {"n": 0, "shrink": 0, "fail": None}
    strategy = schedules(spec, config.schedules, model=model)

    def prop(schedule: Schedule) -> None:
        t0 = time.perf_counter()
        res = simulate(problem, schedule, loop, plan_fn=plan_fn, cache=cache,
                       planner_cache=planner_cache)
        j = judge(mspec, res)
        wall = time.perf_counter() - t0
        shrinking = state["fail"] is not None
        state["shrink" if shrinking else "n"] += 1
        rec = {"worker": index, "example": state["n"], "phase": "shrink" if shrinking else
               "generate", "events": len(schedule.events), "repeat": schedule.repeat,
               "verdict": j.verdict, "failures": list(j.failures), "steps": j.steps,
               "loop_start": j.loop_start, "wall_s": round(wall, 4),
               "schedule": schedule.to_json()}
        name = f"w{index}-{'s' if shrinking else 'g'}{state['shrink' if shrinking else 'n']:06d}"
        write_atomic(out / "results" / f"{name}.json", json.dumps(rec) + "\n")
        report({"kind": "example", **rec})
        if j.failed and config.keep_going:
            best = state.get("worst")
            if best is None or len(schedule.events) < len(best[0].events):
                state["worst"] = (schedule, j, res)
        elif j.failed:
            state["fail"] = (schedule, j, res)
            raise _Counterexample("; ".join(j.failures))

    # the database key: this property, this spec, policy and schedule class
    key = f"{mspec.sha256}:{config.policy}:{config.schedules}:{config.steps}".encode()
    prop._hypothesis_internal_add_digest = key  # type: ignore[attr-defined]
    # @seed turns the database off; the settings applied after it turn it back on
    (out / "hypothesis").mkdir(parents=True, exist_ok=True)
    test = settings(database=DirectoryBasedExampleDatabase(str(out / "hypothesis")),
                    max_examples=budget, deadline=None, verbosity=Verbosity.quiet,
                    suppress_health_check=list(HealthCheck), report_multiple_bugs=False,
                    phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.target,
                            Phase.shrink], print_blob=False)(
        seed(worker_seed(config.seed, index))(given(strategy)(prop)))
    outcome: dict[str, Any] = {"worker": index, "seed": worker_seed(config.seed, index)}
    try:
        test()
    except _Counterexample:
        pass
    outcome.update(examples=state["n"], shrink_runs=state["shrink"])
    found = state["fail"] or state.get("worst")
    if found is not None:
        schedule, j, res = found
        wdir = out / "workers" / f"w{index}"
        write_atomic(wdir / "counterexample.yaml",
                     _event_file_text(config, schedule, list(j.failures)))
        res.write(wdir / "counterexample")
        outcome["counterexample"] = {"events": len(schedule.events), "repeat": schedule.repeat,
                                     "failures": list(j.failures), "steps": j.steps,
                                     "last_step": schedule.events[-1].step
                                     if schedule.events else 0, "dir": str(wdir)}
    return outcome


# --------------------------------------------------------------------------- campaign


def _budgets(total: int, jobs: int) -> list[int]:
    return [total // jobs + (1 if i < total % jobs else 0) for i in range(jobs)]


def _collect(config: FuzzConfig, outcomes: list[dict[str, Any]], wall: float,
             interrupted: bool) -> CampaignResult:
    out = Path(config.out)
    recs = []
    for p in sorted((out / "results").glob("*.json")) if (out / "results").exists() else ():
        try:
            recs.append(json.loads(p.read_text()))
        except (OSError, ValueError):
            continue
    gen = [r for r in recs if r["phase"] == "generate"]
    verdicts: dict[str, int] = {}
    for r in gen:
        verdicts[r["verdict"]] = verdicts.get(r["verdict"], 0) + 1
    slowest = sorted(gen, key=lambda r: -r["wall_s"])[:5]
    slow = [{k: r[k] for k in ("worker", "example", "events", "repeat", "steps", "verdict",
                               "wall_s")} for r in slowest]
    found = [o["counterexample"] for o in outcomes if o.get("counterexample")]
    cex = None
    if found:
        best = min(found, key=lambda c: (c["events"], c["last_step"], c["steps"]))
        src = Path(best["dir"])
        shutil.copyfile(src / "counterexample.yaml", out / "counterexample.yaml")
        if (out / "counterexample").exists():
            shutil.rmtree(out / "counterexample")
        shutil.copytree(src / "counterexample", out / "counterexample")
        cex = {**best, "file": str(out / "counterexample.yaml"),
               "trace": str(out / "counterexample" / "trace.jsonl")}
        write_atomic(out / "counterexample.json", json.dumps(cex, indent=2) + "\n")
    return CampaignResult(config=config, examples=len(gen),
                          shrink_runs=len(recs) - len(gen),
                          events=sum(r["events"] for r in gen), verdicts=verdicts,
                          slowest=slow, counterexample=cex, wall_s=wall,
                          interrupted=interrupted, workers=outcomes)


def _child(config: FuzzConfig, index: int, budget: int, q: Any, plan_fn: Any) -> None:
    try:
        outcome = _run_worker(config, index, budget, q.put, plan_fn)
        q.put({"kind": "end", "outcome": outcome})
    except KeyboardInterrupt:
        q.put({"kind": "end", "outcome": {"worker": index, "interrupted": True}})
    except BaseException as exc:  # reported to the parent, which raises it
        q.put({"kind": "error", "worker": index, "error": f"{type(exc).__name__}: {exc}"})


def run_campaign(config: FuzzConfig, *, progress: Callable[[dict[str, Any]], None] | None = None,
                 plan_fn: Any = None) -> CampaignResult:
    """Run the campaign ``config`` and write ``DIR/summary.json``; return its result.

    ``progress`` gets every finished example's record; ``plan_fn`` replaces the
    planner (fault injection in tests). ``jobs == 1`` runs in this process;
    otherwise ``jobs`` forked workers run. A Ctrl-C stops the workers, keeps the
    database and the finished results, and returns an ``interrupted`` result.
    """
    out = Path(config.out)
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("counterexample.yaml", "counterexample.json"):
        if (out / stale).exists():
            os.unlink(out / stale)
    if (out / "results").exists():
        shutil.rmtree(out / "results")
    if (out / "workers").exists():
        shutil.rmtree(out / "workers")
    t0 = time.perf_counter()
    report = progress or (lambda rec: None)
    outcomes: list[dict[str, Any]] = []
    interrupted = False
    budgets = _budgets(config.examples, config.jobs)
    if config.jobs == 1:
        try:
            outcomes.append(_run_worker(config, 0, budgets[0], report, plan_fn))
        except KeyboardInterrupt:
            interrupted = True
    else:
        ctx = mp.get_context("fork")
        q = ctx.Queue()
        # not daemons: a campaign's planner must be able to start Spot's limited translation
        procs = [children.start(ctx, _child, (config, i, b, q, plan_fn), name="ltlreact-fuzz")
                 for i, b in enumerate(budgets)]
        errors: list[str] = []
        try:
            ended = 0
            while ended < len(procs):
                try:
                    msg = q.get(timeout=0.5)
                except queue.Empty:
                    if not any(p.is_alive() for p in procs):
                        break
                    continue
                if msg["kind"] == "example":
                    report(msg)
                elif msg["kind"] == "end":
                    ended += 1
                    outcomes.append(msg["outcome"])
                    interrupted |= bool(msg["outcome"].get("interrupted"))
                else:
                    ended += 1
                    errors.append(f"worker {msg['worker']}: {msg['error']}")
        except KeyboardInterrupt:
            interrupted = True
        finally:
            for p in procs:
                p.join(timeout=5 if not interrupted else 2)
                if p.is_alive():
                    p.terminate()
                    p.join()
        if errors and not interrupted:
            raise InternalError("fuzz worker failed: " + "; ".join(errors),
                                hint="rerun with --jobs 1 to see the error in this process, "
                                     "and report it")
    result = _collect(config, sorted(outcomes, key=lambda o: o["worker"]),
                      time.perf_counter() - t0, interrupted)
    write_atomic(out / "summary.json", json.dumps(result.summary(), indent=2, default=list)
                 + "\n")
    return result
