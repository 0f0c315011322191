"""Robustness of the readers of untrusted input: mutated specs and traces, every outcome counted.

Mutates the bundled specs (both case studies and the scalability rows) and
traces simulated from the case studies in the ways of
:mod:`ltlreact.testing.mutations` (byte flips, type confusion, huge numbers,
unicode, deep nesting, alias bombs, long names, broken lines), and feeds each
mutant, in-process and with a wall-clock bound per input, to

- the ltlreact checker: :func:`ltlreact.checking.check_file` (every check of
  ``ltlreact check``, the product check included);
- the monitor's own spec loader: :func:`monitors.spec.load_spec`;
- the monitor on a trace: :func:`monitors.check.check_files` (reading the
  trace, then both verdict routes).

Each outcome is one of: ``valid`` (a valid spec, or a verdict on a trace),
``located`` (an error of the reader's own class with a location: FILE:LINE:
COLUMN for ltlreact, the line or key path for the monitor), ``unlocated`` (its
own error class, no location), ``traceback`` (any other exception), ``hang``
(past the bound, default 10 s). Target: 0 tracebacks, 0 hangs, at most 1 %
unlocated, for all three. Writes ``benchmarks/results/robustness.json``
(atomically) with the counts, the first examples of every failing class, the
machine and the versions.

    .venv/bin/python benchmarks/robustness.py [--specs 10000] [--traces 2000] [--seed 0]
"""

from __future__ import annotations

import argparse
import collections
import json
import random
import shutil
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine_info  # noqa: E402

from ltlreact.checking import check_file  # noqa: E402
from ltlreact.errors import LtlreactError  # noqa: E402
from ltlreact.fileio import write_atomic  # noqa: E402
from ltlreact.testing.mutations import (  # noqa: E402
    SPEC_KINDS,
    TRACE_KINDS,
    call_bounded,
    mutate_spec,
    mutate_trace,
)
from monitors.check import check_files  # noqa: E402
from monitors.errors import MonitorError  # noqa: E402
from monitors.spec import load_spec as monitor_load_spec  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "benchmarks" / "results" / "robustness.json"
SEEDS = [ROOT / "examples" / "surveillance" / "spec.yaml",
         ROOT / "examples" / "warehouse" / "spec.yaml",
         *sorted((ROOT / "examples" / "scalability").glob("*.yaml"))]
#: (spec, simulate arguments) of the traces to mutate
TRACE_RUNS = [("surveillance", ["--events", "random", "--seed", "0", "--steps", "300"]),
              ("surveillance", ["--events", "random", "--seed", "1", "--steps", "200"]),
              ("surveillance", ["--steps", "300"]),
              ("warehouse", ["--steps", "300"])]
OUTCOMES = ("tried", "valid", "located", "unlocated", "traceback", "hang")


def ltlreact_outcome(path: Path, bound: float) -> tuple[str, str]:
    """Return the outcome of ``check_file(path)`` and a one-line note for failures."""
    b = call_bounded(lambda: check_file(path), bound)
    if b.hung:
        return "hang", f"{b.seconds:.1f} s"
    if b.error is not None:
        return "traceback", _where(b.error)
    r = b.value
    if r is None or r.valid:
        return "valid", ""
    bad = [e for e in r.errors if e.location is None or e.location.line is None
           or e.location.column is None or not e.location.file]
    if not r.errors or bad:
        return "unlocated", (str(bad[0]) if bad else "no error")[:300]
    return "located", ""


def _monitor_error(exc: MonitorError) -> tuple[str, str]:
    if exc.file and (exc.line is not None or exc.path):
        return "located", ""
    return "unlocated", f"{type(exc).__name__}: {exc}"[:300]


def monitor_outcome(call: Callable[[], Any], bound: float) -> tuple[str, str]:
    """Return the outcome of one call of the monitor."""
    b = call_bounded(call, bound)
    if b.hung:
        return "hang", f"{b.seconds:.1f} s"
    if isinstance(b.error, MonitorError) and b.error.exit_code != 4:
        return _monitor_error(b.error)
    if b.error is not None:
        return "traceback", _where(b.error)
    return "valid", ""


def _where(exc: BaseException) -> str:
    """Return ``Type at file:line (function): message`` of the innermost frame of ``exc``."""
    tb = traceback.extract_tb(exc.__traceback__)
    at = next((f for f in reversed(tb) if "/site-packages/" not in f.filename), tb[-1]) \
        if tb else None
    place = f"{Path(at.filename).name}:{at.lineno} ({at.name})" if at else "?"
    kind = type(exc).__name__ + (" (own class)" if isinstance(exc, LtlreactError) else "")
    return f"{kind} at {place}: {str(exc)[:150]}"


class Tally:
    """Counts of outcomes, per mutation kind, and the first examples of each failure."""

    def __init__(self) -> None:
        self.counts: collections.Counter[str] = collections.Counter()
        self.by_kind: dict[str, collections.Counter[str]] = collections.defaultdict(
            collections.Counter)
        self.examples: dict[str, collections.Counter[str]] = collections.defaultdict(
            collections.Counter)
        self.seconds = 0.0

    def add(self, kind: str, outcome: str, note: str) -> None:
        self.counts["tried"] += 1
        self.counts[outcome] += 1
        self.by_kind[kind][outcome] += 1
        if outcome in ("unlocated", "traceback", "hang"):
            self.examples[outcome][f"[{kind}] {note}"] += 1

    def as_dict(self) -> dict[str, Any]:
        tried = self.counts["tried"]
        return {
            **{k: self.counts[k] for k in OUTCOMES},
            "unlocated_pct": round(100 * self.counts["unlocated"] / tried, 3) if tried else 0,
            "target_met": (self.counts["traceback"] == 0 and self.counts["hang"] == 0
                           and self.counts["unlocated"] <= 0.01 * tried),
            "seconds": round(self.seconds, 1),
            "by_kind": {k: dict(v) for k, v in sorted(self.by_kind.items())},
            "examples": {k: dict(v.most_common(10)) for k, v in self.examples.items()},
        }


def make_traces(work: Path) -> list[tuple[Path, list[str]]]:
    """Simulate the traces to mutate; return (spec path, trace lines) per run."""
    out = []
    for k, (name, extra) in enumerate(TRACE_RUNS):
        spec = ROOT / "examples" / name / "spec.yaml"
        run = work / f"run{k}"
        # exit 1 (a failed plan) or 3 (no lasso) still writes a trace worth mutating
        subprocess.run([sys.executable, "-m", "ltlreact", "simulate", str(spec), "--out",
                        str(run), "--workers", "0", *extra], check=False, cwd=ROOT,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        out.append((spec, (run / "trace.jsonl").read_text(encoding="utf-8").splitlines()))
    return out


def _copy_seed_dir(seed: Path, work: Path) -> Path:
    """Return a copy of the seed's folder (its event files) to write mutants into."""
    dest = work / "specs" / seed.parent.name
    if not dest.exists():
        dest.mkdir(parents=True)
        for f in seed.parent.iterdir():
            if f.is_file() and f.suffix in (".yaml", ".yml") and f != seed:
                shutil.copy(f, dest / f.name)
    return dest / f"mutant-{seed.stem}.yaml"


def run(n_specs: int, n_traces: int, seed: int, bound: float, progress: bool,
        readers: frozenset[str] = frozenset({"checker", "loader"})) -> dict[str, Any]:
    """Run the campaign; return the result document.

    ``readers`` picks which spec readers see the mutants (the same mutants in
    the same order either way: the seed draws them, not the readers).
    """
    rng = random.Random(seed)
    checker, loader, traces = Tally(), Tally(), Tally()
    with tempfile.TemporaryDirectory(prefix="ltlreact-robustness-") as tmp:
        work = Path(tmp)
        texts = [(s, s.read_text(encoding="utf-8")) for s in SEEDS]
        t0 = time.perf_counter()
        for i in range(n_specs):
            src, text = texts[i % len(texts)]
            kind, data = mutate_spec(text, rng)
            path = _copy_seed_dir(src, work)
            path.write_bytes(data)
            if "checker" in readers:
                s = time.perf_counter()
                checker.add(kind, *ltlreact_outcome(path, bound))
                checker.seconds += time.perf_counter() - s
            if "loader" in readers:
                s = time.perf_counter()
                loader.add(kind, *monitor_outcome(lambda p=path: monitor_load_spec(p), bound))
                loader.seconds += time.perf_counter() - s
            if progress and (i + 1) % 500 == 0:
                print(f"specs {i + 1}/{n_specs} {time.perf_counter() - t0:.0f} s "
                      f"checker {dict(checker.counts)} loader {dict(loader.counts)}",
                      file=sys.stderr, flush=True)
        bases = make_traces(work) if n_traces else []
        for i in range(n_traces):
            spec, lines = bases[i % len(bases)]
            kind, data = mutate_trace(lines, rng)
            path = work / "trace.jsonl"
            path.write_bytes(data)
            s = time.perf_counter()
            traces.add(kind, *monitor_outcome(
                lambda p=path, sp=spec: check_files(p, sp, route="both"), bound))
            traces.seconds += time.perf_counter() - s
            if progress and (i + 1) % 250 == 0:
                print(f"traces {i + 1}/{n_traces} {dict(traces.counts)}", file=sys.stderr,
                      flush=True)
    return {
        "benchmark": "robustness",
        "command": f"benchmarks/robustness.py --specs {n_specs} --traces {n_traces} "
                   f"--seed {seed} --bound {bound:g}",
        "target": "0 tracebacks, 0 hangs over the bound, at most 1 % unlocated errors, "
                  "for each reader",
        "bound_s": bound,
        "seed": seed,
        "seeds": [str(s.relative_to(ROOT)) for s in SEEDS],
        "trace_runs": [{"spec": f"examples/{n}/spec.yaml", "simulate": e} for n, e in TRACE_RUNS],
        "spec_kinds": list(SPEC_KINDS),
        "trace_kinds": list(TRACE_KINDS),
        "readers": {**({"ltlreact_checker": checker.as_dict()} if "checker" in readers else {}),
                    **({"monitor_spec_loader": loader.as_dict()} if "loader" in readers
                       else {}),
                    **({"monitor_traces": traces.as_dict()} if n_traces else {})},
        "machine": machine_info(),
    }


def table(doc: dict[str, Any]) -> str:
    """Return the counts as the Markdown table of issue 21."""
    rows = ["| reader | tried | clean located errors | valid / verdicts | unlocated | "
            "tracebacks | hangs |", "|---|---|---|---|---|---|---|"]
    for name, r in doc["readers"].items():
        rows.append(f"| {name} | {r['tried']} | {r['located']} | {r['valid']} | "
                    f"{r['unlocated']} | {r['traceback']} | {r['hang']} |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--specs", type=int, default=10_000, help="mutated specs (default 10000)")
    ap.add_argument("--traces", type=int, default=2_000, help="mutated traces (default 2000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--bound", type=float, default=10.0,
                    help="seconds per input before it counts as a hang (default 10)")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--readers", default="checker,loader",
                    help="spec readers to drive: checker, loader or both (default both)")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    readers = frozenset(x.strip() for x in args.readers.split(",") if x.strip())
    if not readers <= {"checker", "loader"}:
        ap.error(f"--readers {args.readers}: give checker, loader or checker,loader")
    doc = run(args.specs, args.traces, args.seed, args.bound, not args.quiet, readers)
    doc["command"] += f" --readers {','.join(sorted(readers))}"
    write_atomic(args.out, json.dumps(doc, indent=2) + "\n")
    print(table(doc))
    return 0 if all(r["target_met"] for r in doc["readers"].values()) else 1


if __name__ == "__main__":
    sys.exit(main())
