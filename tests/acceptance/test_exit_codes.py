"""The exit-code table of docs/cli.md, parsed from the document and checked verb by verb.

Each verb (check, plan, simulate, run, monitor, fuzz, and report) is run on a valid,
an invalid (or bad-input), a violated and an inconclusive input where it has such a
case. The expected code of each case is
looked up in the table itself (by the case's kind), and the table must list the
verb on that code's row, so the document and the behaviour cannot drift apart.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from acceptance.accept_lib import DATA, REPO, SURVEILLANCE, cli, no_traceback, show

CLI_MD = REPO / "docs" / "cli.md"
ALL_VERBS = ("check", "plan", "simulate", "run", "monitor", "fuzz", "report", "bench",
             "prove", "schema")
# docs/report.md: "Exit codes: 0 written, 1 a run's Phi is violated (the report is still
# written), 2 an input cannot be read ...": the report rows below check that too.


@dataclass(frozen=True)
class Row:
    code: int
    meaning: str
    verbs: frozenset[str]


def parse_table(text: str) -> dict[int, Row]:
    """The rows ``| code | meaning | verbs |`` of the "Exit codes" table."""
    rows: dict[int, Row] = {}
    for m in re.finditer(r"^\|\s*(\d+)\s*\|(.*)\|(.*)\|\s*$", text, flags=re.M):
        code, meaning, verbs = int(m.group(1)), m.group(2).strip(), m.group(3).strip()
        names = frozenset(ALL_VERBS) if verbs == "all" else frozenset(
            re.findall(r"`([a-z]+)`", verbs))
        assert code not in rows, f"code {code} twice in docs/cli.md"
        rows[code] = Row(code, meaning, names)
    return rows


TABLE = parse_table(CLI_MD.read_text())

#: The kind of a case -> the words of its code's meaning in docs/cli.md.
KIND_WORD = {"valid": "valid", "satisfied": "satisfied", "invalid": "invalid spec",
             "no-plan": "no plan", "violated": "violated",
             "no-counterexample": "no counterexample", "counterexample": "counterexample found",
             "usage": "usage", "inconclusive": "inconclusive"}


def code_of(kind: str) -> int:
    """The code whose meaning in docs/cli.md names ``kind`` (exactly one)."""
    word = KIND_WORD[kind]
    codes = [r.code for r in TABLE.values()
             if re.search(rf"(?<![A-Za-z]){re.escape(word)}(?![A-Za-z])", r.meaning)]
    assert len(codes) == 1, f"docs/cli.md: {word!r} is in the meaning of codes {codes}"
    return codes[0]


def test_the_table_is_complete() -> None:
    assert sorted(TABLE) == [0, 1, 2, 3, 4, 130], sorted(TABLE)
    assert TABLE[0].verbs == TABLE[2].verbs == TABLE[130].verbs == frozenset(ALL_VERBS)
    assert {"check", "plan", "run", "simulate", "monitor", "fuzz"} <= TABLE[1].verbs
    assert {"monitor", "run", "fuzz"} <= TABLE[3].verbs
    assert "internal" in TABLE[4].meaning and "interrupted" in TABLE[130].meaning


@pytest.fixture(scope="module")
def traces(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Traces for the monitor: a satisfying, a violating and a finite one."""
    root = tmp_path_factory.mktemp("exit-codes")
    runs = {"satisfied": ("run", SURVEILLANCE), "violated": ("run", DATA / "meet.yaml")}
    out: dict[str, Path] = {}
    for kind, (verb, spec) in runs.items():
        proc = cli(verb, spec, "--out", root / kind, timeout=180)
        assert (root / kind / "trace.jsonl").is_file(), show(proc)
        out[kind] = root / kind / "trace.jsonl"
    lines = out["satisfied"].read_text().splitlines()
    finite = root / "finite.jsonl"
    finite.write_text("\n".join(ln for ln in lines
                                if json.loads(ln).get("type") not in ("lasso", "lasso-product"))
                      + "\n")
    out["inconclusive"] = finite
    broken = root / "broken.jsonl"
    broken.write_text("\n".join(lines[:3] + ['{"type": "step", "t": '] + lines[4:]) + "\n")
    out["malformed"] = broken
    return out


NOPLAN = DATA / "noplan.yaml"
MEET = DATA / "meet.yaml"
TINY = REPO / "tests" / "data" / "fuzz_tiny.yaml"
FUZZ = ("--jobs", "2", "--no-progress")

#: (verb, kind, args); ``{tmp}`` is the test's directory, ``{trace:KIND}`` a trace above.
CASES = [
    ("check", "valid", ["check", SURVEILLANCE]),
    ("check", "invalid", ["check", DATA / "invalid.yaml"]),
    ("check", "usage", ["check", "{tmp}/missing.yaml"]),
    ("plan", "valid", ["plan", SURVEILLANCE]),
    ("plan", "no-plan", ["plan", NOPLAN, "--sensors", "intrusion=1",
                         "--locations", "intrusion=1,1"]),
    ("plan", "usage", ["plan", SURVEILLANCE, "--locations", "intrusion=50,50"]),
    ("simulate", "valid", ["simulate", SURVEILLANCE, "--out", "{tmp}/o"]),
    ("simulate", "no-plan", ["simulate", NOPLAN, "--out", "{tmp}/o"]),
    ("simulate", "usage", ["simulate", SURVEILLANCE, "--out", "{tmp}/o", "--steps", "0"]),
    ("simulate", "inconclusive", ["simulate", SURVEILLANCE, "--out", "{tmp}/o", "--steps", "5",
                                  "--max-steps", "5"]),
    ("run", "satisfied", ["run", SURVEILLANCE, "--out", "{tmp}/o"]),
    ("run", "violated", ["run", MEET, "--out", "{tmp}/o"]),
    ("run", "usage", ["run", SURVEILLANCE, "--out", "{tmp}/o", "--policy", "sometimes"]),
    ("run", "inconclusive", ["run", SURVEILLANCE, "--out", "{tmp}/o", "--steps", "5",
                             "--max-steps", "5"]),
    ("monitor", "satisfied", ["monitor", "{trace:satisfied}", "--spec", SURVEILLANCE]),
    ("monitor", "violated", ["monitor", "{trace:violated}", "--spec", MEET]),
    ("monitor", "usage", ["monitor", "{trace:malformed}", "--spec", SURVEILLANCE]),
    ("monitor", "inconclusive", ["monitor", "{trace:inconclusive}", "--spec", SURVEILLANCE]),
    ("report", "satisfied", ["report", "{run:satisfied}", "--out", "{tmp}/o"]),
    ("report", "violated", ["report", "{run:violated}", "--out", "{tmp}/o"]),
    ("report", "usage", ["report", "{tmp}/no-such-run", "--out", "{tmp}/o"]),
    ("fuzz", "no-counterexample", ["fuzz", TINY, "--out", "{tmp}/o", "--examples", "4", *FUZZ]),
    ("fuzz", "counterexample", ["fuzz", MEET, "--out", "{tmp}/o", "--examples", "4", *FUZZ]),
    ("fuzz", "usage", ["fuzz", TINY, "--out", "{tmp}/o", "--examples", "-1", *FUZZ]),
    ("fuzz", "inconclusive", ["fuzz", TINY, "--out", "{tmp}/o", "--examples", "4",
                              "--steps", "3", *FUZZ]),
]


@pytest.mark.parametrize(("verb", "kind", "argv"), CASES,
                         ids=[f"{v}-{k}" for v, k, _ in CASES])
def test_exit_code_is_the_documented_one(verb: str, kind: str, argv: list, tmp_path: Path,
                                         traces: dict[str, Path]) -> None:
    code = code_of(kind)
    assert verb in TABLE[code].verbs, \
        f"docs/cli.md does not list `{verb}` for exit {code} ({TABLE[code].meaning})"

    def fill(a: object) -> str:
        s = str(a)
        if s.startswith("{trace:"):
            return str(traces[s[len("{trace:"):-1]])
        if s.startswith("{run:"):  # the run directory of that trace
            return str(traces[s[len("{run:"):-1]].parent)
        return s.format(tmp=tmp_path)

    proc = cli(*map(fill, argv), cwd=tmp_path, timeout=180)
    no_traceback(proc)
    assert proc.returncode == code, \
        f"{verb} on a {kind} input: docs/cli.md says exit {code} ({TABLE[code].meaning})" \
        + show(proc)


def test_json_exit_code_matches_the_process_exit_code(tmp_path: Path) -> None:
    """``run --json`` and ``simulate --json`` report the exit code they exit with."""
    for args in (["run", MEET, "--out", tmp_path / "r", "--json"],
                 ["run", SURVEILLANCE, "--steps", "5", "--max-steps", "5", "--out",
                  tmp_path / "i", "--json"],
                 ["simulate", NOPLAN, "--out", tmp_path / "s", "--json"]):
        proc = cli(*args, cwd=tmp_path, timeout=180)
        doc = json.loads(proc.stdout)
        assert doc["exit_code"] == proc.returncode != 0, show(proc)
