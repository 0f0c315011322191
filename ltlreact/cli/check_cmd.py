"""``ltlreact check FILE... [--json]``: validate spec files (:mod:`ltlreact.checking`).

Exit 0 when every file is valid, 1 when some spec is invalid, 2 for a usage
error (no such file, a directory, an unreadable file). Valid output lists the
groups of the paper's creategroup and their queries, then the activation
sets checked, the notes and the warnings. With ``--json`` one JSON object is
printed per run: for a single file the file's object ``{file, valid, errors,
groups, group_robots, notes, warnings, activation, group_names}``; for
several files ``{"valid": <all valid>, "files": [<one object per file>]}``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ltlreact.checking import ActivationLimits, CheckResult, check_file
from ltlreact.cli.common import DEFAULT_SPEC, default_spec, group_label, group_name
from ltlreact.spec import Limits

__all__ = ["HELP", "add_arguments", "run"]

HELP = ("check spec files: fragment, names, cells, reachability, satisfiability, every "
        "activation set plannable; print the groups")

_DEFAULTS = ActivationLimits()


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text} is not >= 1")
    return n


def _positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not x > 0 or x == float("inf"):
        raise argparse.ArgumentTypeError(f"{text} is not a positive number of seconds")
    return x


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``check``."""
    parser.add_argument("files", nargs="*", metavar="FILE", type=Path,
                        help=f"spec files (default: {DEFAULT_SPEC})")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object (see docs/spec-format.md)")
    parser.add_argument("--allow-outside-paths", action="store_true",
                        help="accept an events path that leads outside the spec's folder "
                             "(refused by default: a spec may not make check read any file)")
    parser.add_argument("--no-product", action="store_true",
                        help="skip the checks that need the planner (product emptiness and "
                             "activation sets)")
    parser.add_argument("--max-activation-sets", type=_positive_int, metavar="N",
                        default=_DEFAULTS.max_sets,
                        help="activation sets the planner is asked about per file; past it "
                             "the check stops and says how many were not checked "
                             f"(default {_DEFAULTS.max_sets})")
    parser.add_argument("--activation-budget", type=_positive_float, metavar="SECONDS",
                        default=_DEFAULTS.budget_s,
                        help="seconds for the activation-set check's planner calls per file "
                             f"(default {_DEFAULTS.budget_s:g})")


def _tail(r: CheckResult) -> list[str]:
    lines = [f"  note: {x}" for x in r.notes]
    lines += [f"  warning: {w}".replace("\n", "\n    ") for w in r.warnings]
    return lines


def _activation(r: CheckResult) -> list[str]:
    if not r.activation:
        return []
    total = sum(a.activation_sets for a in r.activation)
    done = sum(a.decided for a in r.activation)
    calls = sum(a.planner_checks for a in r.activation)
    bad = sum(a.unplannable for a in r.activation)
    verdict = "all plannable" if not bad and done == total else (
        f"{bad} unplannable" if bad else f"{total - done} not checked")
    return [f"  activation sets: {total} ({calls} given to the planner), {verdict}"]


def _text(r: CheckResult) -> str:
    if not r.valid:
        lines = [f"{r.file}: INVALID ({len(r.errors)} error{'s' * (len(r.errors) != 1)})"]
        lines += [f"  {e}".replace("\n", "\n  ") for e in r.errors]
        return "\n".join(lines + _tail(r))
    n = sum(len(g) for g in r.groups)
    lines = [f"{r.file}: valid, {n} quer{'ies' if n != 1 else 'y'} in {len(r.groups)} "
             f"group{'s' * (len(r.groups) != 1)}"]
    for k, (qs, robots) in enumerate(zip(r.groups, r.group_robots, strict=True)):
        lines.append(f"  {group_label(k, qs, robots)}")
    return "\n".join(lines + _activation(r) + _tail(r))


def _printable(text: str) -> str:
    r"""Return ``text`` with characters that do not print (but newlines) escaped.

    Messages quote the spec, which may hold control characters or lone
    surrogates (``"\ud800"`` in YAML): printed raw they would drive the
    terminal or make ``print`` fail.

    >>> _printable("a\x1b[2Jb\nc")
    'a\\x1b[2Jb\nc'
    """
    if all(c.isprintable() or c == "\n" for c in text):
        return text
    return "".join(c if c.isprintable() or c == "\n" else repr(c)[1:-1] for c in text)


def _json(r: CheckResult) -> dict[str, object]:
    doc = r.to_json()
    doc["group_names"] = [group_name(k) for k in range(len(r.groups))]
    return doc


def run(args: argparse.Namespace) -> int:
    """Check the files; print text or JSON; return the exit code."""
    files: list[Path] = list(args.files) or [default_spec()]
    for f in files:
        if not f.exists():
            print(f"ltlreact check: no such file: {f}", file=sys.stderr)
            return 2
        if not f.is_file():
            print(f"ltlreact check: not a file: {f}", file=sys.stderr)
            return 2
    bounds = ActivationLimits(max_sets=args.max_activation_sets,
                              budget_s=args.activation_budget)
    limits = Limits(allow_outside_paths=args.allow_outside_paths)
    results = [check_file(f, limits=limits, product=not args.no_product, activation=bounds)
               for f in files]
    valid = all(r.valid for r in results)
    if args.json:
        docs = [_json(r) for r in results]
        obj = docs[0] if len(docs) == 1 else {"valid": valid, "files": docs}
        print(json.dumps(obj, indent=2))
    else:
        print(_printable("\n".join(_text(r) for r in results)))
    return 0 if valid else 1
