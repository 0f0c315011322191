"""Read the directories a report is made from: runs, fuzz campaigns, benchmark results.

A *run directory* (docs/closed-loop.md) holds ``trace.jsonl`` (the monitor's
format, docs/trace-format.md), ``planning.jsonl``, ``events.jsonl`` and
``summary.json``, and, when written by ``ltlreact run``, ``monitor.json``.
A *benchmark* input is a JSON file (or a directory of them) with a
``benchmark`` name, ``machine`` information and ``rows``. A *fuzz campaign*
directory holds a ``summary.json`` whose ``kind`` (or ``campaign`` key) says
so, and counterexample run directories below it.

:func:`classify` tells which of the three a path is; :func:`load_run`,
:func:`load_bench` and :func:`load_fuzz` read them into frozen records.
Readers never guess silently: a missing or malformed file raises
:class:`~ltlreact.errors.ReportInputError` naming the file and the line.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from ltlreact.errors import Location, ReportInputError

__all__ = [
    "BenchData",
    "FuzzData",
    "RunData",
    "classify",
    "load_bench",
    "load_fuzz",
    "load_run",
    "read_json",
    "read_jsonl",
]

RUN_FILES = ("trace.jsonl", "planning.jsonl", "events.jsonl", "summary.json")


def read_json(path: Path) -> Any:
    """Return the JSON value of ``path``, or raise a located ReportInputError."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ReportInputError(f"cannot read {path}: {exc.strerror}",
                               hint="pass a directory written by ltlreact") from exc
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ReportInputError(f"{exc.msg}", location=Location(str(path), exc.lineno, exc.colno),
                               hint="the file is not JSON; regenerate it") from exc


def read_jsonl(path: Path) -> tuple[dict[str, Any], ...]:
    """Return the records of a JSON Lines file (blank lines skipped)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ReportInputError(f"cannot read {path}: {exc.strerror}",
                               hint="pass a run directory (docs/closed-loop.md)") from exc
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ReportInputError(exc.msg, location=Location(str(path), n, exc.colno),
                                   hint="the line is not JSON; regenerate the run") from exc
        if not isinstance(rec, dict):
            raise ReportInputError("a record is not a JSON object",
                                   location=Location(str(path), n, 1),
                                   hint="every line of a JSON Lines file is one object")
        out.append(rec)
    return tuple(out)


def _freeze(value: Any) -> Any:
    if isinstance(value, Mapping):
        return MappingProxyType({k: _freeze(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return tuple(_freeze(v) for v in value)
    return value


def _cell(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


@dataclass(frozen=True)
class RunData:
    """One run directory, read and checked; the trace's cells are tuples."""

    path: Path
    summary: Mapping[str, Any]
    header: Mapping[str, Any]
    steps: tuple[Mapping[str, Any], ...]
    loop_start: int | None
    planning: tuple[Mapping[str, Any], ...]
    events: tuple[Mapping[str, Any], ...]
    monitor: Mapping[str, Any] | None = None
    spec_path: Path | None = None
    spec: Any = field(default=None, compare=False, repr=False)
    spec_mismatch: bool = False

    @property
    def robots(self) -> tuple[str, ...]:
        """Return the robots in the trace header's order."""
        return tuple(self.header.get("robots", ()))

    @property
    def sensors(self) -> tuple[str, ...]:
        """Return the sensors in the trace header's order."""
        return tuple(self.header.get("sensors", ()))

    @property
    def name(self) -> str:
        """Return the run's label: the spec's name, else the directory name."""
        return str(self.summary.get("name") or self.path.name)

    def cells(self, robot: str) -> tuple[Any, ...]:
        """Return ``robot``'s cell at every step of the trace."""
        return tuple(_cell(s["robots"][robot]) for s in self.steps)

    def sensor_values(self, sensor: str) -> tuple[bool, ...]:
        """Return ``sensor``'s value at every step of the trace."""
        return tuple(bool(s["sensors"][sensor]) for s in self.steps)

    def location(self, sensor: str, t: int) -> Any:
        """Return where ``sensor`` was seen at step ``t`` (None if nowhere)."""
        return _cell(self.steps[t].get("locations", {}).get(sensor))


def _resolve_spec(run_dir: Path, recorded: str | None, override: str | Path | None,
                  sha: str | None) -> Path | None:
    candidates: list[Path] = []
    if override is not None:
        candidates.append(Path(override))
    if recorded:
        p = Path(recorded)
        candidates.append(p)
        if not p.is_absolute():
            candidates += [run_dir / p, run_dir / p.name]
            candidates += [parent / p for parent in run_dir.resolve().parents]
    candidates.append(run_dir / "spec.yaml")
    for c in candidates:
        if c.is_file():
            if sha and override is None:
                digest = hashlib.sha256(c.read_bytes()).hexdigest()
                if digest != sha:
                    continue
            return c
    return None


def load_run(directory: str | Path, *, spec: str | Path | None = None,
             load_spec: bool = True) -> RunData:
    """Read the run directory ``directory``; find and load its spec unless told not to.

    The spec is the file named in ``summary.json`` (tried as given, then
    relative to the run directory and its parents) whose SHA-256 matches the
    recorded one; ``spec`` overrides it.
    """
    d = Path(directory)
    missing = [f for f in RUN_FILES if not (d / f).is_file()]
    if missing:
        raise ReportInputError(f"{d} is not a run directory: {', '.join(missing)} missing",
                               hint="pass a directory written by `ltlreact run` or "
                                    "`ltlreact simulate --out DIR`")
    summary = read_json(d / "summary.json")
    trace = read_jsonl(d / "trace.jsonl")
    if not trace or trace[0].get("type") != "header":
        raise ReportInputError("the first record is not a header",
                               location=Location(str(d / "trace.jsonl"), 1, 1),
                               hint="a trace starts with {\"type\": \"header\", ...} "
                                    "(docs/trace-format.md)")
    steps = tuple(r for r in trace if r.get("type") == "step")
    for k, s in enumerate(steps):
        if s.get("t") != k:
            raise ReportInputError(f"step record {k} has t={s.get('t')!r}",
                                   location=Location(str(d / "trace.jsonl"), k + 2, 1),
                                   hint="steps are numbered 0, 1, 2, ... without gaps")
    lasso = [r for r in trace if r.get("type") == "lasso"]
    loop_start = int(lasso[-1]["loop_start"]) if lasso else None
    monitor = read_json(d / "monitor.json") if (d / "monitor.json").is_file() else None
    spec_path = _resolve_spec(d, summary.get("spec"), spec, summary.get("spec_sha256"))
    spec_obj = None
    if load_spec:
        if spec_path is None:
            raise ReportInputError(
                f"{d}: the spec {summary.get('spec')!r} with SHA-256 "
                f"{str(summary.get('spec_sha256'))[:12]}... is not found",
                hint="run the report from where the run was made, or pass --spec FILE")
        from ltlreact.spec import load_spec as _load

        spec_obj = _load(spec_path)
    recorded = summary.get("spec_sha256")
    mismatch = bool(spec_path is not None and recorded and
                    hashlib.sha256(spec_path.read_bytes()).hexdigest() != recorded)
    return RunData(path=d, summary=_freeze(summary), header=_freeze(trace[0]), steps=steps,
                   loop_start=loop_start, planning=read_jsonl(d / "planning.jsonl"),
                   events=read_jsonl(d / "events.jsonl"),
                   monitor=_freeze(monitor) if monitor is not None else None,
                   spec_path=spec_path, spec=spec_obj, spec_mismatch=mismatch)


@dataclass(frozen=True)
class BenchData:
    """One benchmark result file: its name, machine block and its tables.

    ``sections`` maps each list of records in the file (``rows``,
    ``policies``, ...) to its rows; a record-valued key (``throughput``) is a
    one-row section.
    """

    path: Path
    benchmark: str
    machine: Mapping[str, Any]
    sections: tuple[tuple[str, tuple[Mapping[str, Any], ...]], ...]
    raw: Mapping[str, Any]

    @property
    def rows(self) -> tuple[Mapping[str, Any], ...]:
        """Return the rows of the ``rows`` section (or of the first section)."""
        named = dict(self.sections)
        return named.get("rows", self.sections[0][1] if self.sections else ())


def _is_bench(data: Any) -> bool:
    return isinstance(data, dict) and ("benchmark" in data or "rows" in data)


def load_bench(path: str | Path) -> tuple[BenchData, ...]:
    """Read a benchmark result file, or every ``*.json`` result of a directory."""
    p = Path(path)
    files = sorted(p.glob("*.json")) if p.is_dir() else [p]
    out = []
    for f in files:
        data = read_json(f)
        if not _is_bench(data):
            if p.is_dir():
                continue
            raise ReportInputError(f"{f} is not a benchmark result (no 'benchmark' or 'rows')",
                                   hint="pass a file under benchmarks/results/")
        sections = []
        for k, v in data.items():
            if k == "machine":
                continue
            if isinstance(v, list) and v and all(isinstance(r, dict) for r in v):
                sections.append((k, tuple(_freeze(r) for r in v)))
            elif isinstance(v, dict):
                sections.append((k, (_freeze(v),)))
        out.append(BenchData(path=f, benchmark=str(data.get("benchmark", f.stem)),
                             machine=_freeze(data.get("machine", {})),
                             sections=tuple(sections), raw=_freeze(data)))
    if not out:
        raise ReportInputError(f"{p} holds no benchmark result",
                               hint="run a benchmark (benchmarks/*.py) first")
    return tuple(out)


@dataclass(frozen=True)
class FuzzData:
    """A fuzz campaign: its summary and the run directories of its counterexamples."""

    path: Path
    summary: Mapping[str, Any]
    counterexamples: tuple[Path, ...]


def load_fuzz(directory: str | Path) -> FuzzData:
    """Read a fuzz campaign directory (its summary and counterexample runs)."""
    d = Path(directory)
    for name in ("campaign.json", "summary.json"):
        if (d / name).is_file():
            summary = read_json(d / name)
            break
    else:
        raise ReportInputError(f"{d} is not a fuzz campaign (no campaign.json/summary.json)",
                               hint="pass a directory written by `ltlreact fuzz --out DIR`")
    if _is_run(d / "counterexample"):       # ltlreact fuzz: the shrunk counterexample
        cex: tuple[Path, ...] = (d / "counterexample",)
    else:
        cex = tuple(sorted(p.parent for p in d.rglob("trace.jsonl")
                           if p.parent != d and "workers" not in p.relative_to(d).parts
                           and _is_run(p.parent)))
    return FuzzData(path=d, summary=_freeze(summary), counterexamples=cex)


def _is_run(d: Path) -> bool:
    return all((d / f).is_file() for f in RUN_FILES)


def _is_fuzz_summary(data: Any) -> bool:
    return isinstance(data, dict) and (data.get("kind") == "fuzz" or "campaign" in data
                                       or {"config", "examples", "verdicts"} <= set(data))


def classify(path: str | Path) -> str:
    """Return ``run``, ``fuzz`` or ``bench`` for a report input, or raise.

    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "r.json").write_text('{"benchmark": "b", "rows": [{"x": 1}]}')
    >>> classify(d / "r.json"), classify(d)
    ('bench', 'bench')
    """
    p = Path(path)
    if p.is_file():
        return "bench"
    if not p.is_dir():
        raise ReportInputError(f"{p} does not exist", hint="pass existing directories")
    if all((p / f).is_file() for f in RUN_FILES):
        return "run"
    for name in ("campaign.json", "summary.json"):
        if (p / name).is_file():
            data = read_json(p / name)
            if name == "campaign.json" or _is_fuzz_summary(data):
                return "fuzz"
    if any(_is_bench(read_json(f)) for f in p.glob("*.json")):
        return "bench"
    raise ReportInputError(f"{p} is neither a run, a fuzz campaign nor benchmark results",
                           hint="a run directory holds " + ", ".join(RUN_FILES))

