"""``ltlreact prove [--json] [--quick] [CHECK...]``: run the machine checks behind Theorem III.3.

The checks live in the top-level package ``proofs`` (docs/theory.md says
what each one discharges). Every check is printed with its result and time,
and each failed step with what was seen. Exit 0 when every selected check
passes, 1 when one fails, 2 for an unknown check name or when ``proofs``
cannot be imported. ``--json`` prints one object:
``{"ok": bool, "environment": {...}, "checks": [<CheckResult.to_json()>...]}``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from typing import Any

from ltlreact.errors import LtlreactError

__all__ = ["HELP", "add_arguments", "run"]

HELP = "run the machine checks behind Theorem III.3 (Spot lemmas, Spin model of the manager)"


class _UsageError(LtlreactError):
    """``ltlreact prove`` was called wrongly (exit 2).

    Fix: name checks from ``ltlreact prove --list``; run from the repository
    root (or install ``proofs`` with the package).
    """

    exit_code = 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``prove``."""
    parser.add_argument("checks", nargs="*", metavar="CHECK",
                        help="checks to run (default: all): fragment reduction grouping protocol")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true",
                        help="reduced forms (fewer instances, one event in the Spin model)")
    parser.add_argument("--list", action="store_true", help="list the checks and exit")


def _runner() -> Any:
    try:
        return importlib.import_module("proofs.runner")
    except ImportError as exc:
        raise _UsageError(f"the proofs package cannot be imported ({exc})",
                          hint="run `ltlreact prove` from the repository root") from exc


def run(args: argparse.Namespace) -> int:
    """Run the selected checks, print them, and return 0 if all passed, else 1."""
    runner = _runner()
    if args.list:
        for name in runner.names():
            print(f"{name:10s} {runner.CHECKS[name][0]}")
        return 0
    unknown = [c for c in args.checks if c not in runner.CHECKS]
    if unknown:
        raise _UsageError(f"unknown checks: {', '.join(unknown)}",
                          hint=f"choose from {', '.join(runner.names())}")
    results = runner.run(args.checks or None, quick=args.quick)
    ok = all(r.ok for r in results)
    if args.json:
        print(json.dumps({"ok": ok, "environment": runner.environment(),
                          "checks": [r.to_json() for r in results]}, indent=2))
    else:
        for r in results:
            print(f"{r.status.upper():4s}  {r.name:10s} {r.seconds:7.2f} s  {r.title}")
            for s in r.steps:
                if s.status != "pass" or r.status != "pass":
                    print(f"      {s.status:4s} {s.name}: {s.detail}")
        total = sum(r.seconds for r in results)
        passed = sum(r.ok for r in results)
        print(f"{passed}/{len(results)} checks passed in {total:.1f} s")
    sys.stdout.flush()
    return 0 if ok else 1
