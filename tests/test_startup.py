"""Start-up: ``ltlreact VERB`` imports that verb's module only (no numba, matplotlib, monitor)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from ltlreact.cli.main import COMMANDS, _parser

_PROBE = ("import sys; from ltlreact.cli.main import _parser; _parser(['plan', 'spec.yaml']); "
          "print(sorted(m for m in ('numba', 'matplotlib', 'monitors', 'networkx', "
          "'ltlreact.sim', 'ltlreact.cli.simulate_cmd') if m in sys.modules))")


def test_plan_parser_imports_no_heavy_module() -> None:
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]", out.stdout


@pytest.mark.parametrize("argv", [["--help"], ["plna"], [], ["-h", "plan"]])
def test_help_and_unknown_verbs_still_list_every_verb(argv: list[str]) -> None:
    parser = _parser(argv)
    text = parser.format_help()
    assert all(name in text for name in COMMANDS)


def test_a_verb_alone_parses_as_before() -> None:
    args = _parser(["plan", "s.yaml", "--json"]).parse_args(["plan", "s.yaml", "--json"])
    assert args.command == "plan" and args.json
