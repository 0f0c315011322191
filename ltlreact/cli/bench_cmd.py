"""``ltlreact bench [NAME...] --out DIR [--quick]``: run the benchmark suite.

Runs the benchmarks of the repository's ``benchmarks/`` directory (all of
them when no NAME is given) through :mod:`ltlreact.bench`, with a progress
bar on stderr, and writes ``DIR/<NAME>.json`` after every case (an
interrupted suite keeps what finished). ``--quick`` runs the seconds-long
smoke version of each benchmark. ``--cluster ADDRESS|local`` runs the cases
on a Dask cluster (``local``: a LocalCluster of ``--jobs`` workers), results
streamed back into the same files. Exit codes: 0 every case ran, 1 some case
failed, 2 usage error, 130 interrupted. See docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import TextIO

from ltlreact.bench import ProgressEvent, discover, load_benchmark, run_suite

__all__ = ["HELP", "add_arguments", "run", "ProgressBar"]

HELP = "run benchmarks (table3, grouping, baseline) and write their JSON results"


class ProgressBar:
    """Draw ``[#####.....] 3/10 table3 ws20_4+1/wait/seed3 12.3 s`` on ``stream``.

    On a terminal the bar is redrawn in place; otherwise one line is written
    per finished case.
    """

    def __init__(self, stream: TextIO, width: int = 24) -> None:
        self.stream = stream
        self.width = width
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.bench_t0 = self.t0

    def __call__(self, ev: ProgressEvent) -> None:
        """Show one progress event."""
        if ev.phase == "start" and ev.index == 0:
            self.bench_t0 = time.perf_counter()
        done = ev.index + (1 if ev.phase == "done" else 0)
        if ev.phase == "end":
            done = ev.total
        filled = int(self.width * done / ev.total) if ev.total else self.width
        bar = "#" * filled + "." * (self.width - filled)
        elapsed = time.perf_counter() - self.bench_t0
        if ev.phase == "end":
            text = f"[{bar}] {ev.total}/{ev.total} {ev.benchmark}: {ev.status} in " \
                   f"{ev.seconds:.1f} s -> {ev.path}"
            self._line(text, final=True)
            return
        tail = f" {ev.status}" if ev.phase == "done" and ev.status != "ok" else ""
        text = f"[{bar}] {done}/{ev.total} {ev.benchmark} {ev.case}{tail} {elapsed:.1f} s"
        if self.tty:
            self._line(text, final=False)
        elif ev.phase == "done":
            self._line(text, final=True)

    def _line(self, text: str, *, final: bool) -> None:
        if self.tty:
            self.stream.write("\r\x1b[K" + text + ("\n" if final else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``bench``."""
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="benchmarks to run (default: all; see --list)")
    parser.add_argument("--out", metavar="DIR", help="directory of the JSON results")
    parser.add_argument("--quick", action="store_true",
                        help="the smoke version of each benchmark (CI: under 2 minutes)")
    parser.add_argument("--bench-dir", metavar="DIR", default=None,
                        help="directory of the benchmark files (default: the repository's "
                             "benchmarks/)")
    parser.add_argument("--list", action="store_true", help="list the benchmarks and exit")
    parser.add_argument("--no-progress", action="store_true", help="do not draw a progress bar")
    parser.add_argument("--cluster", metavar="ADDRESS", default=None,
                        help="run the cases on a Dask cluster: a scheduler address "
                             "(tcp://HOST:8786) or 'local' (a LocalCluster of --jobs workers); "
                             "the workers need this checkout at the same path")
    parser.add_argument("--jobs", type=int, default=None,
                        help="workers of a --cluster local LocalCluster (default 2)")


def run(args: argparse.Namespace) -> int:
    """Run the benchmarks; return 0, 1 when a case failed, or 2 on a usage error."""
    if args.list:
        for name, path in discover(args.bench_dir).items():
            print(f"{name}\t{load_benchmark(path).description}")
        return 0
    if not args.out:
        print("ltlreact bench: --out DIR is required", file=sys.stderr)
        return 2
    from ltlreact.fileio import check_output_dir

    check_output_dir(args.out)
    if args.jobs is not None and args.jobs < 1:
        print(f"ltlreact bench: --jobs {args.jobs} is invalid: pass an integer >= 1",
              file=sys.stderr)
        return 2
    if args.jobs is not None and args.cluster != "local":
        print("ltlreact bench: --jobs sizes a LocalCluster: pass it with --cluster local",
              file=sys.stderr)
        return 2
    progress = None if args.no_progress else ProgressBar(sys.stderr)
    paths = run_suite(args.names, args.out, quick=args.quick, bench_dir=args.bench_dir,
                      progress=progress, cluster=args.cluster, jobs=args.jobs or 2)
    import json

    failed = 0
    for p in paths:
        doc = json.loads(p.read_text(encoding="utf-8"))
        failed += int(doc.get("errors", 0))
        print(f"{doc['benchmark']}: {doc['status']}, {len(doc['cases'])} cases, "
              f"{doc['wall_s']:.1f} s -> {p}")
    return 1 if failed else 0
