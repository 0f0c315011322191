"""Entry point of the ``ltlreact`` command.

Each subcommand lives in its own module of :mod:`ltlreact.cli` and defines
``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
Exit codes: 0 success, 1 a negative result (invalid spec, no plan, violated
verdict, counterexample), 2 a usage error or malformed input, 130 interrupted.
Errors of :class:`~ltlreact.errors.LtlreactError` are printed without traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
from collections.abc import Sequence

from ltlreact import __version__
from ltlreact.errors import LtlreactError, SpotMissing

__all__ = ["main", "COMMANDS"]

#: Subcommands in the order ``ltlreact --help`` lists them.
COMMANDS = ("run", "check", "schema", "plan", "simulate", "monitor", "fuzz", "report",
            "prove", "bench")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ltlreact",
        description="Online planning and independent monitoring for reactive multi-robot "
                    "systems with LTL specifications (Singh & Saha).")
    parser.add_argument("--version", action="version", version=f"ltlreact {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        modname = f"ltlreact.cli.{name}_cmd"
        if importlib.util.find_spec(modname) is None:
            continue
        mod = importlib.import_module(modname)
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``ltlreact`` with ``argv`` and return its exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args))
    except SpotMissing as exc:
        print(f"ltlreact: {exc}", file=sys.stderr)
        return 2
    except LtlreactError as exc:
        print(f"ltlreact: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 1)
    except KeyboardInterrupt:
        print("ltlreact: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
