"""``ltlreact schema``: print the JSON Schema of the spec file format.

The schema is generated from the declared fields of the models of
:mod:`ltlreact.spec` (:mod:`ltlreact.spec.fields`), the same declarations that
check a file's structure, so it cannot drift from what ``ltlreact check``
accepts structurally.
"""

from __future__ import annotations

import argparse
import json

from ltlreact.spec import json_schema

__all__ = ["HELP", "add_arguments", "run"]

HELP = "print the JSON Schema of spec files"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``schema``."""
    parser.add_argument("--compact", action="store_true", help="print on one line")


def run(args: argparse.Namespace) -> int:
    """Print the schema; return 0."""
    print(json.dumps(json_schema(), indent=None if args.compact else 2, sort_keys=True))
    return 0
