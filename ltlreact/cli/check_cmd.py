"""``ltlreact check FILE... [--json]``: validate spec files (:mod:`ltlreact.checking`).

Exit 0 when every file is valid, 1 when some spec is invalid, 2 for a usage
error (no such file, a directory, an unreadable file). Valid output lists the
groups of the paper's creategroup and their queries. With ``--json`` one JSON
object is printed per run: for a single file the file's object
``{file, valid, errors, groups, group_robots, notes}``; for several files
``{"valid": <all valid>, "files": [<one object per file>]}``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ltlreact.checking import CheckResult, check_file
from ltlreact.cli.common import DEFAULT_SPEC, default_spec, group_label, group_name

__all__ = ["HELP", "add_arguments", "run"]

HELP = "check spec files: fragment, names, cells, reachability, satisfiability; print the groups"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``check``."""
    parser.add_argument("files", nargs="*", metavar="FILE", type=Path,
                        help=f"spec files (default: {DEFAULT_SPEC})")
    parser.add_argument("--json", action="store_true",
                        help="print one JSON object (see docs/spec-format.md)")
    parser.add_argument("--no-product", action="store_true",
                        help="skip the product-emptiness check (needs the planner)")


def _text(r: CheckResult) -> str:
    if not r.valid:
        lines = [f"{r.file}: INVALID ({len(r.errors)} error{'s' * (len(r.errors) != 1)})"]
        lines += [f"  {e}".replace("\n", "\n  ") for e in r.errors]
        return "\n".join(lines)
    n = sum(len(g) for g in r.groups)
    lines = [f"{r.file}: valid, {n} quer{'ies' if n != 1 else 'y'} in {len(r.groups)} "
             f"group{'s' * (len(r.groups) != 1)}"]
    for k, (qs, robots) in enumerate(zip(r.groups, r.group_robots, strict=True)):
        lines.append(f"  {group_label(k, qs, robots)}")
    lines += [f"  note: {x}" for x in r.notes]
    return "\n".join(lines)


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
    results = [check_file(f, product=not args.no_product) for f in files]
    valid = all(r.valid for r in results)
    if args.json:
        docs = [_json(r) for r in results]
        obj = docs[0] if len(docs) == 1 else {"valid": valid, "files": docs}
        print(json.dumps(obj, indent=2))
    else:
        print(_printable("\n".join(_text(r) for r in results)))
    return 0 if valid else 1
