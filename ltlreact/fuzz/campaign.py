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
import signal
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ltlreact import children
from ltlreact.errors import InternalError, LtlreactError
from ltlreact.fileio import write_atomic
from ltlreact.fuzz.campaign_dir import CampaignDir, identity_of
from ltlreact.fuzz.interrupt import InterruptGuard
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
    #: Start the campaign directory over: delete the files its manifest lists (never the
    #: example database, never a file it did not write) instead of refusing another campaign.
    fresh: bool = False
    #: How far a run's horizon may grow past ``steps`` so that its lasso closes (the
    #: simulator sizes it from the plans: docs/closed-loop.md, "Lasso detection").
    max_steps: int = 20_000
    #: Run the examples on a Dask cluster: a scheduler address (``tcp://host:8786``) or
    #: ``local`` (a LocalCluster of ``jobs`` workers); None: this machine's worker processes.
    cluster: str | None = None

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


def worker_seed(seed: int, worker: int, run: int = 1) -> int:
    """Return the Hypothesis seed of ``worker`` in run ``run`` of a campaign seeded ``seed``.

    Run 1 (a new campaign directory) is what it always was; a rerun into the same
    directory (run 2, 3, ...) explores new examples.

    >>> worker_seed(0, 0) != worker_seed(0, 1) != worker_seed(0, 0, run=2)
    True
    """
    tag = f"ltlreact-fuzz:{seed}:{worker}" + (f":run{run}" if run != 1 else "")
    digest = hashlib.sha256(tag.encode()).digest()
    return int.from_bytes(digest[:8], "big")


def judge(mspec: Any, result: Any) -> Judgement:
    """Judge a :class:`~ltlreact.sim.RunResult` with the independent monitor (both routes).

    The monitor reads the run's trace lines as ``ltlreact monitor`` reads the file: a
    joint or product lasso, or, for a run closed on its parts' own lassos, the
    ``lasso-parts`` record, on which it decides each query on its part's lasso and
    checks collisions across parts over the infinite word (docs/monitor.md).
    """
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
    #: The run's number in its campaign directory (docs/fuzzing.md, "The campaign directory").
    run: int = 1
    #: On a Dask cluster: its address, workers seen and lost, chunks resubmitted.
    cluster: dict[str, Any] | None = None

    @property
    def inconclusive(self) -> int:
        """Return how many examples ended without a verdict (no lasso within the horizon)."""
        return int(self.verdicts.get("inconclusive", 0))

    @property
    def exit_code(self) -> int:
        """Return the exit code of docs/cli.md.

        130 when interrupted (the counterexample found so far is kept), 1 when a
        counterexample was found, 3 when some
        example did not conclude (a campaign that cannot conclude proves
        nothing about those examples), else 0.
        """
        if self.interrupted:
            return 130
        if self.counterexample:
            return 1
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
                "interrupted": self.interrupted, "workers": self.workers, "run": self.run,
                "cluster": self.cluster,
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


def _database(path: Path, keep_failures: bool) -> Any:
    """Return the campaign's example database (``DIR/hypothesis``).

    ``keep_failures`` (keep-going runs): Hypothesis forgets a saved example that
    no longer *raises* when it replays it, and a keep-going run never raises, so
    its database would lose every failure it saved; this one keeps them.
    """
    from hypothesis.database import DirectoryBasedExampleDatabase

    class _CampaignDatabase(DirectoryBasedExampleDatabase):
        def delete(self, key: bytes, value: bytes) -> None:
            if keep_failures and not key.endswith((b".secondary", b".pareto")):
                return
            super().delete(key, value)

    return _CampaignDatabase(str(path))


def _save_failure(db: Any, key: bytes) -> None:
    """Save the running example's choices under the test's primary database key."""
    try:
        from hypothesis.control import current_build_context
        from hypothesis.database import choices_to_bytes
        db.save(key, choices_to_bytes(current_build_context().data.choices))
    except Exception:  # noqa: BLE001 - a Hypothesis without these internals: results still kept
        pass


def _run_worker(config: FuzzConfig, index: int, budget: int, report: Callable[[dict[str, Any]],
                None], plan_fn: Any = None, *, run: int = 1, guard: InterruptGuard | None = None,
                parent: int | None = None, spec_path: str | None = None,
                preloaded: dict[str, Any] | None = None,
                database_dir: Path | None = None) -> dict[str, Any]:
    """Run one Hypothesis campaign of ``budget`` examples; return the worker's outcome.

    Every finished example is written to ``results/rRUN-wI-gK.json`` and, when it
    fails, at once to ``counterexamples/rRUN-wI-gK.yaml`` (an event file that
    ``simulate --events`` replays) before Hypothesis shrinks it. ``parent``: the
    pid this worker must not outlive (checked at every step). ``spec_path``: where
    to read the spec (a cluster worker's copy; ``config.spec`` names it in the
    files). ``preloaded``: the loaded spec and the planning caches, kept between calls
    of one process (a cluster worker runs many chunks). ``database_dir``: the example
    database's directory (default ``DIR/hypothesis``).
    """
    from hypothesis import HealthCheck, Phase, Verbosity, given, seed, settings, target
    from hypothesis.internal.reflection import function_digest

    import monitors
    from ltlreact.spec import load_spec
    from ltlreact.testing import environment_model, schedules

    out = Path(config.out)
    pre = f"r{run}-w{index}-"
    loaded: dict[str, Any] = {} if preloaded is None else preloaded
    if "spec" not in loaded:
        from ltlreact.problem import problem_from_spec
        loaded["spec"] = load_spec(spec_path or config.spec)
        loaded["mspec"] = monitors.load_spec(spec_path or config.spec)
        loaded["problem"] = problem_from_spec(loaded["spec"])
        # one worker's caches, shared by its examples: plan outcomes, the planner's translations
        loaded["cache"], loaded["planner_cache"] = {}, PlannerCache()
    spec, mspec, problem = loaded["spec"], loaded["mspec"], loaded["problem"]
    cache: dict[Any, Any] = loaded["cache"]
    planner_cache: PlannerCache = loaded["planner_cache"]
    model = environment_model(spec)
    loop = LoopConfig(policy=config.policy, seed=config.seed, steps=config.steps,
                      max_steps=max(config.steps, config.max_steps),
                      engine=config.engine or DEFAULT_ENGINE, workers=0,
                      plan_latency=config.plan_latency)
    state: dict[str, Any] = {"n": 0, "shrink": 0, "fail": None}
    strategy = schedules(spec, config.schedules, model=model)

    def alive(done: int = 0, total: int = 0) -> None:
        if guard is not None:
            guard.check()
        if parent is not None and os.getppid() != parent:
            os._exit(1)   # the campaign is gone: write nothing more

    db = _database(database_dir or out / "hypothesis", config.keep_going)

    def prop(schedule: Schedule) -> None:
        alive()
        t0 = time.perf_counter()
        res = simulate(problem, schedule, loop, plan_fn=plan_fn, cache=cache,
                       planner_cache=planner_cache, progress=alive, prefer_parts=True)
        j = judge(mspec, res)
        alive()
        wall = time.perf_counter() - t0
        shrinking = state["fail"] is not None
        state["shrink" if shrinking else "n"] += 1
        rec = {"worker": index, "example": state["n"], "phase": "shrink" if shrinking else
               "generate", "events": len(schedule.events), "repeat": schedule.repeat,
               "verdict": j.verdict, "failures": list(j.failures), "steps": j.steps,
               "loop_start": j.loop_start, "wall_s": round(wall, 4),
               "schedule": schedule.to_json(), "run": run,
               "last_step": schedule.events[-1].step if schedule.events else 0}
        name = f"{pre}{'s' if shrinking else 'g'}{state['shrink' if shrinking else 'n']:06d}"
        rec["file"] = f"results/{name}.json"
        if j.failed:
            # kept the moment it is found, before any shrinking
            rec["cex_file"] = f"counterexamples/{name}.yaml"
            write_atomic(out / rec["cex_file"], _event_file_text(config, schedule,
                                                                 list(j.failures)))
        write_atomic(out / rec["file"], json.dumps(rec) + "\n")
        report({"kind": "example", **rec})
        # interesting examples (long closed loops, failures) go to the database's pareto front
        target(float(j.steps), label="steps")
        target(float(len(j.failures)), label="failures")
        if j.failed and config.keep_going:
            _save_failure(db, key_digest)
            best = state.get("worst")
            if best is None or len(schedule.events) < len(best[0].events):
                state["worst"] = (schedule, j, res)
        elif j.failed:
            state["fail"] = (schedule, j, res)
            raise _Counterexample("; ".join(j.failures))

    # the database key: this property, this spec, policy and schedule class
    key = f"{mspec.sha256}:{config.policy}:{config.schedules}:{config.steps}".encode()
    prop._hypothesis_internal_add_digest = key  # type: ignore[attr-defined]
    key_digest = function_digest(prop)
    # @seed turns the database off; the settings applied after it turn it back on
    phases = [Phase.explicit, Phase.reuse, Phase.generate, Phase.target]
    test = settings(database=db,
                    max_examples=budget, deadline=None, verbosity=Verbosity.quiet,
                    suppress_health_check=list(HealthCheck), report_multiple_bugs=False,
                    phases=[*phases, Phase.shrink], print_blob=False)(
        seed(worker_seed(config.seed, index, run))(given(strategy)(prop)))
    outcome: dict[str, Any] = {"worker": index, "seed": worker_seed(config.seed, index, run)}
    try:
        test()
    except _Counterexample:
        pass
    except KeyboardInterrupt:
        if guard is not None:
            guard.honour()
        outcome["interrupted"] = True
    outcome.update(examples=state["n"], shrink_runs=state["shrink"])
    found = state["fail"] or state.get("worst")
    if found is not None:
        schedule, j, res = found
        wdir = f"workers/r{run}-w{index}"
        write_atomic(out / wdir / "counterexample.yaml",
                     _event_file_text(config, schedule, list(j.failures)))
        res.write(out / wdir / "counterexample")
        outcome["files"] = [f"{wdir}/counterexample.yaml"] + [
            f"{wdir}/counterexample/{f}" for f in ("trace.jsonl", "planning.jsonl",
                                                   "events.jsonl", "summary.json")]
        outcome["counterexample"] = {"events": len(schedule.events), "repeat": schedule.repeat,
                                     "failures": list(j.failures), "steps": j.steps,
                                     "last_step": schedule.events[-1].step
                                     if schedule.events else 0, "dir": wdir}
    return outcome


# --------------------------------------------------------------------------- campaign


def _budgets(total: int, jobs: int) -> list[int]:
    return [total // jobs + (1 if i < total % jobs else 0) for i in range(jobs)]


def _rank(c: dict[str, Any]) -> tuple[int, int, int]:
    return (int(c["events"]), int(c.get("last_step") or 0), int(c.get("steps") or 0))


class _Recorder:
    """The campaign's side of every finished example: the manifest, the best failure so far."""

    def __init__(self, camp: CampaignDir, config: FuzzConfig,
                 progress: Callable[[dict[str, Any]], None] | None) -> None:
        self.camp = camp
        self.config = config
        self.progress = progress
        self.best: dict[str, Any] | None = None

    def __call__(self, rec: dict[str, Any]) -> None:
        files = [rec["file"]] + ([rec["cex_file"]] if rec.get("cex_file") else [])
        self.camp.add(files)
        if rec.get("cex_file") and (self.best is None or _rank(rec) < _rank(self.best)):
            # DIR/counterexample.yaml: the smallest failing example so far, at once
            text = (self.camp.root / rec["cex_file"]).read_text(encoding="utf-8")
            self.camp.write("counterexample.yaml", text)
            self.best = rec
        self.camp.save()
        if self.progress is not None:
            self.progress(rec)


def _collect(camp: CampaignDir, config: FuzzConfig, outcomes: list[dict[str, Any]],
             wall: float, interrupted: bool, best: dict[str, Any] | None) -> CampaignResult:
    out = camp.root
    recs = []
    for p in sorted((out / "results").glob(f"{camp.prefix}*.json")):
        if f"results/{p.name}" not in camp.files:
            continue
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
    for o in outcomes:
        camp.add(o.get("files", ()))
    found = [o["counterexample"] for o in outcomes if o.get("counterexample")]
    cex = None
    if found:
        best_found = min(found, key=_rank)
        src = out / best_found["dir"]
        camp.write("counterexample.yaml", (src / "counterexample.yaml").read_text("utf-8"))
        for f in ("trace.jsonl", "planning.jsonl", "events.jsonl", "summary.json"):
            camp.write(f"counterexample/{f}",
                       (src / "counterexample" / f).read_text(encoding="utf-8"))
        cex = {**best_found, "file": str(out / "counterexample.yaml"),
               "trace": str(out / "counterexample" / "trace.jsonl")}
        camp.write("counterexample.json", json.dumps(cex, indent=2) + "\n")
    elif best is not None:
        # interrupted before a worker could report its outcome: the failing example kept
        # as it was found (DIR/counterexample.yaml), without a run directory
        cex = {k: best[k] for k in ("events", "repeat", "failures", "steps", "last_step")}
        cex.update(file=str(out / "counterexample.yaml"), trace=None,
                   example=str(out / best["cex_file"]))
        camp.write("counterexample.json", json.dumps(cex, indent=2) + "\n")
    return CampaignResult(config=config, examples=len(gen),
                          shrink_runs=len(recs) - len(gen),
                          events=sum(r["events"] for r in gen), verdicts=verdicts,
                          slowest=slow, counterexample=cex, wall_s=wall,
                          interrupted=interrupted, workers=outcomes, run=camp.run)


def _run_cluster(camp: CampaignDir, config: FuzzConfig, rec: _Recorder,
                 outcomes: list[dict[str, Any]], guard: InterruptGuard) -> Any:
    """Run the examples on a Dask cluster (:mod:`ltlreact.fuzz.cluster`), keeping each chunk."""
    from ltlreact.fuzz.cluster import run_on_cluster

    db = camp.root / "hypothesis"

    def on_chunk(res: dict[str, Any]) -> None:
        for rel, data in res["database"].items():
            target = db / rel
            if ".." in Path(rel).parts or target.exists():
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        for rel, text in sorted(res["files"].items()):
            if rel.split("/")[0] in ("results", "counterexamples", "workers"):
                for folder in Path(rel).parents[:-1][::-1]:
                    camp.mkdir(folder.as_posix())
                camp.write(rel, text)
        for r in res["records"]:
            rec({k: v for k, v in r.items() if k != "kind"})
        outcomes.append(res["outcome"])

    return run_on_cluster(config, str(config.cluster), camp.run, db, on_chunk, guard.check)


def _child(config: FuzzConfig, tasks: Any, q: Any, plan_fn: Any, run: int,
           parent: int) -> None:
    """Run chunks from ``tasks`` until its end marker (None) in a forked worker.

    Chunk ``i`` is the Hypothesis run of a cluster's chunk ``i`` (same seed, same
    budget; chunk 0 replays the campaign's example database, the others start from an
    empty one of their own, merged into it when they end), so a campaign draws the same
    examples on this machine's pool as on a Dask cluster.
    """
    import shutil
    import tempfile

    from ltlreact.fuzz.cluster import CHUNK, chunks

    budgets = chunks(config.examples, CHUNK)
    state: dict[str, Any] = {}
    db = Path(config.out) / "hypothesis"
    with InterruptGuard() as guard:
        while True:
            i = tasks.get()
            if i is None:
                return
            private = None if i == 0 else Path(tempfile.mkdtemp(prefix="ltlreact-fuzz-db-"))
            try:
                outcome = _run_worker(config, i, budgets[i], q.put, plan_fn, run=run,
                                      guard=guard, parent=parent, preloaded=state,
                                      database_dir=private)
                if private is not None:
                    _merge_database(private, db)
                q.put({"kind": "end", "outcome": outcome})
                if outcome.get("interrupted"):
                    return
            except KeyboardInterrupt:
                guard.honour()
                q.put({"kind": "end", "outcome": {"worker": i, "interrupted": True}})
                return
            except BaseException as exc:  # reported to the parent, which raises it
                q.put({"kind": "error", "worker": i, "error": f"{type(exc).__name__}: {exc}"})
                return
            finally:
                if private is not None:
                    shutil.rmtree(private, ignore_errors=True)


def _merge_database(src: Path, dst: Path) -> None:
    """Copy the example database entries of ``src`` that ``dst`` lacks into ``dst``."""
    for f in sorted(src.rglob("*")):
        if f.is_file():
            target = dst / f.relative_to(src)
            if not target.exists():
                target.parent.mkdir(parents=True, exist_ok=True)
                part = dst.parent / f".db-merge-{os.getpid()}.tmp"  # not in the database
                part.write_bytes(f.read_bytes())
                os.replace(part, target)            # atomic: a reader never sees half


def _stop_workers(procs: list[Any], q: Any, on_msg: Callable[[dict[str, Any]], None],
                  deadline_s: float = 0.6) -> None:
    """Interrupt the workers, take their last messages for ``deadline_s``, kill the rest."""
    for p in procs:
        if p.is_alive() and p.pid is not None:
            try:
                os.kill(p.pid, signal.SIGINT)
            except OSError:
                pass
    deadline = time.monotonic() + deadline_s
    while time.monotonic() < deadline:
        try:
            msg = q.get(timeout=max(0.01, min(0.05, deadline - time.monotonic())))
        except queue.Empty:
            if not any(p.is_alive() for p in procs):
                break
            continue
        except (OSError, EOFError, ValueError):
            break
        on_msg(msg)
    for p in procs:
        if p.is_alive():
            p.kill()
        p.join(timeout=2)


def run_campaign(config: FuzzConfig, *, progress: Callable[[dict[str, Any]], None] | None = None,
                 plan_fn: Any = None) -> CampaignResult:
    """Run the campaign ``config`` and write ``DIR/summary.json``; return its result.

    ``progress`` gets every finished example's record; ``plan_fn`` replaces the
    planner (fault injection in tests). ``jobs == 1`` runs in this process;
    otherwise ``jobs`` forked workers run, each dying with this process. The
    directory is append-only and owned (:mod:`ltlreact.fuzz.campaign_dir`): a
    rerun adds run N+1, another campaign is refused unless ``config.fresh``.
    A Ctrl-C (honoured within a second, :class:`InterruptGuard`) stops the
    workers, keeps the database, the finished results and the smallest failing
    example found so far, and returns an ``interrupted`` result.
    """
    cfg = asdict(config)
    camp = CampaignDir.open(config.out, spec=config.spec, identity=identity_of(config.spec, cfg),
                            config=cfg, fresh=config.fresh)
    try:
        return _run(camp, config, progress, plan_fn)
    finally:
        camp.close()


def _run(camp: CampaignDir, config: FuzzConfig,
         progress: Callable[[dict[str, Any]], None] | None, plan_fn: Any) -> CampaignResult:
    t0 = time.perf_counter()
    rec = _Recorder(camp, config, progress)
    outcomes: list[dict[str, Any]] = []
    interrupted = False
    budgets = _budgets(config.examples, config.jobs)
    errors: list[str] = []
    cluster = None
    with InterruptGuard() as guard:
        if config.cluster is not None:
            try:
                cluster = _run_cluster(camp, config, rec, outcomes, guard)
                errors += cluster.failed
            except KeyboardInterrupt:
                guard.honour()
                interrupted = True
        elif config.jobs == 1:
            try:
                outcome = _run_worker(config, 0, budgets[0], rec, plan_fn, run=camp.run,
                                      guard=guard)
                outcomes.append(outcome)
                interrupted = bool(outcome.get("interrupted"))
            except KeyboardInterrupt:
                guard.honour()
                interrupted = True
        else:
            from ltlreact.fuzz.cluster import CHUNK, chunks

            n_chunks = len(chunks(config.examples, CHUNK))
            ctx = mp.get_context("fork")
            q, tasks = ctx.Queue(), ctx.Queue()
            for i in range(n_chunks):
                tasks.put(i)
            for _ in range(config.jobs):
                tasks.put(None)
            # not daemons: a campaign's planner must be able to start Spot's limited translation
            procs = [children.start(ctx, _child, (config, tasks, q, plan_fn, camp.run,
                                                  os.getpid()), name="ltlreact-fuzz")
                     for _ in range(min(config.jobs, n_chunks))]
            ended = 0

            def on_msg(msg: dict[str, Any]) -> None:
                nonlocal interrupted, ended
                if msg["kind"] == "example":
                    rec(msg)
                    return
                ended += 1
                if msg["kind"] == "end":
                    outcomes.append(msg["outcome"])
                    interrupted |= bool(msg["outcome"].get("interrupted"))
                else:
                    errors.append(f"chunk {msg['worker']}: {msg['error']}")

            try:
                while ended < n_chunks and not interrupted and not errors:
                    try:
                        msg = q.get(timeout=0.5)
                    except queue.Empty:
                        if not any(p.is_alive() for p in procs):
                            break
                        continue
                    on_msg(msg)
                if interrupted or errors:
                    _stop_workers(procs, q, on_msg)
            except KeyboardInterrupt:
                guard.honour()
                interrupted = True
                _stop_workers(procs, q, on_msg)
            finally:
                for p in procs:
                    p.join(timeout=5)
                    if p.is_alive():
                        p.kill()
                        p.join()
        guard.honour()      # from here on a Ctrl-C no longer cuts the bookkeeping short
        if errors and not interrupted:
            camp.finish({"error": "; ".join(errors), "exit_code": 4})
            raise InternalError("fuzz worker failed: " + "; ".join(errors),
                                hint="rerun with --jobs 1 to see the error in this process, "
                                     "and report it")
        result = _collect(camp, config, sorted(outcomes, key=lambda o: o["worker"]),
                          time.perf_counter() - t0, interrupted, rec.best)
        if cluster is not None:
            result.cluster = cluster.record()
        camp.write("summary.json", json.dumps(result.summary(), indent=2, default=list) + "\n")
        camp.finish({"examples": result.examples, "shrink_runs": result.shrink_runs,
                     "verdicts": result.verdicts, "interrupted": result.interrupted,
                     "counterexample": (result.counterexample or {}).get("file"),
                     "exit_code": result.exit_code,
                     **({"cluster": result.cluster} if result.cluster else {})})
    return result
