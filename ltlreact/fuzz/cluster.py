"""Campaigns on a Dask cluster: ``ltlreact fuzz --cluster ADDRESS`` or ``--cluster local``.

The campaign's budget is cut into *chunks* of a few examples; each chunk is
one seeded Hypothesis run (seed ``worker_seed(seed, chunk, run)``) that a Dask
worker executes in a private temporary directory, from a copy of the spec
shipped with the task (the workers need ltlreact installed, not the
campaign's files). When a chunk finishes, the client writes what it produced
(``results/``, ``counterexamples/``, ``workers/``, the example database's new
entries) into the campaign directory and the manifest, exactly as the local
workers do (docs/fuzzing.md, "The campaign directory"), so results stream back
chunk by chunk and a Ctrl-C keeps every finished chunk.

A worker that dies loses only its running chunks: Dask's scheduler runs them
again on another worker (a chunk is seeded, so the re-run is the same
examples, written once), and a chunk the scheduler gives up on
(``KilledWorker``) is submitted once more by the client. The run's manifest
record says which workers were lost and which chunks were resubmitted.

The in-process state of a worker (the loaded spec, the planner's caches) is
kept between the chunks it runs, per spec content (:data:`_STATE`): planning
is what a chunk would otherwise repeat.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ltlreact.cluster import connect

__all__ = ["Bundle", "ClusterRun", "bundle", "chunks", "connect", "run_chunk", "CHUNK"]

#: Examples per chunk (one Dask task): small enough that a lost worker costs little and
#: results stream back, large enough that the task overhead stays small and that a chunk's
#: Hypothesis run gets past its first, simplest examples (with 4 a quarter of a campaign was
#: schedules of no or one event).
CHUNK = 10

#: Per worker process: spec content digest -> the loaded spec and the planning caches.
_STATE: dict[str, dict[str, Any]] = {}


@dataclass(frozen=True)
class Bundle:
    """The files a worker needs to load the spec: relative path -> bytes."""

    spec: str
    files: tuple[tuple[str, bytes], ...]

    @property
    def digest(self) -> str:
        """Return the SHA-256 of the bundle's contents."""
        h = hashlib.sha256()
        for rel, data in self.files:
            h.update(rel.encode() + b"\0" + data + b"\0")
        return h.hexdigest()


def bundle(spec_path: str) -> Bundle:
    """Return the spec file and its events file (if it names one) as a :class:`Bundle`."""
    from ltlreact.spec import load_spec

    p = Path(spec_path)
    files = [(p.name, p.read_bytes())]
    events = load_spec(p).events_path
    if events is not None:
        ev = Path(events)
        try:
            rel = ev.resolve().relative_to(p.resolve().parent).as_posix()
        except ValueError:
            rel = ev.name
        files.append((rel, ev.read_bytes()))
    return Bundle(spec=p.name, files=tuple(files))


def chunks(total: int, size: int = CHUNK) -> list[int]:
    """Return the chunk budgets of ``total`` examples.

    >>> chunks(10, 4)
    [4, 4, 2]
    """
    return [min(size, total - i) for i in range(0, total, size)]


def _files_under(root: Path) -> dict[str, bytes]:
    if not root.is_dir():
        return {}
    return {p.relative_to(root).as_posix(): p.read_bytes()
            for p in sorted(root.rglob("*")) if p.is_file()}


def run_chunk(config: Any, spec: Bundle, chunk: int, budget: int, run: int,
              database: dict[str, bytes]) -> dict[str, Any]:
    """Run one chunk on a worker; return its records, outcome, files and database entries."""
    from hypothesis.errors import HypothesisDeprecationWarning

    from ltlreact.fuzz.campaign import _run_worker

    with tempfile.TemporaryDirectory(prefix="ltlreact-fuzz-") as tmp, \
            warnings.catch_warnings():
        # the worker's own threads (Dask's event loop) touch the `random` module while a
        # strategy draws, which Hypothesis takes for the strategy's doing
        warnings.filterwarnings("ignore", category=HypothesisDeprecationWarning,
                                message=".*random.*")
        root = Path(tmp)
        for rel, data in spec.files:
            (root / "spec" / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / "spec" / rel).write_bytes(data)
        out = root / "out"
        for rel, data in database.items():
            (out / "hypothesis" / rel).parent.mkdir(parents=True, exist_ok=True)
            (out / "hypothesis" / rel).write_bytes(data)
        for folder in ("results", "counterexamples", "workers"):
            (out / folder).mkdir(parents=True, exist_ok=True)
        records: list[dict[str, Any]] = []
        state = _STATE.setdefault(f"{spec.digest}:{config.policy}:{config.engine}", {})
        outcome = _run_worker(replace(config, out=str(out), jobs=1), chunk, budget,
                              records.append, run=run, spec_path=str(root / "spec" / spec.spec),
                              preloaded=state)
        db = {rel: data for rel, data in _files_under(out / "hypothesis").items()
              if database.get(rel) != data}
        files = {rel: data.decode("utf-8") for rel, data in _files_under(out).items()
                 if not rel.startswith("hypothesis/")}
    return {"chunk": chunk, "records": records, "outcome": outcome, "files": files,
            "database": db, "pid": os.getpid()}


@dataclass
class ClusterRun:
    """What the cluster did for one run: workers seen and lost, chunks resubmitted."""

    address: str
    chunks: int
    workers_seen: set[str]
    workers_lost: list[str]
    resubmitted: list[int]
    failed: list[str]

    def record(self) -> dict[str, Any]:
        """Return the run's ``cluster`` record (manifest and summary)."""
        return {"address": self.address, "chunks": self.chunks,
                "workers": sorted(self.workers_seen), "workers_lost": self.workers_lost,
                "resubmitted": self.resubmitted, "failed": self.failed}


@contextlib.contextmanager
def _client(address: str, jobs: int) -> Iterator[Any]:
    client, cluster = connect(address, jobs)
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=5)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=5)


def run_on_cluster(config: Any, address: str, run: int, database_dir: Path,
                   on_chunk: Callable[[dict[str, Any]], None],
                   check: Callable[[], None]) -> ClusterRun:
    """Run the campaign's chunks on the cluster; hand each finished chunk to ``on_chunk``.

    ``check`` is called between polls (it raises :class:`KeyboardInterrupt` on
    a Ctrl-C); on any exception the chunks still pending are cancelled.
    """
    from distributed import as_completed

    spec = bundle(config.spec)
    database = _files_under(database_dir)
    budgets = chunks(config.examples, CHUNK)
    info = ClusterRun(address=address, chunks=len(budgets), workers_seen=set(),
                      workers_lost=[], resubmitted=[], failed=[])
    tag = hashlib.sha256(f"{Path(config.out).resolve()}:{run}:{time.time()}".encode()
                         ).hexdigest()[:10]
    with _client(address, config.jobs) as client:
        # the workers there before any chunk runs: one killed before the first poll of the
        # loop below would otherwise never have been seen, so never reported as lost
        _watch_workers(client, info)

        def submit(i: int, attempt: int = 0) -> Any:
            return client.submit(run_chunk, config, spec, i, budgets[i], run,
                                 database if i == 0 else {}, pure=False,
                                 key=f"ltlreact-fuzz-{tag}-c{i}-a{attempt}")

        index: dict[Any, int] = {}
        futures = []
        for i in range(len(budgets)):
            f = submit(i)
            index[f.key] = i
            futures.append(f)
        done = as_completed(futures)
        last_poll = 0.0
        try:
            while not done.is_empty():
                check()
                now = time.monotonic()
                if now - last_poll > 0.5:
                    last_poll = now
                    _watch_workers(client, info)
                if not done.has_ready():
                    time.sleep(0.05)
                    continue
                for f in done.next_batch(block=False):
                    i = index[f.key]
                    if f.status == "finished":
                        on_chunk(f.result())
                    elif i not in info.resubmitted:
                        info.resubmitted.append(i)       # e.g. KilledWorker: once more
                        g = submit(i, attempt=1)
                        index[g.key] = i
                        done.add(g)
                    else:
                        info.failed.append(f"chunk {i}: {f.exception()!r}")
        except BaseException:
            with contextlib.suppress(Exception):
                client.cancel(futures, force=True)
            raise
        _watch_workers(client, info)
    return info


def _watch_workers(client: Any, info: ClusterRun) -> None:
    """Note the workers the scheduler knows; one that disappeared is lost."""
    try:
        try:
            sched = client.scheduler_info(n_workers=-1)
        except TypeError:                        # an older distributed: every worker
            sched = client.scheduler_info()
        now = set(sched.get("workers", {}))
    except Exception:  # noqa: BLE001 - the scheduler is busy or gone: next poll
        return
    for w in sorted(info.workers_seen - now):
        if w not in info.workers_lost:
            info.workers_lost.append(w)
    info.workers_seen |= now
