"""The benchmark harness behind ``ltlreact bench``.

A benchmark is a Python file in the benchmarks directory (``benchmarks/``
of the repository) that defines

- ``NAME`` (str) and ``DESCRIPTION`` (one line);
- ``cases(quick: bool) -> list[Case]``: the work, one seeded case at a time;
- ``run_case(case: Case, ctx: Context) -> dict``: run one case, return
  JSON-ready data;
- optionally ``summarize(records: list[dict], quick: bool) -> dict``: the
  summary over the finished case records (each ``{"id", "params", "seed",
  "status", "wall_s", "result"}``).

:func:`run_suite` runs benchmarks case by case and rewrites
``<out>/<NAME>.json`` atomically after every case, so an interrupted suite
keeps every finished case (the file then says ``"status": "interrupted"``).
The file holds the machine (CPU, cores), the versions, the seeds, the
parameters and results of every case and the summary; its layout is
docs/benchmarks.md, "Result files".

With ``cluster`` (a Dask scheduler address, or ``local`` for a LocalCluster
of ``jobs`` single-threaded worker processes) every case is one Dask task:
the worker imports the benchmark file by its path (so the workers need the
same checkout at the same path, as they need ltlreact installed), runs the
case and sends its record back; records are written as they finish, in case
order, in the same file format (plus ``"cluster"`` with the address and the
workers seen, and each record's ``"worker"``).

>>> c = Case("ws20_4+1/wait/seed1", {"row": "ws20_4+1", "policy": "wait"}, seed=1)
>>> c.params["policy"], c.seed
('wait', 1)
"""

from __future__ import annotations

import contextlib
import datetime
import importlib.util
import json
import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType, ModuleType
from typing import Any

from ltlreact.cluster import connect
from ltlreact.errors import LtlreactError
from ltlreact.fileio import check_output_dir, write_atomic

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "Case",
    "Context",
    "Benchmark",
    "ProgressEvent",
    "default_bench_dir",
    "discover",
    "load_benchmark",
    "machine_info",
    "write_json_atomic",
    "run_benchmark",
    "run_suite",
    "run_case_record",
]

#: The ``format`` field of every result file, and its version.
FORMAT = "ltlreact-bench"
FORMAT_VERSION = 1


def _jsonable(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, set, frozenset)):
        items = sorted(x, key=repr) if isinstance(x, (set, frozenset)) else x
        return [_jsonable(v) for v in items]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


@dataclass(frozen=True)
class Case:
    """One unit of work of a benchmark: an id unique in the benchmark, parameters, a seed."""

    id: str
    params: Mapping[str, Any] = field(default_factory=dict)
    seed: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise LtlreactError(f"Case.id={self.id!r} is invalid", hint="pass a non-empty str")
        if self.seed is not None and (isinstance(self.seed, bool)
                                      or not isinstance(self.seed, int)):
            raise LtlreactError(f"Case.seed={self.seed!r} is invalid",
                                hint="pass an int or None")
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))


@dataclass(frozen=True)
class Context:
    """What a case may know about the run: quick mode, the output and benchmark directories."""

    quick: bool
    out: Path
    bench_dir: Path


@dataclass(frozen=True)
class ProgressEvent:
    """Progress of a suite: case ``index`` (0-based) of ``total`` of ``benchmark``.

    ``phase`` is ``start`` (about to run ``case``), ``done`` (it finished with
    ``status``) or ``end`` (the benchmark is finished; ``path`` is its file).
    """

    benchmark: str
    index: int
    total: int
    case: str
    phase: str
    status: str = ""
    seconds: float = 0.0
    path: Path | None = None


Progress = Callable[[ProgressEvent], None]


@dataclass(frozen=True)
class Benchmark:
    """A loaded benchmark file."""

    name: str
    description: str
    path: Path
    module: ModuleType

    def cases(self, quick: bool) -> list[Case]:
        """Return the benchmark's cases for this mode."""
        got = list(self.module.cases(quick))
        ids = [c.id for c in got]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise LtlreactError(f"benchmark {self.name}: case ids {dup} repeat",
                                hint="give every case a unique id")
        return got

    def run_case(self, case: Case, ctx: Context) -> dict[str, Any]:
        """Run one case and return its JSON-ready result."""
        out = self.module.run_case(case, ctx)
        if not isinstance(out, Mapping):
            raise LtlreactError(f"benchmark {self.name}: run_case returned {type(out).__name__}",
                                hint="return a dict")
        return dict(out)

    def summarize(self, records: list[dict[str, Any]], quick: bool) -> dict[str, Any]:
        """Return the benchmark's summary of the finished records ({} if it has none)."""
        fn = getattr(self.module, "summarize", None)
        return dict(fn(records, quick)) if fn is not None else {}


def default_bench_dir() -> Path:
    """Return the repository's ``benchmarks/`` directory (next to the ``ltlreact`` package)."""
    here = Path(__file__).resolve().parent.parent.parent / "benchmarks"
    if here.is_dir():
        return here
    return Path.cwd() / "benchmarks"


def _import(path: Path, modname: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(modname, path)
    if spec is None or spec.loader is None:
        raise LtlreactError(f"cannot import {path}", hint="pass a Python file")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def load_benchmark(path: str | Path) -> Benchmark:
    """Return the benchmark defined by the file ``path`` (see the module docstring)."""
    p = Path(path)
    if not p.is_file():
        raise LtlreactError(f"benchmark file {p} does not exist",
                            hint="pass a file of the benchmarks directory")
    mod = _import(p, f"ltlreact_bench_{p.stem}")
    missing = [a for a in ("NAME", "cases", "run_case") if not hasattr(mod, a)]
    if missing:
        raise LtlreactError(f"{p} is not a harness benchmark: it lacks {', '.join(missing)}",
                            hint="define NAME, cases(quick) and run_case(case, ctx)")
    return Benchmark(name=str(mod.NAME), description=str(getattr(mod, "DESCRIPTION", "")),
                     path=p, module=mod)


def discover(bench_dir: str | Path | None = None) -> dict[str, Path]:
    """Return ``{NAME: file}`` of the harness benchmarks in ``bench_dir``.

    A file counts when it assigns ``NAME`` and defines ``run_case`` at top
    level; files starting with ``_`` are helpers and skipped.
    """
    d = Path(bench_dir) if bench_dir is not None else default_bench_dir()
    if not d.is_dir():
        raise LtlreactError(f"benchmark directory {d} does not exist",
                            hint="run from the repository, or pass --bench-dir")
    out: dict[str, Path] = {}
    for p in sorted(d.glob("*.py")):
        if p.name.startswith("_"):
            continue
        text = p.read_text(encoding="utf-8")
        name = None
        for line in text.splitlines():
            if line.startswith("NAME = "):
                name = line.split("=", 1)[1].strip().strip("\"'")
                break
        if name and "\ndef run_case(" in text:
            out[name] = p
    return out


def machine_info(bench_dir: str | Path | None = None) -> dict[str, Any]:
    """Return the machine and versions record of ``benchmarks/_machine.py`` (shared helper)."""
    d = Path(bench_dir) if bench_dir is not None else default_bench_dir()
    path = d / "_machine.py"
    if not path.is_file():
        raise LtlreactError(f"{path} is missing", hint="run from the repository")
    info: dict[str, Any] = _import(path, "ltlreact_bench__machine").machine_info()
    return info


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON to ``path`` through a temporary file and a rename."""
    p = Path(path)
    text = json.dumps(_jsonable(data), indent=2, allow_nan=False) + "\n"
    return write_atomic(p, text)


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _versions(machine: Mapping[str, Any]) -> dict[str, Any]:
    keys = ("python", "spot", "ltlreact")
    out = {k: machine.get(k) for k in keys}
    out.update(machine.get("packages") or {})
    return out


def run_case_record(bench: Benchmark, case: Case, ctx: Context) -> dict[str, Any]:
    """Run one case; return its record (``status`` ``ok`` with ``result``, or ``error``)."""
    c0 = time.perf_counter()
    rec: dict[str, Any] = {"id": case.id, "params": dict(case.params), "seed": case.seed}
    try:
        rec["result"] = bench.run_case(case, ctx)
        rec["status"] = "ok"
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as exc:  # noqa: BLE001 - a failed case is a result too
        rec["status"] = "error"
        rec["error"] = f"{type(exc).__name__}: {exc}"
    rec["wall_s"] = round(time.perf_counter() - c0, 6)
    return rec


#: Per Dask worker process: benchmark file -> its loaded module (imported once).
_LOADED: dict[str, Benchmark] = {}


def _remote_case(path: str, case: tuple[str, dict[str, Any], int | None], ctx: Context
                 ) -> dict[str, Any]:
    """Run one case on a Dask worker (a Case's params do not pickle: they travel as a dict)."""
    import os
    import socket

    bench = _LOADED.get(path)
    if bench is None:
        bench = _LOADED[path] = load_benchmark(path)
    rec = run_case_record(bench, Case(case[0], case[1], seed=case[2]), ctx)
    rec["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return rec


def _on_cluster(bench: Benchmark, cases: Sequence[Case], ctx: Context, address: str,
                jobs: int, done: Callable[[dict[str, Any]], None]) -> list[str]:
    """Run ``cases`` as Dask tasks; hand each finished record to ``done``; return workers."""
    from distributed import as_completed

    client, cluster = connect(address, jobs)
    futures: list[Any] = []
    try:
        path = str(bench.path.resolve())
        futures = [client.submit(_remote_case, path, (c.id, dict(c.params), c.seed), ctx,
                                 pure=False, key=f"ltlreact-bench-{bench.name}-{i}-{c.id}")
                   for i, c in enumerate(cases)]
        by_key = {f.key: c for f, c in zip(futures, cases, strict=True)}
        workers: set[str] = set()
        for f in as_completed(futures):
            if f.status == "finished":
                rec = f.result()
            else:                               # e.g. KilledWorker: the case is an error
                c = by_key[f.key]
                rec = {"id": c.id, "params": dict(c.params), "seed": c.seed,
                       "status": "error", "error": f"{f.exception()!r}", "wall_s": 0.0}
            workers.add(str(rec.get("worker", "")))
            done(rec)
        return sorted(w for w in workers if w)
    finally:
        with contextlib.suppress(Exception):
            client.cancel(futures, force=True)
        with contextlib.suppress(Exception):
            client.close(timeout=5)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=5)


def run_benchmark(bench: Benchmark, ctx: Context, *, progress: Progress | None = None,
                  machine: Mapping[str, Any] | None = None, cluster: str | None = None,
                  jobs: int = 2) -> Path:
    """Run every case of ``bench``; rewrite ``<ctx.out>/<NAME>.json`` after each; return it.

    A case that raises is recorded with ``"status": "error"`` and the suite
    goes on. On KeyboardInterrupt the file is written with the finished
    cases and ``"status": "interrupted"`` before the interrupt propagates.
    ``cluster``: run the cases on a Dask cluster (an address, or ``local``
    for a LocalCluster of ``jobs`` workers); records stream back as they end.
    """
    cases = bench.cases(ctx.quick)
    mach = dict(machine) if machine is not None else machine_info(ctx.bench_dir)
    path = ctx.out / f"{bench.name}.json"
    t0 = time.perf_counter()
    doc: dict[str, Any] = {
        "format": FORMAT, "version": FORMAT_VERSION, "benchmark": bench.name,
        "description": bench.description, "status": "running", "quick": ctx.quick,
        "machine": {k: mach.get(k) for k in ("cpu", "cores", "platform")},
        "versions": _versions(mach), "seeds": [c.seed for c in cases if c.seed is not None],
        "started": _now(), "finished": None, "wall_s": 0.0, "cases_total": len(cases),
        "cases": [], "summary": {},
    }
    records: list[dict[str, Any]] = doc["cases"]
    if cluster is not None:
        doc["cluster"] = {"address": cluster, "workers": []}
        order = {c.id: i for i, c in enumerate(cases)}

    def save(status: str) -> None:
        doc["status"] = status
        doc["wall_s"] = round(time.perf_counter() - t0, 6)
        doc["updated"] = _now()
        if status != "running":
            doc["finished"] = doc["updated"]
            try:
                doc["summary"] = bench.summarize(
                    [r for r in records if r["status"] == "ok"], ctx.quick)
            except Exception as exc:  # noqa: BLE001 - keep the cases even if summarising fails
                doc["summary"] = {"error": f"{type(exc).__name__}: {exc}"}
        write_json_atomic(path, doc)

    save("running")

    def finished(rec: dict[str, Any]) -> None:
        records.append(rec)
        if cluster is not None:
            records.sort(key=lambda r: order[r["id"]])
            seen = doc["cluster"]["workers"]
            if rec.get("worker") and rec["worker"] not in seen:
                seen.append(rec["worker"])
        save("running")
        if progress is not None:
            progress(ProgressEvent(bench.name, len(records) - 1, len(cases), rec["id"], "done",
                                   status=rec["status"], seconds=rec["wall_s"]))

    try:
        if cluster is not None:
            _on_cluster(bench, cases, ctx, cluster, jobs, finished)
        for i, case in enumerate(cases if cluster is None else ()):
            if progress is not None:
                progress(ProgressEvent(bench.name, i, len(cases), case.id, "start"))
            finished(run_case_record(bench, case, ctx))
    except KeyboardInterrupt:
        save("interrupted")
        raise
    errors = sum(1 for r in records if r["status"] != "ok")
    doc["errors"] = errors
    save("complete" if errors == 0 else "errors")
    if progress is not None:
        progress(ProgressEvent(bench.name, len(cases), len(cases), "", "end",
                               status=doc["status"], seconds=doc["wall_s"], path=path))
    return path


def run_suite(names: Sequence[str] | None, out: str | Path, *, quick: bool = False,
              bench_dir: str | Path | None = None, progress: Progress | None = None,
              cluster: str | None = None, jobs: int = 2) -> list[Path]:
    """Run the benchmarks ``names`` (all when empty or None) and return their result files.

    ``cluster``/``jobs``: run each benchmark's cases on a Dask cluster
    (:func:`run_benchmark`).
    """
    d = Path(bench_dir) if bench_dir is not None else default_bench_dir()
    found = discover(d)
    wanted: Iterable[str] = names if names else sorted(found)
    unknown = [n for n in wanted if n not in found]
    if unknown:
        raise LtlreactError(f"unknown benchmarks {unknown}",
                            hint=f"choose among {', '.join(sorted(found)) or '(none)'}")
    ctx = Context(quick=quick, out=check_output_dir(out), bench_dir=d)
    machine = machine_info(d)
    paths = []
    for n in wanted:
        paths.append(run_benchmark(load_benchmark(found[n]), ctx, progress=progress,
                                   machine=machine, cluster=cluster, jobs=jobs))
    return paths
