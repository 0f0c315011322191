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
import math
from collections.abc import Mapping, Sequence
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
    "spec_differences",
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
    """One run directory, read and checked; the trace's cells are tuples.

    ``spec_mismatch``: the spec file's SHA-256 is not the one the run recorded
    (it changed since, in ways the run's records do not contradict);
    ``warnings`` says so in words. ``loop_start`` and ``periods`` come from the
    trace's last record: a joint lasso (``lasso``, ``periods`` None) or a
    product lasso (``lasso-product``: robot -> period, docs/trace-format.md).
    ``parts``: a run closed on its parts' own lassos (``lasso-parts``: each part's
    robots, sensors, ``loop_start`` and ``period``; ``loop_start`` is then None).
    """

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
    warnings: tuple[str, ...] = ()
    periods: Mapping[str, int] | None = None
    parts: tuple[Mapping[str, Any], ...] | None = None

    @property
    def lasso_kind(self) -> str | None:
        """Return ``"joint"``, ``"product"``, ``"parts"``, or None for a finite trace."""
        if self.parts is not None:
            return "parts"
        if self.loop_start is None:
            return None
        return "joint" if self.periods is None else "product"

    def lasso_text(self) -> str:
        """Return how the trace closes, in words (for tables and captions).

        >>> run = RunData(Path("r"), {}, {}, (), 3, (), (), periods={"a": 2, "b": 3})
        >>> run.lasso_text().split(": ")[0]
        'a product lasso from step 3'
        >>> run.lasso_text().split("(")[1].split(")")[0]
        'periods a 2, b 3; together every 6 steps'
        >>> parts = ({"robots": ["a"], "loop_start": 4, "period": 2},
        ...          {"robots": ["b", "c"], "loop_start": 7, "period": 5})
        >>> RunData(Path("r"), {}, {}, (), None, (), (), parts=parts).lasso_text()
        "closed on 2 parts' own lassos (a from step 4, period 2; b, c from step 7, period 5)"
        """
        if self.parts is not None:
            shown = "; ".join(f"{', '.join(p['robots'])} from step {p['loop_start']}, "
                              f"period {p['period']}" for p in self.parts)
            return f"closed on {len(self.parts)} parts' own lassos ({shown})"
        if self.loop_start is None:
            return "finite (no repetition within the horizon)"
        if self.periods is None:
            return (f"a lasso: the loop starts at step {self.loop_start} (loop length "
                    f"{len(self.steps) - self.loop_start} steps)")
        shown = ", ".join(f"{r} {p}" for r, p in self.periods.items())
        together = math.lcm(1, *self.periods.values())
        return (f"a product lasso from step {self.loop_start}: each robot repeats its own "
                f"cycle (periods {shown}; together every {together:,} steps) and the "
                f"sensors stay those of step {self.loop_start}")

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


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _spec_candidates(run_dir: Path, recorded: str | None) -> list[Path]:
    """Return where the run's spec may be: as recorded, then relative to the run and above."""
    out: list[Path] = []
    if recorded:
        p = Path(recorded)
        out.append(p)
        if not p.is_absolute():
            out += [run_dir / p, run_dir / p.name]
            out += [parent / p for parent in run_dir.resolve().parents]
    out.append(run_dir / "spec.yaml")
    seen: set[Path] = set()
    unique = []
    for c in out:
        key = c.resolve()
        if key not in seen:
            seen.add(key)
            unique.append(c)
    return unique


def _resolve_spec(run_dir: Path, recorded: str | None, override: str | Path | None,
                  sha: str | None) -> tuple[Path | None, tuple[Path, ...]]:
    """Return the run's spec file (or None) and the paths tried.

    ``override`` is taken as it is. Otherwise the recorded path is looked up
    (as given, then relative to the run directory and its parents); the first
    file whose SHA-256 is the recorded one wins, else the first file found
    (the caller checks it against the run).
    """
    if override is not None:
        p = Path(override)
        if not p.is_file():
            raise ReportInputError(f"the spec file {p} given with --spec does not exist",
                                   hint="name the spec file the run was made with")
        return p, (p,)
    tried = tuple(_spec_candidates(run_dir, recorded))
    found = [c for c in tried if c.is_file()]
    if sha:
        for c in found:
            if _sha256(c) == sha:
                return c, tried
    return (found[0] if found else None), tried


def _first_unfree_cell(spec: Any, steps: Sequence[Mapping[str, Any]]
                       ) -> tuple[int, str, Any] | None:
    """Return the first ``(step, robot, cell)`` whose cell is not free in ``spec``."""
    from ltlreact.spec import geometry as geo

    blocked, ok = spec.obstacles, set()
    for s in steps:
        for r, c in s["robots"].items():
            cell = _cell(c)
            if cell in ok:
                continue
            if not geo.is_cell(spec.workspace, cell) or cell in blocked:
                return int(s["t"]), str(r), cell
            ok.add(cell)
    return None


def spec_differences(spec: Any, header: Mapping[str, Any],
                     steps: Sequence[Mapping[str, Any]],
                     planning: Sequence[Mapping[str, Any]],
                     events: Sequence[Mapping[str, Any]] = (),
                     monitor: Mapping[str, Any] | None = None) -> list[str]:
    """Return how the loaded ``spec`` contradicts what a run recorded (empty: it agrees).

    Compared: the robots, sensors and located sensors of the trace; the
    robots' start cells and the initial sensor values at step 0; that every
    cell a robot visits is a free cell of the workspace; per planning record,
    that its group is a group of *creategroup* (``omega1``, ``omega2``, ...),
    with the same robots, and that the recorded Phi_redc is the spec's for
    the sensor values of the step it was requested at; the queries the
    run's ``monitor.json`` judged. A change that none of these show (say, a
    query that was never active) is not detected.
    """
    from ltlreact.problem import group_defs, query_status, reduced_spec

    diffs: list[str] = []
    robots, sensors = set(header.get("robots", ())), set(header.get("sensors", ()))
    if robots != set(spec.robots):
        diffs.append(f"the run's robots are {sorted(robots)}, the spec's {sorted(spec.robots)}")
    if sensors != set(spec.sensors):
        diffs.append(f"the run's sensors are {sorted(sensors)}, the spec's "
                     f"{sorted(spec.sensors)}")
    if diffs or not steps:
        return diffs
    located = {s for s, v in spec.sensors.items() if v.location is not None} | \
        {s for s, e in spec.environment.items() if e.location is not None}
    in_trace = set(steps[0].get("locations", {}) or {})
    if in_trace != located:
        diffs.append(f"the run's located sensors are {sorted(in_trace)}, the spec's "
                     f"{sorted(located)}")
    first = steps[0]
    for r, rob in spec.robots.items():
        cell = _cell(first["robots"].get(r))
        if cell != rob.start:
            diffs.append(f"robot {r} starts at {cell} in the run, at {rob.start} in the spec")
    if not any(int(e.get("step", -1)) == 0 for e in events if e.get("type") == "event"):
        for name, sen in spec.sensors.items():
            if bool(first["sensors"].get(name)) != sen.initial:
                diffs.append(f"sensor {name} starts {first['sensors'].get(name)} in the run, "
                             f"{sen.initial} in the spec")
    bad = _first_unfree_cell(spec, steps)
    if bad is not None:
        t, r, cell = bad
        diffs.append(f"robot {r} is at {cell} at step {t}, not a free cell of the spec's "
                     "workspace")
    groups = {g.name: g for g in group_defs(spec)}
    for k, p in enumerate(planning, 1):
        name = p.get("group")
        if name is None:
            continue
        g = groups.get(name)
        where = f"planning.jsonl record {k} (step {p.get('step')})"
        if g is None:
            diffs.append(f"{where}: group {name} is not a group of the spec "
                         f"(it has {', '.join(groups)})")
            continue
        if "robots" in p and tuple(p["robots"]) != tuple(g.robots):
            diffs.append(f"{where}: group {name} has robots {list(p['robots'])} in the run, "
                         f"{list(g.robots)} in the spec")
            continue
        t = int(p.get("requested", p.get("step", 0)))
        if "phi_redc" in p and 0 <= t < len(steps):
            values = {s: bool(steps[t]["sensors"].get(s)) for s in spec.sensors}
            want = reduced_spec(g.queries, query_status(g, values))
            if want != p["phi_redc"]:
                diffs.append(f"{where}: group {name} planned Phi_redc {p['phi_redc']!r}, "
                             f"the spec gives {want!r}")
    if monitor is not None and isinstance(monitor.get("queries"), Mapping):
        judged, queries = set(monitor["queries"]), {q.name for q in spec.queries}
        if judged != queries:
            diffs.append(f"monitor.json judged the queries {sorted(judged)}, the spec has "
                         f"{sorted(queries)}")
    return diffs


def load_run(directory: str | Path, *, spec: str | Path | None = None,
             load_spec: bool = True) -> RunData:
    """Read the run directory ``directory``; find and load its spec unless told not to.

    The spec is the file named in ``summary.json`` (tried as given, then
    relative to the run directory and its parents; a file with the recorded
    SHA-256 first); ``spec`` overrides it. A spec whose SHA-256 differs from
    the recorded one (it changed since the run, e.g. a comment was added) is
    checked against what the run recorded (:func:`spec_differences`): if it
    agrees it is used and :attr:`RunData.warnings` says so, else
    :class:`~ltlreact.errors.ReportInputError` names both files.
    """
    d = Path(directory)
    missing = [f for f in RUN_FILES if not (d / f).is_file()]
    if missing:
        raise ReportInputError(f"{d} is not a run directory: {', '.join(missing)} missing",
                               hint="pass a directory written by `ltlreact run` or "
                                    "`ltlreact simulate --out DIR`")
    summary = read_json(d / "summary.json")
    trace = read_jsonl(d / "trace.jsonl")
    steps, loop_start, periods, parts = _read_trace(d / "trace.jsonl", trace)
    monitor = read_json(d / "monitor.json") if (d / "monitor.json").is_file() else None
    planning = read_jsonl(d / "planning.jsonl")
    events = read_jsonl(d / "events.jsonl")
    recorded = summary.get("spec_sha256") or trace[0].get("spec_sha256")
    spec_path, tried = _resolve_spec(d, summary.get("spec") or trace[0].get("spec"), spec,
                                     recorded)
    spec_obj = None
    warnings: list[str] = []
    if load_spec and spec_path is None:
        raise ReportInputError(
            f"{d}: the run's spec {summary.get('spec')!r} does not exist (tried "
            f"{', '.join(str(t) for t in tried)})",
            hint="run the report from where the run was made, or pass --spec FILE")
    digest = _sha256(spec_path) if spec_path is not None else None
    mismatch = bool(spec_path is not None and recorded and digest != recorded)
    if load_spec and spec_path is not None:
        from ltlreact.spec import load_spec as _load

        spec_obj = _load(spec_path)
        if mismatch:
            warnings.append(_changed_spec(d, spec_path, spec_obj, summary, str(digest),
                                          str(recorded), (trace[0], steps, planning, events,
                                                          monitor)))
    return RunData(path=d, summary=_freeze(summary), header=_freeze(trace[0]), steps=steps,
                   loop_start=loop_start, periods=_freeze(periods) if periods is not None else None,
                   parts=_freeze(parts) if parts is not None else None,
                   planning=planning, events=events,
                   monitor=_freeze(monitor) if monitor is not None else None,
                   spec_path=spec_path, spec=spec_obj, spec_mismatch=mismatch,
                   warnings=tuple(warnings))


def _read_trace(path: Path, trace: tuple[dict[str, Any], ...]
                ) -> tuple[tuple[dict[str, Any], ...], int | None, dict[str, int] | None,
                           list[dict[str, Any]] | None]:
    """Return the steps, loop start and product periods of a trace; raise where it is bad."""
    if not trace or trace[0].get("type") != "header":
        raise ReportInputError("the first record is not a header",
                               location=Location(str(path), 1, 1),
                               hint="a trace starts with {\"type\": \"header\", ...} "
                                    "(docs/trace-format.md)")
    steps = tuple(r for r in trace if r.get("type") == "step")
    for k, s in enumerate(steps):
        if s.get("t") != k:
            raise ReportInputError(f"step record {k} has t={s.get('t')!r}",
                                   location=Location(str(path), k + 2, 1),
                                   hint="steps are numbered 0, 1, 2, ... without gaps")
    lasso = [r for r in trace if r.get("type") in ("lasso", "lasso-product")]
    loop_start = int(lasso[-1]["loop_start"]) if lasso else None
    periods = None
    if lasso and lasso[-1]["type"] == "lasso-product":
        raw = lasso[-1].get("periods")
        if not isinstance(raw, dict) or not all(type(p) is int and p >= 1
                                                for p in raw.values()):
            raise ReportInputError("the lasso-product record's periods are not robot -> "
                                   "period (an integer >= 1)",
                                   location=Location(str(path), len(trace), 1),
                                   hint="docs/trace-format.md describes the record")
        periods = {str(r): int(p) for r, p in raw.items()}
    parts = None
    last = trace[-1] if trace else {}
    if last.get("type") == "lasso-parts":
        raw_parts = last.get("parts")
        if not isinstance(raw_parts, list) or not raw_parts or not all(
                isinstance(p, dict) and isinstance(p.get("robots"), list)
                and type(p.get("loop_start")) is int and p["loop_start"] >= 0
                and type(p.get("period")) is int and p["period"] >= 1 for p in raw_parts):
            raise ReportInputError("the lasso-parts record's parts are not a list of "
                                   "{robots, sensors, loop_start >= 0, period >= 1}",
                                   location=Location(str(path), len(trace), 1),
                                   hint="docs/trace-format.md describes the record")
        parts = [{"robots": [str(r) for r in p["robots"]],
                  "sensors": [str(x) for x in p.get("sensors") or []],
                  "loop_start": p["loop_start"], "period": p["period"]} for p in raw_parts]
    return steps, loop_start, periods, parts


def _changed_spec(d: Path, spec_path: Path, spec_obj: Any, summary: Mapping[str, Any],
                  digest: str, recorded: str, run: tuple[Any, ...]) -> str:
    """Return the warning for a spec that changed since the run but agrees with it, or raise.

    ``run`` is what the run recorded: ``(header, steps, planning, events, monitor)``.
    """
    what = (f"the spec {spec_path} has changed since the run in {d} was made: its "
            "SHA-256 is "
            f"{digest[:12]}…, {d / 'summary.json'} records "
            f"{recorded[:12]}…")
    diffs = spec_differences(spec_obj, *run)
    if diffs:
        shown = "; ".join(diffs[:5]) + (f"; and {len(diffs) - 5} more"
                                        if len(diffs) > 5 else "")
        raise ReportInputError(
            f"{what}, and its content differs from the run's: {shown}",
            hint=f"re-run the run with the current spec (`ltlreact simulate "
                 f"{spec_path} --events EVENTS --policy {summary.get('policy')} "
                 f"--seed {summary.get('seed')} --out {d}`, EVENTS the event file "
                 "the run was made with), or pass --spec FILE naming the version "
                 "of the spec the run was made with")
    return (f"{what}; it agrees with everything the run recorded (robots, "
            "sensors, start cells, cells visited, groups, every plan's "
            "Phi_redc), so the report uses it")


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

