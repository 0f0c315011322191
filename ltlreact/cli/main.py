"""Entry point of the ``ltlreact`` command.

Each subcommand lives in its own module of :mod:`ltlreact.cli` and defines
``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Exit codes (docs/cli.md): 0 success, 1 a negative result (invalid spec, no
plan, violated verdict, counterexample), 2 a usage error or malformed input,
3 inconclusive, 4 an internal error, 130 interrupted. Errors of
:class:`~ltlreact.errors.LtlreactError` are printed without traceback; a
closed stdout (``ltlreact run | head``) ends the command quietly.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

from ltlreact import __version__
from ltlreact.errors import LtlreactError, SpotMissing

__all__ = ["main", "COMMANDS"]

#: Subcommands in the order ``ltlreact --help`` lists them.
COMMANDS = ("run", "check", "schema", "plan", "simulate", "monitor", "import-bag", "ros",
            "fuzz", "report", "prove", "bench")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors suggest the closest flag, verb or choice."""

    def error(self, message: str) -> NoReturn:
        hint = _suggestion(self, message)
        self.print_usage(sys.stderr)
        text = f"{self.prog}: error: {message}"
        if hint:
            text += f"\n  hint: did you mean {hint}?"
        self.exit(2, text + "\n")


def _suggestion(parser: argparse.ArgumentParser, message: str) -> str | None:
    """Return the known names closest to the unknown one in an argparse ``message``."""
    m = re.match(r"unrecognized arguments: (\S+)", message)
    if m:
        known = [o for a in parser._actions for o in a.option_strings]
        word = m.group(1).split("=", 1)[0]
    else:
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if not m:
            return None
        word = m.group(1)
        known = re.findall(r"'([^']*)'", m.group(2)) or [x.strip() for x in m.group(2).split(",")]
    close = difflib.get_close_matches(word, known, n=3, cutoff=0.6)
    return " or ".join(close) if close else None


def _parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """Return the parser; given the verb in ``argv``, build (and import) that verb only.

    Importing every verb's module costs about a second (numba, networkx, the
    simulator, the monitor), which a script calling ``ltlreact plan`` would
    pay on every call; ``--help`` and an unknown verb still build them all.
    """
    args = sys.argv[1:] if argv is None else list(argv)
    verb = next((a for a in args if not a.startswith("-")), None)
    only = (verb,) if verb in COMMANDS and "-h" not in args[:args.index(verb)] else COMMANDS
    parser = _Parser(
        prog="ltlreact",
        description="Online planning and independent monitoring for reactive multi-robot "
                    "systems with LTL specifications (Singh & Saha).")
    parser.add_argument("--version", action="version", version=f"ltlreact {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in only:
        mod = importlib.import_module(f"ltlreact.cli.{name.replace('-', '_')}_cmd")
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)  # a _Parser too
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run, _parser=p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ltlreact`` with ``argv`` and return its exit code."""
    from ltlreact.cli.common import imports_without_gc

    try:
        with imports_without_gc():
            parser = _parser(argv)
        args, extra = parser.parse_known_args(argv)
    except KeyboardInterrupt:
        print("ltlreact: interrupted", file=sys.stderr)
        return 130
    if extra:
        # reported by the verb's own parser, so that its flags are the ones suggested
        getattr(args, "_parser", parser).error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        code = int(args._run(args))
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        return _closed_stdout()
    except SpotMissing as exc:
        print(f"ltlreact: {exc}", file=sys.stderr)
        return 2
    except LtlreactError as exc:
        print(f"ltlreact: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("ltlreact: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        # a file operation no verb located (each checks its outputs first and locates its
        # write errors: ltlreact.fileio); still an input/output error, never a traceback
        where = exc.filename or "a file"
        print(f"ltlreact: {where}: {exc.strerror or exc}\n  hint: check that path and the "
              "device it is on (permissions, free space, a regular file in the way)",
              file=sys.stderr)
        return 2


def _closed_stdout() -> int:
    """End quietly when the reader of stdout went away (``ltlreact run | head -3``).

    What was printed was read; the rest is dropped. stdout is pointed at
    /dev/null so that the interpreter's last flush does not fail again.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # pragma: no cover - stdout without a descriptor
        pass
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
