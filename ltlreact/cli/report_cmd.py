"""``ltlreact report DIR... --out OUT [--formats ...] [--figure-width column|page] [--window A:B]``.

Reads run directories (``ltlreact run`` / ``ltlreact simulate``), fuzz
campaign directories and benchmark results, and writes a satisfaction report
for a paper: Markdown, one self-contained HTML page, booktabs LaTeX tables
and the figures (docs/report.md).
"""

from __future__ import annotations

import argparse
import shlex
import sys

from ltlreact.errors import LtlreactError

__all__ = ["HELP", "add_arguments", "run", "parse_formats"]

HELP = "write a satisfaction report (Markdown, HTML, LaTeX, figures) from runs, fuzz, benchmarks"

_FORMATS = ("md", "html", "tex", "pdf", "png", "svg")


def parse_formats(text: str) -> tuple[str, ...]:
    """Return the formats of a ``--formats`` value, or raise naming the unknown one.

    >>> parse_formats("md, html,png")
    ('md', 'html', 'png')
    """
    out = tuple(f.strip().lower() for f in text.split(",") if f.strip())
    bad = [f for f in out if f not in _FORMATS]
    if bad or not out:
        raise LtlreactError(f"--formats {text!r}: unknown format {', '.join(bad) or '(none)'}",
                            hint=f"choose among {','.join(_FORMATS)}")
    return tuple(dict.fromkeys(out))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``report``'s arguments to ``parser``."""
    parser.add_argument("inputs", metavar="DIR", nargs="+",
                        help="run directories, fuzz campaign directories, benchmark results "
                             "(files or directories of JSON)")
    parser.add_argument("--out", required=True, help="directory to write the report to")
    parser.add_argument("--formats", default=",".join(_FORMATS),
                        help=f"comma-separated subset of {','.join(_FORMATS)} (default all)")
    parser.add_argument("--route", choices=("both", "spot", "own"), default="both",
                        help="the independent monitor's verdict route for runs without a "
                             "monitor.json (default both: Spot and the own evaluator, which "
                             "must agree)")
    parser.add_argument("--figure-width", choices=("column", "page"), default="page",
                        help="size the figures for one column (3.5 in) or the page width "
                             "(7 in) of a two-column paper; fonts are >= 7 pt at that size "
                             "(default page)")
    parser.add_argument("--window", default=None, metavar="START:END",
                        help="the steps the timelines draw (default: the stem, the events "
                             "and one suffix loop; the repetitions after it are marked)")
    parser.add_argument("--spec", default=None,
                        help="spec file of the runs (default: the one recorded in each run; "
                             "one that changed since the run is checked against the run)")


def run(args: argparse.Namespace) -> int:
    """Write the report; print where it is; return 0 (1 if a verdict is violated)."""
    from ltlreact.fileio import check_output_dir
    from ltlreact.report import build_report
    from ltlreact.report.metrics import parse_window

    formats = parse_formats(args.formats)
    window = parse_window(args.window) if args.window else None
    check_output_dir(args.out)
    command = "ltlreact report " + " ".join(shlex.quote(str(i)) for i in args.inputs) + \
        f" --out {shlex.quote(args.out)} --formats {','.join(formats)}" + \
        (f" --route {args.route}" if args.route != "both" else "") + \
        (f" --spec {shlex.quote(args.spec)}" if args.spec else "") + \
        (f" --figure-width {args.figure_width}" if args.figure_width != "page" else "") + \
        (f" --window {shlex.quote(args.window)}" if args.window else "")
    res = build_report(args.inputs, args.out, formats=formats, route=args.route,
                       spec=args.spec, command=command, figure_width=args.figure_width,
                       window=window)
    for w in res.data["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    main = [p for p in res.files if p.name in ("report.html", "report.md")]
    print(f"report: {', '.join(str(p) for p in main) or res.out} "
          f"({len(res.files)} files in {res.out}/, {res.data['seconds']:.1f} s)")
    bad = [lab for lab, r in res.data["runs"].items() if r["monitor"]["verdict"] == "violated"]
    if bad:
        print(f"note: Phi is violated in {', '.join(bad)}", file=sys.stderr)
        return 1
    return 0
